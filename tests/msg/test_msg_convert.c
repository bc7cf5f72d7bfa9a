/* msg/msg_convert: PLAN -> arm_plan_t (checked), arm_plan_t -> PLAN, TEAM_STATE ->
 * arm_team_state_t. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "msg/msg_convert.h"

static char g_why[160];

/* Any team size (as the firmware converts), with the reason kept. */
static int from_lcm(const armchair_plan_t *m, arm_plan_t *out) {
    return arm_plan_from_lcm(m, 0, out, g_why, sizeof g_why);
}

static armchair_plan_t g_msg;
static arm_plan_t g_out;

static void fill_msg(armchair_plan_t *m) {
    memset(m, 0, sizeof(*m));
    m->utime = 3000000;
    m->mission_id = 42;
    m->step = 3;
    m->n_robots = 2;
    m->horizon = 5;
    for (int i = 0; i < 2; i++)
        for (int l = 0; l <= 5; l++) {
            m->robot_x[i][l][0] = 1.0 + i + 0.1 * l;
            m->robot_x[i][l][1] = 0.1;
            m->robot_x[i][l][2] = 2.0 + i;
            m->robot_x[i][l][3] = 0.0;
            if (l < 5) {
                m->robot_u[i][l][0] = 0.5 * l;
                m->robot_u[i][l][1] = -0.25 * l;
            }
        }
    m->n_pred = 3;
    for (int l = 0; l < 3; l++) {
        m->human_pred_xy[l][0] = 0.5 + l;
        m->human_pred_xy[l][1] = 0.5;
    }
    m->pred_truncated = 1;
    m->n_targets = 2;
    m->target_agent[0] = 2; /* the human */
    m->target_step[0] = 2;
    m->target_agent[1] = -1;
    m->target_step[1] = -1;
    m->status = ARMCHAIR_PLAN_T_STATUS_FEASIBLE;
    m->guarantee = ARMCHAIR_PLAN_T_GUARANTEE_SAMPLES;
    m->objective = -4.5;
    m->gap = 0.01;
    m->solve_ms = 12.5;
}

static void test_converts_a_valid_plan(void **st) {
    (void)st;
    fill_msg(&g_msg);
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_OK);
    assert_true(g_out.utime == 3000000);
    assert_true(g_out.mission_id == 42);
    assert_int_equal(g_out.step, 3);
    assert_int_equal(g_out.n_robots, 2);
    assert_int_equal(g_out.horizon, 5);
    assert_true(g_out.x[1][5][0] == g_msg.robot_x[1][5][0]);
    assert_true(g_out.u[1][4][1] == g_msg.robot_u[1][4][1]);
    assert_int_equal(g_out.n_pred, 3);
    assert_true(g_out.human_pred[2][0] == 2.5);
    assert_int_equal(g_out.human_pred_cell[2].c, 2);
    assert_int_equal(g_out.human_pred_cell[2].r, 0);
    assert_true(g_out.pred_truncated);
    assert_int_equal(g_out.n_targets, 2);
    assert_int_equal(g_out.target_agent[0], 2);
    assert_int_equal(g_out.target_agent[1], ARM_AGENT_NONE);
    assert_int_equal(g_out.target_agent[5], ARM_AGENT_NONE);
    assert_int_equal(g_out.status, ARM_PLAN_FEASIBLE);
    assert_true(g_out.objective == -4.5);
    assert_true(g_out.solve_ms == 12.5);
    /* what the plan promises between the instants survives: sampled only */
    assert_int_equal(g_out.guarantee, ARM_GUARANTEE_SAMPLES);
    assert_true(g_out.sampled_only);
}

static void test_rejects_counts_beyond_capacity(void **st) {
    (void)st;
    fill_msg(&g_msg);
    g_msg.n_robots = ARM_MAX_ROBOTS + 1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_robots = -1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.horizon = ARM_MAX_HORIZON + 1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.horizon = -3;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_pred = ARM_MAX_HORIZON + 2;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_targets = ARM_MAX_TARGETS + 1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
}

static void test_rejects_non_finite_values(void **st) {
    (void)st;
    fill_msg(&g_msg);
    g_msg.robot_x[0][5][2] = NAN;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    fill_msg(&g_msg);
    g_msg.robot_u[1][0][0] = -INFINITY;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    fill_msg(&g_msg);
    g_msg.human_pred_xy[2][1] = NAN;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    /* Beyond the counts nothing is read. */
    fill_msg(&g_msg);
    g_msg.robot_x[0][6][0] = NAN;
    g_msg.robot_u[0][5][0] = NAN;
    g_msg.robot_x[2][0][0] = NAN;
    g_msg.human_pred_xy[3][0] = NAN;
    g_msg.objective = NAN; /* diagnostics are not checked */
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_OK);
    assert_true(g_out.x[0][6][0] == 0.0);
}

static void test_rejects_out_of_range_fields(void **st) {
    (void)st;
    fill_msg(&g_msg);
    g_msg.utime = -1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.status = 6;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.guarantee = ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    g_msg.guarantee = -1;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_agent[1] = 3; /* n_robots = 2: 0, 1 robots, 2 human */
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_agent[0] = -2;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_step[0] = -2;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    assert_int_equal(from_lcm(NULL, &g_out), ARM_ERR_INVALID);
    assert_int_equal(from_lcm(&g_msg, NULL), ARM_ERR_INVALID);
}

static void test_plan_checked_against_the_team_size_and_bounds(void **st) {
    (void)st;
    fill_msg(&g_msg);
    assert_int_equal(arm_plan_from_lcm(&g_msg, 2, &g_out, g_why, sizeof g_why), ARM_OK);
    assert_int_equal(arm_plan_from_lcm(&g_msg, 3, &g_out, g_why, sizeof g_why), ARM_ERR_CAPACITY);
    assert_non_null(strstr(g_why, "2 robots, expected 3"));
    fill_msg(&g_msg);
    g_msg.robot_x[1][2][1] = 2e3; /* finite but absurd: the shared bound */
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    assert_non_null(strstr(g_why, "robot 2 state 2"));
    fill_msg(&g_msg);
    g_msg.n_robots = 0;
    assert_int_equal(from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
}

static armchair_team_state_t msg;
static arm_team_state_t team;
static arm_plan_t plan;
static armchair_plan_t pm, back;
static uint8_t buf[1 << 16];
static arm_plan_t again;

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
    /* and back into a plan: the receivers' conversion gives the sender's values */
    assert_int_equal(arm_plan_from_lcm(&back, 2, &again, NULL, 0), ARM_OK);
    assert_true(again.x[1][2][0] == 1.25 && again.u[0][1][1] == -2.0);
    assert_int_equal(again.target_agent[0], 1);
    assert_int_equal(again.guarantee, ARM_GUARANTEE_FIRST_STEP);
    assert_false(again.sampled_only);
    assert_int_equal(again.target_agent[5], ARM_AGENT_NONE);
    assert_int_equal(again.human_pred_cell[1].c, 3);
    armchair_plan_t_decode_cleanup(&back);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_converts_a_valid_plan),
        cmocka_unit_test(test_rejects_counts_beyond_capacity),
        cmocka_unit_test(test_rejects_non_finite_values),
        cmocka_unit_test(test_rejects_out_of_range_fields),
        cmocka_unit_test(test_plan_checked_against_the_team_size_and_bounds),
        cmocka_unit_test(test_team_state_fields_and_remaining_mask),
        cmocka_unit_test(test_team_state_counts_beyond_capacity_are_clamped),
        cmocka_unit_test(test_plan_round_trips_through_lcm),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
