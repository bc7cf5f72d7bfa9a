"""Golden vectors (FORMATS.md "Golden vectors"): the committed file is what the generator
writes today, and every record replays through rng.py / mdp.py. The C suite
(tests/core/test_golden.c) replays the same file through core/."""

import os

import pytest

from conftest import REPO, run_module
from armchair_offline import golden

GOLDEN = os.path.join(REPO, "data", "golden", "mdp_golden.txt")


@pytest.fixture(scope="module")
def committed():
    with open(GOLDEN) as f:
        return f.read()


def test_regenerated_file_is_the_committed_one(committed):
    fresh = "\n".join(golden.generate()) + "\n"
    if fresh != committed:
        a, b = fresh.splitlines(), committed.splitlines()
        first = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        pytest.fail(f"{GOLDEN}:{first + 1}: differs from the generator "
                    f"(regenerate with python -m armchair_offline.golden --out {GOLDEN})\n"
                    f"  generated: {a[first] if first < len(a) else '<end>'}\n"
                    f"  committed: {b[first] if first < len(b) else '<end>'}")


def test_every_record_replays(committed):
    cov = golden.verify(committed.split("\n"), GOLDEN)
    for key, n in cov.items():
        assert n > 0, f"the golden file has no case of {key}"
    assert cov["env"] >= 30 and cov["step"] >= 500


def test_record_format(committed):
    for ln, line in enumerate(committed.splitlines(), 1):
        if not line or line.startswith("#"):
            continue
        assert "  " not in line and line == line.strip(), f"{GOLDEN}:{ln}: spacing"
        f = line.split(" ")
        if f[0] == "step":
            assert len(f) == 18
            for h in f[13:18]:
                assert h == "0" or (h == h.lower() and not h.startswith("0")), h
                assert int(h, 16) < 1 << 49
        elif f[0] == "env":
            assert f[2] in ("seed", "scenario")


@pytest.mark.parametrize("which,bad,msg", [
    ("step", "step 0 1 5 0 0 1 1 4 0 1 -0.1 0", "step: 13 fields, expected 18"),
    ("step", "step 0 1 5 0 0 x 1 4 0 1 -0.1 0 1 2 3 4 5", "malformed record"),
    ("rng", "rng 0 1 2 3 4 5 6 7", "rng 0: expected"),
    ("rng", "frob 1 2", "unknown record 'frob'"),
    ("env", "env 0 seed 1000 1 A 1 1 1 5", "env 0: expected"),
])
def test_verify_catches_disagreements(committed, which, bad, msg):
    lines = committed.split("\n")
    i = next(k for k, x in enumerate(lines) if x.startswith(which + " "))
    lines[i] = bad
    with pytest.raises(golden.GoldenError, match=msg):
        golden.verify(lines, "g")


def test_verify_catches_a_changed_reward(committed):
    lines = committed.split("\n")
    i = next(k for k, x in enumerate(lines) if x.startswith("step "))
    f = lines[i].split(" ")
    f[11] = "-0.10000000000000000"  # prints differently: must be rejected
    lines[i] = " ".join(f)
    with pytest.raises(golden.GoldenError, match="reward"):
        golden.verify(lines, "g")


def test_cli(tmp_path):
    r = run_module("armchair_offline.golden", "--check", GOLDEN)
    assert r.returncode == 0 and ": ok;" in r.stdout, r.stderr
    out = tmp_path / "g.txt"
    r = run_module("armchair_offline.golden", "--out", str(out))
    assert r.returncode == 0, r.stderr
    with open(GOLDEN) as f:
        assert out.read_text() == f.read()
    bad = tmp_path / "bad.txt"
    bad.write_text("rng 1 2\n")
    r = run_module("armchair_offline.golden", "--check", str(bad))
    assert r.returncode == 1 and r.stderr.startswith(f"{bad}:1: ") and "Traceback" not in r.stderr
