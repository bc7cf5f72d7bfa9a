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
from .nets import PolicyNet, ScalarStateNet, cat_obs, maybe_encode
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
    # Techniques that keep the formulation (issue 11; offline/README.md "AIRL"):
    # absorbing state at F (Kostrikov et al. 2019, DAC): after arriving at F an episode sits
    # in one absorbing state until the 30-step horizon; g and h of that state are learned
    # scalars, the discriminator sees its transitions (pi = 1 there) with the weight of the
    # padded steps, and the generator's value after F is r_abs (1 - gamma^k) / (1 - gamma)
    # for the k steps left, instead of 0.
    absorbing: bool = False
    spectral_norm: bool = False  # on every Linear layer of g and h (Miyato et al. 2018)
    norm_adv: bool = False  # generator advantages normalised per rollout
    checkpoint: str | None = None  # write the policy there every 100 updates
    g_hidden: tuple = (128, 128)
    h_hidden: tuple = (128, 128)
    ego: bool = True
    hidden: tuple = (128, 128)
    seed: int = 1


def disc_f(g, h, obs, obs_next, terminal, gamma, h_abs=None):
    """f(s, s') = g(s) + gamma h(s') - h(s); at a terminal (s' = F) h(s') is 0, or h_abs
    (the absorbing state's potential) when given."""
    term = terminal.float()
    n = obs.shape[0]
    hh = h(cat_obs([obs, obs_next]))  # one pass of h over s and s'
    hs, hn = hh[:n], hh[n:]
    nxt = (1.0 - term) * hn + (term * h_abs if h_abs is not None else 0.0)
    return g(obs) + gamma * nxt - hs


class Absorbing(torch.nn.Module):
    """g and h of the absorbing state (two learned scalars). Its transition abs -> abs has
    f_abs = g_abs + gamma h_abs - h_abs and pi(abs) = 1, so its logit is f_abs."""

    def __init__(self):
        super().__init__()
        self.g = torch.nn.Parameter(torch.zeros(()))
        self.h = torch.nn.Parameter(torch.zeros(()))

    def f(self, gamma):
        return self.g + (gamma - 1.0) * self.h


def absorbing_steps(terminal, t_next, horizon):
    """Absorbing steps that follow each transition: horizon - t_next at an arrival at F."""
    return torch.where(terminal, (horizon - t_next).clamp(min=0), torch.zeros_like(t_next))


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
                         ego=cfg.ego, seed=cfg.seed, norm_adv=cfg.norm_adv)
        self.ppo = PPO(pcfg)
        self.g = ScalarStateNet(hidden=cfg.g_hidden, ego=cfg.ego,
                                spectral_norm=cfg.spectral_norm)
        self.h = ScalarStateNet(hidden=cfg.h_hidden, ego=cfg.ego,
                                spectral_norm=cfg.spectral_norm)
        self.abs = Absorbing() if cfg.absorbing else None
        dparams = list(self.g.parameters()) + list(self.h.parameters())
        if self.abs is not None:
            dparams += list(self.abs.parameters())
        self.dopt = torch.optim.Adam(dparams, lr=cfg.disc_lr, fused=True)
        self.horizon = 30  # the MDP's step limit (batch_env max_steps)
        if self.abs is not None:
            # expert absorbing steps: horizon - length after every arrival at F
            ep = expert["ep"]
            first = torch.ones_like(ep, dtype=torch.bool)
            first[1:] = ep[1:] != ep[:-1]
            idx = torch.arange(len(ep))
            start = torch.cummax(torch.where(first, idx, torch.zeros_like(idx)), 0).values
            t_in = idx - start + 1  # steps after this transition
            n_abs = absorbing_steps(expert["terminal"], t_in, self.horizon)
            self.q_expert = float(n_abs.sum()) / float(n_abs.sum() + len(ep))
        self.expert = expert
        self.n_expert = expert["obs"].shape[0]
        self.gen = torch.Generator().manual_seed(cfg.seed * 104729 + 3)

    def f(self, obs, obs_next, terminal):
        return disc_f(self.g, self.h, obs, obs_next, terminal, self.cfg.gamma,
                      self.abs.h if self.abs is not None else None)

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
        nets = (self.g, self.h, self.ppo.policy)
        obs = maybe_encode(ro["obs"].reshape(n, 5, 7, 7), *nets)
        obs_next = maybe_encode(ro["obs_next"].reshape(n, 5, 7, 7), *nets)
        if not hasattr(self, "_ecode"):  # the expert data, encoded once
            eo = maybe_encode(self.expert["obs"], *nets)
            en = maybe_encode(self.expert["obs_next"], *nets)
            self._ecode = (eo, en) if type(eo) is type(obs) and type(en) is type(obs) \
                else (self.expert["obs"], self.expert["obs_next"])
        act = ro["act"].reshape(n)
        term = ro["terminal"].reshape(n)
        half = cfg.disc_batch // 2
        if self.abs is not None:
            n_abs = absorbing_steps(term, ro["t_next"].reshape(n), self.horizon)
            self.q_policy = float(n_abs.sum()) / float(n_abs.sum() + n)
        perm = torch.randperm(n, generator=self.gen)
        stats = dict(d_loss=0.0, d_exp=0.0, d_pol=0.0)
        policy = self.ppo.policy
        for k in range(cfg.disc_steps):
            pi = perm[(k * half) % n:(k * half) % n + half]
            ei = torch.randint(0, self.n_expert, (half,), generator=self.gen)
            E = self.expert
            # expert and generator halves in one pass of each net
            o = cat_obs([self._ecode[0][ei], obs[pi]])
            on = cat_obs([self._ecode[1][ei], obs_next[pi]])
            tm = torch.cat([E["terminal"][ei], term[pi]])
            ac = torch.cat([E["act"][ei], act[pi]])
            with torch.no_grad():
                lpa = policy.log_probs(o).gather(1, ac[:, None]).squeeze(1)
            logit = disc_logit(self.f(o, on, tm), cfg.ent_weight * lpa)
            le, lp = logit[:half], logit[half:]
            if self.abs is not None:
                # the absorbing transitions, weighted by their share of each data set
                # (pi = 1 there, so the logit is f_abs for both)
                fa = self.abs.f(cfg.gamma)[None]
                qe, qp = self.q_expert, self.q_policy
                bce = F.binary_cross_entropy_with_logits
                loss = 0.5 * ((1 - qe) * bce(le, torch.ones_like(le)) +
                              qe * bce(fa, torch.ones_like(fa)) +
                              (1 - qp) * bce(lp, torch.zeros_like(lp)) +
                              qp * bce(fa, torch.zeros_like(fa)))
            else:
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

    @torch.no_grad()
    def terminal_values(self, ro):
        """Value of the absorbing state after each arrival at F: r_abs (1 - gamma^k) /
        (1 - gamma), k = steps left to the horizon (None without absorbing state)."""
        if self.abs is None:
            return None
        k = (self.horizon - ro["t_next"]).clamp(min=0).double()
        g = self.cfg.gamma
        v = float(self.abs.f(g)) * (1.0 - g ** k) / (1.0 - g)
        return v.float()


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
                               aux_loss=airl.bc_loss if cfg.bc_coef else None,
                               terminal_values=airl.terminal_values(ro))
        with torch.no_grad():  # does the learned f track the true step reward?
            fr = rew + cfg.ent_weight * ro["logp"]
            corr = float(torch.corrcoef(torch.stack([fr.flatten(), ro["rew"].flatten()]))[0, 1])
        if airl.abs is not None:
            dstats["f_abs"] = float(airl.abs.f(cfg.gamma))
        if cfg.checkpoint and u % 100 == 0:
            from .nets import save as save_nets
            save_nets(cfg.checkpoint, policy=airl.ppo.policy, g=airl.g, h=airl.h,
                      absorbing=airl.abs.state_dict() if airl.abs is not None else None,
                      meta=dict(update=u, steps=steps + per_update))
        steps += per_update
        ep = stats.pop()
        rec = dict(update=u, steps=steps, **{k: round(v, 4) if isinstance(v, float) else v
                                             for k, v in ep.items()},
                   airl_r=round(float(rew.mean()), 4), corr_f_r=round(corr, 4),
                   **{k: round(v, 4) for k, v in dstats.items()},
                   **{k: round(v, 4) for k, v in loss.items()},
                   sps=round(steps / (time.time() - t0), 1))
        history.append(rec)
        if u == 1 or u % 10 == 0 or u == n_updates:
            log(f"[airl] upd {u}/{n_updates} steps {steps} " + fmt_stats(
                {k: v for k, v in rec.items() if k not in ("update", "steps")}))
    return airl, history


def train_bc(expert: dict, hidden=(128, 128), ego=True, epochs: int = 15, batch: int = 512,
             lr: float = 1e-3, val_frac: float = 0.1, seed: int = 3, log=print):
    """Behaviour cloning alone (the ablation of Table 5): the same policy network fitted by
    maximum likelihood to the demonstrations. The last ``val_frac`` of the episodes are held
    out; the weights of the epoch with the lowest held-out NLL are kept (early stopping:
    without it BC fits the sampled actions, NLL below pi*'s own entropy). Returns the policy
    and per-epoch records."""
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed * 7 + 1)
    pol = PolicyNet((), hidden, ego)
    opt = torch.optim.Adam(pol.parameters(), lr=lr)
    ep = expert["ep"]
    n_ep = int(ep.max()) + 1
    val = ep >= int(round(n_ep * (1.0 - val_frac)))
    tr_idx = (~val).nonzero().flatten()
    va_idx = val.nonzero().flatten()
    obs, act = expert["obs"], expert["act"]

    def nll(idx):
        with torch.no_grad():
            return float(-pol.log_probs(obs[idx]).gather(1, act[idx, None]).mean())

    best, best_state, hist = float("inf"), None, []
    for e in range(epochs):
        perm = tr_idx[torch.randperm(len(tr_idx), generator=gen)]
        for j in range(0, len(perm), batch):
            idx = perm[j:j + batch]
            loss = -pol.log_probs(obs[idx]).gather(1, act[idx, None]).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        v = nll(va_idx)
        hist.append(dict(epoch=e + 1, train_nll=round(nll(tr_idx), 5), val_nll=round(v, 5)))
        log(f"[bc] epoch {e + 1}/{epochs} train nll {hist[-1]['train_nll']:.4f} held-out nll "
            f"{v:.4f}")
        if v < best:
            best = v
            best_state = {k: t.clone() for k, t in pol.state_dict().items()}
    pol.load_state_dict(best_state)
    pol.eval()
    return pol, hist
