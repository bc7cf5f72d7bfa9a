#!/usr/bin/env python3
"""Campaign over random layouts (make campaign-random; docs/CAMPAIGN.md "Random layouts").

    python scripts/campaign_random.py [--layouts N] [--seed S] [--base SCN] [--out DIR]
                                      [--jobs J] [--shard i/n] [--worst K]
                                      [--starts connected|free]
                                      [--aggregate-only] [--no-aggregate] [--quiet]

N layouts drawn from the Appendix A distribution (docs/FORMATS.md "The human MDP") on the
base scenario's obstacles and terminal F (default scenarios/env1_sparse.scn, the fixed
layout the policies were trained on): targets and human start as the training
environments, then the base's number of robots on free cells (not an obstacle, F, a target,
nor in the human's safety region, where the parsers reject a robot start), drawn one after
the other uniformly from the rest in ascending flat index; with --starts connected (the
default) the robots are drawn again (up to 1000 times, from the same generator) until the
start graph of the human and the robots is connected by the link rule of the metrics, as
in the paper's scenarios (--starts free keeps the first draw). Layout i uses the generator Rng(mix(mix(S, 2), i)) (FORMATS.md "Random numbers"),
whatever the shard, and keeps the base's parameters. Then, per layout:

  DIR/layouts/rnd_s<S>_<i>.scn     the scenario (checked by the Python parser)
  DIR/tables/rnd_s<S>_<i>.*.tbl    its tables, compiled by armchair-tablegen (no torch)
  DIR/rows/...csv                  one mission of each method (armchair, open-loop,
                                   no-support) by armchair-campaign, mission seed S + i

J processes at a time (default: the number of CPUs). --shard i/n runs the layouts with
index = i mod n only (one machine or Slurm task each, as make campaign's shards), without
the table; --aggregate-only then builds the table from every shard's rows. A rerun resumes
(a layout's mission already in its row file is not run again). The table (DIR/table.md,
printed): per method, the mean and 95 % bootstrap CI over all layouts of every metric of
the paper's tables (campaign_aggregate.summarize, its seeds), and the K worst layouts by
strict collisions then disconnections (armchair and open-loop).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import math
import os
import re
import subprocess
import sys
import time
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "offline"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

import campaign_aggregate as agg  # noqa: E402
from armchair_offline import mdp, rng as rng_mod, scenario as scenario_mod  # noqa: E402

METHODS = ("armchair", "open-loop", "no-support")
GRID = 7
PARAM_KEY = re.compile(r"^\s*([a-z_][a-z0-9_]*)\s*=")
NOT_PARAMS = ("name", "target", "obstacle")
MAX_START_DRAWS = 1000  # robot start draws per layout until the start is connected


def layout_name(seed: int, i: int) -> str:
    return f"rnd_s{seed}_{i}"


def base_param_lines(path: str):
    """The base file's parameter lines (key = value, not name/target/obstacle), as written."""
    out = []
    with open(path, "rb") as f:
        in_map = 0
        for raw in f.read().decode("latin-1").split("\n"):
            line = raw.rstrip("\r")
            if in_map:
                in_map -= 1
                continue
            if line.strip() == "map:":
                in_map = GRID
                continue
            m = PARAM_KEY.match(line.split("#", 1)[0])
            if m and m.group(1) not in NOT_PARAMS:
                out.append(line.split("#", 1)[0].rstrip())
    return out


def draw_layout(base, seed: int, i: int, connected: bool = True):
    """(targets [(type, c, r)], human start (c, r), robot starts [(c, r)]) of layout i."""
    g = rng_mod.Rng(rng_mod.mix(rng_mod.mix(seed, rng_mod.STREAM_ENV), i))
    env, start = mdp.random_env(mdp.Env.from_scenario(base), g)
    taken = {(c, r) for _, c, r in env.targets} | {tuple(start), tuple(base.terminal)}
    p = base.params  # the parsers' rule: no robot starts inside the human's safety region
    lim_x = (p.robot_size_m + p.human_size_x_m) / 2 + 1
    lim_y = (p.robot_size_m + p.human_size_y_m) / 2 + 1
    free = [(k % GRID, k // GRID) for k in range(GRID * GRID)
            if not base.obstacle[k // GRID][k % GRID] and (k % GRID, k // GRID) not in taken
            and not (abs(float(k % GRID - start[0])) < lim_x
                     and abs(float(k // GRID - start[1])) < lim_y)]
    for _ in range(MAX_START_DRAWS if connected else 1):
        rest = list(free)
        robots = [rest.pop(g.uniform_int(len(rest))) for _ in range(base.n_robots)]
        if not connected or start_connected(tuple(start), robots, p.comm_radius_m):
            break
    return env.targets, tuple(start), robots


def in_octagon(dx: float, dy: float, radius: float) -> bool:
    """Relative position inside the link octagon (vertices at k*45 deg on the circle of
    comm_radius_m; docs/PLANNER_MODEL.md "Connectivity")."""
    d = radius * math.cos(math.pi / 8)
    return all(math.cos((k + 0.5) * math.pi / 4) * dx + math.sin((k + 0.5) * math.pi / 4) * dy
               <= d for k in range(8))


def start_connected(human, robots, radius) -> bool:
    """The graph of the human and the robots at their start cells, links where the relative
    position is in the octagon, is connected (the metric's disconnection rule)."""
    nodes = [human] + list(robots)
    seen, todo = {0}, [0]
    while todo:
        u = todo.pop()
        for v in range(len(nodes)):
            if v not in seen and in_octagon(nodes[v][0] - nodes[u][0], nodes[v][1] - nodes[u][1],
                                            radius):
                seen.add(v)
                todo.append(v)
    return len(seen) == len(nodes)


def layout_text(base, params, name, targets, start, robots, seed, i, base_path) -> str:
    cells = [["O" if base.obstacle[r][c] else "." for c in range(GRID)] for r in range(GRID)]
    fc, fr = base.terminal
    cells[fr][fc] = "F"
    for t, c, r in targets:
        cells[r][c] = "A" if t == mdp.TARGET_A else "B"
    cells[start[1]][start[0]] = "H"
    for k, (c, r) in enumerate(robots):
        cells[r][c] = str(k + 1)
    lines = [f"# Random layout {i} of seed {seed} (scripts/campaign_random.py): obstacles, F",
             f"# and parameters of {os.path.relpath(base_path, ROOT)}; Appendix A targets "
             "and human start.", f"name = {name}"] + params + ["map:"]
    lines += [" ".join(cells[r]) for r in range(GRID - 1, -1, -1)]
    return "\n".join(lines) + "\n"


def write_if_changed(path: str, text: str) -> None:
    try:
        with open(path) as f:
            if f.read() == text:
                return
    except OSError:
        pass
    agg.write_text_atomic(path, text)


def progress(total, desc, quiet):
    """A tqdm bar with an ETA on a terminal (plain lines otherwise); None when quiet."""
    if quiet:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="job", mininterval=2.0,
                disable=None if sys.stderr.isatty() else False, file=sys.stderr)


def run_pool(cmds, jobs, desc, quiet):
    """Run every command (argv lists), jobs at a time; the failures as (cmd, output)."""
    bad = []
    bar = progress(len(cmds), desc, quiet)
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = {ex.submit(subprocess.run, c, capture_output=True, text=True): c for c in cmds}
        for fut in cf.as_completed(futs):
            r = fut.result()
            if r.returncode != 0:
                bad.append((futs[fut], r.stdout + r.stderr))
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    return bad


def run(a) -> int:
    base = scenario_mod.load(a.base)
    params = base_param_lines(a.base)
    shard_i, shard_n = a.shard
    idx = [i for i in range(a.layouts) if i % shard_n == shard_i]
    ldir, tdir, rdir = (os.path.join(a.out, d) for d in ("layouts", "tables", "rows"))
    for d in (ldir, tdir, rdir):
        os.makedirs(d, exist_ok=True)
    t0 = time.time()
    paths = {}
    for i in idx:
        name = layout_name(a.seed, i)
        targets, start, robots = draw_layout(base, a.seed, i, a.starts == "connected")
        p = os.path.join(ldir, name + ".scn")
        write_if_changed(p, layout_text(base, params, name, targets, start, robots, a.seed, i,
                                        a.base))
        scenario_mod.load(p)  # a layout the parsers reject is a bug here: stop
        paths[i] = p
    # tables: one armchair-tablegen per chunk of layouts (it skips unchanged files)
    todo = [paths[i] for i in idx
            if not all(os.path.exists(os.path.join(tdir, f"{layout_name(a.seed, i)}.{k}.tbl"))
                       for k in ("human", "airl"))]
    chunk = max(1, -(-len(todo) // (4 * a.jobs)))
    cmds = [[a.tablegen, "--quiet", "--models", a.models, "--out", tdir] + todo[k:k + chunk]
            for k in range(0, len(todo), chunk)]
    bad = run_pool(cmds, a.jobs, "tables", a.quiet)
    t1 = time.time()
    cmds = []
    for i in idx:
        name = layout_name(a.seed, i)
        for m in METHODS:
            cmds.append([a.campaign, "--scenario", paths[i], "--method", m, "--missions", "1",
                         "--seed", str(a.seed + i), "--out", rdir, "--quiet",
                         "--human-table", os.path.join(tdir, f"{name}.human.tbl"),
                         "--airl-table", os.path.join(tdir, f"{name}.airl.tbl")])
    bad += run_pool(cmds, a.jobs, "missions", a.quiet)
    t2 = time.time()
    for cmd, out in bad[:5]:
        print(f"campaign_random: failed: {' '.join(cmd)}\n{out.strip()}", file=sys.stderr)
    print(f"campaign_random: {len(idx)} layouts (shard {shard_i}/{shard_n}), tables "
          f"{t1 - t0:.1f} s, {len(cmds)} missions {t2 - t1:.1f} s, {a.jobs} jobs, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}", file=sys.stderr)
    return 1 if bad else 0


def worst_rows(groups, k):
    rows = []
    for (scn, meth), g in groups.items():
        if meth == "no-support":
            continue
        for r in g["rows"]:
            rows.append((int(r["collisions_strict"]), int(r["disconnections"]), scn, meth, r))
    rows.sort(key=lambda t: (-t[0], -t[1], t[2], METHODS.index(t[3])))
    return [t for t in rows if t[0] > 0 or t[1] > 0][:k]


def aggregate(a) -> int:
    _, groups = agg.merge([os.path.join(a.out, "rows")])
    pooled = {}
    for (scn, meth), g in groups.items():
        pooled.setdefault(("random", meth), {"rows": []})["rows"].extend(g["rows"])
    layouts = sorted({scn for scn, _ in groups})
    missing = [m for m in METHODS if ("random", m) not in pooled]
    if not pooled or missing:
        print(f"campaign_random: no rows for {missing or list(METHODS)} in {a.out}/rows",
              file=sys.stderr)
        return 1
    stats = agg.summarize({k: pooled[k] for m in METHODS for k in [("random", m)]},
                          resamples=a.resamples)
    by = {(s["method"], s["metric"]): s for s in stats}
    out = [f"Random layouts: {len(layouts)} layouts of seed {a.seed} on the obstacles and F "
           f"of {os.path.relpath(a.base, ROOT)}, one mission per layout and method (mission "
           f"seed {a.seed} + layout index); mean and 95 % bootstrap CI over the missions "
           f"({a.resamples} resamples, seed {agg.DEFAULT_BOOT_SEED}).", "",
           "| metric | " + " | ".join(agg.METHOD_TITLES[m] for m in METHODS) + " |",
           "|---" * (len(METHODS) + 1) + "|"]
    for col, title, _ in agg.METRICS:
        cells = []
        for m in METHODS:
            s = by[(m, col)]
            cells.append("N/A" if s["na"] else
                         f"{agg.fmt(s['mean'])} ({agg.fmt(s['ci_lo'])}, {agg.fmt(s['ci_hi'])})")
        out.append(f"| {title} | " + " | ".join(cells) + " |")
    out.append("| Targets in the layout | " + " | ".join(
        agg.fmt(sum(int(r["n_targets"]) for r in pooled[("random", m)]["rows"]) /
                len(pooled[("random", m)]["rows"])) for m in METHODS) + " |")
    out.append("| missions | " + " | ".join(str(len(pooled[("random", m)]["rows"]))
                                           for m in METHODS) + " |")
    worst = worst_rows(groups, a.worst)
    out += ["", f"Worst layouts by strict collisions, then disconnections ({len(worst)} with "
            f"any, at most {a.worst} listed):", "",
            "| layout | method | strict collisions | sample collisions | disconnections | "
            "targets | fallbacks |", "|---|---|---|---|---|---|---|"]
    for cs, dc, scn, meth, r in worst:
        out.append(f"| {scn} | {meth} | {cs} | {r['collisions_sample']} | {dc} | "
                   f"{r['targets_total']}/{r['n_targets']} | {r['planner_fallbacks']} |")
    if not worst:
        out.append("| (none) | | | | | | |")
    text = "\n".join(out) + "\n"
    try:
        agg.write_text_atomic(os.path.join(a.out, "table.md"), text)
    except OSError as e:
        print(f"campaign_random: {e}", file=sys.stderr)
        return 1
    print(text, end="")
    return 0


def parse_shard(s: str):
    m = re.fullmatch(r"(\d+)/(\d+)", s)
    if not m or int(m.group(2)) < 1 or int(m.group(1)) >= int(m.group(2)):
        raise argparse.ArgumentTypeError(f"--shard {s!r}: expected i/n with 0 <= i < n")
    return int(m.group(1)), int(m.group(2))


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 2)[2])
    ap.add_argument("--layouts", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--base", default=os.path.join(ROOT, "scenarios", "env1_sparse.scn"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "campaign", "random"))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--shard", type=parse_shard, default=(0, 1))
    ap.add_argument("--starts", choices=("connected", "free"), default="connected")
    ap.add_argument("--worst", type=int, default=10)
    ap.add_argument("--resamples", type=int, default=agg.DEFAULT_RESAMPLES)
    ap.add_argument("--models", default=os.path.join(ROOT, "data", "models"))
    ap.add_argument("--tablegen", default=os.path.join(ROOT, "build", "bin", "armchair-tablegen"))
    ap.add_argument("--campaign", default=os.path.join(ROOT, "build", "bin", "armchair-campaign"))
    ap.add_argument("--aggregate-only", action="store_true")
    ap.add_argument("--no-aggregate", action="store_true")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if a.layouts < 1 or a.jobs < 1 or a.worst < 0 or a.resamples < 1:
        ap.error("--layouts, --jobs and --resamples must be >= 1, --worst >= 0")
    if a.seed < 0:
        ap.error("--seed must be >= 0")
    for prog in (() if a.aggregate_only else (a.tablegen, a.campaign)):
        if not os.access(prog, os.X_OK):
            ap.error(f"{prog} missing (run make all)")
    try:
        scenario_mod.load(a.base)
    except scenario_mod.ScenarioError as e:
        ap.error(f"--base: {e}")
    rc = 0 if a.aggregate_only else run(a)
    if rc == 0 and not a.no_aggregate and (a.aggregate_only or a.shard == (0, 1)):
        rc = aggregate(a)
    return rc


if __name__ == "__main__":
    sys.exit(main())
