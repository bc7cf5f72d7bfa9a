/* firmware/fw_node: the transport-free node logic (the code the M4 image runs): its state
 * rule against msg/msg_check.h's, a plan fed in pieces against the plan fed whole, the
 * footprint, the events. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "core/rng.h"
#include "firmware/fw_node.h"
#include "msg/msg_check.h"

static arm_fw_node_t g_a, g_b;
static armchair_plan_t g_plan;
static uint8_t g_buf[ARM_PLAN_WIRE_BYTES + 16];

static int encode_state(const armchair_robot_state_t *m, uint8_t *buf, int cap) {
    int n = armchair_robot_state_t_encode(buf, 0, cap, m);
    assert_true(n > 0);
    return n;
}

/* Seeded states, many of them bad in one field: the node answers braking (ARM_ERR_INVALID)
 * exactly when arm_check_robot_state_msg rejects the values, and ignores other robots'. */
static void test_state_rule_is_msg_checks(void **st) {
    (void)st;
    arm_rng_t g;
    arm_rng_init(&g, 99);
    int invalid = 0, valid = 0;
    for (int k = 0; k < 600; k++) {
        assert_int_equal(arm_fw_init(&g_a, 2, NULL), ARM_OK);
        armchair_robot_state_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = 7;
        m.robot_id = arm_rng_uniform_int(&g, 8) == 0 ? 3 : 2;
        m.step = (int32_t)arm_rng_uniform_int(&g, 5);
        m.substep = (int32_t)arm_rng_uniform_int(&g, 10);
        m.utime = (int64_t)m.step * 1000000 + m.substep * 100000;
        for (int j = 0; j < 4; j++) m.x[j] = 6.0 * arm_rng_uniform01(&g);
        switch (arm_rng_uniform_int(&g, 8)) {
        case 0: m.x[arm_rng_uniform_int(&g, 4)] = NAN; break;
        case 1: m.x[arm_rng_uniform_int(&g, 4)] = 1e3 * (1.0 + arm_rng_uniform01(&g)); break;
        case 2: m.step = ARM_CHECK_MAX_STEP + 1; break;
        case 3: m.substep = ARM_CHECK_MAX_SUBSTEPS; break;
        case 4: m.utime = -5; break;
        case 5: m.x[0] = -1e3; break; /* on the bound: valid */
        default: break;
        }
        const int chk = arm_check_robot_state_msg(&m, 2, NULL, 0);
        uint8_t b[128];
        const int len = encode_state(&m, b, sizeof b);
        const int rc = arm_fw_on_state_bytes(&g_a, b, (size_t)len);
        if (chk == ARM_ERR_MISMATCH) {
            assert_int_equal(rc, ARM_ERR_MISMATCH);
        } else if (chk != ARM_OK) {
            assert_int_equal(rc, ARM_ERR_INVALID);
            assert_int_equal(g_a.cmd.mode, ARM_CTRL_MODE_BRAKING);
            invalid++;
        } else {
            assert_true(rc == ARM_OK || rc == ARM_ERR_STATE); /* STATE: out of context */
            valid++;
        }
    }
    assert_true(invalid > 100 && valid > 100);
}

/* A PLAN fed byte by byte or in odd pieces gives the node the same row as fed whole. */
static void test_plan_in_pieces_equals_the_plan_whole(void **st) {
    (void)st;
    memset(&g_plan, 0, sizeof g_plan);
    g_plan.mission_id = 3;
    g_plan.n_robots = 3;
    g_plan.horizon = 7;
    for (int i = 0; i < 3; i++)
        for (int l = 0; l <= 7; l++) {
            g_plan.robot_x[i][l][0] = 1.0 + 0.1 * l + i;
            g_plan.robot_x[i][l][2] = 2.0 - 0.05 * l;
            if (l < 7) g_plan.robot_u[i][l][1] = 0.3 * i - 0.01 * l;
        }
    g_plan.status = ARMCHAIR_PLAN_T_STATUS_FEASIBLE;
    const int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_plan);
    assert_int_equal(len, ARM_PLAN_WIRE_BYTES);
    assert_int_equal(arm_fw_init(&g_a, 3, NULL), ARM_OK);
    assert_int_equal(arm_fw_init(&g_b, 3, NULL), ARM_OK);
    assert_int_equal(arm_fw_on_plan_bytes(&g_a, g_buf, (size_t)len), ARM_OK);
    arm_fw_plan_begin(&g_b);
    for (int k = 0, piece = 1; k < len; k += piece, piece = piece % 13 + 1)
        arm_fw_plan_feed(&g_b, g_buf + k, (size_t)(len - k < piece ? len - k : piece));
    assert_int_equal(arm_fw_plan_end(&g_b), ARM_OK);
    /* no mission yet: both keep the plan pending */
    assert_true(g_a.has_pending && g_b.has_pending);
    assert_memory_equal(&g_a.pending, &g_b.pending, sizeof g_a.pending);
    assert_true(g_a.pending.traj.x[7][0] == g_plan.robot_x[2][7][0]);
    /* a plan that stops half-way (a frame lost on the wire) and begins again is not used */
    arm_fw_plan_begin(&g_b);
    arm_fw_plan_feed(&g_b, g_buf, 5000);
    arm_fw_plan_begin(&g_b);
    arm_fw_plan_feed(&g_b, g_buf, (size_t)len);
    assert_int_equal(arm_fw_plan_end(&g_b), ARM_OK);
    assert_int_equal(g_b.stats.plans_rejected, 1); /* the first pending was superseded */
}

typedef struct events {
    int n;
    arm_fw_event_kind_t last;
} events_t;
static void on_event(void *user, const arm_fw_event_t *ev) {
    events_t *e = user;
    e->n++;
    e->last = ev->kind;
}

static void test_rejections_are_counted_and_reported(void **st) {
    (void)st;
    events_t ev = { 0, 0 };
    assert_int_equal(arm_fw_init(&g_a, 1, NULL), ARM_OK);
    g_a.on_event = on_event;
    g_a.event_user = &ev;
    const uint8_t junk[10] = { 1, 2, 3 };
    assert_int_equal(arm_fw_on_plan_bytes(&g_a, junk, sizeof junk), ARM_ERR_FORMAT);
    assert_int_equal(ev.last, ARM_FW_EV_PLAN_UNDECODABLE);
    assert_int_equal(arm_fw_on_state_bytes(&g_a, junk, sizeof junk), ARM_ERR_FORMAT);
    assert_int_equal(ev.last, ARM_FW_EV_STATE_UNDECODABLE);
    assert_int_equal(ev.n, 2);
    assert_int_equal(g_a.stats.garbage, 2);
    assert_int_equal(g_a.ctrl.rejected_total, 2);
    assert_int_equal(g_a.cmd_len, 0); /* nothing answered */
}

static int fw_plan(arm_fw_node_t *n, int64_t utime, int8_t guarantee, int32_t status) {
    memset(&g_plan, 0, sizeof g_plan);
    g_plan.utime = utime;
    g_plan.mission_id = 5;
    g_plan.step = (int32_t)(utime / 1000000);
    g_plan.n_robots = 1;
    g_plan.horizon = 3;
    for (int l = 0; l <= 3; l++) g_plan.robot_x[0][l][0] = 2.0 + 0.5 * l;
    g_plan.status = status;
    g_plan.guarantee = guarantee;
    const int len = armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &g_plan);
    assert_int_equal(len, ARM_PLAN_WIRE_BYTES);
    return arm_fw_on_plan_bytes(n, g_buf, (size_t)len);
}

static int fw_state(arm_fw_node_t *n, int64_t utime) {
    armchair_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.mission_id = 5;
    m.robot_id = 1;
    m.step = (int32_t)(utime / 1000000);
    m.substep = (int32_t)(utime % 1000000 / 100000);
    m.x[0] = 2.0;
    uint8_t b[128];
    const int len = encode_state(&m, b, sizeof b);
    return arm_fw_on_state_bytes(n, b, (size_t)len);
}

/* The core (what the M4 runs) acts at once on a plan that comes after a state of its step:
 * it encodes that state's answer on the new plan and says so (plan_cmd); a plan before its
 * step's states encodes nothing. Applied plans are counted by their guarantee. */
static void test_late_plan_encodes_a_command_at_once(void **st) {
    (void)st;
    assert_int_equal(arm_fw_init(&g_a, 1, NULL), ARM_OK);
    assert_int_equal(fw_state(&g_a, 0), ARM_OK); /* starts mission 5, no plan yet */
    assert_int_equal(
        fw_plan(&g_a, 0, ARMCHAIR_PLAN_T_GUARANTEE_SAMPLES, ARMCHAIR_PLAN_T_STATUS_OPTIMAL),
        ARM_OK);
    assert_true(g_a.plan_cmd);
    armchair_robot_cmd_t c;
    assert_true(armchair_robot_cmd_t_decode(g_a.cmd_buf, 0, g_a.cmd_len, &c) > 0);
    assert_true(c.utime == 0 && c.plan_utime == 0 && c.mission_id == 5);
    assert_int_equal(g_a.stats.plans_samples_only, 1);
    assert_int_equal(fw_state(&g_a, 900000), ARM_OK);
    assert_int_equal(fw_plan(&g_a, 1000000, ARMCHAIR_PLAN_T_GUARANTEE_NONE,
                             ARMCHAIR_PLAN_T_STATUS_FALLBACK_BRAKE),
                     ARM_OK);
    assert_false(g_a.plan_cmd); /* before the states of its step */
    assert_int_equal(g_a.stats.plans_unguaranteed, 1);
    assert_int_equal(
        fw_plan(&g_a, 2000000, ARMCHAIR_PLAN_T_GUARANTEE_NONE, ARMCHAIR_PLAN_T_STATUS_DONE),
        ARM_OK);
    assert_false(g_a.plan_cmd);
    assert_int_equal(g_a.stats.plans_unguaranteed, 1); /* DONE promises nothing to break */
    assert_int_equal(g_a.stats.plans_applied, 3);
}

/* The budget: the node (what the M4 keeps) well under 16 KiB. */
static void test_node_fits_a_small_mcu(void **st) {
    (void)st;
    assert_true(sizeof(arm_fw_node_t) < 8 * 1024);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_state_rule_is_msg_checks),
        cmocka_unit_test(test_plan_in_pieces_equals_the_plan_whole),
        cmocka_unit_test(test_rejections_are_counted_and_reported),
        cmocka_unit_test(test_late_plan_encodes_a_command_at_once),
        cmocka_unit_test(test_node_fits_a_small_mcu),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
