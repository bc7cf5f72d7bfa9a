"""The host an artifact was made on (issue 20): processor model and flags, torch version and
build, threads. Bit-for-bit reproduction of a training run holds only where this record is
the same (float kernels differ between processors and between torch builds), so it is saved
with the weights and ``compare`` picks the bit-for-bit or the statistical comparison from
it."""
from __future__ import annotations

import hashlib
import os
import platform

import torch


def _cpuinfo():
    model, flags = "", ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                k, _, v = line.partition(":")
                k = k.strip()
                if k == "model name" and not model:
                    model = v.strip()
                elif k in ("flags", "Features") and not flags:
                    flags = v.strip()
    except OSError:
        pass
    return model or platform.processor() or platform.machine(), flags


def host_record(threads: int | None = None) -> dict:
    """Processor model, a hash of its flag set (and the flags that select float kernels),
    machine, torch version, torch's CPU capability, thread count."""
    model, flags = _cpuinfo()
    fl = sorted(set(flags.split()))
    simd = [f for f in fl if f.startswith(("avx", "fma", "sse4", "amx", "neon", "asimd",
                                           "sve"))]
    try:
        cap = torch.backends.cpu.get_cpu_capability()
    except Exception:  # older torch
        cap = ""
    return dict(cpu_model=model, cpu_flags_sha256=hashlib.sha256(" ".join(fl).encode())
                .hexdigest()[:16], cpu_simd=simd, machine=platform.machine(),
                torch=torch.__version__, torch_cpu_capability=cap,
                threads=int(threads if threads is not None else torch.get_num_threads()),
                cpus=os.cpu_count())


# The fields that decide whether a rerun can be bit-for-bit identical (not the CPU count).
KEY_FIELDS = ("cpu_model", "cpu_flags_sha256", "machine", "torch", "torch_cpu_capability",
              "threads")


def same_host(a: dict | None, b: dict | None) -> tuple[bool, list]:
    """(equal, differing fields) of two host records on KEY_FIELDS; a missing record
    (artifacts older than issue 20) counts as a different host."""
    if not a or not b:
        return False, ["host record missing"]
    bad = [k for k in KEY_FIELDS if a.get(k) != b.get(k)]
    return not bad, bad
