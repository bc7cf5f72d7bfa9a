/* firmware/plan_msg: checks and conversion of decoded LCM plans and robot states. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "firmware/plan_msg.h"

static armchair_plan_t g_msg;
static arm_plan_t g_out;

static void fill_msg(armchair_plan_t *m)
{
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

static void test_converts_a_valid_plan(void **st)
{
    (void)st;
    fill_msg(&g_msg);
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_OK);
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

static void test_rejects_counts_beyond_capacity(void **st)
{
    (void)st;
    fill_msg(&g_msg);
    g_msg.n_robots = ARM_MAX_ROBOTS + 1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_robots = -1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.horizon = ARM_MAX_HORIZON + 1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.horizon = -3;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_pred = ARM_MAX_HORIZON + 2;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
    fill_msg(&g_msg);
    g_msg.n_targets = ARM_MAX_TARGETS + 1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_CAPACITY);
}

static void test_rejects_non_finite_values(void **st)
{
    (void)st;
    fill_msg(&g_msg);
    g_msg.robot_x[0][5][2] = NAN;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    fill_msg(&g_msg);
    g_msg.robot_u[1][0][0] = -INFINITY;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    fill_msg(&g_msg);
    g_msg.human_pred_xy[2][1] = NAN;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_INVALID);
    /* Beyond the counts nothing is read. */
    fill_msg(&g_msg);
    g_msg.robot_x[0][6][0] = NAN;
    g_msg.robot_u[0][5][0] = NAN;
    g_msg.robot_x[2][0][0] = NAN;
    g_msg.human_pred_xy[3][0] = NAN;
    g_msg.objective = NAN; /* diagnostics are not checked */
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_OK);
    assert_true(g_out.x[0][6][0] == 0.0);
}

static void test_rejects_out_of_range_fields(void **st)
{
    (void)st;
    fill_msg(&g_msg);
    g_msg.utime = -1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.status = 6;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.guarantee = ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS + 1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    g_msg.guarantee = -1;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_agent[1] = 3; /* n_robots = 2: 0, 1 robots, 2 human */
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_agent[0] = -2;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    fill_msg(&g_msg);
    g_msg.target_step[0] = -2;
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, &g_out), ARM_ERR_RANGE);
    assert_int_equal(arm_ctrl_plan_from_lcm(NULL, &g_out), ARM_ERR_INVALID);
    assert_int_equal(arm_ctrl_plan_from_lcm(&g_msg, NULL), ARM_ERR_INVALID);
}

static void test_checks_robot_states(void **st)
{
    (void)st;
    armchair_robot_state_t m;
    memset(&m, 0, sizeof(m));
    m.utime = 100000;
    m.robot_id = 2;
    m.x[0] = 1.0;
    assert_int_equal(arm_ctrl_check_state_msg(&m, 2), ARM_OK);
    assert_int_equal(arm_ctrl_check_state_msg(&m, 1), ARM_ERR_MISMATCH);
    m.x[3] = NAN;
    assert_int_equal(arm_ctrl_check_state_msg(&m, 2), ARM_ERR_INVALID);
    m.x[3] = 0.0;
    m.utime = -1;
    assert_int_equal(arm_ctrl_check_state_msg(&m, 2), ARM_ERR_INVALID);
    assert_int_equal(arm_ctrl_check_state_msg(NULL, 2), ARM_ERR_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_converts_a_valid_plan),
        cmocka_unit_test(test_rejects_counts_beyond_capacity),
        cmocka_unit_test(test_rejects_non_finite_values),
        cmocka_unit_test(test_rejects_out_of_range_fields),
        cmocka_unit_test(test_checks_robot_states),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
