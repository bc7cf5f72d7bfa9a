/* planner/milp: each constraint family on tiny models, solved with GLPK. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include <glpk.h>

#include "core/geometry.h"
#include "planner/milp.h"
#include "tests/planner/planner_fixture.h"

static arm_milp_solution_t sol, sol2;
static arm_scenario_t scn;

static int setup(void **st) {
    (void)st;
    fx_load_scenario(&scn, "env1_sparse");
    return scn.n_targets == 4 ? 0 : -1;
}

static arm_milp_opts_t opts(void) {
    arm_milp_opts_t o = { ARM_CONN_CUTS, 0.02,  0.05,  true,  true, true, true, false, true,
                          false,         false, false, false, true, 0,    true, false, false };
    return o;
}

static arm_milp_limits_t limits(void) {
    arm_milp_limits_t l;
    memset(&l, 0, sizeof l);
    l.deterministic = true;
    l.max_nodes = 5000;
    l.max_iterations = 500000;
    l.mip_gap = 1e-6;
    l.abs_gap = 1e-6;
    l.br_tech = GLP_BR_DTH;
    l.bt_tech = GLP_BT_DFS;
    l.clique_cuts = true;
    return l;
}

/* Problem with the human standing on cell (hc, hr), robots at rest at the given points. */
static arm_milp_problem_t problem(int n, const double (*xy)[2], int N, int hc, int hr,
                                  uint32_t targets) {
    arm_milp_problem_t p;
    memset(&p, 0, sizeof p);
    p.scn = &scn;
    p.n_robots = n;
    p.horizon = N;
    for (int i = 0; i < n; i++) {
        p.x0[i][0] = xy[i][0];
        p.x0[i][2] = xy[i][1];
    }
    for (int l = 0; l <= N; l++) {
        p.human_xy[l][0] = hc + 0.5;
        p.human_xy[l][1] = hr + 0.5;
    }
    p.robot_targets = targets;
    return p;
}

static void solve(const arm_milp_problem_t *p, arm_milp_opts_t o, arm_milp_solution_t *s) {
    arm_milp_t *m = NULL;
    assert_int_equal(arm_milp_create(&m, &scn, p->n_robots, 10), ARM_OK);
    assert_int_equal(arm_milp_build(m, p, &o), ARM_OK);
    arm_milp_limits_t l = limits();
    assert_int_equal(arm_milp_solve(m, &l, s), ARM_OK);
    arm_milp_destroy(m);
}

static void test_dynamics_and_input_bounds_hold(void **st) {
    (void)st;
    const double xy[1][2] = { { 2.5, 0.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 1u << 2); /* target A (3,2) */
    arm_milp_opts_t o = opts();
    o.with_connectivity = false; /* the human at (0,0) is out of link range of (3,2) */
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int l = 0; l < 4; l++) {
        const double *x = sol.x[0][l], *u = sol.u[0][l], *y = sol.x[0][l + 1];
        assert_true(fabs(y[0] - (x[0] + x[1] + u[0] / 2)) < 1e-7);
        assert_true(fabs(y[1] - (x[1] + u[0])) < 1e-7);
        assert_true(fabs(y[2] - (x[2] + x[3] + u[1] / 2)) < 1e-7);
        assert_true(fabs(u[0]) <= 5 + 1e-9 && fabs(u[1]) <= 5 + 1e-9);
    }
}

static void test_reachable_target_is_taken_and_rewarded(void **st) {
    (void)st;
    const double xy[1][2] = { { 2.5, 0.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 1u << 2);
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.target_robot[2], 0);
    int l = sol.target_step[2];
    assert_true(l >= 1 && l <= 4);
    arm_box_t cell = arm_geom_cell_box(scn.targets[2].cell);
    assert_true(arm_geom_box_contains(cell, sol.x[0][l][0], sol.x[0][l][2], 1e-9));
    assert_true(sol.objective < -4.9);
}

static void test_target_outside_the_mask_is_not_taken(void **st) {
    (void)st;
    const double xy[1][2] = { { 2.5, 0.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 0u);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int e = 0; e < 4; e++) assert_int_equal(sol.target_robot[e], -1);
    assert_true(fabs(sol.objective) < 1e-9); /* staying at rest is optimal */
}

static void test_target_is_taken_at_most_once_by_two_robots(void **st) {
    (void)st;
    /* Both robots beside target A (6,1) (robot bodies apart). */
    const double xy[2][2] = { { 5.5, 1.5 }, { 6.5, 2.5 } };
    arm_milp_problem_t p = problem(2, xy, 3, 4, 3, 1u << 3);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.target_robot[3] == 0 || sol.target_robot[3] == 1);
    assert_true(sol.objective > -5.0 - 1e-9 && sol.objective < -4.0);
}

static void test_velocity_stays_in_the_octagon(void **st) {
    (void)st;
    /* Far diagonal target: B (4,6) from (0.5, 2.5): full speed diagonally. */
    const double xy[1][2] = { { 0.5, 2.5 } };
    arm_milp_problem_t p = problem(1, xy, 3, 0, 0, 1u << 0);
    solve(&p, opts(), &sol);
    arm_octagon_t v;
    arm_geom_octagon(2.5, &v);
    for (int l = 1; l <= 3; l++)
        assert_true(arm_geom_octagon_contains(&v, sol.x[0][l][1], sol.x[0][l][3], 1e-7));
}

static void test_obstacle_is_avoided_at_every_instant(void **st) {
    (void)st;
    /* Robot left of the bar (2,1)-(2,2), target A (3,2) right of it. */
    const double xy[1][2] = { { 1.5, 1.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 5, 1u << 2);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.target_robot[2], 0);
    arm_box_t bar = { 2 - 0.25, 3 + 0.25, 1 - 0.25, 3 + 0.25 };
    for (int l = 1; l <= 4; l++)
        assert_false(arm_geom_box_interior(bar, sol.x[0][l][0], sol.x[0][l][2], 1e-7));
}

/* Two robots 0.6 m apart in row 3, each pulled by the rollout's goal term to a point on the
 * other's side (horizon 3, no targets). */
static arm_milp_problem_t swap_problem(void) {
    const double xy[2][2] = { { 3.2, 3.5 }, { 3.8, 3.5 } };
    arm_milp_problem_t p = problem(2, xy, 3, 0, 0, 0u);
    p.goal_weight = 1.0;
    p.has_goal[0] = p.has_goal[1] = true;
    p.goal[0][0] = 4.5, p.goal[0][1] = 3.5;
    p.goal[1][0] = 2.5, p.goal[1][1] = 3.5;
    return p;
}

static void test_robots_keep_their_separation(void **st) {
    (void)st;
    arm_milp_problem_t p = swap_problem();
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int l = 1; l <= 3; l++)
        assert_true(fabs(sol.x[0][l][0] - sol.x[1][l][0]) >= 0.5 - 1e-7 ||
                    fabs(sol.x[0][l][2] - sol.x[1][l][2]) >= 0.5 - 1e-7);
}

static void test_robot_stays_out_of_the_human_safety_box(void **st) {
    (void)st;
    /* Robot just outside the box of a human at (3,3), target A (3,2) right below the human. */
    const double xy[1][2] = { { 3.5, 1.5 } };
    arm_milp_problem_t p = problem(1, xy, 3, 3, 3, 1u << 2);
    solve(&p, opts(), &sol);
    arm_box_t hb = arm_geom_human_safety_box(&scn.params, 3.5, 3.5);
    for (int l = 1; l <= 3; l++)
        assert_false(arm_geom_box_interior(hb, sol.x[0][l][0], sol.x[0][l][2], 1e-7));
    /* (3,2) is reachable only along its bottom strip, below the box. */
    if (sol.target_robot[2] == 0) assert_true(sol.x[0][sol.target_step[2]][2] <= hb.ymin + 1e-7);
}

static void test_connectivity_keeps_a_robot_linked_to_the_human(void **st) {
    (void)st;
    /* One robot, a target far from the human: it may not go there. */
    const double xy[1][2] = { { 2.0, 5.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 5, 1u << 3); /* A (6,1) */
    solve(&p, opts(), &sol);
    assert_int_equal(sol.target_robot[3], -1);
    arm_octagon_t hl;
    arm_geom_human_link_region(&scn.params, &hl);
    for (int l = 1; l <= 4; l++)
        assert_true(
            arm_geom_octagon_contains(&hl, sol.x[0][l][0] - 0.5, sol.x[0][l][2] - 5.5, 1e-7));
    /* Without connectivity it goes. */
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.target_robot[3], 0);
}

static void test_exact_cuts_let_the_human_be_the_hub_degree_does_not(void **st) {
    (void)st;
    /* Robots on both sides of the human, each linked to it, 4 m apart (not linked). */
    const double xy[2][2] = { { 1.3, 3.5 }, { 5.7, 3.5 } };
    arm_milp_problem_t p = problem(2, xy, 1, 3, 3, 0u);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(fabs(sol.objective) < 1e-9); /* nobody moves */
    arm_milp_opts_t o = opts();
    o.connectivity = ARM_CONN_DEGREE;
    solve(&p, o, &sol2);
    assert_int_equal(sol2.result, ARM_MILP_OPTIMAL);
    assert_true(sol2.objective > 1e-3); /* the robots must close in on each other */
}

static void test_three_robot_chain_is_allowed_by_both_conditions(void **st) {
    (void)st;
    /* human - r1 - r2 - r3 in a line, 3 m apart: a path, connected. The paper's condition
     * deg_i + deg_j >= n would need a triangle. */
    const double xy[3][2] = { { 2.5, 0.5 }, { 5.5, 0.5 }, { 5.5, 3.5 } };
    arm_milp_problem_t p = problem(3, xy, 1, 0, 0, 0u);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(fabs(sol.objective) < 1e-9);
    arm_milp_opts_t o = opts();
    o.connectivity = ARM_CONN_DEGREE;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(fabs(sol.objective) < 1e-9);
}

static void test_unreachable_link_is_proven_infeasible(void **st) {
    (void)st;
    const double xy[1][2] = { { 0.5, 0.5 } };
    arm_milp_problem_t p = problem(1, xy, 2, 5, 5, 0u);
    solve(&p, opts(), &sol);
    assert_int_equal(sol.result, ARM_MILP_INFEASIBLE);
}

static void test_incumbent_is_checked_and_used(void **st) {
    (void)st;
    const double xy[1][2] = { { 2.5, 0.5 } };
    arm_milp_problem_t p = problem(1, xy, 3, 0, 0, 1u << 2);
    arm_milp_t *m = NULL;
    assert_int_equal(arm_milp_create(&m, &scn, 1, 10), ARM_OK);
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    static double x[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4], u[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
    memset(x, 0, sizeof x);
    memset(u, 0, sizeof u);
    for (int l = 0; l <= 3; l++) {
        x[0][l][0] = 2.5;
        x[0][l][2] = 0.5;
    }
    arm_milp_limits_t l = limits();
    /* Holding still is feasible: accepted. */
    assert_true(arm_milp_set_incumbent(m, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                       (const double(*)[ARM_MAX_HORIZON][2])u, false, &l));
    /* A point inside the obstacle bar is refused without repair. */
    for (int q = 1; q <= 3; q++) x[0][q][0] = 2.5, x[0][q][2] = 1.5;
    assert_false(arm_milp_set_incumbent(m, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                        (const double(*)[ARM_MAX_HORIZON][2])u, false, &l));
    for (int q = 1; q <= 3; q++) x[0][q][0] = 2.5, x[0][q][2] = 0.5;
    assert_true(arm_milp_set_incumbent(m, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                       (const double(*)[ARM_MAX_HORIZON][2])u, false, &l));
    assert_int_equal(arm_milp_solve(m, &l, &sol), ARM_OK);
    assert_true(sol.used_incumbent);
    assert_int_equal(sol.target_robot[2], 0);
    arm_milp_destroy(m);
}

static void test_stop_at_end_brakes_to_rest(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.5, 3.5 } };
    arm_milp_problem_t p = problem(1, xy, 2, 0, 0, 0u);
    p.x0[0][1] = 2.0;
    p.x0[0][3] = -1.0;
    arm_milp_opts_t o = opts();
    o.stop_at_end = true;
    o.with_targets = o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(fabs(sol.x[0][2][1]) < 1e-9 && fabs(sol.x[0][2][3]) < 1e-9);
}

/* ---- between sampling instants (opts.continuous) ------------------------------------ */

/* Deepest overlap, over dense instants of every step, of robot i's body with the obstacle
 * rectangles (j < 0) or with robot j's body. */
static double path_overlap(const arm_milp_solution_t *s, int i, int j) {
    arm_box_t rects[ARM_MAX_OBST_RECTS];
    int nr = arm_geom_obstacle_rects(&scn, rects);
    double worst = 0.0, hs = scn.params.robot_size_m / 2;
    for (int l = 0; l < s->horizon; l++)
        for (int k = 1; k < 200; k++) {
            double t = k / 200.0, p[2][2];
            for (int r = 0; r < 2; r++) {
                int q = r == 0 ? i : j;
                if (q < 0) continue;
                for (int a = 0; a < 2; a++)
                    p[r][a] =
                        s->x[q][l][2 * a] + s->x[q][l][2 * a + 1] * t + 0.5 * s->u[q][l][a] * t * t;
            }
            if (j < 0) {
                for (int q = 0; q < nr; q++) {
                    arm_box_t b = arm_geom_box_grow(rects[q], hs, hs);
                    worst = fmax(worst, fmin(fmin(p[0][0] - b.xmin, b.xmax - p[0][0]),
                                             fmin(p[0][1] - b.ymin, b.ymax - p[0][1])));
                }
            } else {
                double dx = 2 * hs - fabs(p[0][0] - p[1][0]), dy = 2 * hs - fabs(p[0][1] - p[1][1]);
                worst = fmax(worst, fmin(dx, dy));
            }
        }
    return worst;
}

/* Target A (3,2) behind the bar (2,1)-(2,2): sampled only, the plan jumps through the bar
 * between two instants (its body 0.75 m deep in it); with the control points held on one
 * side it goes round and still takes the target. */
static void test_continuous_path_goes_round_the_bar_not_through_it(void **st) {
    (void)st;
    const double xy[1][2] = { { 1.5, 1.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 5, 1u << 2);
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.continuous = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.target_robot[2], 0);
    assert_true(path_overlap(&sol, 0, -1) > 0.5);
    o.continuous = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_int_equal(sol.target_robot[2], 0);
    assert_true(path_overlap(&sol, 0, -1) <= 1e-7);
}

/* The two robots pulled through each other: sampled only they swap places through each
 * other's bodies; continuous, they go round. */
static void test_continuous_robots_do_not_pass_through_each_other(void **st) {
    (void)st;
    arm_milp_problem_t p = swap_problem();
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.continuous = false;
    solve(&p, o, &sol);
    assert_true(path_overlap(&sol, 0, 1) > 0.4);
    o.continuous = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(path_overlap(&sol, 0, 1) <= 1e-7);
    assert_true(sol.x[0][3][0] > sol.x[1][3][0]); /* they did swap */
}

/* Deepest overlap of robot i's body with the human's body walking h(l) -> h(l+1) at
 * constant speed (PLANNER_MODEL), over 199 interior instants per step. */
static double human_path_overlap(const arm_milp_problem_t *p, const arm_milp_solution_t *s, int i) {
    double wx = scn.params.human_size_x_m / 2 + scn.params.robot_size_m / 2;
    double wy = scn.params.human_size_y_m / 2 + scn.params.robot_size_m / 2;
    double worst = -INFINITY;
    for (int l = 0; l < p->horizon; l++)
        for (int k = 1; k < 200; k++) {
            double t = k / 200.0, q[2], h[2];
            for (int a = 0; a < 2; a++) {
                q[a] = s->x[i][l][2 * a] + s->x[i][l][2 * a + 1] * t + 0.5 * s->u[i][l][a] * t * t;
                h[a] = p->human_xy[l][a] + t * (p->human_xy[l + 1][a] - p->human_xy[l][a]);
            }
            worst = fmax(worst, fmin(wx - fabs(q[0] - h[0]), wy - fabs(q[1] - h[1])));
        }
    return worst;
}

/* The human walks west along row 3 while a robot is pulled south across her row: with her
 * safety box at the instants only, the robot cuts through her body between two instants;
 * with the box her body sweeps over each step in the between-instant rows, it does not. */
static void test_continuous_robot_does_not_cross_the_walking_human(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.8, 5.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 0u);
    for (int l = 0; l <= 4; l++) {
        p.human_xy[l][0] = 5.5 - l; /* (5,3) -> (1,3) */
        p.human_xy[l][1] = 3.5;
    }
    p.goal_weight = 10.0;
    p.has_goal[0] = true;
    p.goal[0][0] = 3.8, p.goal[0][1] = 0.5;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.human_continuous = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(human_path_overlap(&p, &sol, 0) > 0.1); /* 0.13 m into her body */
    o.human_continuous = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(human_path_overlap(&p, &sol, 0) <= 1e-7);
    assert_true(sol.x[0][4][2] < 2.5); /* it did cross her row */
}

/* P1 = r + v T/2 stays in the arena at every step after the first, whatever the pull. */
static void test_continuous_keeps_the_midpoint_control_point_in_the_arena(void **st) {
    (void)st;
    const double xy[1][2] = { { 1.5, 3.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 0u);
    p.goal_weight = 1.0;
    p.has_goal[0] = true;
    p.goal[0][0] = -3.0, p.goal[0][1] = 3.5; /* beyond the west wall */
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int l = 0; l < 4; l++) {
        double p1 = sol.x[0][l][0] + sol.x[0][l][1] / 2;
        assert_true(p1 >= 0.25 - 1e-7);
        for (int k = 0; k <= 100; k++) {
            double t = k / 100.0;
            assert_true(sol.x[0][l][0] + sol.x[0][l][1] * t + 0.5 * sol.u[0][l][0] * t * t >=
                        0.25 - 1e-7);
        }
    }
    assert_true(fabs(sol.x[0][4][0] - 0.25) < 1e-6); /* at the wall in the end */
}

/* Step 0 starts from the measured state: a robot measured with its body in the bar and
 * moving out of it is feasible (step 0 waived for the bar), and its later steps are clear. */
static void test_continuous_measured_state_inside_an_obstacle_is_waived_for_step_zero(void **st) {
    (void)st;
    const double xy[1][2] = { { 1.9, 1.5 } }; /* body 0.15 m into the bar (x >= 1.75) */
    arm_milp_problem_t p = problem(1, xy, 3, 0, 5, 0u);
    p.x0[0][1] = -1.0;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int l = 1; l <= 3; l++) assert_true(sol.x[0][l][0] <= 1.75 - 0.02 + 1e-7);
}

/* Largest excess of robot 0's path over segment 0 past the line coef * p_axis <= beta. */
static double segment0_excess(const arm_milp_solution_t *so, int axis, double coef, double beta) {
    double worst = -INFINITY;
    for (int k = 0; k <= 200; k++) {
        double t = k / 200.0;
        double q =
            so->x[0][0][2 * axis] + so->x[0][0][2 * axis + 1] * t + 0.5 * so->u[0][0][axis] * t * t;
        worst = fmax(worst, coef * q - beta);
    }
    return worst;
}

/* Measured at y = 5.915 going north at 2.2 m/s: P1 = r + v T/2 is beyond the north wall
 * (y <= 6.75 for the centre), so the hull row of segment 0 cannot hold. Waived (the option
 * off), the cheapest plan overshoots the wall mid-step; with exact_first_segment the
 * velocity row of exact0_bound brakes it clear along the whole path. */
static void test_exact_first_segment_brakes_clear_of_the_wall(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.5, 5.915 } };
    arm_milp_problem_t p = problem(1, xy, 3, 0, 0, 0u);
    p.x0[0][3] = 2.2;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.exact_first_segment = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(segment0_excess(&sol, 1, 1.0, 6.75) > 0.01); /* the waiver lets it out */
    o.exact_first_segment = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(segment0_excess(&sol, 1, 1.0, 6.75) <= 1e-7);
    /* the bound: the stop at the wall, u_y <= -v^2 / (2 d) */
    assert_true(sol.u[0][0][1] <= -2.2 * 2.2 / (2 * (6.75 - 5.915)) + 1e-7);
}

/* The same for a box side: measured at x = 1.2 heading east at 1.5 m/s into the bar of
 * column 2 (the centre must stay at x <= 1.75 beside it): P0 is clear, P1 = 1.95 is not,
 * and no other side holds for both. Waived, the path touches the bar mid-step; exact, it
 * brakes before it. */
static void test_exact_first_segment_brakes_clear_of_the_bar(void **st) {
    (void)st;
    const double xy[1][2] = { { 1.2, 2.0 } };
    arm_milp_problem_t p = problem(1, xy, 3, 0, 5, 0u);
    p.x0[0][1] = 1.5;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.exact_first_segment = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(segment0_excess(&sol, 0, 1.0, 1.75) > 0.005);
    o.exact_first_segment = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(segment0_excess(&sol, 0, 1.0, 1.75 + 1e-6) <= 1e-7);
}

/* ---- soft overlap (fallback models) ------------------------------------------------- */

/* Two robots overlapping (0.2 m apart) against the west wall, at rest. A 1-step brake
 * (v(1) = 0, so u = 0) cannot separate them: infeasible, unless soft: then feasible and
 * not deeper. With 3 steps the soft model separates them at once. */
static void test_soft_overlap_never_deepens_and_separates_where_possible(void **st) {
    (void)st;
    const double xy[2][2] = { { 0.25, 3.5 }, { 0.45, 3.5 } };
    arm_milp_problem_t p = problem(2, xy, 1, 6, 0, 0u);
    arm_milp_opts_t o = opts();
    o.with_targets = o.with_connectivity = false;
    o.stop_at_end = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_INFEASIBLE);
    o.soft_overlap = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(fabs(sol.x[0][1][0] - sol.x[1][1][0]) >= 0.2 - 1e-6);
    p = problem(2, xy, 3, 6, 0, 0u);
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    for (int l = 1; l <= 3; l++)
        assert_true(fabs(sol.x[0][l][0] - sol.x[1][l][0]) >= 0.5 + 0.02 - 1e-6 ||
                    fabs(sol.x[0][l][2] - sol.x[1][l][2]) >= 0.5 + 0.02 - 1e-6);
}

/* A robot inside the human's safety box (the human came to it) next to the wall: soft, the
 * brake gets it out where it can and never deeper. */
static void test_soft_overlap_with_the_human_box(void **st) {
    (void)st;
    const double xy[1][2] = { { 1.5, 0.5 } }; /* human at (0,0): box x < 1.455 + 0.02 */
    arm_milp_problem_t p = problem(1, xy, 1, 0, 0, 0u);
    p.x0[0][0] = 1.4;
    p.x0[0][1] = -1.0; /* moving towards the human */
    arm_milp_opts_t o = opts();
    o.with_targets = o.with_connectivity = false;
    o.stop_at_end = true; /* u = 1: r(1) = 0.9, deeper: infeasible hard */
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_INFEASIBLE);
    o.soft_overlap = true;
    p.horizon = 2; /* 2 steps: it can stop and go back out */
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][2][0] >= 0.5 + 1.455 + 0.02 - 1e-6 ||
                sol.x[0][2][2] >= 0.5 + 1.395 + 0.02 - 1e-6);
}

/* The work-limit tests' instance: two robots at rest at WORK_XY, horizon 8, every target,
 * the human on (0, 0); *m a fresh workspace for it. */
static const double work_xy[2][2] = { { 2.5, 0.5 }, { 0.5, 2.5 } };
static arm_milp_problem_t work_problem(arm_milp_t **m) {
    *m = NULL;
    assert_int_equal(arm_milp_create(m, &scn, 2, 10), ARM_OK);
    return problem(2, work_xy, 8, 0, 0, 15u);
}

/* Build p into the workspace m and solve it under l. */
static void build_and_solve(arm_milp_t *m, const arm_milp_problem_t *p, const arm_milp_opts_t *o,
                            const arm_milp_limits_t *l, arm_milp_solution_t *out) {
    assert_int_equal(arm_milp_build(m, p, o), ARM_OK);
    assert_int_equal(arm_milp_solve(m, l, out), ARM_OK);
}

/* The deterministic work bound (milp.h arm_milp_limits_t bounded, work_left), in the root LP: a
 * model whose root LP needs more iterations than the account pays for stops at exactly
 * that many (glp_smcp.it_lim), with its own stop reason (WORK): no solution, or the supplied
 * incumbent as the plan (FEASIBLE); the account is charged what was spent and an empty
 * account starts no LP at all. */
static void test_work_limit_stops_the_root_lp_at_its_limit(void **st) {
    (void)st;
    arm_milp_t *m;
    arm_milp_problem_t p = work_problem(&m);
    arm_milp_opts_t o = opts();
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    arm_milp_size_t sz;
    arm_milp_get_size(m, &sz);
    /* Unbounded, the root LP alone (one node): what it needs. */
    arm_milp_limits_t l = limits();
    l.bounded = true;
    l.max_nodes = 1;
    assert_int_equal(arm_milp_solve(m, &l, &sol), ARM_OK);
    int root_it = sol.iterations;
    print_message("root LP: %d iterations, %d rows\n", root_it, sz.rows);
    assert_true(root_it > 20);
    /* An account of 10 iterations' work. */
    double account = 10.0 * sz.rows;
    l = limits();
    l.bounded = true;
    l.work_left = &account;
    build_and_solve(m, &p, &o, &l, &sol);
    assert_int_equal(sol.result, ARM_MILP_NO_SOLUTION);
    assert_int_equal(sol.stop, ARM_MILP_STOP_WORK);
    assert_string_equal(arm_milp_stop_name(sol.stop), "work");
    assert_int_equal(sol.iterations, 10);
    assert_true(fabs(sol.work - 10.0 * sz.rows) < 1e-9);
    assert_true(account == 0.0);
    /* The same with an incumbent (both robots holding still): it is the plan. */
    static double x[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4], u[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
    memset(x, 0, sizeof x);
    memset(u, 0, sizeof u);
    for (int i = 0; i < 2; i++)
        for (int q = 0; q <= 8; q++) {
            x[i][q][0] = work_xy[i][0];
            x[i][q][2] = work_xy[i][1];
        }
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    assert_true(arm_milp_set_incumbent(m, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                       (const double(*)[ARM_MAX_HORIZON][2])u, false, &l));
    account = 10.0 * sz.rows;
    assert_int_equal(arm_milp_solve(m, &l, &sol), ARM_OK);
    assert_int_equal(sol.result, ARM_MILP_FEASIBLE);
    assert_int_equal(sol.stop, ARM_MILP_STOP_WORK);
    assert_true(sol.used_incumbent);
    assert_int_equal(sol.iterations, 10);
    for (int q = 0; q <= 8; q++)
        assert_true(sol.x[1][q][0] == work_xy[1][0] && sol.x[1][q][2] == work_xy[1][1]);
    assert_true(account == 0.0);
    /* An empty account: no LP is started. */
    build_and_solve(m, &p, &o, &l, &sol);
    assert_int_equal(sol.result, ARM_MILP_NO_SOLUTION);
    assert_int_equal(sol.stop, ARM_MILP_STOP_WORK);
    assert_int_equal(sol.iterations, 0);
    /* Without an account, max_iterations alone bounds it the same way. */
    l = limits();
    l.bounded = true;
    l.max_iterations = 7;
    build_and_solve(m, &p, &o, &l, &sol);
    assert_int_equal(sol.stop, ARM_MILP_STOP_WORK);
    assert_int_equal(sol.iterations, 7);
    arm_milp_destroy(m);
}

/* The bound in the search: an account that the search (300 nodes) needs twice over ends it
 * at the first callback past the limit (stop WORK, fewer nodes), overshooting by less than a
 * root LP from scratch (one node LP, warm-started), the branching's evaluations counted;
 * the same input gives the same solution, work and node count. */
static void test_work_limit_ends_the_search_and_repeats(void **st) {
    (void)st;
    arm_milp_t *m;
    arm_milp_problem_t p = work_problem(&m);
    arm_milp_opts_t o = opts();
    arm_milp_limits_t l = limits();
    l.bounded = true;
    l.max_nodes = 300; /* a search of 300 nodes (it does not end sooner at gap 1e-6) */
    double big = 1e12;
    l.work_left = &big;
    build_and_solve(m, &p, &o, &l, &sol);
    double w_full = sol.work;
    int nodes_full = sol.nodes;
    assert_true(nodes_full > 4);
    assert_true(sol.branch_evals > 0);
    assert_true(fabs(big - (1e12 - w_full)) < 1.0);
    l.max_nodes = 1;
    build_and_solve(m, &p, &o, &l, &sol);
    double w_root = sol.work;
    print_message("work: full search %.0f (%d nodes), root %.0f\n", w_full, nodes_full, w_root);
    assert_true(w_full > 2 * w_root);
    double cap = w_root + (w_full - w_root) / 2, account = cap;
    l = limits();
    l.bounded = true;
    l.max_nodes = 300;
    l.work_left = &account;
    build_and_solve(m, &p, &o, &l, &sol);
    assert_int_equal(sol.stop, ARM_MILP_STOP_WORK);
    assert_true(sol.nodes < nodes_full);
    assert_true(sol.work >= cap && sol.work < cap + w_root);
    assert_true(account == 0.0);
    account = cap;
    build_and_solve(m, &p, &o, &l, &sol2);
    assert_int_equal(sol.result, sol2.result);
    assert_int_equal(sol.nodes, sol2.nodes);
    assert_int_equal(sol.iterations, sol2.iterations);
    assert_int_equal(sol.branch_evals, sol2.branch_evals);
    assert_true(sol.work == sol2.work);
    assert_memory_equal(sol.x, sol2.x, sizeof sol.x);
    assert_memory_equal(sol.u, sol2.u, sizeof sol.u);
    arm_milp_destroy(m);
}

/* The workspace of the largest instance (9 robots, horizon 40, every target, the human
 * in reach, continuous rows with the human's swept boxes) holds its model: no capacity
 * error, and the size stays below every capacity. */
static void test_capacity_holds_nine_robots_at_horizon_forty(void **st) {
    (void)st;
    double xy[9][2];
    for (int i = 0; i < 9; i++) {
        xy[i][0] = 0.5 + (i % 3) * 1.0 + 3.0;
        xy[i][1] = 0.5 + (i / 3) * 1.0;
    }
    arm_milp_problem_t p = problem(9, xy, 40, 0, 3, 0xFu);
    arm_milp_t *m = NULL;
    assert_int_equal(arm_milp_create(&m, &scn, 9, 40), ARM_OK);
    arm_milp_opts_t o = opts();
    o.connectivity = ARM_CONN_DEGREE; /* what the planner uses beyond 6 robots */
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    arm_milp_size_t sz, cap;
    arm_milp_get_size(m, &sz);
    arm_milp_get_capacity(m, &cap);
    print_message("9 robots, N = 40: rows %d of %d, cols %d of %d, nonzeros %d of %d\n", sz.rows,
                  cap.rows, sz.cols, cap.cols, sz.nonzeros, cap.nonzeros);
    assert_true(sz.rows > 1000 && sz.rows < cap.rows);
    assert_true(sz.cols < cap.cols && sz.nonzeros < cap.nonzeros);
    arm_milp_destroy(m);
}

static void test_model_size_grows_with_robots(void **st) {
    (void)st;
    const double xy[3][2] = { { 2.5, 0.5 }, { 0.5, 2.5 }, { 0.5, 3.5 } };
    arm_milp_size_t s2, s3;
    arm_milp_t *m = NULL;
    arm_milp_opts_t o = opts();
    assert_int_equal(arm_milp_create(&m, &scn, 2, 10), ARM_OK);
    arm_milp_problem_t p = problem(2, xy, 8, 0, 0, 15u);
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    arm_milp_get_size(m, &s2);
    arm_milp_destroy(m);
    assert_int_equal(arm_milp_create(&m, &scn, 3, 10), ARM_OK);
    p = problem(3, xy, 8, 0, 0, 15u);
    assert_int_equal(arm_milp_build(m, &p, &o), ARM_OK);
    arm_milp_get_size(m, &s3);
    arm_milp_destroy(m);
    assert_true(s3.rows > s2.rows && s3.binaries > s2.binaries && s2.binaries > 0);
}

/* ---- room at the end of the horizon, the human's box on the first step (issue 13) ------ */

/* One step left (the human predicted at F next), a robot at y = 6.2 going north at
 * 0.5 m/s: the cheapest plan coasts to y = 6.7 still going north, with P1 = r + v T/2 of
 * the next step 0.2 m beyond the north wall (y <= 6.75): if the mission goes on, that
 * segment is trapped (env2 seed 129 step 18). With terminal_room the end state leaves room. */
static void test_terminal_room_leaves_the_next_step_room_at_the_wall(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.5, 6.2 } };
    arm_milp_problem_t p = problem(1, xy, 1, 0, 0, 0u);
    p.x0[0][3] = 0.5;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][2] + sol.x[0][1][3] / 2 > 6.9); /* no room: the old model */
    o.terminal_room = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][2] + sol.x[0][1][3] / 2 <= 6.75 + 1e-7);
}

/* The same before a box side: one step left, at x = 0.9 heading east at 0.8 m/s towards
 * the bar of column 2 (the centre beside it at x <= 1.75): coasting ends at x = 1.7 with
 * P1 of the next step at 2.1, inside the bar; with terminal_room it stops short of it. */
static void test_terminal_room_leaves_the_next_step_room_at_the_bar(void **st) {
    (void)st;
    const double xy[1][2] = { { 0.9, 2.0 } };
    arm_milp_problem_t p = problem(1, xy, 1, 0, 5, 0u);
    p.x0[0][1] = 0.8;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][0] + sol.x[0][1][1] / 2 > 1.75 + 0.1);
    o.terminal_room = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][0] + sol.x[0][1][1] / 2 <= 1.75 + 1e-7);
}

/* The same in the sampled model (continuous off: the sampled retry) and the first-step
 * retry's (continuous on step 1 only): the end state of a one-step plan leaves room there
 * too (env1 seed 899 step 12: a sampled-retry plan coasted to 0.02 m from obstacle (4, 5) at
 * 1.35 m/s). */
static void test_terminal_room_holds_in_the_sampled_and_first_step_models(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.5, 6.2 } };
    arm_milp_problem_t p = problem(1, xy, 1, 0, 0, 0u);
    p.x0[0][3] = 0.5;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.continuous = false;
    o.human_continuous = false;
    o.terminal_room = true;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][2] + sol.x[0][1][3] / 2 <= 6.75 + 1e-7);
    o.continuous = true;
    o.continuous_steps = 1;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][2] + sol.x[0][1][3] / 2 <= 6.75 + 1e-7);
    const double xb[1][2] = { { 0.9, 2.0 } }; /* the bar, sampled model */
    arm_milp_problem_t q = problem(1, xb, 1, 0, 5, 0u);
    q.x0[0][1] = 0.8;
    o.continuous = false;
    o.continuous_steps = 0;
    solve(&q, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(sol.x[0][1][0] + sol.x[0][1][1] / 2 <= 1.75 + 1e-7);
}

/* The walking human of test_continuous_robot_does_not_cross_the_walking_human: with her
 * box at the instants only, the plan's second step cuts 0.13 m through her body (re-planned
 * from its end, that segment 0 is the measured state's and waived: the contact of the
 * campaign); with human_first_steps = 2 the first two steps are clear of her body. */
static void test_human_first_steps_keep_the_first_two_steps_off_her_body(void **st) {
    (void)st;
    const double xy[1][2] = { { 3.8, 5.5 } };
    arm_milp_problem_t p = problem(1, xy, 4, 0, 0, 0u);
    for (int l = 0; l <= 4; l++) {
        p.human_xy[l][0] = 5.5 - l; /* (5,3) -> (1,3) */
        p.human_xy[l][1] = 3.5;
    }
    p.goal_weight = 10.0;
    p.has_goal[0] = true;
    p.goal[0][0] = 3.8, p.goal[0][1] = 0.5;
    arm_milp_opts_t o = opts();
    o.with_connectivity = false;
    o.human_continuous = false; /* her box at the instants only */
    arm_milp_problem_t two = p;
    two.horizon = 2;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(human_path_overlap(&two, &sol, 0) > 0.1);
    o.human_first_steps = 2;
    solve(&p, o, &sol);
    assert_int_equal(sol.result, ARM_MILP_OPTIMAL);
    assert_true(human_path_overlap(&two, &sol, 0) <= 1e-7);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dynamics_and_input_bounds_hold),
        cmocka_unit_test(test_reachable_target_is_taken_and_rewarded),
        cmocka_unit_test(test_target_outside_the_mask_is_not_taken),
        cmocka_unit_test(test_target_is_taken_at_most_once_by_two_robots),
        cmocka_unit_test(test_velocity_stays_in_the_octagon),
        cmocka_unit_test(test_obstacle_is_avoided_at_every_instant),
        cmocka_unit_test(test_robots_keep_their_separation),
        cmocka_unit_test(test_robot_stays_out_of_the_human_safety_box),
        cmocka_unit_test(test_connectivity_keeps_a_robot_linked_to_the_human),
        cmocka_unit_test(test_exact_cuts_let_the_human_be_the_hub_degree_does_not),
        cmocka_unit_test(test_three_robot_chain_is_allowed_by_both_conditions),
        cmocka_unit_test(test_unreachable_link_is_proven_infeasible),
        cmocka_unit_test(test_incumbent_is_checked_and_used),
        cmocka_unit_test(test_stop_at_end_brakes_to_rest),
        cmocka_unit_test(test_continuous_path_goes_round_the_bar_not_through_it),
        cmocka_unit_test(test_continuous_robots_do_not_pass_through_each_other),
        cmocka_unit_test(test_continuous_robot_does_not_cross_the_walking_human),
        cmocka_unit_test(test_continuous_keeps_the_midpoint_control_point_in_the_arena),
        cmocka_unit_test(test_continuous_measured_state_inside_an_obstacle_is_waived_for_step_zero),
        cmocka_unit_test(test_exact_first_segment_brakes_clear_of_the_wall),
        cmocka_unit_test(test_exact_first_segment_brakes_clear_of_the_bar),
        cmocka_unit_test(test_soft_overlap_never_deepens_and_separates_where_possible),
        cmocka_unit_test(test_soft_overlap_with_the_human_box),
        cmocka_unit_test(test_model_size_grows_with_robots),
        cmocka_unit_test(test_work_limit_stops_the_root_lp_at_its_limit),
        cmocka_unit_test(test_work_limit_ends_the_search_and_repeats),
        cmocka_unit_test(test_capacity_holds_nine_robots_at_horizon_forty),
        cmocka_unit_test(test_terminal_room_leaves_the_next_step_room_at_the_wall),
        cmocka_unit_test(test_terminal_room_leaves_the_next_step_room_at_the_bar),
        cmocka_unit_test(test_terminal_room_holds_in_the_sampled_and_first_step_models),
        cmocka_unit_test(test_human_first_steps_keep_the_first_two_steps_off_her_body),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
