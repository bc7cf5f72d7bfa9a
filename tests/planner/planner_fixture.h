/* Shared fixtures of the planner tests: scenarios, tables, team states, and a planner on a
 * scenario's start (fx_planner_t, with cmocka set-up and tear-down). Include after
 * <cmocka.h>. */
#ifndef PLANNER_FIXTURE_H
#define PLANNER_FIXTURE_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/mdp.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "core/team.h"
#include "planner/planner.h"

static inline void fx_load_scenario(arm_scenario_t *s, const char *name) {
    char path[256], err[ARM_ERRMSG_LEN];
    snprintf(path, sizeof path, "scenarios/%s.scn", name);
    if (arm_scenario_load(s, path, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "fixture: %s\n", err);
        memset(s, 0, sizeof *s);
    }
}

/* The value-iteration fixture table of a scenario (tests/data/tables). */
static inline int fx_load_table(arm_policy_table_t *t, const arm_scenario_t *s) {
    char path[256], err[ARM_ERRMSG_LEN];
    snprintf(path, sizeof path, "tests/data/tables/%s.heur.airl.tbl", s->name);
    memset(t, 0, sizeof *t);
    int rc = arm_policy_table_load(t, path, s, ARM_POLICY_AIRL, err, sizeof err);
    if (rc != ARM_OK) fprintf(stderr, "fixture: %s\n", err);
    return rc;
}

/* A hand-made table over the scenario: 0.6 on pick(cell, rem), 0.1 elsewhere. probs must
 * hold 2^n_t * 49 * 5 floats. */
typedef int (*fx_pick_fn)(const arm_mdp_env_t *e, arm_cell_t c, uint32_t rem);
static inline arm_policy_table_t fx_make_table(const arm_scenario_t *s, fx_pick_fn pick,
                                               float *probs) {
    arm_mdp_env_t e;
    arm_mdp_env_from_scenario(&e, s);
    for (uint32_t m = 0; m < (1u << s->n_targets); m++)
        for (int i = 0; i < ARM_N_CELLS; i++) {
            int a = pick(&e, arm_cell_from_index(i), m);
            for (int k = 0; k < ARM_N_ACTIONS; k++)
                probs[((size_t)m * ARM_N_CELLS + i) * ARM_N_ACTIONS + k] = k == a ? 0.6f : 0.1f;
        }
    arm_policy_table_t t;
    memset(&t, 0, sizeof t);
    t.version = 1;
    t.kind = ARM_POLICY_AIRL;
    t.n_targets = s->n_targets;
    t.probs = probs;
    return t;
}

/* Team state at the scenario's start: robots at rest on their start cells. */
static inline arm_team_state_t fx_start_state(const arm_scenario_t *s, int n_robots) {
    static const int extra[][2] = { { 0, 3 }, { 3, 6 }, { 6, 0 } };
    arm_team_state_t t;
    memset(&t, 0, sizeof t);
    t.mission_id = 7;
    t.n_robots = n_robots;
    t.human_cell = s->human_start;
    t.remaining = (1u << s->n_targets) - 1u;
    for (int i = 0; i < n_robots; i++) {
        if (i < s->n_robots) {
            t.robot_x[i][0] = arm_cell_x_m(s->robot_start[i]);
            t.robot_x[i][2] = arm_cell_y_m(s->robot_start[i]);
        } else {
            t.robot_x[i][0] = extra[i - s->n_robots][0] + 0.5;
            t.robot_x[i][2] = extra[i - s->n_robots][1] + 0.5;
        }
        t.robot_alive[i] = true;
    }
    return t;
}

/* ---- a planner on a scenario's start ------------------------------------------------ */

/* The planner tests' settings: the defaults, deterministic (results independent of the
 * sanitizer's slowness). */
static inline void fx_test_settings(arm_planner_settings_t *s) {
    arm_planner_default_settings(s);
    s->deterministic = true;
}

/* A test's planner. fx_planner_open loads the scenario and sets the settings; the test
 * changes what it needs (set, or t for a table of its own), then fx_planner_start creates
 * the planner and the start state; fx_planner_close frees what the fixture made. */
typedef struct fx_planner {
    arm_scenario_t s;
    arm_policy_table_t t;       /* the fixture table (fx_load_table) unless set before start */
    bool own_table;             /* t loaded by fx_planner_start: freed by fx_planner_close */
    arm_planner_settings_t set; /* fx_test_settings until the test changes them */
    arm_planner_t *p;           /* NULL before fx_planner_start */
    arm_team_state_t team;      /* the start state of fx_planner_start's n robots */
} fx_planner_t;

static inline void fx_planner_open(fx_planner_t *f, const char *scenario) {
    memset(f, 0, sizeof *f);
    fx_load_scenario(&f->s, scenario);
    fx_test_settings(&f->set);
}

/* Planner over n robots with f->set and f->t, and f->team at the start. */
static inline void fx_planner_start(fx_planner_t *f, int n_robots) {
    if (f->t.probs == NULL) {
        assert_int_equal(fx_load_table(&f->t, &f->s), ARM_OK);
        f->own_table = true;
    }
    char err[ARM_ERRMSG_LEN];
    if (arm_planner_create(&f->p, &f->s, n_robots, &f->t, &f->set, err, sizeof err) != ARM_OK)
        fail_msg("fixture: %s", err);
    f->team = fx_start_state(&f->s, n_robots);
}

static inline void fx_planner_close(fx_planner_t *f) {
    arm_planner_destroy(f->p);
    f->p = NULL;
    if (f->own_table) arm_policy_table_destroy(&f->t);
    f->own_table = false;
}

/* cmocka set-up (env1 or env2, *state a fx_planner_t) and tear-down; FX_ENV1_TEST(test)
 * and FX_ENV2_TEST(test) list a test with them. */
static inline int fx_planner_setup(void **state, const char *scenario) {
    fx_planner_t *f = malloc(sizeof *f);
    assert_non_null(f);
    fx_planner_open(f, scenario);
    if (f->s.n_targets == 0) { /* not loaded (fx_load_scenario said why) */
        free(f);
        return -1;
    }
    *state = f;
    return 0;
}
static inline int fx_planner_setup_env1(void **state) {
    return fx_planner_setup(state, "env1_sparse");
}
static inline int fx_planner_setup_env2(void **state) {
    return fx_planner_setup(state, "env2_grouped");
}
static inline int fx_planner_teardown(void **state) {
    fx_planner_close(*state);
    free(*state);
    return 0;
}
#define FX_ENV1_TEST(test) \
    cmocka_unit_test_setup_teardown(test, fx_planner_setup_env1, fx_planner_teardown)
#define FX_ENV2_TEST(test) \
    cmocka_unit_test_setup_teardown(test, fx_planner_setup_env2, fx_planner_teardown)

#endif /* PLANNER_FIXTURE_H */
