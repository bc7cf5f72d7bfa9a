/* Shared fixtures of the planner tests: scenarios, tables, team states. */
#ifndef PLANNER_FIXTURE_H
#define PLANNER_FIXTURE_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/mdp.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "core/team.h"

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

#endif /* PLANNER_FIXTURE_H */
