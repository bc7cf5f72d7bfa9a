"""Named training runs of the tuning study (issue 11): one PPO or AIRL configuration at a
given size, evaluated on Table 5's environments, one JSON record per run.

    python -m armchair_offline.runs ppo  NAME [--steps N] [--set key=value ...] [--eval-n 1000]
    python -m armchair_offline.runs airl NAME [--steps N] [--set key=value ...]
                                              [--demos data/demos/demos.npz]
    python -m armchair_offline.runs table [--dir data/runs]     # markdown table of all runs

A run starts from ``PPO_FULL`` / ``AIRL_FULL`` of train.py with the ``--set`` overrides
(Python literals), trains with the pipeline's seeds (seed 0: PPO nets S, environments
S*1000+1; AIRL nets S+1, environments S*1000+2), then plays the first ``--eval-n`` Table 5
environments (Rng(20240501), actions sampled with seed 7, and the argmax) and records the
means, the policy's mean action entropy on the states it visits, the share of episodes whose
sampled path leaves the argmax path, the argmax dead ends of the two scenarios, the last
training records, the wall time, the env steps/s and the host. The weights go to
``<dir>/NAME.pt`` (not committed), the record to ``<dir>/NAME.json`` (committed).
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import glob
import json
import os
import sys
import time

import numpy as np
import torch

from . import airl as airl_mod
from . import demos as demos_mod
from . import evaluate as eval_mod
from . import host as host_mod
from .nets import save as save_nets
from .ppo import PPOConfig, train_pi_star
from .train import AIRL_FULL, PPO_FULL, ROOT


def _parse_sets(items):
    out = {}
    for it in items or []:
        if "=" not in it:
            raise SystemExit(f"runs: --set {it!r}: expected key=value")
        k, v = it.split("=", 1)
        try:
            out[k] = ast.literal_eval(v)
        except (ValueError, SyntaxError):
            out[k] = v
    return out


def evaluate_policy(policy, n_eval, scenarios=True):
    envs = demos_mod.reference_envs(n_eval, 20240501)
    r = demos_mod.run_episodes(policy, envs, 7)
    g = demos_mod.run_episodes(policy, envs, 7, greedy=True)
    keys = [k for k, _ in eval_mod.METRICS]
    rng = np.random.default_rng(12345)
    res = dict(n_eval=n_eval, sampled={k: float(np.mean(r[k])) for k in keys},
               sampled_ci={k: eval_mod.bootstrap_ci(r[k], 2000, rng) for k in keys},
               argmax={k: float(np.mean(g[k])) for k in keys}, **eval_mod.policy_stats(policy, envs))
    if scenarios:
        sc = eval_mod.scenario_checks({"p": policy}, sorted(glob.glob(os.path.join(
            ROOT, "scenarios", "*.scn"))))
        res["dead_ends"] = {k: v["p"]["dead_end_states"] for k, v in sc.items()}
        res["start_reaches_F"] = {k: v["p"]["start_argmax_reaches_F"] for k, v in sc.items()}
    return res


def run(kind, name, steps, sets, out_dir, demos_path, n_eval, log=print):
    os.makedirs(out_dir, exist_ok=True)
    t0 = time.time()
    if kind == "ppo":
        kw = dict(PPO_FULL, **sets)
        if steps:
            kw["total_steps"] = steps
        cfg = PPOConfig(seed=0, **kw)
        model, hist = train_pi_star(cfg, log=log, env_seed=1)
        policy = model.policy
        save_nets(os.path.join(out_dir, name + ".pt"), policy=model.policy, value=model.value,
                  meta=dict(config=dataclasses.asdict(cfg)))
    else:
        kw = dict(AIRL_FULL, **sets)
        if steps:
            kw["total_steps"] = steps
        cfg = airl_mod.AIRLConfig(seed=1, **kw)
        expert = demos_mod.load_transitions(demos_path)
        model, hist = airl_mod.train_airl(cfg, expert, log=log, env_seed=2)
        policy = model.ppo.policy
        save_nets(os.path.join(out_dir, name + ".pt"), policy=policy, value=model.ppo.value,
                  g=model.g, h=model.h, meta=dict(config=dataclasses.asdict(cfg)))
    wall = time.time() - t0
    rec = dict(name=name, kind=kind, overrides=sets, total_steps=cfg.total_steps,
               wall_s=round(wall, 1), env_steps_per_s=round(cfg.total_steps / wall, 1),
               host=host_mod.host_record(), load_end=list(os.getloadavg()),
               when=time.strftime("%Y-%m-%d %H:%M:%S"),
               last=[{k: v for k, v in h.items()} for h in hist[-5:]],
               history=hist[:: max(1, len(hist) // 60)],
               eval=evaluate_policy(policy, n_eval),
               command=f"python -m armchair_offline.runs {kind} {name} --steps {cfg.total_steps}"
                       + "".join(f" --set {k}={v!r}" for k, v in sets.items()))
    if kind == "airl":
        rec["demos"] = os.path.relpath(demos_path, ROOT)
    with open(os.path.join(out_dir, name + ".json"), "w") as f:
        json.dump(rec, f, indent=1, sort_keys=True)
        f.write("\n")
    e = rec["eval"]
    log(f"[runs] {name}: return {e['sampled']['ret']:.3f} len {e['sampled']['length']:.2f} "
        f"A {e['sampled']['n_a']:.3f} B {e['sampled']['n_b']:.3f} coll "
        f"{e['sampled']['collisions']:.3f} | argmax ret {e['argmax']['ret']:.3f} | entropy "
        f"{e['entropy']:.3f} leaves {e['leaves_argmax']:.3f} | dead {e.get('dead_ends')} | "
        f"{wall:.0f} s")
    return rec


def _last(r, key):
    """Mean of key over the run's last 5 training records ('' for PPO runs)."""
    v = [h[key] for h in r.get("last", []) if key in h]
    return f"{sum(v) / len(v):.3f}" if v else ""


def table(run_dir):
    rows = []
    for p in sorted(glob.glob(os.path.join(run_dir, "*.json"))):
        with open(p) as f:
            r = json.load(f)
        e = r["eval"]
        s = e["sampled"]
        rows.append(
            f"| {r['name']} | {r['kind']} | {r['total_steps']:.2g} | "
            f"{', '.join(f'{k}={v}' for k, v in r['overrides'].items()) or '(default)'} | "
            f"{s['ret']:.2f} | {s['length']:.1f} | {s['n_a']:.2f} | {s['n_b']:.2f} | "
            f"{s['collisions']:.2f} | {e['argmax']['ret']:.2f} | {e['entropy']:.2f} | "
            f"{' / '.join(str(v) for v in e.get('dead_ends', {}).values())} | "
            f"{_last(r, 'd_loss')} | {_last(r, 'corr_f_r')} | "
            f"{r['env_steps_per_s']:.0f} |")
    head = ("| run | stage | steps | settings | return | length | A | B | coll. | argmax return "
            "| entropy | dead ends env1 / env2 | D loss | corr(f, r) | env steps/s |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    return head + "\n" + "\n".join(rows) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("kind", choices=("ppo", "airl", "table"))
    ap.add_argument("name", nargs="?")
    ap.add_argument("--steps", type=int, default=0)
    ap.add_argument("--set", action="append")
    ap.add_argument("--dir", default=os.path.join(ROOT, "data", "runs"))
    ap.add_argument("--demos", default=os.path.join(ROOT, "data", "demos", "demos.npz"))
    ap.add_argument("--eval-n", type=int, default=1000)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    if a.kind == "table":
        print(table(a.dir), end="")
        return 0
    if not a.name:
        ap.error("NAME is required")
    run(a.kind, a.name, a.steps, _parse_sets(a.set), a.dir, a.demos, a.eval_n,
        log=lambda m: print(m, flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
