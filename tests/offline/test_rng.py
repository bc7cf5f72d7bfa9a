"""SplitMix64 twin of core/rng.c (FORMATS.md "Random numbers")."""

import numpy as np
import pytest

from armchair_offline.rng import MASK64, STREAM_ENV, STREAM_HUMAN, Rng, mix


def test_reference_vectors():
    # The published SplitMix64 outputs for seed 1234567.
    g = Rng(1234567)
    assert [g.next() for _ in range(5)] == [
        6457827717110365317, 3203168211198807973, 9817491932198370423,
        4593380528125082431, 16408922859458223821]


def test_seed_is_masked_to_64_bits():
    assert Rng(-1).s == MASK64
    assert Rng(1 << 64).next() == Rng(0).next()
    assert all(0 <= Rng(MASK64).next() <= MASK64 for _ in range(3))


def test_uniform_int_is_the_high_product():
    for seed in (0, 5, 99):
        a, b = Rng(seed), Rng(seed)
        for n in (1, 2, 7, 49, 0xFFFFFFFF):
            assert a.uniform_int(n) == (b.next() * n) >> 64
    g = Rng(3)
    assert all(g.uniform_int(1) == 0 for _ in range(20))
    vals = [g.uniform_int(5) for _ in range(2000)]
    assert set(vals) == {0, 1, 2, 3, 4}


@pytest.mark.parametrize("n", [0, -3, 1 << 32])
def test_uniform_int_rejects_bad_n(n):
    with pytest.raises(ValueError):
        Rng(0).uniform_int(n)


def test_uniform01():
    a, b = Rng(11), Rng(11)
    for _ in range(100):
        u = a.uniform01()
        assert 0.0 <= u < 1.0
        assert u == (b.next() >> 11) * 2.0 ** -53


def test_stream_is_mix():
    for seed in (0, 7, MASK64):
        for sid in (STREAM_HUMAN, STREAM_ENV, 3):
            m = Rng(seed ^ ((sid * 0xD1B54A32D192ED03) & MASK64)).next()
            assert mix(seed, sid) == m
            assert Rng.stream(seed, sid).s == m
    assert Rng.stream(5, 1).next() != Rng.stream(5, 2).next()


def test_sample_inverse_cdf():
    p = np.array([0.2, 0.0, 0.5, 0.3, 0.0], dtype=np.float32)
    for seed in range(200):
        u = Rng(seed).uniform01()
        cum, want = 0.0, None
        for a in range(5):
            cum += float(p[a])
            if cum > u:
                want = a
                break
        assert Rng(seed).sample(p) == want
        assert Rng(seed).sample(p) not in (1, 4)


def test_sample_fallback_and_one_hot():
    # Sums to 0.5: a u above it falls back to the last positive entry (index 2).
    p = np.array([0.25, 0.0, 0.25, 0.0, 0.0], dtype=np.float32)
    got = {Rng(s).sample(p) for s in range(100)}
    assert got == {0, 2}
    seeds_high = [s for s in range(100) if Rng(s).uniform01() >= 0.5]
    assert seeds_high and all(Rng(s).sample(p) == 2 for s in seeds_high)
    assert all(Rng(s).sample([0, 0, 0, 1, 0]) == 3 for s in range(20))


def test_sample_consumes_one_draw_and_rejects_zero_rows():
    g = Rng(8)
    g.sample([0.2] * 5)
    h = Rng(8)
    h.next()
    assert g.s == h.s
    with pytest.raises(ValueError):
        Rng(1).sample([0, 0, 0, 0, 0])
    with pytest.raises(ValueError):
        Rng(1).sample([])


def test_sample_uses_float32_values():
    # 0.1 as float32 is not 0.1: sampling must see the float32 value like the C side.
    p64 = [0.1, 0.9, 0, 0, 0]
    p32 = np.array(p64, dtype=np.float32)
    for seed in range(50):
        assert Rng(seed).sample(p64) == Rng(seed).sample(p32)
