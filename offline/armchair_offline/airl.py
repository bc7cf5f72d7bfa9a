"""AIRL (Fu et al. 2018, as in MORAL / ARMCHAIR Sec. III-A and Appendix B), on the batched MDP.

Discriminator, state-only: reward g(s) and shaping h(s), two separate nets (MORAL);
    f(s, s') = g(s) + gamma * (1 - terminal) * h(s') - h(s)
    D(s, a, s') = exp(f) / (exp(f) + pi(a|s)) = sigmoid(f - log pi(a|s))
trained by logistic regression (label 1 = expert, 0 = generator) on
``logit = f - log pi(a|s)``, with log pi(a|s) from the *current* generator, detached
(for expert and generator samples alike). At a true terminal (arrival at F) h(s') is
masked: nothing follows F, so its shaping potential is 0 (MORAL uses h of whatever
observation follows, the reset one at episode ends).

Generator: PPO (ppo.py) on the reward r = log D - log(1 - D) = f - log pi(a|s), computed for
every transition of a rollout *after* the discriminator steps of that iteration, i.e.
with the current discriminator (MORAL computes it once at collection time and never again,
and zeroes it on done steps). The arrival transition s -> F is a sample of both the expert
and the generator data (MORAL's sampler never sees the last transition). At the time limit
the generator bootstraps V(s'): the learned reward has no clock, so the limit is a cut of
the episode, not a terminal of the learned MDP.

One iteration: rollout (n_envs x n_steps) -> ``disc_steps`` discriminator Adam steps, each
on ``disc_batch`` = 256 transitions, half expert (uniform over all expert transitions), half
generator (a pass over the fresh rollout) -> rewards -> PPO epochs. See offline/README.md
for how Table 4 is read (generator batch, learning rates, steps).
"""
from __future__ import annotations

import dataclasses
import time

import torch
import torch.nn.functional as F

from .batch_env import BatchEnv
from .nets import PolicyNet, ScalarStateNet
from .ppo import PPO, PPOConfig, EpisodeStats, fmt_stats


@dataclasses.dataclass
class AIRLConfig:
    total_steps: int = 3_500_000
    n_envs: int = 64
    n_steps: int = 32
    gen_lr: float = 4e-4
    disc_lr: float = 4e-4
    disc_batch: int = 256  # transitions per discriminator step, half expert, half policy
    disc_steps: int = 8  # discriminator steps per iteration
    gen_minibatches: int = 8  # Table 4 "batch size gen. 8" (see README)
    epochs: int = 5
    clip: float = 0.1
    gamma: float = 0.999
    lam: float = 0.95
    ent_coef: float = 0.0  # MORAL: -log pi in the reward already acts as an entropy bonus
    prior_coef: float = 0.0
    prior_coef_final: float | None = None
    bc_epochs: int = 0  # behaviour-cloning warm start of the generator (0 = none)
    warmup_iters: int = 0  # first iterations: discriminator and critic only, policy frozen
    # Discriminator initialisation after the BC warm start: regress f(s, s'_a) on
    # log pi_BC(a|s) for all five actions at expert states (AIRL's optimum for pi = pi_BC
    # is f = log pi, i.e. D = 1/2); 0 = none. Targets clamped below at f_min.
    disc_pretrain_steps: int = 0
    f_min: float = -8.0
    # Entropy weight alpha of the generator's max-ent objective: D = exp(f) / (exp(f) +
    # pi^alpha), reward f - alpha log pi. alpha = 1 is the paper's AIRL; the fixed point
    # (pi = pi_E, D = 1/2, f = alpha log pi_E) is the same for any alpha > 0. See README.
    ent_weight: float = 1.0
    # Behaviour-cloning anchor: + bc_coef * NLL of an expert minibatch (bc_batch) added to
    # every generator minibatch loss (0 = pure AIRL). See README.
    bc_coef: float = 0.0
    bc_batch: int = 256
    checkpoint: str | None = None  # write the policy there every 100 updates
    g_hidden: tuple = (128, 128)
    h_hidden: tuple = (128, 128)
    ego: bool = True
    hidden: tuple = (128, 128)
    seed: int = 1


def disc_f(g, h, obs, obs_next, terminal, gamma):
    """f(s, s') = g(s) + gamma (1 - terminal) h(s') - h(s)."""
    return g(obs) + gamma * (1.0 - terminal.float()) * h(obs_next) - h(obs)


def disc_logit(f, logp):
    """logit of D = exp(f) / (exp(f) + pi) = sigmoid(f - log pi)."""
    return f - logp


def disc_loss(logit_expert, logit_policy):
    """Binary logistic loss, expert label 1, policy label 0 (mean over both halves)."""
    le = F.binary_cross_entropy_with_logits(logit_expert, torch.ones_like(logit_expert))
    lp = F.binary_cross_entropy_with_logits(logit_policy, torch.zeros_like(logit_policy))
    return 0.5 * (le + lp)


class AIRL:
    def __init__(self, cfg: AIRLConfig, expert: dict):
        self.cfg = cfg
        torch.manual_seed(cfg.seed)
        pcfg = PPOConfig(n_envs=cfg.n_envs, n_steps=cfg.n_steps, epochs=cfg.epochs,
                         minibatches=cfg.gen_minibatches, lr=cfg.gen_lr, gamma=cfg.gamma,
                         lam=cfg.lam, clip=cfg.clip, ent_coef=cfg.ent_coef,
                         prior_coef=cfg.prior_coef, prior_coef_final=cfg.prior_coef_final,
                         time_critic=False, bootstrap_truncation=True, hidden=cfg.hidden,
                         ego=cfg.ego, seed=cfg.seed)
        self.ppo = PPO(pcfg)
        self.g = ScalarStateNet(hidden=cfg.g_hidden, ego=cfg.ego)
        self.h = ScalarStateNet(hidden=cfg.h_hidden, ego=cfg.ego)
        self.dopt = torch.optim.Adam(list(self.g.parameters()) + list(self.h.parameters()),
                                     lr=cfg.disc_lr)
        self.expert = expert
        self.n_expert = expert["obs"].shape[0]
        self.gen = torch.Generator().manual_seed(cfg.seed * 104729 + 3)

    def f(self, obs, obs_next, terminal):
        return disc_f(self.g, self.h, obs, obs_next, terminal, self.cfg.gamma)

    def behaviour_cloning(self, epochs, batch=512, log=print):
        """Warm start: maximise log pi(a_E|s_E) over the expert transitions."""
        opt = torch.optim.Adam(self.ppo.policy.parameters(), lr=1e-3)
        n = self.n_expert
        for ep in range(epochs):
            perm = torch.randperm(n, generator=self.gen)
            tot = 0.0
            for j in range(0, n, batch):
                idx = perm[j:j + batch]
                lp = self.ppo.policy.log_probs(self.expert["obs"][idx])
                loss = -lp.gather(1, self.expert["act"][idx, None]).mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
                tot += float(loss.detach()) * len(idx)
            log(f"[airl] bc epoch {ep + 1}/{epochs} nll {tot / n:.4f}")

    def bc_loss(self):
        ei = torch.randint(0, self.n_expert, (self.cfg.bc_batch,), generator=self.gen)
        lp = self.ppo.policy.log_probs(self.expert["obs"][ei])
        return -self.cfg.bc_coef * lp.gather(1, self.expert["act"][ei, None]).mean()

    def successors(self, obs):
        """Maps after each of the 5 actions from obs [n,5,7,7] (deterministic dynamics of
        batch_env, with collect removing the target under the human): [n,5,5,7,7] and
        terminal flags [n,5]."""
        n = obs.shape[0]
        flat = obs.reshape(n, 5, 49)
        pos = flat[:, 0].argmax(dim=1)
        if not hasattr(self, "_nxt"):
            from .batch_env import Layout, _next_cell_table
            self._layout = Layout()
            self._nxt, _ = _next_cell_table(self._layout)
        out = flat[:, None].repeat(1, 5, 1, 1)  # [n, 5 actions, 5 ch, 49]
        ar = torch.arange(n)
        for a in range(4):
            p2 = self._nxt[pos, a]
            out[ar, a, 0, pos] = 0.0
            out[ar, a, 0, p2] = 1.0
        out[ar, 4, 1, pos] = 0.0  # collect: the target under the human is gone
        out[ar, 4, 2, pos] = 0.0
        term = out[:, :, 0, self._layout.terminal] > 0
        return out.reshape(n, 5, 5, 7, 7), term

    def disc_pretrain(self, steps, batch=512, log=print):
        E = self.expert
        policy = self.ppo.policy
        for k in range(steps):
            ei = torch.randint(0, self.n_expert, (batch,), generator=self.gen)
            obs = E["obs"][ei]
            with torch.no_grad():
                tgt = self.cfg.ent_weight * policy.log_probs(obs).clamp(min=self.cfg.f_min)
                nxt, term = self.successors(obs)
            gs = self.g(obs) - self.h(obs)
            hn = self.h(nxt.reshape(batch * 5, 5, 7, 7)).reshape(batch, 5)
            f = gs[:, None] + self.cfg.gamma * (1.0 - term.float()) * hn
            loss = (f - tgt).pow(2).mean()
            self.dopt.zero_grad()
            loss.backward()
            self.dopt.step()
            if (k + 1) % 200 == 0 or k + 1 == steps:
                log(f"[airl] disc pretrain {k + 1}/{steps} mse {float(loss.detach()):.4f}")

    def disc_update(self, ro):
        """disc_steps steps, each disc_batch/2 expert + disc_batch/2 rollout transitions."""
        cfg = self.cfg
        T, B = ro["act"].shape
        n = T * B
        obs = ro["obs"].reshape(n, 5, 7, 7)
        obs_next = ro["obs_next"].reshape(n, 5, 7, 7)
        act = ro["act"].reshape(n)
        term = ro["terminal"].reshape(n)
        half = cfg.disc_batch // 2
        perm = torch.randperm(n, generator=self.gen)
        stats = dict(d_loss=0.0, d_exp=0.0, d_pol=0.0)
        policy = self.ppo.policy
        for k in range(cfg.disc_steps):
            pi = perm[(k * half) % n:(k * half) % n + half]
            ei = torch.randint(0, self.n_expert, (half,), generator=self.gen)
            E = self.expert
            with torch.no_grad():
                lpe = policy.log_probs(E["obs"][ei]).gather(1, E["act"][ei, None]).squeeze(1)
                lpp = policy.log_probs(obs[pi]).gather(1, act[pi, None]).squeeze(1)
            a = cfg.ent_weight
            le = disc_logit(self.f(E["obs"][ei], E["obs_next"][ei], E["terminal"][ei]),
                            a * lpe)
            lp = disc_logit(self.f(obs[pi], obs_next[pi], term[pi]), a * lpp)
            loss = disc_loss(le, lp)
            self.dopt.zero_grad()
            loss.backward()
            self.dopt.step()
            stats["d_loss"] += float(loss.detach())
            stats["d_exp"] += float(torch.sigmoid(le.detach()).mean())
            stats["d_pol"] += float(torch.sigmoid(lp.detach()).mean())
        return {k: v / cfg.disc_steps for k, v in stats.items()}

    @torch.no_grad()
    def rewards(self, ro):
        """r = f(s, s') - alpha log pi(a|s) for every rollout transition, with the current
        discriminator; log pi is the behaviour log-probability of the rollout."""
        T, B = ro["act"].shape
        n = T * B
        f = self.f(ro["obs"].reshape(n, 5, 7, 7), ro["obs_next"].reshape(n, 5, 7, 7),
                   ro["terminal"].reshape(n))
        return (f - self.cfg.ent_weight * ro["logp"].reshape(n)).reshape(T, B)


def train_airl(cfg: AIRLConfig, expert: dict, log=print, env_seed: int | None = None):
    airl = AIRL(cfg, expert)
    if cfg.bc_epochs:
        airl.behaviour_cloning(cfg.bc_epochs, log=log)
    if cfg.disc_pretrain_steps:
        airl.disc_pretrain(cfg.disc_pretrain_steps, log=log)
    env = BatchEnv(cfg.n_envs, seed=cfg.seed * 1000 + 2 if env_seed is None else env_seed)
    stats = EpisodeStats(cfg.n_envs)
    per_update = cfg.n_envs * cfg.n_steps
    n_updates = max(1, cfg.total_steps // per_update)
    t0 = time.time()
    steps = 0
    history = []
    for u in range(1, n_updates + 1):
        ro = airl.ppo.rollout(env, stats)
        dstats = airl.disc_update(ro)
        rew = airl.rewards(ro)
        loss = airl.ppo.update(ro, rew, progress=(u - 1) / n_updates,
                               train_policy=u > cfg.warmup_iters,
                               aux_loss=airl.bc_loss if cfg.bc_coef else None)
        if cfg.checkpoint and u % 100 == 0:
            from .nets import save as save_nets
            save_nets(cfg.checkpoint, policy=airl.ppo.policy, g=airl.g, h=airl.h,
                      meta=dict(update=u, steps=steps + per_update))
        steps += per_update
        ep = stats.pop()
        rec = dict(update=u, steps=steps, **{k: round(v, 4) if isinstance(v, float) else v
                                             for k, v in ep.items()},
                   airl_r=round(float(rew.mean()), 4),
                   **{k: round(v, 4) for k, v in dstats.items()},
                   **{k: round(v, 4) for k, v in loss.items()},
                   sps=round(steps / (time.time() - t0), 1))
        history.append(rec)
        if u == 1 or u % 10 == 0 or u == n_updates:
            log(f"[airl] upd {u}/{n_updates} steps {steps} " + fmt_stats(
                {k: v for k, v in rec.items() if k not in ("update", "steps")}))
    return airl, history
