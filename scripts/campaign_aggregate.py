#!/usr/bin/env python3
"""Merge the row files of an ARMCHAIR campaign and print the paper's tables (docs/CAMPAIGN.md).

    python scripts/campaign_aggregate.py DIR [DIR ...] [--out OUTDIR] [--resamples B]
                                         [--boot-seed S] [--expect-missions N]
                                         [--no-figure] [--quiet]

Reads every DIR/*.csv written by armchair-campaign (any shards, any scenarios and methods),
merges the shards of each (scenario, method) into one set of missions (a mission present
twice must have identical deterministic columns; shards of one group must share the
configuration fingerprint apart from the shard), and writes into OUTDIR (default: the
first DIR):

    merged.csv   every row, sorted by scenario, method, index (the columns of the rows)
    table.csv    scenario, method, metric, n, mean, ci_lo, ci_hi (long format)
    table.md     per environment, the paper's table (Tables 2 and 3): mean and 95 %
                 bootstrap CI per metric and method, both collision views, then the
                 speed of each method and the paper's own values for comparison
    table_vs_paper.md  the same, compact: each cell ours over the paper's (for a README)
    figure.png   methods compared per environment and metric (means, CI error bars)

and prints table.md on stdout.

Bootstrap: percentile interval (2.5 and 97.5 percentiles, numpy's linear interpolation) of
the mean over B resamples (default 10000) of the missions with replacement; the resamples
of a (scenario, method) come from numpy's PCG64 seeded by
SeedSequence([boot_seed, crc32(scenario), crc32(method)]) (boot_seed default 20240607), and
every metric of the group uses the same resamples. So a table depends only on the rows and
these two numbers, whatever the order of the files or the shards.

Library: read_rows(path), merge(paths), deterministic_columns(cols), summarize(groups, ...).
"""

from __future__ import annotations

import argparse
import csv
import glob
import io
import os
import sys
import zlib
from collections import OrderedDict
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

FORMAT_LINE = "# armchair-campaign 1"
METHODS = ("armchair", "open-loop", "no-support")
METHOD_TITLES = {"armchair": "ARMCHAIR", "open-loop": "Open-loop MIP",
                 "no-support": "No robot support"}
SCENARIO_TITLES = {"env1_sparse": "Environment 1 (sparse target distribution)",
                   "env2_grouped": "Environment 2 (grouped target distribution)"}
# (column, title, applies to no-support)
METRICS = (
    ("collisions_sample", "Collisions (sample)", False),
    ("collisions_strict", "Collisions (strict)", False),
    ("disconnections", "Disconnections", False),
    ("targets_total", "Targets", True),
    ("redundant_visits", "Redundant visits", False),
    ("targets_by_robots", "Targets by robots", False),
    ("planner_fallbacks", "Planner fallbacks", False),
    ("plans_samples_only", "Plans safe at the instants only", False),
)
MAIN_METRICS = ("collisions_sample", "collisions_strict", "disconnections", "targets_total",
                "redundant_visits")
DEFAULT_RESAMPLES = 10000
DEFAULT_BOOT_SEED = 20240607

# The paper's Tables 2 and 3 (mean, CI low, CI high); None = N/A. Its collisions are
# counted at the sampling instants (our "sample" view).
PAPER = {
    "env1_sparse": {
        "armchair": {"collisions": (0.001, 0.0, 0.003), "disconnections": (0.0, 0.0, 0.0),
                     "targets_total": (4.0, 4.0, 4.0), "redundant_visits": (0.0, 0.0, 0.0)},
        "open-loop": {"collisions": (0.58, 0.53, 0.63), "disconnections": (0.02, 0.01, 0.03),
                      "targets_total": (4.0, 4.0, 4.0),
                      "redundant_visits": (0.43, 0.40, 0.47)},
        "no-support": {"collisions": None, "disconnections": None,
                       "targets_total": (2.7, 2.6, 2.7), "redundant_visits": None},
    },
    "env2_grouped": {
        "armchair": {"collisions": (0.013, 0.007, 0.02), "disconnections": (0.0, 0.0, 0.0),
                     "targets_total": (3.444, 3.398, 3.489),
                     "redundant_visits": (0.0, 0.0, 0.0)},
        "open-loop": {"collisions": (0.004, 0.001, 0.008),
                      "disconnections": (0.181, 0.157, 0.205),
                      "targets_total": (2.384, 2.354, 2.415),
                      "redundant_visits": (0.0, 0.0, 0.0)},
        "no-support": {"collisions": None, "disconnections": None,
                       "targets_total": (2.393, 2.362, 2.424), "redundant_visits": None},
    },
}


class CampaignError(Exception):
    pass


# ------------------------------------------------------------------------------ reading


def deterministic_columns(columns: Sequence[str]) -> List[str]:
    """The columns that depend only on the configuration and the seed (not the *_ms
    timings)."""
    return [c for c in columns if not c.endswith("_ms")]


def parse_config(line: str) -> "OrderedDict[str, str]":
    out: "OrderedDict[str, str]" = OrderedDict()
    for tok in line.split():
        k, _, v = tok.partition("=")
        out[k] = v
    return out


def read_rows(path: str, builds: Optional[set] = None
              ) -> Tuple["OrderedDict[str, str]", List[str], List[Dict[str, str]]]:
    """(config, columns, rows) of one row file; a torn last line (a run killed while
    writing) is ignored, as the runner itself does on resume. builds (a set) receives the
    exe_fnv of every `# run` line (the builds that wrote the rows)."""
    with open(path, newline="") as f:
        text = f.read()
    if not text.startswith(FORMAT_LINE + "\n"):
        raise CampaignError(f"{path}: not an armchair-campaign row file")
    lines = text.split("\n")
    if not text.endswith("\n"):
        lines = lines[:-1]  # torn tail
    config = None
    body: List[str] = []
    for ln in lines:
        if not ln:
            continue
        if ln.startswith("# config "):
            config = parse_config(ln[len("# config "):])
        elif ln.startswith("# run "):
            if builds is not None:
                builds.add(parse_config(ln[len("# run "):]).get("exe_fnv", "?"))
        elif ln.startswith("#"):
            continue
        else:
            body.append(ln)
    if config is None or not body:
        raise CampaignError(f"{path}: no configuration line or no column header")
    reader = csv.DictReader(io.StringIO("\n".join(body) + "\n"))
    rows = list(reader)
    return config, list(reader.fieldnames or []), rows


def find_row_files(paths: Sequence[str]) -> List[str]:
    files: List[str] = []
    for p in paths:
        if os.path.isdir(p):
            files.extend(sorted(glob.glob(os.path.join(p, "*.shard-*-of-*.csv"))))
        elif os.path.isfile(p):
            files.append(p)
        else:
            raise CampaignError(f"{p}: no such file or folder")
    if not files:
        raise CampaignError(f"no row files (*.shard-*-of-*.csv) in {', '.join(paths)}")
    return files


def merge(paths: Sequence[str]):
    """Merge every row file found under paths. Returns (columns, groups) where groups maps
    (scenario, method) -> {"config": fingerprint without the shard, "rows": rows sorted by
    index, "files": [...]}. Raises CampaignError on inconsistent shards."""
    columns: Optional[List[str]] = None
    groups: Dict[Tuple[str, str], dict] = {}
    for path in find_row_files(paths):
        builds: set = set()
        config, cols, rows = read_rows(path, builds)
        if columns is None:
            columns = cols
        elif cols != columns:
            raise CampaignError(f"{path}: columns differ from the other files")
        key = (config.get("scenario", "?"), config.get("method", "?"))
        fp = OrderedDict((k, v) for k, v in config.items() if k != "shard")
        g = groups.setdefault(key, {"config": fp, "by_index": {}, "files": [],
                                    "builds": set()})
        g["builds"] |= builds
        if g["config"] != fp:
            diff = [k for k in set(fp) | set(g["config"]) if fp.get(k) != g["config"].get(k)]
            raise CampaignError(f"{path}: configuration differs from the other shards of "
                                f"{key[0]}/{key[1]} in {sorted(diff)}")
        g["files"].append(path)
        det = deterministic_columns(cols)
        for r in rows:
            idx = int(r["index"])
            old = g["by_index"].get(idx)
            if old is not None:
                bad = [c for c in det if old[c] != r[c]]
                if bad:
                    raise CampaignError(f"{path}: mission {idx} of {key[0]}/{key[1]} appears "
                                        f"twice with different {bad[:4]}")
                continue
            g["by_index"][idx] = r
    out = {}
    for key in sorted(groups, key=lambda k: (k[0], METHODS.index(k[1]) if k[1] in METHODS
                                              else 99, k[1])):
        g = groups[key]
        rows = [g["by_index"][i] for i in sorted(g["by_index"])]
        out[key] = {"config": g["config"], "rows": rows, "files": g["files"],
                    "builds": g["builds"]}
    return columns or [], out


# ------------------------------------------------------------------------------ statistics


def group_seed(boot_seed: int, scenario: str, method: str) -> np.random.SeedSequence:
    return np.random.SeedSequence([boot_seed, zlib.crc32(scenario.encode()),
                                   zlib.crc32(method.encode())])


def bootstrap_ci(x: np.ndarray, resamples: int, seed: np.random.SeedSequence,
                 level: float = 0.95, chunk: int = 500) -> Tuple[np.ndarray, np.ndarray]:
    """Percentile CI of the mean of every column of x (n missions x m metrics)."""
    n = x.shape[0]
    rng = np.random.Generator(np.random.PCG64(seed))
    means = np.empty((resamples, x.shape[1]))
    done = 0
    while done < resamples:
        b = min(chunk, resamples - done)
        idx = rng.integers(0, n, size=(b, n))
        means[done:done + b] = x[idx].mean(axis=1)
        done += b
    a = (1.0 - level) / 2.0
    lo = np.percentile(means, 100 * a, axis=0)
    hi = np.percentile(means, 100 * (1 - a), axis=0)
    return lo, hi


def summarize(groups, resamples=DEFAULT_RESAMPLES, boot_seed=DEFAULT_BOOT_SEED):
    """List of dicts: scenario, method, metric, n, mean, ci_lo, ci_hi, na (N/A for a
    robot metric of no-support)."""
    out = []
    cols = [m[0] for m in METRICS]
    for (scn, meth), g in groups.items():
        rows = g["rows"]
        n = len(rows)
        x = np.array([[float(r[c]) for c in cols] for r in rows], dtype=float)
        lo, hi = bootstrap_ci(x, resamples, group_seed(boot_seed, scn, meth))
        mean = x.mean(axis=0)
        for j, (c, _, for_ns) in enumerate(METRICS):
            out.append({"scenario": scn, "method": meth, "metric": c, "n": n,
                        "mean": float(mean[j]), "ci_lo": float(lo[j]), "ci_hi": float(hi[j]),
                        "na": meth == "no-support" and not for_ns})
    return out


def speed(groups):
    """Per (scenario, method): missions, CPU ms per mission, missions per CPU-second,
    mean / max plan step ms (predict + build + solve)."""
    out = []
    for (scn, meth), g in groups.items():
        rows = g["rows"]
        cpu = np.array([float(r["mission_cpu_ms"]) for r in rows])
        wall = np.array([float(r["mission_wall_ms"]) for r in rows])
        plans = np.array([float(r["plans"]) for r in rows])
        step_mean = np.array([float(r["plan_step_mean_ms"]) for r in rows])
        step_max = np.array([float(r["plan_step_max_ms"]) for r in rows])
        tot_plans = plans.sum()
        out.append({
            "scenario": scn, "method": meth, "n": len(rows),
            "cpu_ms_per_mission": float(cpu.mean()),
            "wall_ms_per_mission": float(wall.mean()),
            "missions_per_cpu_s": float(1000.0 / cpu.mean()) if cpu.mean() > 0 else float("inf"),
            "plan_step_mean_ms": float((step_mean * plans).sum() / tot_plans) if tot_plans else 0.0,
            "plan_step_max_ms": float(step_max.max()) if len(rows) else 0.0,
            "cpu_s_total": float(cpu.sum() / 1000.0),
        })
    return out


# ------------------------------------------------------------------------------ output


def fmt(v: float) -> str:
    return f"{v:.3f}"


def cell(s: dict) -> str:
    if s["na"]:
        return "N/A"
    return f"{fmt(s['mean'])} ({fmt(s['ci_lo'])}, {fmt(s['ci_hi'])})"


def paper_cell(v) -> str:
    if v is None:
        return "N/A"
    return f"{v[0]:g} ({v[1]:g}, {v[2]:g})"


def markdown(groups, stats, speeds, resamples, boot_seed) -> str:
    by = {(s["scenario"], s["method"], s["metric"]): s for s in stats}
    scenarios = list(OrderedDict.fromkeys(k[0] for k in groups))
    out = []
    for scn in scenarios:
        meths = [m for (s, m) in groups if s == scn]
        n = {m: len(groups[(scn, m)]["rows"]) for m in meths}
        seeds = sorted(int(r["seed"]) for m in meths for r in groups[(scn, m)]["rows"])
        out.append(f"### {SCENARIO_TITLES.get(scn, scn)}: `{scn}`\n")
        out.append(f"Missions per method: " + ", ".join(f"{METHOD_TITLES.get(m, m)} {n[m]}"
                                                       for m in meths) +
                   (f"; seeds {seeds[0]}..{seeds[-1]}" if seeds else "") +
                   f". Mean and 95 % bootstrap CI ({resamples} resamples, seed {boot_seed}).\n")
        head = "| Method | " + " | ".join(t for _, t, _ in METRICS) + " |"
        out.append(head)
        out.append("|" + "---|" * (len(METRICS) + 1))
        for m in meths:
            out.append(f"| {METHOD_TITLES.get(m, m)} | " +
                       " | ".join(cell(by[(scn, m, c)]) for c, _, _ in METRICS) + " |")
        out.append("")
        mixed = [m for m in meths if len(groups[(scn, m)].get("builds", ())) > 1]
        if mixed:
            out.append("**Warning**: the rows of " + ", ".join(mixed) + " come from several "
                       "builds of armchair-campaign (`# run exe_fnv` lines differ): the "
                       "code changed during the campaign.\n")
        if scn in PAPER:
            tab = "Table 2" if scn.startswith("env1") else "Table 3"
            out.append(f"The paper ({tab}; collisions at the sampling instants):\n")
            out.append("| Method | Collisions | Disconnections | Targets | Redundant visits |")
            out.append("|---|---|---|---|---|")
            for m in METHODS:
                p = PAPER[scn][m]
                out.append(f"| {METHOD_TITLES[m]} | {paper_cell(p['collisions'])} | "
                           f"{paper_cell(p['disconnections'])} | "
                           f"{paper_cell(p['targets_total'])} | "
                           f"{paper_cell(p['redundant_visits'])} |")
            out.append("")
    out.append("### Speed (from the rows' timings)\n")
    out.append("| Environment | Method | Missions | CPU ms / mission | Missions / CPU-s | "
               "Plan step mean ms | Plan step max ms | CPU s total |")
    out.append("|---|---|---|---|---|---|---|---|")
    for s in speeds:
        out.append(f"| {s['scenario']} | {METHOD_TITLES.get(s['method'], s['method'])} | "
                   f"{s['n']} | {s['cpu_ms_per_mission']:.1f} | {s['missions_per_cpu_s']:.2f} | "
                   f"{s['plan_step_mean_ms']:.1f} | {s['plan_step_max_ms']:.1f} | "
                   f"{s['cpu_s_total']:.1f} |")
    out.append("")
    return "\n".join(out)


def markdown_vs_paper(groups, stats) -> str:
    """Per environment one table, each cell "ours<br>paper" (the paper's collisions are
    the sampled view; its strict view does not exist)."""
    by = {(s["scenario"], s["method"], s["metric"]): s for s in stats}
    cols = (("collisions_sample", "collisions", "Collisions (sample)"),
            ("collisions_strict", None, "Collisions (strict)"),
            ("disconnections", "disconnections", "Disconnections"),
            ("targets_total", "targets_total", "Targets"),
            ("redundant_visits", "redundant_visits", "Redundant visits"))
    out = []
    for scn in OrderedDict.fromkeys(k[0] for k in groups):
        meths = [m for (s, m) in groups if s == scn]
        tab = ("Table 2" if scn.startswith("env1") else "Table 3") if scn in PAPER else None
        n = len(groups[(scn, meths[0])]["rows"]) if meths else 0
        out.append(f"**{SCENARIO_TITLES.get(scn, scn)}**, {n} missions per method: ours "
                   f"(mean, 95 % bootstrap CI)" + (f" over the paper's {tab}" if tab else "")
                   + "\n")
        out.append("| Method | " + " | ".join(c[2] for c in cols) + " |")
        out.append("|" + "---|" * (len(cols) + 1))
        for m in meths:
            cells = []
            for c, pk, _ in cols:
                ours = cell(by[(scn, m, c)])
                if tab and pk is not None:
                    cells.append(f"{ours}<br>*{paper_cell(PAPER[scn][m][pk])}*")
                elif tab:
                    cells.append(f"{ours}<br>*-*")
                else:
                    cells.append(ours)
            out.append(f"| {METHOD_TITLES.get(m, m)} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def write_merged(path: str, columns: Sequence[str], groups) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), lineterminator="\n")
        w.writeheader()
        for g in groups.values():
            for r in g["rows"]:
                w.writerow(r)


def write_table_csv(path: str, stats) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["scenario", "method", "metric", "n", "mean", "ci_lo", "ci_hi"])
        for s in stats:
            if s["na"]:
                w.writerow([s["scenario"], s["method"], s["metric"], s["n"], "NA", "NA", "NA"])
            else:
                w.writerow([s["scenario"], s["method"], s["metric"], s["n"],
                            f"{s['mean']:.6f}", f"{s['ci_lo']:.6f}", f"{s['ci_hi']:.6f}"])


def draw_figure(path: str, groups, stats) -> None:
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib
    matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
    import matplotlib.pyplot as plt

    by = {(s["scenario"], s["method"], s["metric"]): s for s in stats}
    scenarios = list(OrderedDict.fromkeys(k[0] for k in groups))
    titles = {c: t for c, t, _ in METRICS}
    colors = {"armchair": "tab:blue", "open-loop": "tab:orange", "no-support": "tab:gray"}
    fig, axes = plt.subplots(len(scenarios), len(MAIN_METRICS),
                             figsize=(3.0 * len(MAIN_METRICS), 2.8 * len(scenarios)),
                             squeeze=False)
    for i, scn in enumerate(scenarios):
        meths = [m for (s, m) in groups if s == scn]
        for j, met in enumerate(MAIN_METRICS):
            ax = axes[i][j]
            for x, m in enumerate(meths):
                s = by[(scn, m, met)]
                if s["na"]:
                    ax.text(x, 0, "N/A", ha="center", va="bottom", fontsize=8, color="gray")
                    continue
                err = [[s["mean"] - s["ci_lo"]], [s["ci_hi"] - s["mean"]]]
                ax.bar(x, s["mean"], color=colors.get(m, "tab:green"), yerr=err, capsize=4)
            ax.set_xticks(range(len(meths)))
            ax.set_xticklabels([METHOD_TITLES.get(m, m).replace(" ", "\n", 1) for m in meths],
                               fontsize=7)
            ax.set_title(titles[met], fontsize=9)
            if j == 0:
                ax.set_ylabel(scn, fontsize=9)
            ax.tick_params(axis="y", labelsize=7)
            top = max([by[(scn, m, met)]["ci_hi"] for m in meths
                       if not by[(scn, m, met)]["na"]] + [0.0])
            ax.set_ylim(0, top * 1.15 if top > 0 else 1.0)
    fig.suptitle("ARMCHAIR campaign: mean per mission, 95 % bootstrap CI", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


# ------------------------------------------------------------------------------ CLI


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Merge campaign shards; print and write the "
                                             "paper-style tables and a comparison figure.")
    ap.add_argument("dirs", nargs="+", help="folders (or row files) of armchair-campaign")
    ap.add_argument("--out", help="output folder (default: the first DIR)")
    ap.add_argument("--resamples", type=int, default=DEFAULT_RESAMPLES,
                    help=f"bootstrap resamples (default {DEFAULT_RESAMPLES})")
    ap.add_argument("--boot-seed", type=int, default=DEFAULT_BOOT_SEED,
                    help=f"bootstrap seed (default {DEFAULT_BOOT_SEED})")
    ap.add_argument("--expect-missions", type=int,
                    help="fail unless every group holds missions 0..N-1")
    ap.add_argument("--no-figure", action="store_true", help="do not draw figure.png")
    ap.add_argument("--quiet", action="store_true", help="do not print the table")
    a = ap.parse_args(argv)
    try:
        columns, groups = merge(a.dirs)
    except (CampaignError, OSError, ValueError, KeyError) as e:
        print(f"campaign_aggregate: {e}", file=sys.stderr)
        return 2
    if a.expect_missions is not None:
        bad = []
        for (scn, meth), g in groups.items():
            have = {int(r["index"]) for r in g["rows"]}
            missing = sorted(set(range(a.expect_missions)) - have)
            if missing:
                bad.append(f"{scn}/{meth}: {len(missing)} missing (first {missing[:5]})")
        if bad:
            print("campaign_aggregate: incomplete: " + "; ".join(bad), file=sys.stderr)
            return 1
    out = a.out or (a.dirs[0] if os.path.isdir(a.dirs[0]) else os.path.dirname(a.dirs[0]))
    os.makedirs(out, exist_ok=True)
    for (scn, meth), g in groups.items():
        if len(g["builds"]) > 1:
            print(f"campaign_aggregate: warning: {scn}/{meth}: rows from {len(g['builds'])} "
                  f"builds ({', '.join(sorted(g['builds']))})", file=sys.stderr)
    stats = summarize(groups, a.resamples, a.boot_seed)
    speeds = speed(groups)
    md = markdown(groups, stats, speeds, a.resamples, a.boot_seed)
    write_merged(os.path.join(out, "merged.csv"), columns, groups)
    write_table_csv(os.path.join(out, "table.csv"), stats)
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write(md)
    with open(os.path.join(out, "table_vs_paper.md"), "w") as f:
        f.write(markdown_vs_paper(groups, stats))
    if not a.no_figure:
        draw_figure(os.path.join(out, "figure.png"), groups, stats)
    if not a.quiet:
        print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
