#!/usr/bin/env python3
"""Compare the PLAN messages of two LCM logs (a recorded mission and a replay of it).

    python tests/sim/compare_plans.py RECORDED REPLAYED

Every plan of the recorded mission (matched by mission id and step, first one of each step)
must be in the replayed log with every field equal, bit for bit, except the wall-clock
timings (predict_ms, build_ms, solve_ms). Exit 0 when they agree, 1 when not, 2 on bad input.
"""

from __future__ import annotations

import os
import struct
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "build", "lcmgen", "python"))

import lcm  # noqa: E402
from armchair import plan_t, team_state_t  # noqa: E402

TIMING = {"predict_ms", "build_ms", "solve_ms"}


def plans(path):
    out, mids = {}, []
    for ev in lcm.EventLog(path, "r"):
        if ev.channel == "TEAM_STATE":
            m = team_state_t.decode(ev.data)
            if m.mission_id not in mids:
                mids.append(m.mission_id)
        elif ev.channel == "PLAN":
            m = plan_t.decode(ev.data)
            out.setdefault((m.mission_id, m.step), m)
    return out, mids


def equal(a, b):
    """Bit-for-bit equality of decoded values (NaN equals NaN, lists element by element)."""
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(equal(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b)
    return a == b


def fields(m):
    return [s for s in m.__slots__ if s not in TIMING]


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        rec, mids = plans(argv[0])
        rep, _ = plans(argv[1])
    except (OSError, ValueError) as e:
        print(f"compare_plans: {e}", file=sys.stderr)
        return 2
    if not mids:
        print(f"compare_plans: {argv[0]}: no TEAM_STATE", file=sys.stderr)
        return 2
    mid = mids[-1]
    keys = sorted(k for k in rec if k[0] == mid)
    if not keys:
        print(f"compare_plans: {argv[0]}: no PLAN for mission {mid}", file=sys.stderr)
        return 2
    bad = []
    for k in keys:
        if k not in rep:
            bad.append(f"step {k[1]}: no replayed plan")
            continue
        a, b = rec[k], rep[k]
        for f in fields(a):
            if not equal(getattr(a, f), getattr(b, f)):
                bad.append(f"step {k[1]}: field {f} differs")
                break
    if bad:
        print(f"compare_plans: DIFFERENT ({len(bad)} of {len(keys)} plans)")
        for line in bad[:10]:
            print("  " + line)
        return 1
    print(f"compare_plans: the {len(keys)} replayed plans of mission {mid} equal the recorded ones")
    return 0


if __name__ == "__main__":
    sys.exit(main())
