"""Networks of the offline pipeline: policy (actor), critic, AIRL reward g(s) and shaping h(s).

All take the five feature maps as float32 ``[B, 5, 7, 7]`` (index ``[b][ch][r][c]``, channel
first, the convention of batch_env.py and mdp.features). There is no reshape of another
layout anywhere (MORAL pitfall 1): convolutions see the grid as rows x columns.

A trunk is ``conv`` layers (3x3, padding 1, stride 1, ReLU; they keep the 7x7 grid) then
fully connected layers (ReLU). MORAL's nets (Conv k2 64 -> 256 -> heads 32, ~3 MMAC per
sample) cost ~20x more on a CPU; with the default one 16-channel conv and two hidden
layers of 256 this one is ~0.3 MMAC per sample, which makes 5.1e6 environment steps with
5 PPO epochs fit a 2-core budget. Checkpoints store the configuration with the weights
(``save`` / ``load``) so a net can be rebuilt without code changes.
"""
from __future__ import annotations

import torch
from torch import nn

N_IN_CH = 5
GRID = 7
N_ACTIONS = 5

DEFAULT_ARCH = dict(conv=[16], hidden=[256, 256])


class Trunk(nn.Module):
    def __init__(self, conv=(16,), hidden=(256, 256), extra_in: int = 0):
        super().__init__()
        layers = []
        ch = N_IN_CH
        for c in conv:
            layers += [nn.Conv2d(ch, c, 3, padding=1), nn.ReLU()]
            ch = c
        self.conv = nn.Sequential(*layers)
        self.extra_in = extra_in
        width = ch * GRID * GRID + extra_in
        fc = []
        for h in hidden:
            fc += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.fc = nn.Sequential(*fc)
        self.out_dim = width

    def forward(self, obs, extra=None):
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        x = self.conv(obs).flatten(1)
        if self.extra_in:
            x = torch.cat([x, extra.reshape(x.shape[0], self.extra_in)], dim=1)
        return self.fc(x)


class PolicyNet(nn.Module):
    """pi(a|s): logits over the 5 actions from the five maps only."""

    def __init__(self, conv=(16,), hidden=(256, 256)):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden))
        self.trunk = Trunk(conv, hidden)
        self.head = nn.Linear(self.trunk.out_dim, N_ACTIONS)
        with torch.no_grad():  # small initial logits: a near-uniform start
            self.head.weight.mul_(0.01)
            self.head.bias.zero_()

    def forward(self, obs):
        return self.head(self.trunk(obs))

    def log_probs(self, obs):
        return torch.log_softmax(self.forward(obs), dim=-1)

    def probs(self, obs):
        return torch.softmax(self.forward(obs), dim=-1)


class ValueNet(nn.Module):
    """V(s[, steps left]): the critic. With ``time_input`` it also sees the fraction of
    steps left (asymmetric critic, see ppo.py), which the actor never sees."""

    def __init__(self, conv=(16,), hidden=(256, 256), time_input: bool = False):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden), time_input=bool(time_input))
        self.trunk = Trunk(conv, hidden, extra_in=1 if time_input else 0)
        self.head = nn.Linear(self.trunk.out_dim, 1)

    def forward(self, obs, steps_left=None):
        return self.head(self.trunk(obs, steps_left)).squeeze(-1)


class ScalarStateNet(nn.Module):
    """A state-only scalar network (AIRL g(s) or h(s)): MLP with LeakyReLU(0.01) as MORAL."""

    def __init__(self, conv=(), hidden=(128, 128)):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden))
        layers = []
        ch = N_IN_CH
        for c in conv:
            layers += [nn.Conv2d(ch, c, 3, padding=1), nn.LeakyReLU(0.01)]
            ch = c
        self.conv = nn.Sequential(*layers)
        width = ch * GRID * GRID
        fc = []
        for h in hidden:
            fc += [nn.Linear(width, h), nn.LeakyReLU(0.01)]
            width = h
        fc.append(nn.Linear(width, 1))
        self.fc = nn.Sequential(*fc)

    def forward(self, obs):
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        return self.fc(self.conv(obs).flatten(1)).squeeze(-1)


def save(path, **modules_and_meta):
    """Save modules (their arch and state_dict) and plain metadata into one file."""
    blob = {}
    for k, v in modules_and_meta.items():
        if isinstance(v, nn.Module):
            blob[k] = dict(cls=type(v).__name__, arch=v.arch, state_dict=v.state_dict())
        else:
            blob[k] = v
    tmp = str(path) + ".tmp"
    torch.save(blob, tmp)
    import os
    os.replace(tmp, path)


_CLASSES = dict(PolicyNet=PolicyNet, ValueNet=ValueNet, ScalarStateNet=ScalarStateNet)


def load(path):
    """Load a file written by ``save``: modules are rebuilt (eval mode), metadata as is."""
    blob = torch.load(path, map_location="cpu", weights_only=False)
    out = {}
    for k, v in blob.items():
        if isinstance(v, dict) and "cls" in v and "state_dict" in v:
            m = _CLASSES[v["cls"]](**v["arch"])
            m.load_state_dict(v["state_dict"])
            m.eval()
            out[k] = m
        else:
            out[k] = v
    return out
