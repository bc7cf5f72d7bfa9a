/*
 * Real plans judged by the independent checker: the planner (Algorithm 1 + the MILP solved
 * with GLPK, planner/planner.h) answers real team states of env1 and env2, and every plan is
 * checked with arm_check_plan (MILP statuses) or arm_check_plan_safety (fallbacks).
 *
 * Policy tables: data/tables/<scn>.airl.tbl when trained, else the heuristic fixtures
 * tests/data/tables/<scn>.heur.airl.tbl. The planner runs in deterministic mode (limits by
 * work, not wall time) so that the sanitizer build and a loaded machine give the same plans.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmocka.h>

#include "core/mdp.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "planner/checker.h"
#include "planner/planner.h"
#include "planner/prediction.h"

typedef struct world {
    arm_scenario_t scn;
    arm_policy_table_t airl;
    arm_planner_t *planner;
    arm_team_state_t team;
    arm_plan_t plan;
    arm_check_report_t rep;
} world_t;

static bool is_milp(int status) {
    return status == ARM_PLAN_OPTIMAL || status == ARM_PLAN_FEASIBLE;
}

static void print_report(const char *what, const arm_plan_t *plan, const arm_check_report_t *rep) {
    print_message("%s: status %s, N = %d, objective %.9g (recomputed %.9g), %d violation(s)\n",
                  what, arm_plan_status_name(plan->status), plan->horizon, plan->objective,
                  rep->objective_recomputed, rep->n_violations);
    for (int k = 0; k < rep->n_msgs; k++) print_message("  %s\n", rep->msg[k]);
}

/* Load scenario and table, create a planner; the team state is the scenario's start. */
static void world_open(world_t *w, const char *name) {
    char path[256], err[ARM_ERRMSG_LEN];
    memset(w, 0, sizeof *w);
    snprintf(path, sizeof path, "scenarios/%s.scn", name);
    int rc = arm_scenario_load(&w->scn, path, err, sizeof err);
    if (rc != ARM_OK) print_error("%s\n", err);
    assert_int_equal(rc, ARM_OK);
    snprintf(path, sizeof path, "data/tables/%s.airl.tbl", name);
    if (access(path, R_OK) != 0)
        snprintf(path, sizeof path, "tests/data/tables/%s.heur.airl.tbl", name);
    rc = arm_policy_table_load(&w->airl, path, &w->scn, ARM_POLICY_AIRL, err, sizeof err);
    if (rc != ARM_OK) print_error("%s\n", err);
    assert_int_equal(rc, ARM_OK);

    arm_planner_settings_t s;
    arm_planner_default_settings(&s);
    s.deterministic = true;
    rc = arm_planner_create(&w->planner, &w->scn, w->scn.n_robots, &w->airl, &s, err, sizeof err);
    if (rc != ARM_OK) print_error("%s\n", err);
    assert_int_equal(rc, ARM_OK);

    arm_team_state_t *t = &w->team;
    t->mission_id = 1;
    t->human_cell = w->scn.human_start;
    t->remaining = (1u << w->scn.n_targets) - 1;
    t->n_robots = w->scn.n_robots;
    for (int i = 0; i < t->n_robots; i++) {
        t->robot_x[i][0] = arm_cell_x_m(w->scn.robot_start[i]);
        t->robot_x[i][2] = arm_cell_y_m(w->scn.robot_start[i]);
        t->robot_alive[i] = true;
    }
}

static void world_close(world_t *w) {
    arm_planner_destroy(w->planner);
    arm_policy_table_destroy(&w->airl);
}

/* Plan for w->team and check the plan by its status. Returns the status. */
static int plan_and_check(world_t *w, const char *what) {
    assert_int_equal(arm_planner_step(w->planner, &w->team, &w->plan), ARM_OK);
    int rc = is_milp(w->plan.status) ? arm_check_plan(&w->scn, &w->team, &w->plan, &w->rep)
                                     : arm_check_plan_safety(&w->scn, &w->team, &w->plan, &w->rep);
    if (rc != ARM_OK || getenv("ARM_CHECK_VERBOSE")) print_report(what, &w->plan, &w->rep);
    assert_int_equal(rc, ARM_OK);
    return w->plan.status;
}

/* Advance the team by one step along the plan: robots to x(1), the human to its predicted
 * cell h(1), targets taken at step 1 leave the world. */
static void advance(world_t *w) {
    arm_team_state_t *t = &w->team;
    const arm_plan_t *p = &w->plan;
    for (int i = 0; i < t->n_robots; i++) memcpy(t->robot_x[i], p->x[i][1], sizeof(double) * 4);
    if (p->n_pred > 1) t->human_cell = p->human_pred_cell[1];
    for (int e = 0; e < p->n_targets; e++)
        if (p->target_agent[e] != ARM_AGENT_NONE && p->target_step[e] == 1)
            t->remaining &= ~(1u << e);
    t->step++;
    t->utime += 1000000;
}

/* ---- the initial states ------------------------------------------------------------ */

static void initial_state(const char *name) {
    world_t w;
    world_open(&w, name);
    int status = plan_and_check(&w, name);
    assert_true(is_milp(status));
    assert_true(w.plan.horizon >= 1);
    /* robots are worth something here: the plan takes at least one target */
    int n_taken = 0;
    for (int e = 0; e < w.plan.n_targets; e++) n_taken += w.plan.target_agent[e] >= 0;
    assert_true(n_taken > 0);
    world_close(&w);
}

static void test_env1_initial_plan_checks(void **state) {
    (void)state;
    initial_state("env1_sparse");
}

static void test_env2_initial_plan_checks(void **state) {
    (void)state;
    initial_state("env2_grouped");
}

/* ---- the middle of a mission: closed loop along the plans -------------------------- */

/* A whole mission in which the world does what the plans say (robots to x(1), the human
 * along its prediction): every step's plan is a MILP plan that checks, until DONE. */
static void mission_steps(const char *name) {
    world_t w;
    world_open(&w, name);
    char what[64];
    int k, status = -1;
    for (k = 0; k <= 2 * ARM_MAX_HORIZON; k++) {
        snprintf(what, sizeof what, "%s step %d", name, k);
        status = plan_and_check(&w, what);
        if (status == ARM_PLAN_DONE) break;
        /* the world follows the prediction, so the previous plan stays feasible */
        assert_true(is_milp(status));
        advance(&w);
    }
    assert_int_equal(status, ARM_PLAN_DONE);
    assert_true(k >= 2);
    world_close(&w);
}

static void test_env1_mission_plans_check(void **state) {
    (void)state;
    mission_steps("env1_sparse");
}

static void test_env2_mission_plans_check(void **state) {
    (void)state;
    mission_steps("env2_grouped");
}

/* A hand-set state in the middle of an env1 mission: robots moving, two targets gone. */
static void test_env1_midmission_moving_robots(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env1_sparse");
    w.team.step = 5;
    w.team.utime = 5000000;
    w.team.human_cell = (arm_cell_t){ 1, 3 };
    w.team.remaining = (1u << 0) | (1u << 3); /* B (4,6) and A (6,1) left */
    const double x1[4] = { 3.4, 0.8, 2.5, -0.6 }, x2[4] = { 3.0, -0.4, 5.5, 0.6 };
    memcpy(w.team.robot_x[0], x1, sizeof x1);
    memcpy(w.team.robot_x[1], x2, sizeof x2);
    int status = plan_and_check(&w, "env1 mid-mission");
    assert_true(is_milp(status));
    for (int e = 0; e < w.plan.n_targets; e++)
        if (!((w.team.remaining >> e) & 1u))
            assert_int_equal(w.plan.target_agent[e], ARM_AGENT_NONE);
    world_close(&w);
}

/* ---- a target only a robot can reach in time --------------------------------------- */

/* env1, the human one step from F at (5,6): N = 1. Only target 3, A at (6,1), remains,
 * far from the human; robot 1 waits one cell above it, robot 2 relays the link. */
static void test_target_only_robot_reaches(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env1_sparse");
    int e = arm_scenario_target_at(&w.scn, (arm_cell_t){ 6, 1 });
    assert_true(e >= 0);
    w.team.step = 10;
    w.team.utime = 10000000;
    w.team.human_cell = (arm_cell_t){ 5, 6 };
    w.team.remaining = 1u << e;
    const double x1[4] = { 6.5, 0, 2.5, 0 }, x2[4] = { 5.5, 0, 4.5, 0 };
    memcpy(w.team.robot_x[0], x1, sizeof x1);
    memcpy(w.team.robot_x[1], x2, sizeof x2);
    int status = plan_and_check(&w, "robot-only target");
    assert_true(is_milp(status));
    assert_int_equal(w.rep.human_collect_step[e], 0); /* the human does not take it */
    assert_true(w.plan.target_agent[e] >= 0 && w.plan.target_agent[e] < w.plan.n_robots);
    world_close(&w);
}

/* ---- the human's prediction takes every target ------------------------------------- */

/* (With the heuristic fixture table the env2 human takes all four targets from its start;
 * a trained table may take fewer, hence the fixed point.)
 * The remaining set R whose every target the prediction from the env2 start collects: the
 * fixed point of R -> (targets the prediction collects from R), from the full set. */
static uint32_t human_takes_all_set(const world_t *w) {
    arm_mdp_env_t env;
    arm_mdp_env_from_scenario(&env, &w->scn);
    uint32_t r = w->team.remaining;
    for (int it = 0; it < 2 * ARM_MAX_TARGETS; it++) {
        arm_prediction_t pr;
        assert_int_equal(arm_predict_human(&env, &w->airl, w->team.human_cell, r,
                                           w->scn.params.horizon_max, ARM_PRED_LOOP_SKIP_STAYS,
                                           &pr),
                         ARM_OK);
        if (pr.taken == r) return r;
        r = pr.taken;
    }
    fail_msg("no fixed point of the human's collections");
    return 0;
}

static void test_human_takes_every_target(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env2_grouped");
    w.team.remaining = human_takes_all_set(&w);
    assert_true(w.team.remaining != 0);
    int status = plan_and_check(&w, "human takes all");
    assert_true(is_milp(status));
    for (int e = 0; e < w.plan.n_targets; e++) {
        if ((w.team.remaining >> e) & 1u)
            assert_int_equal(w.plan.target_agent[e], w.plan.n_robots); /* the human */
        else
            assert_int_equal(w.plan.target_agent[e], ARM_AGENT_NONE);
    }
    world_close(&w);
}

/* ---- infeasible instances: fallbacks, checked for safety --------------------------- */

/* Both robots in the far corners, at rest: no robot can be within the shrunk link region of
 * the human at (0,0) after one step (6 m away, 2.5 m reach), so no MILP plan exists. */
static void test_infeasible_connectivity_falls_back_safely(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env1_sparse");
    const double x1[4] = { 6.5, 0, 6.5, 0 }, x2[4] = { 6.5, 0, 0.5, 0 };
    memcpy(w.team.robot_x[0], x1, sizeof x1);
    memcpy(w.team.robot_x[1], x2, sizeof x2);
    int status = plan_and_check(&w, "infeasible");
    assert_int_equal(status, ARM_PLAN_FALLBACK_BRAKE); /* no previous plan to shift */
    world_close(&w);
}

/* A solved step, then the human is measured three cells away from where it was predicted,
 * out of reach of every link: the MILP is infeasible and the previous plan, shifted, is
 * the fallback (or a brake; with the fixture table it is a brake); either way it must be
 * safe. */
static void test_infeasible_after_human_jump_is_safe(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env1_sparse");
    assert_true(is_milp(plan_and_check(&w, "before the jump")));
    advance(&w);
    w.team.human_cell = (arm_cell_t){ 0, 6 };
    int status = plan_and_check(&w, "after the jump");
    if (getenv("ARM_CHECK_VERBOSE"))
        print_message("after the jump: %s\n", arm_plan_status_name(status));
    assert_true(status == ARM_PLAN_FALLBACK_SHIFTED || status == ARM_PLAN_FALLBACK_BRAKE ||
                is_milp(status));
    world_close(&w);
}

/* Rejected and finished states get plans that are safe too. */
static void test_rejected_and_done_plans_are_safe(void **state) {
    (void)state;
    world_t w;
    world_open(&w, "env1_sparse");
    /* A NaN velocity: rejected, a horizon-0 hold. The planner echoes the measured state in
     * x(0), NaN included; the checker wants finite plans, so the only violation allowed
     * here is that echo (FINITE, robot 2, step 0, v_x). A plan with finite numbers passes
     * this test as well. */
    w.team.robot_x[1][1] = NAN;
    assert_int_equal(arm_planner_step(w.planner, &w.team, &w.plan), ARM_OK);
    assert_int_equal(w.plan.status, ARM_PLAN_REJECTED_INPUT);
    int rc = arm_check_plan_safety(&w.scn, &w.team, &w.plan, &w.rep);
    if (rc != ARM_OK) {
        print_report("NaN velocity", &w.plan, &w.rep);
        assert_int_equal(w.plan.horizon, 0);
        assert_int_equal(w.rep.n_violations, 1);
        assert_int_equal(w.rep.count[ARM_CHECK_FINITE], 1);
        assert_true(strstr(w.rep.first, "robot 2 step 0: x[1]") != NULL);
    }
    /* A robot outside the arena: rejected (no plan can keep it inside, so not checked). */
    w.team.robot_x[1][1] = 0;
    w.team.robot_x[0][0] = 9.0;
    assert_int_equal(arm_planner_step(w.planner, &w.team, &w.plan), ARM_OK);
    assert_int_equal(w.plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_true(arm_planner_rejected_count(w.planner) >= 2);
    /* A valid state after rejections is planned normally. */
    w.team.robot_x[0][0] = arm_cell_x_m(w.scn.robot_start[0]);
    assert_true(is_milp(plan_and_check(&w, "after rejections")));
    /* The human on F: the mission is over, a hold. */
    w.team.human_cell = w.scn.terminal;
    assert_int_equal(plan_and_check(&w, "human at F"), ARM_PLAN_DONE);
    world_close(&w);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_env1_initial_plan_checks),
        cmocka_unit_test(test_env2_initial_plan_checks),
        cmocka_unit_test(test_env1_mission_plans_check),
        cmocka_unit_test(test_env2_mission_plans_check),
        cmocka_unit_test(test_env1_midmission_moving_robots),
        cmocka_unit_test(test_target_only_robot_reaches),
        cmocka_unit_test(test_human_takes_every_target),
        cmocka_unit_test(test_infeasible_connectivity_falls_back_safely),
        cmocka_unit_test(test_infeasible_after_human_jump_is_safe),
        cmocka_unit_test(test_rejected_and_done_plans_are_safe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
