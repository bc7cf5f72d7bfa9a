"""Figures of the AIRL evidence (issue 11): ``make offline-figures``.

    python -m armchair_offline.figures [--models data/models] [--out docs/figures/offline]
                                       [--seed 31337] [--n-envs 256]

From the committed pi_hat.pt (its g, h, absorbing state and the training records saved
with it) and fresh rollouts of pi_hat on new random environments (BatchEnv seed --seed,
actions seed --seed + 1, 30 steps of --n-envs environments):

1. ``airl_training.png``: discriminator loss, mean D on expert and on generator data, and
   corr(f, true step reward) per generator update.
2. ``g_heatmaps.png``: the learned g(s) over the grid of env1 and env2 for a few remaining
   target sets (all, one taken, none left).
3. ``f_vs_reward.png``: f(s, s') against the ground-truth step reward on the fresh rollout
   transitions, with their correlation.
4. ``f_by_event.png``: mean f of collect-B, collect-A, move, blocked move / idle collect and
   arrival at F transitions (fresh rollouts), with 95 % bootstrap intervals.

Also writes ``airl_evidence.json`` (the numbers behind the plots) in the same folder.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np
import torch

from . import airl as airl_mod
from . import export as export_mod
from . import scenario as scenario_mod
from .batch_env import BatchEnv
from .nets import load as load_nets
from .train import ROOT


def _f(m, obs, obs_next, terminal, gamma):
    h_abs = None
    if m.get("absorbing"):
        h_abs = torch.tensor(float(m["absorbing"]["h"]))
    return airl_mod.disc_f(m["g"], m["h"], obs, obs_next, terminal, gamma, h_abs)


@torch.no_grad()
def rollout_f(m, n_envs, seed, gamma):
    env = BatchEnv(n_envs, seed=seed)
    gen = torch.Generator().manual_seed(seed + 1)
    rows = []
    for _ in range(30):
        obs = env.obs()
        p = m["policy"].probs(obs)
        a = torch.multinomial(p, 1, generator=gen).squeeze(1)
        out = env.step(a)
        f = _f(m, obs, out["obs_next"], out["terminal"], gamma)
        kind = torch.full_like(a, 2)  # move
        kind[out["collected"] == 1] = 0  # collect B
        kind[out["collected"] == 0] = 1  # collect A
        stay = (out["collected"] < 0) & ((a == 4) | out["collision"])
        kind[stay] = 3
        kind[out["terminal"]] = 4  # arrival at F
        rows.append((f, out["reward64"].float(), kind))
    f = torch.cat([r[0] for r in rows]).numpy()
    r = torch.cat([r[1] for r in rows]).numpy()
    k = torch.cat([r[2] for r in rows]).numpy()
    return f, r, k


EVENTS = ("collect B", "collect A", "move", "blocked move / idle collect", "arrival at F")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", default=os.path.join(ROOT, "data", "models"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures", "offline"))
    ap.add_argument("--seed", type=int, default=31337)
    ap.add_argument("--n-envs", type=int, default=256)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = load_nets(os.path.join(a.models, "pi_hat.pt"))
    meta = m["meta"]
    gamma = float(meta["config"]["gamma"])
    hist = meta.get("history") or meta.get("last") or []
    os.makedirs(a.out, exist_ok=True)
    from .host import host_record
    ev = dict(models=os.path.relpath(a.models, ROOT), seed=a.seed, n_envs=a.n_envs,
              config=meta["config"], command="python -m armchair_offline.figures"
              + (f" --seed {a.seed}" if a.seed != 31337 else ""), host=host_record(1),
              load=[round(x, 2) for x in os.getloadavg()])

    # 1. training curves
    hist = [h for h in hist if "d_loss" in h]
    if not hist:
        hist = [dict(steps=0, d_loss=np.nan, d_exp=np.nan, d_pol=np.nan)]
    steps = np.array([h["steps"] for h in hist]) / 1e6
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(steps, [h["d_loss"] for h in hist], lw=0.8, label="D loss")
    ax[0].axhline(np.log(2), color="k", ls=":", lw=0.8, label="chance (ln 2)")
    ax[0].plot(steps, [h["d_exp"] for h in hist], lw=0.8, label="mean D, expert")
    ax[0].plot(steps, [h["d_pol"] for h in hist], lw=0.8, label="mean D, generator")
    ax[0].set_xlabel("generator env steps (millions)")
    ax[0].legend(fontsize=7)
    ax[0].set_title("discriminator")
    ax[1].plot(steps, [h.get("corr_f_r", np.nan) for h in hist], lw=0.8, color="C3")
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_xlabel("generator env steps (millions)")
    ax[1].set_title("corr(f, true step reward), each rollout")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "airl_training.png"), dpi=110)
    plt.close(fig)
    ev["last_updates"] = hist[-5:]

    # 2. g heat maps
    scns = [scenario_mod.load(os.path.join(ROOT, "scenarios", f"{n}.scn"))
            for n in ("env1_sparse", "env2_grouped")]
    fig, axes = plt.subplots(2, 3, figsize=(10, 6.6))
    ev["g_maps"] = {}
    for row, scn in zip(axes, scns):
        n_t = len(scn.targets)
        obs = export_mod.scenario_obs(scn)
        with torch.no_grad():
            g = m["g"](obs).numpy().reshape(1 << n_t, 49)
        full = (1 << n_t) - 1
        masks = [(full, "all targets left"), (full & ~1, "target 0 taken"), (0, "none left")]
        lo, hi = np.percentile(g, 2), np.percentile(g, 98)
        for ax, (mask, label) in zip(row, masks):
            img = g[mask].reshape(7, 7).copy()
            for r in range(7):
                for c in range(7):
                    if scn.obstacle[r][c]:
                        img[r, c] = np.nan
            im = ax.imshow(img, origin="lower", cmap="viridis", vmin=lo, vmax=hi)
            for e, (ty, c, r) in enumerate(scn.targets):
                if mask >> e & 1:
                    ax.text(c, r, "AB"[ty], ha="center", va="center", color="w", fontsize=9,
                            fontweight="bold")
            tc, tr = scn.terminal
            ax.text(tc, tr, "F", ha="center", va="center", color="r", fontsize=9)
            ax.set_title(f"{scn.name}: {label}", fontsize=8)
            ax.set_xticks(range(7))
            ax.set_yticks(range(7))
            ev["g_maps"][f"{scn.name}/mask{mask}"] = np.round(img, 4).tolist()
        fig.colorbar(im, ax=row.tolist(), shrink=0.8, label="g(s)")
    fig.savefig(os.path.join(a.out, "g_heatmaps.png"), dpi=110)
    plt.close(fig)

    # 3. and 4. fresh rollouts
    f, r, k = rollout_f(m, a.n_envs, a.seed, gamma)
    corr = float(np.corrcoef(f, r)[0, 1])
    ev["corr_f_true_reward"] = corr
    ev["transitions"] = int(len(f))
    fig, ax = plt.subplots(figsize=(5, 3.8))
    jit = np.random.default_rng(0).normal(0, 0.02, len(r))
    for e, name in enumerate(EVENTS):
        sel = k == e
        ax.scatter(r[sel] + jit[sel], f[sel], s=3, alpha=0.4, label=name)
    ax.set_xlabel("ground-truth step reward (jittered)")
    ax.set_ylabel("learned f(s, s')")
    ax.set_title(f"pi_hat rollouts: corr(f, r) = {corr:.2f}", fontsize=9)
    ax.legend(fontsize=6, markerscale=3)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "f_vs_reward.png"), dpi=110)
    plt.close(fig)

    rng = np.random.default_rng(12345)
    ev["f_by_event"] = {}
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for e, name in enumerate(EVENTS):
        x = f[k == e]
        if len(x) == 0:
            continue
        bs = x[rng.integers(0, len(x), (2000, len(x)))].mean(1)
        lo, hi = np.quantile(bs, [0.025, 0.975])
        ev["f_by_event"][name] = dict(mean=float(x.mean()), ci=[float(lo), float(hi)],
                                      n=int(len(x)))
        ax.bar(e, x.mean(), yerr=[[x.mean() - lo], [hi - x.mean()]], capsize=3)
    ax.set_xticks(range(len(EVENTS)))
    ax.set_xticklabels([f"{n}\n(n={ev['f_by_event'].get(n, {}).get('n', 0)})" for n in EVENTS],
                       fontsize=7)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("mean learned f(s, s')")
    ax.set_title("learned reward by transition type (pi_hat rollouts)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "f_by_event.png"), dpi=110)
    plt.close(fig)

    with open(os.path.join(a.out, "airl_evidence.json"), "w") as fh:
        json.dump(ev, fh, indent=1, sort_keys=True)
        fh.write("\n")
    print(f"figures: {a.out}: corr(f, r) = {corr:.3f} on {len(f)} transitions; f by event "
          + ", ".join(f"{n} {d['mean']:+.3f}" for n, d in ev["f_by_event"].items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
