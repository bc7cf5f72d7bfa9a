"""Table 5 and the headline campaign rows over training seeds (issue 20):
``make train-seeds``, ``make campaign-seeds``.

    python -m armchair_offline.seeds train [--seeds 1 2 3] [--jobs J] [--shard i/n]
                                           [--out DIR] [--ref data] [--tablegen PATH]
                                           [--progress-s S] [-- TRAIN_ARGS...]
    python -m armchair_offline.seeds campaign [--seeds ...] [--missions 200] [--jobs J]
                                              [--out DIR] [--ref data] [--bin PATH]
    python -m armchair_offline.seeds table [--seeds ...] [--out DIR] [--ref data]

train     the whole pipeline for every seed K (``python -m armchair_offline.train --stage all
          --seed K --out DIR/seed-K TRAIN_ARGS``, its output in DIR/seed-K/train.log), then
          ``armchair-tablegen --models DIR/seed-K/models --out DIR/seed-K/tables`` (what
          ``make train`` does for data/), then DIR/seed-K/.done. J seeds at a time (threads
          of one process, each seed its own ``train`` process); ``--shard i/n`` takes the
          seeds at positions i, i+n, ... of --seeds (several machines, each its own shard,
          then copy the seed-K folders into one DIR). Resumable: a seed with .done is
          skipped, a stopped one resumes at its first unfinished stage (train.py skips the
          stages whose outputs exist; an interrupted stage reruns from its start). A progress
          line every S seconds (default 60): each running seed's stage and env steps;
          SIGTERM or Ctrl-C stops the running processes too (rerun to resume).
          Then ``table``.
campaign  the headline campaign rows (docs/CAMPAIGN.md; the README's "Our configuration"
          rows): ARMCHAIR, open-loop, no support on env1_sparse and env2_grouped, --missions
          per method (seeds 1..), ``--model ours``, with each finished seed's own tables
          (``armchair-campaign --human-table/--airl-table DIR/seed-K/tables/...``) and with
          the committed tables (--ref/tables), by scripts/campaign_parallel.sh (J jobs,
          resumable). The rows of one set of tables go to <run>/campaign-<sha12>/ (sha256 of
          its four tables: retrained tables never mix with old rows). Then ``table``.
table     DIR/seeds.md and DIR/seeds.csv: per Table 5 row (pi*, pi_hat, BC alone, the exact
          optimum) and metric, the mean, sample standard deviation (n - 1), min and max over
          the finished seeds, beside the committed run's mean and 95 % CI
          (--ref/offline_eval.json); the same for the argmax view. With campaign rows,
          DIR/campaign-seeds.md/.csv: per environment, method and metric the same statistics
          of the per-seed campaign means beside the committed tables' row (mean, 95 % CI).

The training seed of a run is read from its offline_eval.json (Table 5's environments are
Rng(20240501 + seed), train.py) and must match the folder's K. Exit status: 0; 1 when a
seed's pipeline or campaign failed, or ``table`` has no finished seed; 2 on bad arguments.
"""
from __future__ import annotations

import argparse
import csv
import glob
import hashlib
import json
import math
import os
import re
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EVAL_SEED_BASE = 20240501  # train.stage_eval: env_seed = 20240501 + seed
STAGES = ("ppo", "demos", "bc", "airl", "eval", "export", "tablegen")

# Table 5 rows: key in offline_eval.json ("optimum" is its own entry), title
ROWS = (("pi_star", "Synthetic human agent (pi*)"),
        ("pi_hat", "AIRL recovered (pi_hat)"),
        ("pi_bc", "Behaviour cloning alone (ablation)"),
        ("optimum", "Exact optimum (value iteration, greedy)"))
METRICS = (("ret", "Return"), ("length", "Trajectory length"), ("n_a", "Tar. A collection"),
           ("n_b", "Tar. B collection"), ("collisions", "Collisions"),
           ("terminal", "Reached F (fraction)"))

CAMPAIGN_SCENARIOS = ("env1_sparse", "env2_grouped")
CAMPAIGN_METHODS = ("armchair", "open-loop", "no-support")
CAMPAIGN_METRICS = (("collisions_sample", "Collisions (sample)"),
                    ("collisions_strict", "Collisions (strict)"),
                    ("disconnections", "Disconnections"), ("targets_total", "Targets"),
                    ("redundant_visits", "Redundant (allocated)"),
                    ("redundant_any_pass", "Redundant (any-pass)"))
METHOD_TITLES = {"armchair": "ARMCHAIR", "open-loop": "Open-loop MIP",
                 "no-support": "No robot support"}


class SeedsError(Exception):
    pass


_CHILDREN, _CHILDREN_LOCK = set(), threading.Lock()


def _call(cmd, **kw):
    """subprocess.call whose process is stopped with us (see _stop_children)."""
    p = subprocess.Popen(cmd, **kw)
    with _CHILDREN_LOCK:
        _CHILDREN.add(p)
    try:
        return p.wait()
    finally:
        with _CHILDREN_LOCK:
            _CHILDREN.discard(p)


def _stop_children(signum, _frame):
    """SIGTERM / SIGINT: stop the running train, tablegen and campaign processes (a rerun
    resumes), then exit 128 + signal."""
    with _CHILDREN_LOCK:
        kids = list(_CHILDREN)
    for p in kids:
        p.terminate()
    for p in kids:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
    print(f"seeds: stopped by signal {signum}; rerun the same command to resume",
          file=sys.stderr, flush=True)
    os._exit(128 + signum)


# ---- statistics ----------------------------------------------------------------------------

def spread(values):
    """n, mean, sample sd (n - 1; nan for one value), min, max of a list of numbers."""
    v = [float(x) for x in values]
    n = len(v)
    if n == 0:
        raise SeedsError("spread of no values")
    mean = sum(v) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return dict(n=n, mean=mean, sd=sd, min=min(v), max=max(v))


def _f(x, nd=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def _spread_cells(s):
    """The seeds, mean, sd, min and max cells of a markdown row, from a spread() record."""
    return f"{s['n']} | {_f(s['mean'])} | {_f(s['sd'])} | {_f(s['min'])} | {_f(s['max'])}"


def _write_md(path, lines):
    """Write the lines as a markdown file and return its text."""
    md = "\n".join(lines) + "\n"
    with open(path, "w") as f:
        f.write(md)
    return md


# ---- reading runs --------------------------------------------------------------------------

def seed_dir(out, k):
    return os.path.join(out, f"seed-{k}")


def read_eval(path):
    """offline_eval.json of a run (a clear error naming the file when it is not one)."""
    try:
        with open(path) as f:
            ev = json.load(f)
    except (OSError, ValueError) as e:
        raise SeedsError(f"{path}: {e}") from e
    for key in ("policies", "optimum", "env_seed"):
        if key not in ev:
            raise SeedsError(f"{path}: no '{key}' (not an offline_eval.json of train.py)")
    return ev


def eval_seed(ev):
    return int(ev["env_seed"]) - EVAL_SEED_BASE


def row_values(ev, row, metric, view="sampled"):
    """(mean, ci_lo, ci_hi) of one Table 5 row and metric; the argmax view has means only
    (ci None); None when the run has no such entry (e.g. no argmax view of the optimum)."""
    if view == "argmax":
        if row == "optimum":
            return None
        v = (ev.get("argmax") or {}).get(row, {}).get(metric)
        return None if v is None else (float(v), None, None)
    src = ev["optimum"] if row == "optimum" else ev["policies"].get(row, {})
    v = src.get(metric)
    return None if v is None else tuple(float(x) for x in v)


def finished_runs(out, seeds=None):
    """{seed: offline_eval dict} of the seed folders of OUT with a Table 5 (all seed-K
    folders, or only --seeds); checks that each run's recorded seed is K."""
    if seeds is None:
        seeds = sorted(int(m.group(1)) for d in glob.glob(os.path.join(out, "seed-*"))
                       if (m := re.fullmatch(r"seed-(\d+)", os.path.basename(d))))
    runs = {}
    for k in seeds:
        p = os.path.join(seed_dir(out, k), "offline_eval.json")
        if not os.path.exists(p):
            continue
        ev = read_eval(p)
        if eval_seed(ev) != k:
            raise SeedsError(f"{p}: Table 5 of training seed {eval_seed(ev)} (env_seed "
                             f"{ev['env_seed']}), not of seed {k}")
        runs[k] = ev
    return runs


def _config(path):
    """The training configuration saved with the weights (without seed, checkpoint), or
    None without torch or file (torch is imported only when there are weights)."""
    if not os.path.exists(path):
        return None
    try:
        import torch
        x = torch.load(path, map_location="cpu", weights_only=False)
    except Exception:
        return None
    cfg = dict((x.get("meta") or {}).get("config") or {})
    for k in ("seed", "checkpoint"):
        cfg.pop(k, None)
    return cfg


def config_differences(run_dir, ref_dir):
    """Per weights file, the configuration fields in which a run differs from the reference
    ({} when the same; None when it cannot be read)."""
    diffs = {}
    for name in ("pi_star.pt", "pi_hat.pt", "pi_bc.pt"):
        a = _config(os.path.join(run_dir, "models", name))
        b = _config(os.path.join(ref_dir, "models", name))
        if a is None or b is None:
            return None
        bad = sorted(k for k in set(a) | set(b) if repr(a.get(k)) != repr(b.get(k)))
        if bad:
            diffs[name] = {k: (a.get(k), b.get(k)) for k in bad}
    return diffs


# ---- Table 5 over seeds --------------------------------------------------------------------

def table5_stats(runs, ref, pool=False):
    """One record per (view, row, metric): the spread over the runs' means and the
    reference's mean and CI; with pool, also the spread over the runs and the reference
    together (pooled_*: when the reference is one more run of the same configuration)."""
    out = []
    for view in ("sampled", "argmax"):
        for row, title in ROWS:
            for metric, mtitle in METRICS:
                vals = [v[0] for v in (row_values(ev, row, metric, view)
                                       for _, ev in sorted(runs.items())) if v is not None]
                if not vals:
                    continue
                r = row_values(ref, row, metric, view) if ref is not None else None
                s = spread(vals)
                p = spread(vals + [r[0]]) if pool and r else None
                out.append(dict(view=view, row=row, title=title, metric=metric,
                                metric_title=mtitle, **s,
                                ref_mean=r[0] if r else None,
                                ref_ci_lo=r[1] if r else None, ref_ci_hi=r[2] if r else None,
                                pooled_n=p["n"] if p else None,
                                pooled_mean=p["mean"] if p else None,
                                pooled_sd=p["sd"] if p else None))
    return out


def write_table5(out, runs, ref, ref_dir, wanted=None, diffs=None, name="seeds"):
    """seeds.csv and seeds.md. The committed run is pooled with the seeds (columns "with the
    committed run") when it is one more run of their configuration: diffs says every seed's
    configuration equals the committed one and its seed is not among them."""
    pool = (ref is not None and bool(diffs) and all(d == {} for d in diffs.values())
            and eval_seed(ref) not in runs)
    stats = table5_stats(runs, ref, pool)
    with open(os.path.join(out, f"{name}.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["view", "row", "metric", "n_seeds", "mean", "sd", "min", "max",
                    "committed_mean", "committed_ci_lo", "committed_ci_hi", "pooled_n",
                    "pooled_mean", "pooled_sd"])
        for s in stats:
            w.writerow([s["view"], s["row"], s["metric"], s["n"]] +
                       [("" if s[k] is None or math.isnan(s[k]) else f"{s[k]:.6f}")
                        for k in ("mean", "sd", "min", "max", "ref_mean", "ref_ci_lo",
                                  "ref_ci_hi")] +
                       ["" if s["pooled_n"] is None else s["pooled_n"]] +
                       [("" if s[k] is None or math.isnan(s[k]) else f"{s[k]:.6f}")
                        for k in ("pooled_mean", "pooled_sd")])
    seeds = sorted(runs)
    ref_seed = eval_seed(ref) if ref is not None else None
    n_envs = sorted({int(ev.get("n_envs", 0)) for ev in runs.values()})
    lines = [f"Table 5 over training seeds: {len(seeds)} finished run(s), seeds "
             f"{', '.join(map(str, seeds))}"
             + (f" (asked: {', '.join(map(str, wanted))}; not finished: "
                f"{', '.join(str(k) for k in wanted if k not in runs) or 'none'})"
                if wanted else "") + "."]
    lines.append(f"Each run: the whole pipeline with its own seed (python -m armchair_offline."
                 f"train --stage all --seed K), Table 5 on its own {'/'.join(map(str, n_envs))}"
                 f" environments Rng(20240501 + K). Spread: mean, sample sd (n - 1), min and "
                 f"max of the runs' means.")
    if ref is not None:
        among = ref_seed in runs
        lines.append(f"Committed run ({os.path.relpath(ref_dir, ROOT) if ref_dir.startswith(ROOT) else ref_dir}"
                     f"/offline_eval.json): training seed {ref_seed}, {ref.get('n_envs')} "
                     f"environments; the committed seed is "
                     f"{'among' if among else 'not among'} the seeds above"
                     f"{'' if among else ' (so with it there are ' + str(len(seeds) + 1) + ' runs)'}.")
    if diffs:
        groups = {}  # the same differences for several seeds are said once
        for k, d in sorted(diffs.items()):
            groups.setdefault(repr(d), (d, []))[1].append(k)
        for d, ks in groups.values():
            who = ("Seed " if len(ks) == 1 else "Seeds ") + ", ".join(map(str, ks))
            if d is None:
                lines.append(f"{who}: training configuration not compared with the committed "
                             f"run's (no torch or no weights).")
            elif d:
                fields = "; ".join(f"{name}: " + ", ".join(f"{f} {a!r} (committed {b!r})"
                                                          for f, (a, b) in sorted(fd.items()))
                                   for name, fd in sorted(d.items()))
                lines.append(f"{who}: **training configuration differs from the committed "
                             f"run's** (the weights' saved configurations): {fields}.")
            else:
                lines.append(f"{who}: the committed run's training configuration (the "
                             f"configurations saved with the weights agree apart from the "
                             f"seed).")
    if pool:
        lines.append(f"The committed run is one more run of the same configuration: the last "
                     f"two columns are the mean and sd of all {len(runs) + 1} runs.")
    lines.append("")
    lines.append("| policy | metric | seeds | mean | sd | min | max | committed mean | "
                 "committed 95 % CI |" + (" all runs: mean | sd |" if pool else ""))
    lines.append("|---|---|---|---|---|---|---|---|---|" + ("---|---|" if pool else ""))
    for s in stats:
        if s["view"] != "sampled":
            continue
        ci = (f"({_f(s['ref_ci_lo'], 2)}, {_f(s['ref_ci_hi'], 2)})"
              if s["ref_ci_lo"] is not None else "")
        lines.append(f"| {s['title']} | {s['metric_title']} | {_spread_cells(s)} | "
                     f"{_f(s['ref_mean'])} | {ci} |" +
                     (f" {_f(s['pooled_mean'])} | {_f(s['pooled_sd'])} |" if pool else ""))
    lines += ["", "The argmax of each policy in the same environments (means):", "",
              "| policy | metric | seeds | mean | sd | min | max | committed |",
              "|---|---|---|---|---|---|---|---|"]
    for s in stats:
        if s["view"] == "argmax":
            lines.append(f"| {s['title']} | {s['metric_title']} | {_spread_cells(s)} | "
                         f"{_f(s['ref_mean'])} |")
    return _write_md(os.path.join(out, f"{name}.md"), lines), stats


# ---- campaign over seeds -------------------------------------------------------------------

def tables_of(run_dir):
    return {(scn, kind): os.path.join(run_dir, "tables", f"{scn}.{kind}.tbl")
            for scn in CAMPAIGN_SCENARIOS for kind in ("human", "airl")}


def tables_sha(run_dir):
    h = hashlib.sha256()
    for (scn, kind), p in sorted(tables_of(run_dir).items()):
        if not os.path.exists(p):
            raise SeedsError(f"{p}: missing (the run's tables)")
        with open(p, "rb") as f:
            h.update(f"{scn}.{kind}\n".encode() + hashlib.sha256(f.read()).digest())
    return h.hexdigest()[:12]


def campaign_dir(run_dir, label_dir=None):
    """Where the campaign rows of the run's tables go: <label_dir or run_dir>/campaign-<sha12>."""
    return os.path.join(label_dir or run_dir, f"campaign-{tables_sha(run_dir)}")


def read_campaign_table(path):
    """{(scenario, method, metric): (n, mean, ci_lo, ci_hi)} of a campaign_aggregate.py
    table.csv (NA rows left out)."""
    out = {}
    try:
        with open(path, newline="") as f:
            rd = csv.DictReader(f)
            need = {"scenario", "method", "metric", "n", "mean", "ci_lo", "ci_hi"}
            if not need <= set(rd.fieldnames or []):
                raise SeedsError(f"{path}: not a campaign table.csv (columns {rd.fieldnames})")
            for r in rd:
                if r["mean"] == "NA":
                    continue
                out[(r["scenario"], r["method"], r["metric"])] = (
                    int(r["n"]), float(r["mean"]), float(r["ci_lo"]), float(r["ci_hi"]))
    except OSError as e:
        raise SeedsError(f"{path}: {e}") from e
    return out


def campaign_stats(per_seed, ref):
    """per_seed: {seed: table}; ref: table or None -> records per (scenario, method,
    metric) present in every seed's table."""
    out = []
    for scn in CAMPAIGN_SCENARIOS:
        for meth in CAMPAIGN_METHODS:
            for metric, title in CAMPAIGN_METRICS:
                key = (scn, meth, metric)
                have = [t[key] for _, t in sorted(per_seed.items()) if key in t]
                if not have:
                    continue
                if len(have) != len(per_seed):
                    raise SeedsError(f"{scn}/{meth}/{metric}: in {len(have)} of "
                                     f"{len(per_seed)} seeds' campaign tables")
                s = spread([h[1] for h in have])
                r = ref.get(key) if ref else None
                out.append(dict(scenario=scn, method=meth, metric=metric, title=title,
                                missions=sorted({h[0] for h in have}), **s,
                                ref_n=r[0] if r else None, ref_mean=r[1] if r else None,
                                ref_ci_lo=r[2] if r else None, ref_ci_hi=r[3] if r else None))
    return out


def write_campaign(out, per_seed, ref, ref_label, name="seeds"):
    stats = campaign_stats(per_seed, ref)
    with open(os.path.join(out, f"campaign-{name}.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["scenario", "method", "metric", "n_seeds", "missions", "mean", "sd", "min",
                    "max", "committed_n", "committed_mean", "committed_ci_lo",
                    "committed_ci_hi"])
        for s in stats:
            w.writerow([s["scenario"], s["method"], s["metric"], s["n"],
                        "/".join(map(str, s["missions"]))] +
                       [("" if s[k] is None or math.isnan(s[k]) else f"{s[k]:.6f}")
                        for k in ("mean", "sd", "min", "max")] +
                       ["" if s["ref_n"] is None else s["ref_n"]] +
                       [("" if s[k] is None else f"{s[k]:.6f}")
                        for k in ("ref_mean", "ref_ci_lo", "ref_ci_hi")])
    missions = sorted({m for s in stats for m in s["missions"]})
    lines = [f"Headline campaign rows over training seeds (our configuration, `--model ours`): "
             f"{len(per_seed)} seed(s) ({', '.join(map(str, sorted(per_seed)))}), each with its "
             f"own pi* and pi_hat tables, {'/'.join(map(str, missions))} missions per method "
             f"(mission seeds from 1, the same missions for every seed); spread of the "
             f"per-seed means (sample sd, n - 1), beside {ref_label}: mean (95 % bootstrap CI)."]
    for scn in CAMPAIGN_SCENARIOS:
        rows = [s for s in stats if s["scenario"] == scn]
        if not rows:
            continue
        lines += ["", f"`{scn}`", "",
                  "| method | metric | seeds | mean | sd | min | max | committed tables |",
                  "|---|---|---|---|---|---|---|---|"]
        for s in rows:
            ref_cell = (f"{_f(s['ref_mean'])} ({_f(s['ref_ci_lo'])}, {_f(s['ref_ci_hi'])})"
                        if s["ref_mean"] is not None else "")
            lines.append(f"| {METHOD_TITLES[s['method']]} | {s['title']} | {_spread_cells(s)} "
                         f"| {ref_cell} |")
    return _write_md(os.path.join(out, f"campaign-{name}.md"), lines), stats


# ---- commands ------------------------------------------------------------------------------

def _shard(seeds, shard):
    if not shard:
        return list(seeds)
    m = re.fullmatch(r"(\d+)/(\d+)", shard)
    if not m or int(m.group(2)) < 1 or int(m.group(1)) >= int(m.group(2)):
        raise SeedsError(f"--shard {shard!r}: expected i/n with 0 <= i < n")
    i, n = int(m.group(1)), int(m.group(2))
    return [k for j, k in enumerate(seeds) if j % n == i]


def _fmt_s(t):
    t = int(t)
    return f"{t // 3600}h{t // 60 % 60:02d}m" if t >= 3600 else (
        f"{t // 60}m{t % 60:02d}s" if t >= 60 else f"{t}s")


_STAGE_RE = re.compile(r"^== stage (\w+)")
_STEPS_RE = re.compile(r"^\[(ppo|airl)\] upd (\d+)/(\d+) steps (\d+)")


def seed_progress(log_path):
    """(stage, detail) from a seed's train.log: the last stage started and, for ppo and
    airl, the last update line's env steps."""
    stage, detail = "starting", ""
    try:
        with open(log_path, errors="replace") as f:
            for line in f:
                m = _STAGE_RE.match(line)
                if m:
                    stage, detail = m.group(1), ""
                    if " done in " in line:
                        detail = "done"
                    elif "skipped" in line:
                        detail = "skipped"
                    continue
                m = _STEPS_RE.match(line)
                if m:
                    u, n = int(m.group(2)), int(m.group(3))
                    detail = f"update {u}/{n}, {int(m.group(4)):,} env steps"
                if line.startswith("tablegen:"):
                    stage, detail = "tablegen", ""
    except OSError:
        pass
    return stage, detail


def _run_seed(k, a, train_args, state):
    d = seed_dir(a.out, k)
    os.makedirs(d, exist_ok=True)
    log_path = os.path.join(d, "train.log")
    cmd = [sys.executable, "-m", "armchair_offline.train", "--stage", "all", "--seed", str(k),
           "--out", d, "--scenarios", a.scenarios] + train_args
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.join(ROOT, "offline") + (
        os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    state[k] = ("running", time.time())
    with open(log_path, "a") as log:
        log.write(f"train-seeds: {' '.join(cmd)} ({time.strftime('%Y-%m-%d %H:%M:%S')})\n")
        log.flush()
        rc = _call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=ROOT)
        if rc == 0:
            scns = sorted(glob.glob(os.path.join(a.scenarios, "*.scn")))
            tg = [a.tablegen, "--quiet", "--models", os.path.join(d, "models"), "--out",
                  os.path.join(d, "tables")] + scns
            log.write(f"tablegen: {' '.join(tg)}\n")
            log.flush()
            rc = _call(tg, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
    if rc == 0:
        with open(os.path.join(d, ".done"), "w") as f:
            f.write(" ".join(cmd) + "\n")
    state[k] = ("done" if rc == 0 else f"FAILED (exit {rc}, see {log_path})", time.time())
    return rc


def _pool(items, jobs, fn, progress, every_s):
    """Run fn(item) for every item, jobs at a time (threads: each fn runs a process);
    progress() printed every every_s seconds. Returns {item: rc}."""
    rcs, lock, it = {}, threading.Lock(), iter(items)

    def worker():
        while True:
            with lock:
                try:
                    x = next(it)
                except StopIteration:
                    return
            try:
                rcs[x] = fn(x)
            except Exception as e:  # a worker must not die silently
                print(f"train-seeds: {x}: {e}", file=sys.stderr, flush=True)
                rcs[x] = 1

    threads = [threading.Thread(target=worker, daemon=True) for _ in range(max(1, jobs))]
    for t in threads:
        t.start()
    last = time.time()
    while any(t.is_alive() for t in threads):
        time.sleep(0.2)
        if every_s > 0 and time.time() - last >= every_s:
            last = time.time()
            progress()
    return rcs


def cmd_train(a, train_args):
    if not os.access(a.tablegen, os.X_OK):
        raise SeedsError(f"--tablegen {a.tablegen}: not built (make {os.path.relpath(a.tablegen, ROOT)})")
    mine = _shard(a.seeds, a.shard)
    todo = [k for k in mine if not os.path.exists(os.path.join(seed_dir(a.out, k), ".done"))]
    done = [k for k in mine if k not in todo]
    t0 = time.time()
    print(f"train-seeds: seeds {' '.join(map(str, mine))}{' (shard ' + a.shard + ')' if a.shard else ''}"
          f" -> {a.out}; {len(done)} done already{' (' + ' '.join(map(str, done)) + ')' if done else ''}, "
          f"{len(todo)} to run, {a.jobs} at a time; train args: {' '.join(train_args) or '(none)'}",
          flush=True)
    state = {k: ("waiting", t0) for k in todo}

    def progress():
        parts = []
        for k in todo:
            st, since = state[k]
            if st == "running":
                stage, detail = seed_progress(os.path.join(seed_dir(a.out, k), "train.log"))
                parts.append(f"seed {k}: {stage}{' (' + detail + ')' if detail else ''}, "
                             f"{_fmt_s(time.time() - since)}")
            else:
                parts.append(f"seed {k}: {st}")
        n_done = sum(1 for k in todo if state[k][0] == "done") + len(done)
        print(f"train-seeds: {n_done}/{len(mine)} done, elapsed {_fmt_s(time.time() - t0)}; "
              + "; ".join(parts), flush=True)

    rcs = _pool(todo, a.jobs, lambda k: _run_seed(k, a, train_args, state), progress,
                a.progress_s)
    progress()
    failed = sorted(k for k, rc in rcs.items() if rc)
    for k in failed:
        print(f"train-seeds: seed {k} failed: {state[k][0]}", file=sys.stderr)
    rc = cmd_table(a)
    return 1 if failed else rc


def _run_campaign(label, run_dir, dest, a):
    """The headline rows with the tables of run_dir into dest (resumable); returns rc."""
    os.makedirs(dest, exist_ok=True)
    env = dict(os.environ, PY=sys.executable)
    for scn in CAMPAIGN_SCENARIOS:
        t = tables_of(run_dir)
        cmd = [os.path.join(ROOT, "scripts", "campaign_parallel.sh"), "--missions",
               str(a.missions), "--seed", "1", "--shards", str(max(1, a.jobs)), "--jobs",
               str(max(1, a.jobs)), "--out", os.path.join(dest, scn), "--scenarios", scn,
               "--methods", " ".join(CAMPAIGN_METHODS), "--bin", a.bin, "--no-aggregate",
               "--quiet", "--", "--model", "ours", "--human-table", t[(scn, "human")],
               "--airl-table", t[(scn, "airl")]]
        print(f"campaign-seeds: {label} {scn}: {a.missions} missions x "
              f"{len(CAMPAIGN_METHODS)} methods -> {os.path.join(dest, scn)}", flush=True)
        rc = _call(cmd, env=env, cwd=ROOT)
        if rc:
            return rc
    agg = [sys.executable, os.path.join(ROOT, "scripts", "campaign_aggregate.py")] + \
        [os.path.join(dest, s) for s in CAMPAIGN_SCENARIOS] + \
        ["--out", dest, "--expect-missions", str(a.missions), "--no-figure", "--quiet"]
    return _call(agg, env=env, cwd=ROOT)


def cmd_campaign(a):
    if not os.access(a.bin, os.X_OK):
        raise SeedsError(f"--bin {a.bin}: not built (make {os.path.relpath(a.bin, ROOT)})")
    runs = [k for k in a.seeds if os.path.exists(os.path.join(seed_dir(a.out, k), ".done"))]
    missing = [k for k in a.seeds if k not in runs]
    print(f"campaign-seeds: seeds {' '.join(map(str, runs)) or '(none)'} finished"
          + (f", not finished (left out): {' '.join(map(str, missing))}" if missing else "")
          + ("" if a.skip_ref else f"; and the committed tables ({a.ref}/tables)"), flush=True)
    todo = ([] if a.skip_ref else
            [("committed", a.ref, campaign_dir(a.ref, os.path.join(a.out, "committed")))]) + \
        [(f"seed {k}", seed_dir(a.out, k), campaign_dir(seed_dir(a.out, k))) for k in runs]
    failed = []
    for label, run_dir, dest in todo:
        t0 = time.time()
        rc = _run_campaign(label, run_dir, dest, a)
        print(f"campaign-seeds: {label}: {'done' if rc == 0 else f'FAILED (exit {rc})'} in "
              f"{_fmt_s(time.time() - t0)}", flush=True)
        if rc:
            failed.append(label)
    rc = cmd_table(a)
    return 1 if failed else rc


def cmd_table(a):
    os.makedirs(a.out, exist_ok=True)
    runs = finished_runs(a.out, a.seeds)
    ref_path = os.path.join(a.ref, "offline_eval.json")
    ref = read_eval(ref_path) if os.path.exists(ref_path) else None
    if not runs:
        print(f"seeds: no finished seed in {a.out} (seeds {' '.join(map(str, a.seeds))})",
              file=sys.stderr)
        return 1
    diffs = {k: config_differences(seed_dir(a.out, k), a.ref) for k in runs}
    md, _ = write_table5(a.out, runs, ref, a.ref, wanted=a.seeds, diffs=diffs, name=a.name)
    print(md, flush=True)
    print(f"seeds: wrote {os.path.join(a.out, a.name + '.md')} and {a.name}.csv")
    per_seed = {}
    for k in runs:
        try:
            p = os.path.join(campaign_dir(seed_dir(a.out, k)), "table.csv")
        except SeedsError:
            continue
        if os.path.exists(p):
            per_seed[k] = read_campaign_table(p)
    if per_seed:
        ref_table, ref_label = None, "no committed rows"
        try:
            p = os.path.join(campaign_dir(a.ref, os.path.join(a.out, "committed")), "table.csv")
            if os.path.exists(p):
                ref_table = read_campaign_table(p)
                ref_label = f"the committed tables' row ({a.ref}/tables, the same missions)"
        except SeedsError:
            pass
        md, _ = write_campaign(a.out, per_seed, ref_table, ref_label, name=a.name)
        print(md, flush=True)
        print(f"seeds: wrote {os.path.join(a.out, 'campaign-' + a.name + '.md')} and "
              f"campaign-{a.name}.csv")
    return 0


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    train_args = []
    if "--" in argv:
        i = argv.index("--")
        argv, train_args = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("command", choices=("train", "campaign", "table"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3],
                    help="training seeds (default 1 2 3; the committed run is seed 0)")
    ap.add_argument("--jobs", type=int, default=1, help="seeds (train) or campaign jobs at a time")
    ap.add_argument("--shard", help="train: i/n, this machine's share of --seeds")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "train-seeds"))
    ap.add_argument("--ref", default=os.path.join(ROOT, "data"),
                    help="the committed run (default data/)")
    ap.add_argument("--scenarios", default=os.path.join(ROOT, "scenarios"))
    ap.add_argument("--tablegen", default=os.path.join(ROOT, "build", "bin", "armchair-tablegen"))
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "armchair-campaign"))
    ap.add_argument("--missions", type=int, default=200, help="campaign missions per method")
    ap.add_argument("--skip-ref", action="store_true",
                    help="campaign: only the seeds' rows, not the committed tables' (run "
                         "them later, or elsewhere)")
    ap.add_argument("--name", default="seeds",
                    help="table: the files DIR/NAME.md, NAME.csv and campaign-NAME.md/.csv "
                         "(default seeds; another name keeps a table against another --ref)")
    ap.add_argument("--progress-s", type=float, default=60.0,
                    help="train: seconds between progress lines (0: none)")
    a = ap.parse_args(argv)
    if a.jobs < 1 or a.missions < 1:
        ap.error("--jobs and --missions must be >= 1")
    if len(set(a.seeds)) != len(a.seeds) or min(a.seeds) < 0:
        ap.error(f"--seeds {a.seeds}: distinct non-negative integers")
    if train_args and a.command != "train":
        ap.error("arguments after -- are for train")
    bad = [x for x in train_args if x.split("=")[0] in ("--seed", "--out", "--stage")]
    if bad:
        ap.error(f"train arguments {bad}: the seed, folder and stages are set per seed")
    for k in ("out", "ref", "scenarios", "tablegen", "bin"):
        setattr(a, k, os.path.abspath(getattr(a, k)))
    import signal
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, _stop_children)
    try:
        if a.command == "train":
            return cmd_train(a, train_args)
        if a.command == "campaign":
            return cmd_campaign(a)
        return cmd_table(a)
    except SeedsError as e:
        print(f"seeds: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
