"""Demonstrations of pi*: episodes on new random environments, and the episode runner.

Environments are drawn with the exact FORMATS.md procedure (``mdp.random_env`` from a
SplitMix64 ``Rng(seed)``), so a list of environments is reproducible in any language from
its seed. Each environment is played exactly once, from its start until it ends (F or the
time limit): no bias toward short episodes (MORAL keeps however many episodes finish in a
step budget, which favours short ones).

File format (``np.savez_compressed``, all arrays; N episodes, S = sum of lengths steps):

| key | shape, dtype | meaning |
|---|---|---|
| n_targets | [N] u1 | targets of episode i's environment |
| target_type | [N, 4] i1 | 0 A, 1 B, -1 unused (FORMATS.md order: A first) |
| target_cell | [N, 4] i1 | flat cell r*7+c, -1 unused |
| start | [N] u1 | start cell (flat) |
| offset | [N+1] i8 | steps of episode i are offset[i] .. offset[i+1]-1 |
| pos, rem | [S] u1 | the state *before* each action: cell and remaining mask |
| action | [S] u1 | action taken (sampled from pi*) |
| reward | [S] f4 | ground-truth reward of the step (f8 sum in ``ret``) |
| final_pos, final_rem | [N] u1 | the final state, after the last action (F or limit) |
| terminal | [N] u1 | 1 = reached F, 0 = time limit |
| ret | [N] f8 | ground-truth return (undiscounted sum) |
| n_a, n_b, collisions | [N] i2 | targets collected by type, wall/obstacle hits |
| seed, policy_sha256 | scalars | environment seed; SHA-256 of the policy's weights (nets.weights_sha256) |

The five maps of any state are rebuilt from (environment, pos, rem) with
``batch_env.BatchEnv.obs_of``; ``load_transitions`` returns (s, a, s', terminal) tensors
including the arrival transition into F (MORAL pitfall 3: its sampler never sees it).
"""
from __future__ import annotations

import hashlib
import json

import numpy as np
import torch

from . import mdp
from .batch_env import BatchEnv, GRID
from .rng import Rng

K_MAX = 4


def reference_envs(n: int, seed: int):
    """n random environments of Appendix A on the fixed layout, FORMATS.md procedure, from
    one Rng(seed): list of (targets [(type, flat cell)], start flat cell)."""
    base = mdp.fixed_layout_env()
    g = Rng(int(seed))
    out = []
    for _ in range(n):
        env, (sc, sr) = mdp.random_env(base, g)
        out.append(([(int(t), int(r) * GRID + int(c)) for t, c, r in env.targets],
                    int(sr) * GRID + int(sc)))
    return out


@torch.no_grad()
def run_episodes(policy, envs, seed: int, record: bool = False, chunk: int = 4096,
                 greedy: bool = False):
    """Play each environment once with policy (a PolicyNet; actions sampled from it with a
    torch.Generator seeded with seed, or its argmax with greedy). Returns a dict of
    per-episode numpy arrays (length, ret, n_a, n_b, collisions, terminal) and, with
    record, the step arrays of the file format above."""
    gen = torch.Generator().manual_seed(int(seed))
    res = {k: [] for k in ("length", "ret", "n_a", "n_b", "collisions", "terminal",
                           "final_pos", "final_rem")}
    steps = {k: [] for k in ("pos", "rem", "action", "reward")}
    offsets = [0]
    for c0 in range(0, len(envs), chunk):
        part = envs[c0:c0 + chunk]
        n = len(part)
        env = BatchEnv(n, k_max=K_MAX)
        env.set_envs(part)
        alive = torch.ones(n, dtype=torch.bool)
        length = torch.zeros(n, dtype=torch.long)
        ret = torch.zeros(n, dtype=torch.float64)
        na = torch.zeros(n, dtype=torch.long)
        nb = torch.zeros(n, dtype=torch.long)
        coll = torch.zeros(n, dtype=torch.long)
        term = torch.zeros(n, dtype=torch.bool)
        fpos = torch.zeros(n, dtype=torch.long)
        frem = torch.zeros(n, dtype=torch.long)
        traj = []
        while bool(alive.any()):
            obs = env.obs()
            probs = policy.probs(obs)
            if greedy:
                a = probs.argmax(dim=1)
            else:
                a = torch.multinomial(probs, 1, generator=gen).squeeze(1)
            pos, rem = env.pos.clone(), env.rem.clone()
            out = env.step(a)
            if record:
                traj.append((alive.clone(), pos, rem, a, out["reward"]))
            al = alive
            length += al.long()
            ret += torch.where(al, out["reward64"], torch.zeros_like(ret))
            na += (al & (out["collected"] == 0)).long()
            nb += (al & (out["collected"] == 1)).long()
            coll += (al & out["collision"]).long()
            ended = al & out["done"]
            term |= ended & out["terminal"]
            fpos = torch.where(ended, env.pos if not bool(ended.any()) else
                               _final(out, "pos", env), fpos)
            frem = torch.where(ended, _final(out, "rem", env), frem)
            alive = al & ~out["done"]
        for k, v in (("length", length), ("ret", ret), ("n_a", na), ("n_b", nb),
                     ("collisions", coll), ("terminal", term), ("final_pos", fpos),
                     ("final_rem", frem)):
            res[k].append(v.numpy())
        if record:
            # per episode, in order: the steps where it was alive
            al = torch.stack([t[0] for t in traj], 1)  # [n, T]
            P = torch.stack([t[1] for t in traj], 1)
            R = torch.stack([t[2] for t in traj], 1)
            A = torch.stack([t[3] for t in traj], 1)
            W = torch.stack([t[4] for t in traj], 1)
            for i in range(n):
                m = al[i]
                steps["pos"].append(P[i][m].numpy())
                steps["rem"].append(R[i][m].numpy())
                steps["action"].append(A[i][m].numpy())
                steps["reward"].append(W[i][m].numpy())
                offsets.append(offsets[-1] + int(m.sum()))
    out = {k: np.concatenate(v) for k, v in res.items()}
    if record:
        out.update({k: np.concatenate(v) for k, v in steps.items()})
        out["offset"] = np.asarray(offsets, dtype=np.int64)
    return out


def _final(out, what, env):
    """The state after the step, before the auto-reset (obs_next holds it as maps)."""
    o = out["obs_next"]
    n = o.shape[0]
    if what == "pos":
        return o[:, 0].reshape(n, -1).argmax(dim=1)
    # remaining mask: bit e set when target e's cell is 1 in its type's map
    cells = env.tgt_cell.clamp(min=0)
    ch = 1 + env.tgt_type
    flat = o.reshape(n, 5, -1)
    on = flat[torch.arange(n)[:, None], ch, cells] > 0
    on = on & (env.tgt_cell >= 0)
    return (on.long() * env.bits[None, :]).sum(dim=1)


def generate(policy, n: int, env_seed: int, act_seed: int, path: str, policy_sha: str = ""):
    """Generate n demonstrations and write them to path (npz). Returns the summary dict."""
    envs = reference_envs(n, env_seed)
    r = run_episodes(policy, envs, act_seed, record=True)
    tt = np.full((n, K_MAX), -1, dtype=np.int8)
    tc = np.full((n, K_MAX), -1, dtype=np.int8)
    for i, (targets, _) in enumerate(envs):
        for e, (ty, cell) in enumerate(targets):
            tt[i, e], tc[i, e] = ty, cell
    arrays = dict(
        n_targets=np.array([len(t) for t, _ in envs], dtype=np.uint8), target_type=tt,
        target_cell=tc, start=np.array([s for _, s in envs], dtype=np.uint8),
        offset=r["offset"], pos=r["pos"].astype(np.uint8), rem=r["rem"].astype(np.uint8),
        action=r["action"].astype(np.uint8), reward=r["reward"].astype(np.float32),
        final_pos=r["final_pos"].astype(np.uint8), final_rem=r["final_rem"].astype(np.uint8),
        terminal=r["terminal"].astype(np.uint8), ret=r["ret"].astype(np.float64),
        n_a=r["n_a"].astype(np.int16), n_b=r["n_b"].astype(np.int16),
        collisions=r["collisions"].astype(np.int16), seed=np.int64(env_seed),
        act_seed=np.int64(act_seed), policy_sha256=np.str_(policy_sha))
    tmp = path + ".tmp.npz"
    save_npz(tmp, arrays)
    import os
    os.replace(tmp, path)
    return summarize(arrays, path)


def save_npz(path, arrays):
    """np.savez_compressed, byte for byte reproducible: the same arrays give the same file
    (numpy stamps every member with the current time; here the members carry a fixed
    date). np.load reads it as any .npz."""
    import io
    import zipfile
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, v in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asanyarray(v), allow_pickle=False)
            zi = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            zi.compress_type = zipfile.ZIP_DEFLATED
            zi.external_attr = 0o644 << 16
            zf.writestr(zi, buf.getvalue())


def file_sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def summarize(d, path=None):
    n = len(d["n_targets"])
    s = dict(
        episodes=n, transitions=int(d["offset"][-1]), env_seed=int(d["seed"]),
        act_seed=int(d["act_seed"]), policy_sha256=str(d["policy_sha256"]),
        mean_length=float(np.diff(d["offset"]).mean()),
        mean_A=float(d["n_a"].mean()), mean_B=float(d["n_b"].mean()),
        mean_collisions=float(d["collisions"].mean()), mean_return=float(d["ret"].mean()),
        reached_F=float(d["terminal"].mean()),
        mean_targets_available=dict(
            A=float(((d["target_type"] == 0) & (d["target_cell"] >= 0)).sum() / n),
            B=float(((d["target_type"] == 1) & (d["target_cell"] >= 0)).sum() / n)),
        action_freq=[float(x) for x in np.bincount(d["action"], minlength=5) /
                     max(1, len(d["action"]))])
    if path is not None:
        import os
        s["file"] = os.path.basename(str(path))
        s["file_sha256"] = file_sha256(path)
    return s


def load(path):
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def load_transitions(path_or_dict):
    """All expert transitions as tensors: obs [S,5,7,7], act [S], obs_next [S,5,7,7],
    terminal [S] (s' is F), done [S] (the episode ends at this step), ep [S]."""
    d = load(path_or_dict) if isinstance(path_or_dict, str) else path_or_dict
    n = len(d["n_targets"])
    off = d["offset"]
    lens = np.diff(off)
    ep = np.repeat(np.arange(n), lens)
    S = int(off[-1])
    env = BatchEnv(S, k_max=K_MAX)
    env.tgt_cell = torch.as_tensor(d["target_cell"][ep].astype(np.int64))
    env.tgt_type = torch.as_tensor(np.maximum(d["target_type"][ep], 0).astype(np.int64))
    pos = torch.as_tensor(d["pos"].astype(np.int64))
    rem = torch.as_tensor(d["rem"].astype(np.int64))
    obs = env.obs_of(pos, rem)
    # successor: the next step's state inside an episode, the final state at its end
    last = np.zeros(S, dtype=bool)
    last[off[1:] - 1] = True
    npos = np.roll(d["pos"], -1).astype(np.int64)
    nrem = np.roll(d["rem"], -1).astype(np.int64)
    npos[last] = d["final_pos"]
    nrem[last] = d["final_rem"]
    obs_next = env.obs_of(torch.as_tensor(npos), torch.as_tensor(nrem))
    terminal = torch.as_tensor(last & np.repeat(d["terminal"].astype(bool), lens))
    return dict(obs=obs, act=torch.as_tensor(d["action"].astype(np.int64)),
                obs_next=obs_next, terminal=terminal, done=torch.as_tensor(last),
                ep=torch.as_tensor(ep))


def write_summary(summary, path):
    with open(path, "w") as f:
        json.dump(summary, f, indent=1, sort_keys=True)
        f.write("\n")
