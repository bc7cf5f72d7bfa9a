"""Scenario parser twin of core/scenario.c (FORMATS.md "Scenario files")."""

import glob
import os
import re

import numpy as np
import pytest

from conftest import FIXTURE_SCENARIOS, SCENARIO_DIR, run_module
from armchair_offline import scenario as S
from armchair_offline.scenario import ScenarioError

ROWS = [". . . . B . F",
        ". . . . O . .",
        ". B . . O . .",
        ". . . . . . .",
        "2 . O A . . .",
        ". . O . . . A",
        "H . 1 . . . ."]


def mk(before=("name = t",), rows=ROWS, after=()):
    return "\n".join(list(before) + ["map:"] + list(rows) + list(after)) + "\n"


def rows_with(r_from_top, text):
    rows = list(ROWS)
    rows[r_from_top] = text
    return rows


def reject(text, line, substring, path="case.scn"):
    with pytest.raises(ScenarioError) as ei:
        S.parse(text, path)
    msg = str(ei.value)
    prefix = f"{path}:{line}: " if line is not None else f"{path}: "
    assert msg.startswith(prefix), msg
    assert substring in msg, msg
    return msg


# ---- the paper's two environments ----------------------------------------------------------

def test_env1_content(env1):
    s = env1
    assert s.name == "env1_sparse"
    assert s.targets == [(1, 4, 6), (1, 1, 4), (0, 3, 2), (0, 6, 1)]
    assert s.terminal == (6, 6) and s.human_start == (0, 0)
    assert s.robot_starts == [(2, 0), (0, 2)]
    obs = {(c, r) for r in range(7) for c in range(7) if s.obstacle[r, c]}
    assert obs == {(2, 1), (2, 2), (4, 4), (4, 5)}
    assert s.obstacle.dtype == np.uint8 and s.obstacle.shape == (7, 7)
    assert s.params == S.Params()


def test_env2_content(env2):
    s = env2
    assert s.name == "env2_grouped"
    assert s.targets == [(1, 2, 4), (1, 3, 4), (0, 2, 3), (0, 3, 3)]
    assert s.terminal == (6, 6) and s.human_start == (0, 0)
    assert s.robot_starts == [(2, 0), (0, 2)]
    obs = {(c, r) for r in range(7) for c in range(7) if s.obstacle[r, c]}
    assert obs == {(2, 1), (2, 2), (4, 4), (4, 5)}


def test_layout_hash():
    assert S.fnv1a64(b"") == 0xCBF29CE484222325
    assert S.fnv1a64(b"a") == 0xAF63DC4C8601EC8C
    s = S.parse(mk(), "x.scn")
    b = S.layout_bytes(s)
    assert len(b) == 2 + 49 + 3 + 3 * 4 and b[:2] == bytes([7, 7])
    assert S.layout_hash(s) == S.fnv1a64(b)
    # Starts and parameters do not enter; targets and obstacles do.
    moved = S.parse(mk(before=("name = t", "gamma = 0.5"),
                       rows=rows_with(6, ". H . . . 1 .")), "x.scn")
    assert S.layout_hash(moved) == S.layout_hash(s)
    assert S.layout_hash(S.parse(mk(after=("obstacle = 6 3",)), "x.scn")) != S.layout_hash(s)
    assert S.layout_hash(S.parse(mk(after=("target = A 6 3",)), "x.scn")) != S.layout_hash(s)


# ---- accepted files ------------------------------------------------------------------------

def test_defaults_name_and_formatting():
    text = ("# comment line\n\n  \t \nmap:   # the map\n" + "\n".join(
        "\t".join(r.split()) for r in ROWS) + "\n  substeps\t=  +5 # five\n")
    s = S.parse(text, "some/dir/my.case.scn")
    assert s.name == "my.case"
    assert s.params.substeps == 5 and isinstance(s.params.substeps, int)
    assert S.parse(mk(before=()), "noext").name == "noext"


def test_crlf_and_no_final_newline():
    text = mk().replace("\n", "\r\n").rstrip("\r\n")
    s = S.parse(text.encode(), "a.scn")
    assert s.targets == S.parse(mk(), "a.scn").targets


def test_keys_after_map_target_and_obstacle_lines():
    s = S.parse(mk(after=("target = A 6 3", "target\t=\tB  0 6", "obstacle = 5 0",
                          "obstacle = 2 1", "obstacle = 5 0", "gamma = 1", "gamma_u = -0",
                          "reward_move = -.5e+0", "sample_period_s = 10.")), "a.scn")
    assert s.targets[4:] == [(0, 6, 3), (1, 0, 6)]
    assert s.obstacle[0, 5] == 1 and s.obstacle[1, 2] == 1
    assert s.params.gamma == 1.0 and s.params.reward_move == -0.5
    assert s.params.sample_period_s == 10.0


def test_no_robots_and_touching_safety_region():
    rows = rows_with(6, "H . . . . . .")
    rows = [r.replace("2", ".") for r in rows]
    assert S.parse(mk(rows=rows), "a.scn").robot_starts == []
    # Robot size 1, human 1 x 1: the region's edge is 2 cells away; touching is allowed.
    s = S.parse(mk(before=("robot_size_m = 1", "human_size_x_m = 1", "human_size_y_m = 1")),
                "a.scn")
    assert s.robot_starts[0] == (2, 0)


def test_target_on_human_or_robot_start_is_allowed():
    s = S.parse(mk(after=("target = B 0 0", "target = A 2 0")), "a.scn")
    assert s.targets[-2:] == [(1, 0, 0), (0, 2, 0)]


def test_eight_targets_ok():
    extra = [f"target = A {c} 3" for c in range(4)]
    assert len(S.parse(mk(after=extra), "a.scn").targets) == 8


# ---- rejected files (inline cases; the shared fixtures are below) --------------------------

CASES = [
    # (id, text, line, substring)
    ("empty", "", 1, "no 'map:' line"),
    ("no_map", "name = x\n\n# c\n", 3, "no 'map:' line"),
    ("second_map", mk(after=["map:"] + ROWS), 10, "second 'map:' (first on line 2)"),
    ("rows_missing", "name = t\nmap:\n" + "\n".join(ROWS[:3]) + "\n", 2,
     "map: only 3 of 7 rows before end of file"),
    ("ragged", mk(rows=rows_with(1, ". . . . O .")), 4, "map row 2: expected 7 cells, got 6"),
    ("ragged_long", mk(rows=rows_with(6, "H . 1 . . . . .")), 9,
     "map row 7: expected 7 cells, got 8"),
    ("blank_in_map", mk(rows=rows_with(3, "")), 6, "map row 4: expected 7 cells, got 0"),
    ("comment_in_map", mk(rows=rows_with(0, ". . . . B . F # c")), 3,
     "map row 1: expected 7 cells, got 9"),
    ("unknown_char", mk(rows=rows_with(2, ". B . . O . X")), 5,
     "map row 3: unknown map character 'X'"),
    ("robot_zero", mk(rows=rows_with(3, ". . 0 . . . .")), 6, "unknown map character '0'"),
    ("control_char", mk(rows=rows_with(3, ". . \x01 . . . .")), 6,
     "map row 4: unknown map character 0x01"),
    ("cr_inside", mk(rows=rows_with(3, ". . \r . . . .")), 6, "unknown map character 0x0d"),
    ("no_H", mk(rows=rows_with(6, ". . 1 . . . .")), 2, "map has no H (human start)"),
    ("two_H", mk(rows=rows_with(3, ". . . H . . .")), 2, "map has 2 H, expected one"),
    ("no_F", mk(rows=rows_with(0, ". . . . B . .")), 2, "map has no F (terminal)"),
    ("two_F", mk(rows=rows_with(3, "F . . . . . F")), 2, "map has 3 F, expected one"),
    ("robot_twice", mk(rows=rows_with(3, ". . . 2 . 1 1")), 2, "robot 1 appears twice in the map"),
    ("robot_missing", mk(rows=rows_with(6, "H . 3 . . . .")), 2,
     "robot digits must be 1..n: robot 1 is missing"),
    ("too_many_map", mk(rows=rows_with(3, "A A A A A . .")), 8, "more than 8 targets"),
    ("too_many_lines", mk(after=[f"target = A {c} 3" for c in range(5)]), 14,
     "more than 8 targets"),
    ("target_on_obstacle", mk(after=["target = A 2 1"]), 10,
     "target at (2, 1) lies on an obstacle"),
    ("target_on_F", mk(after=["target = B 6 6"]), 10, "target at (6, 6) lies on the terminal F"),
    ("two_targets", mk(after=["target = A 5 5", "target = B 6 1"]), 11, "two targets at (6, 1)"),
    ("obstacle_on_H", mk(after=["obstacle = 0 0"]), 10,
     "obstacle at (0, 0) lies on the human start H"),
    ("obstacle_on_F", mk(after=["obstacle = 6 6"]), 10, "obstacle at (6, 6) lies on the terminal F"),
    ("obstacle_on_robot", mk(after=["obstacle = 0 2"]), 10,
     "obstacle at (0, 2) lies on robot 2's start"),
    ("obstacle_on_target", mk(after=["obstacle = 3 2"]), 10, "obstacle at (3, 2) lies on a target"),
    ("obstacle_on_line_target", mk(after=["obstacle = 5 5", "obstacle = 6 3", "target = A 6 3"]),
     11, "obstacle at (6, 3) lies on a target"),
    ("unknown_key", mk(after=["speed = 3"]), 10, "unknown key 'speed'"),
    ("bad_key", mk(before=["Name = t"]), 1, "bad key 'Name'"),
    ("empty_key", mk(after=[" = 3"]), 10, "bad key ''"),
    ("duplicate_key", mk(after=["gamma = 0.9", "gamma = 0.9"]), 11,
     "duplicate key 'gamma' (first on line 10)"),
    ("duplicate_name", mk(before=["name = a", "name = a"]), 2,
     "duplicate key 'name' (first on line 1)"),
    ("syntax", mk(after=["hello"]), 10, "expected 'key = value' or 'map:'"),
    ("map_colon_space", mk(before=["name = t", "map :"]), 2, "expected 'key = value' or 'map:'"),
    ("int_real", mk(after=["substeps = 1.5"]), 10, "substeps: bad number '1.5' (expected an integer)"),
    ("int_hex", mk(after=["max_steps = 0x10"]), 10, "(expected an integer)"),
    ("int_empty", mk(after=["max_steps ="]), 10, "max_steps: bad number '' (expected an integer)"),
    ("int_overflow", mk(after=["substeps = 2147483648"]), 10,
     "substeps: integer '2147483648' does not fit in 32 bits"),
    ("int_range", mk(after=["substeps = 0"]), 10, "substeps: '0' out of range 1..100"),
    ("horizon_range", mk(after=["horizon_max = 41"]), 10, "horizon_max: '41' out of range 1..40"),
    ("real_word", mk(after=["gamma = abc"]), 10, "gamma: bad number 'abc' (expected a real)"),
    ("real_inf", mk(after=["gamma = inf"]), 10, "(expected a real)"),
    ("real_nan", mk(after=["reward_a = nan"]), 10, "(expected a real)"),
    ("real_underscore", mk(after=["reward_a = 1_0"]), 10, "(expected a real)"),
    ("real_junk", mk(after=["reward_a = 1.0x"]), 10, "(expected a real)"),
    ("real_exp_only", mk(after=["reward_a = 1e"]), 10, "(expected a real)"),
    ("real_dot", mk(after=["reward_a = ."]), 10, "(expected a real)"),
    ("real_not_finite", mk(after=["reward_fail = -1e999"]), 10,
     "reward_fail: number '-1e999' is not finite"),
    ("real_range_open", mk(after=["gamma = 0"]), 10, "gamma: '0' out of range (0, 1]"),
    ("real_range_hi", mk(after=["gamma = 1.0000001"]), 10, "out of range (0, 1]"),
    ("real_range_closed", mk(after=["gamma_u = -1e-9"]), 10, "gamma_u: '-1e-9' out of range [0, 100]"),
    ("bad_name", mk(before=["name = a b"]), 1, "name: bad name 'a b' (expected [A-Za-z0-9_.-]{1,63})"),
    ("long_name", mk(before=["name = " + "x" * 64]), 1, "bad name"),
    ("bad_target_type", mk(after=["target = C 1 1"]), 10,
     "target: bad value 'C 1 1' (expected 'A|B c r' with 0 <= c,r <= 6)"),
    ("bad_target_range", mk(after=["target = A 7 1"]), 10, "target: bad value 'A 7 1'"),
    ("bad_target_words", mk(after=["target = A 1 1 1"]), 10, "target: bad value"),
    ("bad_target_real", mk(after=["target = A 1.0 1"]), 10, "target: bad value"),
    ("bad_obstacle", mk(after=["obstacle = 1"]), 10,
     "obstacle: bad value '1' (expected 'c r' with 0 <= c,r <= 6)"),
    ("bad_obstacle_neg", mk(after=["obstacle = -1 3"]), 10, "obstacle: bad value '-1 3'"),
    ("robot_adjacent", mk(rows=rows_with(6, "H 1 . . . . .")), 9,
     "robot 1 at (1, 0) starts inside the human's safety region"),
    ("robot_diagonal", mk(rows=[r.replace("2 . O A", ". . O A")
                                for r in rows_with(5, ". 2 O . . . A")]),
     8, "robot 2 at (1, 1) starts inside the human's safety region"),
    ("line_too_long", mk(after=["# " + "x" * 1023]), 10, "line too long (more than 1024 characters)"),
    ("bad_line_stops_parse", mk(after=["gamma = x", "speed = 1"]), 10, "gamma: bad number"),
]


@pytest.mark.parametrize("text,line,substring", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_rejected(text, line, substring):
    reject(text, line, substring)


def test_line_of_exactly_1024_is_ok():
    S.parse(mk(after=["#" + "x" * 1023 + "\r"]), "a.scn")


def test_latin1_byte_in_map_and_comment():
    text = mk().encode()
    S.parse(text.replace(b"name = t", b"name = t # caf\xe9"), "a.scn")
    bad = text.replace(b". . . . . . .", b". . . \xe9 . . .", 1)
    reject(bad, 6, "map row 4: unknown map character 0xe9")
    # A str is taken as its UTF-8 bytes: one non-ASCII character is two cells.
    reject(mk(rows=rows_with(3, ". . . é . . .")), 6, "map row 4: expected 7 cells, got 8")


def test_default_name_errors():
    reject(mk(before=()), 8, "default name '' (from the file name) is not valid; set 'name ='",
           path="dir/.scn")
    reject(mk(before=()), 8, "default name 'a b'", path="dir/a b.scn")
    reject(mk(before=()), 8, "default name '<text>'", path="<text>")
    assert S.parse(mk(before=()), "d.x/e.f.g").name == "e.f"


def test_first_error_wins():
    # A bad line before the map stops the parse before the map's own problems.
    reject(mk(before=["speed = 1"], rows=rows_with(0, "")), 1, "unknown key 'speed'")
    # Whole-file order: missing rows before anything else.
    reject("map:\nH . . . . . .\n", 1, "map: only 1 of 7 rows")
    # H before F before robots before targets.
    rows = rows_with(6, ". . 1 1 . . .")
    rows[0] = ". . . . B . ."
    reject(mk(rows=rows), 2, "map has no H")
    # Target checks (target order) come before obstacle lines, then the safety region.
    reject(mk(after=["obstacle = 0 0", "target = A 2 2"], rows=rows_with(6, "H 1 . . . . .")),
           11, "target at (2, 2) lies on an obstacle")
    reject(mk(after=["obstacle = 0 0"], rows=rows_with(6, "H 1 . . . . .")), 10,
           "lies on the human start H")


def test_cannot_open(tmp_path):
    p = str(tmp_path / "missing.scn")
    with pytest.raises(ScenarioError) as ei:
        S.load(p)
    assert str(ei.value) == f"{p}: cannot open: No such file or directory"
    with pytest.raises(ScenarioError) as ei:
        S.load(str(tmp_path))
    assert "cannot open: Is a directory" in str(ei.value)


def test_params_validate():
    assert S.params_validate(S.Params()) is None
    p = S.Params(gamma=1.5)
    assert S.params_validate(p) == "gamma: 1.5 out of range (0, 1]"
    assert "substeps: 0 out of range 1..100" == S.params_validate(S.Params(substeps=0))
    assert "reward_a" in S.params_validate(S.Params(reward_a=float("nan")))


# ---- the shared fixtures (tests/data/scenarios) --------------------------------------------

def _fixtures(prefix):
    return sorted(glob.glob(os.path.join(FIXTURE_SCENARIOS, prefix + "*.scn")))


_EXPECT = re.compile(r"#\s*expect:\s*(-|[0-9]+)\s*:\s?(.*?)\s*$")


@pytest.mark.parametrize("path", _fixtures("bad_") or [None],
                         ids=lambda p: os.path.basename(p) if p else "missing")
def test_bad_fixture(path):
    if path is None:
        pytest.skip("tests/data/scenarios/bad_*.scn not there yet")
    with open(path, "rb") as f:
        first = f.readline().decode("latin-1").rstrip("\r\n")
    m = _EXPECT.match(first)
    assert m, f"{path}:1: first line must be '# expect: LINE: SUBSTRING', got {first!r}"
    line, substring = m.group(1), m.group(2)
    with pytest.raises(ScenarioError) as ei:
        S.load(path)
    msg = str(ei.value)
    prefix = f"{path}: " if line == "-" else f"{path}:{line}: "
    assert msg.startswith(prefix), msg
    assert substring in msg, msg


@pytest.mark.parametrize("path", _fixtures("good_") or [None],
                         ids=lambda p: os.path.basename(p) if p else "missing")
def test_good_fixture(path):
    if path is None:
        pytest.skip("tests/data/scenarios/good_*.scn not there yet")
    s = S.load(path)
    assert 0 <= s.n_targets <= 8


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(SCENARIO_DIR, "*.scn"))),
                         ids=os.path.basename)
def test_shipped_scenarios_parse(path):
    S.load(path)


# ---- CLI -----------------------------------------------------------------------------------

def test_cli(tmp_path):
    bad = tmp_path / "bad.scn"
    bad.write_text(mk(after=["speed = 3"]))
    r = run_module("armchair_offline.scenario", "scenarios/env1_sparse.scn")
    assert r.returncode == 0, r.stderr
    assert re.fullmatch(r"scenarios/env1_sparse\.scn: ok \(4 targets, 2 robots, "
                        r"hash 0x[0-9a-f]{16}\)\n", r.stdout)
    r = run_module("armchair_offline.scenario", "scenarios/env2_grouped.scn", str(bad))
    assert r.returncode == 1
    assert r.stdout.startswith("scenarios/env2_grouped.scn: ok")
    assert r.stderr == f"{bad}:10: unknown key 'speed'\n"
    assert "Traceback" not in r.stderr


# ---- differential check against core/scenario.c --------------------------------------------

def _py_verdict(path):
    from conftest import esc
    try:
        s = S.load(path)
    except ScenarioError as e:
        return "ERR " + esc(str(e))
    p = s.params
    out = f"OK {s.name} {s.n_targets} {s.n_robots} {S.layout_hash(s):016x}"
    out += "".join(f" {t},{c},{r}" for t, c, r in s.targets)
    out += "".join(f" R{c},{r}" for c, r in s.robot_starts)
    out += f" H{s.human_start[0]},{s.human_start[1]} F{s.terminal[0]},{s.terminal[1]} P"
    vals = [getattr(p, k) for k in S.PARAM_SPECS]
    out += ",".join(str(v) if isinstance(v, int) else "%.17g" % v for v in vals)
    return out


_KEYS = list(S.KEYS) + ["speed", "Name", "", "map", "_x"]
_VALS = ["0", "1", "-1", "0.5", "1e3", "1e999", ".5", "5.", "+3", "2147483648", "-2147483649",
         "abc", "", "A 1 1", "B 6 6", "A 2 1", "3 3", "0 0", "6 6", "1 1 1", "inf", "nan",
         "0x10", "1_0", "A\t3\t3", "00000000000000000005", "1e-400", "-0", "10", "40", "41",
         "a.b", "x" * 70]
_CHARS = list(".OABFH0123456789# \t=\r-+eE.x:") + ["\x00", "\xe9", "\x7f"]


def _mutate(rnd, data: bytes, n_mut: int) -> bytes:
    lines = data.decode("latin-1").split("\n")
    for _ in range(rnd.randint(1, n_mut)):
        k = rnd.randint(0, 9)
        i = rnd.randrange(len(lines)) if lines else 0
        if k == 0 and lines:
            del lines[i]
        elif k == 1 and lines:
            lines.insert(i, lines[i])
        elif k == 2:
            lines.insert(i, f"{rnd.choice(_KEYS)} = {rnd.choice(_VALS)}")
        elif k == 3:
            lines.insert(i, rnd.choice(["map:", " map: # x", "", "# c", "hello", ". . . . . . .",
                                        "H . . . . . F"]))
        elif k in (4, 5, 6) and lines and lines[i]:
            j = rnd.randrange(len(lines[i]))
            lines[i] = lines[i][:j] + rnd.choice(_CHARS) + lines[i][j + 1:]
        elif k == 7 and lines:
            j = rnd.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif k == 8:
            lines = lines[:rnd.randint(0, len(lines))]
        elif k == 9 and lines:
            lines[i] += "\r"
    out = "\n".join(lines)
    if rnd.random() < 0.2:
        out = out.rstrip("\n")
    return out.encode("latin-1")


def test_same_verdicts_as_c(c_core, tmp_path):
    """Every shared fixture and 600 mutated files: same accept/reject, message, line, and for
    accepted files the same scenario (targets, robots, starts, parameters, hash)."""
    import random
    import subprocess
    rnd = random.Random(20240601)
    seeds = sorted(glob.glob(os.path.join(FIXTURE_SCENARIOS, "*.scn")) +
                   glob.glob(os.path.join(SCENARIO_DIR, "*.scn")))
    paths = list(seeds)
    blobs = [open(p, "rb").read() for p in seeds]
    for n in range(600):
        p = str(tmp_path / f"m{n:04d}.scn")
        with open(p, "wb") as f:
            f.write(_mutate(rnd, rnd.choice(blobs), 1 if n < 400 else 4))
        paths.append(p)
    r = subprocess.run([c_core, "scn", *paths], capture_output=True, timeout=120)
    c_lines = r.stdout.decode("latin-1").splitlines()
    assert len(c_lines) == len(paths), r.stderr
    diffs = [(p, c, q) for p, c in zip(paths, c_lines) if c != (q := _py_verdict(p))]
    accepted = sum(c.startswith("OK") for c in c_lines)
    assert accepted >= 20
    assert not diffs, "\n".join(f"{p}\n  C : {c}\n  py: {q}" for p, c, q in diffs[:5])
