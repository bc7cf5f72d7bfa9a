"""ARMNET files (docs/FORMATS.md "Policy networks"): the trained policies pi* and pi_hat in a
format plain C reads (core/policy_net.c), so that armchair-tablegen compiles the tables of
any scenario without PyTorch. Written once by the export stage, beside the .pt files:

    data/models/pi_star.net   (kind human)     data/models/pi_hat.net   (kind airl)

The header describes the network (input encoding, every layer's sizes and activation), so
a retrained net of another size needs no code change; the payload is every weight and bias
as little-endian float32, then a CRC-32 of every byte before it.

    python -m armchair_offline.netfile [--models data/models]
"""
from __future__ import annotations

import argparse
import os
import struct
import sys
import zlib

import numpy as np

VERSION = 1
NET_FILES = (("human", "pi_star.pt", "pi_star.net"), ("airl", "pi_hat.pt", "pi_hat.net"))
_ACT = {"ReLU": "relu", "LeakyReLU": "leaky_relu_0.01"}


def _act_name(m) -> str:
    name = type(m).__name__
    if name == "LeakyReLU" and abs(m.negative_slope - 0.01) > 1e-12:
        raise ValueError(f"LeakyReLU slope {m.negative_slope} (the format has 0.01 only)")
    if name not in _ACT:
        raise ValueError(f"unsupported activation {name}")
    return _ACT[name]


def _pairs(seq):
    """(layer, activation name) pairs of an nn.Sequential of layer, activation, ..."""
    mods = list(seq)
    if len(mods) % 2:
        raise ValueError(f"expected layer/activation pairs, got {[type(m).__name__ for m in mods]}")
    return [(mods[i], _act_name(mods[i + 1])) for i in range(0, len(mods), 2)]


def encode_policy(policy, name: str, kind: str, source: str, weights_sha256: str) -> bytes:
    """The ARMNET bytes of a nets.PolicyNet (trunk: convs, optional ego view, linears; head)."""
    trunk = policy.trunk
    if trunk.extra_in:
        raise ValueError("a policy with extra inputs cannot be compiled into a table")
    lines = [f"ARMNET {VERSION}", f"name {name}", f"kind {kind}", f"source {source}",
             f"weights_sha256 {weights_sha256}", "input maps 5 7 7"]
    params = []
    convs = _pairs(trunk.conv)
    lines.append(f"conv {len(convs)}")
    for conv, act in convs:
        if conv.kernel_size != (3, 3) or conv.padding != (1, 1) or conv.stride != (1, 1) \
                or conv.bias is None:
            raise ValueError("conv layers must be 3x3, padding 1, stride 1, with bias")
        lines.append(f"conv2d {conv.in_channels} {conv.out_channels} 3 1 {act}")
        params += [conv.weight, conv.bias]
    lines.append(f"ego {1 if trunk.ego is not None else 0}")
    fcs = _pairs(trunk.fc) + [(policy.head, "none")]
    lines.append(f"linear {len(fcs)}")
    for lin, act in fcs:
        lines.append(f"layer {lin.in_features} {lin.out_features} {act}")
        params += [lin.weight, lin.bias]
    flat = np.concatenate([p.detach().cpu().numpy().astype("<f4").reshape(-1) for p in params])
    lines += ["output softmax 5", f"data float32le {flat.size}", "end"]
    for ln in lines:
        if len(ln) > 200 or any(not (0x20 <= ord(ch) <= 0x7e) for ch in ln):
            raise ValueError(f"header line not printable ASCII of at most 200 characters: {ln!r}")
    if len(name) > 63 or len(source) > 63:
        raise ValueError("name and source note must be at most 63 characters")
    body = ("\n".join(lines) + "\n").encode("ascii") + flat.tobytes()
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def write_nets(models_dir: str, log=print):
    """data/models/{pi_star,pi_hat}.net from the .pt files beside them (export stage)."""
    from .nets import load as load_nets, weights_sha256
    written = []
    for kind, pt, net in NET_FILES:
        src = os.path.join(models_dir, pt)
        policy = load_nets(src)["policy"]
        sha = weights_sha256(policy)
        data = encode_policy(policy, os.path.splitext(pt)[0], kind,
                             f"{pt} weights sha256 {sha[:12]}", sha)
        path = os.path.join(models_dir, net)
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
        written.append(path)
        log(f"export: {path} ({len(data)} bytes) from {pt} weights sha256 {sha[:12]}")
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--models", default=os.path.join(root, "data", "models"))
    a = ap.parse_args(argv)
    write_nets(a.models)
    return 0


if __name__ == "__main__":
    sys.exit(main())
