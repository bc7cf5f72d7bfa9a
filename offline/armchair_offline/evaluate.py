"""Table 5 of the paper: pi* and pi_hat in the same new random environments.

Both policies play the same ``n`` environments (FORMATS.md procedure from ``Rng(env_seed)``,
a seed used nowhere else), each once, actions sampled (both policies get the same action
seed). Per metric: the mean over episodes and a 95 % percentile bootstrap confidence
interval (``n_boot`` resamples of the episodes with replacement, numpy
``default_rng(boot_seed)``). Metrics: trajectory length (steps), targets A and B collected,
collisions with walls or obstacles (blocked moves), return on the ground-truth rewards
(undiscounted sum, R_F included), and the fraction that reached F.
"""
from __future__ import annotations

import json

import numpy as np

from .demos import reference_envs, run_episodes

METRICS = (("length", "Trajectory length"), ("n_a", "Tar. A collection"),
           ("n_b", "Tar. B collection"), ("collisions", "Collisions"), ("ret", "Return"),
           ("terminal", "Reached F (fraction)"))

PAPER = {
    "pi_star": dict(length=(12.7, 12.3, 13.0), n_a=(0.68, 0.63, 0.73), n_b=(1.09, 1.02, 1.16),
                    collisions=(0.0, 0.0, 0.0), ret=(0.05, 0.01, 0.09)),
    "pi_hat": dict(length=(12.3, 11.9, 12.7), n_a=(0.61, 0.56, 0.66), n_b=(0.81, 0.75, 0.87),
                   collisions=(0.0, 0.0, 0.0), ret=(-0.85, -1.01, -0.70)),
}


def bootstrap_ci(x, n_boot: int, rng, level: float = 0.95):
    x = np.asarray(x, dtype=np.float64)
    idx = rng.integers(0, len(x), size=(n_boot, len(x)))
    means = x[idx].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, 1 - (1 - level) / 2])
    return float(x.mean()), float(lo), float(hi)


def evaluate(policies: dict, n: int = 1000, env_seed: int = 20240501, act_seed: int = 7,
             n_boot: int = 10000, boot_seed: int = 12345):
    envs = reference_envs(n, env_seed)
    out = dict(n_envs=n, env_seed=env_seed, act_seed=act_seed, n_boot=n_boot,
               boot_seed=boot_seed, ci="95% percentile bootstrap over episodes",
               available=dict(A=float(np.mean([sum(1 for t, _ in tg if t == 0)
                                               for tg, _ in envs])),
                              B=float(np.mean([sum(1 for t, _ in tg if t == 1)
                                               for tg, _ in envs]))),
               policies={})
    for name, pol in policies.items():
        r = run_episodes(pol, envs, act_seed)
        rng = np.random.default_rng(boot_seed)
        out["policies"][name] = {k: bootstrap_ci(r[k], n_boot, rng) for k, _ in METRICS}
    return out


def to_markdown(res, labels=None, command=""):
    labels = labels or {"pi_star": "Synthetic human agent (pi*)",
                        "pi_hat": "AIRL recovered (pi_hat)"}
    lines = [f"Table 5: {res['n_envs']} new random environments (Appendix A, "
             f"Rng({res['env_seed']})), both policies in the same environments, actions "
             f"sampled (seed {res['act_seed']}); mean and {res['ci']} "
             f"({res['n_boot']} resamples, seed {res['boot_seed']}). Targets available per "
             f"environment: A {res['available']['A']:.2f}, B {res['available']['B']:.2f}.",
             ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    lines += ["| policy | metric | mean | 95 % CI | paper mean | paper CI |",
              "|---|---|---|---|---|---|"]
    for name, met in res["policies"].items():
        for k, label in METRICS:
            m, lo, hi = met[k]
            p = PAPER.get(name, {}).get(k)
            ptxt = (f"{p[0]:.2f}", f"({p[1]:.2f}, {p[2]:.2f})") if p else ("", "")
            lines.append(f"| {labels.get(name, name)} | {label} | {m:.2f} | "
                         f"({lo:.2f}, {hi:.2f}) | {ptxt[0]} | {ptxt[1]} |")
    return "\n".join(lines) + "\n"


def write(res, md_path, json_path, command=""):
    with open(json_path, "w") as f:
        json.dump(res, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(md_path, "w") as f:
        f.write(to_markdown(res, command=command))
