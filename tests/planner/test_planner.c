/* planner/planner: the public API on real GLPK solves, plans judged by planner/checker. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "planner/checker.h"
#include "planner/planner.h"
#include "tests/planner/planner_fixture.h"

static arm_plan_t plan, plan2;
static float probs[1 << ARM_MAX_TARGETS][ARM_N_CELLS][ARM_N_ACTIONS];

static void assert_checked(const arm_scenario_t *s, const arm_team_state_t *t,
                           const arm_plan_t *p) {
    arm_check_report_t rep;
    int rc = arm_check_plan(s, t, p, &rep);
    if (rc != ARM_OK) fail_msg("checker: %d violations, first: %s", rep.n_violations, rep.first);
}

static void assert_safe(const arm_scenario_t *s, const arm_team_state_t *t, const arm_plan_t *p) {
    arm_check_report_t rep;
    int rc = arm_check_plan_safety(s, t, p, &rep);
    if (rc != ARM_OK)
        fail_msg("safety checker: %d violations, first: %s", rep.n_violations, rep.first);
}

/* The safety check between the sampling instants too (the MILP-made fallbacks: shifted,
 * braking MILP). */
static void assert_safe_continuous(const arm_scenario_t *s, const arm_team_state_t *t,
                                   const arm_plan_t *p) {
    arm_check_report_t rep;
    arm_check_opts_t o = { .continuous = true };
    int rc = arm_check_plan_safety_opts(s, t, p, &o, &rep);
    if (rc != ARM_OK)
        fail_msg("safety checker (continuous): %d violations, first: %s", rep.n_violations,
                 rep.first);
}

static bool all_finite(const arm_plan_t *p) {
    for (int i = 0; i < p->n_robots; i++) {
        for (int l = 0; l <= p->horizon; l++)
            for (int k = 0; k < 4; k++)
                if (!isfinite(p->x[i][l][k])) return false;
        for (int l = 0; l < p->horizon; l++)
            if (!isfinite(p->u[i][l][0]) || !isfinite(p->u[i][l][1])) return false;
    }
    return true;
}

static bool solved(const arm_plan_t *p) {
    return p->status == ARM_PLAN_OPTIMAL || p->status == ARM_PLAN_FEASIBLE;
}

/* Solve the start state of the fixture's scenario with n robots and check the plan. */
static void solve_start(fx_planner_t *f, int n) {
    fx_planner_start(f, n);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    assert_true(plan.horizon >= 1);
    assert_checked(&f->s, &f->team, &plan);
}

static void test_default_settings_are_valid(void **st) {
    (void)st;
    arm_planner_settings_t s;
    char err[ARM_ERRMSG_LEN];
    arm_planner_default_settings(&s);
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_OK);
    assert_string_equal(err, "");
}

static void test_each_bad_setting_is_named(void **st) {
    (void)st;
    arm_planner_settings_t s;
    char err[ARM_ERRMSG_LEN];
    arm_planner_default_settings(&s);
    s.horizon_max = 41;
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "horizon_max"));
    arm_planner_default_settings(&s);
    s.time_limit_ms = 0;
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "time_limit_ms"));
    arm_planner_default_settings(&s);
    s.mip_gap = NAN;
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "mip_gap"));
    arm_planner_default_settings(&s);
    s.margin_m = -1;
    assert_int_equal(arm_planner_validate_settings(&s, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "margin_m"));
}

/* Issue 14: with the stop flag set (a signal), the step does no search: the branch and
 * bound ends at its first callback, and the plan is still a safe one (checked). */
static void test_stop_flag_ends_the_search(void **st) {
    fx_planner_t *f = *st;
    static volatile sig_atomic_t stop = 1;
    f->set.stop = &stop;
    fx_planner_start(f, 3);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(plan.nodes <= 1);
    if (!solved(&plan)) assert_safe(&f->s, &f->team, &plan);
}

static void test_create_rejects_table_of_another_layout(void **st) {
    (void)st;
    arm_scenario_t s1, s2;
    fx_load_scenario(&s1, "env1_sparse");
    fx_load_scenario(&s2, "env2_grouped");
    arm_policy_table_t t;
    assert_int_equal(fx_load_table(&t, &s2), ARM_OK);
    arm_planner_t *p = (arm_planner_t *)&t; /* must be reset to NULL */
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_planner_create(&p, &s1, 2, &t, NULL, err, sizeof err), ARM_ERR_MISMATCH);
    assert_null(p);
    assert_non_null(strstr(err, "env2_grouped"));
    assert_int_equal(arm_planner_create(&p, &s1, 0, &t, NULL, err, sizeof err), ARM_ERR_INVALID);
    arm_policy_table_destroy(&t);
}

static void test_env1_start_two_robots_plan_passes_checker(void **st) {
    solve_start(*st, 2);
}
static void test_env2_start_two_robots_plan_passes_checker(void **st) {
    solve_start(*st, 2);
}
static void test_env1_start_one_robot_plan_passes_checker(void **st) {
    solve_start(*st, 1);
}
static void test_env1_start_three_robots_plan_passes_checker(void **st) {
    solve_start(*st, 3);
}
static void test_env2_start_three_robots_plan_passes_checker(void **st) {
    solve_start(*st, 3);
}

/* A mission: robots follow their plans, the human its prediction; every plan checked, and
 * a state in the middle (moving robots, a target gone) included. */
static void test_mission_steps_all_pass_checker(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    int solved_steps = 0;
    for (int k = 0; k < 6; k++) {
        f->team.step = k;
        f->team.utime = (int64_t)k * 1000000;
        assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
        if (solved(&plan)) {
            assert_checked(&f->s, &f->team, &plan);
            solved_steps++;
        } else {
            assert_safe(&f->s, &f->team, &plan);
        }
        if (plan.horizon < 1) break;
        for (int i = 0; i < 2; i++)
            memcpy(f->team.robot_x[i], plan.x[i][1], sizeof f->team.robot_x[i]);
        f->team.human_cell = plan.human_pred_cell[plan.n_pred > 1 ? 1 : 0];
        for (int e = 0; e < f->s.n_targets; e++)
            if (plan.target_step[e] == 1) f->team.remaining &= ~(1u << e);
    }
    assert_true(solved_steps >= 5);
}

static int straight_to_f(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    (void)rem;
    /* From (0,0): north to row 6 then east: avoids the obstacles and every target cell of
     * env1 except none (column 0 and row 6 up to F hold B at (4,6): collected? no: we never
     * collect). */
    (void)e;
    return c.c == 0 && c.r < 6 ? ARM_NORTH : ARM_EAST;
}

static void test_target_only_a_robot_can_take_is_assigned_to_a_robot(void **st) {
    fx_planner_t *f = *st;
    f->t = fx_make_table(&f->s, straight_to_f, &probs[0][0][0]);
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    assert_checked(&f->s, &f->team, &plan);
    int robot_taken = 0;
    for (int e = 0; e < f->s.n_targets; e++) {
        assert_true(plan.target_agent[e] != f->s.n_robots); /* the human takes nothing */
        robot_taken += plan.target_agent[e] >= 0;
    }
    /* Target A (3,2) lies 1.5 m from robot 1: the robots take it. */
    assert_true(robot_taken >= 1);
    assert_true(plan.target_agent[2] >= 0 && plan.target_agent[2] < 2);
    assert_true(plan.objective < -4.0);
}

static int collect_everything(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    if (arm_mdp_target_here(e, c, rem) >= 0) return ARM_COLLECT;
    /* Walk to the lowest remaining target, else to F, by x then y (no obstacles on the way
     * in env2 for these moves: see the test). */
    arm_cell_t goal = e->terminal;
    for (int i = 0; i < e->n_targets; i++)
        if ((rem >> i) & 1u) {
            goal = e->targets[i].cell;
            break;
        }
    if (c.r < goal.r && !(e->obstacle[c.r + 1][c.c])) return ARM_NORTH;
    if (c.c < goal.c && !(e->obstacle[c.r][c.c + 1])) return ARM_EAST;
    if (c.c > goal.c && c.c > 0 && !(e->obstacle[c.r][c.c - 1])) return ARM_WEST;
    if (c.r > goal.r && c.r > 0) return ARM_SOUTH;
    return c.r < 6 ? ARM_NORTH : ARM_EAST;
}

static void test_prediction_taking_every_target_leaves_none_to_robots(void **st) {
    fx_planner_t *f = *st;
    f->t = fx_make_table(&f->s, collect_everything, &probs[0][0][0]);
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    assert_checked(&f->s, &f->team, &plan);
    for (int e = 0; e < f->s.n_targets; e++) assert_int_equal(plan.target_agent[e], 2);
    assert_true(plan.objective <= -5.0 * f->s.n_targets + 1.0);
}

static void test_infeasible_instance_falls_back_to_a_safe_braking_plan(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 1);
    /* One robot 5 m from the human in each axis: no link to the human is reachable. */
    f->team.human_cell.c = 5;
    f->team.human_cell.r = 5;
    f->team.robot_x[0][0] = 0.5;
    f->team.robot_x[0][2] = 0.5;
    f->team.robot_x[0][1] = 1.0;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_FALLBACK_BRAKE);
    assert_true(plan.horizon >= 1);
    assert_true(fabs(plan.x[0][plan.horizon][1]) < 1e-6 && fabs(plan.x[0][plan.horizon][3]) < 1e-6);
    assert_safe(&f->s, &f->team, &plan);
}

static void test_bad_team_states_are_rejected_counted_and_answered_safely(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    f->team.robot_x[1][3] = NAN;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_int_equal(plan.horizon, 0);
    assert_true(all_finite(&plan));      /* the firmware rejects a plan with NaN */
    assert_true(plan.x[1][0][3] == 0.0); /* no state accepted yet: 0 */
    assert_int_equal(arm_planner_rejected_count(f->p), 1);
    assert_non_null(strstr(arm_planner_last_reject(f->p), "not finite"));
    assert_safe(&f->s, &f->team, &plan);
    f->team = fx_start_state(&f->s, 2);
    f->team.robot_x[0][0] = 7.5;
    f->team.robot_x[0][1] = 1.0;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_true(plan.horizon >= 1);
    assert_true(fabs(plan.x[0][plan.horizon][1]) < 1e-9);
    f->team = fx_start_state(&f->s, 2);
    f->team.n_robots = 3;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    f->team = fx_start_state(&f->s, 2);
    f->team.human_cell.c = 2;
    f->team.human_cell.r = 1; /* an obstacle */
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_int_equal(arm_planner_rejected_count(f->p), 4);
    /* And the planner goes on. */
    f->team = fx_start_state(&f->s, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
}

/* A non-finite state after a good one: the hold plan takes the robot's last accepted value
 * for the missing component, the measured value for the others. */
static void test_nan_state_hold_uses_the_last_valid_state(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    f->team.robot_x[0][1] = 0.3;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    f->team.step = 1;
    f->team.robot_x[0][0] = 2.7;
    f->team.robot_x[0][1] = NAN;
    f->team.robot_x[1][2] = INFINITY;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_int_equal(plan.horizon, 0);
    assert_true(all_finite(&plan));
    assert_true(plan.x[0][0][0] == 2.7); /* measured */
    assert_true(plan.x[0][0][1] == 0.3); /* last valid */
    assert_true(plan.x[1][0][2] == 2.5); /* last valid: robot 2 starts on (0, 2) */
    assert_safe(&f->s, &f->team, &plan);
    /* a wrong robot count: a finite hold as well */
    f->team = fx_start_state(&f->s, 2);
    f->team.n_robots = 1;
    f->team.robot_x[1][0] = NAN;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    assert_true(all_finite(&plan));
}

/* The MILP fails (the human reappears where no link can reach: infeasible) while the
 * previous plan, shifted by one step and re-simulated from the measured state, is still
 * safe: FALLBACK_SHIFTED, also after a small tracking error. */
static void test_infeasible_step_falls_back_to_the_shifted_previous_plan(void **st) {
    fx_planner_t *f = *st;
    f->set.paths_retry = false; /* the fallback is the point: no retry models */
    f->set.sampled_retry = false;
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    arm_plan_t first = plan;
    f->team.step = 1;
    f->team.utime = 1000000;
    for (int i = 0; i < 2; i++)
        memcpy(f->team.robot_x[i], first.x[i][1], sizeof f->team.robot_x[i]);
    f->team.robot_x[0][0] += 2e-3; /* tracking error */
    f->team.robot_x[1][2] -= 1e-3;
    f->team.human_cell = (arm_cell_t){ 6, 5 };
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_FALLBACK_SHIFTED);
    assert_safe_continuous(&f->s, &f->team, &plan);
    /* its inputs are the first plan's, one step on */
    assert_memory_equal(plan.u[0][0], first.u[0][1], sizeof plan.u[0][0]);
    assert_memory_equal(plan.u[1][1], first.u[1][2], sizeof plan.u[1][1]);
    /* and it stays the previous plan: the next failure shifts it again */
    f->team.step = 2;
    f->team.utime = 2000000;
    for (int i = 0; i < 2; i++) memcpy(f->team.robot_x[i], plan.x[i][1], sizeof f->team.robot_x[i]);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan2), ARM_OK);
    assert_int_equal(plan2.status, ARM_PLAN_FALLBACK_SHIFTED);
    assert_memory_equal(plan2.u[0][0], first.u[0][2], sizeof plan2.u[0][0]);
}

/* Two robots overlapping in the measured state while the MILP is infeasible (the human out
 * of reach): the braking plan separates them, and from a state where they close in on each
 * other it does not make the overlap deeper. */
static void test_brake_from_overlapping_robots_does_not_deepen_the_overlap(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    f->team.human_cell = (arm_cell_t){ 6, 5 };
    const double a[4] = { 0.5, 0, 0.5, 0 }, b[4] = { 0.7, 0, 0.6, 0 };
    memcpy(f->team.robot_x[0], a, sizeof a);
    memcpy(f->team.robot_x[1], b, sizeof b);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_FALLBACK_BRAKE);
    assert_safe_continuous(&f->s, &f->team, &plan);
    for (int l = 1; l <= plan.horizon; l++) /* separated at once */
        assert_true(fabs(plan.x[0][l][0] - plan.x[1][l][0]) >= 0.5 - 1e-6 ||
                    fabs(plan.x[0][l][2] - plan.x[1][l][2]) >= 0.5 - 1e-6);
    assert_true(fabs(plan.x[0][plan.horizon][1]) < 1e-6 && fabs(plan.x[1][plan.horizon][3]) < 1e-6);
    /* closing in at 1 m/s each, 0.2 m apart, in the corner: not deeper at any step */
    f->team.step = 1;
    f->team.mission_id++;
    const double c[4] = { 0.3, 1.0, 0.5, 0 }, d[4] = { 0.5, -1.0, 0.5, 0 };
    memcpy(f->team.robot_x[0], c, sizeof c);
    memcpy(f->team.robot_x[1], d, sizeof d);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_FALLBACK_BRAKE);
    assert_safe(&f->s, &f->team, &plan);
    for (int l = 1; l <= plan.horizon; l++)
        assert_true(fmax(fabs(plan.x[0][l][0] - plan.x[1][l][0]),
                         fabs(plan.x[0][l][2] - plan.x[1][l][2])) >= 0.2 - 1e-6);
}

/* The analytic brake of last resort stops a robot moving out through a wall before it: a
 * rejected state (speed beyond twice v_max) beside the north wall. */
static void test_analytic_brake_stays_inside_the_arena(void **st) {
    fx_planner_t *f = *st;
    arm_planner_default_settings(&f->set); /* the defaults, not deterministic */
    fx_planner_start(f, 2);
    const double x[4] = { 3.5, 5.5, 6.5, 0.9 }; /* vx beyond 2 v_max: rejected */
    memcpy(f->team.robot_x[0], x, sizeof x);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_REJECTED_INPUT);
    for (int l = 0; l < plan.horizon; l++)
        for (int k = 0; k <= 100; k++) {
            double tt = k / 100.0;
            assert_true(plan.x[0][l][2] + plan.x[0][l][3] * tt + 0.5 * plan.u[0][l][1] * tt * tt <=
                        6.75 + 1e-9);
        }
}

/* recover_check (arm_planner_plan_recoverable): a plan whose step-1 state has robot 1
 * 0.55 m (body to face) before env1's lower column at 2.5 m/s cannot be braked (its
 * hardest stop takes v^2 / 2 a_max = 0.625 m) nor turned past the 1.25 m of the column's
 * side in time: trapped. The same speed 1.15 m before it is clear (the analytic brake's
 * 1.25 m is not, a harder one is). In the free row 3, a robot at rest ahead: 0.55 m,
 * trapped (the braking MILP waives segment 0 there and its path is judged on the path);
 * 0.7 m, clear by the hardest brake only (it then turns the robot back 1.25 m, room it
 * has from x = 2). */
static void recoverable_plan(const arm_scenario_t *s, double r1x, double r1y, double r2x,
                             double r2y, arm_plan_t *out) {
    memset(out, 0, sizeof *out);
    out->n_robots = 2;
    out->n_targets = s->n_targets;
    out->horizon = 1;
    const double x1[2][4] = { { r1x, 2.5, r1y, 0.0 }, { r2x, 0.0, r2y, 0.0 } };
    for (int i = 0; i < 2; i++) { /* x(0) is not read */
        memcpy(out->x[i][1], x1[i], sizeof x1[i]);
        memcpy(out->x[i][0], x1[i], sizeof x1[i]);
    }
}

static void test_recover_check_rejects_a_trapped_plan_and_accepts_a_clear_one(void **st) {
    fx_planner_t *f = *st;
    const arm_scenario_t *s = &f->s;
    assert_true(s->obstacle[2][2] && s->obstacle[1][2]); /* the column x in [2, 3], y in [1, 3] */
    assert_true(fabs(s->params.a_max_mps2 - 5.0) < 1e-12 &&
                fabs(s->params.robot_size_m - 0.5) < 1e-12);
    fx_planner_start(f, 2);
    recoverable_plan(s, 1.2, 2.0, 0.5, 5.5, &plan);
    assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan)); /* trapped */
    recoverable_plan(s, 0.6, 2.0, 0.5, 5.5, &plan);
    assert_true(arm_planner_plan_recoverable(f->p, &f->team, &plan)); /* clear */
    recoverable_plan(s, 2.0, 3.5, 3.05, 3.5, &plan); /* free row 3, robot 2 0.55 m ahead */
    assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan));
    recoverable_plan(s, 2.0, 3.5, 3.2, 3.5, &plan); /* 0.7 m ahead */
    assert_true(arm_planner_plan_recoverable(f->p, &f->team, &plan));
    f->team.robot_alive[1] = false; /* the sim's brake: robot 2 stays at rest */
    assert_true(arm_planner_plan_recoverable(f->p, &f->team, &plan));
    f->team.robot_alive[1] = true;
    recoverable_plan(s, 6.2, 3.5, 0.5, 5.5, &plan); /* 0.55 m before the east wall */
    assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan));
    plan.horizon = 0;
    assert_true(arm_planner_plan_recoverable(f->p, &f->team, &plan)); /* no x(1) */
    plan.n_robots = 3;
    assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan));
    assert_false(arm_planner_plan_recoverable(f->p, &f->team, NULL));
}

/* recover_check follows the plan's own path before braking: in the free row 3 robot 1 at
 * 2.5 m/s 0.55 m behind robot 2 at rest is trapped when both brake, but the plan's step 1
 * (robot 1 braking at a_max, robot 2 pulling away at 2.5 m/s^2: gap at least 0.13 m) leaves
 * them diverging with room to stop (x(2): robot 1 at 2.0 going west, robot 2 at 4.3 going
 * east). The same plan with both inputs 0 at step 1 runs robot 1 into robot 2: trapped. */
static void test_recover_check_follows_the_plan_before_braking(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    for (int pass = 0; pass < 2; pass++) {
        recoverable_plan(&f->s, 2.0, 3.5, 3.05, 3.5, &plan);
        plan.horizon = 2;
        const double ux[2] = { pass == 0 ? -5.0 : 0.0, pass == 0 ? 2.5 : 0.0 };
        for (int i = 0; i < 2; i++) {
            plan.u[i][1][0] = ux[i];
            double r = plan.x[i][1][0], v = plan.x[i][1][1];
            plan.x[i][2][0] = r + v + 0.5 * ux[i]; /* T = 1 s */
            plan.x[i][2][1] = v + ux[i];
            plan.x[i][2][2] = plan.x[i][1][2];
        }
        if (pass == 0) {
            assert_true(fabs(plan.x[0][2][0] - 2.0) < 1e-12 && fabs(plan.x[1][2][0] - 4.3) < 1e-12);
            assert_true(arm_planner_plan_recoverable(f->p, &f->team, &plan));
            plan.horizon = 1; /* x(1) alone: both brake, robot 1 cannot stop in 0.55 m */
            assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan));
        } else {
            assert_false(arm_planner_plan_recoverable(f->p, &f->team, &plan));
        }
    }
}

/* continuous off: the paper's sampled model; its plans pass the sampled checker. */
static void test_sampled_only_setting_passes_the_sampled_checker(void **st) {
    fx_planner_t *f = *st;
    f->set.continuous = false;
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    arm_check_report_t rep;
    arm_check_opts_t o = { .continuous = false };
    int rc = arm_check_plan_opts(&f->s, &f->team, &plan, &o, &rep);
    if (rc != ARM_OK) fail_msg("checker: %s", rep.first);
    assert_int_equal(plan.guarantee, ARM_GUARANTEE_SAMPLES); /* and says so */
}

/* The default model: a plan clear of the predicted human between the instants too, and
 * declared so; with human_continuous off the same step promises PATHS. */
static void test_default_plan_is_guaranteed_between_instants(void **st) {
    fx_planner_t *f = *st;
    for (int pass = 0; pass < 2; pass++) {
        f->set.human_continuous = pass == 0;
        fx_planner_start(f, 2);
        assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
        assert_true(solved(&plan));
        assert_int_equal(plan.guarantee,
                         pass == 0 ? ARM_GUARANTEE_CONTINUOUS : ARM_GUARANTEE_PATHS);
        assert_checked(&f->s, &f->team, &plan); /* the checker reads the guarantee */
        fx_planner_close(f);
    }
}

static void test_human_on_terminal_gives_done(void **st) {
    fx_planner_t *f = *st;
    arm_planner_default_settings(&f->set); /* the defaults, not deterministic */
    fx_planner_start(f, 2);
    f->team.human_cell = f->s.terminal;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(plan.status, ARM_PLAN_DONE);
    assert_int_equal(plan.horizon, 0);
    assert_safe(&f->s, &f->team, &plan);
}

static void test_deterministic_mode_repeats_the_same_plan(void **st) {
    fx_planner_t *f = *st;
    fx_planner_start(f, 2);
    arm_planner_t *q = NULL; /* a second planner of the same settings */
    assert_int_equal(arm_planner_create(&q, &f->s, 2, &f->t, &f->set, NULL, 0), ARM_OK);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(arm_planner_step(q, &f->team, &plan2), ARM_OK);
    assert_int_equal(plan.status, plan2.status);
    assert_int_equal(plan.horizon, plan2.horizon);
    assert_memory_equal(plan.x, plan2.x, sizeof plan.x);
    assert_memory_equal(plan.u, plan2.u, sizeof plan.u);
    assert_memory_equal(plan.target_agent, plan2.target_agent, sizeof plan.target_agent);
    arm_planner_destroy(q);
}

/* The deterministic work bound (det_max_work): a tight bound cuts the search (never more
 * nodes than without it) and the same input still gives the same plan, byte for byte. */
static void test_work_bound_cuts_the_search_and_repeats(void **st) {
    fx_planner_t *f = *st;
    f->set.det_max_work = 0; /* off */
    fx_planner_start(f, 3);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    int free_nodes = plan.nodes;
    fx_planner_close(f);
    f->set.det_max_work = 2e5; /* about 60 iterations of this model */
    fx_planner_start(f, 3);
    arm_planner_t *q = NULL; /* a second planner of the same settings */
    assert_int_equal(arm_planner_create(&q, &f->s, 3, &f->t, &f->set, NULL, 0), ARM_OK);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_int_equal(arm_planner_step(q, &f->team, &plan2), ARM_OK);
    assert_true(plan.nodes <= free_nodes);
    assert_int_equal(plan.status, plan2.status);
    assert_int_equal(plan.horizon, plan2.horizon);
    assert_memory_equal(plan.x, plan2.x, sizeof plan.x);
    assert_memory_equal(plan.u, plan2.u, sizeof plan.u);
    arm_planner_destroy(q);
    f->set.det_max_work = -1;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_planner_validate_settings(&f->set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "det_max_work"));
}

static void test_open_loop_follows_the_first_plan_shifted(void **st) {
    fx_planner_t *f = *st;
    f->set.open_loop = true;
    fx_planner_start(f, 2);
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan), ARM_OK);
    assert_true(solved(&plan));
    /* Step 2, whatever the state: the stored plan from its step 2. */
    f->team.step = 2;
    f->team.human_cell.c = 3; /* the human went elsewhere: ignored in open loop */
    f->team.human_cell.r = 0;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan2), ARM_OK);
    assert_int_equal(plan2.horizon, plan.horizon - 2);
    assert_memory_equal(plan2.x[0][0], plan.x[0][2], sizeof plan.x[0][2]);
    assert_memory_equal(plan2.u[1][0], plan.u[1][2], sizeof plan.u[1][2]);
    /* Past its end: braking. */
    f->team.step = plan.horizon + 3;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan2), ARM_OK);
    assert_int_equal(plan2.status, ARM_PLAN_FALLBACK_BRAKE);
    /* A new mission solves again. */
    f->team.mission_id++;
    f->team.step = 0;
    f->team = fx_start_state(&f->s, 2);
    f->team.mission_id = 99;
    assert_int_equal(arm_planner_step(f->p, &f->team, &plan2), ARM_OK);
    assert_true(solved(&plan2));
}

/* ---- robots that are not alive (TEAM_STATE robot_alive = 0) ----------------------- */

static int targets_of(const arm_plan_t *p, int robot) {
    int n = 0;
    for (int e = 0; e < p->n_targets; e++) n += p->target_agent[e] == robot;
    return n;
}

/* Plan the start of the fixture's scenario (a fresh planner, 2 robots) with the robots of
 * dead_mask (bit i = robot i, 0-based) not alive, the first of them at x_dead when given;
 * the plan is checked. */
static void plan_with_dead(fx_planner_t *f, unsigned dead_mask, const double x_dead[4],
                           arm_plan_t *out) {
    fx_planner_close(f);
    f->set.stall_nodes = 0; /* search to the node limit: the allocation is the point here */
    f->set.det_max_nodes = 3000;
    fx_planner_start(f, 2);
    for (int i = 0, first = 1; i < 2; i++) {
        if (!((dead_mask >> i) & 1u)) continue;
        f->team.robot_alive[i] = false;
        if (x_dead && first) memcpy(f->team.robot_x[i], x_dead, sizeof f->team.robot_x[i]);
        first = 0;
    }
    assert_int_equal(arm_planner_step(f->p, &f->team, out), ARM_OK);
    assert_true(solved(out));
    assert_checked(&f->s, &f->team, out);
}

static void test_dead_robot_takes_no_target_and_stays_braked(void **st) {
    fx_planner_t *f = *st;
    plan_with_dead(f, 0u, NULL, &plan);
    int r = targets_of(&plan, 0) >= 1 ? 0 : 1; /* alive, robot r takes a target */
    assert_true(targets_of(&plan, r) >= 1);
    plan_with_dead(f, 1u << r, NULL, &plan2);
    assert_int_equal(targets_of(&plan2, r), 0);
    /* one robot fewer cannot do better (the checker has held robot 2 linked to the human
     * on its own: the dead robot relays nothing) */
    assert_true(plan2.objective >= plan.objective - 1e-6);
    for (int l = 0; l <= plan2.horizon; l++) { /* at rest on its cell throughout */
        assert_float_equal(plan2.x[r][l][0], f->team.robot_x[r][0], 1e-9);
        assert_float_equal(plan2.x[r][l][2], f->team.robot_x[r][2], 1e-9);
        assert_float_equal(plan2.x[r][l][1], 0.0, 1e-9);
        assert_float_equal(plan2.x[r][l][3], 0.0, 1e-9);
    }
}

static void test_dead_robot_moving_is_braked_to_rest_in_one_step(void **st) {
    const double x[4] = { 2.5, 1.0, 0.5, 0.4 }; /* robot 1 coasting east-north */
    plan_with_dead(*st, 1u, x, &plan);
    assert_float_equal(plan.u[0][0][0], -1.0, 1e-9); /* u = -v / T */
    assert_float_equal(plan.u[0][0][1], -0.4, 1e-9);
    assert_float_equal(plan.x[0][1][0], 3.0, 1e-9);
    assert_float_equal(plan.x[0][1][2], 0.7, 1e-9);
    for (int l = 1; l <= plan.horizon; l++) {
        assert_float_equal(plan.x[0][l][1], 0.0, 1e-9);
        assert_float_equal(plan.x[0][l][3], 0.0, 1e-9);
    }
    assert_int_equal(targets_of(&plan, 0), 0);
}

/* A live robot whose straight way to its target passes a dead robot keeps clear of it
 * (the checker's robot-robot family, between the samples too). */
static void test_live_robot_keeps_clear_of_a_dead_one(void **st) {
    fx_planner_t *f = *st;
    /* robot 2 starts at (0.5, 2.5); park dead robot 1 at (1.5, 2.5), east of it */
    const double x[4] = { 1.5, 0.0, 2.5, 0.0 };
    plan_with_dead(f, 1u, x, &plan);
    double sz = f->s.params.robot_size_m;
    for (int l = 1; l <= plan.horizon; l++) {
        double d = fmax(fabs(plan.x[1][l][0] - 1.5), fabs(plan.x[1][l][2] - 2.5));
        assert_true(d >= sz - 1e-6);
    }
}

static void test_all_robots_dead_gives_a_braking_plan(void **st) {
    plan_with_dead(*st, 3u, NULL, &plan);
    assert_int_equal(targets_of(&plan, 0) + targets_of(&plan, 1), 0);
    for (int i = 0; i < 2; i++)
        for (int l = 0; l < plan.horizon; l++) {
            assert_float_equal(plan.u[i][l][0], 0.0, 1e-12);
            assert_float_equal(plan.u[i][l][1], 0.0, 1e-12);
        }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_settings_are_valid),
        cmocka_unit_test(test_each_bad_setting_is_named),
        cmocka_unit_test(test_create_rejects_table_of_another_layout),
        FX_ENV1_TEST(test_stop_flag_ends_the_search),
        FX_ENV1_TEST(test_env1_start_two_robots_plan_passes_checker),
        FX_ENV2_TEST(test_env2_start_two_robots_plan_passes_checker),
        FX_ENV1_TEST(test_env1_start_one_robot_plan_passes_checker),
        FX_ENV1_TEST(test_env1_start_three_robots_plan_passes_checker),
        FX_ENV2_TEST(test_env2_start_three_robots_plan_passes_checker),
        FX_ENV1_TEST(test_mission_steps_all_pass_checker),
        FX_ENV1_TEST(test_target_only_a_robot_can_take_is_assigned_to_a_robot),
        FX_ENV2_TEST(test_prediction_taking_every_target_leaves_none_to_robots),
        FX_ENV1_TEST(test_infeasible_instance_falls_back_to_a_safe_braking_plan),
        FX_ENV1_TEST(test_bad_team_states_are_rejected_counted_and_answered_safely),
        FX_ENV1_TEST(test_nan_state_hold_uses_the_last_valid_state),
        FX_ENV1_TEST(test_infeasible_step_falls_back_to_the_shifted_previous_plan),
        FX_ENV1_TEST(test_brake_from_overlapping_robots_does_not_deepen_the_overlap),
        FX_ENV1_TEST(test_analytic_brake_stays_inside_the_arena),
        FX_ENV2_TEST(test_sampled_only_setting_passes_the_sampled_checker),
        FX_ENV1_TEST(test_recover_check_rejects_a_trapped_plan_and_accepts_a_clear_one),
        FX_ENV1_TEST(test_recover_check_follows_the_plan_before_braking),
        FX_ENV1_TEST(test_default_plan_is_guaranteed_between_instants),
        FX_ENV1_TEST(test_human_on_terminal_gives_done),
        FX_ENV2_TEST(test_deterministic_mode_repeats_the_same_plan),
        FX_ENV1_TEST(test_work_bound_cuts_the_search_and_repeats),
        FX_ENV1_TEST(test_open_loop_follows_the_first_plan_shifted),
        FX_ENV1_TEST(test_dead_robot_takes_no_target_and_stays_braked),
        FX_ENV1_TEST(test_dead_robot_moving_is_braked_to_rest_in_one_step),
        FX_ENV1_TEST(test_live_robot_keeps_clear_of_a_dead_one),
        FX_ENV1_TEST(test_all_robots_dead_gives_a_braking_plan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
