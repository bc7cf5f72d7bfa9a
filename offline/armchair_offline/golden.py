"""Golden vectors of the RNG and the human MDP (docs/FORMATS.md "Golden vectors").

    python -m armchair_offline.golden --out data/golden/mdp_golden.txt   # (re)generate
    python -m armchair_offline.golden --check data/golden/mdp_golden.txt # replay through mdp.py

The file is produced here and checked by tests/offline/test_golden.py and by the C suite
(tests/core/test_golden.c), so that the two implementations can never drift apart. The
action sequences are drawn here by a coverage-seeking random policy (not part of the
contract: the C side only replays the recorded actions).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List

import numpy as np

from . import mdp
from .rng import MASK64, STREAM_ENV, STREAM_FAULT, STREAM_HUMAN, Rng
from .scenario import TARGET_A, layout_hash, load

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_OUT = os.path.join("data", "golden", "mdp_golden.txt")
SEED_BASE_SCENARIO = "scenarios/env1_sparse.scn"
# The shipped scenarios, plus two shared parser fixtures: one with every parameter changed
# (other rewards, max_steps 40) and one with 8 targets and `obstacle =` lines.
SCENARIOS = ("scenarios/env1_sparse.scn", "scenarios/env2_grouped.scn",
             "tests/data/scenarios/good_all_keys.scn",
             "tests/data/scenarios/good_extra_targets_obstacles.scn")

RNG_SEEDS = (0, 1, 42, 1234567, 0xDEADBEEF, MASK64, 1 << 63, 0x0123456789ABCDEF)
STREAM_SEEDS = (0, 7, 20240601, MASK64)
UINT_CASES = ((0, 1), (1, 2), (3, 5), (9, 49), (11, 45), (12345, 1000), (77, 0xFFFFFFFF),
              (MASK64, 0x80000000), (99, 3))
N_RANDOM_ENVS = 30
ENV_SEED_BASE = 1000
N_SAMPLE = 40


def seed_base_env() -> mdp.Env:
    """The environment that `env ID seed SEED` records redraw: scenarios/env1_sparse.scn."""
    return mdp.Env.from_scenario(load(os.path.join(REPO, SEED_BASE_SCENARIO)))


def _g(x: float) -> str:
    return "%.17g" % x


def _p32(x) -> str:
    return "%.9g" % float(np.float32(x))


def _target_text(targets) -> str:
    return " ".join(f"{'A' if t == TARGET_A else 'B'} {c} {r}" for t, c, r in targets)


def _sample_dists(g: Rng) -> List[np.ndarray]:
    """Distributions for the `sample` records: random, with zeros, one-hot, short sums."""
    out = []
    for k in range(N_SAMPLE):
        p = np.array([g.uniform01() for _ in range(5)], dtype=np.float64)
        kind = k % 5
        if kind == 1:  # some zeros
            p[g.uniform_int(5)] = 0.0
            p[g.uniform_int(5)] = 0.0
        elif kind == 2:  # one-hot
            p[:] = 0.0
            p[g.uniform_int(5)] = 1.0
        if p.sum() == 0.0:
            p[4] = 1.0
        p = p / p.sum()
        if kind == 3:  # sums to about 0.5: exercises the "none exceeds u" fallback
            p = p * 0.5
            p[4] = 0.0
        out.append(p.astype(np.float32))
    return out


def _choose_action(env: mdp.Env, st: mdp.State, g: Rng, goal_bias: float) -> int:
    """Coverage-seeking policy: collects on targets, sometimes on empty cells, heads for F
    with probability goal_bias, otherwise a uniform move (walls and obstacles included)."""
    if mdp.target_here(env, st.pos, st.remaining) >= 0 and g.uniform01() < 0.7:
        return mdp.COLLECT
    u = g.uniform01()
    if u < 0.08:
        return mdp.COLLECT
    if u < 0.08 + goal_bias:
        fc, fr = env.terminal
        c, r = st.pos
        rem = [(abs(tc - c) + abs(tr - r), tc, tr) for e, (_, tc, tr) in enumerate(env.targets)
               if (st.remaining >> e) & 1]
        if rem and g.uniform01() < 0.6:
            _, fc, fr = min(rem)
        moves = []
        if fr > r:
            moves.append(mdp.NORTH)
        if fc > c:
            moves.append(mdp.EAST)
        if fr < r:
            moves.append(mdp.SOUTH)
        if fc < c:
            moves.append(mdp.WEST)
        if moves:
            return moves[g.uniform_int(len(moves))]
    return g.uniform_int(4)


def _bfs_path(env: mdp.Env, start, goal) -> List[int]:
    """Shortest list of moves from start to goal (not through F), or [] when none."""
    prev = {tuple(start): None}
    queue = [tuple(start)]
    for cell in queue:
        if cell == tuple(goal):
            break
        for a in range(4):
            nxt = mdp.next_cell(env, cell, a)
            if nxt not in prev and nxt != tuple(env.terminal):
                prev[nxt] = (cell, a)
                queue.append(nxt)
    if tuple(goal) not in prev:
        return []
    moves, cell = [], tuple(goal)
    while prev[cell] is not None:
        cell, a = prev[cell]
        moves.append(a)
    return moves[::-1]


def _collect_at_limit_actions(env: mdp.Env, start) -> List[int]:
    """Walk to target 0, bump into walls/obstacles (or collect on empty) until the last
    step, then collect it: the step that collects, hits the limit and pays R_F at once."""
    _, tc, tr = env.targets[0]
    moves = _bfs_path(env, start, (tc, tr))
    acts = list(moves)
    cell = (tc, tr)
    blocked = [a for a in range(4) if mdp.next_cell(env, cell, a) == cell]
    while len(acts) < env.max_steps - 1:
        acts.append(blocked[len(acts) % len(blocked)])
    acts.append(mdp.COLLECT)
    return acts


def generate() -> List[str]:
    """All lines of the golden file."""
    L = ["# ARMCHAIR golden vectors (docs/FORMATS.md \"Golden vectors\").",
         "# Generated by: python -m armchair_offline.golden --out data/golden/mdp_golden.txt",
         "# Do not edit by hand."]
    for seed in RNG_SEEDS:
        g = Rng(seed)
        v = [g.next() for _ in range(5)]
        u = g.uniform_int(7)
        f = g.uniform01()
        L.append(f"rng {seed} " + " ".join(str(x) for x in v) + f" {u} {_g(f)}")
    for seed in STREAM_SEEDS:
        for sid in (STREAM_HUMAN, STREAM_ENV, STREAM_FAULT):
            g = Rng.stream(seed, sid)
            L.append(f"stream {seed} {sid} {g.next()} {g.next()}")
    for seed, n in UINT_CASES:
        g = Rng(seed)
        L.append(f"uint {seed} {n} " + " ".join(str(g.uniform_int(n)) for _ in range(3)))
    gp = Rng(0x5A3F1E)
    for k, p in enumerate(_sample_dists(gp)):
        seed = 500 + k
        a = Rng(seed).sample(p)
        L.append(f"sample {seed} " + " ".join(_p32(x) for x in p) + f" {a}")

    envs = []  # (id, env, start, head)
    base = seed_base_env()
    for k in range(N_RANDOM_ENVS):
        seed = ENV_SEED_BASE + k
        env, start = mdp.random_env(base, Rng.stream(seed, STREAM_ENV))
        envs.append((k, env, start, f"seed {seed}"))
    for j, rel in enumerate(SCENARIOS):
        scn = load(os.path.join(REPO, rel))
        L.append(f"layout {rel} 0x{layout_hash(scn):016x}")
        envs.append((N_RANDOM_ENVS + j, mdp.Env.from_scenario(scn), scn.human_start,
                     f"scenario {rel}"))

    # One scripted episode: the collect on the last allowed step (R_M + R_A/R_B + R_F).
    scripted = {}
    for k in range(N_RANDOM_ENVS):
        _, env, start, head = envs[k]
        if env.n_targets and env.targets[0][1:] != tuple(start) and \
                0 < len(_bfs_path(env, start, env.targets[0][1:])) < env.max_steps - 1 and \
                any(mdp.next_cell(env, env.targets[0][1:], a) == env.targets[0][1:]
                    for a in range(4)):
            eid = len(envs)
            envs.append((eid, env, start, head))
            scripted[eid] = _collect_at_limit_actions(env, start)
            break

    for eid, env, start, head in envs:
        L.append(f"env {eid} {head} {env.n_targets}"
                 + (" " + _target_text(env.targets) if env.targets else "")
                 + f" {start[0]} {start[1]}")
        g = Rng.stream(eid, STREAM_HUMAN)
        goal_bias = (0.0, 0.25, 0.5, 0.75)[eid % 4]
        st = mdp.reset(env, start)
        script = scripted.get(eid)
        while not st.done:
            a = script[st.t] if script else _choose_action(env, st, g, goal_bias)
            nx, rew = mdp.step(env, st, a)
            feat = " ".join(f"{b:x}" for b in mdp.features_bits(env, nx))
            L.append(f"step {eid} {st.pos[0]} {st.pos[1]} {st.remaining} {st.t} {a} "
                     f"{nx.pos[0]} {nx.pos[1]} {nx.remaining} {nx.t} {_g(rew)} "
                     f"{int(nx.done)} {feat}")
            st = nx
    return L


class GoldenError(Exception):
    pass


def _exact_float(text: str) -> float:
    return float(text)


def verify(lines: List[str], name: str = "golden") -> dict:
    """Replay every record through rng.py / mdp.py; raise GoldenError "NAME:LINE: ..." on
    the first disagreement. Returns coverage counts."""
    envs = {}
    state = {}
    cov = {k: 0 for k in ("rng", "stream", "uint", "sample", "layout", "env", "step",
                          "wall", "obstacle", "collect_a", "collect_b", "collect_empty",
                          "reach_f", "time_limit", "time_limit_blocked",
                          "time_limit_collect", "reach_f_at_limit")}
    base = seed_base_env()
    for ln, line in enumerate(lines, 1):
        def fail(msg):
            raise GoldenError(f"{name}:{ln}: {msg}")

        s = line.strip()
        if not s or s.startswith("#"):
            continue
        f = s.split()
        rec = f[0]
        want_n = {"rng": 9, "stream": 5, "uint": 6, "sample": 8, "layout": 3, "step": 18}
        if rec in want_n and len(f) != want_n[rec]:
            fail(f"{rec}: {len(f)} fields, expected {want_n[rec]}")
        try:
            if rec == "rng":
                g = Rng(int(f[1]))
                got = [str(g.next()) for _ in range(5)] + [str(g.uniform_int(7)), _g(g.uniform01())]
                if got != f[2:9] or len(f) != 9:
                    fail(f"rng {f[1]}: expected {' '.join(f[2:])}, got {' '.join(got)}")
            elif rec == "stream":
                g = Rng.stream(int(f[1]), int(f[2]))
                got = [str(g.next()), str(g.next())]
                if got != f[3:5] or len(f) != 5:
                    fail(f"stream: expected {f[3:]}, got {got}")
            elif rec == "uint":
                g = Rng(int(f[1]))
                n = int(f[2])
                got = [str(g.uniform_int(n)) for _ in range(3)]
                if got != f[3:6] or len(f) != 6:
                    fail(f"uint: expected {f[3:]}, got {got}")
            elif rec == "sample":
                p = np.array([float(x) for x in f[2:7]], dtype=np.float32)
                got = Rng(int(f[1])).sample(p)
                if str(got) != f[7] or len(f) != 8:
                    fail(f"sample: expected {f[7]}, got {got}")
            elif rec == "layout":
                h = layout_hash(load(os.path.join(REPO, f[1])))
                if int(f[2], 16) != h:
                    fail(f"layout hash of {f[1]}: expected {f[2]}, got 0x{h:016x}")
            elif rec == "env":
                eid, frm, src, n_t = int(f[1]), f[2], f[3], int(f[4])
                tg = []
                for e in range(n_t):
                    t, c, r = f[5 + 3 * e:8 + 3 * e]
                    tg.append((0 if t == "A" else 1, int(c), int(r)))
                start = (int(f[5 + 3 * n_t]), int(f[6 + 3 * n_t]))
                if len(f) != 7 + 3 * n_t:
                    fail(f"env: {len(f)} fields, expected {7 + 3 * n_t}")
                if frm == "seed":
                    env, st0 = mdp.random_env(base, Rng.stream(int(src), STREAM_ENV))
                elif frm == "scenario":
                    scn = load(os.path.join(REPO, src))
                    env, st0 = mdp.Env.from_scenario(scn), scn.human_start
                else:
                    fail(f"env: unknown source kind '{frm}'")
                if env.targets != tg or tuple(st0) != start:
                    fail(f"env {eid}: expected targets {tg} start {start}, got "
                         f"{env.targets} start {st0}")
                envs[eid] = env
                state[eid] = mdp.reset(env, start)
            elif rec == "step":
                eid = int(f[1])
                env = envs[eid]
                st = state[eid]
                rec_st = mdp.State((int(f[2]), int(f[3])), int(f[4]), int(f[5]), False)
                if rec_st != st:
                    fail(f"step {eid}: recorded state {rec_st} is not the previous next state {st}")
                a = int(f[6])
                nx, rew = mdp.step(env, st, a)
                want = mdp.State((int(f[7]), int(f[8])), int(f[9]), int(f[10]), f[12] == "1")
                if nx != want:
                    fail(f"step {eid}: expected {want}, got {nx}")
                if _exact_float(f[11]) != rew or _g(rew) != f[11]:
                    fail(f"step {eid}: reward expected {f[11]}, got {_g(rew)}")
                want_feat = [f"{b:x}" for b in mdp.features_bits(env, nx)]
                if f[13:18] != want_feat or len(f) != 18:
                    fail(f"step {eid}: features differ")
                # coverage
                if a < 4 and nx.pos == st.pos:
                    dc, dr = mdp.DELTAS[a]
                    cc, rr = st.pos[0] + dc, st.pos[1] + dr
                    cov["wall" if not (0 <= cc < 7 and 0 <= rr < 7) else "obstacle"] += 1
                if a == 4:
                    e = mdp.target_here(env, st.pos, st.remaining)
                    if e < 0:
                        cov["collect_empty"] += 1
                    else:
                        cov["collect_a" if env.targets[e][0] == TARGET_A else "collect_b"] += 1
                if nx.done:
                    at_f = nx.pos == tuple(env.terminal)
                    cov["reach_f" if at_f else "time_limit"] += 1
                    if at_f and nx.t == env.max_steps:
                        cov["reach_f_at_limit"] += 1
                    if not at_f and a < 4 and nx.pos == st.pos:
                        cov["time_limit_blocked"] += 1
                    if not at_f and a == 4 and nx.remaining != st.remaining:
                        cov["time_limit_collect"] += 1
                state[eid] = nx
            else:
                fail(f"unknown record '{rec}'")
        except (IndexError, ValueError, KeyError) as e:
            fail(f"malformed record: {e}")
        cov[rec] += 1
    for eid, st in state.items():
        if not st.done:
            raise GoldenError(f"{name}: env {eid} does not end in a done state")
    return cov


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m armchair_offline.golden",
                                 description="Write or check the MDP golden vectors.")
    ap.add_argument("--out", help=f"write the golden file here (e.g. {DEFAULT_OUT})")
    ap.add_argument("--check", help="replay a golden file through mdp.py")
    args = ap.parse_args(argv)
    if not args.out and not args.check:
        ap.error("give --out FILE or --check FILE")
    if args.out:
        lines = generate()
        cov = verify(lines, args.out)
        d = os.path.dirname(args.out)
        if d:
            os.makedirs(d, exist_ok=True)
        with open(args.out, "w") as fh:
            fh.write("\n".join(lines) + "\n")
        print(f"{args.out}: {len(lines)} lines; " + ", ".join(f"{k} {v}" for k, v in cov.items()))
    if args.check:
        try:
            with open(args.check) as fh:
                lines = fh.read().split("\n")
        except OSError as e:
            print(f"{args.check}: cannot open: {e.strerror}", file=sys.stderr)
            return 1
        try:
            cov = verify(lines, args.check)
        except GoldenError as e:
            print(str(e), file=sys.stderr)
            return 1
        print(f"{args.check}: ok; " + ", ".join(f"{k} {v}" for k, v in cov.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
