/* planner/plan_lcm: TEAM_STATE -> arm_team_state_t and arm_plan_t -> PLAN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "planner/plan_lcm.h"

static armchair_team_state_t msg;
static arm_team_state_t team;
static arm_plan_t plan;
static armchair_plan_t pm, back;
static uint8_t buf[1 << 16];

static void test_team_state_fields_and_remaining_mask(void **st) {
    (void)st;
    memset(&msg, 0, sizeof msg);
    msg.utime = 3000000;
    msg.mission_id = 77;
    msg.step = 3;
    msg.human_c = 2;
    msg.human_r = 5;
    msg.n_targets = 4;
    msg.target_remaining[0] = 1;
    msg.target_remaining[2] = 1;
    msg.n_robots = 2;
    msg.robot_x[1][0] = 4.5;
    msg.robot_x[1][3] = -0.25;
    msg.robot_alive[0] = 1;
    msg.robot_alive[1] = 0;
    arm_team_state_from_lcm(&msg, &team);
    assert_int_equal(team.utime, 3000000);
    assert_int_equal(team.mission_id, 77);
    assert_int_equal(team.step, 3);
    assert_int_equal(team.human_cell.c, 2);
    assert_int_equal(team.human_cell.r, 5);
    assert_int_equal(team.remaining, 0x5u);
    assert_int_equal(team.n_robots, 2);
    assert_true(team.robot_x[1][0] == 4.5 && team.robot_x[1][3] == -0.25);
    assert_true(team.robot_alive[0]);
    assert_false(team.robot_alive[1]); /* the planner freezes it */
}

static void test_team_state_counts_beyond_capacity_are_clamped(void **st) {
    (void)st;
    memset(&msg, 0, sizeof msg);
    msg.n_targets = 1000;
    msg.n_robots = -5;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) msg.target_remaining[e] = 1;
    arm_team_state_from_lcm(&msg, &team); /* no read past the arrays (ASan) */
    assert_int_equal(team.remaining, (1u << ARM_MAX_TARGETS) - 1u);
    for (int i = 0; i < ARM_MAX_ROBOTS; i++) assert_false(team.robot_alive[i]);
}

static void test_plan_round_trips_through_lcm(void **st) {
    (void)st;
    memset(&plan, 0, sizeof plan);
    plan.utime = 5000000;
    plan.mission_id = 9;
    plan.step = 5;
    plan.n_robots = 2;
    plan.horizon = 3;
    plan.x[1][2][0] = 1.25;
    plan.u[0][1][1] = -2.0;
    plan.n_pred = 2;
    plan.human_pred[1][0] = 3.5;
    plan.pred_truncated = true;
    plan.n_targets = 2;
    plan.target_agent[0] = 1;
    plan.target_step[0] = 2;
    plan.target_agent[1] = ARM_AGENT_NONE;
    plan.target_step[1] = -1;
    plan.target_agent[5] = 1; /* beyond n_targets: not sent */
    plan.status = ARM_PLAN_FEASIBLE;
    plan.objective = -4.9;
    plan.gap = 0.02;
    plan.nodes = 12;
    plan.solve_ms = 42.0;
    plan.guarantee = ARM_GUARANTEE_FIRST_STEP;
    arm_plan_to_lcm(&plan, &pm);
    int len = armchair_plan_t_encode(buf, 0, (int)sizeof buf, &pm);
    assert_true(len > 0);
    assert_int_equal(armchair_plan_t_decode(buf, 0, len, &back), len);
    assert_int_equal(back.utime, 5000000);
    assert_int_equal(back.horizon, 3);
    assert_true(back.robot_x[1][2][0] == 1.25 && back.robot_u[0][1][1] == -2.0);
    assert_true(back.human_pred_xy[1][0] == 3.5 && back.pred_truncated);
    assert_int_equal(back.target_agent[0], 1);
    assert_int_equal(back.target_step[0], 2);
    assert_int_equal(back.target_agent[1], -1);
    assert_int_equal(back.target_agent[5], -1);
    assert_int_equal(back.status, ARM_PLAN_FEASIBLE);
    assert_true(back.objective == -4.9 && back.gap == 0.02 && back.nodes == 12);
    assert_true(back.solve_ms == 42.0);
    assert_int_equal(back.rejected_msgs, 0);
    assert_int_equal(back.guarantee, ARMCHAIR_PLAN_T_GUARANTEE_FIRST_STEP);
    armchair_plan_t_decode_cleanup(&back);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_team_state_fields_and_remaining_mask),
        cmocka_unit_test(test_team_state_counts_beyond_capacity_are_clamped),
        cmocka_unit_test(test_plan_round_trips_through_lcm),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
