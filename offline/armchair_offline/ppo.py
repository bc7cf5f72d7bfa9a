"""PPO on the batched human MDP: the synthetic human pi* and the AIRL generator.

Rollouts are fixed-length segments of ``n_steps`` steps of ``n_envs`` environments (one
tensor step for all of them). Advantages are GAE(gamma, lambda); ``gae`` with lam = 1 is
the discounted reward-to-go with a bootstrap at the segment end (tests/offline/test_ppo.py
checks both against hand computations).

Episode ends (batch_env.py): arrival at F is a true terminal (no bootstrap). The time
limit ends the episode with R_F, and the state (five maps) does not contain t (MORAL
pitfall 4). For pi* we keep the paper's MDP (R_F in the reward, time limit = end of the
episode, no bootstrap) and give the *critic only* the fraction of steps left
(``time_critic``): the pair (maps, t) is Markov, so V and the GAE targets are consistent
with R_F, while the actor, hence the exported table, stays a function of the five maps.
``bootstrap_truncation=True`` instead bootstraps V(s') at the time limit (the choice for
rewards that are not tied to the clock: the AIRL generator, see airl.py).

Loss per minibatch: -min(rho A, clip(rho, 1-eps, 1+eps) A) + vf_coef (V - R)^2
- ent_coef H[pi], advantages normalised over the whole rollout, Adam, gradient norm clip.
"""
from __future__ import annotations

import dataclasses
import time

import torch
from torch import nn

from .batch_env import BatchEnv
from .nets import PolicyNet, ValueNet, maybe_encode


@dataclasses.dataclass
class PPOConfig:
    total_steps: int = 1_600_000
    n_envs: int = 64
    n_steps: int = 32
    epochs: int = 5
    minibatches: int = 8
    lr: float = 3e-4
    lr_final: float | None = None  # linear schedule from lr over the run (None: constant)
    gamma: float = 0.999
    lam: float = 0.95
    clip: float = 0.1
    ent_coef: float = 0.01
    ent_coef_final: float | None = None  # linear schedule from ent_coef (None: constant)
    # Uniform-prior regulariser: + prior_coef * mean_a(-log pi(a|s)) = KL(U || pi) + const.
    # Unlike the entropy bonus its gradient does not vanish for an action whose probability
    # went to ~0 (see README "pi*: exploration of the collect action").
    prior_coef: float = 0.0
    prior_coef_final: float | None = None
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    norm_adv: bool = False  # MORAL does not normalise advantages (see README)
    time_critic: bool = True
    bootstrap_truncation: bool = False
    conv: tuple = ()
    hidden: tuple = (256, 256)
    ego: bool = True
    seed: int = 0


def gae(rewards, values, next_values, terminal, ends, gamma, lam):
    """Generalised advantage estimation over a [T, B] rollout.

    rewards[t], values[t] = V(s_t), next_values[t] = V(s_{t+1}) (the successor of step t
    *before* any reset), terminal[t] = the successor is terminal (its value is 0, no
    bootstrap), ends[t] = the episode ends at step t (terminal or time limit: the recursion
    does not run through it). Returns advantages [T, B]; value targets are adv + values.
    delta_t = r_t + gamma (1 - terminal_t) V(s_{t+1}) - V(s_t);
    A_t = delta_t + gamma lam (1 - ends_t) A_{t+1}, A_T = 0 (the last step bootstraps via
    next_values, so a segment cut in the middle of an episode is handled).
    """
    T = rewards.shape[0]
    nonterm = 1.0 - terminal.to(rewards.dtype)
    cont = 1.0 - ends.to(rewards.dtype)
    delta = rewards + gamma * nonterm * next_values - values
    adv = torch.zeros_like(rewards)
    last = torch.zeros_like(rewards[0])
    for t in range(T - 1, -1, -1):
        last = delta[t] + gamma * lam * cont[t] * last
        adv[t] = last
    return adv


def discounted_returns(rewards, ends, gamma, bootstrap=None):
    """Reward-to-go sum_k gamma^k r_{t+k} within each episode of a [T, B] rollout; at the
    segment end add gamma * bootstrap (V of the last successor) when given."""
    T = rewards.shape[0]
    ret = torch.zeros_like(rewards)
    last = torch.zeros_like(rewards[0]) if bootstrap is None else bootstrap.clone()
    for t in range(T - 1, -1, -1):
        last = rewards[t] + gamma * (1.0 - ends[t].to(rewards.dtype)) * last
        ret[t] = last
    return ret


class EpisodeStats:
    """Running statistics of finished episodes (ground-truth return, length, targets)."""

    def __init__(self, n_envs):
        self.ret = torch.zeros(n_envs, dtype=torch.float64)
        self.len = torch.zeros(n_envs, dtype=torch.long)
        self.a = torch.zeros(n_envs, dtype=torch.long)
        self.b = torch.zeros(n_envs, dtype=torch.long)
        self.coll = torch.zeros(n_envs, dtype=torch.long)
        self.done = []

    def add(self, out):
        self.ret += out["reward64"]
        self.len += 1
        self.a += (out["collected"] == 0).long()
        self.b += (out["collected"] == 1).long()
        self.coll += out["collision"].long()
        d = out["done"]
        if bool(d.any()):
            for i in d.nonzero().flatten().tolist():
                self.done.append((float(self.ret[i]), int(self.len[i]), int(self.a[i]),
                                  int(self.b[i]), int(self.coll[i]),
                                  bool(out["truncated"][i])))
            self.ret[d] = 0
            self.len[d] = 0
            self.a[d] = 0
            self.b[d] = 0
            self.coll[d] = 0

    def pop(self):
        d, self.done = self.done, []
        if not d:
            return {}
        n = len(d)
        return dict(episodes=n, ret=sum(x[0] for x in d) / n, len=sum(x[1] for x in d) / n,
                    A=sum(x[2] for x in d) / n, B=sum(x[3] for x in d) / n,
                    coll=sum(x[4] for x in d) / n, trunc=sum(x[5] for x in d) / n)


class PPO:
    def __init__(self, cfg: PPOConfig, policy: PolicyNet | None = None):
        self.cfg = cfg
        torch.manual_seed(cfg.seed)
        self.policy = policy or PolicyNet(cfg.conv, cfg.hidden, cfg.ego)
        self.value = ValueNet(cfg.conv, cfg.hidden, time_input=cfg.time_critic, ego=cfg.ego)
        self.opt = torch.optim.Adam(list(self.policy.parameters()) +
                                    list(self.value.parameters()), lr=cfg.lr, eps=1e-5, fused=True)
        self.gen = torch.Generator().manual_seed(cfg.seed * 7919 + 17)

    def v(self, obs, steps_left):
        return self.value(obs, steps_left if self.cfg.time_critic else None)

    @torch.no_grad()
    def act(self, obs):
        logits = self.policy(obs)
        logp_all = torch.log_softmax(logits, dim=-1)
        a = torch.multinomial(logp_all.exp(), 1, generator=self.gen).squeeze(1)
        return a, logp_all.gather(1, a[:, None]).squeeze(1)

    @torch.no_grad()
    def rollout(self, env: BatchEnv, stats: EpisodeStats | None = None):
        """n_steps steps of every environment. Returns a dict of [T, B, ...] tensors."""
        T = self.cfg.n_steps
        keys = ("obs", "sl", "act", "logp", "rew", "terminal", "truncated", "done",
                "obs_next", "sl_next", "t_next")
        buf = {k: [] for k in keys}
        for _ in range(T):
            obs = env.obs()
            sl = env.steps_left()
            a, logp = self.act(obs)
            out = env.step(a)
            if stats is not None:
                stats.add(out)
            buf["obs"].append(obs)
            buf["sl"].append(sl)
            buf["act"].append(a)
            buf["logp"].append(logp)
            buf["rew"].append(out["reward"])
            buf["terminal"].append(out["terminal"])
            buf["truncated"].append(out["truncated"])
            buf["done"].append(out["done"])
            buf["obs_next"].append(out["obs_next"])
            buf["sl_next"].append((env.max_steps - out["t_next"]).float() / env.max_steps)
            buf["t_next"].append(out["t_next"])
        return {k: torch.stack(v) for k, v in buf.items()}

    @torch.no_grad()
    def advantages(self, ro, rewards, terminal_values=None):
        """GAE advantages and value targets. terminal_values [T, B], when given, is the
        value of the successor at an arrival at F (an absorbing state's value, AIRL with
        absorbing state) instead of 0."""
        T, B = rewards.shape
        flat = lambda x: x.reshape(T * B, *x.shape[2:])  # noqa: E731
        values = self.v(flat(ro["obs"]), flat(ro["sl"])).reshape(T, B)
        next_values = self.v(flat(ro["obs_next"]), flat(ro["sl_next"])).reshape(T, B)
        if self.cfg.bootstrap_truncation:
            no_boot = ro["terminal"]
        else:
            no_boot = ro["done"]
        if terminal_values is not None:
            next_values = torch.where(ro["terminal"], terminal_values, next_values)
            no_boot = no_boot & ~ro["terminal"]
        adv = gae(rewards, values, next_values, no_boot, ro["done"], self.cfg.gamma,
                  self.cfg.lam)
        return adv, adv + values

    def update(self, ro, rewards, progress: float = 0.0, train_policy: bool = True,
               aux_loss=None, terminal_values=None):
        """PPO epochs on one rollout with the given rewards [T, B]; progress in [0, 1]
        drives the entropy schedule; train_policy=False fits the critic only; aux_loss() is
        added to every minibatch loss of the policy (AIRL's behaviour-cloning anchor).
        Returns loss stats."""
        cfg = self.cfg
        ent_coef = _sched(cfg.ent_coef, cfg.ent_coef_final, progress)
        prior_coef = _sched(cfg.prior_coef, cfg.prior_coef_final, progress)
        if cfg.lr_final is not None:
            for grp in self.opt.param_groups:
                grp["lr"] = _sched(cfg.lr, cfg.lr_final, progress)
        adv, ret = self.advantages(ro, rewards, terminal_values)
        T, B = rewards.shape
        n = T * B
        obs = maybe_encode(ro["obs"].reshape(n, *ro["obs"].shape[2:]), self.policy, self.value)
        sl = ro["sl"].reshape(n)
        act = ro["act"].reshape(n)
        logp_old = ro["logp"].reshape(n)
        adv = adv.reshape(n)
        ret = ret.reshape(n)
        if cfg.norm_adv:
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        mb = n // cfg.minibatches
        stats = dict(pi_loss=0.0, v_loss=0.0, entropy=0.0, clipfrac=0.0)
        k = 0
        params = list(self.policy.parameters()) + list(self.value.parameters())
        for _ in range(cfg.epochs):
            perm = torch.randperm(n, generator=self.gen)
            for j in range(cfg.minibatches):
                idx = perm[j * mb:(j + 1) * mb]
                logp_all = self.policy.log_probs(obs[idx])
                logp = logp_all.gather(1, act[idx, None]).squeeze(1)
                ratio = torch.exp(logp - logp_old[idx])
                a = adv[idx]
                pi_loss = -torch.min(ratio * a,
                                     torch.clamp(ratio, 1 - cfg.clip, 1 + cfg.clip) * a).mean()
                ent = -(logp_all.exp() * logp_all).sum(1).mean()
                v = self.v(obs[idx], sl[idx])
                v_loss = (v - ret[idx]).pow(2).mean()
                loss = pi_loss + cfg.vf_coef * v_loss - ent_coef * ent
                if prior_coef:
                    loss = loss - prior_coef * logp_all.mean()
                if aux_loss is not None and train_policy:
                    aux = aux_loss()
                    loss = loss + aux
                    stats["aux"] = stats.get("aux", 0.0) + float(aux.detach())
                if not train_policy:
                    loss = cfg.vf_coef * v_loss
                self.opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                self.opt.step()
                stats["pi_loss"] += float(pi_loss.detach())
                stats["v_loss"] += float(v_loss.detach())
                stats["entropy"] += float(ent.detach())
                stats["clipfrac"] += float(((ratio.detach() - 1).abs() > cfg.clip).float().mean())
                k += 1
        return {key: val / k for key, val in stats.items()}


def _sched(a, b, progress):
    return a if b is None else a + (b - a) * min(1.0, max(0.0, progress))


def fmt_stats(d):
    return " ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in d.items())


def train_pi_star(cfg: PPOConfig, log=print, env_seed: int | None = None):
    """Train pi* with PPO on the ground-truth rewards, on random environments."""
    torch.manual_seed(cfg.seed)
    env = BatchEnv(cfg.n_envs, seed=cfg.seed * 1000 + 1 if env_seed is None else env_seed)
    ppo = PPO(cfg)
    stats = EpisodeStats(cfg.n_envs)
    per_update = cfg.n_envs * cfg.n_steps
    n_updates = max(1, cfg.total_steps // per_update)
    t0 = time.time()
    steps = 0
    history = []
    for u in range(1, n_updates + 1):
        ro = ppo.rollout(env, stats)
        loss = ppo.update(ro, ro["rew"], progress=(u - 1) / n_updates)
        steps += per_update
        ep = stats.pop()
        rec = dict(update=u, steps=steps, **{k: round(v, 4) if isinstance(v, float) else v
                                             for k, v in ep.items()},
                   **{k: round(v, 4) for k, v in loss.items()},
                   sps=round(steps / (time.time() - t0), 1))
        history.append(rec)
        if u == 1 or u % 10 == 0 or u == n_updates:
            log(f"[ppo] upd {u}/{n_updates} steps {steps} " + fmt_stats(
                {k: v for k, v in rec.items() if k not in ("update", "steps")}))
    return ppo, history
