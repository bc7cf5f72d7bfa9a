"""SplitMix64 random numbers, bit-identical to core/rng.c (docs/FORMATS.md "Random numbers").

All arithmetic is on Python ints masked to 64 bits.
"""

from __future__ import annotations

import numpy as np

MASK64 = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15
STREAM_MUL = 0xD1B54A32D192ED03

STREAM_HUMAN = 1
STREAM_ENV = 2
STREAM_FAULT = 3


def mix(seed: int, stream_id: int) -> int:
    """Seed of stream `stream_id` of `seed`: first next() of Rng(seed ^ (stream_id * C))."""
    g = Rng((seed & MASK64) ^ (((stream_id & MASK64) * STREAM_MUL) & MASK64))
    return g.next()


class Rng:
    """SplitMix64 generator; state `s` is a 64-bit unsigned int (initially the seed)."""

    __slots__ = ("s",)

    def __init__(self, seed: int):
        self.s = int(seed) & MASK64

    @classmethod
    def stream(cls, seed: int, stream_id: int) -> "Rng":
        """Generator of an independent stream (1 human, 2 environment, 3 faults)."""
        return cls(mix(int(seed), int(stream_id)))

    def next(self) -> int:
        self.s = (self.s + GOLDEN_GAMMA) & MASK64
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def uniform_int(self, n: int) -> int:
        """Uniform integer in [0, n), n >= 1: (next() * n) >> 64."""
        n = int(n)
        if n < 1 or n > 0xFFFFFFFF:
            raise ValueError(f"uniform_int: n must be in 1..2^32-1, got {n}")
        return (self.next() * n) >> 64

    def uniform01(self) -> float:
        """Uniform float64 in [0, 1): (next() >> 11) * 2^-53."""
        return (self.next() >> 11) * (1.0 / 9007199254740992.0)

    def sample(self, p) -> int:
        """Draw an index from the distribution p by inverse CDF (FORMATS.md).

        p is converted to float32 first (the C side takes `const float *`), then summed in
        float64 in order; the first a whose cumulative sum exceeds u = uniform01() is
        returned; if none (rounding), the last a with p[a] > 0. A p without any positive
        entry is a ValueError (one draw is consumed all the same, as in C).
        """
        q = np.asarray(p, dtype=np.float32).ravel()
        if q.size == 0:
            raise ValueError("sample: empty distribution")
        u = self.uniform01()
        cum = 0.0
        for a in range(q.size):
            cum += float(q[a])
            if cum > u:
                return a
        for a in range(q.size - 1, -1, -1):
            if q[a] > 0:
                return a
        raise ValueError("sample: no positive probability")
