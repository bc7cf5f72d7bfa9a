"""The human MDP (docs/FORMATS.md "The human MDP"), bit-identical to core/mdp.c.

Cells are (c, r) tuples: column c along x, row r along y from the bottom. Actions:
0 north (r+1), 1 south (r-1), 2 west (c-1), 3 east (c+1), 4 collect. Rewards are Python
floats (float64) accumulated in the order of the spec, so they equal the C doubles exactly
(checked by data/golden/mdp_golden.txt).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from .scenario import GRID, N_CELLS, TARGET_A, TARGET_B, Params

N_ACTIONS = 5
N_CHANNELS = 5
NORTH, SOUTH, WEST, EAST, COLLECT = 0, 1, 2, 3, 4
ACTION_NAMES = ("north", "south", "west", "east", "collect")
DELTAS = ((0, 1), (0, -1), (-1, 0), (1, 0), (0, 0))  # (dc, dr) per action
CH_POS, CH_A, CH_B, CH_OBS, CH_TER = 0, 1, 2, 3, 4

# The fixed layout of DESIGN.md (the human policy is trained on it).
FIXED_OBSTACLES = ((2, 1), (2, 2), (4, 4), (4, 5))  # (c, r)
FIXED_TERMINAL = (6, 6)


@dataclass
class Env:
    """Layout, targets, episode limit and rewards of one human MDP."""

    obstacle: np.ndarray  # (7, 7) uint8, [r][c]
    terminal: Tuple[int, int]  # (c, r)
    targets: List[Tuple[int, int, int]] = field(default_factory=list)  # (type, c, r)
    max_steps: int = 30
    reward_a: float = 0.5
    reward_b: float = 1.0
    reward_collision: float = -1.0
    reward_move: float = -0.1
    reward_fail: float = -20.0

    @property
    def n_targets(self) -> int:
        return len(self.targets)

    @property
    def full_mask(self) -> int:
        return (1 << len(self.targets)) - 1

    @property
    def rewards(self) -> Tuple[float, float, float, float, float]:
        """(R_A, R_B, R_C, R_M, R_F)."""
        return (self.reward_a, self.reward_b, self.reward_collision, self.reward_move,
                self.reward_fail)

    @classmethod
    def from_scenario(cls, scn) -> "Env":
        p = scn.params
        return cls(
            obstacle=np.array(scn.obstacle, dtype=np.uint8),
            terminal=tuple(scn.terminal),
            targets=[tuple(t) for t in scn.targets],
            max_steps=int(p.max_steps),
            reward_a=float(p.reward_a),
            reward_b=float(p.reward_b),
            reward_collision=float(p.reward_collision),
            reward_move=float(p.reward_move),
            reward_fail=float(p.reward_fail),
        )

    def with_targets(self, targets) -> "Env":
        return dataclasses.replace(self, obstacle=self.obstacle.copy(),
                                   targets=[tuple(t) for t in targets])

    def is_blocked(self, c: int, r: int) -> bool:
        """Outside the grid or an obstacle."""
        return not (0 <= c < GRID and 0 <= r < GRID) or bool(self.obstacle[r, c])


def fixed_layout_env() -> Env:
    """The fixed obstacles and F of DESIGN.md, default parameters, no targets."""
    obs = np.zeros((GRID, GRID), dtype=np.uint8)
    for c, r in FIXED_OBSTACLES:
        obs[r, c] = 1
    p = Params()
    return Env(obstacle=obs, terminal=FIXED_TERMINAL, targets=[], max_steps=p.max_steps,
               reward_a=p.reward_a, reward_b=p.reward_b, reward_collision=p.reward_collision,
               reward_move=p.reward_move, reward_fail=p.reward_fail)


@dataclass(frozen=True)
class State:
    pos: Tuple[int, int]  # (c, r)
    remaining: int  # bit e set = target e still in the world
    t: int = 0
    done: bool = False


def reset(env: Env, start) -> State:
    """pos = start, every target remaining, t = 0, not done."""
    return State(pos=(int(start[0]), int(start[1])), remaining=env.full_mask, t=0, done=False)


def _check_action(a) -> int:
    if isinstance(a, bool) or not isinstance(a, (int, np.integer)):
        raise ValueError(f"action must be an int 0..4, got {a!r}")
    a = int(a)
    if not 0 <= a < N_ACTIONS:
        raise ValueError(f"action must be 0..4, got {a}")
    return a


def next_cell(env: Env, pos, a) -> Tuple[int, int]:
    """Deterministic successor cell of a move (blocked moves stay); collect stays."""
    a = _check_action(a)
    c, r = int(pos[0]), int(pos[1])
    if a == COLLECT:
        return (c, r)
    dc, dr = DELTAS[a]
    nc, nr = c + dc, r + dr
    if env.is_blocked(nc, nr):
        return (c, r)
    return (nc, nr)


def target_here(env: Env, pos, remaining: int) -> int:
    """Index of the lowest remaining target on pos, or -1."""
    for e, (_, c, r) in enumerate(env.targets):
        if (remaining >> e) & 1 and (c, r) == (pos[0], pos[1]):
            return e
    return -1


def step(env: Env, state: State, a) -> Tuple[State, float]:
    """One step of FORMATS.md; ValueError on a done state or an action outside 0..4."""
    if state.done:
        raise ValueError("step: the episode is over (done state)")
    a = _check_action(a)
    c, r = state.pos
    if not (0 <= c < GRID and 0 <= r < GRID):
        raise ValueError(f"step: position {state.pos} outside the grid")
    rem = state.remaining
    reward = env.reward_move
    if a < COLLECT:
        dc, dr = DELTAS[a]
        nc, nr = c + dc, r + dr
        if env.is_blocked(nc, nr):
            reward += env.reward_collision
        else:
            c, r = nc, nr
    else:
        e = target_here(env, (c, r), rem)
        if e >= 0:
            rem &= ~(1 << e)
            reward += env.reward_a if env.targets[e][0] == TARGET_A else env.reward_b
    t = state.t + 1
    done = False
    if (c, r) == tuple(env.terminal):
        done = True
    elif t >= env.max_steps:
        done = True
        reward += env.reward_fail
    return State(pos=(c, r), remaining=rem, t=t, done=done), reward


def features(env: Env, state: State) -> np.ndarray:
    """Five 0/1 maps, float32 [5][7][7] indexed [ch][r][c]: pos, A, B, obs, ter."""
    out = np.zeros((N_CHANNELS, GRID, GRID), dtype=np.float32)
    c, r = state.pos
    out[CH_POS, r, c] = 1.0
    for e, (t, tc, tr) in enumerate(env.targets):
        if (state.remaining >> e) & 1:
            out[CH_A if t == TARGET_A else CH_B, tr, tc] = 1.0
    out[CH_OBS] = env.obstacle != 0
    fc, fr = env.terminal
    out[CH_TER, fr, fc] = 1.0
    return out


def features_bits(env: Env, state: State) -> Tuple[int, int, int, int, int]:
    """The five maps as 49-bit ints, bit i = flat cell i (the golden file's `feat`)."""
    f = features(env, state).reshape(N_CHANNELS, N_CELLS)
    return tuple(sum(1 << i for i in range(N_CELLS) if f[ch, i] != 0) for ch in range(N_CHANNELS))


def random_env(env: Env, rng) -> Tuple[Env, Tuple[int, int]]:
    """Randomized training environment of Appendix A, exactly the FORMATS.md procedure.

    Keeps env's obstacles, terminal, max_steps and rewards; redraws the targets from rng
    and returns (env_with_targets, start).
    """
    fc, fr = env.terminal
    cand = [(i % GRID, i // GRID) for i in range(N_CELLS)
            if not env.obstacle[i // GRID, i % GRID] and (i % GRID, i // GRID) != (fc, fr)]
    if len(cand) < 5:
        # Degenerate layout (no valid scenario has one): no targets, first free cell (as C).
        return env.with_targets([]), (cand[0] if cand else (fc, fr))
    n_t = rng.uniform_int(5)
    n_b = rng.uniform_int(n_t + 1)
    n_a = n_t - n_b
    for i in range(n_t):
        j = i + rng.uniform_int(len(cand) - i)
        cand[i], cand[j] = cand[j], cand[i]
    targets = [(TARGET_A if i < n_a else TARGET_B, cand[i][0], cand[i][1]) for i in range(n_t)]
    j = n_t + rng.uniform_int(len(cand) - n_t)
    return env.with_targets(targets), cand[j]
