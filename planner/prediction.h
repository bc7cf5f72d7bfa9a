/*
 * Human prediction, Algorithm 1 of the paper (Section III-B) as fixed by
 * docs/PLANNER_MODEL.md "Horizon and prediction".
 *
 * From the measured human state (cell, remaining-target set) repeat
 *   a(n)   = argmax_a pi_hat(a | s(n))          ties: the lowest action index
 *   s(n+1) = the MDP successor of (s(n), a(n)) (deterministic: blocked moves stay,
 *            collect on a remaining target removes it)
 * until the terminal cell F, or n_max steps, or a loop. Because both the argmax policy and
 * the transition depend only on (cell, remaining), a state that repeats repeats forever:
 * the loop is detected exactly (a visited-state set of 49 x 2^n_t bits) and reported.
 * What happens at a loop is the caller's choice (arm_pred_loop_t).
 *
 * getTraj: the human moves cell to cell at constant speed, one cell per step, so its
 * position at sampling instant l is the centre of h(l); beyond h(n) it stays at h(n).
 *
 * Predicted collections: when a(l) is a collect on a remaining target e, the human takes e
 * at plan step l + 1 (PLANNER_MODEL "The human's predicted collections").
 *
 * Caller-owned output, no allocation, reentrant.
 */
#ifndef ARM_PREDICTION_H
#define ARM_PREDICTION_H

#include "core/arm_common.h"
#include "core/mdp.h"
#include "core/policy_table.h"

typedef enum arm_pred_loop {
    ARM_PRED_LOOP_STOP = 0,   /* end the prediction at the last state before the repeat */
    ARM_PRED_LOOP_UNROLL = 1, /* keep following the cycle up to n_max (Algorithm 1 capped) */
    /* As STOP, and a self-loop (the argmax action leaves (cell, remaining) unchanged: a
     * collect on an empty cell, a move into a wall) takes instead the most likely action
     * that changes the state (ties to the lowest index). The learned pi_hat has such dead
     * ends (28 of 704 states in env1, the start among them) where the human, who reaches F
     * in 99.7 % of episodes, plainly does not stay for ever. */
    ARM_PRED_LOOP_SKIP_STAYS = 2
} arm_pred_loop_t;

typedef struct arm_prediction {
    int n;                                   /* predicted steps: cells h(0..n), n <= n_max */
    arm_cell_t cell[ARM_MAX_HORIZON + 1];    /* h(l) */
    double xy[ARM_MAX_HORIZON + 1][2];       /* centre of h(l), m */
    int action[ARM_MAX_HORIZON];             /* a(l), takes h(l) to h(l+1), l < n */
    uint32_t remaining[ARM_MAX_HORIZON + 1]; /* remaining set in state l */
    int take_step[ARM_MAX_TARGETS];          /* plan step the human takes e; 0 = never */
    uint32_t taken;                          /* targets the prediction collects (mask) */
    bool reached_terminal;                   /* h(n) == F */
    bool truncated;                          /* n_max or a loop hit before F */
    bool loop;                               /* a repeated state was found */
    int loop_start;                          /* first state of the cycle, -1 when none */
} arm_prediction_t;

/*
 * Run Algorithm 1 on pi_hat (table pi) in the environment env from (start, remaining),
 * at most n_max steps (0..ARM_MAX_HORIZON). Bits of remaining beyond the environment's
 * targets are ignored. When start is F the prediction has n = 0 and reached_terminal.
 * Returns ARM_OK, or ARM_ERR_INVALID for a NULL argument, a start outside the grid or on an
 * obstacle, a table whose target count differs from env's, or n_max out of range.
 */
int arm_predict_human(const arm_mdp_env_t *env, const arm_policy_table_t *pi, arm_cell_t start,
                      uint32_t remaining, int n_max, arm_pred_loop_t loop_mode,
                      arm_prediction_t *out);

/* Human position at plan step l (clamped to the prediction: h(min(l, n))). */
static inline const double *arm_prediction_xy(const arm_prediction_t *p, int l) {
    return p->xy[l < 0 ? 0 : (l > p->n ? p->n : l)];
}

#endif /* ARM_PREDICTION_H */
