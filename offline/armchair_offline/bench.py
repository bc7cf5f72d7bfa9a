"""Benchmark of the offline pipeline (not a test): ``make bench-offline``.

Prints the environment steps per second of the batched MDP (random actions, several batch
sizes, auto-reset included), the policy-in-the-loop rollout rate of the PPO setup
(64 envs, the default network), one PPO update's rate, and the wall time of each stage
of the last ``make train`` (data/train_timings.json, with the load average at its end:
the machine may be shared).

    python -m armchair_offline.bench [--seconds 2] [--threads 1] [--timings FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import torch

from .batch_env import BatchEnv
from .ppo import PPO, PPOConfig
from .train import PPO_FULL, ROOT


def env_rate(n, seconds):
    env = BatchEnv(n, seed=1)
    g = torch.Generator().manual_seed(0)
    steps = 0
    t0 = time.time()
    while time.time() - t0 < seconds:
        env.obs()
        env.step(torch.randint(0, 5, (n,), generator=g))
        steps += n
    return steps / (time.time() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--timings", default=os.path.join(ROOT, "data", "train_timings.json"))
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    print(f"bench-offline: torch {torch.__version__}, {a.threads} threads, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()}")
    from .host import host_record
    h = host_record(a.threads)
    print(f"host: {h['cpu_model']} ({h['machine']}, flags {h['cpu_flags_sha256']}, torch CPU "
          f"capability {h['torch_cpu_capability']})")
    for n in (64, 1024):
        print(f"batched env, B = {n:5d}: {env_rate(n, a.seconds):12,.0f} env steps/s "
              f"(random actions, obs + step + auto-reset)")
    kw = dict(PPO_FULL)
    kw.update(total_steps=0)
    cfg = PPOConfig(**kw)
    env = BatchEnv(cfg.n_envs, seed=2)
    ppo = PPO(cfg)
    t0, c0 = time.time(), time.process_time()
    n_ro = 0
    while time.time() - t0 < a.seconds:
        ro = ppo.rollout(env)
        n_ro += 1
    t_ro = (time.time() - t0) / n_ro
    c_ro = (time.process_time() - c0) / n_ro
    t0, c0 = time.time(), time.process_time()
    ppo.update(ro, ro["rew"])
    t_up = time.time() - t0
    c_up = time.process_time() - c0
    per = cfg.n_envs * cfg.n_steps
    print(f"PPO rollout (policy in the loop, {cfg.n_envs} envs): {per / t_ro:,.0f} steps/s; "
          f"one update ({cfg.epochs} epochs x {cfg.minibatches} minibatches of "
          f"{per // cfg.minibatches}): {t_up * 1000:.0f} ms; together {per / (t_ro + t_up):,.0f}"
          f" steps/s")
    # AIRL: one iteration (rollout, discriminator steps, rewards, generator update)
    from . import airl as airl_mod
    from .train import AIRL_FULL, BC_FULL, DEMOS_FULL
    akw = dict(AIRL_FULL)
    acfg = airl_mod.AIRLConfig(seed=1, **akw)
    env2 = BatchEnv(acfg.n_envs, seed=3)
    fake = ppo.rollout(BatchEnv(acfg.n_envs, seed=4))
    T, B = fake["act"].shape
    ep = torch.arange(T * B) // 10
    expert = dict(obs=fake["obs"].reshape(T * B, 5, 7, 7), act=fake["act"].reshape(T * B),
                  obs_next=fake["obs_next"].reshape(T * B, 5, 7, 7),
                  terminal=fake["terminal"].reshape(T * B), ep=ep)
    am = airl_mod.AIRL(acfg, expert)
    ro2 = am.ppo.rollout(env2)  # warm-up iteration (first-call allocations), not timed
    am.disc_update(ro2)
    am.ppo.update(ro2, am.rewards(ro2))
    t0, c0, n_it = time.time(), time.process_time(), 0
    while n_it < 2 or time.time() - t0 < a.seconds:
        ro2 = am.ppo.rollout(env2)
        am.disc_update(ro2)
        rw = am.rewards(ro2)
        am.ppo.update(ro2, rw, terminal_values=am.terminal_values(ro2))
        n_it += 1
    airl_rate = n_it * acfg.n_envs * acfg.n_steps / (time.time() - t0)
    airl_cpu_rate = n_it * acfg.n_envs * acfg.n_steps / max(1e-9, time.process_time() - c0)
    ppo_rate = per / (t_ro + t_up)
    ppo_cpu_rate = per / max(1e-9, c_ro + c_up)
    print(f"AIRL iteration ({acfg.disc_steps} discriminator steps, {acfg.epochs} x "
          f"{acfg.gen_minibatches} generator minibatches): {airl_rate:,.0f} env steps/s")
    print(f"per CPU-second of this process (time.process_time; what one free core gives): "
          f"PPO {ppo_cpu_rate:,.0f} env steps/s, AIRL {airl_cpu_rate:,.0f} env steps/s; "
          f"on one free core: PPO {PPO_FULL['total_steps'] / ppo_cpu_rate / 60:.1f} min + AIRL "
          f"{acfg.total_steps / airl_cpu_rate / 60:.1f} min")
    t_ppo = PPO_FULL["total_steps"] / ppo_rate
    t_airl = acfg.total_steps / airl_rate
    t_rest = 60.0  # demos, BC, eval, export: about a minute together (measured)
    total = t_ppo + t_airl + t_rest
    print(f"projected make train on this host now: PPO {PPO_FULL['total_steps']:.3g} steps "
          f"{t_ppo / 60:.1f} min + AIRL {acfg.total_steps:.3g} steps {t_airl / 60:.1f} min + "
          f"demos/BC/eval/export ~{t_rest / 60:.0f} min = {total / 60:.1f} min "
          f"({'within' if total <= 1800 else 'OVER'} the 30-minute goal; load "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    if os.path.exists(a.timings):
        with open(a.timings) as f:
            tm = json.load(f)
        total = 0.0
        print(f"stage wall times of the last run ({a.timings}):")
        for st in ("ppo", "demos", "bc", "airl", "eval", "export"):
            if st in tm:
                d = tm[st]
                total += d["wall_s"]
                rate = (f", {d['env_steps_per_s']:,.0f} env steps/s" if d.get("env_steps_per_s")
                        else "")
                print(f"  {st:7s} {d['wall_s']:8.1f} s  (at {d['when']}, {d['threads']} threads,"
                      f" load at start {d.get('load_start')} end {d['load_end']}{rate}"
                      f"{', quick' if d.get('quick') else ''})")
        print(f"  total   {total:8.1f} s")
    else:
        print(f"no stage timings yet ({a.timings}): run make train")
    return 0


if __name__ == "__main__":
    sys.exit(main())
