"""The sparse first layer (nets._SparseFirst / SparseObs) is the dense network's function:
outputs and gradients equal the dense path on random states of the fixed layout, and
inputs it cannot encode (another layout) take the dense path."""
import pytest

torch = pytest.importorskip("torch")

from armchair_offline import nets  # noqa: E402
from armchair_offline.batch_env import BatchEnv  # noqa: E402


def _states(n=300, seed=3):
    env = BatchEnv(64, seed=seed)
    g = torch.Generator().manual_seed(seed)
    out = []
    while sum(o.shape[0] for o in out) < n:
        out.append(env.obs())
        env.step(torch.randint(0, 5, (64,), generator=g))
    return torch.cat(out)[:n]


def test_sparse_equals_dense_policy_value_and_g():
    torch.manual_seed(0)
    obs = _states()
    p = nets.PolicyNet(hidden=(32, 16))
    v = nets.ValueNet(hidden=(32, 16), time_input=True)
    g = nets.ScalarStateNet(hidden=(32, 16))
    for m in (p.trunk.fc[0], v.trunk.fc[0], g.fc[0]):
        torch.nn.init.normal_(m.weight)
    sl = torch.rand(obs.shape[0])
    assert nets.encode_obs(obs) is not None
    assert torch.allclose(p.trunk(obs), p.trunk(obs, dense=True), atol=1e-4)
    code = nets.encode_obs(obs)
    assert torch.allclose(p.trunk(code), p.trunk(obs, dense=True), atol=1e-4)
    assert torch.allclose(v.trunk(code[10:50], sl[10:50]),
                          v.trunk(obs[10:50], sl[10:50], dense=True), atol=1e-4)
    assert torch.allclose(g(obs), g(obs, dense=True), atol=1e-4)
    w = g.fc[0].weight
    ga = torch.autograd.grad(g(obs).sum(), w)[0]
    gb = torch.autograd.grad(g(obs, dense=True).sum(), w)[0]
    assert torch.allclose(ga, gb, atol=1e-3 * float(gb.abs().max()))


def test_other_layout_takes_the_dense_path():
    obs = _states(20)
    other = obs.clone()
    other[:, 3, 0, 0] = 1.0  # an extra obstacle: not the training layout
    assert nets.encode_obs(other) is None
    p = nets.PolicyNet(hidden=(8,))
    assert torch.allclose(p(other), p.head(p.trunk(other, dense=True)))
