/*
 * SplitMix64 (docs/FORMATS.md "Random numbers"), bit-identical to armchair_offline/rng.py.
 */
#include "core/rng.h"

#define ARM_RNG_GAMMA      0x9E3779B97F4A7C15ULL
#define ARM_RNG_STREAM_MUL 0xD1B54A32D192ED03ULL

void arm_rng_init(arm_rng_t *g, uint64_t seed) {
    g->s = seed;
}

void arm_rng_init_stream(arm_rng_t *g, uint64_t seed, uint64_t stream) {
    arm_rng_t m;

    arm_rng_init(&m, seed ^ (stream * ARM_RNG_STREAM_MUL));
    arm_rng_init(g, arm_rng_next(&m));
}

uint64_t arm_rng_next(arm_rng_t *g) {
    uint64_t z;

    g->s += ARM_RNG_GAMMA;
    z = g->s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* High 64 bits of the 128-bit product a * b, portable (no __int128). */
static uint64_t mul_hi64(uint64_t a, uint64_t b) {
    uint64_t a_lo = a & 0xFFFFFFFFu, a_hi = a >> 32;
    uint64_t b_lo = b & 0xFFFFFFFFu, b_hi = b >> 32;
    uint64_t lo_lo = a_lo * b_lo;
    uint64_t hi_lo = a_hi * b_lo;
    uint64_t lo_hi = a_lo * b_hi;
    uint64_t hi_hi = a_hi * b_hi;
    uint64_t cross = (lo_lo >> 32) + (hi_lo & 0xFFFFFFFFu) + lo_hi;

    return hi_hi + (hi_lo >> 32) + (cross >> 32);
}

uint32_t arm_rng_uniform_int(arm_rng_t *g, uint32_t n) {
    if (n == 0) return 0; /* contract violation; no draw, defined result */
    return (uint32_t)mul_hi64(arm_rng_next(g), n);
}

double arm_rng_uniform01(arm_rng_t *g) {
    return (double)(arm_rng_next(g) >> 11) * 0x1.0p-53;
}

int arm_rng_sample(arm_rng_t *g, const float *p, int n) {
    double u, cum = 0.0;
    int a;

    if (n < 1 || p == NULL) return -1;
    u = arm_rng_uniform01(g);
    for (a = 0; a < n; a++) {
        cum += (double)p[a];
        if (cum > u) return a;
    }
    for (a = n - 1; a >= 0; a--)
        if (p[a] > 0.0f) return a;
    return -1;
}
