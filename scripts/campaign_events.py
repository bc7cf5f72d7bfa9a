#!/usr/bin/env python3
"""When things happen in a campaign's missions: event steps from trajectory dumps.

    python scripts/campaign_events.py --scenario env1_sparse --method open-loop
            [--model ours|paper] [--seeds 1-40] [--human-epsilon E]
            [--capture-rule allocated|any-pass] [--json]

Runs each seed as `armchair-sim --in-process --deterministic --dump` (the campaign's
missions: same runner, same planner mode, same seeds) and tallies, over the missions:
the steps of disconnections, planner fallbacks, robot captures (step, robot, target),
redundant visits and collisions (both views); the human's arrival step against the arrival
the first plan predicted (its prediction length); and the first plan's allocation. This is
the evidence behind the README's "What holds, what differs, and why".
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections import Counter
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIM = os.path.join(REPO, "build", "bin", "armchair-sim")
EV_CAPTURE, EV_REDUNDANT, EV_COLLISION, EV_DISCONNECTION, EV_END, EV_FALLBACK = range(6)


def parse_seeds(s: str):
    out = []
    for part in s.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def run(scenario, method, model, seed, eps, tmp, capture_rule="allocated"):
    dump = os.path.join(tmp, f"d{seed}.txt")
    cmd = [SIM, "--scenario", os.path.join(REPO, "scenarios", scenario + ".scn"),
           "--in-process", "--deterministic", "--method", method, "--seed", str(seed),
           "--mission-id", str(seed), "--dump", dump]
    if method != "no-support":
        cmd += ["--model", model]
    if eps:
        cmd += ["--human-epsilon", str(eps)]
    if capture_rule != "allocated":
        cmd += ["--capture-rule", capture_rule]
    subprocess.run(cmd, check=True, cwd=REPO, capture_output=True)
    m = {"seed": seed, "events": [], "plans": [], "steps": 0, "n_robots": 0}
    with open(dump) as f:
        for ln in f:
            t = ln.split()
            if t[0] == "event":
                m["events"].append(tuple(int(x) for x in t[2:8]))  # step type a b target at
            elif t[0] == "plan":
                m["plans"].append((int(t[1]), int(t[2]), int(t[3]), int(t[4])))
            elif t[0] == "team":
                m["steps"] = int(t[1])
                m["n_robots"] = int(t[7])
    os.unlink(dump)
    return m


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description="Event steps of a campaign's missions.")
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--method", required=True, choices=("armchair", "open-loop", "no-support"))
    ap.add_argument("--model", default="ours", choices=("ours", "paper"))
    ap.add_argument("--seeds", default="1-40")
    ap.add_argument("--human-epsilon", type=float, default=0.0)
    ap.add_argument("--capture-rule", default="allocated", choices=("allocated", "any-pass"),
                    help="the world's robot-capture rule (docs/SYSTEM.md rule 3)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    if not os.access(SIM, os.X_OK):
        print("campaign_events: build/bin/armchair-sim not built (make)", file=sys.stderr)
        return 2
    seeds = parse_seeds(a.seeds)
    rep = {"scenario": a.scenario, "method": a.method, "model": a.model, "seeds": a.seeds,
           "human_epsilon": a.human_epsilon, "capture_rule": a.capture_rule}
    disc, fb, cap, red, coll_s, coll_x, arrive, alloc0 = (Counter() for _ in range(8))
    n_disc_missions = 0
    with tempfile.TemporaryDirectory() as tmp:
        for s in seeds:
            m = run(a.scenario, a.method, a.model, s, a.human_epsilon, tmp, a.capture_rule)
            ev = m["events"]
            d = [e[0] for e in ev if e[1] == EV_DISCONNECTION]
            n_disc_missions += bool(d)
            disc.update(d)
            fb.update(e[0] for e in ev if e[1] == EV_FALLBACK)
            cap.update(f"step {e[0]} robot {e[2] + 1} target {e[4]}" for e in ev
                       if e[1] == EV_CAPTURE and 0 <= e[2] < m["n_robots"])
            red.update(f"step {e[0]} agent {e[2]} target {e[4]}" for e in ev if e[1] == EV_REDUNDANT)
            coll_s.update(f"step {e[0]} robot {e[2] + 1} with {e[3]}" for e in ev
                          if e[1] == EV_COLLISION and e[5])
            coll_x.update(f"step {e[0]} robot {e[2] + 1} with {e[3]}" for e in ev
                          if e[1] == EV_COLLISION and not e[5])
            predicted = m["plans"][0][3] - 1 if m["plans"] else None
            arrive[f"arrived {m['steps']} (first plan predicted {predicted})"] += 1
    rep.update({
        "missions": len(seeds), "missions_with_a_disconnection": n_disc_missions,
        "disconnection_steps": dict(sorted(disc.items())),
        "fallback_steps": dict(sorted(fb.items())),
        "robot_captures": dict(cap.most_common()),
        "redundant_visits": dict(red.most_common()),
        "collisions_at_sample": dict(coll_s.most_common()),
        "collisions_between_instants_only": dict(coll_x.most_common(12)),
        "arrival": dict(arrive.most_common()),
    })
    if a.json:
        print(json.dumps(rep, indent=1))
    else:
        for k, v in rep.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
