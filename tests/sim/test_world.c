/* Tests of sim/world: the human from pi*, exact robot integration, captures, the end. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sim/world.h"

/* cmocka 1.1.5 has no assert_double_equal */
#define assert_near(a, b, eps) assert_true(fabs((double)(a) - (double)(b)) <= (eps))

/* Fixture: the fixed layout, target A (index 0) at (1,0), B (index 1) at (3,0), human at
 * (0,0), robot 1 at (6,1), robot 2 at (6,0). */
static const char k_map[] = "name = world_test\n"
                            "map:\n"
                            ". . . . . . F\n"
                            ". . . . O . .\n"
                            ". . . . O . .\n"
                            ". . . . . . .\n"
                            ". . O . . . .\n"
                            ". . O . . . 1\n"
                            "H A . B . . 2\n";

typedef int (*policy_fn)(arm_cell_t cell, uint32_t rem);

typedef struct fixture {
    arm_scenario_t scn;
    arm_policy_table_t pi;
    arm_world_settings_t set;
    arm_world_t w;
} fixture_t;

/* A pi* table from a deterministic rule (one-hot rows), or uniform when fn is NULL. */
static void make_table(fixture_t *f, policy_fn fn) {
    arm_policy_table_t *t = &f->pi;
    memset(t, 0, sizeof(*t));
    t->version = ARM_TABLE_VERSION;
    t->kind = ARM_POLICY_HUMAN;
    t->n_targets = f->scn.n_targets;
    t->layout_hash = arm_scenario_layout_hash(&f->scn);
    size_t rows = ((size_t)1 << t->n_targets) * ARM_N_CELLS;
    t->probs = calloc(rows * ARM_N_ACTIONS, sizeof(float));
    assert_non_null(t->probs);
    for (uint32_t rem = 0; rem < (1u << t->n_targets); rem++)
        for (int i = 0; i < ARM_N_CELLS; i++) {
            float *p = t->probs + ((size_t)rem * ARM_N_CELLS + i) * ARM_N_ACTIONS;
            if (!fn) {
                for (int a = 0; a < ARM_N_ACTIONS; a++) p[a] = 0.2f;
            } else {
                p[fn(arm_cell_from_index(i), rem)] = 1.0f;
            }
        }
}

static void setup_fixture(fixture_t *f, policy_fn fn) {
    char err[ARM_ERRMSG_LEN];
    memset(f, 0, sizeof(*f));
    assert_int_equal(
        arm_scenario_parse(&f->scn, k_map, sizeof k_map - 1, "world_test.scn", err, sizeof err),
        ARM_OK);
    make_table(f, fn);
    arm_world_default_settings(&f->set);
    f->set.seed = 7;
    f->set.mission_id = 42;
}

static void start(fixture_t *f) {
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_world_init(&f->w, &f->scn, &f->pi, &f->set, err, sizeof err), ARM_OK);
}

/* Run one step with the same acceleration for every robot. */
static void run_step(arm_world_t *w, double ax, double ay) {
    double acc[ARM_MAX_ROBOTS][2];
    for (int i = 0; i < ARM_MAX_ROBOTS; i++) {
        acc[i][0] = ax;
        acc[i][1] = ay;
    }
    assert_int_equal(arm_world_begin_step(w), ARM_OK);
    for (int j = 0; j < w->substeps; j++)
        assert_int_equal(arm_world_substep(w, acc), j == w->substeps - 1 ? 1 : 0);
}

static int count_events(const arm_world_t *w, arm_event_type_t t) {
    const arm_event_t *ev;
    int n = arm_world_events(w, &ev), k = 0;
    for (int i = 0; i < n; i++) k += ev[i].type == t;
    return k;
}

static int go_east(arm_cell_t c, uint32_t rem) {
    (void)c;
    (void)rem;
    return ARM_EAST;
}
static int always_collect(arm_cell_t c, uint32_t rem) {
    (void)c;
    (void)rem;
    return ARM_COLLECT;
}
/* East along row 0, collecting each remaining target on the way; then north at column 6. */
static int collector(arm_cell_t c, uint32_t rem) {
    if ((c.c == 1 && c.r == 0 && (rem & 1u)) || (c.c == 3 && c.r == 0 && (rem & 2u)))
        return ARM_COLLECT;
    if (c.c < 6) return ARM_EAST;
    return ARM_NORTH;
}

static void test_init(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, go_east);
    start(&f);
    arm_team_state_t ts;
    arm_world_team_state(&f.w, &ts);
    assert_int_equal(ts.step, 0);
    assert_int_equal(ts.utime, 0);
    assert_int_equal(ts.mission_id, 42);
    assert_int_equal(ts.human_cell.c, 0);
    assert_int_equal(ts.human_cell.r, 0);
    assert_int_equal(ts.remaining, 3u);
    assert_int_equal(ts.n_robots, 2);
    assert_true(ts.robot_x[0][0] == 6.5 && ts.robot_x[0][2] == 1.5);
    assert_true(ts.robot_x[1][1] == 0.0 && ts.robot_x[1][3] == 0.0);
    assert_false(arm_world_done(&f.w));
    assert_int_equal(f.w.metrics.counts.instants, 1);
    /* robots 1 and 2 are 1 m apart: touching cells, no collision */
    assert_int_equal(f.w.metrics.counts.collisions_strict, 0);
    arm_policy_table_destroy(&f.pi);
}

static void test_exact_integration(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, always_collect);
    start(&f);
    const double ax = -0.7, ay = 1.3; /* from rest at (6.5, 1.5) */
    run_step(&f.w, ax, ay);
    run_step(&f.w, ax, ay);
    /* after 2 s of constant acceleration: p = p0 + a t^2 / 2, v = a t */
    double x[4];
    arm_world_robot_state(&f.w, 0, x);
    assert_near(x[0], 6.5 + 0.5 * ax * 4.0, 1e-12);
    assert_near(x[1], ax * 2.0, 1e-12);
    assert_near(x[2], 1.5 + 0.5 * ay * 4.0, 1e-12);
    assert_near(x[3], ay * 2.0, 1e-12);
    assert_int_equal(arm_world_utime(&f.w, 2, 0), 2000000);
    assert_int_equal(arm_world_utime(&f.w, 1, 3), 1300000);
    arm_policy_table_destroy(&f.pi);
}

static void test_clamp_and_reject(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, always_collect);
    start(&f);
    double acc[ARM_MAX_ROBOTS][2] = { { 100.0, -100.0 }, { 0.0, 0.0 } };
    assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
    assert_int_equal(arm_world_begin_step(&f.w), ARM_ERR_STATE); /* already in a step */
    assert_int_equal(arm_world_substep(&f.w, acc), 0);
    assert_true(f.w.last_acc[0][0] == 5.0 && f.w.last_acc[0][1] == -5.0);
    acc[1][0] = NAN;
    assert_int_equal(arm_world_substep(&f.w, acc), ARM_ERR_INVALID);
    arm_policy_table_destroy(&f.pi);
}

static void test_human_constant_speed(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, go_east);
    start(&f);
    double acc[ARM_MAX_ROBOTS][2] = { { 0 } };
    assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
    assert_int_equal(f.w.human_action, ARM_EAST);
    for (int j = 1; j < f.w.substeps; j++) {
        assert_int_equal(arm_world_substep(&f.w, acc), 0);
        assert_near(f.w.human_xy[0], 0.5 + (double)j / f.w.substeps, 1e-12);
        assert_true(f.w.human_xy[1] == 0.5);
    }
    assert_int_equal(arm_world_substep(&f.w, acc), 1);
    assert_true(f.w.human_xy[0] == 1.5);
    assert_int_equal(f.w.human.pos.c, 1);
    assert_int_equal(f.w.step, 1);
    arm_policy_table_destroy(&f.pi);
}

static void test_human_collects_and_reaches_f(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, collector);
    f.set.no_robots = true;
    start(&f);
    assert_int_equal(f.w.n_robots, 0);
    int steps = 0;
    while (!arm_world_done(&f.w)) {
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, NULL) >= 0);
        steps++;
        if (steps == 2) /* east, collect: target 0 at instant 2 */
            assert_int_equal(count_events(&f.w, ARM_EVENT_TARGET_CAPTURED), 1);
    }
    /* east, collect, east, east, collect, east, east, east, then 6 times north */
    assert_int_equal(steps, 14);
    assert_int_equal(f.w.status, ARM_WORLD_DONE_TERMINAL);
    assert_int_equal(f.w.metrics.counts.targets_by_human, 2);
    assert_int_equal(f.w.human.remaining, 0u);
    assert_int_equal(arm_world_begin_step(&f.w), ARM_ERR_STATE);
    /* return: 14 moves, two rewards */
    assert_near(f.w.human_return, 14 * -0.1 + 0.5 + 1.0, 1e-12);
    arm_policy_table_destroy(&f.pi);
}

static void test_max_steps(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, always_collect);
    f.set.max_steps = 5;
    start(&f);
    int steps = 0;
    while (!arm_world_done(&f.w)) {
        run_step(&f.w, 0.0, 0.0);
        steps++;
    }
    assert_int_equal(steps, 5);
    assert_int_equal(f.w.status, ARM_WORLD_DONE_MAX_STEPS);
    arm_team_state_t ts;
    arm_world_team_state(&f.w, &ts);
    assert_int_equal(ts.step, 5);
    assert_int_equal(ts.utime, 5000000);
    arm_policy_table_destroy(&f.pi);
}

/* Robot 2 (index 1) drives west from (6.5, 0.5) with a bang-bang profile onto (3.5, 0.5),
 * target 1's cell, before the human gets there: the robot captures it; the human, seeing
 * the target gone, walks past without collecting. */
static void test_robot_capture_changes_human(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, collector);
    start(&f);
    arm_plan_t plan; /* the tracked plan sends robot 1 to target 1 (capture rule) */
    memset(&plan, 0, sizeof plan);
    plan.n_targets = 2;
    plan.target_agent[0] = -1;
    plan.target_agent[1] = 1;
    arm_world_set_plan(&f.w, &plan);
    /* 3 m in 2 s from rest to rest: a = -3 m/s^2 for 1 s, then +3 m/s^2 for 1 s */
    double acc[ARM_MAX_ROBOTS][2] = { { 0, 0 }, { -3.0, 0 } };
    for (int k = 0; k < 2; k++) {
        acc[1][0] = k == 0 ? -3.0 : 3.0;
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, acc) >= 0);
    }
    assert_near(f.w.x[1][0], 3.5, 1e-12);
    assert_int_equal(arm_world_captured_by(&f.w, 1), 1);
    assert_int_equal(count_events(&f.w, ARM_EVENT_TARGET_CAPTURED), 2); /* human: 0, robot: 1 */
    assert_int_equal(f.w.human.remaining, 0u);
    /* the robot now leaves north; the human continues east without collecting at (3,0) */
    acc[1][0] = 0.0;
    acc[1][1] = 2.0;
    while (!arm_world_done(&f.w)) {
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        assert_int_not_equal(f.w.human_action, ARM_COLLECT);
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, acc) >= 0);
        acc[1][1] = 0.0;
    }
    assert_int_equal(f.w.metrics.counts.targets_by_human, 1);
    assert_int_equal(f.w.metrics.counts.targets_by_robots, 1);
    arm_policy_table_destroy(&f.pi);
}

/* Robot 1 crosses the human's path between two sampling instants only: strict counts it,
 * the sampling view does not. */
static void test_strict_collision_between_instants(void **state) {
    (void)state;
    fixture_t f;
    setup_fixture(&f, go_east);
    start(&f);
    /* robot 0 runs west along y = 0.7 at 2 m/s from x = 2.5 while the human walks east
     * along y = 0.5 from x = 0.5: their bodies overlap for t in (0.52, 0.82) s only. */
    f.w.x[0][0] = 2.5;
    f.w.x[0][1] = -2.0;
    f.w.x[0][2] = 0.7;
    f.w.x[0][3] = 0.0;
    run_step(&f.w, 0.0, 0.0);
    assert_int_equal(f.w.metrics.counts.collisions_strict_by_kind[ARM_COLL_ROBOT_HUMAN], 1);
    assert_int_equal(f.w.metrics.counts.collisions_sample, 0);
    arm_policy_table_destroy(&f.pi);
}

/* Redundant visits of robots follow the tracked plan (arm_world_set_plan): the human
 * collects target 0 at (1,0) at instant 2; robot 0 is then put on that cell and scored at
 * instant 3. Only a plan of step 2 that allocates target 0 to robot 0 makes it redundant
 * (default rule); under any-pass the mere presence does. */
static int redundant_after_pass(int variant) {
    fixture_t f;
    setup_fixture(&f, collector);
    if (variant == 3) f.set.metrics.redundant_rule = ARM_REDUNDANT_ANY_PASS;
    start(&f);
    arm_plan_t plan;
    memset(&plan, 0, sizeof plan);
    plan.n_targets = 2;
    plan.target_agent[0] = 0; /* robot 0 takes target 0 */
    plan.target_agent[1] = -1;
    if (variant >= 4) /* a plan of step 0 that allocates target 0 to robot 0 */
        arm_world_set_plan(&f.w, &plan);
    run_step(&f.w, 0.0, 0.0);
    run_step(&f.w, 0.0, 0.0);
    assert_int_equal(arm_world_captured_by(&f.w, 0), 2); /* the human */
    f.w.x[0][0] = 1.5;
    f.w.x[0][2] = 0.5;
    if (variant == 1) {
        plan.target_agent[0] = 1; /* the other robot */
        arm_world_set_plan(&f.w, &plan);
    } else if (variant == 2) {
        arm_world_set_plan(&f.w, &plan);
    } else if (variant == 4) {
        arm_world_set_plan(&f.w, NULL);
    }
    run_step(&f.w, 0.0, 0.0);
    int n = f.w.metrics.counts.redundant_visits;
    if (n > 0) {
        const arm_event_t *ev;
        int ne = arm_world_events(&f.w, &ev), found = 0;
        for (int i = 0; i < ne; i++)
            if (ev[i].type == ARM_EVENT_REDUNDANT_VISIT) {
                assert_int_equal(ev[i].step, 3);
                assert_int_equal(ev[i].agent_a, 0);
                assert_int_equal(ev[i].agent_b, 2);
                assert_int_equal(ev[i].target, 0);
                found++;
            }
        assert_int_equal(found, n);
    }
    arm_policy_table_destroy(&f.pi);
    return n;
}

static void test_redundant_follows_tracked_plan(void **state) {
    (void)state;
    assert_int_equal(redundant_after_pass(0), 0); /* no plan: passing through */
    assert_int_equal(redundant_after_pass(1), 0); /* allocated to the other robot */
    assert_int_equal(redundant_after_pass(2), 1); /* allocated to this robot */
    assert_int_equal(redundant_after_pass(3), 1); /* any-pass rule, no plan */
    assert_int_equal(redundant_after_pass(4), 0); /* allocation cleared */
    assert_int_equal(redundant_after_pass(5), 1); /* no newer plan: step 0's still tracked */
}

static void run_mission_actions(uint64_t seed, int *actions, int *n) {
    fixture_t f;
    setup_fixture(&f, NULL);
    f.set.seed = seed;
    f.set.no_robots = true;
    start(&f);
    *n = 0;
    while (!arm_world_done(&f.w)) {
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        actions[(*n)++] = f.w.human_action;
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, NULL) >= 0);
    }
    arm_policy_table_destroy(&f.pi);
}

static void test_same_seed_same_mission(void **state) {
    (void)state;
    int a[64], b[64], c[64], na, nb, nc;
    run_mission_actions(123, a, &na);
    run_mission_actions(123, b, &nb);
    run_mission_actions(124, c, &nc);
    assert_int_equal(na, nb);
    assert_memory_equal(a, b, sizeof(int) * (size_t)na);
    assert_true(nc != na || memcmp(a, c, sizeof(int) * (size_t)na) != 0);
    /* first action = the HUMAN stream's first draw from the uniform row */
    arm_rng_t g;
    arm_rng_init_stream(&g, 123, ARM_STREAM_HUMAN);
    const float p[5] = { 0.2f, 0.2f, 0.2f, 0.2f, 0.2f };
    assert_int_equal(a[0], arm_rng_sample(&g, p, 5));
}

/* The same drive as test_robot_capture_changes_human, but the tracked plan leaves target 1
 * to the human (allocated capture rule, the default): the robot's pass captures nothing,
 * the world keeps the target, and the human collects it. Under any-pass it is the robot's. */
static int captured_by_after_pass(bool any_pass) {
    fixture_t f;
    setup_fixture(&f, collector);
    if (any_pass) f.set.metrics.capture_rule = ARM_CAPTURE_ANY_PASS;
    start(&f);
    arm_plan_t plan;
    memset(&plan, 0, sizeof plan);
    plan.n_targets = 2;
    plan.target_agent[0] = 2; /* the human */
    plan.target_agent[1] = 2;
    arm_world_set_plan(&f.w, &plan);
    double acc[ARM_MAX_ROBOTS][2] = { { 0, 0 }, { -3.0, 0 } };
    for (int k = 0; k < 2; k++) {
        acc[1][0] = k == 0 ? -3.0 : 3.0;
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, acc) >= 0);
    }
    assert_near(f.w.x[1][0], 3.5, 1e-12);
    if (!any_pass) assert_int_equal(f.w.human.remaining, 2u); /* target 1 still in the world */
    acc[1][0] = 0.0;
    acc[1][1] = 2.0;
    while (!arm_world_done(&f.w)) {
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, acc) >= 0);
        acc[1][1] = 0.0;
    }
    int by = arm_world_captured_by(&f.w, 1);
    arm_policy_table_destroy(&f.pi);
    return by;
}

static void test_pass_through_captures_only_if_allocated(void **state) {
    (void)state;
    assert_int_equal(captured_by_after_pass(false), 2); /* the human */
    assert_int_equal(captured_by_after_pass(true), 1);  /* robot 1, passing */
}

/* Human deviation: epsilon 0 deviates never (pi*'s actions); epsilon 1 replaces every
 * action by the DEVIATION stream's uniform draw (one uniform, then one integer per step);
 * same seed, same deviations; 0.4 deviates on some steps only; out of [0, 1] is refused. */
static void run_eps_actions(uint64_t seed, double eps, int *actions, int *n, int *dev) {
    fixture_t f;
    setup_fixture(&f, go_east);
    f.set.seed = seed;
    f.set.no_robots = true;
    f.set.human_epsilon = eps;
    f.set.max_steps = 12;
    start(&f);
    *n = 0;
    while (!arm_world_done(&f.w)) {
        assert_int_equal(arm_world_begin_step(&f.w), ARM_OK);
        actions[(*n)++] = f.w.human_action;
        for (int j = 0; j < f.w.substeps; j++) assert_true(arm_world_substep(&f.w, NULL) >= 0);
    }
    *dev = f.w.human_deviations;
    arm_policy_table_destroy(&f.pi);
}

static void test_human_epsilon(void **state) {
    (void)state;
    int a[64], b[64], c[64], na, nb, nc, da, db, dc;
    run_eps_actions(5, 0.0, a, &na, &da);
    assert_int_equal(da, 0);
    for (int i = 0; i < na; i++) assert_int_equal(a[i], 3); /* go_east: east every step */
    run_eps_actions(5, 1.0, b, &nb, &db);
    assert_int_equal(db, nb);
    arm_rng_t g;
    arm_rng_init_stream(&g, 5, ARM_STREAM_DEVIATION);
    for (int i = 0; i < nb; i++) {
        (void)arm_rng_uniform01(&g);
        assert_int_equal(b[i], (int)arm_rng_uniform_int(&g, ARM_N_ACTIONS));
    }
    run_eps_actions(5, 1.0, c, &nc, &dc);
    assert_int_equal(nc, nb);
    assert_memory_equal(b, c, sizeof(int) * (size_t)nb);
    run_eps_actions(5, 0.4, c, &nc, &dc);
    assert_true(dc > 0 && dc < nc);
    fixture_t f;
    char err[ARM_ERRMSG_LEN];
    setup_fixture(&f, go_east);
    f.set.human_epsilon = 1.5;
    assert_int_equal(arm_world_init(&f.w, &f.scn, &f.pi, &f.set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "human_epsilon"));
    arm_policy_table_destroy(&f.pi);
}

static void test_settings_and_table_checks(void **state) {
    (void)state;
    fixture_t f;
    char err[ARM_ERRMSG_LEN];
    setup_fixture(&f, go_east);
    f.set.substeps = 101;
    assert_int_equal(arm_world_init(&f.w, &f.scn, &f.pi, &f.set, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "substeps"));
    f.set.substeps = 4;
    f.pi.kind = ARM_POLICY_AIRL;
    assert_int_equal(arm_world_init(&f.w, &f.scn, &f.pi, &f.set, err, sizeof err),
                     ARM_ERR_MISMATCH);
    f.pi.kind = ARM_POLICY_HUMAN;
    f.pi.layout_hash ^= 1;
    assert_int_equal(arm_world_init(&f.w, &f.scn, &f.pi, &f.set, err, sizeof err),
                     ARM_ERR_MISMATCH);
    f.pi.layout_hash ^= 1;
    assert_int_equal(arm_world_init(&f.w, &f.scn, &f.pi, &f.set, err, sizeof err), ARM_OK);
    assert_int_equal(f.w.substeps, 4);
    assert_int_equal(arm_world_utime(&f.w, 0, 1), 250000);
    assert_int_equal(arm_world_init(NULL, &f.scn, &f.pi, &f.set, err, sizeof err), ARM_ERR_INVALID);
    arm_policy_table_destroy(&f.pi);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_init),
        cmocka_unit_test(test_exact_integration),
        cmocka_unit_test(test_clamp_and_reject),
        cmocka_unit_test(test_human_constant_speed),
        cmocka_unit_test(test_human_collects_and_reaches_f),
        cmocka_unit_test(test_max_steps),
        cmocka_unit_test(test_robot_capture_changes_human),
        cmocka_unit_test(test_strict_collision_between_instants),
        cmocka_unit_test(test_redundant_follows_tracked_plan),
        cmocka_unit_test(test_same_seed_same_mission),
        cmocka_unit_test(test_settings_and_table_checks),
        cmocka_unit_test(test_pass_through_captures_only_if_allocated),
        cmocka_unit_test(test_human_epsilon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
