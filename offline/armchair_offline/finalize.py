"""Turn the periodic checkpoint of an AIRL stage that was stopped for time into the
stage's output (what the session-3 commit did; see offline/README.md "Results").

    python -m armchair_offline.finalize LOG [--out data] [--started "YYYY-mm-dd HH:MM:SS"]

AIRL has no schedule that depends on the run's length (constant learning rates, no
entropy or prior coefficient), so the checkpoint after update U of a longer run is the
policy, g and h of a U-update run of the same configuration: its config is saved with
``total_steps = U * 2048`` (``--airl-steps`` reproduces it), the training records are
parsed from the stage's log (one line every 10 updates, the rate column dropped), and
``budget_limited`` says what happened. The critic is not in the checkpoint (nothing
downstream uses it). train_timings.json gets the stage's record up to the checkpoint.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
import time

import torch

from . import airl as airl_mod
from .host import host_record
from .nets import load as load_nets, save as save_nets
from .train import AIRL_FULL, ROOT


def parse_log(path, upto):
    recs = []
    pat = re.compile(r"^\[airl\] upd (\d+)/(\d+) steps (\d+) (.*)$")
    with open(path) as f:
        for line in f:
            m = pat.match(line.strip())
            if not m:
                continue
            u = int(m.group(1))
            if u > upto:
                break
            toks = m.group(4).split()
            rec = dict(update=u, steps=int(m.group(3)))
            for k, v in zip(toks[::2], toks[1::2]):
                if k == "sps":
                    continue
                rec[k] = int(v) if k == "episodes" else float(v)
            recs.append(rec)
    return recs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("--out", default=os.path.join(ROOT, "data"))
    ap.add_argument("--started", required=True, help="wall-clock start of the AIRL stage")
    a = ap.parse_args(argv)
    ck = os.path.join(a.out, "models", "pi_hat.pt.partial")
    m = load_nets(ck)
    u, steps = int(m["meta"]["update"]), int(m["meta"]["steps"])
    kw = dict(AIRL_FULL, total_steps=steps)
    cfg = airl_mod.AIRLConfig(seed=1, **kw)
    hist = parse_log(a.log, u)
    planned = None
    with open(a.log) as f:
        for line in f:
            mm = re.match(r"^\[airl\] upd \d+/(\d+) ", line)
            if mm:
                planned = int(mm.group(1)) * 2048
                break
    t_ck = os.path.getmtime(ck)
    t0 = time.mktime(time.strptime(a.started, "%Y-%m-%d %H:%M:%S"))
    wall = t_ck - t0
    save_nets(os.path.join(a.out, "models", "pi_hat.pt"), policy=m["policy"], g=m["g"],
              h=m["h"], absorbing=m.get("absorbing"),
              meta=dict(stage="airl", config=dataclasses.asdict(cfg), last=hist[-5:],
                        history=hist, torch=torch.__version__, host=host_record(1),
                        budget_limited=(f"checkpoint after update {u} ({steps} generator env "
                                        f"steps) of a run started for {planned} steps, stopped "
                                        f"for the session's deadline; Table 4 asks 3.5e6")))
    tpath = os.path.join(a.out, "train_timings.json")
    with open(tpath) as f:
        tm = json.load(f)
    tm["airl"] = dict(wall_s=round(wall, 1), env_steps=steps,
                      env_steps_per_s=round(steps / wall, 1), threads=1, cpus=os.cpu_count(),
                      quick=False, load_end=[round(x, 2) for x in os.getloadavg()],
                      when=time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(t_ck)),
                      host=host_record(1), budget_limited=True)
    with open(tpath, "w") as f:
        json.dump(tm, f, indent=1, sort_keys=True)
        f.write("\n")
    print(f"finalize: pi_hat.pt from update {u} ({steps} steps, {wall:.0f} s, "
          f"{steps / wall:.0f} env steps/s), {len(hist)} records from {a.log}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
