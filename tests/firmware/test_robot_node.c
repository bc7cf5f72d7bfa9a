/* firmware/robot_node: one command per state, rejection counting, missions, LCM memq. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "firmware/robot_node.h"

#define MISSION_A 1001
#define MISSION_B 2002

static arm_node_t g_node;
static armchair_plan_t g_plan_msg;
static uint8_t g_buf[65536];

/* A two-robot plan at rest at the given start time, horizon 3. */
static int encode_plan(int64_t mission, int64_t t0_us, double x_robot2) {
    memset(&g_plan_msg, 0, sizeof(g_plan_msg));
    g_plan_msg.utime = t0_us;
    g_plan_msg.mission_id = mission;
    g_plan_msg.step = (int32_t)(t0_us / 1000000);
    g_plan_msg.n_robots = 2;
    g_plan_msg.horizon = 3;
    for (int i = 0; i < 2; i++)
        for (int l = 0; l <= 3; l++) {
            g_plan_msg.robot_x[i][l][0] = i == 1 ? x_robot2 : 1.5;
            g_plan_msg.robot_x[i][l][2] = 2.5;
        }
    g_plan_msg.n_pred = 1;
    g_plan_msg.human_pred_xy[0][0] = 0.5;
    g_plan_msg.human_pred_xy[0][1] = 0.5;
    g_plan_msg.status = ARMCHAIR_PLAN_T_STATUS_OPTIMAL;
    int n = armchair_plan_t_encode(g_buf, 0, sizeof(g_buf), &g_plan_msg);
    assert_true(n > 0);
    return n;
}

static int encode_state(int64_t mission, int robot_id, int64_t utime, const double x[4]) {
    armchair_robot_state_t m;
    memset(&m, 0, sizeof(m));
    m.utime = utime;
    m.mission_id = mission;
    m.robot_id = robot_id;
    m.step = (int32_t)(utime / 1000000);
    m.substep = (int32_t)((utime % 1000000) / 100000);
    memcpy(m.x, x, sizeof(m.x));
    int n = armchair_robot_state_t_encode(g_buf, 0, sizeof(g_buf), &m);
    assert_true(n > 0);
    return n;
}

static void decode_cmd(armchair_robot_cmd_t *c) {
    assert_true(armchair_robot_cmd_t_decode(g_node.core.cmd_buf, 0, g_node.core.cmd_len, c) > 0);
}

static void test_init_and_channels(void **st) {
    (void)st;
    assert_int_equal(arm_node_init(&g_node, NULL, 0, NULL), ARM_ERR_RANGE);
    assert_int_equal(arm_node_init(&g_node, NULL, 7, NULL), ARM_OK);
    assert_string_equal(g_node.chan_state, "ROBOT_STATE_7");
    assert_string_equal(g_node.chan_cmd, "ROBOT_CMD_7");
    arm_node_cleanup(&g_node);
    arm_node_cleanup(&g_node);
    arm_node_cleanup(NULL);
}

/* The first plan of a mission arrives before its first robot state (lockstep order). */
static void test_one_command_per_state_and_pending_first_plan(void **st) {
    (void)st;
    assert_int_equal(arm_node_init(&g_node, NULL, 2, NULL), ARM_OK);
    g_node.log = NULL;
    int n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.has_pending);
    assert_false(g_node.core.ctrl.has_plan);

    const double x[4] = { 3.5, 0.0, 2.5, 0.0 };
    for (int s = 0; s < 10; s++) {
        const int64_t t = s * 100000;
        n = encode_state(MISSION_A, 2, t, x);
        const int64_t before = g_node.core.stats.cmds;
        assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
        assert_true(g_node.core.stats.cmds == before + 1);
        armchair_robot_cmd_t c;
        decode_cmd(&c);
        assert_true(c.utime == t);
        assert_true(c.mission_id == MISSION_A);
        assert_int_equal(c.robot_id, 2);
        assert_int_equal(c.mode, ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING);
        assert_true(c.plan_utime == 0);
        assert_int_equal(c.plan_step, 0);
        assert_true(c.accel_mps2[0] == 0.0 && c.accel_mps2[1] == 0.0);
        assert_int_equal(c.rejected_msgs, 0);
    }
    assert_false(g_node.core.has_pending);
    assert_true(g_node.core.stats.missions == 1);
    assert_true(g_node.core.stats.plans_applied == 1);
    arm_node_cleanup(&g_node);
}

/* Real-time order: the state of substep (1, 0) is answered on plan 0; plan 1 comes after
 * it and acts at once: that state is answered again on plan 1 (same utime, plan_utime of
 * plan 1). In lockstep order (plan 2 before the states of step 2) nothing extra goes out. */
static void test_late_plan_acts_on_the_latest_state(void **st) {
    (void)st;
    assert_int_equal(arm_node_init(&g_node, NULL, 2, NULL), ARM_OK);
    g_node.log = NULL;
    int n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    const double x[4] = { 3.5, 0.0, 2.5, 0.0 };
    for (int s = 0; s <= 10; s++) { /* step 0, then substep (1, 0) */
        n = encode_state(MISSION_A, 2, s * 100000, x);
        assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    }
    armchair_robot_cmd_t c;
    decode_cmd(&c);
    assert_true(c.utime == 1000000 && c.plan_utime == 0); /* on the old plan */
    int64_t cmds = g_node.core.stats.cmds;
    n = encode_plan(MISSION_A, 1000000, 4.0); /* robot 2 is to be at x = 4.0 */
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.stats.cmds == cmds + 1);
    assert_true(g_node.core.stats.plan_cmds == 1);
    decode_cmd(&c);
    assert_true(c.utime == 1000000 && c.plan_utime == 1000000);
    assert_int_equal(c.plan_step, 0);
    assert_true(c.accel_mps2[0] > 0.0); /* towards the new plan's x = 4.0 */
    /* lockstep order: plan 2 before the states of step 2 */
    n = encode_state(MISSION_A, 2, 1900000, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    cmds = g_node.core.stats.cmds;
    n = encode_plan(MISSION_A, 2000000, 4.0);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.stats.cmds == cmds);
    assert_true(g_node.core.stats.plan_cmds == 1);
    arm_node_cleanup(&g_node);
}

static void test_garbage_and_foreign_messages_are_counted(void **st) {
    (void)st;
    assert_int_equal(arm_node_init(&g_node, NULL, 1, NULL), ARM_OK);
    g_node.log = NULL;
    const uint8_t junk[13] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13 };
    assert_int_equal(arm_node_on_plan_bytes(&g_node, junk, sizeof(junk)), ARM_ERR_FORMAT);
    assert_int_equal(arm_node_on_state_bytes(&g_node, junk, sizeof(junk)), ARM_ERR_FORMAT);
    assert_int_equal(arm_node_on_state_bytes(&g_node, junk, 0), ARM_ERR_FORMAT);
    /* A robot state encoded as a plan (wrong fingerprint) and a truncated plan. */
    const double x[4] = { 1.5, 0.0, 2.5, 0.0 };
    int n = encode_state(MISSION_A, 1, 0, x);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_FORMAT);
    n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n - 8), ARM_ERR_FORMAT);
    assert_true(g_node.core.stats.cmds == 0);
    assert_true(g_node.core.stats.garbage == 5);

    /* A state on our channel for robot 2: no answer, counted. */
    n = encode_state(MISSION_A, 2, 0, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_MISMATCH);
    assert_true(g_node.core.stats.cmds == 0);

    /* A plan that decodes but is invalid (NaN in robot 1's row). */
    n = encode_plan(MISSION_A, 0, 3.5);
    g_plan_msg.robot_x[0][1][0] = NAN;
    n = armchair_plan_t_encode(g_buf, 0, sizeof(g_buf), &g_plan_msg);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_INVALID);

    /* The next answered state reports all seven. */
    n = encode_state(MISSION_A, 1, 0, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    armchair_robot_cmd_t c;
    decode_cmd(&c);
    assert_int_equal(c.rejected_msgs, 7);
    assert_int_equal(c.mode, ARMCHAIR_ROBOT_CMD_T_MODE_HOLDING);
    assert_true(c.plan_utime == -1);

    /* An invalid state value is still answered (lockstep), braking with zero input. */
    const double bad[4] = { 1.5, NAN, 2.5, 0.0 };
    n = encode_state(MISSION_A, 1, 100000, bad);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_INVALID);
    decode_cmd(&c);
    assert_true(c.utime == 100000);
    assert_int_equal(c.mode, ARMCHAIR_ROBOT_CMD_T_MODE_BRAKING);
    assert_true(c.accel_mps2[0] == 0.0 && c.accel_mps2[1] == 0.0);
    assert_int_equal(c.rejected_msgs, 8);
    assert_true(g_node.core.stats.cmds == 2);
    arm_node_cleanup(&g_node);
}

static void test_new_mission_resets(void **st) {
    (void)st;
    assert_int_equal(arm_node_init(&g_node, NULL, 1, NULL), ARM_OK);
    g_node.log = NULL;
    const double x[4] = { 1.5, 0.0, 2.5, 0.0 };
    int n = encode_state(MISSION_A, 1, 0, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.ctrl.has_plan);
    n = encode_state(MISSION_A, 1, 100000, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_int_equal(g_node.core.cmd.mode, ARM_CTRL_MODE_TRACKING);

    /* Mission B starts with a state: plan of A dropped, holding; utime starts over. */
    n = encode_state(MISSION_B, 1, 0, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_false(g_node.core.ctrl.has_plan);
    assert_int_equal(g_node.core.cmd.mode, ARM_CTRL_MODE_HOLDING);
    armchair_robot_cmd_t c;
    decode_cmd(&c);
    assert_true(c.mission_id == MISSION_B);
    /* A late plan of A: parked, then dropped (counted) when B's plan replaces it. */
    n = encode_plan(MISSION_A, 1000000, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.has_pending);
    n = encode_plan(MISSION_B, 0, 3.5);
    assert_int_equal(arm_node_on_plan_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.ctrl.has_plan);
    assert_true(g_node.core.has_pending); /* A's plan still parked */
    /* A third mission C adopts nothing from A. */
    n = encode_state(3003, 1, 0, x);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_false(g_node.core.has_pending);
    assert_false(g_node.core.ctrl.has_plan);
    decode_cmd(&c);
    assert_int_equal(c.rejected_msgs, 1);
    assert_true(g_node.core.stats.missions == 3);
    arm_node_cleanup(&g_node);
}

/* ---------------------------------------------------------------- over LCM (memq) */

typedef struct cmd_log {
    int n;
    armchair_robot_cmd_t last;
} cmd_log_t;

static void on_cmd(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    (void)channel;
    cmd_log_t *log = user;
    assert_true(armchair_robot_cmd_t_decode(rbuf->data, 0, (int)rbuf->data_size, &log->last) > 0);
    log->n++;
}

static void drain(lcm_t *lcm) {
    for (int i = 0; i < 100 && lcm_handle_timeout(lcm, 10) > 0; i++)
        ;
}

static void test_round_trip_over_memq(void **st) {
    (void)st;
    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    assert_int_equal(arm_node_init(&g_node, lcm, 1, NULL), ARM_OK);
    g_node.log = NULL;
    cmd_log_t log;
    memset(&log, 0, sizeof(log));
    lcm_subscription_t *sub = lcm_subscribe(lcm, "ROBOT_CMD_1", on_cmd, &log);
    assert_non_null(sub);

    int n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(lcm_publish(lcm, ARM_CHAN_PLAN, g_buf, (unsigned)n), 0);
    const double x[4] = { 1.0, 0.0, 2.5, 0.0 }; /* 0.5 m behind in x */
    for (int s = 0; s < 5; s++) {
        n = encode_state(MISSION_A, 1, s * 100000, x);
        assert_int_equal(lcm_publish(lcm, "ROBOT_STATE_1", g_buf, (unsigned)n), 0);
        drain(lcm);
        assert_int_equal(log.n, s + 1);
        assert_true(log.last.utime == s * 100000);
    }
    assert_true(log.last.mission_id == MISSION_A);
    assert_int_equal(log.last.mode, ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING);
    assert_true(log.last.accel_mps2[0] > 0.0); /* pulls toward the plan */
    /* Another robot's channel is not ours. */
    n = encode_state(MISSION_A, 2, 600000, x);
    assert_int_equal(lcm_publish(lcm, "ROBOT_STATE_2", g_buf, (unsigned)n), 0);
    drain(lcm);
    assert_int_equal(log.n, 5);

    lcm_unsubscribe(lcm, sub);
    arm_node_cleanup(&g_node);
    lcm_destroy(lcm);
}

/* ---------------------------------------------------------------- signed (msg/msg_auth.h) */

typedef struct signed_log {
    arm_msg_auth_t *sim; /* verifies the node's commands as the sim does */
    int n, refused;
    armchair_robot_cmd_t last;
} signed_log_t;

static void on_signed_cmd(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    signed_log_t *log = user;
    size_t plen = 0;
    if (arm_msg_auth_recv(log->sim, channel, rbuf->data, rbuf->data_size, &plen, NULL) !=
        ARM_AUTH_OK) {
        log->refused++;
        return;
    }
    assert_true(armchair_robot_cmd_t_decode(rbuf->data, 0, (int)plen, &log->last) > 0);
    log->n++;
}

static void endpoint(arm_msg_auth_t *a, const char *key_path, int sender) {
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    s.key_path = key_path;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_msg_auth_init(a, &s, sender, err, sizeof err), ARM_OK);
}

static void test_signed_node_obeys_only_signed_fresh_messages(void **st) {
    (void)st;
    static arm_msg_auth_t sim, planner, robot;
    static uint8_t sent[65536 + ARM_AUTH_TRAILER_BYTES];
    char path[] = "/tmp/arm_test_node_keyXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *hex = "0f0e0d0c0b0a09080706050403020100f0e0d0c0b0a090807060504030201000\n";
    assert_int_equal(write(fd, hex, strlen(hex)), (ssize_t)strlen(hex));
    close(fd);
    assert_int_equal(chmod(path, 0600), 0);
    endpoint(&sim, path, ARM_AUTH_SENDER_SIM);
    endpoint(&planner, path, ARM_AUTH_SENDER_PLANNER);
    endpoint(&robot, path, ARM_AUTH_SENDER_ROBOT(1));
    unlink(path);

    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    assert_int_equal(arm_node_init(&g_node, lcm, 1, NULL), ARM_OK);
    g_node.log = NULL;
    g_node.auth = &robot;
    signed_log_t log;
    memset(&log, 0, sizeof(log));
    log.sim = &sim;
    lcm_subscription_t *sub = lcm_subscribe(lcm, "ROBOT_CMD_1", on_signed_cmd, &log);
    assert_non_null(sub);
    const double x[4] = { 1.0, 0.0, 2.5, 0.0 };

    /* an unsigned plan and a plan signed with another key: refused, nothing applied */
    int n = encode_plan(MISSION_A, 0, 3.5);
    assert_int_equal(lcm_publish(lcm, ARM_CHAN_PLAN, g_buf, (unsigned)n), 0);
    arm_auth_key_t other;
    memset(&other, 7, sizeof other);
    arm_auth_signer_t forger;
    arm_auth_signer_init(&forger, &other, ARM_AUTH_SENDER_PLANNER);
    int m =
        arm_auth_sign(&forger, ARM_CHAN_PLAN, g_buf, (size_t)n, sizeof g_buf, arm_auth_wall_us());
    assert_int_equal(lcm_publish(lcm, ARM_CHAN_PLAN, g_buf, (unsigned)m), 0);
    drain(lcm);
    assert_int_equal(g_node.auth_refused, 2);
    assert_int_equal(robot.verifier.counts[ARM_AUTH_MISSING], 1);
    assert_int_equal(robot.verifier.counts[ARM_AUTH_BAD_MAC], 1);
    assert_int_equal(g_node.core.stats.plans_applied + g_node.core.has_pending, 0);

    /* the planner's signed plan, then signed states: answered by signed commands */
    n = encode_plan(MISSION_A, 0, 3.5);
    m = arm_msg_auth_seal(&planner, ARM_CHAN_PLAN, g_buf, (size_t)n, sizeof g_buf);
    assert_int_equal(lcm_publish(lcm, ARM_CHAN_PLAN, g_buf, (unsigned)m), 0);
    n = encode_state(MISSION_A, 1, 0, x);
    m = arm_msg_auth_seal(&sim, "ROBOT_STATE_1", g_buf, (size_t)n, sizeof g_buf);
    memcpy(sent, g_buf, (size_t)m);
    assert_int_equal(lcm_publish(lcm, "ROBOT_STATE_1", g_buf, (unsigned)m), 0);
    drain(lcm);
    assert_int_equal(log.n, 1);
    assert_int_equal(log.refused, 0);
    assert_int_equal(g_node.core.stats.plans_applied, 1);
    assert_int_equal(log.last.mode, ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING);

    /* the same signed bytes again (a replay): refused, not answered */
    assert_int_equal(lcm_publish(lcm, "ROBOT_STATE_1", sent, (unsigned)m), 0);
    drain(lcm);
    assert_int_equal(log.n, 1);
    assert_int_equal(robot.verifier.counts[ARM_AUTH_REPLAYED], 1);

    /* the sim asking again (the same state, a new counter): a repeat, answered again */
    n = encode_state(MISSION_A, 1, 0, x);
    m = arm_msg_auth_seal(&sim, "ROBOT_STATE_1", g_buf, (size_t)n, sizeof g_buf);
    assert_int_equal(lcm_publish(lcm, "ROBOT_STATE_1", g_buf, (unsigned)m), 0);
    drain(lcm);
    assert_int_equal(g_node.core.stats.repeats, 1);
    assert_int_equal(log.n, 2);
    assert_int_equal(log.refused, 0);            /* the repeated command is sealed again */
    assert_int_equal(log.last.rejected_msgs, 2); /* the first answer's bytes: missing, bad_mac */

    lcm_unsubscribe(lcm, sub);
    arm_node_cleanup(&g_node);
    lcm_destroy(lcm);
    arm_msg_auth_destroy(&sim);
    arm_msg_auth_destroy(&planner);
    arm_msg_auth_destroy(&robot);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init_and_channels),
        cmocka_unit_test(test_one_command_per_state_and_pending_first_plan),
        cmocka_unit_test(test_late_plan_acts_on_the_latest_state),
        cmocka_unit_test(test_garbage_and_foreign_messages_are_counted),
        cmocka_unit_test(test_new_mission_resets),
        cmocka_unit_test(test_round_trip_over_memq),
        cmocka_unit_test(test_signed_node_obeys_only_signed_fresh_messages),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
