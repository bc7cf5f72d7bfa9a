#!/usr/bin/env python3
"""Robustness to a human who deviates from pi*: the deviation sweep of
scripts/campaign_suite.sh deviation, as one plot per metric (docs/CAMPAIGN.md "Deviation").

    python scripts/campaign_deviation.py OUT [--missions N] [--resamples B] [--boot-seed S]
                                         [--readme README.md]

Reads OUT/deviation/eps-<E>/{paper,ours}/ (armchair-campaign --human-epsilon E) and, for
epsilon 0, OUT/paper and OUT/ours (the main rows: the same seeds; only missions 0..N-1 are
used, N = --missions, default 200). Series: ARMCHAIR with the paper configuration,
ARMCHAIR with ours, open-loop MIP (ours) and no robot support. Writes into OUT/deviation/:

    <metric>.png     per metric, one panel per environment: mean over the missions against
                     epsilon, 95 % bootstrap CI as error bars (campaign_aggregate's
                     bootstrap, B resamples, seed S)
    deviation.csv    scenario, series, epsilon, metric, n, mean, ci_lo, ci_hi
    deviation.md     the same as Markdown tables (one per environment); with --readme FILE
                     also put between FILE's "<!-- campaign-deviation:begin -->" and
                     "<!-- campaign-deviation:end -->" lines
"""

from __future__ import annotations

import csv
import glob
import os
import re
import sys
from collections import OrderedDict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_aggregate as ca  # noqa: E402
from atomic_out import AtomicWriteError, open_atomic, save_atomic, write_text_atomic  # noqa: E402
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

SERIES = (("paper", "armchair", "ARMCHAIR (paper config)", "tab:purple", "s"),
          ("ours", "armchair", "ARMCHAIR (ours)", "tab:blue", "o"),
          ("ours", "open-loop", "Open-loop MIP (ours)", "tab:orange", "^"),
          ("ours", "no-support", "No robot support", "tab:gray", "x"))
METRICS = (("targets_total", "Targets visited"),
           ("redundant_visits", "Redundant visits (allocated)"),
           ("redundant_any_pass", "Redundant visits (any-pass)"),
           ("collisions_sample", "Collisions (sample)"),
           ("collisions_strict", "Collisions (strict)"),
           ("disconnections", "Disconnections"))
ROBOT_ONLY = {"redundant_visits", "redundant_any_pass", "collisions_sample",
              "collisions_strict", "disconnections"}


def load(out: str, n: int):
    """{(scenario, config, method, eps): rows (indices < n)}."""
    data = {}
    sources = [(0.0, os.path.join(out, "paper"), "paper"), (0.0, os.path.join(out, "ours"), "ours")]
    for d in sorted(glob.glob(os.path.join(out, "deviation", "eps-*"))):
        m = re.fullmatch(r"eps-([0-9.]+)", os.path.basename(d))
        if not m:
            continue
        for cfg in ("paper", "ours"):
            sources.append((float(m.group(1)), os.path.join(d, cfg), cfg))
    for eps, d, cfg in sources:
        if not glob.glob(os.path.join(d, "*.shard-*-of-*.csv")):
            continue
        _, groups = ca.merge([d])
        for (scn, meth), g in groups.items():
            rows = [r for r in g["rows"] if int(r["index"]) < n]
            if rows:
                data[(scn, cfg, meth, eps)] = rows
    return data


def stats(data, resamples: int, boot_seed: int):
    out = []
    cols = [m for m, _ in METRICS]
    for (scn, cfg, meth, eps), rows in sorted(data.items()):
        x = np.array([[float(r[c]) for c in cols] for r in rows])
        lo, hi = ca.bootstrap_ci(x, resamples,
                                 ca.group_seed(boot_seed, scn, f"{cfg}/{meth}/{eps:g}"))
        mean = x.mean(axis=0)
        for j, c in enumerate(cols):
            out.append({"scenario": scn, "config": cfg, "method": meth, "epsilon": eps,
                        "metric": c, "n": len(rows), "mean": float(mean[j]),
                        "ci_lo": float(lo[j]), "ci_hi": float(hi[j])})
    return out


def main(argv=None) -> int:
    try:
        return _main(argv)
    except AtomicWriteError as e:  # a full disk: that file absent or the old one
        print(f"campaign_deviation: {e}", file=sys.stderr)
        return 1


def _main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description="Plot the human-deviation sweep.")
    ap.add_argument("out", help="the suite's folder (scripts/campaign_suite.sh --out)")
    ap.add_argument("--missions", type=int, default=200,
                    help="missions per point (indices 0..N-1; default 200)")
    ap.add_argument("--resamples", type=int, default=ca.DEFAULT_RESAMPLES)
    ap.add_argument("--boot-seed", type=int, default=ca.DEFAULT_BOOT_SEED)
    ap.add_argument("--readme", metavar="FILE",
                    help="also put deviation.md between FILE's campaign-deviation markers")
    ap.add_argument("--quiet", action="store_true", help="do not print the tables")
    a = ap.parse_args(argv)
    try:
        data = load(a.out, a.missions)
    except (ca.CampaignError, OSError, ValueError, KeyError) as e:
        print(f"campaign_deviation: {e}", file=sys.stderr)
        return 2
    if not any(k[3] > 0 for k in data):
        print(f"campaign_deviation: no {a.out}/deviation/eps-*/ rows "
              f"(scripts/campaign_suite.sh deviation)", file=sys.stderr)
        return 2
    st = stats(data, a.resamples, a.boot_seed)
    dev = os.path.join(a.out, "deviation")
    os.makedirs(dev, exist_ok=True)
    with open_atomic(os.path.join(dev, "deviation.csv"), newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["scenario", "series", "epsilon", "metric", "n", "mean", "ci_lo", "ci_hi"])
        for s in st:
            w.writerow([s["scenario"], f"{s['config']}/{s['method']}", f"{s['epsilon']:g}",
                        s["metric"], s["n"], f"{s['mean']:.6f}", f"{s['ci_lo']:.6f}",
                        f"{s['ci_hi']:.6f}"])
    by = {(s["scenario"], s["config"], s["method"], s["epsilon"], s["metric"]): s for s in st}
    scenarios = list(OrderedDict.fromkeys(k[0] for k in data))
    epsilons = sorted({k[3] for k in data})
    md = [f"<!-- written by scripts/campaign_deviation.py {a.out} --missions {a.missions} -->", ""]
    for scn in scenarios:
        md.append(f"**{ca.SCENARIO_TITLES.get(scn, scn)}**: mean (95 % bootstrap CI) per "
                  f"mission against the human's epsilon; missions 0..{a.missions - 1}\n")
        md.append("| Series | epsilon | n | " + " | ".join(t for _, t in METRICS) + " |")
        md.append("|" + "---|" * (len(METRICS) + 3))
        for cfg, meth, title, _, _ in SERIES:
            for e in epsilons:
                if (scn, cfg, meth, e, METRICS[0][0]) not in by:
                    continue
                cells = []
                for c, _ in METRICS:
                    s = by[(scn, cfg, meth, e, c)]
                    cells.append("N/A" if meth == "no-support" and c in ROBOT_ONLY else
                                 f"{s['mean']:.3f} ({s['ci_lo']:.3f}, {s['ci_hi']:.3f})")
                md.append(f"| {title} | {e:g} | {by[(scn, cfg, meth, e, METRICS[0][0])]['n']} | "
                          + " | ".join(cells) + " |")
        md.append("")
    write_text_atomic(os.path.join(dev, "deviation.md"), "\n".join(md))
    if a.readme:
        try:
            ca.replace_between_markers(a.readme, "\n".join(md), "<!-- campaign-deviation:begin -->",
                                       "<!-- campaign-deviation:end -->")
        except (ca.CampaignError, OSError) as e:
            print(f"campaign_deviation: {e}", file=sys.stderr)
            return 2

    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib
    matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))
    import matplotlib.pyplot as plt
    for c, title in METRICS:
        fig, axes = plt.subplots(1, len(scenarios), figsize=(4.6 * len(scenarios), 3.4),
                                 squeeze=False)
        for i, scn in enumerate(scenarios):
            ax = axes[0][i]
            for k, (cfg, meth, lab, col, mk) in enumerate(SERIES):
                if meth == "no-support" and c in ROBOT_ONLY:
                    continue
                pts = [(e, by[(scn, cfg, meth, e, c)]) for e in epsilons
                       if (scn, cfg, meth, e, c) in by]
                if not pts:
                    continue
                xs = np.array([e for e, _ in pts]) + (k - 1.5) * 0.006  # dodge
                ys = np.array([s["mean"] for _, s in pts])
                err = np.array([[s["mean"] - s["ci_lo"] for _, s in pts],
                                [s["ci_hi"] - s["mean"] for _, s in pts]])
                ax.errorbar(xs, ys, yerr=err, color=col, marker=mk, capsize=3, label=lab,
                            lw=1.2, ms=4)
            ax.set_title(f"{scn}", fontsize=9)
            ax.set_xlabel("human epsilon (probability of a uniformly random action)",
                          fontsize=8)
            ax.set_xticks(epsilons)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_ylabel(title + " per mission", fontsize=8)
        axes[0][0].legend(fontsize=7)
        fig.suptitle(f"{title}: mean and 95 % bootstrap CI, {a.missions} missions per point",
                     fontsize=9)
        fig.tight_layout()
        try:
            save_atomic(os.path.join(dev, f"{c}.png"), lambda tmp: fig.savefig(tmp, dpi=120))
        finally:
            plt.close(fig)
    if not a.quiet:
        print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
