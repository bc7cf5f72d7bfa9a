/*
 * The plan checker catches each violation family. Every case starts from one hand-made plan
 * that satisfies PLANNER_MODEL.md (checked by the first test) and breaks exactly one thing;
 * the test then asserts that the checker reports that family and no other. No MILP here.
 *
 * The tiny world (arena 7 x 7, T = 1, horizon_max = 4, obstacles (4,4) (4,5), F (6,6)):
 *   targets: 0 B (0,1)  1 A (2,0)  2 A (5,0)  3 B (6,3) (3 already captured)
 *   human prediction (truncated at N = 4): (0,1) (0,1) (0,2) (0,3) (0,4): it collects
 *     target 0 at step 1 (a stay followed by moves), then walks north along column 0;
 *   robot 1: holds at (2.0, 2.5), beside the human's column (1.5 m away, the safety box
 *     half-width along x is 1.455 m), linked to the human at every step;
 *   robot 2: waits at (2.1, 0.5) inside target 1's cell (takes it at step 1), then
 *     u = (-2, 1), (3, -1) brings it to (0.6, 1.5) at step 4.
 *   J = 0.01 * (2 + 3 + 1 + 1) - 5 * 2 = -9.93.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "planner/checker.h"

typedef struct fixture {
    arm_scenario_t scn;
    arm_team_state_t team;
    arm_plan_t plan;
    arm_check_report_t rep;
} fixture_t;

/* |a - b| <= eps in double precision (this cmocka has only a float comparison). */
#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line) {
    if (!(fabs(a - b) <= eps)) {
        print_error("%s:%d: %.12g != %.12g (eps %g)\n", file, line, a, b, eps);
        fail();
    }
}

static const double R2_U[4][2] = { { 0, 0 }, { 0, 0 }, { -2, 1 }, { 3, -1 } };
static const double ZERO_U[4][2] = { { 0, 0 } };

/* Give robot i the start x0 (in the team state and the plan) and the inputs u[0..N-1];
 * states follow the double integrator with T = 1. */
static void set_robot(fixture_t *f, int i, const double x0[4], const double (*u)[2]) {
    arm_plan_t *p = &f->plan;
    memcpy(f->team.robot_x[i], x0, sizeof(double) * 4);
    memcpy(p->x[i][0], x0, sizeof(double) * 4);
    for (int l = 0; l < p->horizon; l++) {
        const double *x = p->x[i][l];
        double *y = p->x[i][l + 1];
        p->u[i][l][0] = u[l][0];
        p->u[i][l][1] = u[l][1];
        y[0] = x[0] + x[1] + 0.5 * u[l][0];
        y[1] = x[1] + u[l][0];
        y[2] = x[2] + x[3] + 0.5 * u[l][1];
        y[3] = x[3] + u[l][1];
    }
}

static void set_human_path(fixture_t *f, const arm_cell_t *cells, int n) {
    f->plan.n_pred = n;
    for (int l = 0; l < n; l++) {
        f->plan.human_pred_cell[l] = cells[l];
        f->plan.human_pred[l][0] = cells[l].c + 0.5;
        f->plan.human_pred[l][1] = cells[l].r + 0.5;
    }
    f->team.human_cell = cells[0];
}

static void fixture_make(fixture_t *f) {
    memset(f, 0, sizeof *f);
    arm_params_t *p = &f->scn.params;
    p->sample_period_s = 1.0;
    p->substeps = 10;
    p->max_steps = 30;
    p->horizon_max = 4;
    p->robot_size_m = 0.5;
    p->human_size_x_m = 0.41;
    p->human_size_y_m = 0.29;
    p->v_max_mps = 2.5;
    p->a_max_mps2 = 5.0;
    p->comm_radius_m = 4.0;
    p->gamma_u = 0.01;
    p->gamma_t = 5.0;
    strcpy(f->scn.name, "tiny");
    f->scn.obstacle[4][4] = 1;
    f->scn.obstacle[5][4] = 1;
    f->scn.terminal = (arm_cell_t){ 6, 6 };
    f->scn.n_targets = 4;
    f->scn.targets[0] = (arm_target_t){ ARM_TARGET_B, { 0, 1 } };
    f->scn.targets[1] = (arm_target_t){ ARM_TARGET_A, { 2, 0 } };
    f->scn.targets[2] = (arm_target_t){ ARM_TARGET_A, { 5, 0 } };
    f->scn.targets[3] = (arm_target_t){ ARM_TARGET_B, { 6, 3 } };
    f->scn.n_robots = 2;
    f->scn.human_start = (arm_cell_t){ 0, 1 };

    f->team.utime = 7000000;
    f->team.mission_id = 42;
    f->team.step = 7;
    f->team.remaining = 0x7; /* target 3 captured */
    f->team.n_robots = 2;
    for (int i = 0; i < ARM_MAX_ROBOTS; i++) f->team.robot_alive[i] = true;

    arm_plan_t *pl = &f->plan;
    pl->utime = f->team.utime;
    pl->mission_id = f->team.mission_id;
    pl->step = f->team.step;
    pl->n_robots = 2;
    pl->horizon = 4;
    pl->pred_truncated = true;
    static const arm_cell_t path[5] = { { 0, 1 }, { 0, 1 }, { 0, 2 }, { 0, 3 }, { 0, 4 } };
    set_human_path(f, path, 5);
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    const double x2[4] = { 2.1, 0, 0.5, 0 };
    set_robot(f, 0, x1, ZERO_U);
    set_robot(f, 1, x2, R2_U);
    pl->n_targets = 4;
    for (int e = 0; e < 4; e++) {
        pl->target_agent[e] = ARM_AGENT_NONE;
        pl->target_step[e] = 0;
    }
    pl->target_agent[0] = 2; /* the human */
    pl->target_step[0] = 1;
    pl->target_agent[1] = 1; /* robot 2 */
    pl->target_step[1] = 1;
    pl->status = ARM_PLAN_OPTIMAL;
    pl->guarantee = ARM_GUARANTEE_CONTINUOUS;
    pl->objective = 0.01 * 7 - 5.0 * 2;
}

static int setup(void **state) {
    static fixture_t f;
    fixture_make(&f);
    *state = &f;
    return 0;
}

static void print_report(const arm_check_report_t *rep) {
    for (int k = 0; k < rep->n_msgs; k++) print_message("  %s\n", rep->msg[k]);
}

/* Exactly family fam is reported (at least once), no other. */
static void assert_only(const arm_check_report_t *rep, int rc, arm_check_family_t fam) {
    if (rep->count[fam] == 0 || rep->n_violations != rep->count[fam]) print_report(rep);
    assert_int_equal(rc, ARM_ERR_INVALID);
    assert_true(rep->count[fam] > 0);
    assert_int_equal(rep->n_violations, rep->count[fam]);
    assert_true(strstr(rep->first, arm_check_family_name(fam)) == rep->first);
}

static void check_only(fixture_t *f, arm_check_family_t fam) {
    int rc = arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, fam);
}

static void assert_clean(fixture_t *f, int rc) {
    if (rc != ARM_OK) print_report(&f->rep);
    assert_int_equal(rc, ARM_OK);
    assert_int_equal(f->rep.n_violations, 0);
    assert_string_equal(f->rep.first, "");
}

/* ---- the valid plan ---------------------------------------------------------------- */

static void test_valid_plan_passes(void **state) {
    fixture_t *f = *state;
    int rc = arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_clean(f, rc);
    assert_near(f->rep.objective_recomputed, -9.93, 1e-12);
    assert_int_equal(f->rep.human_collect_step[0], 1);
    assert_int_equal(f->rep.human_maybe, 0);
}

static void test_null_arguments_rejected(void **state) {
    fixture_t *f = *state;
    assert_int_equal(arm_check_plan(NULL, &f->team, &f->plan, &f->rep), ARM_ERR_INVALID);
    assert_int_equal(arm_check_plan(&f->scn, &f->team, &f->plan, NULL), ARM_ERR_INVALID);
    assert_int_equal(arm_check_plan_safety(&f->scn, NULL, &f->plan, &f->rep), ARM_ERR_INVALID);
}

/* ---- structural -------------------------------------------------------------------- */

static void test_structure_horizon_over_capacity(void **state) {
    fixture_t *f = *state;
    f->plan.horizon = ARM_MAX_HORIZON + 1;
    check_only(f, ARM_CHECK_STRUCTURE);
}

static void test_structure_horizon_over_horizon_max(void **state) {
    fixture_t *f = *state;
    f->scn.params.horizon_max = 3;
    check_only(f, ARM_CHECK_STRUCTURE);
}

static void test_structure_robot_count_mismatch(void **state) {
    fixture_t *f = *state;
    f->team.n_robots = 3;
    check_only(f, ARM_CHECK_STRUCTURE);
}

static void test_structure_wrong_step_answered(void **state) {
    fixture_t *f = *state;
    f->plan.step = 6;
    check_only(f, ARM_CHECK_STRUCTURE);
}

static void test_finite_nan_state(void **state) {
    fixture_t *f = *state;
    f->plan.x[1][2][0] = NAN;
    check_only(f, ARM_CHECK_FINITE);
}

static void test_finite_infinite_objective(void **state) {
    fixture_t *f = *state;
    f->plan.objective = -INFINITY;
    check_only(f, ARM_CHECK_FINITE);
}

/* ---- human prediction -------------------------------------------------------------- */

static void test_prediction_must_start_at_measured_cell(void **state) {
    fixture_t *f = *state;
    f->team.human_cell = (arm_cell_t){ 0, 0 };
    check_only(f, ARM_CHECK_PREDICTION);
}

static void test_prediction_untruncated_must_end_at_terminal(void **state) {
    fixture_t *f = *state;
    f->plan.pred_truncated = false;
    check_only(f, ARM_CHECK_PREDICTION);
}

/* A stay on a cell with no target, followed by moves, cannot come from Algorithm 1. */
static void test_prediction_stay_without_target(void **state) {
    fixture_t *f = *state;
    f->scn.targets[0].cell = (arm_cell_t){ 1, 6 }; /* target 0 away from the stay */
    f->plan.target_agent[0] = ARM_AGENT_NONE;
    f->plan.objective += 5.0;
    check_only(f, ARM_CHECK_PREDICTION);
}

/* ---- robots ------------------------------------------------------------------------ */

static void test_initial_state_differs(void **state) {
    fixture_t *f = *state;
    f->team.robot_x[0][2] += 0.01;
    check_only(f, ARM_CHECK_INITIAL);
    assert_near(f->rep.worst[ARM_CHECK_INITIAL], 0.01, 1e-9);
}

static void test_dynamics_violated(void **state) {
    fixture_t *f = *state;
    f->plan.x[1][3][1] += 1e-3; /* vx at step 3: breaks steps 3 and 4 */
    check_only(f, ARM_CHECK_DYNAMICS);
    assert_near(f->rep.worst[ARM_CHECK_DYNAMICS], 1e-3, 1e-9);
}

static void test_dynamics_within_tolerance_passes(void **state) {
    fixture_t *f = *state;
    f->plan.x[1][3][0] += 5e-7;
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
}

static void test_input_bound_violated(void **state) {
    fixture_t *f = *state;
    f->scn.params.a_max_mps2 = 2.5; /* robot 2 uses u_x = 3 at step 3 */
    check_only(f, ARM_CHECK_INPUT);
    assert_int_equal(f->rep.count[ARM_CHECK_INPUT], 1);
    assert_near(f->rep.worst[ARM_CHECK_INPUT], 0.5, 1e-12);
}

static void test_velocity_octagon_violated(void **state) {
    fixture_t *f = *state;
    /* v = (-2, 1) at step 3 is inside the 2.5 octagon, outside the 2.2 one */
    f->scn.params.v_max_mps = 2.2;
    check_only(f, ARM_CHECK_VELOCITY);
    assert_int_equal(f->rep.count[ARM_CHECK_VELOCITY], 1);
}

/* The octagon, not the disc. Robot 1 accelerates by a for one step, brakes by -a the next:
 * its velocity at step 1 is a. a = (2.45, 0) (toward a vertex) passes; a of speed 2.4 at
 * 22.5 deg (toward a facet normal: the facet lies at 2.5 cos(22.5) = 2.31) fails although
 * it is inside the disc of radius 2.5. */
static void octagon_case(fixture_t *f, double ax, double ay) {
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    const double u[4][2] = { { ax, ay }, { -ax, -ay }, { 0, 0 }, { 0, 0 } };
    f->scn.params.comm_radius_m = 20; /* keep links out of the picture */
    set_robot(f, 0, x1, u);
    f->plan.objective = 0.01 * (7 + 2 * (fabs(ax) + fabs(ay))) - 10;
}

static void test_velocity_octagon_shape(void **state) {
    fixture_t *f = *state;
    octagon_case(f, 2.45, 0);
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    octagon_case(f, 2.4 * cos(M_PI / 8), 2.4 * sin(M_PI / 8));
    check_only(f, ARM_CHECK_VELOCITY);
    assert_int_equal(f->rep.count[ARM_CHECK_VELOCITY], 1);
    assert_near(f->rep.worst[ARM_CHECK_VELOCITY], 2.4 - 2.5 * cos(M_PI / 8), 1e-9);
}

/* ---- collision freedom ------------------------------------------------------------- */

static void test_arena_violated(void **state) {
    fixture_t *f = *state;
    const double x2[4] = { 2.1, 0, 0.2, 0 }; /* body below y = 0 at steps 1 and 2 */
    set_robot(f, 1, x2, R2_U);
    check_only(f, ARM_CHECK_ARENA);
    assert_int_equal(f->rep.count[ARM_CHECK_ARENA], 2);
    assert_near(f->rep.worst[ARM_CHECK_ARENA], 0.05, 1e-9);
}

static void test_obstacle_overlap(void **state) {
    fixture_t *f = *state;
    f->scn.obstacle[2][2] = 1; /* cell [2,3]x[2,3]: robot 1's body at (2, 2.5) overlaps it */
    check_only(f, ARM_CHECK_OBSTACLE);
    /* at steps 1..4, and between them over steps 1..3 (step 0 starts inside: waived) */
    assert_int_equal(f->rep.count[ARM_CHECK_OBSTACLE], 4 + 3);
    assert_near(f->rep.worst[ARM_CHECK_OBSTACLE], 0.25, 1e-12);
    arm_check_opts_t o = { .continuous = false };
    int rc = arm_check_plan_opts(&f->scn, &f->team, &f->plan, &o, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_OBSTACLE);
    assert_int_equal(f->rep.count[ARM_CHECK_OBSTACLE], 4);
}

/* Touching an obstacle is allowed: robot 1 held at (2.25, 2.5) has its body's left edge
 * on x = 2, the right edge of obstacle (1, 2); 1 mm further left overlaps. */
static void test_obstacle_touching_passes(void **state) {
    fixture_t *f = *state;
    const double x_touch[4] = { 2.25, 0, 2.5, 0 }, x_in[4] = { 2.249, 0, 2.5, 0 };
    f->scn.obstacle[2][1] = 1;
    set_robot(f, 0, x_touch, ZERO_U);
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    set_robot(f, 0, x_in, ZERO_U);
    check_only(f, ARM_CHECK_OBSTACLE);
    assert_near(f->rep.worst[ARM_CHECK_OBSTACLE], 1e-3, 1e-9);
}

static void test_robot_robot_overlap(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    set_robot(f, 1, x1, ZERO_U); /* both robots hold the same spot */
    f->plan.target_agent[1] = ARM_AGENT_NONE;
    f->plan.objective = -5.0;
    check_only(f, ARM_CHECK_ROBOT_ROBOT);
    /* at steps 1..4 and between them over steps 1..3 (step 0 overlaps: waived) */
    assert_int_equal(f->rep.count[ARM_CHECK_ROBOT_ROBOT], 4 + 3);
    assert_near(f->rep.worst[ARM_CHECK_ROBOT_ROBOT], 0.5, 1e-12);
}

/* ---- between sampling instants ----------------------------------------------------- */

/* The human walks east along row 3, (1,3) -> (2,3) over step 1, while robot 1 dives south
 * across her row at x = 2.3: clear of her safety box at every sample (1.5 m above, then
 * below), through her body at t ~ 1.6 s. HUMAN_SAFETY counts it for a CONTINUOUS plan,
 * not for one that promises less (PATHS, FIRST_STEP: it is not in step 0). */
static void walk_across_the_human(fixture_t *f) {
    static const arm_cell_t path[5] = { { 1, 3 }, { 1, 3 }, { 2, 3 }, { 3, 3 }, { 3, 3 } };
    set_human_path(f, path, 5);
    const double x1[4] = { 2.3, 0, 6.5, -1.5 };
    const double u[4][2] = { { 0, 0 }, { 0, -3 }, { 0, 3 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
}

static int human_msgs_between(const arm_check_report_t *rep, const char *what) {
    int n = 0;
    for (int k = 0; k < rep->n_msgs; k++)
        n +=
            strstr(rep->msg[k], "human safety") == rep->msg[k] && strstr(rep->msg[k], what) != NULL;
    return n;
}

static void test_human_body_crossed_between_instants(void **state) {
    fixture_t *f = *state;
    walk_across_the_human(f);
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 1);
    assert_int_equal(human_msgs_between(&f->rep, "between steps 1 and 2"), 1);
    assert_true(f->rep.worst[ARM_CHECK_HUMAN_SAFETY] > 0.2);
}

static void test_human_between_follows_the_plan_guarantee(void **state) {
    fixture_t *f = *state;
    walk_across_the_human(f);
    f->plan.guarantee = ARM_GUARANTEE_PATHS;
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 0);
    f->plan.guarantee = ARM_GUARANTEE_FIRST_STEP;
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 0);
    /* the same dive one step earlier, in step 0: CONTINUOUS checks it */
    f->plan.guarantee = ARM_GUARANTEE_CONTINUOUS;
    static const arm_cell_t path[5] = { { 1, 3 }, { 2, 3 }, { 3, 3 }, { 3, 3 }, { 3, 3 } };
    set_human_path(f, path, 5);
    const double x1[4] = { 2.3, 0, 5.0, -1.5 };
    const double u[4][2] = { { 0, -3 }, { 0, 3 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 1);
    assert_int_equal(human_msgs_between(&f->rep, "between steps 0 and 1"), 1);
    f->plan.guarantee = ARM_GUARANTEE_FIRST_STEP;
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 0);
}

/* FIRST_STEP: obstacles between the instants of step 0 only (robot 1 cuts a corner in
 * step 1 of this plan: not counted; a CONTINUOUS plan counts it). */
static void test_first_step_guarantee_checks_step_zero_only(void **state) {
    fixture_t *f = *state;
    f->scn.obstacle[3][3] = 1;
    const double x1[4] = { 1.75, 0, 2.5, 0 }; /* the corner cut below, one step later */
    const double u[4][2] = { { 1.5, 0 }, { -3, 1.5 }, { 1.5, -1.5 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    f->plan.guarantee = ARM_GUARANTEE_CONTINUOUS;
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    int cont = f->rep.count[ARM_CHECK_OBSTACLE];
    f->plan.guarantee = ARM_GUARANTEE_FIRST_STEP;
    arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_true(cont >= 1);
    assert_int_equal(f->rep.count[ARM_CHECK_OBSTACLE], 0);
}

/* Judged by the safety check with continuous set, which has no target, link or objective
 * rules: only robot 1's path changes here. */
static int check_continuous(fixture_t *f, bool continuous) {
    arm_check_opts_t o = { .continuous = continuous };
    return arm_check_plan_safety_opts(&f->scn, &f->team, &f->plan, &o, &f->rep);
}

/* Robot 1 from (2.5, 2.5) at v = (1.5, 0) to (2.5, 3.25) (u = (-3, 1.5)), then to rest at
 * (1.75, 4): every sample is clear of obstacle (3, 3) (grown by the body: [2.75, 4.25]^2),
 * the curve between steps 0 and 1 cuts its corner (by 8.3 cm at t = 2/3 s; the check's
 * instants, every T/64, see 8.07 cm). */
static void test_continuous_obstacle_corner_cut(void **state) {
    fixture_t *f = *state;
    f->scn.obstacle[3][3] = 1;
    const double x1[4] = { 2.5, 1.5, 2.5, 0 };
    const double u[4][2] = { { -3, 1.5 }, { 1.5, -1.5 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    assert_clean(f, check_continuous(f, false));
    int rc = check_continuous(f, true);
    assert_only(&f->rep, rc, ARM_CHECK_OBSTACLE);
    assert_int_equal(f->rep.count[ARM_CHECK_OBSTACLE], 1);
    assert_true(f->rep.worst[ARM_CHECK_OBSTACLE] > 0.08 &&
                f->rep.worst[ARM_CHECK_OBSTACLE] < 0.0834);
    assert_non_null(strstr(f->rep.first, "between steps 0 and 1"));
}

/* Robot 1 reaches y = 6.5 at 1.5 m/s and turns back (u_y = -3): the samples are inside the
 * arena, the apex y = 6.875 at t = 0.5 s is 12.5 cm beyond 7 - s/2 (exact). */
static void test_continuous_arena_apex(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 2.0, 0, 5.75, 0 };
    const double u[4][2] = { { 0, 1.5 }, { 0, -3 }, { 0, 1.5 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    assert_clean(f, check_continuous(f, false));
    int rc = check_continuous(f, true);
    assert_only(&f->rep, rc, ARM_CHECK_ARENA);
    assert_int_equal(f->rep.count[ARM_CHECK_ARENA], 1);
    assert_near(f->rep.worst[ARM_CHECK_ARENA], 0.125, 1e-12);
    assert_non_null(strstr(f->rep.first, "between steps 1 and 2"));
}

/* Robot 2 overtakes robot 1 (held at (2, 3)) along y = 3 between steps 1 and 2: clear at
 * every sample, through robot 1 at t = 0.5 s. */
static void test_continuous_robots_pass_through(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 2.0, 0, 3.0, 0 }, x2[4] = { 4.25, -1.5, 3.0, 0 };
    const double u2[4][2] = { { 0, 0 }, { 0, 0 }, { 1.5, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, ZERO_U);
    set_robot(f, 1, x2, u2);
    assert_clean(f, check_continuous(f, false));
    int rc = check_continuous(f, true);
    assert_only(&f->rep, rc, ARM_CHECK_ROBOT_ROBOT);
    assert_int_equal(f->rep.count[ARM_CHECK_ROBOT_ROBOT], 1);
    assert_near(f->rep.worst[ARM_CHECK_ROBOT_ROBOT], 0.5, 1e-12);
    assert_non_null(strstr(f->rep.first, "between steps 1 and 2"));
}

/* Step 0 starts from the measured state, which may already be in the wrong place: robot 1
 * measured inside obstacle (3, 3)'s body region (by 15 cm) and leaving it; then measured
 * outside with P1 = P0 + v T/2 inside (no side holds for both: its path enters by 11.7 cm
 * whatever it does). Both are waived for step 0 only; the corner-cut case above is not
 * (P0 and P1 share a side). */
static void test_continuous_step_zero_waived_when_measured_inside(void **state) {
    fixture_t *f = *state;
    f->scn.obstacle[3][3] = 1;
    const double x1[4] = { 3.0, 0, 2.9, -1.5 };
    const double u[4][2] = { { 0, 0 }, { 0, 1.5 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    assert_clean(f, check_continuous(f, true));
    const double x1b[4] = { 3.0, 0, 2.7, 1.0 };
    const double ub[4][2] = { { 0, -3 }, { 0, 2 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 0, x1b, ub);
    assert_clean(f, check_continuous(f, true));
}

static void test_human_safety_violated(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 1.9, 0, 2.5, 0 }; /* 1.4 m from the human's column < 1.455 */
    set_robot(f, 0, x1, ZERO_U);
    check_only(f, ARM_CHECK_HUMAN_SAFETY);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 4);
    assert_near(f->rep.worst[ARM_CHECK_HUMAN_SAFETY], 0.055, 1e-9);
}

/* The region at step l is around the human's position at step l - 1, not l: with the
 * human staying on (0,2) at steps 2-3 (collecting target 2 there) and moving to (0,3) at
 * step 4, robot 2 at (0.6, 1.5) at step 4 is 1 m south of h(3) (inside its box) though 2 m
 * from h(4) (outside). */
static void test_human_safety_uses_previous_step(void **state) {
    fixture_t *f = *state;
    /* h(3) = (0,2) instead of (0,3): robot 2 at (0.6, 1.5) at step 4 is 1 m from it */
    static const arm_cell_t path[5] = { { 0, 1 }, { 0, 1 }, { 0, 2 }, { 0, 2 }, { 0, 3 } };
    f->scn.targets[2].cell = (arm_cell_t){ 0, 2 }; /* so that the second stay collects */
    set_human_path(f, path, 5);
    f->plan.target_agent[2] = 2;
    f->plan.target_step[2] = 3;
    f->plan.objective -= 5.0;
    check_only(f, ARM_CHECK_HUMAN_SAFETY);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 1);
    assert_true(strstr(f->rep.first, "robot 2 step 4") != NULL);
}

/* ---- targets ----------------------------------------------------------------------- */

static void test_target_robot_not_in_cell(void **state) {
    fixture_t *f = *state;
    f->plan.target_step[1] = 3; /* robot 2 is at (1.1, 1.0) then, outside [2,3]x[0,1] */
    check_only(f, ARM_CHECK_TARGET);
    assert_near(f->rep.worst[ARM_CHECK_TARGET], 0.9, 1e-9);
}

static void test_target_human_wrong_step(void **state) {
    fixture_t *f = *state;
    f->plan.target_step[0] = 2; /* the prediction collects target 0 at step 1 */
    check_only(f, ARM_CHECK_TARGET);
}

static void test_target_step_out_of_horizon(void **state) {
    fixture_t *f = *state;
    f->plan.target_step[1] = 0; /* step 0 is the measured state, not plannable */
    check_only(f, ARM_CHECK_TARGET);
}

static void test_target_agent_out_of_range(void **state) {
    fixture_t *f = *state;
    f->plan.target_agent[1] = 3; /* agents are -1..2 */
    check_only(f, ARM_CHECK_TARGET);
}

static void test_remaining_only(void **state) {
    fixture_t *f = *state;
    f->team.remaining &= ~(1u << 1); /* target 1 already captured, yet robot 2 takes it */
    check_only(f, ARM_CHECK_REMAINING);
}

static void test_once_robot_takes_human_target(void **state) {
    fixture_t *f = *state;
    /* robot 2 is inside target 0's cell at step 4; the human collects it at step 1 */
    f->plan.target_agent[0] = 1;
    f->plan.target_step[0] = 4;
    check_only(f, ARM_CHECK_ONCE);
}

static void test_once_human_collection_not_assigned(void **state) {
    fixture_t *f = *state;
    f->plan.target_agent[0] = ARM_AGENT_NONE;
    f->plan.objective += 5.0; /* consistent objective: only the allocation is wrong */
    check_only(f, ARM_CHECK_ONCE);
}

/* A truncated prediction that ends staying on a target: a collect or the loop that
 * truncated it. The human may be given it, or nobody; a robot may not. */
static void test_once_ambiguous_tail_stay(void **state) {
    fixture_t *f = *state;
    static const arm_cell_t path[5] = { { 0, 1 }, { 0, 1 }, { 0, 2 }, { 0, 3 }, { 0, 3 } };
    f->scn.targets[2].cell = (arm_cell_t){ 0, 3 };
    set_human_path(f, path, 5);
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    assert_int_equal(f->rep.human_collect_step[2], 4);
    assert_int_equal(f->rep.human_maybe, 1u << 2);
    f->plan.target_agent[2] = 2;
    f->plan.target_step[2] = 4;
    f->plan.objective -= 5.0;
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    f->plan.target_agent[2] = 0; /* robot 1 cannot be in (0,3) anyway: two families */
    int rc = arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_int_equal(rc, ARM_ERR_INVALID);
    assert_true(f->rep.count[ARM_CHECK_ONCE] > 0);
}

/* ---- connectivity ------------------------------------------------------------------ */

static void test_connectivity_lost(void **state) {
    fixture_t *f = *state;
    f->scn.params.comm_radius_m = 3.0; /* the shrunk links to the human no longer reach */
    check_only(f, ARM_CHECK_CONNECTIVITY);
    assert_int_equal(f->rep.count[ARM_CHECK_CONNECTIVITY], 4);
}

/* Connectivity is graph search, not the paper's sufficient degree condition: a chain
 * human - 1 - 2 - 3 (degrees 1, 2, 1 among robots: 1 + 1 < 3) is connected. */
static void test_connectivity_chain_passes(void **state) {
    fixture_t *f = *state;
    const double x2[4] = { 5.0, 0, 2.5, 0 }, x3[4] = { 5.5, 0, 5.5, 0 };
    f->team.n_robots = f->plan.n_robots = 3;
    set_robot(f, 1, x2, ZERO_U);
    set_robot(f, 2, x3, ZERO_U);
    f->plan.target_agent[0] = 3; /* the human is agent n_robots = 3 */
    f->plan.target_agent[1] = ARM_AGENT_NONE;
    f->plan.objective = -5.0;
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    /* and robot 3 one step too far from robot 2 is caught */
    const double x3far[4] = { 5.5, 0, 6.3, 0 };
    set_robot(f, 2, x3far, ZERO_U);
    check_only(f, ARM_CHECK_CONNECTIVITY);
    assert_true(strstr(f->rep.first, "robot 3 cut off") != NULL);
}

/* ---- objective --------------------------------------------------------------------- */

static void test_objective_mismatch(void **state) {
    fixture_t *f = *state;
    f->plan.objective += 1e-3;
    check_only(f, ARM_CHECK_OBJECTIVE);
    assert_near(f->rep.objective_recomputed, -9.93, 1e-12);
}

/* ---- safety check of fallback plans ------------------------------------------------ */

static void test_safety_ignores_milp_only_families(void **state) {
    fixture_t *f = *state;
    f->scn.params.comm_radius_m = 3.0; /* disconnected */
    f->plan.objective = 123;           /* wrong objective */
    f->plan.status = ARM_PLAN_FALLBACK_BRAKE;
    assert_clean(f, arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep));
    assert_near(f->rep.objective_recomputed, 0.07, 1e-12);
}

static void test_safety_catches_dynamics_and_collisions(void **state) {
    fixture_t *f = *state;
    f->plan.x[1][3][1] += 1e-3;
    int rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_DYNAMICS);
    fixture_make(f);
    f->scn.obstacle[2][2] = 1;
    rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_OBSTACLE);
    fixture_make(f);
    /* robot 2 from (2, 1.5) onto robot 1 at (2, 2.5) at step 1, then 1 m above it */
    const double x2[4] = { 2.0, 0, 1.5, 0 };
    const double u2[4][2] = { { 0, 2 }, { 0, -2 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 1, x2, u2);
    rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_ROBOT_ROBOT);
    assert_int_equal(f->rep.count[ARM_CHECK_ROBOT_ROBOT], 1);
}

/* A pair that already overlaps in the measured state: a fallback plan need not separate
 * it, but may not deepen the overlap (held to the step-0 distance instead of s). */
static void test_safety_overlapping_pair_not_worse(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    set_robot(f, 0, x1, ZERO_U);
    const double x2[4] = { 2.2, 0, 2.5, 0 }; /* 0.2 m apart: 0.3 m overlap */
    set_robot(f, 1, x2, ZERO_U);             /* holding: not worse */
    assert_clean(f, arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep));
    const double apart[4][2] = { { 0.4, 0 }, { -0.4, 0 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 1, x2, apart); /* moving apart to 0.6 m */
    assert_clean(f, check_continuous(f, true));
    const double closer[4][2] = { { -0.2, 0 }, { 0.2, 0 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 1, x2, closer); /* 0.1 m apart at step 1, 0 at steps 2..4: deeper */
    int rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_ROBOT_ROBOT);
    assert_int_equal(f->rep.count[ARM_CHECK_ROBOT_ROBOT], 4);
    assert_near(f->rep.worst[ARM_CHECK_ROBOT_ROBOT], 0.2, 1e-9);
    assert_non_null(strstr(f->rep.first, "beyond their overlap"));
    /* a MILP plan must separate them */
    set_robot(f, 1, x2, ZERO_U);
    f->plan.target_agent[1] = ARM_AGENT_NONE;
    f->plan.objective = -5.0;
    check_only(f, ARM_CHECK_ROBOT_ROBOT);
}

/* Human safety in a fallback plan: step 1 only, against the measured human cell. */
static void test_safety_human_region_step_one_only(void **state) {
    fixture_t *f = *state;
    f->plan.n_pred = 0; /* a fallback plan need not carry a prediction */
    /* from 1.5 m to 1.4 m (step 1) and 1.3 m (steps 2..4) from the human at (0.5, 1.5) */
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    const double u[4][2] = { { -0.2, 0 }, { 0, 0 }, { 0.2, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, u);
    int rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_HUMAN_SAFETY);
    assert_int_equal(f->rep.count[ARM_CHECK_HUMAN_SAFETY], 1);
    assert_near(f->rep.worst[ARM_CHECK_HUMAN_SAFETY], 0.055, 1e-9);
}

/* A robot already inside the box in the measured state (the human came to it): a fallback
 * plan may keep it there, not bring it deeper. */
static void test_safety_human_region_not_worse(void **state) {
    fixture_t *f = *state;
    f->plan.n_pred = 0;
    const double x1[4] = { 1.9, 0, 2.5, 0 }; /* 1.4 m from the human: 0.055 m inside */
    set_robot(f, 0, x1, ZERO_U);
    assert_clean(f, arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep));
    const double u[4][2] = { { -0.2, 0 }, { 0.2, 0 }, { 0, 0 }, { 0, 0 } };
    set_robot(f, 0, x1, u); /* 1.3 m at step 1: 0.1 m deeper */
    int rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_HUMAN_SAFETY);
    assert_near(f->rep.worst[ARM_CHECK_HUMAN_SAFETY], 0.1, 1e-9);
    assert_non_null(strstr(f->rep.first, "beyond its depth at step 0"));
}

static void test_safety_hold_horizon_zero(void **state) {
    fixture_t *f = *state;
    f->plan.horizon = 0;
    f->plan.status = ARM_PLAN_DONE;
    assert_clean(f, arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep));
    f->team.robot_x[1][0] = 3.0; /* but x(0) must still be the measured state */
    int rc = arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_INITIAL);
}

/* A REJECTED_INPUT plan answers a state with NaN: those components are not compared. */
static void test_safety_skips_nonfinite_team_components(void **state) {
    fixture_t *f = *state;
    f->team.robot_x[1][1] = NAN;
    f->plan.status = ARM_PLAN_REJECTED_INPUT;
    assert_clean(f, arm_check_plan_safety(&f->scn, &f->team, &f->plan, &f->rep));
    /* the full check would compare it */
    int rc = arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep);
    assert_only(&f->rep, rc, ARM_CHECK_INITIAL);
}

static void test_family_names(void **state) {
    (void)state;
    assert_string_equal(arm_check_family_name(ARM_CHECK_HUMAN_SAFETY), "human safety");
    assert_string_equal(arm_check_family_name(ARM_CHECK_N_FAMILIES), "?");
    for (int k = 0; k < ARM_CHECK_N_FAMILIES; k++)
        assert_true(strlen(arm_check_family_name((arm_check_family_t)k)) > 1);
}

/* ---- why a contact happened (arm_check_contact) -------------------------------------- */

#define HUMAN_OF(f) ((f)->plan.n_robots) /* the human's partner index */

/* Robot 1 drives west at 1 m/s from (1.5, 1.5) into the cell where the human is predicted
 * to stay, and she stays: the plan's own path made the contact. */
static void test_contact_plan_path_into_the_predicted_human(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 1.5, -1.0, 1.5, 0 };
    set_robot(f, 0, x1, ZERO_U);
    arm_contact_report_t r;
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0,
                                       HUMAN_OF(f), 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_PLAN);
    assert_true(r.human_followed);
    assert_near(r.depth, 0.395, 1e-9); /* at t = T on her centre: 0.145 + 0.25 deep in y */
    assert_string_equal(arm_contact_cause_name(r.cause), "plan");
}

/* Robot 1 holds at (2.0, 1.5), 1.5 m east of the human predicted to stay at (0.5, 1.5);
 * she walks east into (1, 1) instead: her deviation, and the robot was outside the box
 * her body swept (its east side at 1.5 + 0.455); at (1.9, 1.5) it was inside. */
static void test_contact_deviation_with_and_without_a_robot_inside(void **state) {
    fixture_t *f = *state;
    const double x1[4] = { 2.0, 0, 1.5, 0 };
    set_robot(f, 0, x1, ZERO_U);
    arm_contact_report_t r;
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 1, 1 }, 0,
                                       HUMAN_OF(f), 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_DEVIATION);
    assert_false(r.human_followed);
    assert_false(r.inside_at_start);
    assert_true(r.depth < 0);
    const double x1b[4] = { 1.9, 0, 1.5, 0 };
    set_robot(f, 0, x1b, ZERO_U);
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 1, 1 }, 0,
                                       HUMAN_OF(f), 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_DEVIATION);
    assert_true(r.inside_at_start);
}

/* The same hold with her on the predicted cell: the plan's path is clear of her, so a
 * contact there is the robot's tracking, not the plan and not her. */
static void test_contact_tracking_when_the_plan_is_clear(void **state) {
    fixture_t *f = *state;
    arm_contact_report_t r;
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0,
                                       HUMAN_OF(f), 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_TRACKING);
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0,
                                       ARM_CHECK_PARTNER_OBSTACLE, 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_TRACKING);
}

/* Obstacle, wall and robot pair: the plan's first step runs into each. */
static void test_contact_plan_path_into_obstacle_wall_and_robot(void **state) {
    fixture_t *f = *state;
    arm_contact_report_t r;
    const double xo[4] = { 3.5, 1.0, 4.5, 0 }; /* east into obstacle (4, 4): box from 3.75 */
    set_robot(f, 0, xo, ZERO_U);
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0,
                                       ARM_CHECK_PARTNER_OBSTACLE, 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_PLAN);
    assert_near(r.depth, 0.75, 1e-9);
    const double xw[4] = { 0.3, -1.0, 2.5, 0 }; /* west out of [0.25, 6.75] */
    set_robot(f, 0, xw, ZERO_U);
    assert_int_equal(arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0,
                                       ARM_CHECK_PARTNER_WALL, 1e-6, &r),
                     ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_PLAN);
    assert_near(r.depth, 0.95, 1e-9);
    const double xr[4] = { 2.1, 0, 1.5, -1.0 }; /* robot 1 south onto robot 2 at (2.1, 0.5) */
    set_robot(f, 0, xr, ZERO_U);
    assert_int_equal(
        arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0, 1, 1e-6, &r),
        ARM_OK);
    assert_int_equal(r.cause, ARM_CONTACT_PLAN);
    assert_near(r.depth, 0.5, 1e-9);
}

static void test_contact_rejects_bad_partners(void **state) {
    fixture_t *f = *state;
    arm_contact_report_t r = { ARM_CONTACT_TRACKING, true, true, 7.0 };
    assert_int_equal(
        arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0, 0, 1e-6, &r),
        ARM_ERR_INVALID); /* itself */
    assert_int_equal(
        arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 2, 0, 1e-6, &r),
        ARM_ERR_INVALID); /* robot 3 of 2 */
    assert_int_equal(
        arm_check_contact(&f->scn, &f->team, &f->plan, (arm_cell_t){ 0, 1 }, 0, -3, 1e-6, &r),
        ARM_ERR_INVALID);
    assert_near(r.depth, 7.0, 0); /* unchanged */
    assert_string_equal(arm_contact_cause_name(ARM_CONTACT_N_CAUSES), "?");
}

#define T(f) cmocka_unit_test_setup(f, setup)

/* ---- robots that are not alive ----------------------------------------------------- */

static void test_target_of_a_dead_robot_is_caught(void **state) {
    fixture_t *f = *state;
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    f->team.robot_alive[1] = false; /* robot 2 holds target 1 */
    check_only(f, ARM_CHECK_TARGET);
    assert_non_null(strstr(f->rep.first, "not alive"));
}

static void test_dead_robot_relays_nothing(void **state) {
    fixture_t *f = *state;
    const double x2[4] = { 5.0, 0, 2.5, 0 }, x3[4] = { 5.5, 0, 5.5, 0 };
    f->team.n_robots = f->plan.n_robots = 3;
    set_robot(f, 1, x2, ZERO_U);
    set_robot(f, 2, x3, ZERO_U);
    f->plan.target_agent[0] = 3;
    f->plan.target_agent[1] = ARM_AGENT_NONE;
    f->plan.objective = -5.0;
    f->team.robot_alive[2] = false; /* the chain's far end: nobody needs it */
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    f->team.robot_alive[2] = true;
    f->team.robot_alive[1] = false; /* the relay of robot 3 */
    check_only(f, ARM_CHECK_CONNECTIVITY);
    assert_non_null(strstr(f->rep.first, "robot 3 cut off"));
}

static void test_dead_robot_exempt_from_obstacles_not_from_pairs(void **state) {
    fixture_t *f = *state;
    f->plan.target_agent[1] = ARM_AGENT_NONE;
    f->plan.objective = 0.01 * 7 - 5.0;
    f->scn.obstacle[0][2] = 1; /* robot 2 starts at (2.1, 0.5): inside it */
    check_only(f, ARM_CHECK_OBSTACLE);
    f->team.robot_alive[1] = false; /* the planner does not move it: not its business */
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
    f->scn.obstacle[0][2] = 0;
    const double x1[4] = { 2.0, 0, 2.5, 0 };
    set_robot(f, 1, x1, ZERO_U); /* the dead robot on robot 1's spot */
    f->plan.objective = -5.0;
    check_only(f, ARM_CHECK_ROBOT_ROBOT);
    f->team.robot_alive[0] = false; /* both dead: nobody plans that pair */
    assert_clean(f, arm_check_plan(&f->scn, &f->team, &f->plan, &f->rep));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        T(test_valid_plan_passes),
        T(test_null_arguments_rejected),
        T(test_structure_horizon_over_capacity),
        T(test_structure_horizon_over_horizon_max),
        T(test_structure_robot_count_mismatch),
        T(test_structure_wrong_step_answered),
        T(test_finite_nan_state),
        T(test_finite_infinite_objective),
        T(test_prediction_must_start_at_measured_cell),
        T(test_prediction_untruncated_must_end_at_terminal),
        T(test_prediction_stay_without_target),
        T(test_initial_state_differs),
        T(test_dynamics_violated),
        T(test_dynamics_within_tolerance_passes),
        T(test_input_bound_violated),
        T(test_velocity_octagon_violated),
        T(test_velocity_octagon_shape),
        T(test_arena_violated),
        T(test_obstacle_overlap),
        T(test_obstacle_touching_passes),
        T(test_robot_robot_overlap),
        T(test_human_body_crossed_between_instants),
        T(test_human_between_follows_the_plan_guarantee),
        T(test_first_step_guarantee_checks_step_zero_only),
        T(test_continuous_obstacle_corner_cut),
        T(test_continuous_arena_apex),
        T(test_continuous_robots_pass_through),
        T(test_continuous_step_zero_waived_when_measured_inside),
        T(test_human_safety_violated),
        T(test_human_safety_uses_previous_step),
        T(test_target_robot_not_in_cell),
        T(test_target_human_wrong_step),
        T(test_target_step_out_of_horizon),
        T(test_target_agent_out_of_range),
        T(test_remaining_only),
        T(test_once_robot_takes_human_target),
        T(test_once_human_collection_not_assigned),
        T(test_once_ambiguous_tail_stay),
        T(test_connectivity_lost),
        T(test_connectivity_chain_passes),
        T(test_target_of_a_dead_robot_is_caught),
        T(test_dead_robot_relays_nothing),
        T(test_dead_robot_exempt_from_obstacles_not_from_pairs),
        T(test_objective_mismatch),
        T(test_safety_ignores_milp_only_families),
        T(test_safety_catches_dynamics_and_collisions),
        T(test_safety_overlapping_pair_not_worse),
        T(test_safety_human_region_step_one_only),
        T(test_safety_human_region_not_worse),
        T(test_safety_hold_horizon_zero),
        T(test_safety_skips_nonfinite_team_components),
        T(test_family_names),
        T(test_contact_plan_path_into_the_predicted_human),
        T(test_contact_deviation_with_and_without_a_robot_inside),
        T(test_contact_tracking_when_the_plan_is_clear),
        T(test_contact_plan_path_into_obstacle_wall_and_robot),
        T(test_contact_rejects_bad_partners),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
