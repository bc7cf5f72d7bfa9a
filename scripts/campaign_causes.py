#!/usr/bin/env python3
"""The strict collisions of a campaign by cause and kind (issue 13), from its rows.

    python scripts/campaign_causes.py OUT_DIR_OR_CSV... [--method armchair] [--pool] [--list]
                                      [--json]

Reads the column `strict_causes` of armchair-campaign's rows (docs/CAMPAIGN.md): one token
per strict collision, STEP:ROBOT:KIND:CAUSE:PLAN[:inside], classified in the campaign by
planner/checker.h `arm_check_contact` against the plan the robots tracked over that step:

  cause  plan       (b) the plan's own first-step path makes the contact (with the human
                    walking as that plan predicted, an obstacle, the wall, a robot's path)
         deviation  (a) robot-human: she left the prediction, and the plan's path was clear
                    of her predicted body
         tracking   the plan's path is clear (and she walked as predicted): the robot left
                    its plan
  plan   milp-paths, milp-first-step, milp-continuous, milp-samples (a MILP plan by its
         guarantee), shifted, brake-milp, brake-analytic (the fallbacks), rejected, done
  inside robot-human: the robot started the step inside the box her body swept

Prints, per scenario and method: missions, strict collisions (the rows' sum, which the
tokens must match), the table cause x kind, the table plan x kind, and with --list every
mission with a contact and its tokens; --pool: one table per method over all the
scenarios found (the random layouts of make campaign-random, one scenario each).
Exit status 0, 1 when tokens and counts disagree or a row has no strict_causes column,
2 on bad usage.
"""

from __future__ import annotations

import json
import os
import sys
from collections import Counter, OrderedDict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import arm_cli  # noqa: E402
import campaign_aggregate as ca  # noqa: E402

KINDS = ("human", "obstacle", "wall", "robot")
CAUSES = ("plan", "deviation", "tracking")
KIND_COLUMN = {"robot": "coll_strict_robot_robot", "human": "coll_strict_robot_human",
               "obstacle": "coll_strict_robot_obstacle", "wall": "coll_strict_robot_wall"}


def parse_token(tok: str) -> dict:
    """STEP:ROBOT:KIND:CAUSE:PLAN[:inside] -> dict; ValueError when malformed."""
    f = tok.split(":")
    if len(f) not in (5, 6) or (len(f) == 6 and f[5] != "inside"):
        raise ValueError(f"bad strict_causes token {tok!r}")
    if f[2] not in KINDS:
        raise ValueError(f"bad kind in strict_causes token {tok!r}")
    return {"step": int(f[0]), "robot": int(f[1]), "kind": f[2], "cause": f[3],
            "plan": f[4], "inside": len(f) == 6}


def parse_cell(text: str) -> list:
    """The tokens of one strict_causes cell ('-' none; ' +N' N tokens did not fit)."""
    out = []
    for tok in (text or "-").split():
        if tok == "-":
            continue
        if tok.startswith("+"):
            raise ValueError(f"{tok[1:]} contacts did not fit the row's strict_causes")
        out.append(parse_token(tok))
    return out


def tabulate(rows) -> dict:
    """Counts of one group of rows: missions, strict, by (cause, kind), (plan, kind),
    robot-human with the robot inside at the start, the missions with a contact, and the
    disagreements between tokens and the count columns."""
    t = {"missions": 0, "strict": 0, "by_cause": Counter(), "by_plan": Counter(),
         "inside": Counter(), "with": [], "mismatch": [], "fallbacks": 0,
         "disconnections": 0, "targets_by_robots": 0, "samples_only": 0, "unguaranteed": 0}
    for r in rows:
        t["missions"] += 1
        t["strict"] += int(r["collisions_strict"])
        t["fallbacks"] += int(r["planner_fallbacks"])
        t["disconnections"] += int(r["disconnections"])
        t["targets_by_robots"] += int(r["targets_by_robots"])
        t["samples_only"] += int(r.get("plans_samples_only", 0) or 0)
        t["unguaranteed"] += int(r.get("plans_unguaranteed", 0) or 0)
        if "strict_causes" not in r or r["strict_causes"] is None:
            raise ca.CampaignError("rows without the strict_causes column (an older build)")
        toks = parse_cell(r["strict_causes"])
        per_kind = Counter(x["kind"] for x in toks)
        for k in KINDS:
            if per_kind[k] != int(r[KIND_COLUMN[k]]):
                t["mismatch"].append((int(r["seed"]), k, per_kind[k], int(r[KIND_COLUMN[k]])))
        for x in toks:
            t["by_cause"][(x["cause"], x["kind"])] += 1
            t["by_plan"][(x["plan"], x["kind"])] += 1
            if x["kind"] == "human" and x["inside"]:
                t["inside"][x["cause"]] += 1
        if toks:
            t["with"].append((int(r["seed"]), r["strict_causes"]))
    return t


def markdown(scn: str, meth: str, t: dict, listing: bool) -> str:
    out = [f"### {scn} / {meth}: {t['missions']} missions, {t['strict']} strict collisions "
           f"({t['strict'] / max(t['missions'], 1):.3f} per mission), {len(t['with'])} "
           f"missions with one; fallbacks {t['fallbacks']}, disconnections "
           f"{t['disconnections']}, targets by robots {t['targets_by_robots']}", ""]
    out += ["| cause | " + " | ".join(KINDS) + " | all |", "|---" * (len(KINDS) + 2) + "|"]
    causes = list(CAUSES) + sorted({c for c, _ in t["by_cause"]} - set(CAUSES))
    for c in causes:
        n = [t["by_cause"][(c, k)] for k in KINDS]
        label = c + (f" (robot inside at the start: {t['inside'][c]})" if t["inside"][c] else "")
        out.append(f"| {label} | " + " | ".join(map(str, n)) + f" | {sum(n)} |")
    out += ["", "| plan tracked | " + " | ".join(KINDS) + " | all |",
            "|---" * (len(KINDS) + 2) + "|"]
    for p in sorted({p for p, _ in t["by_plan"]}):
        n = [t["by_plan"][(p, k)] for k in KINDS]
        out.append(f"| {p} | " + " | ".join(map(str, n)) + f" | {sum(n)} |")
    if listing:
        out += [""] + [f"- seed {s}: {c}" for s, c in t["with"]]
    for s, k, a, b in t["mismatch"]:
        out.append(f"- MISMATCH seed {s}: {a} {k} tokens, column says {b}")
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description="Strict collisions by cause and kind.")
    ap.add_argument("paths", nargs="+", help="campaign output folders or row files")
    ap.add_argument("--method", default=None, help="only this method (e.g. armchair)")
    ap.add_argument("--list", action="store_true", help="list the missions with a contact")
    ap.add_argument("--pool", action="store_true",
                    help="one table per method over every scenario (random layouts)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        _, groups = ca.merge(a.paths)
        pooled = OrderedDict()
        for (scn, meth), g in sorted(groups.items()):
            if a.method and meth != a.method:
                continue
            key = (f"{len({s for s, m in groups if m == meth})} scenarios", meth) if a.pool \
                else (scn, meth)
            pooled.setdefault(key, []).extend(g["rows"])
        res = OrderedDict((k, tabulate(rows)) for k, rows in pooled.items())
    except (ca.CampaignError, ValueError, KeyError) as e:
        print(f"campaign_causes: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps([{"scenario": s, "method": m, "missions": t["missions"],
                           "strict": t["strict"], "fallbacks": t["fallbacks"],
                           "disconnections": t["disconnections"],
                           "targets_by_robots": t["targets_by_robots"],
                           "by_cause": {f"{c}/{k}": n for (c, k), n in t["by_cause"].items()},
                           "by_plan": {f"{p}/{k}": n for (p, k), n in t["by_plan"].items()},
                           "inside": dict(t["inside"]),
                           "missions_with": [s for s, _ in t["with"]],
                           "mismatch": t["mismatch"]} for (s, m), t in res.items()], indent=1))
    else:
        for (s, m), t in res.items():
            print(markdown(s, m, t, a.list))
    return 1 if any(t["mismatch"] for t in res.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
