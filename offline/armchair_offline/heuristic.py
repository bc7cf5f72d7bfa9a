"""Heuristic policy tables by exact value iteration: a TEST FIXTURE, not the paper's method.

    python -m armchair_offline.heuristic SCENARIO --out FILE [--kind human|airl]
                                         [--temperature 0.05] [--source NOTE]

The paper's synthetic human pi* is trained by PPO on random environments and pi_hat is
recovered from its demonstrations by AIRL (offline/, issue 3). Until those tables exist,
this module gives the planner and the simulator a stand-in of the right format and of
plausible behaviour: value iteration on the ground-truth rewards of the human MDP over the
states (cell, remaining-target mask) of one scenario, ignoring the step limit (so R_F never
enters), then a softmax over Q with the given temperature. Rows of obstacle cells and of F
are uniform (never used). Nothing here needs PyTorch.
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Tuple

import numpy as np

from . import mdp, tables
from .scenario import GRID, N_CELLS, ScenarioError, load

N_ACTIONS = mdp.N_ACTIONS
# Q gaps between neighbouring actions are about |R_M| = 0.1, so the temperature must be well
# below that: at 0.3 the human dawdles and reaches F in under 1 % of env1 episodes; at 0.05
# it reaches F in 99 % (mean 20 steps, greedy 14).
DEFAULT_TEMPERATURE = 0.05


def transitions(env: mdp.Env):
    """Deterministic model over (mask, cell): next mask, next cell, reward, terminal flag,
    each [2^n][49][5]. Rewards are summed in the order of mdp.step (float64)."""
    n_m = 1 << env.n_targets
    nm = np.zeros((n_m, N_CELLS, N_ACTIONS), dtype=np.int64)
    ni = np.zeros((n_m, N_CELLS, N_ACTIONS), dtype=np.int64)
    rw = np.zeros((n_m, N_CELLS, N_ACTIONS), dtype=np.float64)
    term = np.zeros((n_m, N_CELLS, N_ACTIONS), dtype=bool)
    fc, fr = env.terminal
    for m in range(n_m):
        for i in range(N_CELLS):
            pos = (i % GRID, i // GRID)
            for a in range(N_ACTIONS):
                r = env.reward_move
                mm = m
                if a < mdp.COLLECT:
                    cell = mdp.next_cell(env, pos, a)
                    if cell == pos:
                        r += env.reward_collision
                else:
                    cell = pos
                    e = mdp.target_here(env, pos, m)
                    if e >= 0:
                        mm = m & ~(1 << e)
                        r += env.reward_a if env.targets[e][0] == 0 else env.reward_b
                nm[m, i, a] = mm
                ni[m, i, a] = cell[1] * GRID + cell[0]
                rw[m, i, a] = r
                term[m, i, a] = cell == (fc, fr)
    return nm, ni, rw, term


def q_values(env: mdp.Env, gamma: float, tol: float = 1e-12, max_iter: int = 100000):
    """Optimal Q[2^n][49][5] by value iteration (no step limit; F is absorbing, value 0)."""
    nm, ni, rw, term = transitions(env)
    n_m = nm.shape[0]
    v = np.zeros((n_m, N_CELLS), dtype=np.float64)
    for _ in range(max_iter):
        q = rw + gamma * np.where(term, 0.0, v[nm, ni])
        nv = q.max(axis=2)
        if np.max(np.abs(nv - v)) < tol:
            v = nv
            break
        v = nv
    else:
        raise RuntimeError("value iteration did not converge")
    return rw + gamma * np.where(term, 0.0, v[nm, ni])


def policy_probs(env: mdp.Env, gamma: float, temperature: float) -> np.ndarray:
    """Softmax(Q / temperature) as float32 [2^n][49][5]; uniform rows on obstacles and F."""
    if not temperature > 0:
        raise ValueError(f"temperature must be > 0, got {temperature}")
    q = q_values(env, gamma)
    z = (q - q.max(axis=2, keepdims=True)) / temperature
    p = np.exp(z)
    p /= p.sum(axis=2, keepdims=True)
    fc, fr = env.terminal
    for i in range(N_CELLS):
        c, r = i % GRID, i // GRID
        if env.obstacle[r, c] or (c, r) == (fc, fr):
            p[:, i, :] = 1.0 / N_ACTIONS
    return p.astype(np.float32)


def greedy_path(env: mdp.Env, probs: np.ndarray, start, limit: int = None) -> Tuple[
        List[Tuple[Tuple[int, int], int]], mdp.State, float]:
    """Follow the argmax (ties: lowest action) from start with the real MDP (its step limit).
    Returns ([(cell, action), ...], final state, return)."""
    st = mdp.reset(env, start)
    path, ret = [], 0.0
    while not st.done and (limit is None or len(path) < limit):
        a = tables.argmax(probs, st.pos, st.remaining)
        path.append((st.pos, a))
        st, r = mdp.step(env, st, a)
        ret += r
    return path, st, ret


def describe_path(env: mdp.Env, path, final: mdp.State, ret: float) -> str:
    names = "NSWEC"
    cells = " ".join(f"({c},{r}){names[a]}" for (c, r), a in path)
    got = [e for e in range(env.n_targets) if not (final.remaining >> e) & 1]
    got_s = ", ".join(f"{e + 1}{'AB'[env.targets[e][0]]}" for e in got) or "none"
    end = "F" if final.pos == tuple(env.terminal) else f"({final.pos[0]},{final.pos[1]})"
    return (f"{cells} -> {end} in {final.t} steps, collected {got_s} "
            f"(targets 1-based), return {ret:.3f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m armchair_offline.heuristic",
        description="Write a value-iteration policy table (a test fixture, not PPO/AIRL).")
    ap.add_argument("scenario")
    ap.add_argument("--out", required=True)
    ap.add_argument("--kind", choices=tables.KINDS, default="human")
    ap.add_argument("--temperature", type=float, default=DEFAULT_TEMPERATURE,
                    help="softmax temperature (default %(default)s; Q gaps are about |R_M|)")
    ap.add_argument("--source", default=None, help="source note (default: heuristic VI T=...)")
    args = ap.parse_args(argv)
    if not args.temperature > 0:
        print(f"--temperature: must be > 0, got {args.temperature}", file=sys.stderr)
        return 2
    try:
        scn = load(args.scenario)
    except ScenarioError as e:
        print(str(e), file=sys.stderr)
        return 1
    env = mdp.Env.from_scenario(scn)
    probs = policy_probs(env, scn.params.gamma, args.temperature)
    source = args.source or f"heuristic value iteration, softmax T={args.temperature:g}"
    try:
        tables.write_table(args.out, scn, args.kind, probs, source)
    except OSError as e:
        print(f"{args.out}: cannot write: {e.strerror}", file=sys.stderr)
        return 1
    path, final, ret = greedy_path(env, probs, scn.human_start)
    print(f"{args.out}: {args.kind} table of {scn.name}, {probs.shape[0]} masks, "
          f"T={args.temperature:g}")
    print(f"greedy path: {describe_path(env, path, final, ret)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
