"""Does a training run reproduce the committed artifacts?  ``make train-check``.

    python -m armchair_offline.compare OTHER [--ref data]

Compares the outputs of ``make train`` in OTHER with those in --ref (default data/):
the weights of pi* and of pi_hat (every tensor of policy, value, g, h, exactly) and the
training records saved with them; the demonstrations (every array of demos.npz, and the
file byte for byte) and their summary; the Table 5 files; every policy table, byte for
byte. The .pt containers themselves are not compared byte for byte (torch.save writes the
same tensors into different bytes from one save to the next). Prints one line per
artifact and exits 1 when anything differs, 2 when a file is missing.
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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("other", help="output folder of a training run (make train TRAIN_ARGS='--out DIR')")
    ap.add_argument("--ref", default=os.path.join(ROOT, "data"), help="reference (default data/)")
    a = ap.parse_args(argv)
    checks = [("models/pi_star.pt", _cmp_weights), ("models/pi_hat.pt", _cmp_weights),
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
    print(f"compare: {len(checks)} artifacts, {n_bad} differ ({a.other} vs {a.ref})")
    return 1 if n_bad else 0


if __name__ == "__main__":
    sys.exit(main())
