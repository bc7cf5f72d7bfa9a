/*
 * The human MDP of DESIGN.md / docs/FORMATS.md "The human MDP", bit-identical to
 * armchair_offline/mdp.py (proven by data/golden/mdp_golden.txt).
 *
 * The environment (arm_mdp_env_t) is the layout and the rewards; the state (arm_mdp_state_t)
 * is the human's cell, the remaining-target mask and the step counter. Both are plain values
 * owned by the caller; no function allocates.
 */
#ifndef ARM_MDP_H
#define ARM_MDP_H

#include "core/arm_common.h"
#include "core/rng.h"
#include "core/scenario.h"

typedef struct arm_mdp_env {
    uint8_t obstacle[ARM_GRID][ARM_GRID]; /* [r][c] */
    arm_cell_t terminal;
    int n_targets;
    arm_target_t targets[ARM_MAX_TARGETS];
    int max_steps;
    double reward_a, reward_b, reward_collision, reward_move, reward_fail;
} arm_mdp_env_t;

typedef struct arm_mdp_state {
    arm_cell_t pos;     /* human cell */
    uint32_t remaining; /* bit e set = target e still in the world */
    int t;              /* steps taken since reset */
    bool done;
} arm_mdp_state_t;

/* Environment of a scenario: its layout, targets, max_steps and rewards. */
void arm_mdp_env_from_scenario(arm_mdp_env_t *e, const arm_scenario_t *s);

/* State at reset: pos = start, every target remaining, t = 0, not done. */
void arm_mdp_reset(const arm_mdp_env_t *e, arm_cell_t start, arm_mdp_state_t *st);

/* One step (FORMATS.md). Writes *next and *reward. Returns ARM_OK, or ARM_ERR_INVALID for
 * an action outside 0..4 or a pos outside the grid, ARM_ERR_STATE for a done state (checked
 * in that order; next and reward untouched on error). */
int arm_mdp_step(const arm_mdp_env_t *e, const arm_mdp_state_t *st, int action,
                 arm_mdp_state_t *next, double *reward);

/* Deterministic successor cell of a move (blocked moves stay); collect stays. */
arm_cell_t arm_mdp_next_cell(const arm_mdp_env_t *e, arm_cell_t pos, int action);

/* The five feature maps, index [ch][r][c], values 0/1. */
void arm_mdp_features(const arm_mdp_env_t *e, const arm_mdp_state_t *st,
                      float out[ARM_N_CHANNELS][ARM_GRID][ARM_GRID]);

/* Target index on pos among the remaining ones (lowest index), or -1. */
int arm_mdp_target_here(const arm_mdp_env_t *e, arm_cell_t pos, uint32_t remaining);

/* Randomized training environment of Appendix A (FORMATS.md): keeps e's obstacles,
 * terminal, rewards and max_steps; redraws the targets and writes the start. A degenerate
 * layout with fewer than 5 cells that are neither obstacle nor F (no valid scenario has one)
 * gets no targets and the first such cell (or F) as start, without a draw. */
void arm_mdp_random_env(arm_mdp_env_t *e, arm_cell_t *start, arm_rng_t *g);

#endif /* ARM_MDP_H */
