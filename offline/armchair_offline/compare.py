"""Does a training run reproduce the committed artifacts?  ``make train-check``.

    python -m armchair_offline.compare OTHER [--ref data] [--mode auto|bit|stat]

Compares the outputs of ``make train`` in OTHER with those in --ref (default data/).

Which comparison (issue 20): the weights files record the host they were made on
(host.py: processor model and flag set, machine, torch version and CPU capability, threads).
``auto`` (default) compares **bit for bit** when pi*'s host records are the same, and
**statistically** otherwise (float kernels differ between processors, so a rerun elsewhere
trains other weights from the same seed). The first line printed says which, and why.

- bit for bit: every tensor of pi*, pi_hat, pi_bc (policy, value, g, h) and the training
  records saved with them; every array of demos.npz and the file's bytes; the demo summary;
  the Table 5 files; every policy table, byte for byte.
- statistical: for every policy of Table 5 (pi*, pi_hat, BC) and every metric, OTHER's
  mean lies in the committed 95 % CI widened by a stated tolerance (``TOL``: length 0.5
  steps, targets and collisions 0.05, return 0.15, reached F 0.02); and for every policy
  table the argmax agrees with the committed one on at least ``ARGMAX_MIN`` = 80 % of the
  states (not obstacle or F). The tolerance covers the spread between training runs of the
  same seed on two hosts (README "Reproducibility").

Prints one line per check; exit 0 when the run is equivalent, 1 when it is not, 2 when a
file is missing or the arguments are wrong.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys

import numpy as np
import torch

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _same_file(a, b):
    with open(a, "rb") as f, open(b, "rb") as g:
        return f.read() == g.read()


def _cmp_weights(a, b):
    x = torch.load(a, map_location="cpu", weights_only=False)
    y = torch.load(b, map_location="cpu", weights_only=False)
    if sorted(x) != sorted(y):
        return f"entries {sorted(x)} vs {sorted(y)}"
    for k in x:
        if isinstance(x[k], dict) and "state_dict" in x[k]:
            sx, sy = x[k]["state_dict"], y[k]["state_dict"]
            if list(sx) != list(sy):
                return f"{k}: tensors {list(sx)} vs {list(sy)}"
            for n in sx:
                if not torch.equal(sx[n], sy[n]):
                    return f"{k}.{n} differs (max |diff| {float((sx[n] - sy[n]).abs().max()):.3g})"
        elif k == "meta":
            mx = {kk: v for kk, v in x[k].items() if kk != "torch"}
            my = {kk: v for kk, v in y[k].items() if kk != "torch"}
            if repr(mx) != repr(my):
                diff = [kk for kk in mx if repr(mx.get(kk)) != repr(my.get(kk))]
                return f"meta differs in {diff}"
    return None


def _cmp_npz(a, b):
    with np.load(a, allow_pickle=False) as x, np.load(b, allow_pickle=False) as y:
        if sorted(x.files) != sorted(y.files):
            return f"arrays {sorted(x.files)} vs {sorted(y.files)}"
        bad = [k for k in x.files if not np.array_equal(x[k], y[k])]
        if bad:
            return f"arrays differ: {bad}"
    if not _same_file(a, b):
        return "same arrays, different file bytes"
    return None


def _cmp_json(a, b):
    with open(a) as f, open(b) as g:
        x, y = json.load(f), json.load(g)
    bad = sorted(k for k in set(x) | set(y) if x.get(k) != y.get(k))
    return f"fields differ: {bad}" if bad else None


TOL = dict(length=0.5, n_a=0.05, n_b=0.05, collisions=0.05, ret=0.15, terminal=0.02)
ARGMAX_MIN = 0.80


def _host(path):
    x = torch.load(path, map_location="cpu", weights_only=False)
    return (x.get("meta") or {}).get("host")


def statistical(a_other, ref):
    """Table 5 means within the committed CIs (+ TOL) and table argmax agreement."""
    from . import tables
    with open(os.path.join(ref, "offline_eval.json")) as f:
        R = json.load(f)
    with open(os.path.join(a_other, "offline_eval.json")) as f:
        O = json.load(f)
    n_bad, n = 0, 0
    for pol, met in R["policies"].items():
        if pol not in O["policies"]:
            print(f"DIFFER Table 5 {pol}: missing in {a_other}")
            n_bad += 1
            continue
        for k, (m, lo, hi) in met.items():
            mo = O["policies"][pol][k][0]
            tol = TOL.get(k, 0.0)
            ok = lo - tol <= mo <= hi + tol
            n += 1
            n_bad += not ok
            print(f"{'same  ' if ok else 'DIFFER'} Table 5 {pol} {k}: {mo:.3f} vs committed "
                  f"{m:.3f} CI ({lo:.3f}, {hi:.3f}) +- {tol}")
    for t in sorted(glob.glob(os.path.join(ref, "tables", "*.tbl"))):
        rel = os.path.relpath(t, ref)
        hx, px = tables.read_table(t)
        _, py = tables.read_table(os.path.join(a_other, rel))
        keep = np.ones(px.shape[:2], dtype=bool)
        free = np.asarray(hx["obstacle"]).reshape(-1) == 0
        keep[:, ~free] = False
        tc, tr = hx["terminal"]
        keep[:, tr * 7 + tc] = False
        agree = float((px.argmax(-1) == py.argmax(-1))[keep].mean())
        ok = agree >= ARGMAX_MIN
        n += 1
        n_bad += not ok
        print(f"{'same  ' if ok else 'DIFFER'} {rel}: argmax agrees on {agree:.1%} of the states "
              f"(needed {ARGMAX_MIN:.0%})")
    return n, n_bad


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("other", help="output folder of a training run (make train TRAIN_ARGS='--out DIR')")
    ap.add_argument("--ref", default=os.path.join(ROOT, "data"), help="reference (default data/)")
    ap.add_argument("--mode", choices=("auto", "bit", "stat"), default="auto")
    a = ap.parse_args(argv)
    from .host import same_host
    for p in (os.path.join(a.ref, "models/pi_star.pt"), os.path.join(a.other, "models/pi_star.pt")):
        if not os.path.exists(p):
            print(f"compare: {p}: missing", file=sys.stderr)
            return 2
    mode = a.mode
    if mode == "auto":
        same, why = same_host(_host(os.path.join(a.ref, "models/pi_star.pt")),
                              _host(os.path.join(a.other, "models/pi_star.pt")))
        mode = "bit" if same else "stat"
        print(f"compare: {'same host' if same else 'other host (' + ', '.join(why) + ')'}: "
              f"{'bit-for-bit' if same else 'statistical'} comparison")
    else:
        print(f"compare: {'bit-for-bit' if mode == 'bit' else 'statistical'} comparison "
              f"(--mode {mode})")
    if mode == "stat":
        for rel in ["offline_eval.json"] + [os.path.relpath(t, a.ref) for t in sorted(
                glob.glob(os.path.join(a.ref, "tables", "*.tbl")))]:
            for p in (os.path.join(a.ref, rel), os.path.join(a.other, rel)):
                if not os.path.exists(p):
                    print(f"compare: {p}: missing", file=sys.stderr)
                    return 2
        n, n_bad = statistical(a.other, a.ref)
        print(f"compare (statistical): {n} checks, {n_bad} fail ({a.other} vs {a.ref}): "
              f"{'equivalent' if not n_bad else 'NOT equivalent'}")
        return 1 if n_bad else 0
    checks = [("models/pi_star.pt", _cmp_weights), ("models/pi_hat.pt", _cmp_weights),
              ("models/pi_bc.pt", _cmp_weights),
              ("demos/demos.npz", _cmp_npz), ("demos/summary.json", _cmp_json),
              ("offline_eval.json", _cmp_json),
              ("offline_eval.md", lambda x, y: None if _same_file(x, y) else "text differs")]
    for t in sorted(glob.glob(os.path.join(a.ref, "tables", "*.tbl"))):
        rel = os.path.relpath(t, a.ref)
        checks.append((rel, lambda x, y: None if _same_file(x, y) else "bytes differ"))
    n_bad = 0
    for rel, fn in checks:
        pa, pb = os.path.join(a.ref, rel), os.path.join(a.other, rel)
        for p in (pa, pb):
            if not os.path.exists(p):
                print(f"compare: {p}: missing", file=sys.stderr)
                return 2
        why = fn(pa, pb)
        print(f"{'same  ' if why is None else 'DIFFER'} {rel}{'' if why is None else ': ' + why}")
        n_bad += why is not None
    print(f"compare (bit-for-bit): {len(checks)} artifacts, {n_bad} differ ({a.other} vs "
          f"{a.ref}): {'equivalent' if not n_bad else 'NOT equivalent'}")
    return 1 if n_bad else 0


if __name__ == "__main__":
    sys.exit(main())
