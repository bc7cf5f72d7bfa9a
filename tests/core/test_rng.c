/*
 * SplitMix64 (core/rng.c) against docs/FORMATS.md "Random numbers". Reference values were
 * computed with an independent Python implementation of the same formulas.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "core/rng.h"

static void test_seed_0_gives_the_splitmix64_reference_sequence(void **state) {
    arm_rng_t g;

    (void)state;
    arm_rng_init(&g, 0);
    assert_true(arm_rng_next(&g) == 0xe220a8397b1dcdafULL);
    assert_true(arm_rng_next(&g) == 0x6e789e6aa1b965f4ULL);
    assert_true(arm_rng_next(&g) == 0x06c45d188009454fULL);
}

static void test_seed_1234567_gives_the_splitmix64_reference_sequence(void **state) {
    static const uint64_t want[5] = { 6457827717110365317ULL, 3203168211198807973ULL,
                                      9817491932198370423ULL, 4593380528125082431ULL,
                                      16408922859458223821ULL };
    arm_rng_t g;
    int i;

    (void)state;
    arm_rng_init(&g, 1234567);
    for (i = 0; i < 5; i++) assert_true(arm_rng_next(&g) == want[i]);
}

static void test_uniform_int_is_the_high_word_of_the_product(void **state) {
    static const uint32_t want7[8] = { 5, 1, 1, 2, 0, 6, 1, 5 };
    static const uint32_t want_max[4] = { 3184996901u, 686809907u, 1196582742u, 1478287870u };
    arm_rng_t g;
    int i;

    (void)state;
    arm_rng_init(&g, 42);
    for (i = 0; i < 8; i++) assert_int_equal(arm_rng_uniform_int(&g, 7), want7[i]);
    arm_rng_init(&g, 42);
    for (i = 0; i < 4; i++) assert_int_equal(arm_rng_uniform_int(&g, 0xFFFFFFFFu), want_max[i]);
}

static void test_uniform_int_of_1_is_0_and_of_0_draws_nothing(void **state) {
    arm_rng_t g;
    int i;

    (void)state;
    arm_rng_init(&g, 7);
    for (i = 0; i < 100; i++) assert_int_equal(arm_rng_uniform_int(&g, 1), 0);
    arm_rng_init(&g, 7);
    assert_int_equal(arm_rng_uniform_int(&g, 0), 0);
    assert_true(g.s == 7);
}

static void test_uniform_int_stays_below_n_and_hits_every_value(void **state) {
    arm_rng_t g;
    int seen[7] = { 0 }, i;

    (void)state;
    arm_rng_init(&g, 99);
    for (i = 0; i < 7000; i++) {
        uint32_t v = arm_rng_uniform_int(&g, 7);

        assert_true(v < 7);
        seen[v]++;
    }
    for (i = 0; i < 7; i++) assert_in_range(seen[i], 850, 1150);
}

static void test_uniform01_is_top_53_bits_scaled(void **state) {
    arm_rng_t g, h;
    int i;

    (void)state;
    arm_rng_init(&g, 42);
    assert_true(arm_rng_uniform01(&g) == 0.7415648787718233);
    assert_true(arm_rng_uniform01(&g) == 0.1599103928769201);
    assert_true(arm_rng_uniform01(&g) == 0.27860113025513866);
    arm_rng_init(&g, 5);
    arm_rng_init(&h, 5);
    for (i = 0; i < 1000; i++) {
        double u = arm_rng_uniform01(&g);

        assert_true(u >= 0.0 && u < 1.0);
        assert_true(u == (double)(arm_rng_next(&h) >> 11) / 9007199254740992.0);
    }
}

static void test_stream_seed_is_first_output_of_the_mixed_seed(void **state) {
    arm_rng_t g, m;

    (void)state;
    arm_rng_init_stream(&g, 42, ARM_STREAM_HUMAN);
    assert_true(g.s == 14473931205035997723ULL);
    arm_rng_init_stream(&g, 42, ARM_STREAM_ENV);
    assert_true(g.s == 18048596636615606144ULL);
    assert_true(arm_rng_next(&g) == 3322307823294657785ULL);
    arm_rng_init(&m, 42ULL ^ (2ULL * 0xD1B54A32D192ED03ULL));
    arm_rng_init_stream(&g, 42, 2);
    assert_true(g.s == arm_rng_next(&m));
}

static void test_streams_of_one_seed_differ(void **state) {
    arm_rng_t a, b, c;

    (void)state;
    arm_rng_init_stream(&a, 1, ARM_STREAM_HUMAN);
    arm_rng_init_stream(&b, 1, ARM_STREAM_ENV);
    arm_rng_init_stream(&c, 1, ARM_STREAM_FAULT);
    assert_true(a.s != b.s && b.s != c.s && a.s != c.s);
}

static void test_sample_matches_reference_draws(void **state) {
    static const float p[5] = { 0.1f, 0.2f, 0.3f, 0.25f, 0.15f };
    static const int want[10] = { 4, 2, 2, 1, 2, 2, 3, 2, 3, 3 };
    arm_rng_t g;
    int seed;

    (void)state;
    for (seed = 0; seed < 10; seed++) {
        arm_rng_init(&g, (uint64_t)seed);
        assert_int_equal(arm_rng_sample(&g, p, 5), want[seed]);
    }
}

static void test_sample_consumes_exactly_one_draw(void **state) {
    static const float p[5] = { 0.2f, 0.2f, 0.2f, 0.2f, 0.2f };
    arm_rng_t g, h;

    (void)state;
    arm_rng_init(&g, 3);
    arm_rng_init(&h, 3);
    (void)arm_rng_sample(&g, p, 5);
    (void)arm_rng_next(&h);
    assert_true(g.s == h.s);
}

static void test_sample_of_a_point_mass_returns_it(void **state) {
    static const float p[5] = { 0, 0, 1, 0, 0 };
    arm_rng_t g;
    int i;

    (void)state;
    arm_rng_init(&g, 11);
    for (i = 0; i < 200; i++) assert_int_equal(arm_rng_sample(&g, p, 5), 2);
}

static void test_sample_falls_back_to_last_positive_when_sum_is_short(void **state) {
    /* Seed 0 draws u = 0.883...; the cumulative sum reaches only 0.8. */
    static const float p[5] = { 0.5f, 0.3f, 0, 0, 0 };
    arm_rng_t g;

    (void)state;
    arm_rng_init(&g, 0);
    assert_int_equal(arm_rng_sample(&g, p, 5), 1);
}

static void test_sample_without_positive_entry_is_minus_one(void **state) {
    static const float zero[5] = { 0, 0, 0, 0, 0 };
    arm_rng_t g, h;

    (void)state;
    arm_rng_init(&g, 8);
    arm_rng_init(&h, 8);
    assert_int_equal(arm_rng_sample(&g, zero, 5), -1);
    (void)arm_rng_next(&h);
    assert_true(g.s == h.s); /* one draw consumed all the same */
    arm_rng_init(&g, 8);
    assert_int_equal(arm_rng_sample(&g, zero, 0), -1);
    assert_true(g.s == 8); /* n < 1: no draw */
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seed_0_gives_the_splitmix64_reference_sequence),
        cmocka_unit_test(test_seed_1234567_gives_the_splitmix64_reference_sequence),
        cmocka_unit_test(test_uniform_int_is_the_high_word_of_the_product),
        cmocka_unit_test(test_uniform_int_of_1_is_0_and_of_0_draws_nothing),
        cmocka_unit_test(test_uniform_int_stays_below_n_and_hits_every_value),
        cmocka_unit_test(test_uniform01_is_top_53_bits_scaled),
        cmocka_unit_test(test_stream_seed_is_first_output_of_the_mixed_seed),
        cmocka_unit_test(test_streams_of_one_seed_differ),
        cmocka_unit_test(test_sample_matches_reference_draws),
        cmocka_unit_test(test_sample_consumes_exactly_one_draw),
        cmocka_unit_test(test_sample_of_a_point_mass_returns_it),
        cmocka_unit_test(test_sample_falls_back_to_last_positive_when_sum_is_short),
        cmocka_unit_test(test_sample_without_positive_entry_is_minus_one),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
