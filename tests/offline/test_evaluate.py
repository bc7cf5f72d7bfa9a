"""evaluate.policy_stats: the stochasticity figures of Table 5 (issue 11 item 1)."""
import math

import pytest

torch = pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")
from armchair_offline import evaluate  # noqa: E402
from armchair_offline.demos import reference_envs  # noqa: E402
from armchair_offline.nets import PolicyNet  # noqa: E402


def _const_policy(logits):
    pol = PolicyNet(hidden=(8,))
    with torch.no_grad():
        pol.head.weight.zero_()
        pol.head.bias.copy_(torch.tensor(logits))
    return pol


def test_uniform_policy_has_entropy_ln5_and_leaves_its_argmax_path():
    envs = reference_envs(40, 1)
    s = evaluate.policy_stats(_const_policy([0.0] * 5), envs, seed=3)
    assert s["entropy"] == pytest.approx(math.log(5), abs=1e-5)
    assert s["leaves_argmax"] > 0.9


def test_deterministic_policy_never_leaves_its_argmax_path():
    envs = reference_envs(40, 1)
    s = evaluate.policy_stats(_const_policy([0.0, 0.0, 0.0, 60.0, 0.0]), envs, seed=3)
    assert s["entropy"] < 1e-6
    assert s["leaves_argmax"] == 0.0
