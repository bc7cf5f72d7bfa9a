"""Policy table files (docs/FORMATS.md "Policy tables"): writer, and a loader with the same
checks, in the same order, and the same messages as the C loader (core/policy_table.c).

A table holds, for one layout, the action distribution of one policy for every (remaining
target mask, flat cell): probs float32 [2^n_t][49][5].
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from typing import Optional, Tuple

import numpy as np

from .scenario import GRID, MAX_TARGETS, N_CELLS, fnv1a64, layout_hash

MAGIC = b"ARMTBL\0\0"
VERSION = 1
HEADER_BYTES = 244
N_ACTIONS = 5
KINDS = ("human", "airl")  # index = kind code
ROW_SUM_TOL = 1e-4

TABLES_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "data", "tables")


class TableError(Exception):
    """A rejected table file; str() is "PATH: what is wrong"."""


def kind_code(kind) -> int:
    if isinstance(kind, str):
        if kind not in KINDS:
            raise ValueError(f"kind must be 'human' or 'airl', got {kind!r}")
        return KINDS.index(kind)
    k = int(kind)
    if k not in (0, 1):
        raise ValueError(f"kind must be 0 (human) or 1 (airl), got {kind!r}")
    return k


def table_path(scn_name: str, kind, root: Optional[str] = None) -> str:
    """data/tables/<scenario>.<kind>.tbl (root defaults to the repository's data/tables)."""
    return os.path.join(root if root is not None else TABLES_DIR,
                        f"{scn_name}.{KINDS[kind_code(kind)]}.tbl")


def expected_size(n_targets: int) -> int:
    return HEADER_BYTES + (1 << n_targets) * N_CELLS * N_ACTIONS * 4 + 4


def _fixed_str(s: str, what: str) -> bytes:
    b = s.encode("utf-8")
    if len(b) > 63:
        b = b[:63]
    if b"\0" in b:
        raise ValueError(f"{what} contains a NUL byte")
    return b + b"\0" * (64 - len(b))


def _fmt_g(x: float) -> str:
    """C's %g, including glibc's "-nan"."""
    if math.isnan(x):
        return "-nan" if math.copysign(1.0, x) < 0 else "nan"
    return "%g" % x


def _check_probs(probs: np.ndarray) -> Optional[str]:
    """First problem of a probability array as the C loader words it, or None. Rows are
    checked in (mask, cell) order: first their values (finite, in [0, 1]), then their sum
    (float64, in action order) within 1e-4 of 1."""
    p = np.asarray(probs, dtype=np.float32)
    n_m = p.shape[0]
    flat = p.reshape(n_m * N_CELLS, N_ACTIONS)
    with np.errstate(invalid="ignore"):
        bad_val = ~np.isfinite(flat) | (flat < 0) | (flat > 1)
    d = flat.astype(np.float64)
    sums = (((d[:, 0] + d[:, 1]) + d[:, 2]) + d[:, 3]) + d[:, 4]
    with np.errstate(invalid="ignore"):
        bad_sum = ~(np.abs(sums - 1.0) <= ROW_SUM_TOL)
    bad_row = bad_val.any(axis=1) | bad_sum
    if not bad_row.any():
        return None
    k = int(np.argmax(bad_row))
    m, i = divmod(k, N_CELLS)
    if bad_val[k].any():
        a = int(np.argmax(bad_val[k]))
        return f"bad probability {_fmt_g(float(flat[k, a]))} at (mask {m}, cell {i}, action {a})"
    return f"row (mask {m}, cell {i}) sums to {'%.9g' % sums[k]}, not 1 within 1e-4"


def header_bytes(scn, kind, source: str = "") -> bytes:
    """The 244-byte header of a table of scn."""
    n_t = len(scn.targets)
    if n_t > MAX_TARGETS:
        raise ValueError(f"{n_t} targets (at most {MAX_TARGETS})")
    out = bytearray(MAGIC)
    out += struct.pack("<6I", VERSION, kind_code(kind), GRID, GRID, N_ACTIONS, n_t)
    out += struct.pack("<Q", layout_hash(scn))
    obs = np.asarray(scn.obstacle)
    out += bytes(1 if obs[i // GRID, i % GRID] else 0 for i in range(N_CELLS))
    out += bytes([scn.terminal[0], scn.terminal[1]])
    tg = bytearray(b"\xff" * (3 * MAX_TARGETS))
    for e, (t, c, r) in enumerate(scn.targets):
        tg[3 * e:3 * e + 3] = bytes([t, c, r])
    out += tg
    out += _fixed_str(scn.name, "scenario name")
    out += _fixed_str(source, "source note")
    out += b"\0"
    assert len(out) == HEADER_BYTES
    return bytes(out)


def encode_table(scn, kind, probs, source: str = "") -> bytes:
    """The whole file as bytes (header, probabilities, CRC-32)."""
    n_t = len(scn.targets)
    probs = np.asarray(probs)
    shape = (1 << n_t, N_CELLS, N_ACTIONS)
    if probs.shape != shape:
        raise ValueError(f"probs must have shape {shape}, got {probs.shape}")
    probs = np.ascontiguousarray(probs, dtype="<f4")
    problem = _check_probs(probs)
    if problem:
        raise ValueError(problem)
    body = header_bytes(scn, kind, source) + probs.tobytes()
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def write_table(path: str, scn, kind, probs, source: str = "") -> None:
    """Write the table of policy `kind` ('human' or 'airl') for scenario scn to path."""
    data = encode_table(scn, kind, probs, source)
    d = os.path.dirname(path)
    if d:
        os.makedirs(d, exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def _cstr(b: bytes) -> str:
    """A NUL-padded text field as C reads it (at most 63 characters)."""
    raw = b[:63].split(b"\0", 1)[0]
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")  # one character per byte, as C prints it


def stored_layout_hash(data: bytes, n_t: int) -> Optional[int]:
    """Hash of the layout stored in a table header, or None when the bytes are not a
    layout (obstacle bytes 0/1, terminal and targets in the grid, types 0/1, unused target
    entries 0xFF)."""
    lay = bytearray([GRID, GRID])
    obs = data[40:40 + N_CELLS]
    if any(o > 1 for o in obs):
        return None
    lay += obs
    if data[89] >= GRID or data[90] >= GRID:
        return None
    lay += bytes([data[89], data[90], n_t])
    for e in range(MAX_TARGETS):
        t = data[91 + 3 * e:94 + 3 * e]
        if e < n_t:
            if t[0] > 1 or t[1] >= GRID or t[2] >= GRID:
                return None
            lay += t
        elif t != b"\xff\xff\xff":
            return None
    return fnv1a64(bytes(lay))


def parse_table(data: bytes, name: str, scn=None, kind=None) -> Tuple[dict, np.ndarray]:
    """Verify and decode a table held in data; name is used in messages. The checks, their
    order and their messages are those of core/policy_table.c (FORMATS.md)."""

    def fail(msg):
        raise TableError(f"{name}: {msg}")

    n = len(data)
    min_bytes = HEADER_BYTES + 4
    if n < min_bytes:
        fail(f"truncated: {n} bytes (a table has at least {min_bytes})")
    if data[:8] != MAGIC:
        fail("bad magic (not a policy table)")
    version, kcode, cols, rows, n_act, n_t = struct.unpack_from("<6I", data, 8)
    if version != VERSION:
        fail(f"unsupported version {version} (expected {VERSION})")
    if n_t > MAX_TARGETS:
        fail(f"bad n_targets {n_t} (at most {MAX_TARGETS})")
    exp = expected_size(n_t)
    if n < exp:
        fail(f"truncated: {n} bytes, expected {exp}")
    if n != exp:
        fail(f"wrong size: {n} bytes, expected {exp}")
    (crc_file,) = struct.unpack_from("<I", data, n - 4)
    crc = zlib.crc32(data[:n - 4]) & 0xFFFFFFFF
    if crc != crc_file:
        fail(f"checksum mismatch (stored 0x{crc_file:08x}, computed 0x{crc:08x})")
    if cols != GRID or rows != GRID or n_act != N_ACTIONS:
        fail(f"grid {cols} x {rows} with {n_act} actions, expected 7 x 7 with 5")
    if kcode not in (0, 1):
        fail(f"bad kind {kcode} (0 human, 1 airl)")
    if kind is not None:
        want = kind_code(kind)
        if want != kcode:
            fail(f"wrong kind: table holds the {KINDS[kcode]} policy, expected {KINDS[want]}")
    (h_file,) = struct.unpack_from("<Q", data, 32)
    scen_name = _cstr(data[115:179])
    if stored_layout_hash(data, n_t) != h_file:
        fail(f"corrupt layout: the stored layout does not give the stored hash 0x{h_file:016x}")
    if scn is not None:
        h_scn = layout_hash(scn)
        if h_scn != h_file or len(scn.targets) != n_t:
            fail(f"table is for scenario {scen_name} (hash 0x{h_file:016x}), "
                 f"not {scn.name} (hash 0x{h_scn:016x})")
    probs = np.frombuffer(data, dtype="<f4", count=(1 << n_t) * N_CELLS * N_ACTIONS,
                          offset=HEADER_BYTES).reshape(1 << n_t, N_CELLS, N_ACTIONS)
    problem = _check_probs(probs)
    if problem:
        fail(problem)
    obstacle = np.frombuffer(data, dtype=np.uint8, count=N_CELLS, offset=40).reshape(GRID, GRID)
    header = {
        "version": version,
        "kind": KINDS[kcode],
        "kind_code": kcode,
        "n_targets": n_t,
        "layout_hash": h_file,
        "obstacle": obstacle.copy(),
        "terminal": (data[89], data[90]),
        "targets": [tuple(data[91 + 3 * e:94 + 3 * e]) for e in range(n_t)],
        "scenario_name": scen_name,
        "source": _cstr(data[179:243]),
    }
    return header, probs.astype(np.float32)


def read_table(path: str, scn=None, kind=None) -> Tuple[dict, np.ndarray]:
    """Load and verify path -> (header dict, probs float32 [2^n_t][49][5]).

    With scn, the table must be for its layout (hash and target count); with kind
    ('human'/'airl' or 0/1), of that kind. Errors are TableError naming the file.
    """
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise TableError(f"{path}: cannot open: {os.strerror(e.errno) if e.errno else e}")
    return parse_table(data, path, scn, kind)


def lookup(probs: np.ndarray, cell, remaining: int) -> np.ndarray:
    """Distribution row for cell (c, r) and the remaining mask."""
    c, r = cell
    return probs[remaining, r * GRID + c]


def argmax(probs: np.ndarray, cell, remaining: int) -> int:
    """Most likely action; ties go to the lowest index (as the C lookup)."""
    return int(np.argmax(lookup(probs, cell, remaining)))

