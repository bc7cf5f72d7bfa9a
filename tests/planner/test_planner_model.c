/* planner/planner: the model presets (ours, paper) and the named switches, on real GLPK
 * solves (docs/PLANNER_MODEL.md "The paper configuration"). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "core/geometry.h"
#include "planner/checker.h"
#include "planner/planner.h"
#include "tests/planner/planner_fixture.h"

static arm_plan_t plan, plan2;

static bool solved(const arm_plan_t *p) {
    return p->status == ARM_PLAN_OPTIMAL || p->status == ARM_PLAN_FEASIBLE;
}

static void paper_settings(arm_planner_settings_t *s) {
    fx_test_settings(s);
    assert_int_equal(arm_planner_apply_model(s, ARM_PLANNER_MODEL_PAPER), ARM_OK);
}

static void test_defaults_are_ours(void **st) {
    (void)st;
    arm_planner_settings_t s;
    arm_planner_default_settings(&s);
    arm_planner_model_t m = ARM_PLANNER_MODEL_PAPER;
    assert_int_equal(arm_planner_settings_model(&s, &m), ARM_OK);
    assert_int_equal(m, ARM_PLANNER_MODEL_OURS);
    for (int i = 0; arm_planner_switch_name(i); i++)
        assert_int_equal(arm_planner_switch_get(&s, arm_planner_switch_name(i)), 1);
}

static void test_paper_preset_turns_every_switch_off(void **st) {
    (void)st;
    arm_planner_settings_t s;
    paper_settings(&s);
    int n = 0;
    for (int i = 0; arm_planner_switch_name(i); i++, n++)
        assert_int_equal(arm_planner_switch_get(&s, arm_planner_switch_name(i)), 0);
    assert_int_equal(n, 7);
    assert_int_equal(s.connectivity, ARM_PLANNER_CONN_DEGREE_PRINTED);
    assert_true(s.deterministic);     /* the preset keeps the other fields */
    assert_false(s.human_step_check); /* ours' extras are off in the model as printed */
    assert_false(s.terminal_room);
    arm_planner_model_t m = ARM_PLANNER_MODEL_OURS;
    assert_int_equal(arm_planner_settings_model(&s, &m), ARM_OK);
    assert_int_equal(m, ARM_PLANNER_MODEL_PAPER);
    assert_int_equal(arm_planner_validate_settings(&s, NULL, 0), ARM_OK);
    assert_int_equal(arm_planner_apply_model(&s, ARM_PLANNER_MODEL_OURS), ARM_OK);
    assert_int_equal(arm_planner_settings_model(&s, &m), ARM_OK);
    assert_int_equal(m, ARM_PLANNER_MODEL_OURS);
}

/* Ours minus one switch is neither preset; each switch turns back on by name. */
static void test_each_switch_by_name(void **st) {
    (void)st;
    for (int i = 0; arm_planner_switch_name(i); i++) {
        const char *name = arm_planner_switch_name(i);
        arm_planner_settings_t s;
        arm_planner_default_settings(&s);
        assert_int_equal(arm_planner_switch_set(&s, name, false), ARM_OK);
        assert_int_equal(arm_planner_switch_get(&s, name), 0);
        for (int j = 0; arm_planner_switch_name(j); j++)
            if (j != i && !(i == 0 && j == 1)) /* continuous off takes the retry with it */
                assert_int_equal(arm_planner_switch_get(&s, arm_planner_switch_name(j)), 1);
        arm_planner_model_t m;
        assert_int_equal(arm_planner_settings_model(&s, &m), ARM_ERR_INVALID);
        assert_int_equal(arm_planner_validate_settings(&s, NULL, 0), ARM_OK);
        assert_int_equal(arm_planner_switch_set(&s, name, true), ARM_OK);
        assert_int_equal(arm_planner_switch_get(&s, name), 1);
    }
    arm_planner_settings_t s;
    arm_planner_default_settings(&s);
    assert_int_equal(arm_planner_switch_set(&s, "cut-connectivity", false), ARM_OK);
    assert_int_equal(s.connectivity, ARM_PLANNER_CONN_DEGREE);
    assert_int_equal(arm_planner_switch_set(&s, "self-loop", false), ARM_ERR_INVALID);
    assert_int_equal(arm_planner_switch_get(&s, "nope"), -1);
    assert_null(arm_planner_switch_name(7));
}

static void test_model_names_and_bad_values(void **st) {
    (void)st;
    arm_planner_model_t m = ARM_PLANNER_MODEL_OURS;
    assert_int_equal(arm_planner_model_parse("paper", &m), ARM_OK);
    assert_int_equal(m, ARM_PLANNER_MODEL_PAPER);
    assert_int_equal(arm_planner_model_parse("Paper", &m), ARM_ERR_INVALID);
    assert_string_equal(arm_planner_model_name(ARM_PLANNER_MODEL_OURS), "ours");
    assert_string_equal(arm_planner_model_name((arm_planner_model_t)7), "?");
    arm_planner_settings_t s;
    arm_planner_default_settings(&s);
    assert_int_equal(arm_planner_apply_model(&s, (arm_planner_model_t)2), ARM_ERR_RANGE);
    char err[ARM_ERRMSG_LEN];
    s.connectivity = (arm_planner_connectivity_t)3;
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "connectivity"));
    arm_planner_default_settings(&s);
    s.pred_unroll_loops = true; /* with the default self-loop guard: two loop rules */
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "pred_unroll_loops"));
}

/* The paper's model on the env1 start: a plan, safe at the sampling instants, the two
 * robots linked to each other at every step (degree condition (22)-(23) for n_a = 2: b_12 =
 * 1) and one of them linked to the predicted human at the same step (the printed index),
 * in the link region shrunk by the human's safety region. */
static void test_paper_plan_links_robots_and_the_human_at_the_same_step(void **st) {
    fx_planner_t *f = *st;
    paper_settings(&f->set);
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    assert_false(plan.sampled_only); /* no retry: the sampled model is the model */
    arm_check_report_t rep;
    arm_check_opts_t o = { .continuous = false };
    if (arm_check_plan_safety_opts(&f->s, &f->team, &plan, &o, &rep) != ARM_OK)
        fail_msg("safety checker: %s", rep.first);
    arm_octagon_t c, ch;
    arm_geom_octagon(f->s.params.comm_radius_m, &c);
    arm_geom_human_link_region(&f->s.params, &ch);
    double tol = 1e-6;
    for (int l = 1; l <= plan.horizon; l++) {
        assert_true(arm_geom_octagon_contains(&c, plan.x[0][l][0] - plan.x[1][l][0],
                                              plan.x[0][l][2] - plan.x[1][l][2], tol));
        int q = l < plan.n_pred ? l : plan.n_pred - 1;
        bool linked = false;
        for (int i = 0; i < 2; i++)
            linked |= arm_geom_octagon_contains(&ch, plan.x[i][l][0] - plan.human_pred[q][0],
                                                plan.x[i][l][2] - plan.human_pred[q][1], tol);
        if (!linked)
            fail_msg("step %d: no robot in the shrunk link region of the human at %d", l, q);
    }
}

/* The step where ours falls back to the shifted previous plan (tests/planner/test_planner.c
 * test_infeasible_step_falls_back_to_the_shifted_previous_plan): without shifted-fallback
 * the robots brake at once. */
static void test_without_shifted_fallback_the_robots_brake(void **st) {
    fx_planner_t *f = *st;
    for (int shifted = 1; shifted >= 0; shifted--) {
        fx_test_settings(&f->set);
        assert_int_equal(arm_planner_switch_set(&f->set, "shifted-fallback", shifted), ARM_OK);
        fx_planner_start(f, 2);
        arm_team_state_t *team = &f->team;
        assert_int_equal(arm_planner_step(f->p, team, &plan), ARM_OK);
        assert_true(solved(&plan));
        team->step = 1;
        team->utime = 1000000;
        for (int i = 0; i < 2; i++) memcpy(team->robot_x[i], plan.x[i][1], sizeof team->robot_x[i]);
        team->robot_x[0][0] += 2e-3;
        team->robot_x[1][2] -= 1e-3;
        team->human_cell = (arm_cell_t){ 6, 5 };
        assert_int_equal(arm_planner_step(f->p, team, &plan2), ARM_OK);
        assert_int_equal(plan2.status,
                         shifted ? ARM_PLAN_FALLBACK_SHIFTED : ARM_PLAN_FALLBACK_BRAKE);
        if (!shifted)
            for (int i = 0; i < 2; i++) { /* at rest at the braking plan's end */
                assert_true(fabs(plan2.x[i][plan2.horizon][1]) < 1e-6);
                assert_true(fabs(plan2.x[i][plan2.horizon][3]) < 1e-6);
            }
        fx_planner_close(f);
    }
}

/* The work bound is on by default (session 6, docs/PLANNER.md "The work bound by default"):
 * with an account of one row-iteration a deterministic step starts no LP (the root LP,
 * the rollout, the retries and the braking MILP all draw on it), so it proves nothing and
 * answers with a safe fallback; the same step without the bound gives every solve 100
 * iterations at least. Same input, same plan. */
static void test_defaults_bound_the_deterministic_work(void **st) {
    (void)st;
    arm_planner_settings_t set;
    arm_planner_default_settings(&set);
    assert_true(set.work_bound);
    assert_true(set.det_max_work == 1e7);
    arm_scenario_t s;
    fx_load_scenario(&s, "env1_sparse");
    arm_policy_table_t t;
    assert_int_equal(fx_load_table(&t, &s), ARM_OK);
    set.deterministic = true;
    set.det_max_work = 1;
    arm_team_state_t team = fx_start_state(&s, 2);
    arm_planner_t *p = NULL, *q = NULL;
    assert_int_equal(arm_planner_create(&p, &s, 2, &t, &set, NULL, 0), ARM_OK);
    assert_int_equal(arm_planner_create(&q, &s, 2, &t, &set, NULL, 0), ARM_OK);
    assert_int_equal(arm_planner_step(p, &team, &plan), ARM_OK);
    assert_int_equal(arm_planner_step(q, &team, &plan2), ARM_OK);
    assert_false(solved(&plan));
    assert_int_equal(plan.nodes, 0);
    arm_check_report_t rep;
    assert_int_equal(arm_check_plan_safety(&s, &team, &plan, &rep), ARM_OK);
    assert_int_equal(plan.status, plan2.status);
    assert_memory_equal(plan.x, plan2.x, sizeof plan.x);
    arm_planner_destroy(p);
    arm_planner_destroy(q);
    arm_policy_table_destroy(&t);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_are_ours),
        cmocka_unit_test(test_paper_preset_turns_every_switch_off),
        cmocka_unit_test(test_each_switch_by_name),
        cmocka_unit_test(test_model_names_and_bad_values),
        FX_ENV1_TEST(test_paper_plan_links_robots_and_the_human_at_the_same_step),
        FX_ENV1_TEST(test_without_shifted_fallback_the_robots_brake),
        cmocka_unit_test(test_defaults_bound_the_deterministic_work),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
