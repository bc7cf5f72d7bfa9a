#!/usr/bin/env python3
"""Seeded random scenarios of the paper's Appendix A distribution, for campaigns on layouts
nobody tuned for.

The obstacles and the terminal F are the fixed layout of env1/env2 (scenarios/env1_sparse.scn);
per layout: n_t ~ U{0..4} targets, n_B ~ U{0..n_t} of type B, the rest A, on distinct free
cells; the human's start uniform over the free cells that are no target (and not F); the robots
start as in env1 and env2, two cells from the human along an axis (outside her safety
region, linked to her), on the free ones of those four cells nearest to env1's robot
starts, else on the nearest free cells two cells (L-inf) from her. One numpy Generator (PCG64) seeded by --seed draws
everything, so the same seed gives the same files.

    python scripts/random_layouts.py --count 20 --seed 1 --out out/random_layouts
    python -m armchair_offline.export --scenarios out/random_layouts --out out/random_layouts

(the second command, which needs PyTorch, writes the pi* and pi_hat tables the sim and the
planner need for each file.) Exit 2 on bad usage.
"""
from __future__ import annotations

import os
import sys

import numpy as np
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

GRID = 7
BASE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenarios",
                    "env1_sparse.scn")


def read_base(path: str):
    """Obstacle set, terminal and robot starts of the base scenario (cells (c, r))."""
    with open(path) as f:
        lines = [ln.rstrip("\n") for ln in f]
    i = lines.index("map:")
    rows = [ln.split() for ln in lines[i + 1:i + 1 + GRID]]
    obst, robots, term = set(), {}, None
    for k, row in enumerate(rows):
        r = GRID - 1 - k
        for c, ch in enumerate(row):
            if ch == "O":
                obst.add((c, r))
            elif ch == "F":
                term = (c, r)
            elif ch.isdigit():
                robots[int(ch)] = (c, r)
    return obst, term, [robots[k] for k in sorted(robots)]


def make_layout(rng: np.random.Generator, obst, term, robot_starts):
    free = [(c, r) for r in range(GRID) for c in range(GRID)
            if (c, r) not in obst and (c, r) != term]
    n_t = int(rng.integers(0, 5))
    n_b = int(rng.integers(0, n_t + 1))
    picks = rng.choice(len(free), size=n_t, replace=False) if n_t else []
    targets = [free[int(k)] for k in picks]
    kinds = ["B"] * n_b + ["A"] * (n_t - n_b)
    rest = [a for a in free if a not in targets]
    human = rest[int(rng.integers(0, len(rest)))]
    taken = set(targets) | {human}
    robots = []
    c0, r0 = human
    ring = [(c0 + 2, r0), (c0 - 2, r0), (c0, r0 + 2), (c0, r0 - 2)]  # env1's start geometry
    for s in robot_starts:
        cand = sorted((a for a in ring if a in rest and a not in taken),
                      key=lambda a: (abs(a[0] - s[0]) + abs(a[1] - s[1]), a[1], a[0]))
        if not cand:
            cand = sorted((a for a in rest if a not in taken and
                           max(abs(a[0] - c0), abs(a[1] - r0)) >= 2),
                          key=lambda a: (max(abs(a[0] - c0), abs(a[1] - r0)),
                                         abs(a[0] - s[0]) + abs(a[1] - s[1]), a[1], a[0]))
        robots.append(cand[0])
        taken.add(cand[0])
    return targets, kinds, human, robots


def render(name: str, seed: int, index: int, obst, term, targets, kinds, human, robots) -> str:
    grid = [["." for _ in range(GRID)] for _ in range(GRID)]
    for c, r in obst:
        grid[r][c] = "O"
    grid[term[1]][term[0]] = "F"
    for (c, r), k in zip(targets, kinds):
        grid[r][c] = k
    grid[human[1]][human[0]] = "H"
    for i, (c, r) in enumerate(robots):
        grid[r][c] = str(i + 1)
    out = [f"# ARMCHAIR scenario: random layout {index} of scripts/random_layouts.py --seed {seed}",
           "# (Appendix A: fixed obstacles and F, n_t ~ U{0..4}, n_B ~ U{0..n_t}, random start).",
           f"name = {name}", "map:"]
    out += [" ".join(grid[r]) for r in range(GRID - 1, -1, -1)]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=20, help="layouts to write (default 20)")
    ap.add_argument("--seed", type=int, default=1, help="generator seed (default 1)")
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--base", default=BASE, help="scenario giving obstacles, F, robot starts")
    a = ap.parse_args(argv)
    if a.count < 1 or a.count > 1000:
        ap.error(f"--count {a.count}: must be 1..1000")
    obst, term, robot_starts = read_base(a.base)
    rng = np.random.Generator(np.random.PCG64(a.seed))
    os.makedirs(a.out, exist_ok=True)
    for k in range(a.count):
        targets, kinds, human, robots = make_layout(rng, obst, term, robot_starts)
        name = f"rand_s{a.seed}_{k:03d}"
        with open(os.path.join(a.out, name + ".scn"), "w") as f:
            f.write(render(name, a.seed, k, obst, term, targets, kinds, human, robots))
    print(f"{a.count} layouts in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
