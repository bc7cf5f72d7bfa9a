"""Policy table files (FORMATS.md "Policy tables"): writer, loader checks, fixtures, and the
heuristic value-iteration tables."""

import os
import struct
import zlib

import numpy as np
import pytest

from conftest import FIXTURE_TABLES, SCENARIO_DIR, run_module
from armchair_offline import heuristic, mdp, tables as T
from armchair_offline.tables import TableError


def uniform(n_t):
    return np.full((1 << n_t, 49, 5), 0.2, dtype=np.float32)


def random_probs(n_t, seed=0):
    p = np.random.default_rng(seed).random((1 << n_t, 49, 5)) + 1e-3
    return (p / p.sum(axis=2, keepdims=True)).astype(np.float32)


@pytest.fixture()
def tbl(tmp_path, env1):
    p = random_probs(4)
    path = str(tmp_path / "env1_sparse.human.tbl")
    T.write_table(path, env1, "human", p, "unit test")
    return path, p


def fix_crc(b):
    b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])) & 0xFFFFFFFF)
    return b


def rejected(data, tmp_path, substring, scn=None, kind=None, name="bad.tbl"):
    path = str(tmp_path / name)
    with open(path, "wb") as f:
        f.write(bytes(data))
    with pytest.raises(TableError) as ei:
        T.read_table(path, scn, kind)
    msg = str(ei.value)
    assert msg.startswith(path + ": "), msg
    assert substring in msg, msg
    return msg


def test_round_trip(tbl, env1):
    path, p = tbl
    h, q = T.read_table(path, env1, "human")
    assert q.dtype == np.float32 and q.shape == (16, 49, 5)
    assert np.array_equal(p, q)
    assert h["version"] == 1 and h["kind"] == "human" and h["n_targets"] == 4
    assert h["layout_hash"] == T.layout_hash(env1)
    assert h["scenario_name"] == "env1_sparse" and h["source"] == "unit test"
    assert h["terminal"] == (6, 6) and h["targets"] == env1.targets
    assert (h["obstacle"] == env1.obstacle).all()
    assert os.path.getsize(path) == 244 + 16 * 49 * 5 * 4 + 4
    assert T.read_table(path)[0]["kind_code"] == 0


def test_layout_of_the_bytes(tbl, env1):
    path, p = tbl
    b = open(path, "rb").read()
    assert b[:8] == b"ARMTBL\0\0"
    assert struct.unpack_from("<6I", b, 8) == (1, 0, 7, 7, 5, 4)
    assert struct.unpack_from("<Q", b, 32)[0] == T.layout_hash(env1)
    assert b[40 + 1 * 7 + 2] == 1 and b[89:91] == bytes([6, 6])
    assert b[91:94] == bytes([1, 4, 6]) and b[103:115] == b"\xff" * 12
    assert b[115:127] == b"env1_sparse\0" and b[243] == 0
    assert np.frombuffer(b, "<f4", 5, 244).tolist() == p[0, 0].tolist()
    assert struct.unpack("<I", b[-4:])[0] == zlib.crc32(b[:-4])
    r, c, m = 3, 5, 9
    off = 244 + ((m * 49 + r * 7 + c) * 5) * 4
    assert np.array_equal(np.frombuffer(b, "<f4", 5, off), T.lookup(p, (c, r), m))


def test_zero_targets(tmp_path, env1):
    import dataclasses
    s = dataclasses.replace(env1, targets=[])
    path = str(tmp_path / "z.tbl")
    T.write_table(path, s, "airl", uniform(0))
    h, q = T.read_table(path, s, "airl")
    assert q.shape == (1, 49, 5) and h["targets"] == []


def test_table_path():
    assert T.table_path("env1_sparse", "human").endswith(
        os.path.join("data", "tables", "env1_sparse.human.tbl"))
    assert T.table_path("e", 1, root="x") == os.path.join("x", "e.airl.tbl")
    with pytest.raises(ValueError):
        T.table_path("e", "pi")


def test_writer_rejects_bad_arrays(tmp_path, env1):
    with pytest.raises(ValueError, match="shape"):
        T.write_table(str(tmp_path / "a.tbl"), env1, "human", uniform(3))
    p = uniform(4)
    p[3, 7, 2] = np.nan
    with pytest.raises(ValueError, match=r"at \(mask 3, cell 7, action 2\)"):
        T.write_table(str(tmp_path / "a.tbl"), env1, "human", p)
    p = uniform(4)
    p[1, 2] = 0.3
    with pytest.raises(ValueError, match=r"row \(mask 1, cell 2\) sums to 1.5"):
        T.write_table(str(tmp_path / "a.tbl"), env1, "human", p)
    with pytest.raises(ValueError):
        T.write_table(str(tmp_path / "a.tbl"), env1, "pistar", uniform(4))
    assert not os.path.exists(tmp_path / "a.tbl")


# ---- rejections, in the loader's order (FORMATS.md) -----------------------------------------

def test_cannot_open(tmp_path):
    p = str(tmp_path / "none.tbl")
    with pytest.raises(TableError) as ei:
        T.read_table(p)
    assert str(ei.value) == f"{p}: cannot open: No such file or directory"


@pytest.mark.parametrize("size", [0, 10, 247])
def test_truncated_header(tbl, tmp_path, size):
    b = open(tbl[0], "rb").read()[:size]
    rejected(b, tmp_path, f"truncated: {size} bytes (a table has at least 248)")


def test_truncated_body(tbl, tmp_path):
    b = open(tbl[0], "rb").read()
    rejected(b[:-1], tmp_path, f"truncated: {len(b) - 1} bytes, expected {len(b)}")
    rejected(b + b"\0", tmp_path, f"wrong size: {len(b) + 1} bytes, expected {len(b)}")


def test_bad_magic(tbl, tmp_path):
    b = bytearray(open(tbl[0], "rb").read())
    b[0] = ord("X")
    rejected(b, tmp_path, "bad magic (not a policy table)")


def test_wrong_version(tbl, tmp_path):
    b = bytearray(open(tbl[0], "rb").read())
    struct.pack_into("<I", b, 8, 2)
    rejected(fix_crc(b), tmp_path, "unsupported version 2 (expected 1)")


def test_bad_n_targets(tbl, tmp_path):
    b = bytearray(open(tbl[0], "rb").read())
    struct.pack_into("<I", b, 28, 9)
    rejected(b, tmp_path, "bad n_targets 9 (at most 8)")
    struct.pack_into("<I", b, 28, 3)
    rejected(b, tmp_path, "wrong size: 15928 bytes, expected 8088")


@pytest.mark.parametrize("offset", [100, 244, 5000, 15920, 15925])
def test_flipped_byte(tbl, tmp_path, offset):
    b = bytearray(open(tbl[0], "rb").read())
    b[offset] ^= 0x10
    rejected(b, tmp_path, "checksum mismatch (stored 0x")


def test_bad_grid_and_kind(tbl, tmp_path):
    b = bytearray(open(tbl[0], "rb").read())
    struct.pack_into("<I", b, 24, 4)
    rejected(fix_crc(b), tmp_path, "grid 7 x 7 with 4 actions, expected 7 x 7 with 5")
    b = bytearray(open(tbl[0], "rb").read())
    struct.pack_into("<I", b, 12, 2)
    rejected(fix_crc(b), tmp_path, "bad kind 2 (0 human, 1 airl)")


def test_wrong_kind(tbl, tmp_path, env1):
    rejected(open(tbl[0], "rb").read(), tmp_path, "wrong kind: table holds the human policy, "
             "expected airl", scn=env1, kind="airl")
    with pytest.raises(TableError, match="expected airl"):
        T.read_table(tbl[0], kind=1)


def test_corrupt_layout(tbl, tmp_path):
    for off, val in ((40, 2), (89, 7), (91, 2), (103, 0)):
        b = bytearray(open(tbl[0], "rb").read())
        b[off] = val
        rejected(fix_crc(b), tmp_path, "corrupt layout: the stored layout does not give the "
                 "stored hash 0x")
    b = bytearray(open(tbl[0], "rb").read())
    b[40] = 1  # a valid layout, but not the one hashed
    rejected(fix_crc(b), tmp_path, "corrupt layout")


def test_other_scenario(tbl, tmp_path, env2):
    msg = rejected(open(tbl[0], "rb").read(), tmp_path, "table is for scenario env1_sparse "
                   "(hash 0x086f0a297b695a88), not env2_grouped (hash 0x", scn=env2, kind="human")
    assert msg.endswith(f"(hash 0x{T.layout_hash(env2):016x})")


def test_bad_probability(tbl, tmp_path):
    b = bytearray(open(tbl[0], "rb").read())
    for val, txt in ((float("nan"), "nan"), (-0.5, "-0.5"), (1.5, "1.5"), (float("inf"), "inf")):
        c = bytearray(b)
        struct.pack_into("<f", c, 244 + ((2 * 49 + 30) * 5 + 3) * 4, val)
        rejected(fix_crc(c), tmp_path, f"bad probability {txt} at (mask 2, cell 30, action 3)")
    c = bytearray(b)
    struct.pack_into("<f", c, 244 + ((1 * 49 + 4) * 5 + 0) * 4, 0.0)
    m = rejected(fix_crc(c), tmp_path, "row (mask 1, cell 4) sums to ")
    assert m.endswith(", not 1 within 1e-4")
    # Rows are checked in order: a bad sum in an earlier row wins over a bad value later.
    struct.pack_into("<f", c, 244 + ((3 * 49) * 5) * 4, 2.0)
    rejected(fix_crc(c), tmp_path, "row (mask 1, cell 4)")


def test_row_sum_tolerance(tmp_path, env1):
    p = uniform(4)
    p[0, 0, 0] += 9e-5
    path = str(tmp_path / "ok.tbl")
    T.write_table(path, env1, "human", p)
    T.read_table(path, env1, "human")


# ---- heuristic tables and the committed fixtures -------------------------------------------

FIXTURES = [(s, k) for s in ("env1_sparse", "env2_grouped") for k in ("human", "airl")]
TEMPS = {"human": 0.05, "airl": 0.08}


@pytest.mark.parametrize("scn_name,kind", FIXTURES)
def test_fixture_tables(scn_name, kind, request):
    scn = request.getfixturevalue("env1" if scn_name == "env1_sparse" else "env2")
    path = os.path.join(FIXTURE_TABLES, f"{scn_name}.heur.{kind}.tbl")
    h, q = T.read_table(path, scn, kind)
    assert h["source"] == f"heuristic value iteration, softmax T={TEMPS[kind]:g}"
    # Rebuilt here they agree to float tolerance and in every argmax.
    env = mdp.Env.from_scenario(scn)
    p = heuristic.policy_probs(env, scn.params.gamma, TEMPS[kind])
    assert np.allclose(p, q, atol=1e-6)
    assert (p.argmax(axis=2) == q.argmax(axis=2)).all()


def test_greedy_paths(env1, env2):
    for scn, n_collect, steps in ((env1, 2, 14), (env2, 4, 18)):
        env = mdp.Env.from_scenario(scn)
        _, q = T.read_table(os.path.join(FIXTURE_TABLES, f"{scn.name}.heur.human.tbl"), scn)
        path, final, ret = heuristic.greedy_path(env, q, scn.human_start)
        assert final.done and final.pos == (6, 6) and final.t == steps
        assert bin(15 & ~final.remaining).count("1") == n_collect
        assert not any(mdp.next_cell(env, c, a) == c and a < 4 for c, a in path)
    # env1 takes both B targets (the paper's human prefers B).
    env = mdp.Env.from_scenario(env1)
    _, q = T.read_table(os.path.join(FIXTURE_TABLES, "env1_sparse.heur.human.tbl"), env1)
    assert heuristic.greedy_path(env, q, env1.human_start)[1].remaining == 0b1100


def test_value_iteration_is_exact(env1):
    env = mdp.Env.from_scenario(env1)
    q = heuristic.q_values(env, 0.999)
    # From next to F, stepping into F is worth exactly R_M.
    assert q[15, 6 * 7 + 5, mdp.EAST] == -0.1
    # Bellman: every Q is its reward plus the discounted best next Q (F absorbing).
    nm, ni, rw, term = heuristic.transitions(env)
    v = q.max(axis=2)
    assert np.allclose(q, rw + 0.999 * np.where(term, 0.0, v[nm, ni]), atol=1e-9)
    # Stochastic rollouts of a cool softmax reach F and collect.
    p = heuristic.policy_probs(env, 0.999, 0.05)
    from armchair_offline.rng import Rng
    g = Rng(7)
    done_at_f = 0
    for _ in range(100):
        s = mdp.reset(env, env1.human_start)
        while not s.done:
            s, _ = mdp.step(env, s, g.sample(p[s.remaining, s.pos[1] * 7 + s.pos[0]]))
        done_at_f += s.pos == (6, 6)
    assert done_at_f >= 95


def test_heuristic_cli(tmp_path):
    out = str(tmp_path / "e.tbl")
    r = run_module("armchair_offline.heuristic", os.path.join(SCENARIO_DIR, "env2_grouped.scn"),
                   "--out", out, "--kind", "airl", "--temperature", "0.2")
    assert r.returncode == 0, r.stderr
    assert "greedy path:" in r.stdout and "-> F in 18 steps" in r.stdout
    assert T.read_table(out, kind="airl")[0]["source"].endswith("T=0.2")
    bad = tmp_path / "bad.scn"
    bad.write_text("map:\n")
    r = run_module("armchair_offline.heuristic", str(bad), "--out", out)
    assert r.returncode == 1 and r.stderr == f"{bad}:1: map: only 0 of 7 rows before end of file\n"
    r = run_module("armchair_offline.heuristic", str(bad), "--out", out, "--temperature", "0")
    assert r.returncode == 2 and "Traceback" not in r.stderr


# ---- differential check against core/policy_table.c ----------------------------------------

def test_same_verdicts_as_c(c_core, tmp_path, env1, env2):
    """300 damaged tables, loaded with no expectation, as env1 human and as env2 airl: the
    C loader and read_table give the same verdict and the same message."""
    import random
    import subprocess
    from conftest import esc
    rnd = random.Random(7)
    good = bytearray(T.encode_table(env1, "human", random_probs(4, 1), "fuzz"))
    paths = []
    for n in range(300):
        b = bytearray(good)
        k = n % 9
        if k == 0:
            b = b[:rnd.randint(0, len(b) + 8)] if rnd.random() < 0.8 else b + b"\0" * 3
        elif k == 1:
            b[rnd.randrange(len(b))] ^= 1 << rnd.randrange(8)
        elif k == 2:
            b[rnd.randrange(244)] = rnd.randrange(256)
            fix_crc(b)
        elif k == 3:
            struct.pack_into("<I", b, rnd.choice([8, 12, 16, 20, 24, 28]),
                             rnd.choice([0, 1, 2, 5, 7, 8, 9, 255]))
            fix_crc(b)
        elif k in (4, 5):
            for _ in range(1 + k % 2):
                off = 244 + 4 * rnd.randrange((len(b) - 248) // 4)
                struct.pack_into("<f", b, off, rnd.choice(
                    [float("nan"), -float("nan"), float("inf"), -0.5, 1.5, 0.0, 1.0, 0.3, -0.0,
                     rnd.random()]))
            fix_crc(b)
        elif k == 6:
            b[115:179] = (b"x" * rnd.randint(60, 64)).ljust(64, b"\0")
            fix_crc(b)
        elif k == 7:
            b[rnd.randrange(40, 115)] = rnd.choice([0, 1, 2, 6, 7, 0xFF])
            fix_crc(b)
        else:
            nt = rnd.choice([0, 1, 3, 8])
            struct.pack_into("<I", b, 28, nt)
            b = b[:244] + b"\0" * ((1 << nt) * 980) + b"\0" * 4
            fix_crc(b)
        p = str(tmp_path / f"t{n:03d}.tbl")
        with open(p, "wb") as f:
            f.write(bytes(b))
        paths.append(p)
    for scn_path, kind, scn in (("-", -1, None),
                                (os.path.join(SCENARIO_DIR, "env1_sparse.scn"), 0, env1),
                                (os.path.join(SCENARIO_DIR, "env2_grouped.scn"), 1, env2)):
        r = subprocess.run([c_core, "tbl", scn_path, str(kind), *paths], capture_output=True,
                           timeout=120)
        c_lines = r.stdout.decode("latin-1").splitlines()
        assert len(c_lines) == len(paths), r.stderr
        diffs = []
        for p, c in zip(paths, c_lines):
            try:
                h, _ = T.read_table(p, scn, None if kind < 0 else kind)
                q = (f"OK {h['n_targets']} {h['layout_hash']:016x} "
                     f"{esc(h['scenario_name'])}|{esc(h['source'])}")
            except TableError as e:
                q = "ERR " + esc(str(e))
            if q != c:
                diffs.append((p, c, q))
        assert not diffs, "\n".join(f"{p}\n  C : {c}\n  py: {q}" for p, c, q in diffs[:5])
