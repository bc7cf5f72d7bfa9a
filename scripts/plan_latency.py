#!/usr/bin/env python3
"""How soon a new plan acts, from a mission log (lcm-logger's timestamps, wall clock).

For every step k of the mission and every robot: the time from TEAM_STATE(k) to the first
ROBOT_CMD_<i> tracking PLAN(k) (plan_utime = TEAM_STATE(k).utime), and the substep that
command answers ((cmd.utime - utime(k)) / substep length): 0 means the plan acts over the
step's first substep, i.e. at the sampling instant. Prints median / p95 / max of the
latency and the share of (step, robot) pairs whose plan acts at substep 0.

    .venv/bin/python scripts/plan_latency.py out/env1_sparse-armchair-s1/mission.lcmlog
    .venv/bin/python scripts/plan_latency.py LOG --json out.json

Exit status: 0, 1 when the log holds no pair to measure, 2 on bad usage.
"""
from __future__ import annotations

import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build",
                                "lcmgen", "python"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mission_log as ml  # noqa: E402  (the log reader: LCM_SELF_TEST skipped)
from armchair import plan_t, robot_cmd_t, team_state_t  # noqa: E402
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)


def measure(path: str, substep_us: int = 100_000):
    team = {}      # (mission, step) -> (utime, log timestamp us)
    first = {}     # (mission, step, robot) -> (log timestamp us, cmd utime)
    plan_at = {}   # (mission, step) -> log timestamp of PLAN(k)
    for ev in ml.log_events(path):
        ch = ev.channel
        try:
            if ch == "TEAM_STATE":
                m = team_state_t.decode(ev.data)
                team.setdefault((m.mission_id, m.step), (m.utime, ev.timestamp))
            elif ch == "PLAN":
                m = plan_t.decode(ev.data)
                plan_at.setdefault((m.mission_id, m.step), ev.timestamp)
            elif ch.startswith("ROBOT_CMD_"):
                m = robot_cmd_t.decode(ev.data)
                if m.plan_utime < 0 or m.plan_utime % 1_000_000:
                    continue
                k = m.plan_utime // 1_000_000
                key = (m.mission_id, k, m.robot_id)
                if key not in first:
                    first[key] = (ev.timestamp, m.utime)
        except Exception:  # another type version or a truncated event: not measured
            continue
    rows = []
    for (mid, k, rid), (ts, cu) in first.items():
        t = team.get((mid, k))
        if t is None or t[0] != k * 1_000_000:
            continue
        rows.append({"step": k, "robot": rid, "latency_ms": (ts - t[1]) / 1e3,
                     "plan_ms": (plan_at.get((mid, k), ts) - t[1]) / 1e3,
                     "substep": (cu - t[0]) // substep_us})
    return rows


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("--json", help="also write the rows and the summary here")
    a = ap.parse_args(argv)
    if not os.path.isfile(a.log):
        ap.error(f"{a.log}: no such file")
    rows = measure(a.log)
    if not rows:
        print(f"{a.log}: no TEAM_STATE / ROBOT_CMD pair to measure", file=sys.stderr)
        return 1
    lat = [r["latency_ms"] for r in rows]
    pl = [r["plan_ms"] for r in rows]
    at0 = sum(1 for r in rows if r["substep"] == 0)
    gap = [r["latency_ms"] - r["plan_ms"] for r in rows]
    summ = {"pairs": len(rows), "latency_ms_median": pct(lat, 0.5), "latency_ms_p95": pct(lat, 0.95),
            "latency_ms_max": max(lat), "plan_ms_median": pct(pl, 0.5), "plan_ms_max": max(pl),
            "plan_to_cmd_ms_median": pct(gap, 0.5), "plan_to_cmd_ms_max": max(gap),
            "acts_at_substep_0": at0,
            "substep_max": max(r["substep"] for r in rows)}
    print(f"{len(rows)} (step, robot) pairs: TEAM_STATE -> first command on the new plan "
          f"median {summ['latency_ms_median']:.1f} ms, p95 {summ['latency_ms_p95']:.1f} ms, "
          f"max {summ['latency_ms_max']:.1f} ms (TEAM_STATE -> PLAN median "
          f"{summ['plan_ms_median']:.1f} ms, PLAN -> command median "
          f"{summ['plan_to_cmd_ms_median']:.2f} ms, max {summ['plan_to_cmd_ms_max']:.2f} ms); "
          f"the plan acts over substep 0 in {at0} of "
          f"{len(rows)}, latest substep {summ['substep_max']}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"summary": summ, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
