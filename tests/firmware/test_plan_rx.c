/* firmware/plan_rx: the streaming PLAN row decoder against lcm-gen's decoder followed by
 * arm_plan_from_lcm (msg/msg_convert.h), on valid plans and on seeded corruptions, fed in pieces. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "core/rng.h"
#include "msg/msg_convert.h"
#include "firmware/plan_rx.h"

static armchair_plan_t g_msg, g_dec;
static arm_plan_t g_ref;
static uint8_t g_buf[ARM_PLAN_WIRE_BYTES + 64];
static arm_plan_rx_t g_rx;

static void random_plan(arm_rng_t *g, armchair_plan_t *m) {
    memset(m, 0, sizeof *m);
    m->utime = (int64_t)arm_rng_uniform_int(g, 40) * 1000000;
    m->mission_id = (int64_t)arm_rng_next(g);
    m->step = (int32_t)(m->utime / 1000000);
    m->n_robots = 1 + (int32_t)arm_rng_uniform_int(g, ARM_MAX_ROBOTS);
    m->horizon = (int32_t)arm_rng_uniform_int(g, ARM_MAX_HORIZON + 1);
    for (int i = 0; i < ARM_MAX_ROBOTS; i++)
        for (int l = 0; l <= ARM_MAX_HORIZON; l++)
            for (int j = 0; j < 4; j++) {
                m->robot_x[i][l][j] = 7.0 * arm_rng_uniform01(g);
                if (l < ARM_MAX_HORIZON && j < 2)
                    m->robot_u[i][l][j] = 10.0 * arm_rng_uniform01(g) - 5.0;
            }
    m->n_pred = (int32_t)arm_rng_uniform_int(g, ARM_MAX_HORIZON + 2);
    for (int l = 0; l <= ARM_MAX_HORIZON; l++) {
        m->human_pred_xy[l][0] = 0.5 + (double)arm_rng_uniform_int(g, 7);
        m->human_pred_xy[l][1] = 0.5 + (double)arm_rng_uniform_int(g, 7);
    }
    m->n_targets = (int32_t)arm_rng_uniform_int(g, ARM_MAX_TARGETS + 1);
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        m->target_agent[e] = (int8_t)((int)arm_rng_uniform_int(g, (uint32_t)m->n_robots + 2) - 1);
        m->target_step[e] = (int8_t)((int)arm_rng_uniform_int(g, 43) - 1);
    }
    m->status = (int32_t)arm_rng_uniform_int(g, 6);
    m->objective = -3.0;
    m->nodes = 17;
    /* NONE..CONTINUOUS, and one out of range on either side */
    m->guarantee =
        (int8_t)((int)arm_rng_uniform_int(g, ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 3) - 1);
}

/* Decode buf[0..len) both ways and compare the verdicts and, when valid, robot id's row. */
static void compare(arm_rng_t *g, const uint8_t *buf, int len, int robot_id, int *n_ok) {
    int want;
    if (armchair_plan_t_decode(buf, 0, len, &g_dec) < 0)
        want = ARM_ERR_FORMAT;
    else
        want = arm_plan_from_lcm(&g_dec, 0, &g_ref, NULL, 0);
    assert_int_equal(arm_plan_rx_begin(&g_rx, robot_id), ARM_OK);
    for (int k = 0; k < len;) {
        int piece = 1 + (int)arm_rng_uniform_int(g, 700);
        if (piece > len - k) piece = len - k;
        arm_plan_rx_feed(&g_rx, buf + k, (size_t)piece);
        k += piece;
    }
    int got = arm_plan_rx_end(&g_rx);
    assert_int_equal(got, want);
    if (got != ARM_OK) return;
    (*n_ok)++;
    const arm_ctrl_traj_t *t = &g_rx.row.traj;
    assert_true(t->t0_us == g_ref.utime && t->mission_id == g_ref.mission_id);
    assert_int_equal(t->step, g_ref.step);
    assert_int_equal(t->horizon, g_ref.horizon);
    assert_int_equal(t->status, (int)g_ref.status);
    assert_int_equal(g_rx.row.n_robots, g_ref.n_robots);
    assert_int_equal(g_rx.row.guarantee, (int)g_ref.guarantee);
    if (robot_id <= g_ref.n_robots) {
        const int i = robot_id - 1, n = g_ref.horizon;
        assert_memory_equal(t->x, g_ref.x[i], sizeof(double) * 4 * (size_t)(n + 1));
        assert_memory_equal(t->u, g_ref.u[i], sizeof(double) * 2 * (size_t)n);
    }
}

static void test_wire_size_is_the_encoded_size(void **st) {
    (void)st;
    memset(&g_msg, 0, sizeof g_msg);
    assert_int_equal(armchair_plan_t_encoded_size(&g_msg), ARM_PLAN_WIRE_BYTES);
}

static void test_valid_plans_give_the_generated_decoders_row(void **st) {
    (void)st;
    arm_rng_t g;
    arm_rng_init(&g, 16);
    int ok = 0;
    for (int trial = 0; trial < 40; trial++) {
        random_plan(&g, &g_msg);
        g_msg.status = ARMCHAIR_PLAN_T_STATUS_OPTIMAL;
        g_msg.n_pred = 3;
        g_msg.n_targets = 0;
        g_msg.guarantee = (int8_t)(trial % (ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 1));
        int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_msg);
        assert_int_equal(len, ARM_PLAN_WIRE_BYTES);
        compare(&g, g_buf, len, 1 + trial % ARM_MAX_ROBOTS, &ok);
    }
    assert_int_equal(ok, 40);
}

/* Random plans (some with out-of-range targets, predictions, statuses), then flipped bytes,
 * NaNs in chosen places, truncations, a wrong fingerprint, trailing bytes: the verdicts
 * agree with the generated decoder's and the conversion's, code for code. */
static void test_corruptions_give_the_same_verdicts(void **st) {
    (void)st;
    arm_rng_t g;
    arm_rng_init(&g, 1616);
    int ok = 0;
    for (int trial = 0; trial < 400; trial++) {
        random_plan(&g, &g_msg);
        if (arm_rng_uniform_int(&g, 4) == 0) {
            int i = (int)arm_rng_uniform_int(&g, ARM_MAX_ROBOTS);
            int l = (int)arm_rng_uniform_int(&g, ARM_MAX_HORIZON + 1);
            g_msg.robot_x[i][l][arm_rng_uniform_int(&g, 4)] = NAN;
        }
        if (arm_rng_uniform_int(&g, 6) == 0)
            g_msg.human_pred_xy[arm_rng_uniform_int(&g, ARM_MAX_HORIZON + 1)][1] = INFINITY;
        if (arm_rng_uniform_int(&g, 8) == 0) g_msg.utime = -1;
        int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_msg);
        assert_int_equal(len, ARM_PLAN_WIRE_BYTES);
        switch (arm_rng_uniform_int(&g, 5)) {
        case 0: /* flipped bytes anywhere, the header's counts included */
            for (int k = 0; k < 3; k++)
                g_buf[arm_rng_uniform_int(&g, (uint32_t)len)] ^=
                    (uint8_t)(1 + arm_rng_uniform_int(&g, 255));
            break;
        case 1: /* truncated */ len = (int)arm_rng_uniform_int(&g, (uint32_t)len); break;
        case 2: /* trailing bytes */
            memset(g_buf + len, 0xAB, 17);
            len += 17;
            break;
        case 3: /* a header count out of its range */
            g_buf[8 + 8 + 8 + 4 + 3] = (uint8_t)arm_rng_next(&g);
            break;
        default: break;
        }
        compare(&g, g_buf, len, 1 + (int)arm_rng_uniform_int(&g, ARM_MAX_ROBOTS), &ok);
    }
    assert_true(ok > 20 && ok < 380); /* both verdicts were exercised */
    g_buf[0] ^= 1;                    /* the fingerprint */
    assert_int_equal(arm_plan_rx_begin(&g_rx, 1), ARM_OK);
    arm_plan_rx_feed(&g_rx, g_buf, ARM_PLAN_WIRE_BYTES);
    assert_int_equal(arm_plan_rx_end(&g_rx), ARM_ERR_FORMAT);
}

/* The guarantee (the last field on the wire) out of range is ARM_ERR_RANGE both ways, and it
 * ranks with the status: before a non-finite state (ARM_ERR_INVALID). */
static void test_guarantee_out_of_range_is_a_range_error(void **st) {
    (void)st;
    arm_rng_t g;
    arm_rng_init(&g, 17);
    int ok = 0;
    const int8_t bad[] = { -1, ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 1, INT8_MIN, INT8_MAX };
    for (size_t k = 0; k < sizeof bad; k++) {
        random_plan(&g, &g_msg);
        g_msg.status = ARMCHAIR_PLAN_T_STATUS_FEASIBLE;
        g_msg.n_pred = 3;
        g_msg.n_targets = 0;
        g_msg.guarantee = bad[k];
        if (k % 2 == 1) g_msg.robot_x[0][0][0] = NAN;
        int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_msg);
        compare(&g, g_buf, len, 1, &ok);
        assert_int_equal(arm_plan_rx_end(&g_rx), ARM_ERR_RANGE);
    }
    assert_int_equal(ok, 0);
    random_plan(&g, &g_msg);
    g_msg.status = ARMCHAIR_PLAN_T_STATUS_FEASIBLE;
    g_msg.n_pred = 3;
    g_msg.n_targets = 0;
    g_msg.guarantee = ARMCHAIR_PLAN_T_GUARANTEE_SAMPLES;
    int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_msg);
    compare(&g, g_buf, len, 1, &ok);
    assert_int_equal(ok, 1);
    assert_int_equal(g_rx.row.guarantee, ARM_GUARANTEE_SAMPLES);
}

static void test_begin_checks_the_robot_id(void **st) {
    (void)st;
    assert_int_equal(arm_plan_rx_begin(&g_rx, 0), ARM_ERR_RANGE);
    assert_int_equal(arm_plan_rx_begin(&g_rx, ARM_MAX_ROBOTS + 1), ARM_ERR_RANGE);
    assert_int_equal(arm_plan_rx_begin(NULL, 1), ARM_ERR_INVALID);
    assert_true(sizeof(arm_plan_rx_t) < 2300); /* a row, not the message */
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wire_size_is_the_encoded_size),
        cmocka_unit_test(test_valid_plans_give_the_generated_decoders_row),
        cmocka_unit_test(test_corruptions_give_the_same_verdicts),
        cmocka_unit_test(test_guarantee_out_of_range_is_a_range_error),
        cmocka_unit_test(test_begin_checks_the_robot_id),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
