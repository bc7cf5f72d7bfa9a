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


def _range_text(lo, hi, lo_open, hi_open) -> str:
    def num(v):
        return f"{v:g}"

    return f"{'(' if lo_open else '['}{num(lo)}, {num(hi)}{')' if hi_open else ']'}"


def _in_range(v, lo, hi, lo_open, hi_open) -> bool:
    if lo is not None and (v <= lo if lo_open else v < lo):
        return False
    if hi is not None and (v >= hi if hi_open else v > hi):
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
        if kind == "real" and not math.isfinite(v):
            return f"{key}: not a finite number"
        if not _in_range(v, lo, hi, lo_open, hi_open):
            if kind == "int":
                return f"{key} = {v} out of range {lo}..{hi}"
            return f"{key} = {v:g} out of range {_range_text(lo, hi, lo_open, hi_open)}"
    return None


def _default_name(path: str) -> str:
    base = os.path.basename(path)
    dot = base.rfind(".")
    if dot > 0:
        base = base[:dot]
    return base[:63]


def _split_lines(text: str) -> List[str]:
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [ln[:-1] if ln.endswith("\r") else ln for ln in lines]


def _cell_text(c: int, r: int) -> str:
    return f"({c},{r})"


def parse(text, path: str = "<string>") -> Scenario:
    """Parse scenario text (str or bytes); path names it in errors and gives the default name."""
    if isinstance(text, (bytes, bytearray)):
        text = bytes(text).decode("latin-1")
    lines = _split_lines(text)
    last_line = max(len(lines), 1)

    def fail(line, msg):
        raise ScenarioError(path, line, msg)

    params = Params()
    name = None
    seen_keys = {}
    map_line = None
    rows = []  # (line number, row text without spaces/tabs)
    extra_targets = []  # (type, c, r, line)
    extra_obstacles = []  # (c, r, line)

    i = 0
    n = len(lines)
    while i < n:
        lineno = i + 1
        raw = lines[i]
        i += 1
        body = raw.split("#", 1)[0]
        stripped = body.strip(_WS)
        if stripped == "":
            continue
        if stripped == "map:":
            if map_line is not None:
                fail(lineno, f"second 'map:' (the first is on line {map_line})")
            map_line = lineno
            while len(rows) < GRID:
                if i >= n:
                    fail(last_line, f"map: expected {GRID} rows, got {len(rows)} before end of file")
                row_no = len(rows) + 1
                cells = "".join(ch for ch in lines[i] if ch not in _WS)
                i += 1
                if len(cells) != GRID:
                    fail(i, f"map row {row_no}: expected {GRID} cells, got {len(cells)}")
                for ch in cells:
                    if ch not in ".OABFH123456789":
                        fail(i, f"map row {row_no}: unknown map character '{ch}'")
                rows.append((i, cells))
            continue
        eq = body.find("=")
        if eq < 0:
            fail(lineno, f"expected 'key = value' or 'map:', got '{stripped}'")
        key = body[:eq].strip(_WS)
        value = body[eq + 1:].strip(_WS)
        if not _KEY_RE.fullmatch(key):
            fail(lineno, f"bad key '{key}'")
        if key not in KEYS:
            fail(lineno, f"unknown key '{key}'")
        if key not in ("target", "obstacle"):
            if key in seen_keys:
                fail(lineno, f"duplicate key '{key}' (first on line {seen_keys[key]})")
            seen_keys[key] = lineno
        if key == "name":
            if not _NAME_RE.fullmatch(value):
                fail(lineno, f"name: bad name '{value}' (expected [A-Za-z0-9_.-], 1 to 63 characters)")
            name = value
        elif key == "target":
            parts = [p for p in re.split(r"[ \t]+", value) if p != ""]
            if len(parts) != 3 or parts[0] not in ("A", "B"):
                fail(lineno, f"target: expected 'T c r' with T A or B, got '{value}'")
            c = parse_int32(parts[1])
            r = parse_int32(parts[2])
            if c is None or r is None:
                fail(lineno, f"target: bad number in '{value}'")
            if not (0 <= c < GRID and 0 <= r < GRID):
                fail(lineno, f"target: cell {_cell_text(c, r)} out of range 0..6")
            extra_targets.append((TARGET_A if parts[0] == "A" else TARGET_B, c, r, lineno))
        elif key == "obstacle":
            parts = [p for p in re.split(r"[ \t]+", value) if p != ""]
            if len(parts) != 2:
                fail(lineno, f"obstacle: expected 'c r', got '{value}'")
            c = parse_int32(parts[0])
            r = parse_int32(parts[1])
            if c is None or r is None:
                fail(lineno, f"obstacle: bad number in '{value}'")
            if not (0 <= c < GRID and 0 <= r < GRID):
                fail(lineno, f"obstacle: cell {_cell_text(c, r)} out of range 0..6")
            extra_obstacles.append((c, r, lineno))
        else:
            kind, lo, hi, lo_open, hi_open = PARAM_SPECS[key]
            if kind == "int":
                v = parse_int32(value)
                if v is None:
                    fail(lineno, f"{key}: bad integer '{value}'")
                if not _in_range(v, lo, hi, lo_open, hi_open):
                    fail(lineno, f"{key} = {value} out of range {lo}..{hi}")
            else:
                v = parse_real(value)
                if v is None:
                    fail(lineno, f"{key}: bad number '{value}'")
                if not _in_range(v, lo, hi, lo_open, hi_open):
                    fail(lineno, f"{key} = {value} out of range "
                                 f"{_range_text(lo, hi, lo_open, hi_open)}")
            setattr(params, key, v)

    if map_line is None:
        fail(last_line, "no 'map:'")

    # The map, top row (r = 6) first.
    obstacle = np.zeros((GRID, GRID), dtype=np.uint8)
    humans, terminals = [], []
    robots = {}  # digit -> [(c, r, line)]
    targets = []  # (type, c, r, line)
    for k, (lineno, cells) in enumerate(rows):
        r = GRID - 1 - k
        for c, ch in enumerate(cells):
            if ch == "O":
                obstacle[r, c] = 1
            elif ch in "AB":
                targets.append((TARGET_A if ch == "A" else TARGET_B, c, r, lineno))
            elif ch == "F":
                terminals.append((c, r, lineno))
            elif ch == "H":
                humans.append((c, r, lineno))
            elif ch in "123456789":
                robots.setdefault(int(ch), []).append((c, r, lineno))
    if not humans:
        fail(map_line, "map: no human start 'H'")
    if len(humans) > 1:
        fail(map_line, f"map: {len(humans)} human starts 'H' (expected one)")
    if not terminals:
        fail(map_line, "map: no terminal 'F'")
    if len(terminals) > 1:
        fail(map_line, f"map: {len(terminals)} terminals 'F' (expected one)")
    for d in sorted(robots):
        if len(robots[d]) > 1:
            fail(map_line, f"map: robot {d} appears {len(robots[d])} times")
    n_robots = len(robots)
    if sorted(robots) != list(range(1, n_robots + 1)):
        missing = min(set(range(1, n_robots + 1)) - set(robots))
        fail(map_line, f"map: robot digits must be 1..{n_robots} (robot {missing} missing)")
    hc, hr, _ = humans[0]
    fc, fr, _ = terminals[0]

    all_targets = targets + extra_targets
    if len(all_targets) > MAX_TARGETS:
        fail(all_targets[MAX_TARGETS][3], f"more than {MAX_TARGETS} targets")
    for e, (t, c, r, lineno) in enumerate(all_targets):
        if obstacle[r, c]:
            fail(lineno, f"target {e + 1} at {_cell_text(c, r)} is on an obstacle")
        if (c, r) == (fc, fr):
            fail(lineno, f"target {e + 1} at {_cell_text(c, r)} is on the terminal F")
        for e2 in range(e):
            if all_targets[e2][1:3] == (c, r):
                fail(lineno, f"target {e + 1} at {_cell_text(c, r)} is on target {e2 + 1}")
    for c, r, lineno in extra_obstacles:
        what = None
        if (c, r) == (hc, hr):
            what = "the human start H"
        elif (c, r) == (fc, fr):
            what = "the terminal F"
        else:
            for d in range(1, n_robots + 1):
                if robots[d][0][:2] == (c, r):
                    what = f"robot {d}"
                    break
            if what is None:
                for e, tg in enumerate(all_targets):
                    if tg[1:3] == (c, r):
                        what = f"target {e + 1}"
                        break
        if what is not None:
            fail(lineno, f"obstacle at {_cell_text(c, r)} is on {what}")
        obstacle[r, c] = 1

    # Robot bodies against the human's one-step safety region.
    s2 = params.robot_size_m / 2.0
    gx = params.human_size_x_m / 2.0 + 1.0 + s2
    gy = params.human_size_y_m / 2.0 + 1.0 + s2
    for d in range(1, n_robots + 1):
        c, r, lineno = robots[d][0]
        dx = abs((c + 0.5) - (hc + 0.5))
        dy = abs((r + 0.5) - (hr + 0.5))
        if dx < gx and dy < gy:
            fail(lineno, f"robot {d} start {_cell_text(c, r)} overlaps the human's safety region")

    return Scenario(
        name=name if name is not None else _default_name(path),
        params=params,
        obstacle=obstacle,
        terminal=(fc, fr),
        human_start=(hc, hr),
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
            print(str(e), file=sys.stderr)
            rc = 1
            continue
        print(f"{p}: ok ({s.n_targets} targets, {s.n_robots} robots, hash 0x{layout_hash(s):016x})")
    return rc


if __name__ == "__main__":
    sys.exit(main())
