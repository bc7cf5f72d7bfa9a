/*
 * Seeded random numbers: SplitMix64, bit-identical to armchair_offline/rng.py
 * (docs/FORMATS.md "Random numbers"). State is caller-owned; no globals.
 */
#ifndef ARM_RNG_H
#define ARM_RNG_H

#include "core/arm_common.h"

typedef struct arm_rng {
    uint64_t s;
} arm_rng_t;

enum arm_rng_stream {
    ARM_STREAM_HUMAN = 1,
    ARM_STREAM_ENV = 2,
    ARM_STREAM_FAULT = 3,
    ARM_STREAM_DEVIATION = 4 /* the simulated human's epsilon-random actions (sim/world.h) */
};

void arm_rng_init(arm_rng_t *g, uint64_t seed);
/* Generator for an independent stream of one seed: seeded with mix(seed, stream). */
void arm_rng_init_stream(arm_rng_t *g, uint64_t seed, uint64_t stream);
uint64_t arm_rng_next(arm_rng_t *g);
/* Uniform integer in [0, n), n >= 1: (next() * n) >> 64. (n = 0: returns 0, no draw.) */
uint32_t arm_rng_uniform_int(arm_rng_t *g, uint32_t n);
/* Uniform double in [0, 1): (next() >> 11) * 2^-53. */
double arm_rng_uniform01(arm_rng_t *g);
/* Draw an action from p[0..n-1] by inverse CDF (FORMATS.md); returns the index, or -1
 * when n < 1 (no draw) or no p[a] > 0 (one draw consumed). */
int arm_rng_sample(arm_rng_t *g, const float *p, int n);

#endif /* ARM_RNG_H */
