"""The human MDP twin of core/mdp.c (FORMATS.md "The human MDP")."""

import dataclasses

import numpy as np
import pytest

from armchair_offline import mdp
from armchair_offline.mdp import COLLECT, EAST, NORTH, SOUTH, WEST, State
from armchair_offline.rng import STREAM_ENV, Rng


@pytest.fixture()
def env(env1):
    return mdp.Env.from_scenario(env1)


def test_from_scenario(env, env1):
    assert env.targets == env1.targets and env.terminal == (6, 6)
    assert env.max_steps == 30 and env.rewards == (0.5, 1.0, -1.0, -0.1, -20.0)
    assert (env.obstacle == env1.obstacle).all() and env.obstacle is not env1.obstacle


def test_fixed_layout_env(env):
    f = mdp.fixed_layout_env()
    assert f.targets == [] and f.terminal == (6, 6) and f.max_steps == 30
    assert (f.obstacle == env.obstacle).all()
    assert f.rewards == env.rewards


def test_reset():
    e = mdp.fixed_layout_env().with_targets([(0, 1, 1), (1, 3, 3), (0, 5, 5)])
    assert mdp.reset(e, (2, 3)) == State((2, 3), 0b111, 0, False)
    assert mdp.reset(mdp.fixed_layout_env(), (0, 0)).remaining == 0


def test_moves_and_rewards(env):
    s = mdp.reset(env, (0, 0))
    n, r = mdp.step(env, s, NORTH)
    assert n == State((0, 1), 15, 1, False) and r == -0.1
    n, r = mdp.step(env, n, EAST)
    assert n.pos == (1, 1) and r == -0.1
    n, r = mdp.step(env, State((3, 3), 15, 0), SOUTH)
    assert n.pos == (3, 2)
    n, r = mdp.step(env, State((3, 3), 15, 0), WEST)
    assert n.pos == (2, 3)


def test_blocked_moves(env):
    # Wall: south of row 0, west of column 0, north of row 6, east of column 6.
    for pos, a in (((0, 0), SOUTH), ((0, 0), WEST), ((0, 6), NORTH), ((6, 0), EAST)):
        n, r = mdp.step(env, State(pos, 15, 3), a)
        assert n.pos == pos and n.t == 4 and r == -0.1 + -1.0
    # Obstacle (2, 1) east of (1, 1); obstacle (4, 4) north of (4, 3).
    n, r = mdp.step(env, State((1, 1), 15, 0), EAST)
    assert n.pos == (1, 1) and r == -0.1 + -1.0
    n, r = mdp.step(env, State((4, 3), 15, 0), NORTH)
    assert n.pos == (4, 3) and r == -1.1
    assert mdp.next_cell(env, (4, 3), NORTH) == (4, 3)
    assert mdp.next_cell(env, (4, 3), SOUTH) == (4, 2)
    assert mdp.next_cell(env, (4, 3), COLLECT) == (4, 3)


def test_collect(env):
    # Target 0 is B at (4, 6), target 2 is A at (3, 2).
    n, r = mdp.step(env, State((4, 6), 15, 0), COLLECT)
    assert n.remaining == 14 and r == -0.1 + 1.0 and n.pos == (4, 6)
    n, r = mdp.step(env, State((3, 2), 15, 0), COLLECT)
    assert n.remaining == 11 and r == -0.1 + 0.5
    # Collected already, or an empty cell: nothing but R_M.
    n, r = mdp.step(env, State((3, 2), 11, 0), COLLECT)
    assert n.remaining == 11 and r == -0.1
    n, r = mdp.step(env, State((0, 0), 15, 0), COLLECT)
    assert n.remaining == 15 and r == -0.1


def test_collect_takes_lowest_index():
    e = mdp.fixed_layout_env().with_targets([(0, 1, 1), (1, 1, 1)])  # not parseable; the MDP allows it
    n, r = mdp.step(e, mdp.reset(e, (1, 1)), COLLECT)
    assert n.remaining == 0b10 and r == -0.1 + 0.5
    n, r = mdp.step(e, n, COLLECT)
    assert n.remaining == 0 and r == -0.1 + 1.0


def test_reaching_f_and_time_limit(env):
    n, r = mdp.step(env, State((5, 6), 15, 0), EAST)
    assert n.done and n.pos == (6, 6) and r == -0.1
    # F on the last allowed step: terminal, no R_F.
    n, r = mdp.step(env, State((6, 5), 15, 29), NORTH)
    assert n.done and n.t == 30 and r == -0.1
    # Limit: R_F added after the rest, in the spec's order.
    n, r = mdp.step(env, State((0, 0), 15, 29), NORTH)
    assert n.done and n.pos == (0, 1) and r == -0.1 + -20.0
    n, r = mdp.step(env, State((0, 0), 15, 29), SOUTH)
    assert n.done and r == (-0.1 + -1.0) + -20.0
    n, r = mdp.step(env, State((4, 6), 15, 29), COLLECT)
    assert n.done and n.remaining == 14 and r == (-0.1 + 1.0) + -20.0
    short = dataclasses.replace(env, max_steps=1)
    assert mdp.step(short, mdp.reset(short, (0, 0)), NORTH)[0].done


def test_errors(env):
    with pytest.raises(ValueError, match="done"):
        mdp.step(env, State((6, 6), 15, 3, True), NORTH)
    for a in (-1, 5, 1.0, "1", None, True):
        with pytest.raises(ValueError, match="action"):
            mdp.step(env, mdp.reset(env, (0, 0)), a)
    with pytest.raises(ValueError):
        mdp.step(env, State((7, 0), 15, 0), NORTH)
    assert mdp.step(env, mdp.reset(env, (0, 0)), np.int64(0))[0].pos == (0, 1)


def test_state_is_frozen():
    s = State((0, 0), 1, 0, False)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.t = 3
    assert hash(s) == hash(State((0, 0), 1, 0, False))


def test_features(env):
    s = State((1, 4), 0b1101, 2)  # target 1 (B at (1, 4)) already taken
    f = mdp.features(env, s)
    assert f.dtype == np.float32 and f.shape == (5, 7, 7)
    assert set(np.unique(f)) <= {0.0, 1.0}
    assert f[0].sum() == 1 and f[0, 4, 1] == 1
    assert f[1].sum() == 2 and f[1, 2, 3] == 1 and f[1, 1, 6] == 1
    assert f[2].sum() == 1 and f[2, 6, 4] == 1 and f[2, 4, 1] == 0
    assert (f[3] == env.obstacle).all() and f[3, 1, 2] == 1
    assert f[4].sum() == 1 and f[4, 6, 6] == 1
    # No occlusion: a remaining target under the human stays in its map.
    g = mdp.features(env, State((4, 6), 15, 0))
    assert g[0, 6, 4] == 1 and g[2, 6, 4] == 1
    bits = mdp.features_bits(env, s)
    assert bits[0] == 1 << (4 * 7 + 1) and bits[4] == 1 << 48


def _reference_random_env(env, g):
    """FORMATS.md procedure, written out once more as a check."""
    cand = [i for i in range(49) if not env.obstacle[i // 7, i % 7] and i != 48]
    n_t = g.uniform_int(5)
    n_b = g.uniform_int(n_t + 1)
    for i in range(n_t):
        j = i + g.uniform_int(len(cand) - i)
        cand[i], cand[j] = cand[j], cand[i]
    tg = [(0 if i < n_t - n_b else 1, cand[i] % 7, cand[i] // 7) for i in range(n_t)]
    j = n_t + g.uniform_int(len(cand) - n_t)
    return tg, (cand[j] % 7, cand[j] // 7)


def test_random_env_procedure(env):
    base = mdp.fixed_layout_env()
    counts = np.zeros(5, int)
    for seed in range(300):
        e, start = mdp.random_env(base, Rng.stream(seed, STREAM_ENV))
        tg, st = _reference_random_env(base, Rng.stream(seed, STREAM_ENV))
        assert e.targets == tg and start == st
        cells = [(c, r) for _, c, r in e.targets]
        assert len(set(cells)) == len(cells) and start not in cells
        assert all(not e.obstacle[r, c] and (c, r) != (6, 6) for c, r in cells + [start])
        types = [t for t, _, _ in e.targets]
        assert types == sorted(types)  # A first, then B
        counts[e.n_targets] += 1
        assert (e.obstacle == base.obstacle).all() and e.max_steps == base.max_steps
    assert (counts > 30).all()
    assert base.targets == []  # the input env is not modified
    kept = dataclasses.replace(env, max_steps=12, reward_move=-0.2)
    e, _ = mdp.random_env(kept, Rng(5))
    assert e.max_steps == 12 and e.reward_move == -0.2


def test_episode_returns_are_float64_sums(env):
    g = Rng(3)
    s = mdp.reset(env, (0, 0))
    total = 0.0
    while not s.done:
        s, r = mdp.step(env, s, g.uniform_int(5))
        assert isinstance(r, float)
        total += r
    assert s.t <= 30
