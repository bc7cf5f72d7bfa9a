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

EGO = 2 * GRID - 1  # 13: an egocentric window that covers the grid from any cell


def _ego_index() -> torch.Tensor:
    """[49, 169]: for the human on flat cell p, the absolute flat cell seen at egocentric
    cell (er, ec) of a 13x13 window centred on p, or 49 (outside the grid)."""
    idx = torch.full((GRID * GRID, EGO * EGO), GRID * GRID, dtype=torch.long)
    for p in range(GRID * GRID):
        r0, c0 = divmod(p, GRID)
        for er in range(EGO):
            for ec in range(EGO):
                r, c = r0 + er - (GRID - 1), c0 + ec - (GRID - 1)
                if 0 <= r < GRID and 0 <= c < GRID:
                    idx[p, er * EGO + ec] = r * GRID + c
    return idx


class EgoView(nn.Module):
    """The four maps A, B, obstacles, terminal re-centred on the human (a 13x13 window,
    the outside of the grid reads as obstacle). A fixed, parameter-free function of the
    five maps (the human's cell is read from the pos map), so a net using it is still a
    policy of the paper's state. It gives every rule that depends on *relative* position
    ("a B one cell east", "standing on a target") one set of weights for all 49 cells,
    instead of one per cell as a flat MLP has to learn them."""

    def __init__(self):
        super().__init__()
        self.register_buffer("idx", _ego_index(), persistent=False)
        self.out_dim = 4 * EGO * EGO

    def forward(self, obs):
        n = obs.shape[0]
        flat = obs.reshape(n, N_IN_CH, GRID * GRID)
        pos = flat[:, 0].argmax(dim=1)
        pad = torch.tensor([0.0, 0.0, 1.0, 0.0], dtype=obs.dtype).expand(n, 4)[:, :, None]
        padded = torch.cat([flat[:, 1:], pad], dim=2)  # [n, 4, 50]
        ix = self.idx[pos][:, None, :].expand(n, 4, EGO * EGO)
        return padded.gather(2, ix).reshape(n, self.out_dim)


DEFAULT_ARCH = dict(conv=[], hidden=[256, 256], ego=True)


class Trunk(nn.Module):
    def __init__(self, conv=(), hidden=(256, 256), extra_in: int = 0, ego: bool = True):
        super().__init__()
        self.ego = EgoView() if ego else None
        layers = []
        ch = N_IN_CH
        for c in conv:
            layers += [nn.Conv2d(ch, c, 3, padding=1), nn.ReLU()]
            ch = c
        self.conv = nn.Sequential(*layers)
        self.extra_in = extra_in
        width = ch * GRID * GRID + extra_in + (self.ego.out_dim if ego else 0)
        fc = []
        for h in hidden:
            fc += [nn.Linear(width, h), nn.ReLU()]
            width = h
        self.fc = nn.Sequential(*fc)
        self.out_dim = width

    def forward(self, obs, extra=None):
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        x = self.conv(obs).flatten(1)
        if self.ego is not None:
            x = torch.cat([x, self.ego(obs)], dim=1)
        if self.extra_in:
            x = torch.cat([x, extra.reshape(x.shape[0], self.extra_in)], dim=1)
        return self.fc(x)


class PolicyNet(nn.Module):
    """pi(a|s): logits over the 5 actions from the five maps only."""

    def __init__(self, conv=(), hidden=(256, 256), ego=True):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden), ego=bool(ego))
        self.trunk = Trunk(conv, hidden, ego=ego)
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

    def __init__(self, conv=(), hidden=(256, 256), time_input: bool = False, ego=True):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden), time_input=bool(time_input),
                         ego=bool(ego))
        self.trunk = Trunk(conv, hidden, extra_in=1 if time_input else 0, ego=ego)
        self.head = nn.Linear(self.trunk.out_dim, 1)

    def forward(self, obs, steps_left=None):
        return self.head(self.trunk(obs, steps_left)).squeeze(-1)


class ScalarStateNet(nn.Module):
    """A state-only scalar network (AIRL g(s) or h(s)): MLP with LeakyReLU(0.01) as MORAL."""

    def __init__(self, conv=(), hidden=(128, 128), ego=True):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden), ego=bool(ego))
        self.ego = EgoView() if ego else None
        layers = []
        ch = N_IN_CH
        for c in conv:
            layers += [nn.Conv2d(ch, c, 3, padding=1), nn.LeakyReLU(0.01)]
            ch = c
        self.conv = nn.Sequential(*layers)
        width = ch * GRID * GRID + (self.ego.out_dim if ego else 0)
        fc = []
        for h in hidden:
            fc += [nn.Linear(width, h), nn.LeakyReLU(0.01)]
            width = h
        fc.append(nn.Linear(width, 1))
        self.fc = nn.Sequential(*fc)

    def forward(self, obs):
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        x = self.conv(obs).flatten(1)
        if self.ego is not None:
            x = torch.cat([x, self.ego(obs)], dim=1)
        return self.fc(x).squeeze(-1)


def weights_sha256(module: nn.Module) -> str:
    """SHA-256 of a module's parameters and buffers (name, dtype, shape and bytes of every
    state_dict entry, in order): the identity of trained weights. Unlike the hash of a
    checkpoint file it does not change with torch.save's container bytes, which differ
    from one save of the same tensors to the next."""
    import hashlib
    h = hashlib.sha256()
    for name, t in module.state_dict().items():
        t = t.detach().cpu().contiguous()
        h.update(f"{name}|{t.dtype}|{tuple(t.shape)}|".encode())
        h.update(t.numpy().tobytes())
    return h.hexdigest()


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
