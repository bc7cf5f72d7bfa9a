#!/usr/bin/env python3
"""Two armchair-campaign row files of the same missions (same scenario, method, seeds),
compared mission by mission (docs/PLANNER.md "The work bound by default"):

    python bench/campaign_pair.py A.csv B.csv [--resamples B] [--boot-seed S]
    python bench/campaign_pair.py --steps FILE [FILE ...]

Per metric: the mean per mission of A and of B with 95 % bootstrap CIs, the mean of the
paired difference B - A with its CI (the same resampled missions for every metric), and
how many missions differ. --steps reads the per-plan lines of armchair-campaign
--step-cpu (mission, step, status, CPU ms, wall ms) and prints the CPU time distribution.
"""

from __future__ import annotations

import argparse
import csv
import sys

import numpy as np

METRICS = ("collisions_strict", "collisions_sample", "disconnections", "targets_by_robots",
           "targets_total", "planner_fallbacks", "plans_fallback_shifted",
           "plans_fallback_brake", "plans_optimal", "plans_feasible", "plans", "steps")


def rows(path):
    with open(path, newline="") as f:
        config = ""
        body = []
        for ln in f:
            if ln.startswith("# config "):
                config = ln[len("# config "):].strip()
            elif not ln.startswith("#"):
                body.append(ln)
    return config, {int(r["index"]): r for r in csv.DictReader(body)}


def ci(rng_idx, v):
    means = v[rng_idx].mean(axis=1)
    return np.percentile(means, 2.5), np.percentile(means, 97.5)


def pair(a_path, b_path, resamples, seed):
    ca, ra = rows(a_path)
    cb, rb = rows(b_path)
    idx = sorted(set(ra) & set(rb))
    if not idx:
        sys.exit(f"campaign_pair: {a_path} and {b_path}: no mission in common")
    diff_cfg = [t for t in cb.split() if t not in ca.split()]
    print(f"A {a_path}\nB {b_path}\n{len(idx)} missions in common; B's config differs in: "
          f"{' '.join(diff_cfg) or '-'}")
    seeds_a = [ra[i]["seed"] for i in idx]
    if seeds_a != [rb[i]["seed"] for i in idx]:
        sys.exit("campaign_pair: the seeds differ")
    rng = np.random.Generator(np.random.PCG64(seed))
    boot = rng.integers(0, len(idx), size=(resamples, len(idx)))
    print("| metric per mission | A mean (95 % CI) | B mean (95 % CI) | B - A (95 % CI) | "
          "missions differing |")
    print("|---|---|---|---|---|")
    for m in METRICS:
        a = np.array([float(ra[i][m]) for i in idx])
        b = np.array([float(rb[i][m]) for i in idx])
        d = b - a
        (al, ah), (bl, bh), (dl, dh) = ci(boot, a), ci(boot, b), ci(boot, d)
        print(f"| {m} | {a.mean():.3f} ({al:.3f}, {ah:.3f}) | {b.mean():.3f} ({bl:.3f}, "
              f"{bh:.3f}) | {d.mean():+.3f} ({dl:+.3f}, {dh:+.3f}) | {int((d != 0).sum())} |")
    for m in ("plan_step_max_ms", "mission_cpu_ms"):
        a = np.array([float(ra[i][m]) for i in idx])
        b = np.array([float(rb[i][m]) for i in idx])
        print(f"| {m} (timing) | mean {a.mean():.1f}, max {a.max():.1f} | mean {b.mean():.1f}, "
              f"max {b.max():.1f} | | |")


def steps(paths):
    print("| file | plans | CPU ms median | p95 | p99 | max | steps > 300 ms | > 1 s | "
          "braking fallbacks |")
    print("|---|---|---|---|---|---|---|---|---|")
    for p in paths:
        v, st = [], []
        with open(p) as f:
            for ln in f:
                t = ln.split()
                if len(t) == 5:
                    st.append(int(t[2]))
                    v.append(float(t[3]))
        v = np.array(v)
        st = np.array(st)
        if not len(v):
            print(f"| {p} | 0 | | | | | | | |")
            continue
        print(f"| {p} | {len(v)} | {np.median(v):.1f} | {np.percentile(v, 95):.1f} | "
              f"{np.percentile(v, 99):.1f} | {v.max():.1f} | {int((v > 300).sum())} | "
              f"{int((v > 1000).sum())} | {int((st == 3).sum())} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--steps", action="store_true", help="the files are --step-cpu files")
    ap.add_argument("--resamples", type=int, default=10000)
    ap.add_argument("--boot-seed", type=int, default=20240607)
    o = ap.parse_args()
    if o.steps:
        steps(o.files)
    elif len(o.files) != 2:
        ap.error("two row files (A B), or --steps FILE...")
    else:
        pair(o.files[0], o.files[1], o.resamples, o.boot_seed)


if __name__ == "__main__":
    main()
