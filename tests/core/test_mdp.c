/*
 * The human MDP (core/mdp.c) against docs/FORMATS.md "The human MDP": one test per rule of
 * step(), the feature layout and the randomized environment procedure.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "core/mdp.h"

/* env1_sparse: targets 0 B(4,6) 1 B(1,4) 2 A(3,2) 3 A(6,1); obstacles (2,1) (2,2) (4,4)
 * (4,5); F (6,6); H (0,0). */
static void load_env1(arm_mdp_env_t *e) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    assert_int_equal(arm_scenario_load(&s, "scenarios/env1_sparse.scn", err, sizeof err), ARM_OK);
    arm_mdp_env_from_scenario(e, &s);
}

static arm_mdp_state_t at(int c, int r, uint32_t rem, int t) {
    arm_mdp_state_t st = { { c, r }, rem, t, false };

    return st;
}

static void step_ok(const arm_mdp_env_t *e, arm_mdp_state_t st, int a, arm_mdp_state_t *n,
                    double *rw) {
    assert_int_equal(arm_mdp_step(e, &st, a, n, rw), ARM_OK);
}

static void test_env_from_scenario_copies_layout_targets_and_rewards(void **state) {
    arm_mdp_env_t e;

    (void)state;
    load_env1(&e);
    assert_int_equal(e.obstacle[1][2], 1);
    assert_int_equal(e.obstacle[5][4], 1);
    assert_int_equal(e.obstacle[0][0], 0);
    assert_true(arm_cell_eq(e.terminal, (arm_cell_t){ 6, 6 }));
    assert_int_equal(e.n_targets, 4);
    assert_int_equal(e.targets[2].type, ARM_TARGET_A);
    assert_true(arm_cell_eq(e.targets[2].cell, (arm_cell_t){ 3, 2 }));
    assert_int_equal(e.max_steps, 30);
    assert_true(e.reward_a == 0.5 && e.reward_b == 1.0 && e.reward_collision == -1.0 &&
                e.reward_move == -0.1 && e.reward_fail == -20.0);
}

static void test_reset_starts_with_every_target_remaining(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t st;

    (void)state;
    load_env1(&e);
    arm_mdp_reset(&e, (arm_cell_t){ 0, 0 }, &st);
    assert_true(arm_cell_eq(st.pos, (arm_cell_t){ 0, 0 }));
    assert_int_equal(st.remaining, 0xF);
    assert_int_equal(st.t, 0);
    assert_false(st.done);
}

static void test_each_move_goes_one_cell_and_costs_r_m(void **state) {
    static const int dc[4] = { 0, 0, -1, 1 }, dr[4] = { 1, -1, 0, 0 };
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;
    int a;

    (void)state;
    load_env1(&e);
    for (a = 0; a < 4; a++) {
        step_ok(&e, at(1, 3, 0xF, 0), a, &n, &rw);
        assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 1 + dc[a], 3 + dr[a] }));
        assert_true(rw == e.reward_move);
        assert_int_equal(n.t, 1);
        assert_int_equal(n.remaining, 0xF);
        assert_false(n.done);
    }
}

static void test_move_into_wall_stays_and_costs_r_c(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(0, 0, 0xF, 3), ARM_SOUTH, &n, &rw);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 0, 0 }));
    assert_true(rw == e.reward_move + e.reward_collision);
    assert_int_equal(n.t, 4);
    step_ok(&e, at(0, 0, 0xF, 3), ARM_WEST, &n, &rw);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 0, 0 }));
    step_ok(&e, at(6, 3, 0xF, 3), ARM_EAST, &n, &rw);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 6, 3 }));
    assert_true(rw == e.reward_move + e.reward_collision);
}

static void test_move_into_obstacle_stays_and_costs_r_c(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(1, 1, 0xF, 0), ARM_EAST, &n, &rw); /* (2,1) is an obstacle */
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 1, 1 }));
    assert_true(rw == -0.1 + -1.0);
}

static void test_collect_on_a_target_removes_it_and_pays_once(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n, n2;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(4, 6, 0xF, 0), ARM_COLLECT, &n, &rw); /* target 0, type B */
    assert_int_equal(n.remaining, 0xE);
    assert_true(rw == e.reward_move + e.reward_b);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 4, 6 }));
    step_ok(&e, n, ARM_COLLECT, &n2, &rw); /* nothing left there */
    assert_int_equal(n2.remaining, 0xE);
    assert_true(rw == e.reward_move);
    step_ok(&e, at(3, 2, 0xF, 0), ARM_COLLECT, &n, &rw); /* target 2, type A */
    assert_int_equal(n.remaining, 0xB);
    assert_true(rw == e.reward_move + e.reward_a);
}

static void test_collect_on_an_empty_cell_gives_nothing(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(5, 5, 0xF, 0), ARM_COLLECT, &n, &rw);
    assert_int_equal(n.remaining, 0xF);
    assert_true(rw == e.reward_move);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 5, 5 }));
}

static void test_collect_takes_the_lowest_index_of_two_on_a_cell(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    e.n_targets = 2;
    e.targets[0] = (arm_target_t){ ARM_TARGET_A, { 5, 5 } };
    e.targets[1] = (arm_target_t){ ARM_TARGET_B, { 5, 5 } };
    step_ok(&e, at(5, 5, 0x3, 0), ARM_COLLECT, &n, &rw);
    assert_int_equal(n.remaining, 0x2);
    assert_true(rw == e.reward_move + e.reward_a);
    assert_int_equal(arm_mdp_target_here(&e, (arm_cell_t){ 5, 5 }, 0x2), 1);
    assert_int_equal(arm_mdp_target_here(&e, (arm_cell_t){ 5, 5 }, 0x0), -1);
}

static void test_reaching_f_is_done_without_r_f(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(5, 6, 0xF, 4), ARM_EAST, &n, &rw);
    assert_true(n.done);
    assert_true(arm_cell_eq(n.pos, e.terminal));
    assert_true(rw == e.reward_move);
    /* Even on the last allowed step, F wins over the time limit. */
    step_ok(&e, at(6, 5, 0xF, e.max_steps - 1), ARM_NORTH, &n, &rw);
    assert_true(n.done);
    assert_true(rw == e.reward_move);
}

static void test_time_limit_is_done_with_r_f(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t n;
    double rw;

    (void)state;
    load_env1(&e);
    step_ok(&e, at(1, 1, 0xF, e.max_steps - 2), ARM_NORTH, &n, &rw);
    assert_false(n.done);
    step_ok(&e, n, ARM_NORTH, &n, &rw);
    assert_true(n.done);
    assert_int_equal(n.t, e.max_steps);
    assert_true(rw == e.reward_move + e.reward_fail);
    /* Blocked on the last step: R_M + R_C + R_F, added in that order. */
    step_ok(&e, at(0, 0, 0xF, e.max_steps - 1), ARM_SOUTH, &n, &rw);
    assert_true(rw == (-0.1 + -1.0) + -20.0);
}

static void test_stepping_a_done_state_is_an_error_and_writes_nothing(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t st = at(6, 6, 0xF, 5), n = at(3, 3, 7, 9);
    double rw = 42.0;

    (void)state;
    load_env1(&e);
    st.done = true;
    assert_int_equal(arm_mdp_step(&e, &st, ARM_NORTH, &n, &rw), ARM_ERR_STATE);
    assert_true(rw == 42.0);
    assert_true(arm_cell_eq(n.pos, (arm_cell_t){ 3, 3 }) && n.t == 9);
}

static void test_action_outside_0_to_4_is_invalid(void **state) {
    arm_mdp_env_t e;
    arm_mdp_state_t st = at(1, 1, 0xF, 0), n;
    double rw = 1.0;

    (void)state;
    load_env1(&e);
    assert_int_equal(arm_mdp_step(&e, &st, 5, &n, &rw), ARM_ERR_INVALID);
    assert_int_equal(arm_mdp_step(&e, &st, -1, &n, &rw), ARM_ERR_INVALID);
    assert_true(rw == 1.0);
}

static void test_next_cell_is_the_deterministic_successor(void **state) {
    arm_mdp_env_t e;

    (void)state;
    load_env1(&e);
    assert_true(
        arm_cell_eq(arm_mdp_next_cell(&e, (arm_cell_t){ 1, 1 }, ARM_NORTH), (arm_cell_t){ 1, 2 }));
    assert_true(
        arm_cell_eq(arm_mdp_next_cell(&e, (arm_cell_t){ 1, 1 }, ARM_EAST), (arm_cell_t){ 1, 1 }));
    assert_true(
        arm_cell_eq(arm_mdp_next_cell(&e, (arm_cell_t){ 0, 6 }, ARM_NORTH), (arm_cell_t){ 0, 6 }));
    assert_true(arm_cell_eq(arm_mdp_next_cell(&e, (arm_cell_t){ 3, 2 }, ARM_COLLECT),
                            (arm_cell_t){ 3, 2 }));
}

static void test_features_are_channel_row_column(void **state) {
    arm_mdp_env_t e;
    float f[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];
    arm_mdp_state_t st = at(1, 4, 0xF & ~0x8u, 2); /* on target 1 (B), target 3 gone */
    int ch, r, c, ones[ARM_N_CHANNELS] = { 0 };

    (void)state;
    load_env1(&e);
    memset(f, 0x7f, sizeof f);
    arm_mdp_features(&e, &st, f);
    for (ch = 0; ch < ARM_N_CHANNELS; ch++)
        for (r = 0; r < ARM_GRID; r++)
            for (c = 0; c < ARM_GRID; c++) {
                assert_true(f[ch][r][c] == 0.0f || f[ch][r][c] == 1.0f);
                ones[ch] += f[ch][r][c] == 1.0f;
            }
    assert_true(f[0][4][1] == 1.0f);
    assert_int_equal(ones[0], 1);
    assert_true(f[1][2][3] == 1.0f); /* A (3,2) remains; A (6,1) collected */
    assert_true(f[1][1][6] == 0.0f);
    assert_int_equal(ones[1], 1);
    assert_true(f[2][6][4] == 1.0f && f[2][4][1] == 1.0f); /* B under the human stays */
    assert_int_equal(ones[2], 2);
    assert_true(f[3][1][2] == 1.0f && f[3][2][2] == 1.0f && f[3][4][4] == 1.0f &&
                f[3][5][4] == 1.0f);
    assert_int_equal(ones[3], 4);
    assert_true(f[4][6][6] == 1.0f);
    assert_int_equal(ones[4], 1);
}

static void test_random_env_follows_the_procedure(void **state) {
    /* Expected from an independent Python implementation of FORMATS.md, g = rng(seed). */
    static const struct {
        int n_t;
        struct {
            arm_target_type_t type;
            int c, r;
        } t[4];
        int sc, sr;
    } want[8] = {
        { 4,
          { { ARM_TARGET_A, 1, 0 },
            { ARM_TARGET_A, 4, 6 },
            { ARM_TARGET_B, 6, 0 },
            { ARM_TARGET_B, 4, 2 } },
          4,
          1 },
        { 2, { { ARM_TARGET_B, 4, 6 }, { ARM_TARGET_B, 1, 3 } }, 1, 0 },
        { 2, { { ARM_TARGET_B, 0, 4 }, { ARM_TARGET_B, 1, 5 } }, 3, 2 },
        { 0, { { 0, 0, 0 } }, 0, 4 },
        { 2, { { ARM_TARGET_B, 6, 5 }, { ARM_TARGET_B, 3, 3 } }, 6, 2 },
        { 1, { { ARM_TARGET_B, 4, 1 } }, 5, 0 },
        { 3, { { ARM_TARGET_A, 2, 0 }, { ARM_TARGET_A, 5, 0 }, { ARM_TARGET_B, 6, 3 } }, 5, 5 },
        { 1, { { ARM_TARGET_A, 1, 6 } }, 0, 4 },
    };
    arm_mdp_env_t e;
    arm_cell_t start;
    arm_rng_t g;
    int seed, i;

    (void)state;
    for (seed = 0; seed < 8; seed++) {
        load_env1(&e);
        arm_rng_init(&g, (uint64_t)seed);
        arm_mdp_random_env(&e, &start, &g);
        assert_int_equal(e.n_targets, want[seed].n_t);
        for (i = 0; i < e.n_targets; i++) {
            assert_int_equal(e.targets[i].type, want[seed].t[i].type);
            assert_true(arm_cell_eq(e.targets[i].cell,
                                    (arm_cell_t){ want[seed].t[i].c, want[seed].t[i].r }));
        }
        assert_true(arm_cell_eq(start, (arm_cell_t){ want[seed].sc, want[seed].sr }));
    }
}

static void test_random_env_is_deterministic_and_keeps_the_layout(void **state) {
    arm_mdp_env_t a, b, base;
    arm_cell_t sa, sb;
    arm_rng_t ga, gb;
    int seed, i, j, seen_nt[5] = { 0 };

    (void)state;
    load_env1(&base);
    for (seed = 0; seed < 2000; seed++) {
        a = base;
        b = base;
        arm_rng_init_stream(&ga, (uint64_t)seed, ARM_STREAM_ENV);
        arm_rng_init_stream(&gb, (uint64_t)seed, ARM_STREAM_ENV);
        arm_mdp_random_env(&a, &sa, &ga);
        arm_mdp_random_env(&b, &sb, &gb);
        assert_int_equal(a.n_targets, b.n_targets);
        for (i = 0; i < a.n_targets; i++) {
            assert_int_equal(a.targets[i].type, b.targets[i].type);
            assert_true(arm_cell_eq(a.targets[i].cell, b.targets[i].cell));
        }
        assert_true(arm_cell_eq(sa, sb));
        assert_memory_equal(a.obstacle, base.obstacle, sizeof a.obstacle);
        assert_true(a.max_steps == base.max_steps && a.reward_fail == base.reward_fail);
        assert_in_range(a.n_targets, 0, 4);
        seen_nt[a.n_targets]++;
        assert_false(a.obstacle[sa.r][sa.c] || arm_cell_eq(sa, a.terminal));
        for (i = 0; i < a.n_targets; i++) {
            arm_cell_t c = a.targets[i].cell;

            assert_false(a.obstacle[c.r][c.c] || arm_cell_eq(c, a.terminal));
            assert_false(arm_cell_eq(c, sa));
            if (i > 0 && a.targets[i].type == ARM_TARGET_A)
                assert_int_equal(a.targets[i - 1].type, ARM_TARGET_A); /* A before B */
            for (j = 0; j < i; j++) assert_false(arm_cell_eq(c, a.targets[j].cell));
        }
    }
    for (i = 0; i < 5; i++) assert_in_range(seen_nt[i], 300, 500);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_env_from_scenario_copies_layout_targets_and_rewards),
        cmocka_unit_test(test_reset_starts_with_every_target_remaining),
        cmocka_unit_test(test_each_move_goes_one_cell_and_costs_r_m),
        cmocka_unit_test(test_move_into_wall_stays_and_costs_r_c),
        cmocka_unit_test(test_move_into_obstacle_stays_and_costs_r_c),
        cmocka_unit_test(test_collect_on_a_target_removes_it_and_pays_once),
        cmocka_unit_test(test_collect_on_an_empty_cell_gives_nothing),
        cmocka_unit_test(test_collect_takes_the_lowest_index_of_two_on_a_cell),
        cmocka_unit_test(test_reaching_f_is_done_without_r_f),
        cmocka_unit_test(test_time_limit_is_done_with_r_f),
        cmocka_unit_test(test_stepping_a_done_state_is_an_error_and_writes_nothing),
        cmocka_unit_test(test_action_outside_0_to_4_is_invalid),
        cmocka_unit_test(test_next_cell_is_the_deterministic_successor),
        cmocka_unit_test(test_features_are_channel_row_column),
        cmocka_unit_test(test_random_env_follows_the_procedure),
        cmocka_unit_test(test_random_env_is_deterministic_and_keeps_the_layout),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
