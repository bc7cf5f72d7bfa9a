/* planner/prediction: Algorithm 1 on hand-made policy tables. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "planner/prediction.h"

#define N_T 2
static float probs[1 << N_T][ARM_N_CELLS][ARM_N_ACTIONS];

/* The fixed layout: obstacles (2,1) (2,2) (4,4) (4,5), F (6,6); targets B at (3,0), A at (6,3). */
static void layout(arm_mdp_env_t *e) {
    memset(e, 0, sizeof *e);
    e->obstacle[1][2] = e->obstacle[2][2] = e->obstacle[4][4] = e->obstacle[5][4] = 1;
    e->terminal.c = 6;
    e->terminal.r = 6;
    e->n_targets = N_T;
    e->targets[0].type = ARM_TARGET_B;
    e->targets[0].cell.c = 3;
    e->targets[0].cell.r = 0;
    e->targets[1].type = ARM_TARGET_A;
    e->targets[1].cell.c = 6;
    e->targets[1].cell.r = 3;
    e->max_steps = 30;
}

typedef int (*policy_fn)(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem);

/* Table putting 0.6 on f's action and 0.1 on each other one. */
static arm_policy_table_t make_table(const arm_mdp_env_t *e, policy_fn f) {
    for (uint32_t m = 0; m < (1u << N_T); m++)
        for (int i = 0; i < ARM_N_CELLS; i++) {
            int a = f(e, arm_cell_from_index(i), m);
            for (int k = 0; k < ARM_N_ACTIONS; k++) probs[m][i][k] = k == a ? 0.6f : 0.1f;
        }
    arm_policy_table_t t;
    memset(&t, 0, sizeof t);
    t.version = 1;
    t.kind = ARM_POLICY_AIRL;
    t.n_targets = N_T;
    t.probs = &probs[0][0][0];
    return t;
}

/* East along the row, then north; collect on a remaining target. */
static int east_then_north(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    if (arm_mdp_target_here(e, c, rem) >= 0) return ARM_COLLECT;
    return c.c < 6 ? ARM_EAST : ARM_NORTH;
}
static int always_collect(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    (void)e, (void)c, (void)rem;
    return ARM_COLLECT;
}
static int east_west(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    (void)e, (void)rem;
    return c.c == 0 ? ARM_EAST : ARM_WEST;
}

/* The tests' state (*st): the layout, a table over it (east_then_north's unless the test
 * makes another) and a prediction. */
typedef struct fixture {
    arm_mdp_env_t e;
    arm_policy_table_t t;
    arm_prediction_t p;
} fixture_t;

static int setup(void **st) {
    fixture_t *f = calloc(1, sizeof *f);
    if (f == NULL) return -1;
    layout(&f->e);
    f->t = make_table(&f->e, east_then_north);
    *st = f;
    return 0;
}

static int teardown(void **st) {
    free(*st);
    return 0;
}
#define FX_TEST(test) cmocka_unit_test_setup_teardown(test, setup, teardown)

/* Algorithm 1 from cell (c, r) with the remaining set rem, N_max 30, loops stopped. */
static const arm_prediction_t *predict(fixture_t *f, int c, int r, uint32_t rem) {
    const arm_cell_t s = { c, r };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, rem, 30, ARM_PRED_LOOP_STOP, &f->p),
                     ARM_OK);
    return &f->p;
}

static void test_follows_argmax_to_terminal_and_collects_on_the_way(void **st) {
    fixture_t *f = *st;
    const arm_prediction_t *p = predict(f, 0, 0, 3u);
    /* 6 moves east, 6 moves north, two collects. */
    assert_int_equal(p->n, 14);
    assert_true(p->reached_terminal);
    assert_false(p->truncated);
    assert_false(p->loop);
    assert_int_equal(p->action[3], ARM_COLLECT); /* at (3,0) after 3 moves */
    assert_int_equal(p->take_step[0], 4);
    assert_true(arm_cell_eq(p->cell[3], p->cell[4]));
    assert_int_equal(p->take_step[1], 4 + 3 + 3 + 1);
    assert_int_equal(p->taken, 3u);
    assert_int_equal(p->remaining[p->n], 0u);
    assert_int_equal(p->cell[p->n].c, 6);
    assert_int_equal(p->cell[p->n].r, 6);
}

static void test_waypoints_are_cell_centres_and_clamp_beyond_the_end(void **st) {
    fixture_t *f = *st;
    const arm_prediction_t *p = predict(f, 5, 5, 0u);
    assert_int_equal(p->n, 2);
    assert_true(fabs(p->xy[1][0] - 6.5) < 1e-12 && fabs(p->xy[1][1] - 5.5) < 1e-12);
    const double *far = arm_prediction_xy(p, 25);
    assert_true(fabs(far[0] - 6.5) < 1e-12 && fabs(far[1] - 6.5) < 1e-12);
}

static void test_ties_go_to_the_lowest_action(void **st) {
    fixture_t *f = *st;
    for (int i = 0; i < ARM_N_CELLS; i++)
        for (int k = 0; k < ARM_N_ACTIONS; k++) probs[0][i][k] = 0.2f;
    /* Uniform rows: north (0) every time, up to the wall, then a blocked move: a loop. */
    const arm_prediction_t *p = predict(f, 0, 3, 0u);
    for (int l = 0; l < p->n; l++) assert_int_equal(p->action[l], ARM_NORTH);
    assert_int_equal(p->n, 3);
    assert_int_equal(p->cell[3].r, 6);
}

static void test_blocked_move_is_a_loop_reported_and_stopped(void **st) {
    fixture_t *f = *st;
    for (int i = 0; i < ARM_N_CELLS; i++)
        for (int k = 0; k < ARM_N_ACTIONS; k++) probs[0][i][k] = 0.2f;
    const arm_prediction_t *p = predict(f, 0, 5, 0u);
    assert_true(p->loop);
    assert_true(p->truncated);
    assert_false(p->reached_terminal);
    assert_int_equal(p->loop_start, 1);
    assert_int_equal(p->n, 1);
}

static void test_collect_on_nothing_loops_at_once(void **st) {
    fixture_t *f = *st;
    f->t = make_table(&f->e, always_collect);
    const arm_prediction_t *p = predict(f, 1, 1, 3u);
    assert_int_equal(p->n, 0);
    assert_true(p->loop);
    assert_int_equal(p->loop_start, 0);
    assert_int_equal(p->taken, 0u);
}

static void test_two_cell_cycle_unrolls_to_n_max_when_asked(void **st) {
    fixture_t *f = *st;
    f->t = make_table(&f->e, east_west);
    arm_cell_t s = { 0, 4 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, 0u, 9, ARM_PRED_LOOP_UNROLL, &f->p),
                     ARM_OK);
    assert_int_equal(f->p.n, 9);
    assert_true(f->p.loop);
    assert_int_equal(f->p.loop_start, 0);
    for (int l = 0; l <= 9; l++) assert_int_equal(f->p.cell[l].c, l % 2);
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, 0u, 9, ARM_PRED_LOOP_STOP, &f->p), ARM_OK);
    assert_int_equal(f->p.n, 1);
}

static void test_truncates_at_n_max(void **st) {
    fixture_t *f = *st;
    arm_cell_t s = { 0, 0 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, 0u, 5, ARM_PRED_LOOP_STOP, &f->p), ARM_OK);
    assert_int_equal(f->p.n, 5);
    assert_true(f->p.truncated);
    assert_false(f->p.loop);
}

static void test_captured_target_is_not_collected(void **st) {
    fixture_t *f = *st;
    /* Target 0 captured by a robot: the human walks past it. */
    const arm_prediction_t *p = predict(f, 0, 0, 2u);
    assert_int_equal(p->take_step[0], 0);
    assert_int_equal(p->taken, 2u);
    assert_int_equal(p->n, 13);
}

static void test_start_on_terminal_predicts_nothing(void **st) {
    fixture_t *f = *st;
    const arm_prediction_t *p = predict(f, f->e.terminal.c, f->e.terminal.r, 3u);
    assert_int_equal(p->n, 0);
    assert_true(p->reached_terminal);
}

static void test_rejects_obstacle_start_and_mismatched_table(void **st) {
    fixture_t *f = *st;
    arm_cell_t obst = { 2, 1 }, out = { 7, 0 }, ok = { 0, 0 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, obst, 0u, 30, 0, &f->p), ARM_ERR_INVALID);
    assert_int_equal(arm_predict_human(&f->e, &f->t, out, 0u, 30, 0, &f->p), ARM_ERR_INVALID);
    assert_int_equal(arm_predict_human(&f->e, &f->t, ok, 0u, 41, 0, &f->p), ARM_ERR_INVALID);
    f->t.n_targets = 3;
    assert_int_equal(arm_predict_human(&f->e, &f->t, ok, 0u, 30, 0, &f->p), ARM_ERR_INVALID);
}

/* A self-loop of the argmax (collect on an empty cell): SKIP_STAYS takes the most likely
 * action that changes the state instead, and the path goes on to F. */
static int collect_except_on_row_6(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem) {
    (void)e, (void)rem;
    return c.r == 6 ? ARM_EAST : ARM_COLLECT;
}
static void test_skip_stays_leaves_a_self_loop_by_the_most_likely_move(void **st) {
    fixture_t *f = *st;
    f->e.n_targets = 0;
    f->t = make_table(&f->e, collect_except_on_row_6);
    /* in every cell but row 6: collect 0.6, then north 0.2, others 0.1/3 */
    for (uint32_t m = 0; m < (1u << N_T); m++)
        for (int i = 0; i < ARM_N_CELLS; i++)
            if (arm_cell_from_index(i).r != 6) {
                probs[m][i][ARM_COLLECT] = 0.6f;
                probs[m][i][ARM_NORTH] = 0.2f;
                probs[m][i][ARM_SOUTH] = probs[m][i][ARM_WEST] = probs[m][i][ARM_EAST] = 0.2f / 3;
            }
    f->t.n_targets = 0;
    const arm_prediction_t *p = predict(f, 6, 0, 0u);
    assert_true(p->loop); /* plain Algorithm 1: stuck at the start */
    assert_int_equal(p->n, 0);
    arm_cell_t s = { 6, 0 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, 0u, 30, ARM_PRED_LOOP_SKIP_STAYS, &f->p),
                     ARM_OK);
    assert_false(p->loop);
    assert_true(p->reached_terminal);
    assert_int_equal(p->n, 6); /* north x6 from (6,0) to F (6,6) */
    for (int l = 0; l < p->n; l++) assert_int_equal(p->action[l], ARM_NORTH);
}

/* SKIP_STAYS keeps a real collect (it changes the remaining set) and still stops a longer
 * cycle. */
static void test_skip_stays_keeps_collects_and_stops_cycles(void **st) {
    fixture_t *f = *st;
    const arm_prediction_t *p = predict(f, 0, 0, 3u);
    arm_prediction_t q;
    arm_cell_t s = { 0, 0 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s, 3u, 30, ARM_PRED_LOOP_SKIP_STAYS, &q),
                     ARM_OK);
    assert_int_equal(q.n, p->n);
    assert_int_equal(q.taken, p->taken);
    assert_true(q.taken != 0);
    f->t = make_table(&f->e, east_west);
    arm_cell_t s2 = { 0, 3 };
    assert_int_equal(arm_predict_human(&f->e, &f->t, s2, 0u, 30, ARM_PRED_LOOP_SKIP_STAYS, &q),
                     ARM_OK);
    assert_true(q.loop);
    assert_true(q.truncated);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        FX_TEST(test_skip_stays_leaves_a_self_loop_by_the_most_likely_move),
        FX_TEST(test_skip_stays_keeps_collects_and_stops_cycles),
        FX_TEST(test_follows_argmax_to_terminal_and_collects_on_the_way),
        FX_TEST(test_waypoints_are_cell_centres_and_clamp_beyond_the_end),
        FX_TEST(test_ties_go_to_the_lowest_action),
        FX_TEST(test_blocked_move_is_a_loop_reported_and_stopped),
        FX_TEST(test_collect_on_nothing_loops_at_once),
        FX_TEST(test_two_cell_cycle_unrolls_to_n_max_when_asked),
        FX_TEST(test_truncates_at_n_max),
        FX_TEST(test_captured_target_is_not_collected),
        FX_TEST(test_start_on_terminal_predicts_nothing),
        FX_TEST(test_rejects_obstacle_start_and_mismatched_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
