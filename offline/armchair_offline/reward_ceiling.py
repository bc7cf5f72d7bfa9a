"""What corr(f, true step reward) can reach at AIRL's optimum (issue 11 item 3).

    python -m armchair_offline.reward_ceiling [--models data/models]
        [--out docs/figures/offline] [--env-seed 424242] [--n-envs 200] [--episodes 4]
        [--act-seed 424243] [--boot 500] [--boot-seed 12345] [--no-figure]

At the AIRL optimum the discriminator's f*(s, a, s') is log pi_E(a|s) (Fu et al. 2018:
D = exp f / (exp f + pi) is 1/2 everywhere once pi = pi_E), i.e. the expert's soft
advantage, not the step reward r(s, a). This module measures, on fresh seeded rollouts of
pi* and of pi_hat (each of ``--n-envs`` new environments, FORMATS.md procedure from
``Rng(--env-seed)``, played ``--episodes`` times by each policy, actions sampled from a
torch generator seeded ``--act-seed``), the Pearson correlation with r of:

- ``f``: the learned f(s, s') = g(s) + gamma h(s') - h(s) of pi_hat.pt;
- ``g(s)``: its state-only part (f with the shaping removed), also against the reward of the
  step before and the step after, and ``g(s')`` against r;
- ``log pi*(a|s)``: the f of AIRL's optimum for this expert;
- the exact soft advantage A = Q - V and soft Q of the true reward (soft value iteration per
  environment over its states (remaining set, cell), no step limit, F absorbing with value
  0, as the project's exact optimum ``heuristic.q_values``) at the temperature ``alpha_fit``
  whose soft-optimal policy fits pi*'s actions best (maximum likelihood), and at alpha = 1
  (the entropy weight of the paper's D); the hard advantage and Q (alpha -> 0);
- ``r shaped``: r + gamma Phi(s') - Phi(s) with Phi = the value of the targets still in the
  world (Phi = 0 at F): the same task (same optimal and soft-optimal policies, same
  advantages) with the target rewards moved to "arriving at F with targets left".

and a shaping-invariant measure: over episodes, the correlation of the discounted return of
each measure with the true discounted return after subtracting each environment's mean
(every episode of one environment has the same start, so a potential's start term cancels;
for a soft-optimal expert sum_t gamma^t log pi(a_t|s_t) = (G_r - V(s_0)) / alpha exactly).

95 % intervals: percentile bootstrap over episodes (``--boot`` resamples, numpy
``default_rng(--boot-seed)``). Writes ``reward_ceiling.json`` and ``reward_ceiling.png``
into ``--out`` and prints the table.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

import numpy as np

from . import heuristic, mdp

GRID = 7
N_CELLS = 49
N_ACTIONS = 5
EVENTS = ("collect B", "collect A", "move", "blocked move / idle collect", "arrival at F")


# ---- exact values of the true reward ---------------------------------------------------------

def env_of(targets) -> mdp.Env:
    """The fixed-layout MDP with targets [(type, flat cell)] (the start is not part of it)."""
    return mdp.fixed_layout_env().with_targets([(int(t), int(c) % GRID, int(c) // GRID)
                                                for t, c in targets])


def model(env: mdp.Env):
    """(next mask, next cell, reward, terminal), each [2^n][49][5] (heuristic.transitions)."""
    return heuristic.transitions(env)


def _popcount(m: int) -> int:
    return bin(m).count("1")


def hard_q(mod, gamma: float, tol: float = 1e-12, max_iter: int = 100000):
    """Optimal Q [2^n][49][5] of a model by value iteration (the same iteration as
    heuristic.q_values, on a model already built)."""
    nm, ni, rw, term = mod
    v = np.zeros(nm.shape[:2], dtype=np.float64)
    for _ in range(max_iter):
        q = rw + gamma * np.where(term, 0.0, v[nm, ni])
        nv = q.max(axis=2)
        if np.max(np.abs(nv - v)) < tol:
            return rw + gamma * np.where(term, 0.0, nv[nm, ni])
        v = nv
    raise RuntimeError("hard_q: value iteration did not converge")


def _logsumexp(z, axis):
    mx = z.max(axis=axis, keepdims=True)
    return (mx + np.log(np.exp(z - mx).sum(axis=axis, keepdims=True))).squeeze(axis)


def soft_q(mod, gamma: float, alpha: float, tol: float = 1e-10, max_iter: int = 500):
    """Soft-optimal Q and V at temperature alpha > 0: Q = r + gamma V(s') (0 after F),
    V = alpha log sum_a exp(Q / alpha); the soft-optimal policy is exp((Q - V) / alpha).

    Exact, by soft policy iteration (policy evaluation by a linear solve) one remaining set
    at a time, in order of fewer remaining targets: a collect only leads to a smaller set,
    whose values are then known, so each set is a 49-state problem. Stops when V changes by
    less than tol relative to max |V|. Converges for any alpha
    (plain soft value iteration needs ~1/(1 - gamma) sweeps when alpha log 5 > |R_M|).
    Returns (Q [2^n][49][5], V [2^n][49])."""
    if not alpha > 0:
        raise ValueError(f"soft_q: alpha must be > 0, got {alpha}")
    nm, ni, rw, term = mod
    n_m = nm.shape[0]
    Q = np.zeros(nm.shape, dtype=np.float64)
    V = np.zeros((n_m, N_CELLS), dtype=np.float64)
    rows = np.repeat(np.arange(N_CELLS), N_ACTIONS)
    eye = np.eye(N_CELLS)
    for m in sorted(range(n_m), key=_popcount):
        same = (nm[m] == m) & ~term[m]
        other = (nm[m] != m) & ~term[m]
        base = rw[m] + gamma * np.where(other, V[nm[m], ni[m]], 0.0)  # [49, 5]
        logp = np.full((N_CELLS, N_ACTIONS), -math.log(N_ACTIONS))
        v_old = None
        for _ in range(max_iter):
            p = np.exp(logp)
            P = np.zeros((N_CELLS, N_CELLS))
            np.add.at(P, (rows, ni[m].ravel()), (p * same).ravel())
            c = (p * (base - alpha * logp)).sum(axis=1)
            v = np.linalg.solve(eye - gamma * P, c)
            q = base + gamma * np.where(same, v[ni[m]], 0.0)
            z = q / alpha
            logp = z - _logsumexp(z, 1)[:, None]
            if v_old is not None and np.max(np.abs(v - v_old)) < tol * max(1.0, np.max(np.abs(v))):
                break
            v_old = v
        else:
            raise RuntimeError(f"soft_q: policy iteration did not converge (alpha {alpha})")
        Q[m] = q
        V[m] = alpha * _logsumexp(q / alpha, 1)
    return Q, V


def soft_log_policy(Q, V, alpha):
    """log pi_alpha(a|s) = (Q - V) / alpha."""
    return (Q - V[..., None]) / alpha


def fit_alpha(models, idx, actions, gamma, grid=None, refine: int = 7):
    """The temperature whose soft-optimal policy maximises the mean log-likelihood of the
    observed actions. models: list of models; idx: [N, 3] (env, mask, cell) of each
    observed state; actions: [N]. Grid search in log alpha, then golden section around the
    best grid point. Returns (alpha, mean log-likelihood, {alpha: mean ll} of every
    evaluation)."""
    grid = np.geomspace(0.005, 2.0, 10) if grid is None else np.asarray(grid, dtype=float)
    seen = {}

    def ll(alpha):
        alpha = float(alpha)
        if alpha not in seen:
            tot = 0.0
            for e, mod in enumerate(models):
                sel = idx[:, 0] == e
                if not sel.any():
                    continue
                Q, V = soft_q(mod, gamma, alpha)
                lp = soft_log_policy(Q, V, alpha)
                tot += lp[idx[sel, 1], idx[sel, 2], actions[sel]].sum()
            seen[alpha] = tot / len(actions)
        return seen[alpha]

    vals = [ll(a) for a in grid]
    k = int(np.argmax(vals))
    lo, hi = math.log(grid[max(0, k - 1)]), math.log(grid[min(len(grid) - 1, k + 1)])
    phi = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - phi * (hi - lo), lo + phi * (hi - lo)
    for _ in range(refine):
        if ll(math.exp(x1)) >= ll(math.exp(x2)):
            hi, x2 = x2, x1
            x1 = hi - phi * (hi - lo)
        else:
            lo, x1 = x1, x2
            x2 = lo + phi * (hi - lo)
    best = max(seen, key=seen.get)
    return best, seen[best], {float(f"{a:.6g}"): float(v) for a, v in sorted(seen.items())}


def target_potential(env: mdp.Env, rem: np.ndarray) -> np.ndarray:
    """Phi(s) = the summed reward of the targets still in the world (remaining masks rem)."""
    vals = np.array([env.reward_a if t == 0 else env.reward_b for t, _, _ in env.targets])
    out = np.zeros(len(rem), dtype=np.float64)
    for e, v in enumerate(vals):
        out += ((rem >> e) & 1) * v
    return out


# ---- correlations --------------------------------------------------------------------------

def corr(x, y) -> float:
    """Pearson correlation; nan when either side is constant."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if len(x) < 2 or x.std() == 0 or y.std() == 0:
        return float("nan")
    return float(np.corrcoef(x, y)[0, 1])


def boot_corr(x, y, groups, n_boot: int, rng, level: float = 0.95):
    """Pearson correlation and a percentile bootstrap interval resampling whole groups
    (episodes) with replacement. Returns (corr, lo, hi)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    c = corr(x, y)
    if n_boot <= 0 or not np.isfinite(c):
        return c, float("nan"), float("nan")
    _, g = np.unique(groups, return_inverse=True)
    n_g = int(g.max()) + 1
    # per-group sums of 1, x, y, x^2, y^2, xy: a resample's moments are weighted sums
    sums = np.zeros((n_g, 6))
    for j, v in enumerate((np.ones_like(x), x, y, x * x, y * y, x * y)):
        np.add.at(sums[:, j], g, v)
    pick = rng.integers(0, n_g, size=(n_boot, n_g))
    flat = (np.arange(n_boot)[:, None] * n_g + pick).ravel()
    w = np.bincount(flat, minlength=n_boot * n_g).reshape(n_boot, n_g).astype(np.float64)
    S = w @ sums
    n, sx, sy, sxx, syy, sxy = S.T
    cov = sxy / n - sx * sy / n ** 2
    vx = sxx / n - (sx / n) ** 2
    vy = syy / n - (sy / n) ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        cs = cov / np.sqrt(vx * vy)
    cs = cs[np.isfinite(cs)]
    lo, hi = np.quantile(cs, [(1 - level) / 2, 1 - (1 - level) / 2])
    return c, float(lo), float(hi)


def within_group_corr(x, y, groups) -> float:
    """Correlation of x and y after subtracting each group's mean from both."""
    x = np.asarray(x, dtype=np.float64).copy()
    y = np.asarray(y, dtype=np.float64).copy()
    _, g = np.unique(groups, return_inverse=True)
    for v in (x, y):
        s = np.bincount(g, weights=v)
        c = np.bincount(g)
        v -= (s / c)[g]
    return corr(x, y)


def discounted_returns(x, episode, t, gamma):
    """sum_t gamma^t x_t per episode; returns (episode ids sorted, returns)."""
    ids, inv = np.unique(episode, return_inverse=True)
    return ids, np.bincount(inv, weights=np.asarray(x, dtype=np.float64) * gamma ** t,
                            minlength=len(ids))


def event_kind(collected, action, collision, terminal):
    """0 collect B, 1 collect A, 2 move, 3 blocked move / idle collect, 4 arrival at F
    (the classes of figures.py, arrival first)."""
    k = np.full(len(action), 2)
    k[collected == 1] = 0
    k[collected == 0] = 1
    k[(collected < 0) & ((action == 4) | collision)] = 3
    k[terminal] = 4
    return k


def shifted(episode, t, shift):
    """Pairs (i, j) of transitions of one episode with t_j = t_i + shift: index arrays into
    the transition order."""
    key = {(int(e), int(s)): i for i, (e, s) in enumerate(zip(episode, t))}
    a, b = [], []
    for i, (e, s) in enumerate(zip(episode, t)):
        j = key.get((int(e), int(s) + shift))
        if j is not None:
            a.append(i)
            b.append(j)
    return np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)


# ---- rollouts (torch) ----------------------------------------------------------------------

def rollout(policy, envs, episodes: int, seed: int):
    """Play every environment `episodes` times with actions sampled from policy (torch
    generator seeded `seed`). Returns a dict of per-transition arrays (env, episode, t, pos,
    rem, action, reward float64, terminal, truncated, collected, collision) and the tensors
    obs, obs_next."""
    import torch
    from .batch_env import BatchEnv
    from .demos import K_MAX
    lst = [envs[e % len(envs)] for e in range(len(envs) * episodes)]
    n = len(lst)
    env = BatchEnv(n, k_max=K_MAX)
    env.set_envs(lst)
    gen = torch.Generator().manual_seed(int(seed))
    alive = torch.ones(n, dtype=torch.bool)
    rec = {k: [] for k in ("episode", "t", "pos", "rem", "action", "reward", "terminal",
                           "truncated", "collected", "collision", "obs", "obs_next")}
    ep_ids = torch.arange(n)
    with torch.no_grad():
        while bool(alive.any()):
            obs = env.obs()
            a = torch.multinomial(policy.probs(obs), 1, generator=gen).squeeze(1)
            pos, rem, t = env.pos.clone(), env.rem.clone(), env.t.clone()
            out = env.step(a)
            al = alive
            for k, v in (("episode", ep_ids), ("t", t), ("pos", pos), ("rem", rem),
                         ("action", a), ("reward", out["reward64"]),
                         ("terminal", out["terminal"]), ("truncated", out["truncated"]),
                         ("collected", out["collected"]), ("collision", out["collision"]),
                         ("obs", obs), ("obs_next", out["obs_next"])):
                rec[k].append(v[al])
            alive = al & ~out["done"]
    res = {k: torch.cat(v) for k, v in rec.items()}
    order = torch.as_tensor(np.lexsort((res["t"].numpy(), res["episode"].numpy())))
    res = {k: v[order] for k, v in res.items()}
    out = {k: v.numpy() for k, v in res.items() if k not in ("obs", "obs_next")}
    out["env"] = out["episode"] % len(envs)
    out["obs"], out["obs_next"] = res["obs"], res["obs_next"]
    return out


def learned_terms(m, obs, obs_next, terminal, gamma):
    """f, g(s), g(s'), h(s), h(s') of a pi_hat.pt record (absorbing h for s' = F when the
    record has an absorbing state) as float64 numpy arrays."""
    import torch
    from . import airl as airl_mod
    h_abs = None
    if m.get("absorbing"):
        h_abs = torch.tensor(float(m["absorbing"]["h"]))
    term = torch.as_tensor(terminal)
    with torch.no_grad():
        f = airl_mod.disc_f(m["g"], m["h"], obs, obs_next, term, gamma, h_abs)
        gs, gn = m["g"](obs), m["g"](obs_next)
        hs, hn = m["h"](obs), m["h"](obs_next)
    return {k: v.double().numpy() for k, v in
            dict(f=f, g_s=gs, g_next=gn, h_s=hs, h_next=hn).items()}


# measure name -> label (the order of the table and of the figure)
MEASURES = (
    ("f", "f(s, s') of pi_hat"),
    ("g_s", "g(s) of pi_hat (f without shaping)"),
    ("logpi_star", "log pi*(a|s) (AIRL optimum for this expert)"),
    ("soft_A_fit", "soft advantage, alpha fit to pi*"),
    ("soft_Q_fit", "soft Q, alpha fit to pi*"),
    ("soft_A_1", "soft advantage, alpha 1"),
    ("soft_Q_1", "soft Q, alpha 1"),
    ("hard_A", "hard advantage Q* - V*"),
    ("hard_Q", "hard Q*"),
    ("r_shaped", "r shaped by Phi = value of targets left"),
)


def measure_all(data, models, env_list, gamma, alpha_fit, learned, star_policy):
    """Every measure of MEASURES on the transitions of one rollout (dict of arrays)."""
    import torch
    e, rem, pos, a = data["env"], data["rem"], data["pos"], data["action"]
    out = dict(learned)
    with torch.no_grad():
        lp = star_policy.log_probs(data["obs"]).double().numpy()
    out["logpi_star"] = lp[np.arange(len(a)), a]
    for k in ("soft_A_fit", "soft_Q_fit", "soft_A_1", "soft_Q_1", "hard_A", "hard_Q",
              "r_shaped"):
        out[k] = np.zeros(len(a))
    nrem = np.zeros(len(a), dtype=np.int64)
    for j, mod in enumerate(models):
        sel = np.nonzero(e == j)[0]
        if len(sel) == 0:
            continue
        nm, ni, rw, term = mod
        for tag, alpha in (("fit", alpha_fit), ("1", 1.0)):
            Q, V = soft_q(mod, gamma, alpha)
            out[f"soft_Q_{tag}"][sel] = Q[rem[sel], pos[sel], a[sel]]
            out[f"soft_A_{tag}"][sel] = Q[rem[sel], pos[sel], a[sel]] - V[rem[sel], pos[sel]]
        Qh = hard_q(mod, gamma)
        out["hard_Q"][sel] = Qh[rem[sel], pos[sel], a[sel]]
        out["hard_A"][sel] = Qh[rem[sel], pos[sel], a[sel]] - Qh[rem[sel], pos[sel]].max(1)
        nrem[sel] = nm[rem[sel], pos[sel], a[sel]]
        env = env_list[j]
        phi_s = target_potential(env, rem[sel])
        phi_n = np.where(data["terminal"][sel], 0.0, target_potential(env, nrem[sel]))
        out["r_shaped"][sel] = data["reward"][sel] + gamma * phi_n - phi_s
    return out


def analyse(data, meas, gamma, n_boot, boot_seed):
    """Correlations (with bootstrap intervals over episodes) of one rollout."""
    # The time-limit step (R_F = -20 at t = 30 when F is not reached) is not a function of
    # the state (no clock in it; the values above have no step limit, AIRL's f has no clock),
    # and one such step outweighs every other reward of a rollout in a correlation: it and
    # the episodes that end with it are left out (counted in the JSON; corr_r_all keeps
    # them).
    res = dict(transitions=int(len(data["reward"])),
               episodes=int(len(np.unique(data["episode"]))),
               time_limit_steps=int(data["truncated"].sum()), corr_r={}, corr_r_all={},
               shifted={}, returns_within_env={}, returns_all={}, by_event={})
    for k, _ in MEASURES:
        res["corr_r_all"][k] = corr(meas[k], data["reward"])
    cut = set(data["episode"][data["truncated"]].tolist())
    keep = ~np.isin(data["episode"], list(cut))
    data = {k: v[keep] for k, v in data.items() if k not in ("obs", "obs_next")}
    meas = {k: v[keep] for k, v in meas.items()}
    res["episodes_used"] = int(len(np.unique(data["episode"])))
    res["transitions_used"] = int(keep.sum())
    r = data["reward"]
    ep = data["episode"]
    for k, _ in MEASURES:
        rng = np.random.default_rng(boot_seed)
        res["corr_r"][k] = boot_corr(meas[k], r, ep, n_boot, rng)
    # (d) g against the reward of the same step, the step before and the step after
    rng = np.random.default_rng(boot_seed)
    res["shifted"]["g(s) vs r"] = boot_corr(meas["g_s"], r, ep, n_boot, rng)
    res["shifted"]["g(s') vs r"] = boot_corr(meas["g_next"], r, ep, n_boot, rng)
    i, j = shifted(ep, data["t"], -1)  # j is the step before i
    res["shifted"]["g(s_t) vs r_(t-1)"] = boot_corr(meas["g_s"][i], r[j], ep[i], n_boot, rng)
    i, j = shifted(ep, data["t"], +1)
    res["shifted"]["g(s_t) vs r_(t+1)"] = boot_corr(meas["g_s"][i], r[j], ep[i], n_boot, rng)
    res["shifted"]["g(s) vs r shaped"] = boot_corr(meas["g_s"], meas["r_shaped"], ep, n_boot,
                                                   rng)
    res["shifted"]["f vs r shaped"] = boot_corr(meas["f"], meas["r_shaped"], ep, n_boot, rng)
    # episode returns: shaping-invariant within an environment
    ids, G_r = discounted_returns(r, ep, data["t"], gamma)
    env_of_ep = np.array([data["env"][ep == i][0] for i in ids])
    res["return_r_mean"] = float(G_r.mean())
    for k, _ in MEASURES:
        _, G = discounted_returns(meas[k], ep, data["t"], gamma)
        res["returns_within_env"][k] = within_group_corr(G, G_r, env_of_ep)
        res["returns_all"][k] = corr(G, G_r)
    kind = event_kind(data["collected"], data["action"], data["collision"], data["terminal"])
    for k in ("reward",) + tuple(m for m, _ in MEASURES):
        x = r if k == "reward" else meas[k]
        sd = float(x.std()) or 1.0
        res["by_event"][k] = {EVENTS[e]: dict(mean=float(x[kind == e].mean()),
                                              z=float((x[kind == e].mean() - x.mean()) / sd),
                                              n=int((kind == e).sum()))
                              for e in range(len(EVENTS)) if (kind == e).any()}
    return res


def _fmt(c):
    if isinstance(c, (list, tuple)):
        return f"{c[0]:+.3f} ({c[1]:+.2f}, {c[2]:+.2f})"
    return f"{c:+.3f}"


def figure(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(12, 5.4), gridspec_kw=dict(width_ratios=[1.1, 1]))
    names = [k for k, _ in MEASURES]
    y = np.arange(len(names))
    for off, (pol, col) in zip((-0.2, 0.2), (("pi_star", "C0"), ("pi_hat", "C1"))):
        c = np.array([res["rollouts"][pol]["corr_r"][k] for k in names], dtype=float)
        ax[0].barh(y + off, c[:, 0], height=0.38, color=col,
                   xerr=[c[:, 0] - c[:, 1], c[:, 2] - c[:, 0]], capsize=2,
                   label=f"{pol} rollouts")
        w = [res["rollouts"][pol]["returns_within_env"][k] for k in names]
        ax[0].scatter(w, y + off, marker="D", s=14, color="k", zorder=3,
                      label="episode returns, within env" if pol == "pi_star" else None)
    ax[0].axvline(0.5, color="r", ls=":", lw=1, label="issue goal 0.5")
    ax[0].axvline(0, color="k", lw=0.5)
    ax[0].set_yticks(y)
    ax[0].set_yticklabels([lab for _, lab in MEASURES], fontsize=7)
    ax[0].invert_yaxis()
    ax[0].set_xlabel("Pearson correlation with the true step reward (bars, 95 % CI)")
    ax[0].legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.4, -0.13), ncol=2)
    ax[0].set_title("corr with r on fresh rollouts", fontsize=9)
    show = ("reward", "f", "g_s", "logpi_star", "soft_A_fit", "hard_A")
    be = res["rollouts"]["pi_hat"]["by_event"]
    w = 0.8 / len(show)
    for j, k in enumerate(show):
        z = [be[k].get(ev, {}).get("z", np.nan) for ev in EVENTS]
        ax[1].bar(np.arange(len(EVENTS)) + (j - len(show) / 2 + 0.5) * w, z, width=w,
                  label=k)
    ax[1].set_xticks(range(len(EVENTS)))
    ax[1].set_xticklabels([f"{ev.replace(' / ', ' /' + chr(10))}\n"
                           f"(n={be['reward'].get(ev, {}).get('n', 0)})" for ev in EVENTS],
                          fontsize=7)
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_ylabel("mean by transition type, in sd of the measure")
    ax[1].legend(fontsize=6, loc="lower left")
    ax[1].set_title("by transition type (pi_hat rollouts), standardised", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m armchair_offline.reward_ceiling",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--models", default=os.path.join(ROOT, "data", "models"),
                    help="folder with pi_star.pt and pi_hat.pt (default %(default)s)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures", "offline"),
                    help="folder for reward_ceiling.json / .png (default %(default)s)")
    ap.add_argument("--env-seed", type=int, default=424242,
                    help="Rng seed of the new environments (default %(default)s)")
    ap.add_argument("--n-envs", type=int, default=200,
                    help="new environments (default %(default)s)")
    ap.add_argument("--episodes", type=int, default=4,
                    help="episodes per environment and policy (default %(default)s)")
    ap.add_argument("--act-seed", type=int, default=424243,
                    help="torch seed of the sampled actions (default %(default)s)")
    ap.add_argument("--boot", type=int, default=500,
                    help="bootstrap resamples over episodes (default %(default)s)")
    ap.add_argument("--boot-seed", type=int, default=12345,
                    help="numpy seed of the bootstrap (default %(default)s)")
    ap.add_argument("--no-figure", action="store_true", help="JSON and table only")
    a = ap.parse_args(argv)
    for name in ("n_envs", "episodes"):
        if getattr(a, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(a, name)}")
    paths = {k: os.path.join(a.models, f"{k}.pt") for k in ("pi_star", "pi_hat")}
    for k, p in paths.items():
        if not os.path.exists(p):
            print(f"{p}: no such file ({k} weights; run make train or pass --models)",
                  file=sys.stderr)
            return 2
    import torch
    from .demos import reference_envs
    from .host import host_record
    from .nets import load as load_nets, weights_sha256
    torch.set_num_threads(1)
    star = load_nets(paths["pi_star"])
    hat = load_nets(paths["pi_hat"])
    gamma = float(hat["meta"]["config"]["gamma"])
    envs = reference_envs(a.n_envs, a.env_seed)
    env_list = [env_of(t) for t, _ in envs]
    models = [model(env) for env in env_list]
    data = {k: rollout(m["policy"], envs, a.episodes, a.act_seed)
            for k, m in (("pi_star", star), ("pi_hat", hat))}
    d = data["pi_star"]
    idx = np.stack([d["env"], d["rem"], d["pos"]], 1)
    alpha_fit, ll_fit, ll_all = fit_alpha(models, idx, d["action"], gamma)
    with torch.no_grad():
        lp = star["policy"].log_probs(d["obs"]).double().numpy()
    ll_star = float(lp[np.arange(len(d["action"])), d["action"]].mean())
    res = dict(
        command="python -m armchair_offline.reward_ceiling" + "".join(
            f" --{k.replace('_', '-')} {v}" for k, v in vars(a).items()
            if k not in ("models", "out", "no_figure") and v != ap.get_default(k)),
        models=os.path.relpath(a.models, ROOT), env_seed=a.env_seed, n_envs=a.n_envs,
        episodes_per_env=a.episodes, act_seed=a.act_seed, boot=a.boot, boot_seed=a.boot_seed,
        gamma=gamma, weights_sha256={k: weights_sha256(m["policy"]) for k, m in
                                     (("pi_star", star), ("pi_hat", hat))},
        pi_hat_config=hat["meta"]["config"], host=host_record(1),
        load=[round(x, 2) for x in os.getloadavg()],
        alpha_fit=float(alpha_fit), alpha_fit_mean_loglik=float(ll_fit),
        alpha_grid_mean_loglik=ll_all, pi_star_mean_loglik=ll_star, rollouts={})
    for pol, dd in data.items():
        learned = learned_terms(hat, dd["obs"], dd["obs_next"], dd["terminal"], gamma)
        meas = measure_all(dd, models, env_list, gamma, alpha_fit, learned, star["policy"])
        res["rollouts"][pol] = analyse(dd, meas, gamma, a.boot, a.boot_seed)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "reward_ceiling.json"), "w") as fh:
        json.dump(res, fh, indent=1, sort_keys=True, default=float)
        fh.write("\n")
    if not a.no_figure:
        figure(res, os.path.join(a.out, "reward_ceiling.png"))
    print(f"reward ceiling: {a.n_envs} envs Rng({a.env_seed}) x {a.episodes} episodes per "
          f"policy, actions seed {a.act_seed}, bootstrap {a.boot} over episodes seed "
          f"{a.boot_seed}; alpha fit to pi* {alpha_fit:.4g} (mean log-lik {ll_fit:.3f}; "
          f"pi* itself {ll_star:.3f})")
    rs, rh = res["rollouts"]["pi_star"], res["rollouts"]["pi_hat"]
    print("transitions used (episodes that hit the time limit left out): " + ", ".join(
        f"{p} {x['transitions_used']} of {x['transitions']} ({x['episodes_used']} of "
        f"{x['episodes']} episodes)" for p, x in (("pi*", rs), ("pi_hat", rh))))
    print("| measure | corr with r, pi* rollouts | corr with r, pi_hat rollouts | "
          "episode returns within env, pi* / pi_hat |")
    print("|---|---|---|---|")
    for k, lab in MEASURES:
        print(f"| {lab} | {_fmt(rs['corr_r'][k])} | {_fmt(rh['corr_r'][k])} | "
              f"{_fmt(rs['returns_within_env'][k])} / {_fmt(rh['returns_within_env'][k])} |")
    for k in rh["shifted"]:
        print(f"| {k} | {_fmt(rs['shifted'][k])} | {_fmt(rh['shifted'][k])} | |")
    print("mean by transition type (pi_hat rollouts): " + "; ".join(
        f"{k}: " + ", ".join(f"{ev} {v['mean']:+.3f}" for ev, v in rh["by_event"][k].items())
        for k in ("reward", "f", "logpi_star", "soft_A_fit", "hard_A")))
    print(f"wrote {os.path.join(a.out, 'reward_ceiling.json')}"
          + ("" if a.no_figure else " and reward_ceiling.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
