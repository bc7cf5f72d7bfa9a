"""The AIRL discriminator on numbers, and the reward plumbing."""
import math

import pytest

torch = pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")

from armchair_offline import airl  # noqa: E402
from armchair_offline.batch_env import BatchEnv  # noqa: E402


class Const(torch.nn.Module):
    """A state net returning a value per observation read from its pos map (cell index)."""

    def __init__(self, table):
        super().__init__()
        self.table = torch.tensor(table, dtype=torch.float64)

    def forward(self, obs):
        return self.table[obs[:, 0].reshape(obs.shape[0], -1).argmax(1)]


def obs_at(cells):
    env = BatchEnv(len(cells))
    env.set_envs([([], c) for c in cells])
    return env.obs()


def test_f_and_D_on_numbers():
    gamma = 0.9
    g = Const([0.0] * 49)
    h = Const([0.0] * 49)
    g.table[3] = 0.7
    h.table[3] = 0.2
    h.table[4] = 1.5
    s = obs_at([3, 3])
    s2 = obs_at([4, 4])
    term = torch.tensor([False, True])
    f = airl.disc_f(g, h, s, s2, term, gamma)
    assert f.tolist() == pytest.approx([0.7 + 0.9 * 1.5 - 0.2, 0.7 - 0.2])  # masked h(s')
    pi = torch.tensor([0.25, 0.6], dtype=torch.float64)
    logit = airl.disc_logit(f, torch.log(pi))
    D = torch.sigmoid(logit)
    want = [math.exp(x) / (math.exp(x) + p) for x, p in zip(f.tolist(), pi.tolist())]
    assert D.tolist() == pytest.approx(want, rel=1e-12)
    # generator reward log D - log(1 - D) = f - log pi
    r = torch.log(D) - torch.log1p(-D)
    assert r.tolist() == pytest.approx((f - torch.log(pi)).tolist(), rel=1e-9)


def test_loss_is_logistic_regression():
    le = torch.tensor([2.0, -1.0], dtype=torch.float64)
    lp = torch.tensor([0.5], dtype=torch.float64)
    sig = lambda x: 1 / (1 + math.exp(-x))  # noqa: E731
    want = 0.5 * (-(math.log(sig(2.0)) + math.log(sig(-1.0))) / 2 - math.log(1 - sig(0.5)))
    assert float(airl.disc_loss(le, lp)) == pytest.approx(want, rel=1e-12)


def test_rewards_use_current_discriminator_and_see_arrival():
    """Rewards are recomputed from the current g, h (not stored at collection), and a
    rollout that contains arrivals at F has those transitions with terminal=True."""
    torch.manual_seed(0)
    cfg = airl.AIRLConfig(n_envs=16, n_steps=40, hidden=(16, 16), g_hidden=(8,),
                          h_hidden=(8,), disc_steps=2)
    env = BatchEnv(16, seed=3)
    # a fake expert: two transitions
    ex = dict(obs=obs_at([0, 1]), act=torch.tensor([3, 3]), obs_next=obs_at([1, 2]),
              terminal=torch.tensor([False, True]))
    a = airl.AIRL(cfg, ex)
    ro = a.ppo.rollout(env)
    r1 = a.rewards(ro)
    a.disc_update(ro)
    r2 = a.rewards(ro)
    assert not torch.allclose(r1, r2)
    T, B = ro["act"].shape
    f = a.f(ro["obs"].reshape(T * B, 5, 7, 7), ro["obs_next"].reshape(T * B, 5, 7, 7),
            ro["terminal"].reshape(T * B)).reshape(T, B)
    assert torch.allclose(r2, f - ro["logp"], atol=1e-6)
    # arrival transitions: s' has the human on F
    arr = ro["terminal"]
    if bool(arr.any()):
        on_f = ro["obs_next"][arr][:, 0, 6, 6]
        assert bool((on_f == 1).all())


def test_demos_round_trip_against_mdp(tmp_path):
    """Demonstrations written by demos.generate and read by load_transitions: every
    (s, a) -> s' equals mdp.step, episodes start at their environment's start, the last
    transition of an episode is there with its final state (terminal = reached F)."""
    import numpy as np
    from armchair_offline import demos, mdp
    from armchair_offline.nets import PolicyNet

    torch.manual_seed(1)
    pol = PolicyNet(hidden=(16, 16))
    with torch.no_grad():
        pol.head.bias.copy_(torch.tensor([2.0, -1.0, -1.0, 2.0, 0.0]))  # drift to F
    path = str(tmp_path / "d.npz")
    s = demos.generate(pol, 200, env_seed=5, act_seed=6, path=path)
    d = demos.load(path)
    tr = demos.load_transitions(path)
    envs = demos.reference_envs(200, 5)
    base = mdp.fixed_layout_env()
    assert s["episodes"] == 200 and 0 < s["reached_F"] < 1
    off = d["offset"]
    n_term = 0
    for i in range(200):
        targets, start = envs[i]
        env = base.with_targets([(t, c % 7, c // 7) for t, c in targets])
        st = mdp.reset(env, (start % 7, start // 7))
        ret = 0.0
        for k in range(off[i], off[i + 1]):
            assert (d["pos"][k], d["rem"][k]) == (st.pos[1] * 7 + st.pos[0], st.remaining)
            np.testing.assert_array_equal(tr["obs"][k].numpy(), mdp.features(env, st))
            st, r = mdp.step(env, st, int(d["action"][k]))
            ret += r
            np.testing.assert_array_equal(tr["obs_next"][k].numpy(), mdp.features(env, st))
            assert bool(tr["terminal"][k]) == (st.done and st.pos == tuple(env.terminal))
            assert bool(tr["done"][k]) == st.done
        assert st.done
        assert d["final_pos"][i] == st.pos[1] * 7 + st.pos[0] and d["final_rem"][i] == \
            st.remaining
        assert d["ret"][i] == pytest.approx(ret, abs=1e-9)
        n_term += bool(d["terminal"][i])
    assert n_term == int(tr["terminal"].sum()) > 0


def test_successors_match_batch_env():
    """AIRL.successors (all five actions' next maps, used to initialise f) equals stepping
    the batched MDP with each action."""
    torch.manual_seed(2)
    cfg = airl.AIRLConfig(n_envs=4, n_steps=4, hidden=(8,), g_hidden=(8,), h_hidden=(8,))
    env = BatchEnv(300, seed=9)
    has = env.n_t > 0
    env.pos = torch.where(has & (torch.rand(300) < 0.5), env.tgt_cell[:, 0], env.pos)
    obs = env.obs()
    ex = dict(obs=obs[:2], act=torch.tensor([0, 0]), obs_next=obs[:2],
              terminal=torch.tensor([False, False]))
    a = airl.AIRL(cfg, ex)
    nxt, term = a.successors(obs)
    for act in range(5):
        p2, r2, _, _, terminal, _, _, _ = env.transition(env.pos, env.rem, env.t,
                                                         torch.full((300,), act))
        assert torch.equal(nxt[:, act], env.obs_of(p2, r2)), act
        assert torch.equal(term[:, act], terminal)


def test_default_airl_config_has_no_behaviour_cloning_term():
    """The pipeline's AIRL (train.AIRL_FULL) is the paper's formulation: no BC anchor in the
    generator's loss, no BC warm start, no regression of f on a BC policy, entropy weight 1
    (D = exp f / (exp f + pi)); and the generator update gets no auxiliary loss."""
    from armchair_offline import train
    cfg = airl.AIRLConfig(**train.AIRL_FULL)
    assert cfg.bc_coef == 0.0 and cfg.bc_epochs == 0 and cfg.disc_pretrain_steps == 0
    assert cfg.ent_weight == 1.0
    assert cfg.total_steps == 3_500_000 and cfg.gen_lr == 4e-4 and cfg.disc_lr == 4e-4
    assert cfg.disc_batch == 256 and cfg.epochs == 5 and cfg.clip == 0.1
    assert cfg.gamma == 0.999


def test_generator_update_gets_no_aux_loss_without_bc(monkeypatch):
    """train_airl with the default (bc_coef 0) calls PPO.update with aux_loss=None."""
    from armchair_offline import ppo
    seen = []
    orig = ppo.PPO.update

    def spy(self, ro, rewards, **kw):
        seen.append(kw.get("aux_loss"))
        return orig(self, ro, rewards, **kw)

    monkeypatch.setattr(ppo.PPO, "update", spy)
    ex = dict(obs=obs_at([0, 1, 2]), act=torch.tensor([3, 3, 3]), obs_next=obs_at([1, 2, 3]),
              terminal=torch.tensor([False, False, True]), ep=torch.tensor([0, 0, 0]))
    cfg = airl.AIRLConfig(total_steps=256, n_envs=8, n_steps=16, hidden=(8,), g_hidden=(8,),
                          h_hidden=(8,), disc_steps=1, absorbing=True, norm_adv=True)
    airl.train_airl(cfg, ex, log=lambda m: None, env_seed=5)
    assert seen and all(a is None for a in seen)


def test_absorbing_state_weights_and_terminal_value():
    """Absorbing state (DAC): an expert episode of length L that reaches F adds 30 - L
    absorbing steps; the generator's value after an arrival at step t is
    f_abs (1 - gamma^(30 - t)) / (1 - gamma)."""
    ex = dict(obs=obs_at([0, 1, 2, 5]), act=torch.tensor([3, 3, 3, 3]),
              obs_next=obs_at([1, 2, 3, 6]), terminal=torch.tensor([False, False, True, False]),
              ep=torch.tensor([0, 0, 0, 1]))
    cfg = airl.AIRLConfig(n_envs=2, n_steps=2, hidden=(8,), g_hidden=(8,), h_hidden=(8,),
                          absorbing=True, gamma=0.9)
    a = airl.AIRL(cfg, ex)
    assert a.q_expert == pytest.approx(27 / (27 + 4))  # episode 0: 3 steps then F
    with torch.no_grad():
        a.abs.g.fill_(0.5)
        a.abs.h.fill_(2.0)
    fa = 0.5 + (0.9 - 1.0) * 2.0
    ro = dict(t_next=torch.tensor([[4, 30]]))
    v = a.terminal_values(ro)
    assert v[0, 0].item() == pytest.approx(fa * (1 - 0.9 ** 26) / (1 - 0.9), rel=1e-5)
    assert v[0, 1].item() == pytest.approx(0.0, abs=1e-6)
    # f at an arrival uses h_abs for s'
    f = airl.disc_f(a.g, a.h, ex["obs"][2:3], ex["obs_next"][2:3], ex["terminal"][2:3], 0.9,
                    a.abs.h)
    with torch.no_grad():
        want = a.g(ex["obs"][2:3]) + 0.9 * 2.0 - a.h(ex["obs"][2:3])
    assert torch.allclose(f, want, atol=1e-6)
