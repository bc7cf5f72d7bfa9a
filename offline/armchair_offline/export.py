"""Policy tables (docs/FORMATS.md "Policy tables") from the trained networks.

For every scenario file, the network is evaluated on the five maps of every state
(remaining mask, flat cell) of that scenario, 2^n_t * 49 states in table order, and the
softmax probabilities are written with ``tables.write_table``: kind ``human`` from pi*
(data/models/pi_star.pt), kind ``airl`` from pi_hat (data/models/pi_hat.pt). Rows of
obstacle cells and of F hold the network's output there (never used). The source note
names the weights file and the first 12 hex digits of the SHA-256 of its weights
(nets.weights_sha256: the same weights give the same table, byte for byte).

    python -m armchair_offline.export [--models data/models] [--scenarios scenarios]
                                      [--out data/tables]
"""
from __future__ import annotations

import argparse
import glob
import os
import sys

import numpy as np
import torch

from . import scenario as scenario_mod
from . import tables
from .batch_env import GRID, N_CELLS, Layout, all_states_obs
from .nets import load as load_nets, weights_sha256

KIND_FILES = (("human", "pi_star.pt"), ("airl", "pi_hat.pt"))


def scenario_obs(scn):
    layout = Layout.from_obstacle_grid(np.asarray(scn.obstacle), tuple(scn.terminal))
    targets = [(int(t), int(r) * GRID + int(c)) for t, c, r in scn.targets]
    return all_states_obs(layout, targets)


@torch.no_grad()
def policy_table(policy, scn) -> np.ndarray:
    """float32 [2^n_t, 49, 5] probabilities of policy for every state of scn."""
    obs = scenario_obs(scn)
    probs = policy.probs(obs).double()
    probs = probs / probs.sum(dim=1, keepdim=True)
    return probs.float().numpy().reshape(1 << len(scn.targets), N_CELLS, 5)


def uses_fixed_layout(scn) -> bool:
    lay = Layout()
    obs = np.asarray(scn.obstacle).astype(bool).reshape(-1)
    return bool((obs == lay.obstacle.numpy()).all()) and \
        scn.terminal[1] * GRID + scn.terminal[0] == lay.terminal


def export_all(models_dir, scenarios_dir, out_dir, log=print):
    written = []
    scns = sorted(glob.glob(os.path.join(scenarios_dir, "*.scn")))
    if not scns:
        raise SystemExit(f"export: no scenarios in {scenarios_dir}")
    for kind, fname in KIND_FILES:
        wpath = os.path.join(models_dir, fname)
        if not os.path.exists(wpath):
            raise SystemExit(f"export: {wpath} missing (run the ppo/airl stages first)")
        policy = load_nets(wpath)["policy"]
        source = f"{fname} weights sha256 {weights_sha256(policy)[:12]}"
        for sp in scns:
            scn = scenario_mod.load(sp)
            if not uses_fixed_layout(scn):
                log(f"export: warning: {sp} does not use the fixed training layout; the "
                    f"policy was trained on it only")
            probs = policy_table(policy, scn)
            path = tables.table_path(scn.name, kind, root=out_dir)
            tables.write_table(path, scn, kind, probs, source=source)
            written.append(path)
            log(f"export: {path} ({len(scn.targets)} targets, {probs.shape[0] * N_CELLS} "
                f"states, {os.path.getsize(path)} bytes) from {source}")
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--models", default=os.path.join(root, "data", "models"))
    ap.add_argument("--scenarios", default=os.path.join(root, "scenarios"))
    ap.add_argument("--out", default=os.path.join(root, "data", "tables"))
    a = ap.parse_args(argv)
    export_all(a.models, a.scenarios, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
