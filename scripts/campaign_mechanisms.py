#!/usr/bin/env python3
"""The mechanisms behind each difference with the paper, measured from a campaign.

    python scripts/campaign_mechanisms.py OUT [--out DIR] [--config NAME=FOLDER]...
            [--replay N] [--jobs J] [--resamples B] [--boot-seed S] [--cache DIR]
            [--doc FILE] [--quiet]

OUT is a folder of scripts/campaign_suite.sh (OUT/paper, OUT/ours; `--config NAME=FOLDER`
names the configuration folders instead, e.g. the quick campaign's). Nothing is written
into OUT unless --out points there: the output goes to DIR (default OUT/mechanisms):

    mechanisms.md    the tables (README "What holds, what differs, and why" cites them)
    mechanisms.json  every figure of the tables, with its mission count and CI

and with --doc FILE the tables also replace the lines between FILE's
"<!-- campaign-mechanisms:begin -->" and "<!-- campaign-mechanisms:end -->" (docs/CAMPAIGN.md).

Two sources, each table says which:

* **Rows** (every mission of the campaign's row files, as campaign_aggregate.py merges
  them): captures by the human and by the robots, collisions per kind in both views (the
  `coll_{sample,strict}_robot_*` columns), disconnections and the share of missions with
  one (with and without a planner fallback), fallbacks by status, the plan-guarantee
  columns the rows carry (`plans_samples_only`, `plans_unguaranteed`: a name containing
  "guarant" or starting "plans_samples"), the human's arrival
  step; and paired differences (same seeds): ARMCHAIR minus open-loop per configuration,
  paper minus ours per method.
* **Replays** (missions 0..N-1 of each robot group and of no support, default N = 200):
  each mission run again in-process with a trajectory dump (`armchair-sim --in-process
  --deterministic --dump`, the campaign's runner, planner mode, seed, tables, model and
  switches, read from the row file's fingerprint), its events tallied by step, and pi_hat's
  prediction (Algorithm 1, recomputed here from the AIRL table with the configuration's
  loop rule and checked against the plan's `n_pred` in the dump) set against the human's
  actual path: the step at which she leaves the first plan's predicted path, her arrival at
  F against the predicted arrival, the steps of disconnections (after the predicted
  arrival or not, while tracking a fallback plan or not), fallbacks and collisions per
  kind, and who takes each target. Every replay is checked against its campaign row
  (steps, targets, collisions in both views, disconnections, fallbacks); the count that
  agrees is printed.

Statistics: mean and 95 % percentile bootstrap CI (campaign_aggregate.bootstrap_ci,
10000 resamples by default, seeded by SeedSequence([boot_seed, crc32(scenario),
crc32(label)])); a share is the mean of a 0/1 indicator with the same interval. Exit 0,
2 on bad input (a missing folder, an unbuilt sim), 1 when a replay disagrees with its row or
a plan's n_pred with the prediction recomputed here.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
import zlib
from collections import Counter, OrderedDict
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "offline"))
import campaign_aggregate as ca  # noqa: E402

SIM = os.path.join(REPO, "build", "bin", "armchair-sim")
EV_CAPTURE, EV_REDUNDANT, EV_COLLISION, EV_DISCONNECTION, EV_END, EV_FALLBACK = range(6)
PLAN_OPTIMAL, PLAN_FEASIBLE, PLAN_SHIFTED, PLAN_BRAKE, PLAN_REJECTED, PLAN_DONE = range(6)
FALLBACK_STATUSES = (PLAN_SHIFTED, PLAN_BRAKE, PLAN_REJECTED)
KINDS = ("robot_robot", "robot_human", "robot_obstacle", "robot_wall")
KIND_TITLES = {"robot_robot": "robot-robot", "robot_human": "robot-human",
               "robot_obstacle": "robot-obstacle", "robot_wall": "robot-wall"}
CONFIG_TITLES = {"paper": "paper", "ours": "ours"}
LOOP_STOP, LOOP_UNROLL, LOOP_SKIP_STAYS = 0, 1, 2
DEFAULT_REPLAY = 200
DOC_BEGIN = "<!-- campaign-mechanisms:begin -->"
DOC_END = "<!-- campaign-mechanisms:end -->"


class MechError(Exception):
    pass


# ------------------------------------------------------------------------------ statistics


def label_seed(boot_seed: int, scenario: str, label: str) -> np.random.SeedSequence:
    return np.random.SeedSequence([boot_seed, zlib.crc32(scenario.encode()),
                                   zlib.crc32(label.encode())])


def mean_ci(values: Sequence[float], resamples: int, seed: np.random.SeedSequence) -> dict:
    """{"n", "mean", "lo", "hi"} of the values (n = 0: mean None)."""
    x = np.asarray(list(values), dtype=float)
    if x.size == 0:
        return {"n": 0, "mean": None, "lo": None, "hi": None}
    lo, hi = ca.bootstrap_ci(x.reshape(-1, 1), resamples, seed)
    return {"n": int(x.size), "mean": float(x.mean()), "lo": float(lo[0]), "hi": float(hi[0])}


def paired_diff(a: Dict[int, float], b: Dict[int, float], resamples: int,
                seed: np.random.SeedSequence) -> dict:
    """Mean of a[s] - b[s] over the seeds in both, with its bootstrap CI (the missions
    resampled as pairs)."""
    common = sorted(set(a) & set(b))
    return mean_ci([a[s] - b[s] for s in common], resamples, seed)


def fmt_ci(s: dict, digits: int = 3) -> str:
    if s is None or s["mean"] is None:
        return "-"
    f = f"{{:.{digits}f}}"
    return f"{f.format(s['mean'])} ({f.format(s['lo'])}, {f.format(s['hi'])})"


def fmt_share(s: dict) -> str:
    """A share as a percentage with its CI."""
    if s is None or s["mean"] is None:
        return "-"
    return f"{100 * s['mean']:.1f} % ({100 * s['lo']:.1f}, {100 * s['hi']:.1f})"


def histogram(steps: Sequence[int], top: int = 8) -> str:
    """'8: 12, 9: 10' for the most frequent values (sorted by value), '-' when empty."""
    if not steps:
        return "-"
    c = Counter(steps)
    keep = sorted(v for v, _ in c.most_common(top))
    rest = sum(n for v, n in c.items() if v not in keep)
    s = ", ".join(f"{v}: {c[v]}" for v in keep)
    return s + (f", other: {rest}" if rest else "")


# ------------------------------------------------------------------------------ prediction


def load_env(scenario_path: str):
    from armchair_offline import mdp, scenario as scnmod
    return mdp.Env.from_scenario(scnmod.load(scenario_path))


def load_probs(table_path: str):
    from armchair_offline import tables
    return tables.read_table(table_path)[1]


def predict(env, probs, start: Tuple[int, int], remaining: int, n_max: int,
            loop_mode: int) -> dict:
    """Algorithm 1 as planner/prediction.c: {"cells": h(0..n), "n", "taken" (mask),
    "take_step" {e: l}, "terminal"}."""
    from armchair_offline import mdp
    all_mask = env.full_mask
    cell = (int(start[0]), int(start[1]))
    rem = remaining & all_mask
    cells = [cell]
    visited = {(cell, rem)}
    taken, take_step = 0, {}
    n = 0
    while cell != tuple(env.terminal) and n < n_max:
        row = probs[rem, cell[1] * 7 + cell[0]]
        a = int(np.argmax(row))

        def succ(act):
            nxt = mdp.next_cell(env, cell, act)
            nrem, e = rem, -1
            if act == mdp.COLLECT:
                e = mdp.target_here(env, cell, rem)
                if e >= 0:
                    nrem &= ~(1 << e)
            return nxt, nrem, e

        nxt, nrem, e = succ(a)
        if loop_mode == LOOP_SKIP_STAYS and nxt == cell and nrem == rem:
            best = -1
            for b in range(5):
                nb = mdp.next_cell(env, cell, b)
                changes = nb != cell or (b == mdp.COLLECT and mdp.target_here(env, cell, rem) >= 0)
                if changes and (best < 0 or row[b] > row[best]):
                    best = b
            if best >= 0:
                a = best
                nxt, nrem, e = succ(a)
        if (nxt, nrem) in visited:
            if loop_mode != LOOP_UNROLL:
                break
        visited.add((nxt, nrem))
        if e >= 0:
            take_step[e] = n + 1
            taken |= 1 << e
        n += 1
        cell, rem = nxt, nrem
        cells.append(cell)
    return {"cells": cells, "n": n, "taken": taken, "take_step": take_step,
            "terminal": cell == tuple(env.terminal)}


# ------------------------------------------------------------------------------ dumps


def parse_dump(text: str) -> dict:
    """Team records [(step, status, (c, r), remaining)], plans [(step, status, horizon,
    n_pred)], events [(step, type, a, b, target, at_sample)], n_robots."""
    m = {"team": [], "plans": [], "events": [], "n_robots": 0}
    for ln in text.splitlines():
        t = ln.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "team":
            m["team"].append((int(t[1]), int(t[3]), (int(t[4]), int(t[5])), int(t[6])))
            m["n_robots"] = int(t[7])
        elif t[0] == "plan":
            m["plans"].append((int(t[1]), int(t[2]), int(t[3]), int(t[4])))
        elif t[0] == "event":
            m["events"].append(tuple(int(x) for x in t[2:8]))
    if not m["team"]:
        raise MechError("trajectory dump without team records")
    return m


def collision_kind(b: int, n_robots: int) -> str:
    if b == -1:
        return "robot_obstacle"
    if b == -2:
        return "robot_wall"
    if b == n_robots:
        return "robot_human"
    return "robot_robot"


def mission_facts(dump: dict, env, probs, n_max: int, loop_mode: int,
                  method: str = "armchair") -> dict:
    """What one mission shows: the human's path against pi_hat's first prediction, event
    steps, the counts the campaign row must match, and the prediction check."""
    team = dump["team"]
    nr = dump["n_robots"]
    ev = dump["events"]
    cells = {s: c for s, _, c, _ in team}
    rem = {s: r for s, _, _, r in team}
    K = team[-1][0]
    pred0 = predict(env, probs, cells[0], rem[0], n_max, loop_mode)
    n = pred0["n"]
    # the planner's human beyond the prediction stays at h(n) (getTraj)
    depart = None
    for k in range(1, K + 1):
        if cells[k] != pred0["cells"][min(k, n)]:
            depart = k
            break
    off = [k for k in range(1, K + 1) if cells[k] != pred0["cells"][min(k, n)]]
    dist = max([abs(cells[k][0] - pred0["cells"][min(k, n)][0])
                + abs(cells[k][1] - pred0["cells"][min(k, n)][1]) for k in range(K + 1)])
    plans = {p[0]: p for p in dump["plans"]}
    pred_checked = pred_bad = pred_short = 0
    one_step_miss = one_step_n = 0
    for s, status, _, n_pred in dump["plans"]:
        # a plan of a new prediction: every MILP plan of ARMCHAIR, the first of open loop
        if status not in (PLAN_OPTIMAL, PLAN_FEASIBLE) or (method != "armchair" and s > 0):
            continue
        pr = pred0 if s == 0 else predict(env, probs, cells[s], rem[s], n_max, loop_mode)
        pred_checked += 1
        pred_bad += pr["n"] + 1 != n_pred
        pred_short += not pr["terminal"]  # stopped at a loop or the cap before F
        if method == "armchair" and s + 1 in cells and pr["n"] >= 1:
            one_step_n += 1
            one_step_miss += cells[s + 1] != pr["cells"][1]
    fb_steps = [e[0] for e in ev if e[1] == EV_FALLBACK]
    disc = [e[0] for e in ev if e[1] == EV_DISCONNECTION]
    # the plan tracked over step m-1 judges instant m
    disc_tracking_fb = [m for m in disc if m - 1 in plans and plans[m - 1][1] in FALLBACK_STATUSES]
    caps = [(e[0], e[2], e[4]) for e in ev if e[1] == EV_CAPTURE]
    colls = [(e[0], collision_kind(e[3], nr), e[5]) for e in ev if e[1] == EV_COLLISION]
    human_caps = {t for _, a, t in caps if a == nr}
    robbed = [t for _, a, t in caps if 0 <= a < nr and pred0["taken"] >> t & 1]
    return {
        "steps": K, "end_status": 1 if cells[K] == tuple(env.terminal) else 2,
        "pred_n": n, "pred_taken": pred0["taken"], "pred_terminal": pred0["terminal"],
        "arrival_offset": K - n, "depart_step": depart, "off_steps": off,
        "max_distance": dist,
        "human_took_predicted": human_caps == {e for e in range(env.n_targets)
                                               if pred0["taken"] >> e & 1},
        "disc_steps": disc, "disc_after_pred_end": [m for m in disc if m > n],
        "disc_tracking_fallback": disc_tracking_fb,
        "fallback_steps": fb_steps, "captures": caps, "collisions": colls,
        "pred_checked": pred_checked, "pred_mismatch": pred_bad, "pred_short": pred_short,
        "robots_took_predicted_human": robbed,
        "one_step_n": one_step_n, "one_step_miss": one_step_miss,
        "counts": {
            "steps": K,
            "targets_by_human": len(human_caps),
            "targets_by_robots": sum(1 for _, a, _ in caps if 0 <= a < nr),
            "collisions_sample": sum(1 for c in colls if c[2]),
            "collisions_strict": len(colls),
            "disconnections": len(disc),
            "planner_fallbacks": len(fb_steps),
        },
    }


def row_mismatch(facts: dict, row: dict) -> List[str]:
    return [f"{k}: replay {v}, row {row[k]}" for k, v in facts["counts"].items()
            if k in row and int(float(row[k])) != v]


# ------------------------------------------------------------------------------ replays


def table_paths(files: Sequence[str]) -> Tuple[Optional[str], Optional[str]]:
    for path in files:
        with open(path) as f:
            for ln in f:
                if not ln.startswith("#"):
                    break
                if ln.startswith("# tables "):
                    kv = dict(t.partition("=")[::2] for t in ln.split()[2:])
                    return kv.get("human"), kv.get("airl")
    return None, None


def config_sim_args(config: dict) -> List[str]:
    """armchair-sim options that reproduce a row file's fingerprint."""
    args = ["--capture-rule", config.get("capture_rule", "allocated")]
    eps = config.get("human_epsilon", "0")
    if float(eps) != 0.0:
        args += ["--human-epsilon", eps]
    if config.get("method") == "no-support":
        return args
    model = config.get("model", "ours")
    if model in ("ours", "paper"):
        return args + ["--model", model]
    args += ["--model", "ours"]
    for kv in config.get("switches", "").split(","):
        name, _, on = kv.partition(":")
        if name and on == "0":
            args += ["--without", name]
    return args


def loop_mode_of(config: dict) -> int:
    sw = dict(kv.partition(":")[::2] for kv in config.get("switches", "").split(",") if kv)
    if sw:
        return LOOP_SKIP_STAYS if sw.get("self-loop-guard") == "1" else LOOP_STOP
    return LOOP_STOP if config.get("model") == "paper" else LOOP_SKIP_STAYS


_HASHES: Dict[str, str] = {}


def file_hash(path: str) -> str:
    if path not in _HASHES:
        with open(path, "rb") as f:
            _HASHES[path] = hashlib.sha1(f.read()).hexdigest()
    return _HASHES[path]


def replay_one(scn: str, method: str, seed: int, sim_args: List[str], human: str,
               airl: str, tmp: str, cache: Optional[str] = None) -> dict:
    """Run one mission with a dump and parse it. With cache, the dump's team, plan and
    event lines are kept in cache/<key>.txt, the key a SHA-1 of the command and of the
    bytes of the sim, the scenario and the tables (so a rebuilt sim or new tables miss)."""
    # a name of its own: the same scenario, method and seed is replayed for several
    # configurations at once (a shared name let one job delete another's dump)
    fd, dump = tempfile.mkstemp(prefix=f"{scn}.{method}.{seed}.", suffix=".txt", dir=tmp)
    os.close(fd)
    scn_path = os.path.join(REPO, "scenarios", scn + ".scn")
    cmd = [SIM, "--scenario", scn_path, "--in-process",
           "--deterministic", "--method", method, "--seed", str(seed), "--mission-id",
           str(seed), "--dump", dump, "--table", human, *sim_args]
    if method != "no-support":
        cmd += ["--airl-table", airl]
    key = None
    if cache:
        files = [SIM, scn_path, os.path.join(REPO, human)] + \
            ([os.path.join(REPO, airl)] if method != "no-support" else [])
        key = hashlib.sha1(("\0".join(c for c in cmd if c != dump) + "\0" + "\0".join(
            file_hash(f) for f in files)).encode()).hexdigest()
        hit = os.path.join(cache, key + ".txt")
        if os.path.isfile(hit):
            with open(hit) as f:
                return parse_dump(f.read())
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        raise MechError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
    with open(dump) as f:
        text = f.read()
    os.unlink(dump)
    if cache and key:
        keep = "".join(ln for ln in text.splitlines(keepends=True)
                       if ln.startswith(("team ", "plan ", "event ", "#")))
        os.makedirs(cache, exist_ok=True)
        tmpf = os.path.join(cache, f".{key}.{os.getpid()}.tmp")
        with open(tmpf, "w") as f:
            f.write(keep)
        os.replace(tmpf, os.path.join(cache, key + ".txt"))
    return parse_dump(text)


# ------------------------------------------------------------------------------ tables


def is_guarantee(column: str) -> bool:
    """A plan-guarantee count of the rows (plans_samples_only, plans_unguaranteed, ...)."""
    return "guarant" in column or column.startswith("plans_samples")


def multi_ci(cols: "OrderedDict[str, List[float]]", resamples: int,
             seed: np.random.SeedSequence) -> Dict[str, dict]:
    """mean_ci of every column at once: one set of resamples for all (as
    campaign_aggregate.summarize), so a group costs one bootstrap."""
    names = list(cols)
    x = np.array([cols[c] for c in names], dtype=float).T
    if x.size == 0:
        return {c: {"n": 0, "mean": None, "lo": None, "hi": None} for c in names}
    lo, hi = ca.bootstrap_ci(x, resamples, seed)
    mean = x.mean(axis=0)
    return {c: {"n": int(x.shape[0]), "mean": float(mean[j]), "lo": float(lo[j]),
                "hi": float(hi[j])} for j, c in enumerate(names)}


def row_stats(groups, config: str, resamples: int, boot: int, guarantee_cols) -> dict:
    out = {}
    for (scn, meth), g in groups.items():
        rows = g["rows"]
        cols: "OrderedDict[str, List[float]]" = OrderedDict()

        def col(name, f=None, src=None):
            src = src or name
            cols[name] = [f(r) if f else float(r[src]) for r in rows]
        for c in ("steps", "targets_by_human", "targets_by_robots", "targets_total"):
            col(c)
        if meth != "no-support":
            col("disconnections")
            col("missions_disconnected", lambda r: float(float(r["disconnections"]) > 0))
            col("missions_disconnected_no_fallback",
                lambda r: float(float(r["disconnections"]) > 0
                                and float(r["planner_fallbacks"]) == 0))
            for c in ("planner_fallbacks", "plans_fallback_shifted", "plans_fallback_brake",
                      "plans_rejected_input", "redundant_visits", "redundant_any_pass"):
                if rows and c in rows[0]:
                    col(c)
            for view in ("sample", "strict"):
                col(f"collisions_{view}")
                for k in KINDS:
                    c = f"coll_{view}_{k}"
                    if rows and c in rows[0]:
                        col(c)
            for c in guarantee_cols:
                col(c)
        st = {"n": len(rows)}
        st.update(multi_ci(cols, resamples, label_seed(boot, scn, f"rows:{config}:{meth}")))
        out[(scn, meth)] = st
    return out


DIFF_METRICS = ("targets_total", "targets_by_robots", "collisions_sample", "collisions_strict",
                "disconnections", "redundant_visits", "planner_fallbacks", "steps")


def diffs(ga, gb, scn: str, ma: str, mb: str, label: str, resamples: int, boot: int) -> dict:
    """Paired A - B over the seeds in both groups, every metric on the same resamples."""
    a = {int(r["seed"]): r for r in ga["rows"]}
    b = {int(r["seed"]): r for r in gb["rows"]}
    common = sorted(set(a) & set(b))
    out = {"n": len(common)}
    out.update(multi_ci(OrderedDict((c, [float(a[s][c]) - float(b[s][c]) for s in common])
                                    for c in DIFF_METRICS), resamples,
                        label_seed(boot, scn, f"diff:{label}")))
    return out


def replay_stats(facts: List[dict], scn: str, label: str, env, resamples: int,
                 boot: int) -> dict:
    def m(name, vals):
        return mean_ci(vals, resamples, label_seed(boot, scn, f"replay:{label}:{name}"))
    n = len(facts)
    st = {"n": n,
          "pred_n": Counter(f["pred_n"] for f in facts).most_common(),
          "arrival_exact": m("exact", [f["arrival_offset"] == 0 for f in facts]),
          "arrival_early": m("early", [f["arrival_offset"] < 0 for f in facts]),
          "arrival_late": m("late", [f["arrival_offset"] > 0 for f in facts]),
          "arrival_offset": m("offset", [f["arrival_offset"] for f in facts]),
          "arrival_offsets": histogram([f["arrival_offset"] for f in facts]),
          "max_steps": m("maxsteps", [f["end_status"] == 2 for f in facts]),
          "departs": m("departs", [f["depart_step"] is not None for f in facts]),
          "depart_steps": histogram([f["depart_step"] for f in facts
                                     if f["depart_step"] is not None]),
          "off_steps": histogram([k for f in facts for k in f["off_steps"]]),
          "max_distance": histogram([f["max_distance"] for f in facts]),
          "took_predicted": m("tookpred", [f["human_took_predicted"] for f in facts]),
          "disc_steps": histogram([s for f in facts for s in f["disc_steps"]]),
          "disc_instants": sum(len(f["disc_steps"]) for f in facts),
          "disc_after_pred_end": sum(len(f["disc_after_pred_end"]) for f in facts),
          "disc_tracking_fallback": sum(len(f["disc_tracking_fallback"]) for f in facts),
          "disc_missions": sum(bool(f["disc_steps"]) for f in facts),
          "fallback_steps": histogram([s for f in facts for s in f["fallback_steps"]]),
          "pred_checked": sum(f["pred_checked"] for f in facts),
          "pred_mismatch": sum(f["pred_mismatch"] for f in facts),
          "pred_short": sum(f["pred_short"] for f in facts),
          "robbed": sum(len(f["robots_took_predicted_human"]) for f in facts),
          "robbed_missions": sum(bool(f["robots_took_predicted_human"]) for f in facts),
          "one_step_n": sum(f["one_step_n"] for f in facts),
          "one_step_miss": sum(f["one_step_miss"] for f in facts)}
    coll = {}
    for view in ("sample", "strict_only"):
        for k in KINDS:
            steps = [s for f in facts for s, kind, at in f["collisions"]
                     if kind == k and (at if view == "sample" else not at)]
            coll[f"{view}:{k}"] = {"count": len(steps), "steps": histogram(steps, 5),
                                   "missions": sum(any(kind == k and (at if view == "sample"
                                                                       else not at)
                                                       for _, kind, at in f["collisions"])
                                                   for f in facts)}
    st["collisions"] = coll
    return st


def target_table(facts: List[dict], env, n_robots: int) -> List[dict]:
    out = []
    for e in range(env.n_targets):
        typ, c, r = env.targets[e]
        human = robots = 0
        steps = []
        for f in facts:
            who = [(s, a) for s, a, t in f["captures"] if t == e]
            if who:
                s, a = who[0]
                human += a == n_robots
                robots += 0 <= a < n_robots
                steps.append(s)
        out.append({"target": e, "number": e + 1, "type": typ, "cell": [c, r], "human": human,
                    "robots": robots, "none": len(facts) - human - robots,
                    "median_step": float(np.median(steps)) if steps else None})
    return out


# ------------------------------------------------------------------------------ main


def discover(out: str, given: Sequence[str]) -> "OrderedDict[str, str]":
    cfg: "OrderedDict[str, str]" = OrderedDict()
    for g in given:
        name, sep, folder = g.partition("=")
        if not sep or not name or not folder:
            raise MechError(f"--config {g!r}: expected NAME=FOLDER")
        cfg[name] = folder
    if not cfg:
        for name in ("paper", "ours"):
            d = os.path.join(out, name)
            if os.path.isdir(d):
                cfg[name] = d
    if not cfg:
        raise MechError(f"{out}: neither paper/ nor ours/ (give --config NAME=FOLDER)")
    for name, d in cfg.items():
        if not os.path.isdir(d):
            raise MechError(f"--config {name}: {d}: no such folder")
    return cfg


def run(out: str, configs: "OrderedDict[str, str]", n_replay: int, jobs: int,
        resamples: int, boot: int, log=print, cache: Optional[str] = None
        ) -> Tuple[dict, str, int]:
    merged = OrderedDict()
    for name, d in configs.items():
        try:
            cols, groups = ca.merge([d])
        except ca.CampaignError as e:
            raise MechError(str(e))
        merged[name] = (cols, groups)
    guarantee = sorted({c for cols, _ in merged.values() for c in cols if is_guarantee(c)})
    res: dict = {"campaign": out, "configs": dict(configs), "replay_missions": n_replay,
                 "resamples": resamples, "boot_seed": boot, "rows": {}, "diffs": {},
                 "replays": {}, "replay_mismatches": []}
    for name, (cols, groups) in merged.items():
        g_cols = [c for c in guarantee if c in cols]
        for k, st in row_stats(groups, name, resamples, boot, g_cols).items():
            res["rows"][f"{name}|{k[0]}|{k[1]}"] = st
    scenarios = list(OrderedDict.fromkeys(k[0] for _, g in merged.values() for k in g))
    for scn in scenarios:
        for name, (_, groups) in merged.items():
            if (scn, "armchair") in groups and (scn, "open-loop") in groups:
                res["diffs"][f"{name}|{scn}|armchair-open-loop"] = diffs(
                    groups[(scn, "armchair")], groups[(scn, "open-loop")], scn, "armchair",
                    "open-loop", f"{name}:a-o", resamples, boot)
        if "paper" in merged and "ours" in merged:
            for meth in ("armchair", "open-loop"):
                gp, go = merged["paper"][1].get((scn, meth)), merged["ours"][1].get((scn, meth))
                if gp and go:
                    res["diffs"][f"paper-ours|{scn}|{meth}"] = diffs(
                        gp, go, scn, meth, meth, f"p-o:{meth}", resamples, boot)
    # replays
    tasks = []
    for name, (_, groups) in merged.items():
        for (scn, meth), g in groups.items():
            human, airl = table_paths(g["files"])
            if not human or not airl:
                raise MechError(f"{g['files'][0]}: no '# tables' line")
            if airl == "-":  # no support runs no planner: the prediction of a robot group
                airl = next((a for (s2, m2), g2 in groups.items() if s2 == scn
                             for a in [table_paths(g2["files"])[1]] if a and a != "-"), None)
                if airl is None:
                    for cand in (f"data/tables/{scn}.airl.tbl",
                                 f"tests/data/tables/{scn}.heur.airl.tbl"):
                        if os.path.isfile(os.path.join(REPO, cand)):
                            airl = cand
                            break
                if airl is None:
                    raise MechError(f"{scn}: no pi_hat table for the no-support prediction")
            rows = [r for r in g["rows"] if int(r["index"]) < n_replay]
            for r in rows:
                tasks.append((name, scn, meth, r, config_sim_args(g["config"]), human, airl,
                              g["config"]))
    if tasks and not os.access(SIM, os.X_OK):
        raise MechError(f"{SIM} not built (make)")
    log(f"campaign_mechanisms: replaying {len(tasks)} missions in-process, {jobs} jobs")
    envs, probs = {}, {}
    facts: Dict[Tuple[str, str, str], List[dict]] = {}
    bad = 0
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max(1, jobs)) as ex:
        futs = [(t, ex.submit(replay_one, t[1], t[2], int(t[3]["seed"]), t[4], t[5], t[6], tmp,
                              cache)) for t in tasks]
        for (name, scn, meth, row, _, human, airl, config), fu in futs:
            dump = fu.result()
            if scn not in envs:
                envs[scn] = load_env(os.path.join(REPO, "scenarios", scn + ".scn"))
            if airl not in probs:
                probs[airl] = load_probs(os.path.join(REPO, airl))
            n_max = int(config.get("horizon_max", "30"))
            f = mission_facts(dump, envs[scn], probs[airl], n_max, loop_mode_of(config), meth)
            f["n_robots"] = dump["n_robots"]
            mis = row_mismatch(f, row)
            if mis:
                bad += 1
                res["replay_mismatches"].append(f"{name} {scn} {meth} seed {row['seed']}: "
                                                + "; ".join(mis))
            facts.setdefault((name, scn, meth), []).append(f)
    bad += sum(f["pred_mismatch"] > 0 for fs in facts.values() for f in fs)
    for (name, scn, meth), fs in facts.items():
        st = replay_stats(fs, scn, f"{name}:{meth}", envs[scn], resamples, boot)
        st["targets"] = target_table(fs, envs[scn], fs[0]["n_robots"])
        res["replays"][f"{name}|{scn}|{meth}"] = st
    return res, markdown(res, merged, scenarios), bad


# ------------------------------------------------------------------------------ markdown


def _t(name: str, meth: str) -> str:
    return f"{ca.METHOD_TITLES.get(meth, meth)} ({CONFIG_TITLES.get(name, name)})"


def markdown(res: dict, merged, scenarios) -> str:
    L = [f"<!-- written by scripts/campaign_mechanisms.py {res['campaign']}; do not edit -->",
         "",
         f"Mechanisms of the campaign `{res['campaign']}` (configurations: "
         + ", ".join(f"{k} = `{v}`" for k, v in res["configs"].items()) + "). Mean (95 % "
         f"bootstrap CI, {res['resamples']} resamples, seed {res['boot_seed']}); shares in "
         "per cent of missions. **Rows**: every mission of the row files. **Replays**: missions "
         f"0..{res['replay_missions'] - 1} of each group run again in-process with a trajectory "
         "dump (`scripts/campaign_mechanisms.py`).", ""]
    n_rep = sum(v["n"] for v in res["replays"].values())
    L.append(f"Replays checked against their campaign rows (steps, targets by the human and "
             f"the robots, collisions in both views, disconnections, fallbacks): "
             f"{n_rep - len(res['replay_mismatches'])} of {n_rep} agree.")
    pc = sum(v["pred_checked"] for v in res["replays"].values())
    pm = sum(v["pred_mismatch"] for v in res["replays"].values())
    L.append(f"pi_hat's prediction recomputed here (Algorithm 1 on the AIRL table) against the "
             f"dump's `n_pred`, every plan of a new prediction: {pc - pm} of {pc} agree.")
    L.append("")
    for m in res["replay_mismatches"][:10]:
        L.append(f"- mismatch: {m}")
    if res["replay_mismatches"]:
        L.append("")
    for scn in scenarios:
        L.append(f"#### {ca.SCENARIO_TITLES.get(scn, scn)}: `{scn}`")
        L.append("")
        keys = [(name, meth) for name in res["configs"] for meth in ca.METHODS
                if f"{name}|{scn}|{meth}" in res["rows"]]
        # 1 captures and arrival
        L += ["**Who takes the targets; when the human reaches F** (rows)", "",
              "| Group | n | Targets by the human | Targets by robots | Steps K (arrival at F) |",
              "|---|---|---|---|---|"]
        for name, meth in keys:
            s = res["rows"][f"{name}|{scn}|{meth}"]
            L.append(f"| {_t(name, meth)} | {s['n']} | {fmt_ci(s['targets_by_human'])} | "
                     f"{fmt_ci(s['targets_by_robots']) if meth != 'no-support' else 'N/A'} | "
                     f"{fmt_ci(s['steps'], 2)} |")
        L.append("")
        rk = [(n, m) for n, m in keys if m != "no-support"]
        # 2 disconnections and fallbacks
        L += ["**Disconnections and fallbacks** (rows)", "",
              "| Group | Disconnections | Missions with one | ... and no fallback | "
              "Fallbacks | shifted | brake |", "|---|---|---|---|---|---|---|"]
        for name, meth in rk:
            s = res["rows"][f"{name}|{scn}|{meth}"]
            L.append(f"| {_t(name, meth)} | {fmt_ci(s['disconnections'])} | "
                     f"{fmt_share(s['missions_disconnected'])} | "
                     f"{fmt_share(s['missions_disconnected_no_fallback'])} | "
                     f"{fmt_ci(s.get('planner_fallbacks'))} | "
                     f"{fmt_ci(s.get('plans_fallback_shifted'))} | "
                     f"{fmt_ci(s.get('plans_fallback_brake'))} |")
        L.append("")
        # 3 collisions by kind and view
        L += ["**Collisions per kind, both views** (rows; sample = at the sampling instants, "
              "the paper's count; strict = at any physics substep)", "",
              "| Group | view | total | " + " | ".join(KIND_TITLES[k] for k in KINDS) + " |",
              "|---|---|---|" + "---|" * len(KINDS)]
        for name, meth in rk:
            s = res["rows"][f"{name}|{scn}|{meth}"]
            for view in ("sample", "strict"):
                L.append(f"| {_t(name, meth)} | {view} | {fmt_ci(s[f'collisions_{view}'])} | "
                         + " | ".join(fmt_ci(s.get(f"coll_{view}_{k}")) for k in KINDS) + " |")
        g_cols = sorted({c for name, meth in rk for c in res["rows"][f"{name}|{scn}|{meth}"]
                         if is_guarantee(c)})
        if g_cols:
            L += ["", "**Plan guarantee columns** (rows)", "",
                  "| Group | " + " | ".join(g_cols) + " |", "|---|" + "---|" * len(g_cols)]
            for name, meth in rk:
                s = res["rows"][f"{name}|{scn}|{meth}"]
                L.append(f"| {_t(name, meth)} | " + " | ".join(fmt_ci(s.get(c)) for c in g_cols)
                         + " |")
        L.append("")
        # 4 paired differences
        dk = [k for k in res["diffs"] if k.split("|")[1] == scn]
        if dk:
            L += ["**Paired differences** (rows, the same seeds): mean of A - B (95 % CI)", "",
                  "| A - B | n | " + " | ".join(DIFF_METRICS) + " |",
                  "|---|---|" + "---|" * len(DIFF_METRICS)]
            for k in dk:
                who, _, what = k.split("|")
                if who == "paper-ours":
                    title = f"{ca.METHOD_TITLES[what]}: paper - ours"
                else:
                    title = f"{CONFIG_TITLES.get(who, who)}: ARMCHAIR - open-loop"
                d = res["diffs"][k]
                L.append(f"| {title} | {d['n']} | " + " | ".join(fmt_ci(d[c])
                                                                   for c in DIFF_METRICS) + " |")
            L.append("")
        # 5 replays: the human against the prediction
        rkeys = [(name, meth) for name, meth in keys if f"{name}|{scn}|{meth}" in res["replays"]]
        if rkeys:
            L += ["**The human against pi_hat's first prediction** (replays; the prediction of "
                  "the plan at k = 0, Algorithm 1 with the configuration's loop rule; no support: "
                  "the same prediction, no robot)", "",
                  "| Group | n | predicted steps (missions) | arrives exactly | early | late | "
                  "arrival - predicted (missions) | leaves the path | first step off the path "
                  "(missions) | steps off the path (missions) | farthest from the predicted cell, "
                  "cells (missions) | takes the predicted targets |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
            for name, meth in rkeys:
                s = res["replays"][f"{name}|{scn}|{meth}"]
                pn = ", ".join(f"{v}: {c}" for v, c in s["pred_n"][:3])
                L.append(f"| {_t(name, meth)} | {s['n']} | {pn} | {fmt_share(s['arrival_exact'])}"
                         f" | {fmt_share(s['arrival_early'])} | {fmt_share(s['arrival_late'])} | "
                         f"{s['arrival_offsets']} | {fmt_share(s['departs'])} | "
                         f"{s['depart_steps']} | {s['off_steps']} | {s['max_distance']} | "
                         f"{fmt_share(s['took_predicted'])} |")
            L.append("")
            L += ["**When disconnections and fallbacks happen** (replays: instants, summed "
                  "over the missions)", "",
                  "| Group | missions with one | instants | after the predicted arrival | "
                  "tracking a fallback plan | steps of disconnections (instants) | steps of "
                  "fallbacks (plans) | one-step prediction misses | predictions short of F "
                  "(loop or cap) | robot captures of targets the first prediction gives the "
                  "human |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
            for name, meth in rkeys:
                if meth == "no-support":
                    continue
                s = res["replays"][f"{name}|{scn}|{meth}"]
                osm = (f"{s['one_step_miss']} of {s['one_step_n']}" if meth == "armchair"
                       else "-")
                L.append(f"| {_t(name, meth)} | {s['disc_missions']} of {s['n']} | "
                         f"{s['disc_instants']} | {s['disc_after_pred_end']} | "
                         f"{s['disc_tracking_fallback']} | {s['disc_steps']} | "
                         f"{s['fallback_steps']} | {osm} | {s['pred_short']} of "
                         f"{s['pred_checked']} | {s['robbed']} in {s['robbed_missions']} "
                         f"missions |")
            L.append("")
            L += ["**Collision steps per kind** (replays: pair-intervals; at the instant, and "
                  "between instants only; `step: count`, missions with one)", "",
                  "| Group | view | " + " | ".join(KIND_TITLES[k] for k in KINDS) + " |",
                  "|---|---|" + "---|" * len(KINDS)]
            for name, meth in rkeys:
                if meth == "no-support":
                    continue
                s = res["replays"][f"{name}|{scn}|{meth}"]
                for view, vt in (("sample", "at the instant"),
                                 ("strict_only", "between instants only")):
                    cells = []
                    for k in KINDS:
                        c = s["collisions"][f"{view}:{k}"]
                        cells.append("-" if not c["count"] else
                                     f"{c['count']} in {c['missions']} missions ({c['steps']})")
                    L.append(f"| {_t(name, meth)} | {vt} | " + " | ".join(cells) + " |")
            L.append("")
            L += ["**Who takes each target** (replays: missions; median step of the capture; "
                  "targets numbered from 1 in the scenario's order, as in the figures; cell "
                  "column,row)", "",
                  "| Group | " + " | ".join(
                      f"target {t['number']} ({'A' if t['type'] == 0 else 'B'} at "
                      f"{t['cell'][0]},{t['cell'][1]})"
                      for t in res["replays"][f"{rkeys[0][0]}|{scn}|{rkeys[0][1]}"]["targets"])
                  + " |",
                  "|---|" + "---|" * len(res["replays"][f"{rkeys[0][0]}|{scn}|{rkeys[0][1]}"]
                                         ["targets"])]
            for name, meth in rkeys:
                s = res["replays"][f"{name}|{scn}|{meth}"]
                cells = []
                for t in s["targets"]:
                    ms = "-" if t["median_step"] is None else f"{t['median_step']:g}"
                    cells.append(f"human {t['human']}, robots {t['robots']}, none {t['none']}"
                                 f" (step {ms})")
                L.append(f"| {_t(name, meth)} | " + " | ".join(cells) + " |")
            L.append("")
    return "\n".join(L) + "\n"


def _input_errors() -> tuple:
    """The offline package's errors for a bad scenario or table file."""
    from armchair_offline import scenario as scnmod, tables
    return (scnmod.ScenarioError, tables.TableError)


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.bool_,)):
        return bool(o)
    raise TypeError(type(o))


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description="Measure the mechanisms behind each difference "
                                             "with the paper from a campaign folder.")
    ap.add_argument("out", help="campaign folder of scripts/campaign_suite.sh (OUT/paper, "
                                "OUT/ours)")
    ap.add_argument("--out", dest="dest", help="output folder (default OUT/mechanisms)")
    ap.add_argument("--config", action="append", default=[], metavar="NAME=FOLDER",
                    help="a configuration folder (repeatable; default OUT/paper, OUT/ours)")
    ap.add_argument("--replay", type=int, default=DEFAULT_REPLAY,
                    help=f"missions 0..N-1 of each group replayed (default {DEFAULT_REPLAY}; "
                         "0: rows only)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                    help="replays at a time (default: the CPUs)")
    ap.add_argument("--resamples", type=int, default=ca.DEFAULT_RESAMPLES)
    ap.add_argument("--boot-seed", type=int, default=ca.DEFAULT_BOOT_SEED)
    ap.add_argument("--cache", metavar="DIR",
                    help="keep each replay's events in DIR and reuse them (keyed by the "
                         "command and the bytes of the sim, scenario and tables)")
    ap.add_argument("--doc", metavar="FILE",
                    help="also put the tables between FILE's campaign-mechanisms markers")
    ap.add_argument("--quiet", action="store_true", help="do not print the tables")
    a = ap.parse_args(argv)
    if a.replay < 0 or a.jobs < 1 or a.resamples < 1:
        print("campaign_mechanisms: --replay >= 0, --jobs >= 1, --resamples >= 1",
              file=sys.stderr)
        return 2
    try:
        configs = discover(a.out, a.config)
        res, md, bad = run(a.out, configs, a.replay, a.jobs, a.resamples, a.boot_seed,
                           log=(lambda s: None) if a.quiet else
                           (lambda s: print(s, file=sys.stderr)), cache=a.cache)
    except (MechError, OSError, ValueError, KeyError) + _input_errors() as e:
        print(f"campaign_mechanisms: {e}", file=sys.stderr)
        return 2
    dest = a.dest or os.path.join(a.out, "mechanisms")
    os.makedirs(dest, exist_ok=True)
    for name, text in (("mechanisms.md", md),
                       ("mechanisms.json", json.dumps(res, indent=1, default=_json_default))):
        tmp = os.path.join(dest, name + ".tmp")
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, os.path.join(dest, name))
    if a.doc:
        try:
            ca.replace_between_markers(a.doc, md, DOC_BEGIN, DOC_END)
        except (ca.CampaignError, OSError) as e:
            print(f"campaign_mechanisms: {e}", file=sys.stderr)
            return 2
    if not a.quiet:
        print(md)
    if bad:
        print(f"campaign_mechanisms: {bad} replays disagree with their rows or with the "
              f"recomputed prediction (see {dest}/mechanisms.md)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
