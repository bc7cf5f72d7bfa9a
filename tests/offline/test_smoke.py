"""Every stage of the pipeline end to end at a tiny size (--quick), in a temporary folder;
then resumability: a second run skips every stage."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run(out, *extra):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "offline"))
    return subprocess.run([sys.executable, "-m", "armchair_offline.train", "--quick",
                           "--threads", "1", "--out", str(out), *extra],
                          capture_output=True, text=True, env=env, timeout=300)


def test_pipeline_quick_end_to_end(tmp_path):
    r = run(tmp_path, "--stage", "all")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    for rel in ("models/pi_star.pt", "models/pi_hat.pt", "models/pi_bc.pt", "demos/demos.npz",
                "demos/summary.json", "offline_eval.md", "offline_eval.json",
                "tables/env1_sparse.human.tbl", "tables/env1_sparse.airl.tbl",
                "tables/env2_grouped.human.tbl", "tables/env2_grouped.airl.tbl",
                "train_timings.json"):
        assert (tmp_path / rel).exists(), rel
    assert "[ppo] upd" in r.stdout and "[airl] upd" in r.stdout and "sps" in r.stdout
    s = json.loads((tmp_path / "demos/summary.json").read_text())
    assert s["episodes"] == 64
    with np.load(tmp_path / "demos/demos.npz") as z:
        assert len(z["offset"]) == 65 and z["offset"][-1] == len(z["action"])
        assert np.all(np.diff(z["offset"]) >= 1)
    ev = json.loads((tmp_path / "offline_eval.json").read_text())
    assert set(ev["policies"]) == {"pi_star", "pi_hat", "pi_bc"}
    assert set(ev["optimum"]) >= {"length", "ret", "n_a", "n_b"}
    # resumable: everything is skipped the second time
    r2 = run(tmp_path, "--stage", "all")
    assert r2.returncode == 0
    assert r2.stdout.count("skipped") == 6, r2.stdout
    # one stage rerun on demand
    r3 = run(tmp_path, "--stage", "eval", "--force")
    assert r3.returncode == 0 and "== stage eval done" in r3.stdout


def compare(a, b, *extra):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "offline"))
    return subprocess.run([sys.executable, "-m", "armchair_offline.compare", str(a), "--ref",
                           str(b), *extra], capture_output=True, text=True, env=env,
                          timeout=120)


def test_same_seed_reproduces_every_artifact_and_compare_sees_a_flipped_byte(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        r = run(d, "--stage", "all")
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    r = compare(a, b)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 differ" in r.stdout
    assert "same host: bit-for-bit comparison" in r.stdout  # both made here
    # the statistical comparison (what another host gets) also passes, and says so
    r = compare(a, b, "--mode", "stat")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "statistical" in r.stdout and "0 fail" in r.stdout
    # a run whose pi* return is far outside the committed CI is not equivalent
    ev = json.loads((a / "offline_eval.json").read_text())
    m, lo, hi = ev["policies"]["pi_star"]["ret"]
    ev["policies"]["pi_star"]["ret"] = [hi + 1.0, hi + 0.9, hi + 1.1]
    (a / "offline_eval.json").write_text(json.dumps(ev))
    r = compare(a, b, "--mode", "stat")
    assert r.returncode == 1 and "DIFFER Table 5 pi_star ret" in r.stdout, r.stdout
    ev["policies"]["pi_star"]["ret"] = [m, lo, hi]
    (a / "offline_eval.json").write_text(json.dumps(ev, indent=1, sort_keys=True) + "\n")
    # demos and tables are byte-identical files, not only equal arrays
    for rel in ("demos/demos.npz", "tables/env1_sparse.airl.tbl"):
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    t = b / "tables/env2_grouped.human.tbl"
    data = bytearray(t.read_bytes())
    data[-10] ^= 0x01
    t.write_bytes(bytes(data))
    r = compare(a, b)
    assert r.returncode == 1
    assert "DIFFER tables/env2_grouped.human.tbl" in r.stdout
    (b / "demos/demos.npz").unlink()
    assert compare(a, b).returncode == 2
