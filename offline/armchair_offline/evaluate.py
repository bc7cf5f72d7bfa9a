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
import torch

from .demos import K_MAX, reference_envs, run_episodes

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


def argmax_dead_ends(probs, scn, limit: int = 60):
    """States (mask, cell) of scn, not obstacle / F, from which following the argmax of
    probs [2^n, 49, 5] with the deterministic dynamics never reaches F (a self-loop such
    as collect on an empty cell or a wall hit, or a cycle). Algorithm 1 of the planner
    follows exactly this path."""
    from . import mdp
    env = mdp.Env.from_scenario(scn)
    out = []
    for m in range(probs.shape[0]):
        for i in range(probs.shape[1]):
            c, r = i % 7, i // 7
            if scn.obstacle[r][c] or (c, r) == tuple(scn.terminal):
                continue
            st, seen, ok = mdp.State((c, r), m), set(), False
            for _ in range(limit):
                if st.pos == tuple(scn.terminal):
                    ok = True
                    break
                key = (st.pos, st.remaining)
                if key in seen:
                    break
                seen.add(key)
                a = int(probs[st.remaining, st.pos[1] * 7 + st.pos[0]].argmax())
                st, _ = mdp.step(env, mdp.State(st.pos, st.remaining, 0), a)
            if not ok:
                out.append((m, i))
    return out


def scenario_checks(policies: dict, scenario_paths):
    """Per scenario and policy: argmax dead-end states, and the argmax path from the
    scenario's human start (what Algorithm 1 predicts at k = 0)."""
    from . import export, mdp, scenario as scenario_mod
    res = {}
    for sp in scenario_paths:
        scn = scenario_mod.load(sp)
        env = mdp.Env.from_scenario(scn)
        res[scn.name] = {}
        for name, pol in policies.items():
            probs = export.policy_table(pol, scn)
            dead = argmax_dead_ends(probs, scn)
            st, ret, steps = mdp.reset(env, scn.human_start), 0.0, 0
            while not st.done:
                a = int(probs[st.remaining, st.pos[1] * 7 + st.pos[0]].argmax())
                st, rw = mdp.step(env, st, a)
                ret += rw
                steps += 1
            n_states = sum(1 for r in range(7) for c in range(7) if not scn.obstacle[r][c]
                           and (c, r) != tuple(scn.terminal)) * probs.shape[0]
            res[scn.name][name] = dict(
                dead_end_states=len(dead), states=n_states, dead_end_examples=dead[:8],
                start_argmax_reaches_F=bool(st.pos == tuple(scn.terminal)),
                start_argmax_steps=steps, start_argmax_return=round(ret, 4),
                start_argmax_collected=bin(((1 << len(scn.targets)) - 1) &
                                           ~st.remaining).count("1"))
    return res


def optimum_episodes(envs, gamma: float = 0.999):
    """The exact optimum of every environment (value iteration on the ground-truth rewards,
    heuristic.q_values, no step limit in the values), played greedily from the start with
    the MDP's 30-step limit: per-episode arrays like demos.run_episodes."""
    from . import heuristic, mdp
    base = mdp.fixed_layout_env()
    res = {k: [] for k, _ in METRICS}
    for targets, start in envs:
        env = base.with_targets([(t, c % 7, c // 7) for t, c in targets])
        q = heuristic.q_values(env, gamma)
        st = mdp.reset(env, (start % 7, start // 7))
        ln = na = nb = coll = 0
        ret = 0.0
        while not st.done:
            a = int(q[st.remaining, st.pos[1] * 7 + st.pos[0]].argmax())
            rem = st.remaining
            pos = st.pos
            st, r = mdp.step(env, st, a)
            ret += r
            ln += 1
            if st.remaining != rem:
                e = (rem & ~st.remaining).bit_length() - 1
                na += env.targets[e][0] == 0
                nb += env.targets[e][0] == 1
            elif a < 4 and st.pos == pos:
                coll += 1
        for k, v in (("length", ln), ("n_a", na), ("n_b", nb), ("collisions", coll),
                     ("ret", ret), ("terminal", float(st.pos == tuple(env.terminal)))):
            res[k].append(v)
    return {k: np.asarray(v, dtype=np.float64) for k, v in res.items()}


@torch.no_grad()
def policy_stats(policy, envs, seed=7):
    """Sampled episodes on envs: mean entropy of pi over visited states, and the share of
    episodes in which some sampled step goes to another state than the argmax step."""
    from .batch_env import BatchEnv
    n = len(envs)
    env = BatchEnv(n, k_max=K_MAX)
    env.set_envs(envs)
    gen = torch.Generator().manual_seed(seed)
    alive = torch.ones(n, dtype=torch.bool)
    left = torch.zeros(n, dtype=torch.bool)
    ent_sum, ent_n = 0.0, 0
    while bool(alive.any()):
        obs = env.obs()
        lp = policy.log_probs(obs)
        p = lp.exp()
        ent = -(p * lp).sum(1)
        ent_sum += float(ent[alive].sum())
        ent_n += int(alive.sum())
        a = torch.multinomial(p, 1, generator=gen).squeeze(1)
        g = p.argmax(1)
        s1 = env.transition(env.pos, env.rem, env.t, a)
        s2 = env.transition(env.pos, env.rem, env.t, g)
        left |= alive & ((s1[0] != s2[0]) | (s1[1] != s2[1]))
        out = env.step(a)
        alive = alive & ~out["done"]
    return dict(entropy=ent_sum / max(1, ent_n), leaves_argmax=float(left.float().mean()))


def evaluate(policies: dict, n: int = 1000, env_seed: int = 20240501, act_seed: int = 7,
             n_boot: int = 10000, boot_seed: int = 12345, scenario_paths=()):
    envs = reference_envs(n, env_seed)
    out = dict(n_envs=n, env_seed=env_seed, act_seed=act_seed, n_boot=n_boot,
               boot_seed=boot_seed, ci="95% percentile bootstrap over episodes",
               available=dict(A=float(np.mean([sum(1 for t, _ in tg if t == 0)
                                               for tg, _ in envs])),
                              B=float(np.mean([sum(1 for t, _ in tg if t == 1)
                                               for tg, _ in envs]))),
               policies={})
    r = optimum_episodes(envs)
    rng = np.random.default_rng(boot_seed)
    out["optimum"] = {k: bootstrap_ci(r[k], n_boot, rng) for k, _ in METRICS}
    for name, pol in policies.items():
        r = run_episodes(pol, envs, act_seed)
        rng = np.random.default_rng(boot_seed)
        out["policies"][name] = {k: bootstrap_ci(r[k], n_boot, rng) for k, _ in METRICS}
    # Stochasticity (issue 11 item 1): mean action entropy on the visited states and the share
    # of episodes whose sampled path leaves the argmax path, same environments and seed.
    out["stochasticity"] = {name: policy_stats(pol, envs, act_seed)
                            for name, pol in policies.items()}
    # The argmax policy (what the planner's Algorithm 1 follows), same environments.
    out["argmax"] = {}
    for name, pol in policies.items():
        r = run_episodes(pol, envs, act_seed, greedy=True)
        out["argmax"][name] = {k: float(np.mean(r[k])) for k, _ in METRICS}
    out["scenarios"] = scenario_checks(policies, scenario_paths) if scenario_paths else {}
    return out


def to_markdown(res, labels=None, command=""):
    labels = labels or {"pi_star": "Synthetic human agent (pi*)",
                        "pi_hat": "AIRL recovered (pi_hat)",
                        "pi_bc": "Behaviour cloning alone (ablation)",
                        "optimum": "Exact optimum (value iteration, greedy)"}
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
    rows = ([("optimum", res["optimum"])] if res.get("optimum") else []) + \
        list(res["policies"].items())
    for name, met in rows:
        for k, label in METRICS:
            m, lo, hi = met[k]
            p = PAPER.get(name, {}).get(k)
            ptxt = (f"{p[0]:.2f}", f"({p[1]:.2f}, {p[2]:.2f})") if p else ("", "")
            lines.append(f"| {labels.get(name, name)} | {label} | {m:.2f} | "
                         f"({lo:.2f}, {hi:.2f}) | {ptxt[0]} | {ptxt[1]} |")
    if res.get("argmax"):
        lines += ["", "The same environments with the argmax of each policy (the path the "
                  "planner's Algorithm 1 predicts; 30-step limit), means:", "",
                  "| policy | length | A | B | collisions | return | reached F |",
                  "|---|---|---|---|---|---|---|"]
        for name, met in res["argmax"].items():
            lines.append(f"| {labels.get(name, name)} | " + " | ".join(
                f"{met[k]:.2f}" for k, _ in METRICS) + " |")
    if res.get("stochasticity"):
        lines += ["", "Stochasticity of the sampled policies, same environments and action "
                  "seed: mean action entropy (nats) over the visited states, and the share "
                  "of episodes in which some sampled step goes to another state than the "
                  "argmax step would:", "",
                  "| policy | mean action entropy | episodes leaving the argmax path |",
                  "|---|---|---|"]
        for name, m in res["stochasticity"].items():
            lines.append(f"| {labels.get(name, name)} | {m['entropy']:.3f} | "
                         f"{m['leaves_argmax']:.3f} |")
    if res.get("scenarios"):
        lines += ["", "Scenarios: states (cell, remaining set; not obstacle or F) from which "
                  "the argmax path never reaches F, and the argmax path from the human "
                  "start:", "",
                  "| scenario | policy | dead-end states | from the start |", "|---|---|---|---|"]
        for sc, d in res["scenarios"].items():
            for name, m in d.items():
                start = (f"F in {m['start_argmax_steps']} steps, {m['start_argmax_collected']} "
                         f"targets, return {m['start_argmax_return']:.2f}"
                         if m["start_argmax_reaches_F"] else
                         f"does not reach F ({m['start_argmax_steps']} steps)")
                lines.append(f"| {sc} | {labels.get(name, name)} | {m['dead_end_states']} / "
                             f"{m['states']} | {start} |")
    return "\n".join(lines) + "\n"


def write(res, md_path, json_path, command=""):
    with open(json_path, "w") as f:
        json.dump(res, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(md_path, "w") as f:
        f.write(to_markdown(res, command=command))
