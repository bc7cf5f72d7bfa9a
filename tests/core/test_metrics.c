/* Tests of core/metrics: geometry predicates and the mission scorer's rules. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "core/metrics.h"

/* ARM_AGENT_NONE of core/team.h, spelt out: the allocation entry for nobody. */
#define ARM_AGENT_NONE_TEST (-1)

/* Fixture: env1-like layout built by hand (obstacles (2,1) (2,2) (4,4) (4,5), F (6,6)),
 * two targets: 0 at (3,2), 1 at (5,1). */
static void make_scenario(arm_scenario_t *s) {
    memset(s, 0, sizeof(*s));
    s->params.sample_period_s = 1.0;
    s->params.substeps = 10;
    s->params.max_steps = 30;
    s->params.robot_size_m = 0.5;
    s->params.human_size_x_m = 0.41;
    s->params.human_size_y_m = 0.29;
    s->params.comm_radius_m = 4.0;
    s->obstacle[1][2] = s->obstacle[2][2] = s->obstacle[4][4] = s->obstacle[5][4] = 1;
    s->terminal = (arm_cell_t){ 6, 6 };
    s->human_start = (arm_cell_t){ 0, 0 };
    s->n_targets = 2;
    s->targets[0] = (arm_target_t){ ARM_TARGET_A, { 3, 2 } };
    s->targets[1] = (arm_target_t){ ARM_TARGET_B, { 5, 1 } };
    s->n_robots = 2;
}

/* Metrics over the hand-made scenario for n robots, with the given settings. */
static void init_metrics_with(arm_metrics_t *m, int n_robots, const arm_metrics_settings_t *set) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    make_scenario(&s);
    assert_int_equal(arm_metrics_init(m, &s, n_robots, set, err, sizeof err), ARM_OK);
}

/* The geometric tests below score captures under the any-pass capture rule (a robot centre
 * in the cell is enough); the default allocated rule has tests of its own
 * (test_capture_needs_allocation and after). */
static void init_metrics(arm_metrics_t *m, int n_robots) {
    arm_metrics_settings_t set;
    arm_metrics_default_settings(&set);
    set.capture_rule = ARM_CAPTURE_ANY_PASS;
    init_metrics_with(m, n_robots, &set);
}

/* One sampling instant into ev (ARM_METRICS_MAX_EVENTS), which must succeed. */
static void sample(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2],
                   arm_cell_t human_cell, bool human_collects, arm_event_t *ev, int *n_ev) {
    assert_int_equal(arm_metrics_sample(m, robot_xy, human_xy, human_cell, human_collects, ev,
                                        ARM_METRICS_MAX_EVENTS, n_ev),
                     ARM_OK);
}

static int count_type(const arm_event_t *ev, int n, arm_event_type_t t) {
    int k = 0;
    for (int i = 0; i < n; i++) k += ev[i].type == t;
    return k;
}

static void test_touching_is_no_collision(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 2);
    double human[2] = { 0.5, 0.5 };
    double x[2][2] = { { 1.0, 4.0 }, { 1.5, 4.0 } }; /* touching along x */
    arm_metrics_substep(&m, x, human);
    x[1][0] = 1.5 - 1e-7; /* within tolerance */
    arm_metrics_substep(&m, x, human);
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 0);
    x[1][0] = 1.49;
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 1);
    x[1][1] = 4.6; /* separated along y */
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 0);
}

static void test_connected(void **state) {
    (void)state;
    arm_octagon_t o;
    arm_geom_octagon(4.0, &o);
    double p[3][2] = { { 0.5, 0.5 }, { 4.5, 0.5 }, { 6.5, 0.5 } };
    assert_true(arm_metrics_connected(p, 3, &o, ARM_METRICS_TOL_M)); /* 4 m along x: a vertex */
    p[1][0] = 4.51;
    assert_false(arm_metrics_connected(p, 3, &o, ARM_METRICS_TOL_M));
    double q[2][2] = { { 0.0, 0.0 }, { 3.5, 1.6 } }; /* 3.85 m, beyond the 22.5 deg facet */
    assert_false(arm_metrics_connected(q, 2, &o, ARM_METRICS_TOL_M));
    q[1][0] = 2.6;
    q[1][1] = 2.6; /* 3.68 m towards the 45 deg vertex */
    assert_true(arm_metrics_connected(q, 2, &o, ARM_METRICS_TOL_M));
    assert_true(arm_metrics_connected(p, 1, &o, ARM_METRICS_TOL_M));
}

static void test_capture_on_cell_border(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 1);
    double human[2] = { 0.5, 0.5 };
    double x[1][2] = { { 4.01, 2.0 } }; /* 1 cm outside target 0's cell */
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(m.counts.targets_by_robots, 0);
    x[0][0] = 4.0 + 5e-7; /* on the corner, within tolerance */
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(m.counts.targets_by_robots, 1);
    assert_int_equal(m.captured_step[0], 1);
}

static void test_collision_once_per_interval(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 2);
    double human[2] = { 0.5, 0.5 };
    double far[2][2] = { { 3.5, 0.5 }, { 3.5, 3.5 } };
    double close[2][2] = { { 3.5, 3.3 }, { 3.5, 3.5 } };
    /* instant 0: nothing */
    sample(&m, far, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 0);
    /* interval 0: overlapping at three substeps, apart at the instant */
    for (int j = 0; j < 3; j++) arm_metrics_substep(&m, close, human);
    arm_metrics_substep(&m, far, human);
    sample(&m, far, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 1);
    assert_int_equal(ev[0].agent_a, 0);
    assert_int_equal(ev[0].agent_b, 1);
    assert_false(ev[0].at_sample);
    assert_int_equal(ev[0].step, 1);
    assert_int_equal(m.counts.collisions_strict, 1);
    assert_int_equal(m.counts.collisions_sample, 0);
    /* interval 1: overlapping at a substep and at the instant: one pair, at_sample */
    arm_metrics_substep(&m, close, human);
    sample(&m, close, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 1);
    assert_true(ev[0].at_sample);
    assert_int_equal(m.counts.collisions_strict, 2);
    assert_int_equal(m.counts.collisions_sample, 1);
    assert_int_equal(m.counts.collisions_strict_by_kind[ARM_COLL_ROBOT_ROBOT], 2);
    assert_true(m.counts.collisions_sample <= m.counts.collisions_strict);
}

static void test_collision_kinds(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 3);
    double human[2] = { 0.5, 0.5 };
    /* robot 0 on the human, robot 1 into obstacle (2,1), robot 2 through the wall */
    double x[3][2] = { { 0.7, 0.6 }, { 2.0, 1.5 }, { 6.9, 4.5 } };
    sample(&m, x, human, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 3);
    assert_int_equal(m.counts.collisions_sample_by_kind[ARM_COLL_ROBOT_HUMAN], 1);
    assert_int_equal(m.counts.collisions_sample_by_kind[ARM_COLL_ROBOT_OBSTACLE], 1);
    assert_int_equal(m.counts.collisions_sample_by_kind[ARM_COLL_ROBOT_WALL], 1);
    assert_int_equal(ev[0].agent_b, 3); /* the human is agent n_robots */
    assert_int_equal(ev[1].agent_b, ARM_AGENT_OBSTACLE);
    assert_int_equal(ev[2].agent_b, ARM_AGENT_WALL);
    /* a robot touching an obstacle and the wall exactly is no collision */
    double y[3][2] = { { 1.75, 1.5 }, { 4.5, 3.75 }, { 6.75, 0.25 } };
    double h2[2] = { 0.5, 6.5 };
    sample(&m, y, h2, m.target_cell[0], false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_COLLISION), 0);
}

/* init_metrics with a chosen redundant-visit rule. */
static void init_metrics_rule(arm_metrics_t *m, int n_robots, arm_redundant_rule_t rule) {
    arm_metrics_settings_t set;
    arm_metrics_default_settings(&set);
    set.redundant_rule = rule;
    set.capture_rule = ARM_CAPTURE_ANY_PASS;
    init_metrics_with(m, n_robots, &set);
}

static void test_captures_and_redundant(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 2);
    double human[2] = { 0.5, 0.5 };
    arm_cell_t hc = { 0, 0 };
    assert_int_equal(arm_metrics_remaining(&m), 3u);
    /* robot 1 on the border of target 0's cell (x = 4.0) captures it; robot 0 elsewhere */
    double x[2][2] = { { 0.5, 3.5 }, { 4.0, 2.5 } };
    sample(&m, x, human, hc, false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_TARGET_CAPTURED), 1);
    assert_int_equal(m.captured_by[0], 1);
    assert_int_equal(m.counts.targets_by_robots, 1);
    assert_int_equal(arm_metrics_remaining(&m), 2u);
    /* robot 1 stays: not redundant (its own); robot 0 comes in while the tracked plan sends
     * it to target 0: redundant, once */
    const int alloc[2] = { 0, ARM_AGENT_NONE_TEST };
    arm_metrics_set_allocation(&m, alloc, 2);
    double y[2][2] = { { 3.5, 2.5 }, { 4.0, 2.5 } };
    for (int t = 0; t < 3; t++) sample(&m, y, human, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.redundant_visits, 1);
    /* the human collects on the captured target's cell: redundant once */
    double hp[2] = { 3.5, 2.5 };
    arm_cell_t tc = { 3, 2 };
    double z[2][2] = { { 0.5, 3.5 }, { 0.5, 5.5 } };
    sample(&m, z, hp, tc, true, ev, &n_ev);
    assert_int_equal(n_ev, 1);
    assert_int_equal(ev[0].type, ARM_EVENT_REDUNDANT_VISIT);
    assert_int_equal(ev[0].agent_a, 2); /* the human */
    assert_int_equal(ev[0].agent_b, 1); /* captured by robot 1 */
    assert_int_equal(ev[0].target, 0);
    sample(&m, z, hp, tc, true, ev, &n_ev);
    assert_int_equal(m.counts.redundant_visits, 2);
}

/* A robot whose centre crosses the cell of a target someone else captured, while its plan
 * sends it elsewhere, is not redundant (default rule); the same pass is under any-pass. */
static void test_pass_through_is_not_redundant(void **state) {
    (void)state;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    double human[2] = { 0.5, 0.5 };
    arm_cell_t hc = { 0, 0 };
    /* robot 1 captures target 0 at instant 0; robot 0 then crosses its cell at 1 and 2 */
    double x0[2][2] = { { 0.5, 3.5 }, { 3.5, 2.5 } };
    double x1[2][2] = { { 3.2, 2.5 }, { 1.5, 5.5 } };
    double x2[2][2] = { { 3.9, 2.1 }, { 1.5, 5.5 } };
    for (int rule = ARM_REDUNDANT_ALLOCATED; rule <= ARM_REDUNDANT_ANY_PASS; rule++) {
        arm_metrics_t m;
        init_metrics_rule(&m, 2, (arm_redundant_rule_t)rule);
        sample(&m, x0, human, hc, false, ev, &n_ev);
        assert_int_equal(m.captured_by[0], 1);
        /* robot 0 goes to target 1, robot 1 nothing */
        const int alloc[2] = { ARM_AGENT_NONE_TEST, 0 };
        arm_metrics_set_allocation(&m, alloc, 2);
        sample(&m, x1, human, hc, false, ev, &n_ev);
        sample(&m, x2, human, hc, false, ev, &n_ev);
        if (rule == ARM_REDUNDANT_ALLOCATED) {
            assert_int_equal(m.counts.redundant_visits, 0);
        } else {
            assert_int_equal(m.counts.redundant_visits, 1); /* once per (robot, target) */
        }
    }
}

/* Only an allocation of that target to that robot makes the visit redundant: to the human,
 * to another robot, to nobody, or no plan at all, it does not; the latest allocation set
 * counts; entries beyond n are nobody. */
static void test_allocation_decides(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 3);
    double hp[2] = { 5.5, 1.5 };
    arm_cell_t hc = { 5, 1 };
    /* the human collects target 1 at (5,1) at instant 0 */
    double away[3][2] = { { 0.5, 5.5 }, { 1.5, 5.5 }, { 2.5, 5.5 } };
    sample(&m, away, hp, hc, true, ev, &n_ev);
    assert_int_equal(m.captured_by[1], 3);
    assert_int_equal(m.alloc[1], ARM_AGENT_NONE_TEST); /* no plan yet */
    /* robot 2 on target 1's cell: no plan, then a plan giving it to the human, to robot 0,
     * to nobody, and one of length 1 (target 1 left out): never redundant */
    double on[3][2] = { { 0.5, 5.5 }, { 1.5, 5.5 }, { 5.5, 1.5 } };
    sample(&m, on, hp, hc, false, ev, &n_ev);
    const int to_human[2] = { ARM_AGENT_NONE_TEST, 3 };
    const int to_r0[2] = { ARM_AGENT_NONE_TEST, 0 };
    const int nobody[2] = { ARM_AGENT_NONE_TEST, ARM_AGENT_NONE_TEST };
    const int r2_short[2] = { 2, 2 };
    const int *const seq[] = { to_human, to_r0, nobody };
    for (int q = 0; q < 3; q++) {
        arm_metrics_set_allocation(&m, seq[q], 2);
        sample(&m, on, hp, hc, false, ev, &n_ev);
    }
    arm_metrics_set_allocation(&m, r2_short, 1);
    assert_int_equal(m.alloc[0], 2);
    assert_int_equal(m.alloc[1], ARM_AGENT_NONE_TEST);
    sample(&m, on, hp, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.redundant_visits, 0);
    /* the plan now sends robot 2 to target 1: redundant at the next instant, once */
    arm_metrics_set_allocation(&m, r2_short, 2);
    sample(&m, on, hp, hc, false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_REDUNDANT_VISIT), 1);
    for (int q = 0; q < n_ev; q++)
        if (ev[q].type == ARM_EVENT_REDUNDANT_VISIT) {
            assert_int_equal(ev[q].agent_a, 2);
            assert_int_equal(ev[q].agent_b, 3);
            assert_int_equal(ev[q].target, 1);
        }
    sample(&m, on, hp, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.redundant_visits, 1);
    /* clearing */
    arm_metrics_set_allocation(&m, NULL, 0);
    assert_int_equal(m.alloc[0], ARM_AGENT_NONE_TEST);
}

static void test_human_first_and_lowest_robot(void **state) {
    (void)state;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    /* the human collects target 1 at (5,1) while robot 2 is in that cell: human first,
     * the robot's presence is a redundant visit when its plan sends it there; robots 0 and
     * 1 both in target 0's cell: robot 0 captures, robot 1 visits redundantly when its plan
     * sends it there. Without such a plan only the captures happen. */
    double hp[2] = { 5.5, 1.5 };
    arm_cell_t hc = { 5, 1 };
    double x[3][2] = { { 3.1, 2.1 }, { 3.9, 2.9 }, { 5.9, 1.9 } };
    for (int planned = 0; planned < 2; planned++) {
        arm_metrics_t m;
        init_metrics(&m, 3);
        const int alloc[2] = { 1, 2 };
        if (planned) arm_metrics_set_allocation(&m, alloc, 2);
        sample(&m, x, hp, hc, true, ev, &n_ev);
        assert_int_equal(m.captured_by[1], 3);
        assert_int_equal(m.captured_by[0], 0);
        assert_int_equal(m.counts.targets_by_human, 1);
        assert_int_equal(m.counts.targets_by_robots, 1);
        assert_int_equal(m.counts.redundant_visits, planned ? 2 : 0);
        assert_int_equal(arm_metrics_remaining(&m), 0u);
        /* the human collecting on an empty cell or on its own capture: nothing */
        sample(&m, x, hp, hc, true, ev, &n_ev);
        assert_int_equal(m.counts.redundant_visits, planned ? 2 : 0);
        assert_int_equal(m.counts.targets_by_human, 1);
    }
}

static void test_disconnections(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 2);
    double human[2] = { 0.5, 0.5 };
    arm_cell_t hc = { 0, 0 };
    double linked[2][2] = { { 3.5, 0.5 }, { 3.5, 3.5 } };
    double apart[2][2] = { { 0.5, 3.5 }, { 6.5, 6.5 } };
    sample(&m, linked, human, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.disconnections, 0);
    sample(&m, apart, human, hc, false, ev, &n_ev);
    sample(&m, apart, human, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.disconnections, 2);
    assert_int_equal(ev[n_ev - 1].type, ARM_EVENT_DISCONNECTION);
    assert_int_equal(m.counts.instants, 3);
}

static void test_no_robots(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics(&m, 0);
    double hp[2] = { 3.5, 2.5 };
    arm_cell_t hc = { 3, 2 };
    arm_metrics_substep(&m, NULL, hp);
    sample(&m, NULL, hp, hc, true, ev, &n_ev);
    assert_int_equal(n_ev, 1);
    assert_int_equal(ev[0].type, ARM_EVENT_TARGET_CAPTURED);
    assert_int_equal(ev[0].agent_a, 0); /* the human is agent n_robots = 0 */
    assert_int_equal(m.counts.disconnections, 0);
}

static void test_capacity(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[1];
    int n_ev = 0;
    init_metrics(&m, 3);
    double human[2] = { 0.5, 0.5 };
    double x[3][2] = { { 0.7, 0.6 }, { 2.0, 1.5 }, { 6.9, 4.5 } };
    assert_int_equal(arm_metrics_sample(&m, x, human, m.target_cell[0], false, ev, 1, &n_ev),
                     ARM_ERR_CAPACITY);
    assert_int_equal(n_ev, 1);
    assert_int_equal(m.counts.collisions_sample, 3); /* counts stay right */
}

static void test_settings(void **state) {
    (void)state;
    arm_metrics_settings_t set;
    arm_scenario_t s;
    arm_metrics_t m;
    char err[ARM_ERRMSG_LEN];
    arm_metrics_default_settings(&set);
    assert_int_equal(arm_metrics_validate_settings(&set, err, sizeof err), ARM_OK);
    set.tol_m = -1.0;
    assert_int_equal(arm_metrics_validate_settings(&set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "tol_m"));
    arm_metrics_default_settings(&set);
    assert_int_equal(set.redundant_rule, ARM_REDUNDANT_ALLOCATED);
    set.redundant_rule = (arm_redundant_rule_t)7;
    assert_int_equal(arm_metrics_validate_settings(&set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "redundant_rule"));
    arm_redundant_rule_t r = ARM_REDUNDANT_ALLOCATED;
    assert_int_equal(arm_metrics_redundant_rule_parse("any-pass", &r), ARM_OK);
    assert_int_equal(r, ARM_REDUNDANT_ANY_PASS);
    assert_int_equal(arm_metrics_redundant_rule_parse("allocated", &r), ARM_OK);
    assert_int_equal(r, ARM_REDUNDANT_ALLOCATED);
    assert_int_equal(arm_metrics_redundant_rule_parse("any", &r), ARM_ERR_INVALID);
    assert_string_equal(arm_metrics_redundant_rule_name(ARM_REDUNDANT_ANY_PASS), "any-pass");
    assert_string_equal(arm_metrics_redundant_rule_name((arm_redundant_rule_t)9), "?");
    arm_metrics_default_settings(&set);
    make_scenario(&s);
    assert_int_equal(arm_metrics_init(&m, &s, 10, &set, err, sizeof err), ARM_ERR_RANGE);
    assert_int_equal(arm_metrics_init(NULL, &s, 1, &set, err, sizeof err), ARM_ERR_INVALID);
}

/* init_metrics with the default settings (allocated capture and redundant rules). */
static void init_metrics_default(arm_metrics_t *m, int n_robots) {
    arm_metrics_settings_t set;
    arm_metrics_default_settings(&set);
    assert_int_equal(set.capture_rule, ARM_CAPTURE_ALLOCATED);
    init_metrics_with(m, n_robots, &set);
}

/* Default rule: a robot centre in a remaining target's cell captures it only while the
 * tracked plan allocates that target to that robot: no plan, the human, another robot or
 * nobody leave the target remaining (for the world too: the remaining mask). */
static void test_capture_needs_allocation(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics_default(&m, 2);
    double human[2] = { 0.5, 0.5 };
    arm_cell_t hc = { 0, 0 };
    double x[2][2] = { { 0.5, 5.5 }, { 3.5, 2.5 } }; /* robot 1 in target 0's cell */
    sample(&m, x, human, hc, false, ev, &n_ev);
    assert_int_equal(m.counts.targets_by_robots, 0); /* no plan yet */
    const int to_human[2] = { 2, ARM_AGENT_NONE_TEST };
    const int to_r0[2] = { 0, ARM_AGENT_NONE_TEST };
    const int nobody[2] = { ARM_AGENT_NONE_TEST, ARM_AGENT_NONE_TEST };
    const int *const seq[] = { to_human, to_r0, nobody };
    for (int q = 0; q < 3; q++) {
        arm_metrics_set_allocation(&m, seq[q], 2);
        sample(&m, x, human, hc, false, ev, &n_ev);
        assert_int_equal(count_type(ev, n_ev, ARM_EVENT_TARGET_CAPTURED), 0);
    }
    assert_int_equal(m.counts.targets_by_robots, 0);
    assert_int_equal(arm_metrics_remaining(&m), 3u);
    const int to_r1[2] = { 1, ARM_AGENT_NONE_TEST };
    arm_metrics_set_allocation(&m, to_r1, 2);
    sample(&m, x, human, hc, false, ev, &n_ev);
    assert_int_equal(count_type(ev, n_ev, ARM_EVENT_TARGET_CAPTURED), 1);
    assert_int_equal(m.captured_by[0], 1);
    assert_int_equal(arm_metrics_remaining(&m), 2u);
}

/* A target the plan leaves to the human stays hers when a robot crosses its cell: she
 * collects it, and nothing is redundant under either rule. */
static void test_pass_leaves_human_target(void **state) {
    (void)state;
    arm_metrics_t m;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    init_metrics_default(&m, 1);
    const int to_human[2] = { 1, ARM_AGENT_NONE_TEST };
    arm_metrics_set_allocation(&m, to_human, 2);
    double human[2] = { 0.5, 0.5 };
    double x[1][2] = { { 3.5, 2.5 } };
    arm_cell_t hc = { 0, 0 };
    sample(&m, x, human, hc, false, ev, &n_ev);
    double hp[2] = { 3.5, 2.5 };
    arm_cell_t tc = { 3, 2 };
    double y[1][2] = { { 0.5, 4.5 } };
    sample(&m, y, hp, tc, true, ev, &n_ev);
    assert_int_equal(m.captured_by[0], 1); /* the human (agent n_robots = 1) */
    assert_int_equal(m.counts.targets_by_human, 1);
    assert_int_equal(m.counts.targets_by_robots, 0);
    assert_int_equal(m.counts.redundant_allocated + m.counts.redundant_any_pass, 0);
}

/* Both redundant-visit rules are counted whatever the settings' rule: a robot crossing a
 * target another agent captured, its plan sending it elsewhere, is one any-pass visit and
 * no allocated one; redundant_visits and the events follow the settings' rule. */
static void test_both_redundant_rules_counted(void **state) {
    (void)state;
    arm_event_t ev[ARM_METRICS_MAX_EVENTS];
    int n_ev = 0;
    double human[2] = { 0.5, 0.5 };
    arm_cell_t hc = { 0, 0 };
    double x0[2][2] = { { 0.5, 3.5 }, { 3.5, 2.5 } };
    double x1[2][2] = { { 3.2, 2.5 }, { 1.5, 5.5 } };
    for (int rule = ARM_REDUNDANT_ALLOCATED; rule <= ARM_REDUNDANT_ANY_PASS; rule++) {
        arm_metrics_t m;
        init_metrics_rule(&m, 2, (arm_redundant_rule_t)rule);
        sample(&m, x0, human, hc, false, ev, &n_ev);
        const int alloc[2] = { ARM_AGENT_NONE_TEST, 0 };
        arm_metrics_set_allocation(&m, alloc, 2);
        for (int t = 0; t < 2; t++) sample(&m, x1, human, hc, false, ev, &n_ev);
        assert_int_equal(m.counts.redundant_allocated, 0);
        assert_int_equal(m.counts.redundant_any_pass, 1);
        /* now the plan sends robot 0 to target 0: the allocated rule counts it too, once */
        const int alloc2[2] = { 0, 0 };
        arm_metrics_set_allocation(&m, alloc2, 2);
        for (int t = 0; t < 2; t++) sample(&m, x1, human, hc, false, ev, &n_ev);
        assert_int_equal(m.counts.redundant_allocated, 1);
        assert_int_equal(m.counts.redundant_any_pass, 1);
        assert_int_equal(m.counts.redundant_visits, 1);
    }
}

static void test_capture_rule_settings(void **state) {
    (void)state;
    arm_metrics_settings_t set;
    char err[ARM_ERRMSG_LEN];
    arm_metrics_default_settings(&set);
    set.capture_rule = (arm_capture_rule_t)5;
    assert_int_equal(arm_metrics_validate_settings(&set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "capture_rule"));
    arm_capture_rule_t r = ARM_CAPTURE_ALLOCATED;
    assert_int_equal(arm_metrics_capture_rule_parse("any-pass", &r), ARM_OK);
    assert_int_equal(r, ARM_CAPTURE_ANY_PASS);
    assert_int_equal(arm_metrics_capture_rule_parse("allocated", &r), ARM_OK);
    assert_int_equal(r, ARM_CAPTURE_ALLOCATED);
    assert_int_equal(arm_metrics_capture_rule_parse("pass", &r), ARM_ERR_INVALID);
    assert_string_equal(arm_metrics_capture_rule_name(ARM_CAPTURE_ANY_PASS), "any-pass");
    assert_string_equal(arm_metrics_capture_rule_name((arm_capture_rule_t)3), "?");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_touching_is_no_collision),
        cmocka_unit_test(test_connected),
        cmocka_unit_test(test_capture_on_cell_border),
        cmocka_unit_test(test_collision_once_per_interval),
        cmocka_unit_test(test_collision_kinds),
        cmocka_unit_test(test_captures_and_redundant),
        cmocka_unit_test(test_pass_through_is_not_redundant),
        cmocka_unit_test(test_allocation_decides),
        cmocka_unit_test(test_human_first_and_lowest_robot),
        cmocka_unit_test(test_disconnections),
        cmocka_unit_test(test_no_robots),
        cmocka_unit_test(test_capacity),
        cmocka_unit_test(test_settings),
        cmocka_unit_test(test_capture_needs_allocation),
        cmocka_unit_test(test_pass_leaves_human_target),
        cmocka_unit_test(test_both_redundant_rules_counted),
        cmocka_unit_test(test_capture_rule_settings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
