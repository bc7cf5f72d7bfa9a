/* The doubles of a PLAN on the wire, through lcm-gen's generated code: a plan encoded as
 * armchair-planner publishes it (msg/msg_convert arm_plan_to_lcm, armchair_plan_t_encode)
 * and decoded as the sim and the firmware receive it (armchair_plan_t_decode, then
 * msg/msg_check and arm_plan_from_lcm) gives every double back bit for bit: negative zero,
 * subnormals, the extremes, seeded random mantissas, NaN payloads in the diagnostics; the
 * wire holds each double as its IEEE 754 bits, big-endian; a NaN or an infinity in a row
 * the receivers use is refused by arm_check_plan_msg, naming the row.
 *
 * Built twice (mk/tests_rel.mk): with the sanitizers as every test, and at -O2 against
 * build/rel/lib as the programs are, where lcm_coretypes.h's pointer casts between
 * double and int64_t meet the optimizer's aliasing rules. */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "core/rng.h"
#include "msg/msg_check.h"
#include "msg/msg_convert.h"

#define WIRE_SEED 20261222u /* the random mantissas */

static arm_plan_t g_plan, g_again;
static armchair_plan_t g_msg, g_back;
static uint8_t g_buf[1 << 16], g_buf2[1 << 16];

static uint64_t bits_of(double v) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    return b;
}

static double double_of(uint64_t b) {
    double v;
    memcpy(&v, &b, sizeof v);
    return v;
}

/* Bit-exact equality, reported with both patterns and where. */
static void assert_same_bits(double want, double got, const char *what, int i, int l, int j) {
    if (bits_of(want) != bits_of(got)) {
        print_error("%s[%d][%d][%d]: sent %016llx (%.17g), decoded %016llx (%.17g)\n", what, i, l,
                    j, (unsigned long long)bits_of(want), want, (unsigned long long)bits_of(got),
                    got);
        fail();
    }
}

/* The values a receiver must accept (finite, |v| <= ARM_CHECK_MAX_ABS), the awkward ones
 * first, then seeded random doubles of [-1000, 1000] with every mantissa bit drawn. */
static double wire_value(arm_rng_t *g, int k) {
    static const double special[] = {
        0.0,
        -0.0,
        DBL_MIN,
        -DBL_MIN,
        DBL_TRUE_MIN,
        -DBL_TRUE_MIN,
        DBL_MIN - DBL_TRUE_MIN,
        0.1,
        -1.0 / 3.0,
        1.0 + DBL_EPSILON,
        999.9999999999999,
        -ARM_CHECK_MAX_ABS,
        ARM_CHECK_MAX_ABS,
        1e-300,
        -0x1p-1074 * 3,
        3.141592653589793,
    };
    const int n_special = (int)(sizeof special / sizeof special[0]);
    if (k < n_special) return special[k];
    /* sign, an exponent for |v| in [2^-20, 2^9), 52 random mantissa bits */
    uint64_t sign = arm_rng_next(g) & 1u;
    uint64_t expo = 1023u - 20u + arm_rng_uniform_int(g, 29);
    uint64_t mant = arm_rng_next(g) & ((1ull << 52) - 1u);
    return double_of(sign << 63 | expo << 52 | mant);
}

/* A full-size plan of n robots (horizon 40, 41 predictions), every double from wire_value. */
static void fill_plan(arm_plan_t *p, int n) {
    arm_rng_t g;
    arm_rng_init(&g, WIRE_SEED);
    int k = 0;
    memset(p, 0, sizeof *p);
    p->utime = 17000000;
    p->mission_id = 0x7fffffffffffffffLL;
    p->step = 17;
    p->n_robots = n;
    p->horizon = ARM_MAX_HORIZON;
    for (int i = 0; i < n; i++)
        for (int l = 0; l <= ARM_MAX_HORIZON; l++) {
            for (int j = 0; j < 4; j++) p->x[i][l][j] = wire_value(&g, k++);
            if (l < ARM_MAX_HORIZON)
                for (int j = 0; j < 2; j++) p->u[i][l][j] = wire_value(&g, k++);
        }
    p->n_pred = ARM_MAX_HORIZON + 1;
    for (int l = 0; l < p->n_pred; l++)
        for (int j = 0; j < 2; j++) p->human_pred[l][j] = wire_value(&g, k++);
    p->n_targets = 2;
    p->target_agent[0] = 0;
    p->target_step[0] = 3;
    p->target_agent[1] = ARM_AGENT_NONE;
    p->target_step[1] = -1;
    p->status = ARM_PLAN_OPTIMAL;
    p->guarantee = ARM_GUARANTEE_CONTINUOUS;
    /* diagnostics: not checked by the receivers, so anything, NaN payloads included */
    p->objective = -0.0;
    p->best_bound = -DBL_MAX;
    p->gap = double_of(0x7ff4000000000abcull); /* a signalling NaN with a payload */
    p->predict_ms = INFINITY;
    p->build_ms = double_of(0xfff8000000000001ull); /* a negative quiet NaN */
    p->solve_ms = DBL_TRUE_MIN;
    p->nodes = 123456;
}

/* Encode as armchair-planner's publish_plan does; returns the length. */
static int publish(const arm_plan_t *p, armchair_plan_t *m, uint8_t *buf, int cap) {
    arm_plan_to_lcm(p, m);
    int len = armchair_plan_t_encode(buf, 0, cap, m);
    assert_true(len > 0);
    assert_int_equal(len, armchair_plan_t_encoded_size(m));
    return len;
}

static void assert_rows_equal(const arm_plan_t *p, const armchair_plan_t *m) {
    for (int i = 0; i < p->n_robots; i++)
        for (int l = 0; l <= p->horizon; l++) {
            for (int j = 0; j < 4; j++)
                assert_same_bits(p->x[i][l][j], m->robot_x[i][l][j], "robot_x", i, l, j);
            if (l < p->horizon)
                for (int j = 0; j < 2; j++)
                    assert_same_bits(p->u[i][l][j], m->robot_u[i][l][j], "robot_u", i, l, j);
        }
    for (int l = 0; l < p->n_pred; l++)
        for (int j = 0; j < 2; j++)
            assert_same_bits(p->human_pred[l][j], m->human_pred_xy[l][j], "human_pred_xy", 0, l, j);
}

static void test_every_double_decodes_bit_for_bit(void **st) {
    (void)st;
    fill_plan(&g_plan, ARM_MAX_ROBOTS);
    int len = publish(&g_plan, &g_msg, g_buf, (int)sizeof g_buf);
    memset(&g_back, 0xa5, sizeof g_back); /* nothing left over from a previous value */
    assert_int_equal(armchair_plan_t_decode(g_buf, 0, len, &g_back), len);
    assert_rows_equal(&g_plan, &g_back);
    assert_true(signbit(g_back.robot_x[0][0][1]) && g_back.robot_x[0][0][1] == 0.0);
    assert_true(fpclassify(g_back.robot_x[0][1][0]) == FP_SUBNORMAL); /* the largest subnormal */
    const double diag_sent[] = { g_plan.objective,  g_plan.best_bound, g_plan.gap,
                                 g_plan.predict_ms, g_plan.build_ms,   g_plan.solve_ms };
    const double diag_got[] = { g_back.objective,  g_back.best_bound, g_back.gap,
                                g_back.predict_ms, g_back.build_ms,   g_back.solve_ms };
    for (int d = 0; d < 6; d++) assert_same_bits(diag_sent[d], diag_got[d], "diagnostic", d, 0, 0);
    assert_true(g_back.mission_id == g_plan.mission_id && g_back.utime == g_plan.utime);
    assert_int_equal(g_back.nodes, 123456);
    /* decoded and encoded again: the same bytes */
    assert_int_equal(armchair_plan_t_encode(g_buf2, 0, (int)sizeof g_buf2, &g_back), len);
    assert_memory_equal(g_buf, g_buf2, (size_t)len);
    armchair_plan_t_decode_cleanup(&g_back);
}

/* Each double is its IEEE 754 bits, most significant byte first, where the type puts it:
 * after the 8-byte fingerprint, utime, mission_id, step, n_robots, horizon. */
static void test_wire_holds_big_endian_ieee_bits(void **st) {
    (void)st;
    fill_plan(&g_plan, 2);
    g_plan.x[0][0][0] = -0.0;
    g_plan.x[0][0][1] = 0.1;
    int len = publish(&g_plan, &g_msg, g_buf, (int)sizeof g_buf);
    const size_t at = 8 + 8 + 8 + 4 + 4 + 4; /* robot_x[0][0][0] */
    assert_true((size_t)len > at + 16);
    static const uint8_t neg_zero[8] = { 0x80, 0, 0, 0, 0, 0, 0, 0 };
    static const uint8_t tenth[8] = { 0x3f, 0xb9, 0x99, 0x99, 0x99, 0x99, 0x99, 0x9a };
    assert_memory_equal(g_buf + at, neg_zero, 8);
    assert_memory_equal(g_buf + at + 8, tenth, 8);
    /* and the decoded message converts to the receivers' plan with the same bits */
    assert_int_equal(armchair_plan_t_decode(g_buf, 0, len, &g_back), len);
    char why[128] = "";
    assert_int_equal(arm_check_plan_msg(&g_back, 2, why, sizeof why), ARM_OK);
    assert_int_equal(arm_plan_from_lcm(&g_back, 2, &g_again, why, sizeof why), ARM_OK);
    assert_true(signbit(g_again.x[0][0][0]));
    for (int i = 0; i < 2; i++)
        for (int l = 0; l <= ARM_MAX_HORIZON; l++)
            for (int j = 0; j < 4; j++)
                assert_same_bits(g_plan.x[i][l][j], g_again.x[i][l][j], "plan.x", i, l, j);
    for (int l = 0; l < g_plan.n_pred; l++)
        assert_same_bits(g_plan.human_pred[l][1], g_again.human_pred[l][1], "plan.pred", 0, l, 1);
    armchair_plan_t_decode_cleanup(&g_back);
}

/* A NaN (any payload, either sign) or an infinity in a row a receiver uses survives the
 * decode bit for bit and is then refused by the check, which names the row. */
static void test_nan_and_inf_in_rows_are_refused_after_an_exact_decode(void **st) {
    (void)st;
    static const uint64_t bad[] = { 0x7ff8000000000000ull, 0xfff8000000000000ull,
                                    0x7ff0000000000001ull, 0x7ff0000000000000ull,
                                    0xfff0000000000000ull };
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++)
        for (int where = 0; where < 3; where++) {
            fill_plan(&g_plan, 2);
            const char *want;
            double *slot;
            if (where == 0) {
                slot = &g_plan.x[1][7][2];
                want = "robot 2 state 7 not finite or absurd";
            } else if (where == 1) {
                slot = &g_plan.u[0][39][1];
                want = "robot 1 input 39 not finite or absurd";
            } else {
                slot = &g_plan.human_pred[40][0];
                want = "prediction 40 not finite or absurd";
            }
            *slot = double_of(bad[b]);
            int len = publish(&g_plan, &g_msg, g_buf, (int)sizeof g_buf);
            assert_int_equal(armchair_plan_t_decode(g_buf, 0, len, &g_back), len);
            const double got = where == 0   ? g_back.robot_x[1][7][2]
                               : where == 1 ? g_back.robot_u[0][39][1]
                                            : g_back.human_pred_xy[40][0];
            assert_same_bits(*slot, got, "bad value", (int)b, where, 0);
            char why[128] = "";
            assert_int_equal(arm_check_plan_msg(&g_back, 2, why, sizeof why), ARM_ERR_INVALID);
            assert_string_equal(why, want);
            assert_int_equal(arm_plan_from_lcm(&g_back, 2, &g_again, NULL, 0), ARM_ERR_INVALID);
            armchair_plan_t_decode_cleanup(&g_back);
        }
}

/* Just beyond ARM_CHECK_MAX_ABS (the next double above 1000) is refused, 1000 itself is not:
 * the check sees the decoded value, not a rounded one. */
static void test_the_bound_is_exact_after_decode(void **st) {
    (void)st;
    fill_plan(&g_plan, 1);
    g_plan.x[0][3][1] = ARM_CHECK_MAX_ABS;
    int len = publish(&g_plan, &g_msg, g_buf, (int)sizeof g_buf);
    assert_int_equal(armchair_plan_t_decode(g_buf, 0, len, &g_back), len);
    assert_int_equal(arm_check_plan_msg(&g_back, 1, NULL, 0), ARM_OK);
    armchair_plan_t_decode_cleanup(&g_back);
    g_plan.x[0][3][1] = nextafter(ARM_CHECK_MAX_ABS, INFINITY);
    len = publish(&g_plan, &g_msg, g_buf, (int)sizeof g_buf);
    assert_int_equal(armchair_plan_t_decode(g_buf, 0, len, &g_back), len);
    assert_same_bits(g_plan.x[0][3][1], g_back.robot_x[0][3][1], "robot_x", 0, 3, 1);
    char why[128] = "";
    assert_int_equal(arm_check_plan_msg(&g_back, 1, why, sizeof why), ARM_ERR_INVALID);
    assert_string_equal(why, "robot 1 state 3 not finite or absurd");
    armchair_plan_t_decode_cleanup(&g_back);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_double_decodes_bit_for_bit),
        cmocka_unit_test(test_wire_holds_big_endian_ieee_bits),
        cmocka_unit_test(test_nan_and_inf_in_rows_are_refused_after_an_exact_decode),
        cmocka_unit_test(test_the_bound_is_exact_after_decode),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
