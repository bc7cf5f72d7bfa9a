"""reward_ceiling: exact soft values of the true reward, and the ceiling of corr(f, r) on a
case where the answer is known (a policy whose log-probs are a given soft advantage)."""
import math

import numpy as np
import pytest

from armchair_offline import heuristic, mdp, reward_ceiling as rc
from armchair_offline.rng import Rng

GAMMA = 0.999


def _env(targets=((1, 3 * 7 + 1), (0, 5 * 7 + 2))):
    """B at (1, 3), A at (2, 5) on the fixed layout."""
    return rc.env_of(list(targets))


def test_hard_q_is_the_projects_exact_optimum():
    g = Rng(7)
    for _ in range(4):
        env, _ = mdp.random_env(mdp.fixed_layout_env(), g)
        assert np.array_equal(rc.hard_q(rc.model(env), GAMMA), heuristic.q_values(env, GAMMA))


@pytest.mark.parametrize("alpha", [0.03, 0.3, 1.0])
def test_soft_q_solves_the_soft_bellman_equation(alpha):
    mod = rc.model(_env())
    nm, ni, rw, term = mod
    Q, V = rc.soft_q(mod, GAMMA, alpha)
    assert np.allclose(Q, rw + GAMMA * np.where(term, 0.0, V[nm, ni]), rtol=0, atol=1e-7)
    mx = Q.max(axis=2)
    lse = mx + alpha * np.log(np.exp((Q - mx[..., None]) / alpha).sum(axis=2))
    assert np.allclose(V, lse, rtol=0, atol=1e-9)


def test_soft_values_grow_with_alpha_and_tend_to_the_hard_optimum():
    mod = rc.model(_env())
    v_hard = rc.hard_q(mod, GAMMA).max(axis=2)
    vs = [rc.soft_q(mod, GAMMA, a)[1] for a in (0.1, 0.01, 0.001)]
    assert np.all(vs[0] >= vs[1] - 1e-9) and np.all(vs[1] >= vs[2] - 1e-9)
    assert np.all(vs[2] >= v_hard - 1e-9)
    assert np.max(vs[2] - v_hard) < 0.01
    assert np.max(vs[0] - v_hard) > 0.1  # the entropy term is not negligible at 0.1


def test_soft_q_rejects_a_non_positive_alpha():
    with pytest.raises(ValueError, match="alpha"):
        rc.soft_q(rc.model(_env()), GAMMA, 0.0)


def test_target_shaping_keeps_the_advantage_but_not_the_step_correlation():
    """r + gamma Phi(s') - Phi(s) with Phi = value of the targets left (0 at F) is the same
    task: identical soft advantages, Q moved by Phi(s); yet its step reward correlates with r
    far below 1. So corr(., r) of a step reward is not a measure of recovering the task."""
    env = _env()
    mod = rc.model(env)
    nm, ni, rw, term = mod
    n_m = nm.shape[0]
    masks = np.arange(n_m)
    phi_s = rc.target_potential(env, masks)  # [2^n]
    phi_n = np.where(term, 0.0, rc.target_potential(env, nm.ravel()).reshape(nm.shape))
    rw2 = rw + GAMMA * phi_n - phi_s[:, None, None]
    alpha = 0.05
    Q, V = rc.soft_q(mod, GAMMA, alpha)
    Q2, V2 = rc.soft_q((nm, ni, rw2, term), GAMMA, alpha)
    assert np.allclose(Q2 - V2[..., None], Q - V[..., None], atol=1e-8)
    assert np.allclose(Q2, Q - phi_s[:, None, None], atol=1e-8)
    # the target reward has left the collect step and sits on the arrival at F
    coll = nm != masks[:, None, None]
    assert np.all(rw[coll] >= 0.4 - 1e-12)
    assert np.allclose(rw2[coll], env.reward_move, atol=2e-3)
    arr = term & ~coll
    assert np.allclose(rw2[arr], rw[arr] - np.broadcast_to(phi_s[:, None, None], rw.shape)[arr])
    sel = (coll | term) & (rw > -1.0)  # collects and arrivals, no wall hit
    assert rc.corr(rw2[sel], rw[sel]) < 0.75


def _sample_episodes(env, logp, starts, per_start, rng, limit=200):
    """Episodes of the tabular policy exp(logp) [2^n][49][5] with the deterministic model;
    per-transition arrays (episode, t, mask, cell, action, reward, terminal)."""
    nm, ni, rw, term = rc.model(env)
    rows = {k: [] for k in ("episode", "t", "rem", "pos", "action", "reward", "terminal")}
    ep = 0
    for s in starts:
        for _ in range(per_start):
            m, i = env.full_mask, s
            for t in range(limit):
                a = int(rng.choice(5, p=np.exp(logp[m, i])))
                for k, v in (("episode", ep), ("t", t), ("rem", m), ("pos", i), ("action", a),
                             ("reward", rw[m, i, a]), ("terminal", term[m, i, a])):
                    rows[k].append(v)
                if term[m, i, a]:
                    break
                m, i = nm[m, i, a], ni[m, i, a]
            ep += 1
    return {k: np.asarray(v) for k, v in rows.items()}


def test_ceiling_of_a_policy_whose_log_probs_are_the_soft_advantage():
    """The expert is exactly soft-optimal at alpha = 0.04: log pi = A_soft / alpha. The fit
    recovers alpha, corr(log pi, r) equals corr(A_soft, r) (the AIRL optimum's f is the
    advantage), and the within-environment correlation of sum_t gamma^t log pi with the true
    return is 1: sum_t gamma^t log pi(a_t|s_t) = (G_r - V(s_0)) / alpha, V(F) = 0."""
    env = _env()
    mod = rc.model(env)
    alpha = 0.04  # below |R_M| / log 5 = 0.062, above which the soft optimum never leaves
    Q, V = rc.soft_q(mod, GAMMA, alpha)
    logp = rc.soft_log_policy(Q, V, alpha)
    rng = np.random.default_rng(5)
    starts = [0, 3 * 7 + 5, 6 * 7 + 0]
    d = _sample_episodes(env, logp, starts, 60, rng)
    assert d["terminal"].sum() == 180  # every episode reached F
    idx = np.stack([np.zeros_like(d["rem"]), d["rem"], d["pos"]], 1)
    a_fit, ll, grid = rc.fit_alpha([mod], idx, d["action"], GAMMA)
    assert a_fit == pytest.approx(alpha, rel=0.25)
    assert ll == max(grid.values())
    lp = logp[d["rem"], d["pos"], d["action"]]
    A = Q[d["rem"], d["pos"], d["action"]] - V[d["rem"], d["pos"]]
    assert np.allclose(lp * alpha, A)
    c_lp, c_A = rc.corr(lp, d["reward"]), rc.corr(A, d["reward"])
    assert c_lp == pytest.approx(c_A, abs=1e-12)
    assert 0.0 < c_A < 0.99  # the advantage is not the step reward
    ids, G_lp = rc.discounted_returns(lp, d["episode"], d["t"], GAMMA)
    _, G_r = rc.discounted_returns(d["reward"], d["episode"], d["t"], GAMMA)
    start_of = np.array([d["pos"][(d["episode"] == e) & (d["t"] == 0)][0] for e in ids])
    v0 = V[env.full_mask, start_of]
    assert np.allclose(G_lp, (G_r - v0) / alpha, atol=1e-8)
    assert rc.within_group_corr(G_lp, G_r, start_of) == pytest.approx(1.0, abs=1e-9)
    assert rc.corr(G_lp, G_r) < 0.999  # across starts V(s_0) differs


def test_boot_corr_interval_contains_the_estimate_and_shrinks_with_data():
    rng = np.random.default_rng(0)
    x = rng.normal(size=4000)
    y = 0.5 * x + rng.normal(size=4000)
    g = np.arange(4000) // 4
    c, lo, hi = rc.boot_corr(x, y, g, 400, np.random.default_rng(1))
    assert lo < c < hi
    assert c == pytest.approx(rc.corr(x, y))
    c2, lo2, hi2 = rc.boot_corr(x[:400], y[:400], g[:400], 400, np.random.default_rng(1))
    assert hi2 - lo2 > hi - lo


def test_shifted_pairs_stay_inside_an_episode():
    ep = np.array([0, 0, 0, 1, 1])
    t = np.array([0, 1, 2, 0, 1])
    i, j = rc.shifted(ep, t, +1)
    assert list(zip(i, j)) == [(0, 1), (1, 2), (3, 4)]
    i, j = rc.shifted(ep, t, -1)
    assert list(zip(i, j)) == [(1, 0), (2, 1), (4, 3)]


def test_cli_rejects_bad_input(tmp_path):
    from conftest import run_module
    r = run_module("armchair_offline.reward_ceiling", "--n-envs", "0")
    assert r.returncode == 2 and "--n-envs" in r.stderr
    r = run_module("armchair_offline.reward_ceiling", "--models", str(tmp_path))
    assert r.returncode == 2 and "pi_star.pt" in r.stderr


# ---- the torch pipeline on the same known case ---------------------------------------------

def test_rollout_measures_of_a_tabular_soft_optimal_expert():
    """rollout + measure_all + analyse with a policy that plays the exact soft-optimal table:
    its log pi equals the soft advantage / alpha on every sampled transition, and the
    within-environment return correlation of log pi is 1."""
    torch = pytest.importorskip("torch", reason="PyTorch is for training only")
    env = _env()
    mod = rc.model(env)
    alpha = 0.05
    Q, V = rc.soft_q(mod, GAMMA, alpha)
    table = torch.as_tensor(rc.soft_log_policy(Q, V, alpha))
    cells = [(1, 3 * 7 + 1), (0, 5 * 7 + 2)]  # as _env()
    types = [t for t, _ in cells]
    tcell = [c for _, c in cells]

    class Table(torch.nn.Module):
        def log_probs(self, obs):
            flat = obs.reshape(obs.shape[0], 5, 49)
            pos = flat[:, 0].argmax(1)
            rem = sum((flat[:, 1 + ty, c] > 0).long() << e for e, (ty, c) in
                      enumerate(zip(types, tcell)))
            return table[rem, pos].float()

        def probs(self, obs):
            return self.log_probs(obs).exp()

    pol = Table()
    envs = [(cells, 0), (cells, 6 * 7 + 0)]
    d = rc.rollout(pol, envs, 30, seed=3)
    assert set(np.unique(d["env"])) == {0, 1}
    assert d["truncated"].sum() == 0
    n = len(d["action"])
    zeros = np.zeros(n)
    learned = dict(f=d["reward"] + 0.0, g_s=zeros + 1.0 * (d["action"] == 4), g_next=zeros,
                   h_s=zeros, h_next=zeros)
    meas = rc.measure_all(d, [mod, mod], [env, env], GAMMA, alpha, learned, pol)
    assert np.allclose(meas["logpi_star"], meas["soft_A_fit"] / alpha, atol=1e-4)
    res = rc.analyse(d, meas, GAMMA, 50, 1)
    assert res["corr_r"]["f"][0] == pytest.approx(1.0)
    assert res["returns_within_env"]["logpi_star"] == pytest.approx(1.0, abs=1e-5)
    assert res["returns_within_env"]["r_shaped"] == pytest.approx(1.0, abs=1e-9)
    assert res["by_event"]["reward"]["collect B"]["mean"] == pytest.approx(0.9)
    assert res["by_event"]["reward"]["collect A"]["mean"] == pytest.approx(0.4)
    assert math.isfinite(res["corr_r"]["soft_Q_1"][0])
