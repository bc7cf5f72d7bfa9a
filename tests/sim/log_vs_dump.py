#!/usr/bin/env python3
"""Compare a mission's LCM log with a trajectory dump of the same mission.

    python tests/sim/log_vs_dump.py LOG DUMP [--tol T]

DUMP is what `armchair-sim --dump FILE` writes (docs/SYSTEM.md "Trajectory dump"), usually
of an in-process run (`--in-process`). The log's TEAM_STATE, PLAN, ROBOT_STATE_<i>,
ROBOT_CMD_<i> and MISSION_EVENT messages are turned into the same records, here in Python
from the generated LCM types (not by the sim's code), and the two sets are compared record by
record: integers exactly, reals within T (default 0: bit for bit). Plans of the log that
answer no dumped step (the final DONE plan) are ignored. Exit 0 when they agree, 1 when not
(the first differences are printed), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "build", "lcmgen", "python"))

import lcm  # noqa: E402
from armchair import (mission_event_t, plan_t, robot_cmd_t, robot_state_t,  # noqa: E402
                      team_state_t)

# record layouts: kind -> (number of leading key fields, field kinds 'i' int / 'f' real)
KINDS = ("team", "plan", "state", "cmd", "event")


def parse_dump(path):
    recs = {k: [] for k in KINDS}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            w = line.split()
            kind = w[0]
            if kind not in recs:
                raise ValueError(f"{path}: unknown record '{kind}'")
            recs[kind].append(tuple(_num(x) for x in w[1:]))
    return recs


def _num(s):
    try:
        return int(s)
    except ValueError:
        return float(s)


def log_records(path):
    recs = {k: [] for k in KINDS}
    missions = []
    for ev in lcm.EventLog(path, "r"):
        ch = ev.channel
        if ch == "TEAM_STATE":
            m = team_state_t.decode(ev.data)
            if m.mission_id not in missions:
                missions.append(m.mission_id)
            rem = sum(1 << e for e in range(m.n_targets) if m.target_remaining[e])
            xs = [m.robot_x[i][q] for i in range(m.n_robots) for q in range(4)]
            recs["team"].append((m.mission_id, m.step, m.utime, m.status, m.human_c, m.human_r,
                                 rem, m.n_robots, *xs))
        elif ch == "PLAN":
            m = plan_t.decode(ev.data)
            recs["plan"].append((m.mission_id, m.step, m.status, m.horizon, m.n_pred, m.objective))
        elif ch.startswith("ROBOT_STATE_"):
            m = robot_state_t.decode(ev.data)
            recs["state"].append((m.mission_id, m.step, m.substep, m.utime, m.robot_id, *m.x))
        elif ch.startswith("ROBOT_CMD_"):
            m = robot_cmd_t.decode(ev.data)
            recs["cmd"].append((m.mission_id, m.utime, m.robot_id, m.mode, m.plan_step,
                                *m.accel_mps2))
        elif ch == "MISSION_EVENT":
            m = mission_event_t.decode(ev.data)
            recs["event"].append((m.mission_id, m.utime, m.step, m.type, m.agent_a, m.agent_b,
                                  m.target, m.at_sample))
    if not missions:
        raise ValueError(f"{path}: no TEAM_STATE")
    mid = missions[-1]  # the last mission of the log
    return {k: [r[1:] for r in v if r[0] == mid] for k, v in recs.items()}, mid


def same(a, b, tol):
    if len(a) != len(b):
        return False, float("inf")
    worst = 0.0
    for x, y in zip(a, b):
        if isinstance(x, float) or isinstance(y, float):
            if math.isnan(float(x)) or math.isnan(float(y)):
                if math.isnan(float(x)) and math.isnan(float(y)):
                    continue
                return False, float("inf")
            d = abs(float(x) - float(y))
            worst = max(worst, d)
            if d > tol:
                return False, worst
        elif x != y:
            return False, float("inf")
    return True, worst


def compare(dump, log, tol):
    problems, worst, counts = [], 0.0, {}
    for kind in KINDS:
        d, g = dump[kind], log[kind]
        if kind == "plan":  # the log may hold the final plan (and nothing else) in addition
            steps = {r[0] for r in d}
            g = [r for r in g if r[0] in steps]
        if kind == "cmd":  # commands may interleave across robots: order by (utime, id)
            d, g = sorted(d, key=lambda r: r[:2]), sorted(g, key=lambda r: r[:2])
        if kind == "state":
            d, g = sorted(d, key=lambda r: r[:4]), sorted(g, key=lambda r: r[:4])
        counts[kind] = (len(d), len(g))
        if len(d) != len(g):
            problems.append(f"{kind}: {len(d)} records in the dump, {len(g)} in the log")
        for i, (a, b) in enumerate(zip(d, g)):
            ok, w = same(a, b, tol)
            if w != float("inf"):
                worst = max(worst, w)
            if not ok:
                problems.append(f"{kind} #{i}: dump {a} != log {b}")
                if len(problems) > 10:
                    return problems, worst, counts
    return problems, worst, counts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("dump")
    ap.add_argument("--tol", type=float, default=0.0, help="real tolerance (default 0: exact)")
    a = ap.parse_args(argv)
    try:
        dump = parse_dump(a.dump)
        log, mid = log_records(a.log)
    except (OSError, ValueError) as e:
        print(f"log_vs_dump: {e}", file=sys.stderr)
        return 2
    problems, worst, counts = compare(dump, log, a.tol)
    summary = ", ".join(f"{k} {n}" for k, (n, _) in counts.items())
    if problems:
        print(f"log_vs_dump: DIFFERENT (mission {mid}; dump records: {summary})")
        for p in problems:
            print("  " + p)
        return 1
    print(f"log_vs_dump: identical (mission {mid}; {summary}; largest real difference "
          f"{worst:.3g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
