/* msg/msg_check: the checks of decoded LCM messages, good and bad messages of each type,
 * and the wire check of MISSION_SUMMARY's strings. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "msg/msg_check.h"

static void test_robot_cmd(void **state) {
    (void)state;
    char why[160];
    armchair_robot_cmd_t c;
    memset(&c, 0, sizeof c);
    c.robot_id = 2;
    c.utime = 100000;
    c.plan_utime = -1;
    c.plan_step = -1;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_OK);
    c.robot_id = 3;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_ERR_RANGE);
    assert_non_null(strstr(why, "robot id 3"));
    c.robot_id = 1;
    c.accel_mps2[1] = NAN;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_ERR_INVALID);
    c.accel_mps2[1] = 2e3;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_ERR_INVALID);
    c.accel_mps2[1] = 0;
    c.mode = 4;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_ERR_RANGE);
    c.mode = 0;
    c.utime = -5;
    assert_int_equal(arm_check_robot_cmd_msg(&c, 2, why, sizeof why), ARM_ERR_RANGE);
}

static void test_plan(void **state) {
    (void)state;
    char why[160];
    static armchair_plan_t p;
    memset(&p, 0, sizeof p);
    p.n_robots = 2;
    p.horizon = 2;
    p.n_targets = 1;
    p.target_agent[0] = -1;
    p.target_step[0] = -1;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_OK);
    assert_int_equal(arm_check_plan_msg(&p, 3, why, sizeof why), ARM_ERR_CAPACITY);
    p.robot_u[1][1][0] = INFINITY;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_INVALID);
    p.robot_u[1][1][0] = 0;
    p.robot_u[1][2][0] = NAN; /* beyond the horizon: not read */
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_OK);
    p.horizon = 41;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_CAPACITY);
    p.horizon = 2;
    p.target_agent[0] = 3;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_RANGE);
    p.target_agent[0] = 2; /* the human */
    p.status = 6;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_RANGE);
    p.status = ARMCHAIR_PLAN_T_STATUS_OPTIMAL;
    p.guarantee = ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_OK);
    p.guarantee = ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 1;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_RANGE);
    assert_non_null(strstr(why, "guarantee"));
    p.guarantee = -1;
    assert_int_equal(arm_check_plan_msg(&p, 2, why, sizeof why), ARM_ERR_RANGE);
}

static void test_team_state(void **state) {
    (void)state;
    char why[160];
    armchair_team_state_t t;
    memset(&t, 0, sizeof t);
    t.n_robots = 2;
    t.n_targets = 1;
    t.human_c = 3;
    t.human_x_m = 3.5;
    t.target_captured_by[0] = -1;
    t.target_remaining[0] = 1;
    t.robot_alive[0] = t.robot_alive[1] = 1;
    assert_int_equal(arm_check_team_state_msg(&t, 2, 1, why, sizeof why), ARM_OK);
    assert_int_equal(arm_check_team_state_msg(&t, 3, 1, why, sizeof why), ARM_ERR_CAPACITY);
    assert_int_equal(arm_check_team_state_msg(&t, 2, 2, why, sizeof why), ARM_ERR_CAPACITY);
    t.human_r = 7;
    assert_int_equal(arm_check_team_state_msg(&t, 2, 1, why, sizeof why), ARM_ERR_RANGE);
    t.human_r = 0;
    t.robot_x[1][3] = -1e300;
    assert_int_equal(arm_check_team_state_msg(&t, 2, 1, why, sizeof why), ARM_ERR_INVALID);
    t.robot_x[1][3] = 0;
    t.robot_alive[1] = 2;
    assert_int_equal(arm_check_team_state_msg(&t, 2, 1, why, sizeof why), ARM_ERR_RANGE);
    t.robot_alive[1] = 0;
    t.status = 3;
    assert_int_equal(arm_check_team_state_msg(&t, 2, 1, why, sizeof why), ARM_ERR_RANGE);
}

static void test_robot_state(void **state) {
    (void)state;
    char why[160];
    armchair_robot_state_t s;
    memset(&s, 0, sizeof s);
    s.robot_id = 1;
    s.x[0] = 1.5;
    assert_int_equal(arm_check_robot_state_msg(&s, 1, why, sizeof why), ARM_OK);
    assert_int_equal(arm_check_robot_state_msg(&s, 2, why, sizeof why), ARM_ERR_MISMATCH);
    s.x[2] = -1e308; /* fuzz finding F4: finite but absurd */
    assert_int_equal(arm_check_robot_state_msg(&s, 1, why, sizeof why), ARM_ERR_INVALID);
    s.x[2] = 0;
    s.substep = 100;
    assert_int_equal(arm_check_robot_state_msg(&s, 1, why, sizeof why), ARM_ERR_INVALID);

    s.substep = 0;
    s.x[1] = NAN;
    assert_int_equal(arm_check_robot_state_msg(&s, 1, why, sizeof why), ARM_ERR_INVALID);
    s.x[1] = 0;
    s.utime = -1;
    assert_int_equal(arm_check_robot_state_msg(&s, 1, why, sizeof why), ARM_ERR_INVALID);
    assert_int_equal(arm_check_robot_state_msg(NULL, 1, why, sizeof why), ARM_ERR_INVALID);
    /* another robot's state is told apart before anything else is read */
    s.robot_id = 2;
    assert_int_equal(arm_check_robot_state_msg(&s, 1, NULL, 0), ARM_ERR_MISMATCH);
}

/* A summary on the wire: 32 bytes (fingerprint, utime, mission, seed), two strings, the
 * int32 fields. */
static size_t put_summary(uint8_t *b, int32_t len1, const char *s1, size_t n1) {
    size_t pos = 32;
    memset(b, 0, 32);
    b[pos++] = (uint8_t)((uint32_t)len1 >> 24);
    b[pos++] = (uint8_t)((uint32_t)len1 >> 16);
    b[pos++] = (uint8_t)((uint32_t)len1 >> 8);
    b[pos++] = (uint8_t)len1;
    memcpy(b + pos, s1, n1);
    pos += n1;
    const uint8_t two[] = { 0, 0, 0, 2, 'm', 0 };
    memcpy(b + pos, two, sizeof two);
    pos += sizeof two;
    memset(b + pos, 0, 4 * ARM_SUMMARY_WIRE_INTS);
    return pos + 4 * ARM_SUMMARY_WIRE_INTS;
}

static void test_summary_wire(void **state) {
    (void)state;
    uint8_t b[512];
    size_t n = put_summary(b, 4, "env", 4);
    assert_true(arm_check_summary_wire(b, n));
    assert_false(arm_check_summary_wire(b, n - 1)); /* an int32 short */
    assert_false(arm_check_summary_wire(NULL, n));
    n = put_summary(b, -7, "env", 4); /* F1: negative length */
    assert_false(arm_check_summary_wire(b, n));
    n = put_summary(b, 0, "", 0); /* F2: empty, no NUL */
    assert_false(arm_check_summary_wire(b, n));
    n = put_summary(b, 4, "envX", 4); /* F2: NUL missing */
    assert_false(arm_check_summary_wire(b, n));
    n = put_summary(b, 4, "e\0v", 4); /* a NUL inside */
    assert_false(arm_check_summary_wire(b, n));
    n = put_summary(b, INT32_MAX, "env", 4); /* F3: 2 GiB announced */
    assert_false(arm_check_summary_wire(b, n));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_robot_cmd),    cmocka_unit_test(test_plan),
        cmocka_unit_test(test_team_state),   cmocka_unit_test(test_robot_state),
        cmocka_unit_test(test_summary_wire),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
