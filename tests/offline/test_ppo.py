"""GAE and discounted returns against hand computations; PPO plumbing."""
import pytest

torch = pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")

from armchair_offline.ppo import PPO, PPOConfig, discounted_returns, gae  # noqa: E402
from armchair_offline.batch_env import BatchEnv  # noqa: E402


def col(*xs):
    return torch.tensor(xs, dtype=torch.float64)[:, None]  # [T, 1]


def test_discounted_returns_by_hand():
    # one episode of 3 steps ending at t=2, then a second one cut by the segment end
    r = col(1.0, 2.0, 3.0, 4.0, 5.0)
    ends = col(0, 0, 1, 0, 0).bool()
    g = 0.5
    ret = discounted_returns(r, ends, g, bootstrap=torch.tensor([10.0], dtype=torch.float64))
    want = [1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3, 3.0, 4 + 0.5 * 5 + 0.25 * 10, 5 + 0.5 * 10]
    assert ret[:, 0].tolist() == pytest.approx(want, abs=1e-12)


def test_gae_by_hand():
    g, lam = 0.9, 0.8
    r = col(1.0, -1.0, 0.5, 2.0)
    v = col(0.3, 0.2, 0.1, 0.4)
    nv = col(0.2, 0.1, 7.0, 0.6)  # V(s_{t+1}) before reset; s_3 is terminal -> 7 unused
    terminal = col(0, 0, 1, 0).bool()
    ends = terminal.clone()
    adv = gae(r, v, nv, terminal, ends, g, lam)[:, 0].tolist()
    d0 = 1.0 + g * 0.2 - 0.3
    d1 = -1.0 + g * 0.1 - 0.2
    d2 = 0.5 - 0.1  # terminal: no bootstrap
    d3 = 2.0 + g * 0.6 - 0.4  # segment end: bootstrap with V(s_4)
    a3 = d3
    a2 = d2  # episode ended at 2: nothing flows back from 3
    a1 = d1 + g * lam * a2
    a0 = d0 + g * lam * a1
    assert adv == pytest.approx([a0, a1, a2, a3], abs=1e-12)


def test_gae_truncation_bootstrap_vs_not():
    """Time limit at step 1: with bootstrapping (terminal False, ends True) the successor
    value enters delta but the recursion stops; without it neither does."""
    g, lam = 0.99, 0.95
    r = col(0.0, -20.0)
    v = col(1.0, 2.0)
    nv = col(2.0, 5.0)
    ends = col(0, 1).bool()
    boot = gae(r, v, nv, col(0, 0).bool(), ends, g, lam)[:, 0]
    noboot = gae(r, v, nv, col(0, 1).bool(), ends, g, lam)[:, 0]
    assert float(boot[1]) == pytest.approx(-20 + g * 5 - 2)
    assert float(noboot[1]) == pytest.approx(-20 - 2)
    assert float(boot[0]) == pytest.approx((0 + g * 2 - 1) + g * lam * float(boot[1]))


def test_gae_lambda_one_equals_returns_minus_values():
    torch.manual_seed(0)
    T, B = 12, 5
    r = torch.randn(T, B, dtype=torch.float64)
    v = torch.randn(T, B, dtype=torch.float64)
    ends = torch.rand(T, B) < 0.2
    last_v = torch.randn(B, dtype=torch.float64)
    nv = torch.cat([v[1:], last_v[None]])
    adv = gae(r, v, nv, ends, ends, 0.97, 1.0)
    ret = discounted_returns(r, ends, 0.97, bootstrap=last_v)
    assert torch.allclose(adv + v, ret, atol=1e-10)


def test_rollout_shapes_and_update_runs():
    cfg = PPOConfig(n_envs=8, n_steps=16, minibatches=2, epochs=2, hidden=(32, 32))
    env = BatchEnv(cfg.n_envs, seed=1)
    ppo = PPO(cfg)
    ro = ppo.rollout(env)
    assert ro["obs"].shape == (16, 8, 5, 7, 7) and ro["obs_next"].shape == (16, 8, 5, 7, 7)
    # obs_next of a step that did not end the episode is the next step's obs
    same = ~ro["done"][:-1]
    assert torch.equal(ro["obs_next"][:-1][same], ro["obs"][1:][same])
    stats = ppo.update(ro, ro["rew"])
    assert all(torch.isfinite(torch.tensor(v)) for v in stats.values())
    # the policy is stochastic and normalised
    p = ppo.policy.probs(ro["obs"][0])
    assert torch.allclose(p.sum(1), torch.ones(8), atol=1e-6)


def test_pi_star_config_meets_the_issue_and_keeps_morals_variant():
    """pi* trains for at least the issue's 1.6e6 steps; MORAL's constant entropy bonus is kept
    as PPO_MORAL (the measured comparison in train.py), not the default (issue 11 item 1)."""
    from armchair_offline import train
    cfg = PPOConfig(**train.PPO_FULL)
    assert cfg.total_steps >= 1_600_000
    assert cfg.gamma == 0.999 and cfg.clip == 0.1 and cfg.epochs == 5
    moral = PPOConfig(**train.PPO_MORAL)
    assert moral.ent_coef == 0.05 and moral.ent_coef_final is None and moral.prior_coef == 0.0
    assert train.AIRL_FULL["disc_steps"] == 32 and train.AIRL_FULL["bc_coef"] == 0.0
