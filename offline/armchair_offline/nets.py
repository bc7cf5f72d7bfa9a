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

# Input encoding of a trunk without conv layers (the pipeline's nets), x in R^921:
#   x[ch * 49 + r * 7 + c]            = maps[ch][r][c], ch 0 pos, 1 A, 2 B, 3 obstacles, 4 F
#   x[245 + k * 169 + er * 13 + ec]   = EgoView channel k (0 A, 1 B, 2 obstacles, 3 F) at
#                                       window cell (er, ec) = (r - r_h + 6, c - c_h + 6),
#                                       cells outside the grid read 1 in the obstacle channel
#   x[921]                            = steps left (critic of pi* only)
# then Linear + ReLU (LeakyReLU 0.01 for g and h) per hidden layer, then the head.
FLAT_DIM = N_IN_CH * GRID * GRID  # 245


_RC = torch.arange(GRID * GRID)
_ROW, _COL = _RC // GRID, _RC % GRID


class SparseObs:
    """Observations on the fixed training layout, encoded once for the sparse first layer
    (``encode_obs``): the human's cell [n], the flat and ego input columns of the (at most
    4) targets [n, 8] and their values [n, 8]. Nets accept it in place of the maps (PPO and
    the discriminator encode a rollout once and index it per minibatch)."""

    __slots__ = ("pos", "ix", "w")

    def __init__(self, pos, ix, w):
        self.pos, self.ix, self.w = pos, ix, w

    def __getitem__(self, i):
        return SparseObs(self.pos[i], self.ix[i], self.w[i])

    def __len__(self):
        return self.pos.shape[0]

    @property
    def shape(self):
        return (self.pos.shape[0],)

    @staticmethod
    def cat(parts):
        return SparseObs(torch.cat([p.pos for p in parts]), torch.cat([p.ix for p in parts]),
                         torch.cat([p.w for p in parts]))


def cat_obs(parts):
    """torch.cat for maps or SparseObs alike."""
    return SparseObs.cat(parts) if isinstance(parts[0], SparseObs) else torch.cat(parts)


def encode_obs(obs, k: int = 4):
    """SparseObs of maps [n, 5, 7, 7] when they are on the fixed layout with at most k
    targets each, else None."""
    from .batch_env import Layout
    n = obs.shape[0]
    flat = obs.reshape(n, N_IN_CH, GRID * GRID)
    lay = Layout()
    if not (bool((flat[:, 3] == lay.obstacle.float()).all()) and
            bool((flat[:, 4].argmax(dim=1) == lay.terminal).all()) and
            bool((flat[:, 4].sum(dim=1) == 1).all()) and
            bool((flat[:, 1:3].sum(dim=(1, 2)) <= k).all())):
        return None
    pos = flat[:, 0].argmax(dim=1)
    vals, idx = flat[:, 1:3].reshape(n, 2 * GRID * GRID).topk(k, dim=1)
    ch, cell = idx // (GRID * GRID), idx % (GRID * GRID)
    er = _ROW[cell] - _ROW[pos][:, None] + (GRID - 1)
    ec = _COL[cell] - _COL[pos][:, None] + (GRID - 1)
    fi = (1 + ch) * (GRID * GRID) + cell
    ei = FLAT_DIM + ch * (EGO * EGO) + er * EGO + ec
    return SparseObs(pos, torch.cat([fi, ei], dim=1), torch.cat([vals, vals], dim=1))


def maybe_encode(obs, *modules):
    """encode_obs(obs) when every module has the sparse first layer, else obs."""
    if all(getattr(getattr(m, "trunk", m), "sparse", None) is not None for m in modules):
        code = encode_obs(obs)
        if code is not None:
            return code
    return obs


class _SparseFirst(nn.Module):
    """The first Linear layer of a conv-free ego trunk, computed exactly but without the
    921-wide dense product, for inputs on the fixed training layout: x splits into a part
    that depends only on the human's cell (pos map, fixed obstacles and F, and their ego
    view) and at most 4 target entries (each one flat and one ego column). So
    W x = W S[pos] + sum_targets (W[:, flat] + W[:, ego]), S the [49, 921] table of the
    target-free inputs. Same function as the dense layer (up to float summation order);
    about 5x fewer multiply-adds on the batches of PPO and the discriminator. Inputs on
    another layout or with more than 4 targets take the dense path."""

    K = 4

    def __init__(self, ego: EgoView):
        super().__init__()
        from .batch_env import Layout
        lay = Layout()
        static = torch.zeros(2, GRID * GRID)
        static[0] = lay.obstacle.float()
        static[1, lay.terminal] = 1.0
        self.register_buffer("static", static, persistent=False)
        obs = torch.zeros(GRID * GRID, N_IN_CH, GRID * GRID)
        obs[:, 3:5] = static
        obs[torch.arange(GRID * GRID), 0, torch.arange(GRID * GRID)] = 1.0
        obs = obs.view(-1, N_IN_CH, GRID, GRID)
        table = torch.cat([obs.flatten(1), ego(obs)], dim=1)  # [49, 921], 0/1
        self.in_dim = table.shape[1]
        nnz = (table != 0).sum(dim=1)
        L = int(nnz.max())
        sidx = torch.zeros(GRID * GRID, L, dtype=torch.long)
        sw = torch.zeros(GRID * GRID, L)
        for p in range(GRID * GRID):
            nz = table[p].nonzero().flatten()
            sidx[p, : len(nz)] = nz
            sw[p, : len(nz)] = table[p, nz]
        self.register_buffer("sidx", sidx, persistent=False)  # nonzero columns per cell
        self.register_buffer("sw", sw, persistent=False)
        rc = torch.arange(GRID * GRID)
        self.register_buffer("row", rc // GRID, persistent=False)
        self.register_buffer("col", rc % GRID, persistent=False)

    def forward(self, linear: nn.Linear, code: SparseObs, extra=None):
        wt = linear.weight.t().contiguous()  # [in, H]
        base = nn.functional.embedding_bag(self.sidx, wt, per_sample_weights=self.sw,
                                           mode="sum")  # [49, H] = S @ W^T
        y = linear.bias + nn.functional.embedding(code.pos, base) + \
            nn.functional.embedding_bag(code.ix, wt, per_sample_weights=code.w, mode="sum")
        if extra is not None:
            y = y + extra.reshape(len(code), -1) @ wt[self.in_dim:]
        return y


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
        self.sparse = _SparseFirst(self.ego) if ego and not conv and hidden else None

    def forward(self, obs, extra=None, dense=False):
        if isinstance(obs, SparseObs):
            return self.fc[1:](self.sparse(self.fc[0], obs, extra if self.extra_in else None))
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        if self.sparse is not None and not dense:
            code = encode_obs(obs)
            if code is not None:
                return self.fc[1:](self.sparse(self.fc[0], code,
                                               extra if self.extra_in else None))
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

    def __init__(self, conv=(), hidden=(128, 128), ego=True, spectral_norm=False):
        super().__init__()
        self.arch = dict(conv=list(conv), hidden=list(hidden), ego=bool(ego))
        if spectral_norm:
            self.arch["spectral_norm"] = True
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
        if spectral_norm:
            fc = [nn.utils.parametrizations.spectral_norm(m) if isinstance(m, nn.Linear) else m
                  for m in fc]
        self.fc = nn.Sequential(*fc)
        self.sparse = _SparseFirst(self.ego) if ego and not conv and hidden else None

    def forward(self, obs, dense=False):
        if isinstance(obs, SparseObs):
            return self.fc[1:](self.sparse(self.fc[0], obs)).squeeze(-1)
        assert obs.dim() == 4 and obs.shape[1:] == (N_IN_CH, GRID, GRID), obs.shape
        if self.sparse is not None and not dense:
            code = encode_obs(obs)
            if code is not None:
                return self.fc[1:](self.sparse(self.fc[0], code)).squeeze(-1)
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
