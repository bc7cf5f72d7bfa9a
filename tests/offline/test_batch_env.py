"""The batched torch MDP (batch_env.py) against the reference twin (mdp.py)."""
import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")

from armchair_offline import mdp  # noqa: E402
from armchair_offline.batch_env import BatchEnv, Layout, all_states_obs  # noqa: E402
from armchair_offline.rng import Rng  # noqa: E402

GRID = 7


def flat(c, r):
    return r * GRID + c


def random_envs(n, seed):
    base = mdp.fixed_layout_env()
    g = Rng(seed)
    out = []
    for _ in range(n):
        env, start = mdp.random_env(base, g)
        out.append((env, start))
    return out


def to_batch(envs):
    return [([(ty, flat(c, r)) for ty, c, r in env.targets], flat(*start))
            for env, start in envs]


def test_layout_matches_reference():
    base = mdp.fixed_layout_env()
    lay = Layout()
    for r in range(GRID):
        for c in range(GRID):
            assert bool(lay.obstacle[flat(c, r)]) == bool(base.obstacle[r, c])
    assert lay.terminal == flat(*base.terminal)


def test_thousands_of_transitions_match_mdp():
    """Random actions (biased to collect, so targets get taken) in 256 reference random
    environments, ~8000 transitions: state, reward (exact float64), done flags and the
    five maps all equal mdp.step / mdp.features."""
    B = 256
    envs = random_envs(B, seed=12345)
    benv = BatchEnv(B, k_max=4)
    benv.set_envs(to_batch(envs))
    states = [mdp.reset(env, start) for env, start in envs]
    g = np.random.default_rng(7)
    n_checked = n_coll = n_collect = n_term = n_trunc = 0
    for step in range(40):
        a = g.choice(5, size=B, p=[0.2, 0.2, 0.2, 0.2, 0.2])
        # Ask the reference first (a done state must be reset first: auto-reset)
        pos_before = benv.pos.clone()
        out = benv.step(torch.as_tensor(a))
        for b in range(B):
            env, start = envs[b]
            s = states[b]
            assert benv_pos_of(pos_before[b]) == s.pos
            s2, rew = mdp.step(env, s, int(a[b]))
            assert float(out["reward64"][b]) == rew, (b, step, s, a[b])
            assert bool(out["done"][b]) == s2.done
            assert bool(out["terminal"][b]) == (s2.done and s2.pos == tuple(env.terminal))
            assert bool(out["truncated"][b]) == (s2.done and s2.pos != tuple(env.terminal))
            assert int(out["t_next"][b]) == s2.t
            np.testing.assert_array_equal(out["obs_next"][b].numpy(), mdp.features(env, s2))
            n_coll += bool(out["collision"][b])
            n_collect += int(out["collected"][b]) >= 0
            n_term += bool(out["terminal"][b])
            n_trunc += bool(out["truncated"][b])
            n_checked += 1
            states[b] = mdp.reset(env, start) if s2.done else s2
        # after the auto-reset (to the same environment), observation = reference maps
        obs = benv.obs()
        for b in range(0, B, 17):
            env, _ = envs[b]
            np.testing.assert_array_equal(obs[b].numpy(), mdp.features(env, states[b]))
    assert n_checked == 40 * B
    # the test covered every kind of event
    assert n_coll > 100 and n_collect > 20 and n_trunc > 0


def test_terminal_reached_often_with_greedy_walk():
    """Drive toward F so that arrivals (terminal) are exercised against mdp too."""
    B = 64
    envs = random_envs(B, seed=99)
    benv = BatchEnv(B)
    benv.set_envs(to_batch(envs))
    states = [mdp.reset(env, start) for env, start in envs]
    g = np.random.default_rng(3)
    n_term = 0
    for _ in range(30):
        a = []
        for b in range(B):
            c, r = states[b].pos
            # north/east with noise; collect sometimes
            a.append(int(g.choice([0, 3, 4, 1, 2], p=[0.4, 0.4, 0.1, 0.05, 0.05])))
        out = benv.step(torch.as_tensor(a))
        for b in range(B):
            env, start = envs[b]
            s2, rew = mdp.step(env, states[b], a[b])
            assert float(out["reward64"][b]) == rew
            assert bool(out["terminal"][b]) == (s2.done and s2.pos == tuple(env.terminal))
            n_term += bool(out["terminal"][b])
            states[b] = mdp.reset(env, start) if s2.done else s2
    assert n_term > 20


def benv_pos_of(flat_pos):
    i = int(flat_pos)
    return (i % GRID, i // GRID)


def test_observation_convention_is_ch_r_c():
    benv = BatchEnv(1)
    benv.set_envs([([(0, flat(3, 2)), (1, flat(1, 4))], flat(0, 6))])
    o = benv.obs()[0]
    assert o.shape == (5, 7, 7)
    assert o[0, 6, 0] == 1 and o[0].sum() == 1  # pos (c=0, r=6) at [r][c]
    assert o[1, 2, 3] == 1 and o[1].sum() == 1  # A at (3, 2)
    assert o[2, 4, 1] == 1 and o[2].sum() == 1  # B at (1, 4)
    assert o[3, 1, 2] == 1 and o[3, 2, 2] == 1 and o[3, 4, 4] == 1 and o[3, 5, 4] == 1
    assert o[4, 6, 6] == 1 and o[4].sum() == 1


def test_random_draws_follow_appendix_a():
    """Vectorized draws: n_t ~ U{0..4}, n_B ~ U{0..n_t}, distinct targets off obstacles
    and F, start not on a target, obstacle/F cells never used; frequencies roughly right."""
    B = 20000
    benv = BatchEnv(B, seed=5)
    n_t = benv.n_t.numpy()
    counts = np.bincount(n_t, minlength=5) / B
    assert np.all(np.abs(counts - 0.2) < 0.02), counts
    nb = (benv.tgt_type.numpy() * (benv.tgt_cell.numpy() >= 0)).sum(1)
    for k in range(5):
        sel = n_t == k
        freq = np.bincount(nb[sel], minlength=k + 1) / sel.sum()
        assert np.all(np.abs(freq - 1 / (k + 1)) < 0.04), (k, freq)
    lay = benv.layout
    bad = set(np.nonzero(lay.obstacle.numpy())[0].tolist()) | {lay.terminal}
    cells = benv.tgt_cell.numpy()
    for b in range(0, B, 7):
        tg = [x for x in cells[b] if x >= 0]
        assert len(tg) == n_t[b] and len(set(tg)) == len(tg)
        assert not (set(tg) & bad)
        assert int(benv.start[b]) not in tg and int(benv.start[b]) not in bad
        # A targets come first, then B (FORMATS.md order)
        types = benv.tgt_type.numpy()[b][: n_t[b]]
        assert list(types) == sorted(types)
    # every candidate cell is used as a start
    assert len(set(benv.start.numpy().tolist())) == 44


def test_seeded_draws_reproducible():
    a, b = BatchEnv(32, seed=11), BatchEnv(32, seed=11)
    assert torch.equal(a.tgt_cell, b.tgt_cell) and torch.equal(a.start, b.start)
    c = BatchEnv(32, seed=12)
    assert not torch.equal(a.tgt_cell, c.tgt_cell)


def test_all_states_obs_table_order():
    targets = [(1, flat(4, 6)), (0, flat(3, 2))]
    obs = all_states_obs(Layout(), targets)
    assert obs.shape == (4 * 49, 5, 7, 7)
    env = mdp.fixed_layout_env().with_targets([(1, 4, 6), (0, 3, 2)])
    for mask in range(4):
        for i in (0, 13, 48):
            s = mdp.State(pos=(i % 7, i // 7), remaining=mask)
            np.testing.assert_array_equal(obs[mask * 49 + i].numpy(), mdp.features(env, s))
