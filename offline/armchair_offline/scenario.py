"""Scenario files (docs/FORMATS.md "Scenario files"): parse, validate, layout hash.

The Python twin of core/scenario.c: it accepts and rejects exactly the same files, with the
same line numbers. Errors are ScenarioError, whose str() is "PATH:LINE: what is wrong"
("PATH: cannot open: <strerror>" for an unreadable file).

CLI: python -m armchair_offline.scenario FILE...
    prints "FILE: ok (n targets, m robots, hash 0x...)" per good file; an error goes to
    stderr and the exit status is 1.
"""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

GRID = 7
N_CELLS = 49
MAX_TARGETS = 8
MAX_ROBOTS = 9
TARGET_A = 0
TARGET_B = 1

FNV_OFFSET = 0xCBF29CE484222325
FNV_PRIME = 0x100000001B3
MASK64 = (1 << 64) - 1

_REAL_RE = re.compile(r"[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?")
_INT_RE = re.compile(r"[+-]?[0-9]+")
_KEY_RE = re.compile(r"[a-z_][a-z0-9_]*")
_NAME_RE = re.compile(r"[A-Za-z0-9_.\-]{1,63}")
_WS = " \t"


class ScenarioError(Exception):
    """A rejected scenario file; str() is "PATH:LINE: what is wrong"."""

    def __init__(self, path: str, line: Optional[int], msg: str):
        self.path = path
        self.line = line
        self.msg = msg
        if line is None:
            super().__init__(f"{path}: {msg}")
        else:
            super().__init__(f"{path}:{line}: {msg}")

    def as_bytes(self) -> bytes:
        """The message as the C parser prints it: bytes of the file verbatim (the message
        text holds them as latin-1 characters), the path as the OS spells it."""
        head = os.fsencode(self.path) + (b": " if self.line is None else b":%d: " % self.line)
        try:
            return head + self.msg.encode("latin-1")
        except UnicodeEncodeError:
            return head + self.msg.encode("utf-8", errors="surrogateescape")


@dataclass
class Params:
    """Numeric parameters; names and defaults are the scenario keys of FORMATS.md."""

    sample_period_s: float = 1.0
    substeps: int = 10
    max_steps: int = 30
    horizon_max: int = 30
    reward_a: float = 0.5
    reward_b: float = 1.0
    reward_collision: float = -1.0
    reward_move: float = -0.1
    reward_fail: float = -20.0
    gamma: float = 0.999
    robot_size_m: float = 0.5
    human_size_x_m: float = 0.41
    human_size_y_m: float = 0.29
    v_max_mps: float = 2.5
    a_max_mps2: float = 5.0
    comm_radius_m: float = 4.0
    gamma_u: float = 0.01
    gamma_t: float = 5.0


# key -> (kind, lo, hi, lo_open, hi_open); kind 'real' or 'int'; None bound = unbounded
# (a real still has to be finite).
PARAM_SPECS = {
    "sample_period_s": ("real", 0.0, 10.0, True, False),
    "substeps": ("int", 1, 100, False, False),
    "max_steps": ("int", 1, 1000, False, False),
    "horizon_max": ("int", 1, 40, False, False),
    "reward_a": ("real", None, None, False, False),
    "reward_b": ("real", None, None, False, False),
    "reward_collision": ("real", None, None, False, False),
    "reward_move": ("real", None, None, False, False),
    "reward_fail": ("real", None, None, False, False),
    "gamma": ("real", 0.0, 1.0, True, False),
    "robot_size_m": ("real", 0.0, 1.0, True, False),
    "human_size_x_m": ("real", 0.0, 1.0, True, False),
    "human_size_y_m": ("real", 0.0, 1.0, True, False),
    "v_max_mps": ("real", 0.0, 10.0, True, False),
    "a_max_mps2": ("real", 0.0, 50.0, True, False),
    "comm_radius_m": ("real", 0.0, 20.0, True, False),
    "gamma_u": ("real", 0.0, 100.0, False, False),
    "gamma_t": ("real", 0.0, 1000.0, False, False),
}
KEYS = ("name",) + tuple(PARAM_SPECS) + ("target", "obstacle")


@dataclass
class Scenario:
    name: str
    params: Params
    obstacle: np.ndarray  # (7, 7) uint8, [r][c], 1 = obstacle
    terminal: Tuple[int, int]  # (c, r)
    human_start: Tuple[int, int]  # (c, r)
    targets: List[Tuple[int, int, int]] = field(default_factory=list)  # (type, c, r)
    robot_starts: List[Tuple[int, int]] = field(default_factory=list)  # (c, r), robot 1 first
    path: str = ""

    @property
    def n_targets(self) -> int:
        return len(self.targets)

    @property
    def n_robots(self) -> int:
        return len(self.robot_starts)

    def target_at(self, c: int, r: int) -> int:
        """Index of the target on cell (c, r), or -1."""
        for e, (_, tc, tr) in enumerate(self.targets):
            if (tc, tr) == (c, r):
                return e
        return -1


RANGE_TEXT = {
    "sample_period_s": "(0, 10]", "substeps": "1..100", "max_steps": "1..1000",
    "horizon_max": "1..40", "gamma": "(0, 1]", "robot_size_m": "(0, 1]",
    "human_size_x_m": "(0, 1]", "human_size_y_m": "(0, 1]", "v_max_mps": "(0, 10]",
    "a_max_mps2": "(0, 50]", "comm_radius_m": "(0, 20]", "gamma_u": "[0, 100]",
    "gamma_t": "[0, 1000]",
}
MAX_LINE = 1024


def _in_range(v, lo, hi, lo_open, hi_open) -> bool:
    if lo is not None and not (v > lo if lo_open else v >= lo):
        return False
    if hi is not None and not (v < hi if hi_open else v <= hi):
        return False
    return True


def parse_real(text: str) -> Optional[float]:
    """A real of FORMATS.md, or None when text is not one (or not finite)."""
    if not _REAL_RE.fullmatch(text):
        return None
    v = float(text)
    if not math.isfinite(v):
        return None
    return v


def parse_int32(text: str) -> Optional[int]:
    """An integer of FORMATS.md that fits in 32 bits, or None."""
    if not _INT_RE.fullmatch(text):
        return None
    digits = text.lstrip("+-").lstrip("0")
    if len(digits) > 11:
        return None
    v = int(text)
    if v < -(1 << 31) or v > (1 << 31) - 1:
        return None
    return v


def params_validate(p: Params) -> Optional[str]:
    """First out-of-range field of p as a message, or None (the C arm_params_validate)."""
    for key, (kind, lo, hi, lo_open, hi_open) in PARAM_SPECS.items():
        v = getattr(p, key)
        if kind == "int":
            if not _in_range(v, lo, hi, lo_open, hi_open):
                return f"{key}: {v} out of range {RANGE_TEXT[key]}"
        elif not math.isfinite(v) or not _in_range(v, lo, hi, lo_open, hi_open):
            return f"{key}: {v:g} out of range {RANGE_TEXT.get(key, '(finite)')}"
    return None


def _split_lines(text: str) -> List[str]:
    """Lines as C feeds them: split at '\n', no extra line after a final '\n'."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def _q(text: str) -> str:
    """Offending text as C prints it with %.*s (it stops at a NUL byte)."""
    return text.split("\0", 1)[0]


def _grid_coord(word: str) -> Optional[int]:
    v = parse_int32(word)
    if v is None or not 0 <= v < GRID:
        return None
    return v


def _words(value: str) -> List[str]:
    return [w for w in re.split(r"[ \t]+", value) if w != ""]


def parse(text, path: str = "<text>") -> Scenario:
    """Parse scenario text (bytes, or str taken as its UTF-8 bytes); path names it in errors
    and gives the default name. Mirrors core/scenario.c step by step (FORMATS.md order)."""
    if isinstance(text, str):
        text = text.encode("utf-8")
    text = bytes(text).decode("latin-1")  # one character per byte, as in C
    lines = _split_lines(text)
    last_line = max(len(lines), 1)

    def fail(line, msg):
        raise ScenarioError(path, line, msg)

    params = Params()
    name = None
    key_line = {}
    map_line = 0
    rows = []  # (line, cells)
    map_obstacle = np.zeros((GRID, GRID), dtype=np.uint8)
    map_targets = []  # (type, c, r, line)
    line_targets = []  # (type, c, r, line)
    obstacle_lines = []  # (c, r, line) in file order
    h_cells, f_cells = [], []
    robots = {}  # digit -> [(c, r, line)]

    for idx, line in enumerate(lines):
        lineno = idx + 1
        if line.endswith("\r"):
            line = line[:-1]
        if len(line) > MAX_LINE:
            fail(lineno, f"line too long (more than {MAX_LINE} characters)")
        if map_line and len(rows) < GRID:
            row_n = len(rows) + 1
            r = GRID - 1 - len(rows)
            cells = "".join(ch for ch in line if ch not in _WS)
            if len(cells) != GRID:
                fail(lineno, f"map row {row_n}: expected 7 cells, got {len(cells)}")
            for c, ch in enumerate(cells):
                if ch == ".":
                    pass
                elif ch == "O":
                    map_obstacle[r, c] = 1
                elif ch in "AB":
                    map_targets.append((TARGET_A if ch == "A" else TARGET_B, c, r, lineno))
                elif ch == "F":
                    f_cells.append((c, r))
                elif ch == "H":
                    h_cells.append((c, r))
                elif "1" <= ch <= "9":
                    robots.setdefault(int(ch), []).append((c, r, lineno))
                elif 0x21 <= ord(ch) <= 0x7E:
                    fail(lineno, f"map row {row_n}: unknown map character '{ch}'")
                else:
                    fail(lineno, f"map row {row_n}: unknown map character 0x{ord(ch):02x}")
            rows.append((lineno, cells))
            continue
        body = line.split("#", 1)[0].strip(_WS)
        if body == "":
            continue
        if body == "map:":
            if map_line:
                fail(lineno, f"second 'map:' (first on line {map_line})")
            map_line = lineno
            continue
        eq = body.find("=")
        if eq < 0:
            fail(lineno, "expected 'key = value' or 'map:'")
        key = body[:eq].strip(_WS)
        value = body[eq + 1:].strip(_WS)
        if not _KEY_RE.fullmatch(key):
            fail(lineno, f"bad key '{_q(key)}'")
        if key not in KEYS:
            fail(lineno, f"unknown key '{key}'")
        if key not in ("target", "obstacle") and key in key_line:
            fail(lineno, f"duplicate key '{key}' (first on line {key_line[key]})")
        key_line.setdefault(key, lineno)
        if key == "name":
            if not _NAME_RE.fullmatch(value):
                fail(lineno, f"name: bad name '{_q(value)}' (expected [A-Za-z0-9_.-]{{1,63}})")
            name = value
        elif key == "target":
            w = _words(value)
            c = r = None
            if len(w) == 3 and w[0] in ("A", "B"):
                c, r = _grid_coord(w[1]), _grid_coord(w[2])
            if c is None or r is None:
                fail(lineno, f"target: bad value '{_q(value)}' "
                             f"(expected 'A|B c r' with 0 <= c,r <= 6)")
            line_targets.append((TARGET_A if w[0] == "A" else TARGET_B, c, r, lineno))
        elif key == "obstacle":
            w = _words(value)
            c = r = None
            if len(w) == 2:
                c, r = _grid_coord(w[0]), _grid_coord(w[1])
            if c is None or r is None:
                fail(lineno, f"obstacle: bad value '{_q(value)}' "
                             f"(expected 'c r' with 0 <= c,r <= 6)")
            obstacle_lines.append((c, r, lineno))
        else:
            kind, lo, hi, lo_open, hi_open = PARAM_SPECS[key]
            if kind == "int":
                if not _INT_RE.fullmatch(value):
                    fail(lineno, f"{key}: bad number '{_q(value)}' (expected an integer)")
                v = parse_int32(value)
                if v is None:
                    fail(lineno, f"{key}: integer '{value}' does not fit in 32 bits")
            else:
                if not _REAL_RE.fullmatch(value):
                    fail(lineno, f"{key}: bad number '{_q(value)}' (expected a real)")
                v = float(value)
                if not math.isfinite(v):
                    fail(lineno, f"{key}: number '{value}' is not finite")
            if not _in_range(v, lo, hi, lo_open, hi_open):
                fail(lineno, f"{key}: '{value}' out of range {RANGE_TEXT[key]}")
            setattr(params, key, v)

    # Whole-file checks, in the order of FORMATS.md.
    if map_line and len(rows) < GRID:
        fail(map_line, f"map: only {len(rows)} of 7 rows before end of file")
    if not map_line:
        fail(last_line, "no 'map:' line")
    if not h_cells:
        fail(map_line, "map has no H (human start)")
    if len(h_cells) > 1:
        fail(map_line, f"map has {len(h_cells)} H, expected one")
    if not f_cells:
        fail(map_line, "map has no F (terminal)")
    if len(f_cells) > 1:
        fail(map_line, f"map has {len(f_cells)} F, expected one")
    for d in range(1, 10):
        if len(robots.get(d, ())) > 1:
            fail(map_line, f"robot {d} appears twice in the map")
    n_robots = max(robots) if robots else 0
    for d in range(1, n_robots + 1):
        if d not in robots:
            fail(map_line, f"robot digits must be 1..n: robot {d} is missing")
    human, terminal = h_cells[0], f_cells[0]

    all_targets = map_targets + line_targets
    if len(all_targets) > MAX_TARGETS:
        fail(all_targets[MAX_TARGETS][3], f"more than {MAX_TARGETS} targets")
    for e, (_, c, r, lineno) in enumerate(all_targets):
        if map_obstacle[r, c]:
            fail(lineno, f"target at ({c}, {r}) lies on an obstacle")
        if (c, r) == terminal:
            fail(lineno, f"target at ({c}, {r}) lies on the terminal F")
        for e2 in range(e):
            if all_targets[e2][1:3] == (c, r):
                fail(lineno, f"two targets at ({c}, {r})")

    for c, r, lineno in obstacle_lines:
        what = None
        if (c, r) == human:
            what = "the human start H"
        elif (c, r) == terminal:
            what = "the terminal F"
        else:
            for d in range(1, n_robots + 1):
                if robots[d][0][:2] == (c, r):
                    what = f"robot {d}'s start"
                    break
            if what is None and any(t[1:3] == (c, r) for t in all_targets):
                what = "a target"
        if what is not None:
            fail(lineno, f"obstacle at ({c}, {r}) lies on {what}")

    lim_x = (params.robot_size_m + params.human_size_x_m) / 2 + 1
    lim_y = (params.robot_size_m + params.human_size_y_m) / 2 + 1
    for d in range(1, n_robots + 1):
        c, r, lineno = robots[d][0]
        if abs(float(c - human[0])) < lim_x and abs(float(r - human[1])) < lim_y:
            fail(lineno, f"robot {d} at ({c}, {r}) starts inside the human's safety region")

    if name is None:
        base = path.rsplit("/", 1)[-1]
        dot = base.rfind(".")
        if dot >= 0:
            base = base[:dot]
        if not _NAME_RE.fullmatch(base):
            fail(last_line, f"default name '{_q(base)}' (from the file name) is not valid; "
                            f"set 'name ='")
        name = base

    obstacle = map_obstacle.copy()
    for c, r, _ in obstacle_lines:
        obstacle[r, c] = 1
    return Scenario(
        name=name,
        params=params,
        obstacle=obstacle,
        terminal=terminal,
        human_start=human,
        targets=[(t, c, r) for t, c, r, _ in all_targets],
        robot_starts=[robots[d][0][:2] for d in range(1, n_robots + 1)],
        path=path,
    )


def load(path: str) -> Scenario:
    """Read and parse the file at path."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ScenarioError(path, None, f"cannot open: {os.strerror(e.errno) if e.errno else e}")
    return parse(data, path)


def layout_bytes(scn) -> bytes:
    """The bytes the layout hash runs over (FORMATS.md "Policy tables")."""
    out = bytearray([GRID, GRID])
    obs = np.asarray(scn.obstacle, dtype=np.uint8)
    for r in range(GRID):
        for c in range(GRID):
            out.append(1 if obs[r, c] else 0)
    out += bytes([scn.terminal[0], scn.terminal[1], len(scn.targets)])
    for t, c, r in scn.targets:
        out += bytes([t, c, r])
    return bytes(out)


def fnv1a64(data: bytes) -> int:
    h = FNV_OFFSET
    for b in data:
        h = ((h ^ b) * FNV_PRIME) & MASK64
    return h


def layout_hash(scn) -> int:
    """FNV-1a 64 layout hash: grid, obstacles, terminal and targets (not starts or params)."""
    return fnv1a64(layout_bytes(scn))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m armchair_offline.scenario FILE...", file=sys.stderr)
        return 2 if not argv else 0
    rc = 0
    for p in argv:
        try:
            s = load(p)
        except ScenarioError as e:
            sys.stderr.flush()
            sys.stderr.buffer.write(e.as_bytes() + b"\n")
            sys.stderr.buffer.flush()
            rc = 1
            continue
        print(f"{p}: ok ({s.n_targets} targets, {s.n_robots} robots, hash 0x{layout_hash(s):016x})")
    return rc


if __name__ == "__main__":
    sys.exit(main())
