/* Human prediction, Algorithm 1 (see prediction.h). */
#include "planner/prediction.h"

#include <string.h>

/* Visited (cell, remaining) states: one bit each. */
#define PRED_VISIT_WORDS ((ARM_N_CELLS << ARM_MAX_TARGETS) / 64 + 1)

static bool pred_test_and_set(uint64_t *visited, arm_cell_t c, uint32_t rem) {
    size_t bit = (size_t)rem * ARM_N_CELLS + (size_t)arm_cell_index(c);
    uint64_t m = (uint64_t)1 << (bit % 64);
    bool was = (visited[bit / 64] & m) != 0;
    visited[bit / 64] |= m;
    return was;
}

int arm_predict_human(const arm_mdp_env_t *env, const arm_policy_table_t *pi, arm_cell_t start,
                      uint32_t remaining, int n_max, arm_pred_loop_t loop_mode,
                      arm_prediction_t *out) {
    if (env == NULL || pi == NULL || out == NULL) return ARM_ERR_INVALID;
    if (!arm_cell_in_grid(start) || env->obstacle[start.r][start.c]) return ARM_ERR_INVALID;
    if (pi->n_targets != env->n_targets || n_max < 0 || n_max > ARM_MAX_HORIZON)
        return ARM_ERR_INVALID;

    uint64_t visited[PRED_VISIT_WORDS];
    memset(visited, 0, sizeof visited);
    memset(out, 0, sizeof *out);
    out->loop_start = -1;

    uint32_t all = env->n_targets > 0 ? (uint32_t)((1u << env->n_targets) - 1u) : 0u;
    arm_cell_t cell = start;
    uint32_t rem = remaining & all;
    int n = 0;
    out->cell[0] = cell;
    out->remaining[0] = rem;
    pred_test_and_set(visited, cell, rem);
    while (!arm_cell_eq(cell, env->terminal) && n < n_max) {
        int a = arm_policy_table_argmax(pi, cell, rem);
        if (a < 0) return ARM_ERR_INVALID;
        arm_cell_t next = arm_mdp_next_cell(env, cell, a);
        uint32_t next_rem = rem;
        int e = -1;
        if (a == ARM_COLLECT) {
            e = arm_mdp_target_here(env, cell, rem);
            if (e >= 0) next_rem &= ~(1u << e);
        }
        if (loop_mode == ARM_PRED_LOOP_SKIP_STAYS && arm_cell_eq(next, cell) && next_rem == rem) {
            const float *pr = arm_policy_table_lookup(pi, cell, rem);
            int best = -1;
            for (int b = 0; pr != NULL && b < ARM_N_ACTIONS; b++) {
                arm_cell_t nb = arm_mdp_next_cell(env, cell, b);
                bool changes = !arm_cell_eq(nb, cell) ||
                               (b == ARM_COLLECT && arm_mdp_target_here(env, cell, rem) >= 0);
                if (changes && (best < 0 || pr[b] > pr[best])) best = b;
            }
            if (best >= 0) {
                a = best;
                next = arm_mdp_next_cell(env, cell, a);
                next_rem = rem;
                e = -1;
                if (a == ARM_COLLECT) {
                    e = arm_mdp_target_here(env, cell, rem);
                    if (e >= 0) next_rem &= ~(1u << e);
                }
            }
        }
        if (pred_test_and_set(visited, next, next_rem)) {
            if (!out->loop) {
                out->loop = true;
                for (int m = 0; m <= n; m++)
                    if (arm_cell_eq(out->cell[m], next) && out->remaining[m] == next_rem) {
                        out->loop_start = m;
                        break;
                    }
            }
            if (loop_mode == ARM_PRED_LOOP_STOP) break;
        }
        out->action[n] = a;
        if (e >= 0) {
            out->take_step[e] = n + 1;
            out->taken |= 1u << e;
        }
        n++;
        cell = next;
        rem = next_rem;
        out->cell[n] = cell;
        out->remaining[n] = rem;
    }
    out->n = n;
    out->reached_terminal = arm_cell_eq(cell, env->terminal);
    out->truncated = !out->reached_terminal;
    for (int l = 0; l <= n; l++) {
        out->xy[l][0] = arm_cell_x_m(out->cell[l]);
        out->xy[l][1] = arm_cell_y_m(out->cell[l]);
    }
    return ARM_OK;
}
