#!/usr/bin/env python3
"""Checks of the quick campaign (scripts/test_suite_campaign.sh, docs/CAMPAIGN.md).

    campaign_checks.py same-rows A B [--first N] [--methods M,M]
        the deterministic columns of every mission of A equal B's (A, B: campaign folders
        or merged.csv files; --first: only missions 0..N-1; --methods: only those)
    campaign_checks.py same-table A/table.csv B/table.csv
    campaign_checks.py differ A B [--methods M,M]
        at least one mission of A differs from B's in a deterministic column
    campaign_checks.py invariants DIR [--model ours|paper]
        ARMCHAIR has no disconnection on a mission without a planner fallback (ours only:
        with the paper's printed human-link index, robot and predicted human at the same
        step, a human who leaves the prediction by two cells in one step is not covered,
        so under --model paper it is reported as a note); robots add targets over no
        support; row sanity (targets_total = human + robots, sample <= strict collisions,
        allocated <= any-pass redundant visits, no-support has no robot metric)
    campaign_checks.py pick DIR [--worst-only]
        prints "scenario method seed" for the missions to replay over LCM: per scenario
        and method the first mission, and for the robot methods also the mission with the
        most redundant visits + disconnections + fallbacks (when it differs); with
        --worst-only only that mission of the robot methods
    campaign_checks.py against-run DIR SCENARIO METHOD SEED RUN_DIR
        the campaign row of that mission equals run_mission.sh's summary.json and the
        metrics scripts/mission_log.py recomputed from its LCM log (log_check.json)
Prints one line per finding; exit 0 when everything holds, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import csv
import json
import os
import sys
from typing import Dict, List, Tuple

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_aggregate as ca  # noqa: E402

# campaign column -> summary.json key (same names) and the log reader's recomputed fields
SUMMARY_KEYS = ("steps", "end_status", "n_targets", "targets_total", "targets_by_human",
                "targets_by_robots", "collisions_sample", "collisions_strict",
                "disconnections", "redundant_visits", "planner_fallbacks", "plans",
                "events_lost")
KIND_KEYS = ("robot_robot", "robot_human", "robot_obstacle", "robot_wall")
RECOMPUTED_KEYS = ("steps", "end_status", "targets_total", "targets_by_human",
                   "targets_by_robots", "collisions_sample", "collisions_strict",
                   "disconnections", "redundant_visits", "planner_fallbacks")


def load(path: str) -> Tuple[List[str], Dict[Tuple[str, str], List[dict]]]:
    """Rows by (scenario, method), sorted by index, from a campaign folder or merged.csv."""
    if os.path.isfile(path):
        with open(path, newline="") as f:
            r = csv.DictReader(f)
            rows = list(r)
            cols = list(r.fieldnames or [])
        groups: Dict[Tuple[str, str], List[dict]] = {}
        for row in rows:
            groups.setdefault((row["scenario"], row["method"]), []).append(row)
        for g in groups.values():
            g.sort(key=lambda x: int(x["index"]))
        return cols, groups
    cols, merged = ca.merge([path])
    return cols, {k: v["rows"] for k, v in merged.items()}


def same_rows(a: str, b: str, first=None, methods=None) -> List[str]:
    cols_a, ga = load(a)
    cols_b, gb = load(b)
    bad = []
    if cols_a != cols_b:
        return [f"columns differ: {a} vs {b}"]
    det = ca.deterministic_columns(cols_a)
    keys = sorted(set(ga) | set(gb))
    if methods:
        keys = [k for k in keys if k[1] in methods]
    for k in keys:
        ra = [r for r in ga.get(k, []) if first is None or int(r["index"]) < first]
        rb = [r for r in gb.get(k, []) if first is None or int(r["index"]) < first]
        if [r["index"] for r in ra] != [r["index"] for r in rb]:
            bad.append(f"{k[0]}/{k[1]}: missions differ ({len(ra)} vs {len(rb)} rows)")
            continue
        if not ra:
            bad.append(f"{k[0]}/{k[1]}: no rows")
        for x, y in zip(ra, rb):
            diff = [c for c in det if x[c] != y[c]]
            if diff:
                bad.append(f"{k[0]}/{k[1]} mission {x['index']} (seed {x['seed']}): "
                           f"{', '.join(f'{c} {x[c]} != {y[c]}' for c in diff[:4])}")
    return bad


def same_table(a: str, b: str) -> List[str]:
    with open(a) as f:
        ta = f.read()
    with open(b) as f:
        tb = f.read()
    if ta == tb:
        return []
    la, lb = ta.splitlines(), tb.splitlines()
    out = [f"tables differ: {a} vs {b}"]
    for x, y in zip(la, lb):
        if x != y:
            out.append(f"  {x}  !=  {y}")
            break
    return out


def differ(a: str, b: str, methods=None) -> List[str]:
    """Empty when some mission of A differs from B in a deterministic column."""
    cols_a, ga = load(a)
    _, gb = load(b)
    det = [c for c in ca.deterministic_columns(cols_a) if c != "index"]
    n = 0
    for key, rows in ga.items():
        if methods and key[1] not in methods:
            continue
        other = {r["index"]: r for r in gb.get(key, [])}
        for r in rows:
            o = other.get(r["index"])
            n += 1
            if o is not None and any(r[c] != o[c] for c in det):
                return []
    return [f"all {n} compared missions of {a} equal {b}'s"]


def invariants(path: str, model: str = "ours") -> Tuple[List[str], List[str]]:
    """(failures, notes)."""
    _, groups = load(path)
    bad, notes = [], []
    scenarios = sorted({k[0] for k in groups})
    for (scn, meth), rows in groups.items():
        for r in rows:
            tag = f"{scn}/{meth} seed {r['seed']}"
            v = {c: float(r[c]) for c in ("targets_total", "targets_by_human",
                                          "targets_by_robots", "collisions_sample",
                                          "collisions_strict", "disconnections",
                                          "planner_fallbacks", "plans", "redundant_visits",
                                          "events_lost", "redundant_allocated",
                                          "redundant_any_pass")}
            if v["targets_total"] != v["targets_by_human"] + v["targets_by_robots"]:
                bad.append(f"{tag}: targets_total != by human + by robots")
            if v["collisions_sample"] > v["collisions_strict"]:
                bad.append(f"{tag}: collisions_sample > collisions_strict")
            if v["redundant_allocated"] > v["redundant_any_pass"]:
                bad.append(f"{tag}: more allocated redundant visits than any-pass ones")
            if v["events_lost"] != 0:
                bad.append(f"{tag}: {int(v['events_lost'])} events lost")
            if meth == "no-support" and any(v[c] for c in (
                    "targets_by_robots", "collisions_strict", "disconnections", "plans",
                    "planner_fallbacks")):
                bad.append(f"{tag}: no-support has a robot metric")
            if meth == "armchair" and v["planner_fallbacks"] == 0 and v["disconnections"] > 0:
                msg = (f"{tag}: ARMCHAIR disconnected {int(v['disconnections'])} times "
                       f"with no planner fallback")
                (notes if model == "paper" else bad).append(msg)
        if meth == "armchair":
            nf = sum(1 for r in rows if float(r["planner_fallbacks"]) == 0)
            notes.append(f"{scn}/armchair: {nf}/{len(rows)} missions without a fallback, "
                         f"{sum(1 for r in rows if float(r['disconnections']) > 0)} with a "
                         f"disconnection")
    for scn in scenarios:
        ns = groups.get((scn, "no-support"))
        ar = groups.get((scn, "armchair"))
        if not ns or not ar:
            bad.append(f"{scn}: needs armchair and no-support rows")
            continue
        m_ns = sum(float(r["targets_total"]) for r in ns) / len(ns)
        m_ar = sum(float(r["targets_total"]) for r in ar) / len(ar)
        n_t = float(ns[0]["n_targets"])
        robots = sum(float(r["targets_by_robots"]) for r in ar)
        notes.append(f"{scn}: mean targets ARMCHAIR {m_ar:.3f}, no support {m_ns:.3f} "
                     f"(of {n_t:g}); robots captured {robots:g} in {len(ar)} missions")
        if m_ar < m_ns:
            bad.append(f"{scn}: ARMCHAIR mean targets {m_ar:.3f} < no support {m_ns:.3f}")
        if m_ns < n_t and not m_ar > m_ns:
            bad.append(f"{scn}: the human alone leaves targets ({m_ns:.3f} < {n_t:g}) but "
                       f"ARMCHAIR adds none ({m_ar:.3f})")
    return bad, notes


def pick(path: str, worst_only: bool = False) -> List[Tuple[str, str, str]]:
    _, groups = load(path)
    out = []
    for (scn, meth), rows in groups.items():
        if not rows:
            continue
        chosen = [rows[0]]
        if meth != "no-support":
            def score(r):
                return (float(r["redundant_visits"]) + float(r["disconnections"]) +
                        float(r["planner_fallbacks"]) + 0.1 * float(r["collisions_sample"]))
            best = max(rows, key=lambda r: (score(r), -int(r["index"])))
            if worst_only:
                chosen = [best]
            elif best is not rows[0] and score(best) > 0:
                chosen.append(best)
        elif worst_only:
            continue
        for r in chosen:
            out.append((scn, meth, r["seed"]))
    return out


def against_run(path: str, scn: str, meth: str, seed: str, run_dir: str) -> List[str]:
    _, groups = load(path)
    rows = [r for r in groups.get((scn, meth), []) if r["seed"] == seed]
    if not rows:
        return [f"no campaign row for {scn}/{meth} seed {seed}"]
    row = rows[0]
    bad = []
    with open(os.path.join(run_dir, "summary.json")) as f:
        summ = json.load(f)
    for k in SUMMARY_KEYS:
        if float(row[k]) != float(summ[k]):
            bad.append(f"{scn}/{meth} seed {seed}: {k}: campaign {row[k]}, LCM run {summ[k]}")
    for view in ("sample", "strict"):
        for kind in KIND_KEYS:
            c = f"coll_{view}_{kind}"
            s = summ[f"collisions_{view}_by_kind"][kind]
            if float(row[c]) != float(s):
                bad.append(f"{scn}/{meth} seed {seed}: {c}: campaign {row[c]}, LCM run {s}")
    if float(row["human_return"]) != float(summ["human_return"]):
        bad.append(f"{scn}/{meth} seed {seed}: human_return differs")
    with open(os.path.join(run_dir, "log_check.json")) as f:
        rep = json.load(f)
    rec = rep["recomputed"]
    for k in RECOMPUTED_KEYS:
        if float(row[k]) != float(rec[k]):
            bad.append(f"{scn}/{meth} seed {seed}: {k}: campaign {row[k]}, recomputed from "
                       f"the log {rec[k]}")
    kinds = {"robot-robot": "robot_robot", "robot-human": "robot_human",
             "robot-obstacle": "robot_obstacle", "robot-wall": "robot_wall"}
    for k, v in rec.get("collisions_by_kind", {}).items():
        for view in ("sample", "strict"):
            c = f"coll_{view}_{kinds.get(k, k)}"
            if c in row and float(row[c]) != float(v[view]):
                bad.append(f"{scn}/{meth} seed {seed}: {c}: campaign {row[c]}, recomputed "
                           f"{v[view]}")
    return bad


def main(argv: List[str]) -> int:
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if not argv:
        print("campaign_checks: name a command (try --help)", file=sys.stderr)
        return 2
    cmd, args = argv[0], argv[1:]
    try:
        if cmd == "same-rows":
            first = methods = None
            pos = []
            i = 0
            while i < len(args):
                if args[i] == "--first":
                    first = int(args[i + 1])
                    i += 2
                elif args[i] == "--methods":
                    methods = set(args[i + 1].split(","))
                    i += 2
                else:
                    pos.append(args[i])
                    i += 1
            bad = same_rows(pos[0], pos[1], first, methods)
        elif cmd == "same-table":
            bad = same_table(args[0], args[1])
        elif cmd == "differ":
            methods = set(args[args.index("--methods") + 1].split(",")) \
                if "--methods" in args else None
            bad = differ(args[0], args[1], methods)
        elif cmd == "invariants":
            model = args[args.index("--model") + 1] if "--model" in args else "ours"
            if model not in ("ours", "paper"):
                raise ValueError(f"--model: ours or paper, not {model}")
            bad, notes = invariants(args[0], model)
            for n in notes:
                print(f"note: {n}")
        elif cmd == "pick":
            for t in pick(args[0], "--worst-only" in args):
                print(" ".join(t))
            return 0
        elif cmd == "against-run":
            bad = against_run(*args[:5])
        else:
            print(f"campaign_checks: unknown command '{cmd}' (try --help)", file=sys.stderr)
            return 2
    except (ca.CampaignError, OSError, IndexError, KeyError, ValueError) as e:
        print(f"campaign_checks: {cmd}: {e!r}", file=sys.stderr)
        return 2
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
