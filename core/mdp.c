/*
 * The human MDP (docs/FORMATS.md "The human MDP"), bit-identical to armchair_offline/mdp.py.
 */
#include "core/mdp.h"

#include <string.h>

#define MDP_RANDOM_MAX_TARGETS 4 /* n_t ~ U{0..4} (Appendix A) */

static const int mdp_dc[ARM_N_ACTIONS] = { 0, 0, -1, 1, 0 };
static const int mdp_dr[ARM_N_ACTIONS] = { 1, -1, 0, 0, 0 };

static bool mdp_blocked(const arm_mdp_env_t *e, arm_cell_t a) {
    return !arm_cell_in_grid(a) || e->obstacle[a.r][a.c] != 0;
}

void arm_mdp_env_from_scenario(arm_mdp_env_t *e, const arm_scenario_t *s) {
    memset(e, 0, sizeof *e);
    memcpy(e->obstacle, s->obstacle, sizeof e->obstacle);
    e->terminal = s->terminal;
    e->n_targets = s->n_targets < 0                 ? 0
                   : s->n_targets > ARM_MAX_TARGETS ? ARM_MAX_TARGETS
                                                    : s->n_targets;
    memcpy(e->targets, s->targets, sizeof e->targets);
    e->max_steps = s->params.max_steps;
    e->reward_a = s->params.reward_a;
    e->reward_b = s->params.reward_b;
    e->reward_collision = s->params.reward_collision;
    e->reward_move = s->params.reward_move;
    e->reward_fail = s->params.reward_fail;
}

void arm_mdp_reset(const arm_mdp_env_t *e, arm_cell_t start, arm_mdp_state_t *st) {
    st->pos = start;
    st->remaining = e->n_targets > 0 ? (uint32_t)((1u << e->n_targets) - 1u) : 0u;
    st->t = 0;
    st->done = false;
}

arm_cell_t arm_mdp_next_cell(const arm_mdp_env_t *e, arm_cell_t pos, int action) {
    arm_cell_t cand;

    if (action < 0 || action >= ARM_COLLECT) return pos;
    cand.c = pos.c + mdp_dc[action];
    cand.r = pos.r + mdp_dr[action];
    return mdp_blocked(e, cand) ? pos : cand;
}

int arm_mdp_target_here(const arm_mdp_env_t *e, arm_cell_t pos, uint32_t remaining) {
    int i;

    for (i = 0; i < e->n_targets && i < ARM_MAX_TARGETS; i++)
        if ((remaining >> i & 1u) && arm_cell_eq(e->targets[i].cell, pos)) return i;
    return -1;
}

int arm_mdp_step(const arm_mdp_env_t *e, const arm_mdp_state_t *st, int action,
                 arm_mdp_state_t *next, double *reward) {
    arm_mdp_state_t n;
    double rw;

    if (action < 0 || action >= ARM_N_ACTIONS || !arm_cell_in_grid(st->pos)) return ARM_ERR_INVALID;
    if (st->done) return ARM_ERR_STATE;
    n = *st;
    rw = e->reward_move;
    if (action != ARM_COLLECT) {
        arm_cell_t cand = { st->pos.c + mdp_dc[action], st->pos.r + mdp_dr[action] };

        if (mdp_blocked(e, cand))
            rw += e->reward_collision;
        else
            n.pos = cand;
    } else {
        int k = arm_mdp_target_here(e, n.pos, n.remaining);

        if (k >= 0) {
            n.remaining &= ~(1u << k);
            rw += e->targets[k].type == ARM_TARGET_A ? e->reward_a : e->reward_b;
        }
    }
    n.t = st->t + 1;
    if (arm_cell_eq(n.pos, e->terminal)) {
        n.done = true;
    } else if (n.t >= e->max_steps) {
        n.done = true;
        rw += e->reward_fail;
    }
    *next = n;
    *reward = rw;
    return ARM_OK;
}

void arm_mdp_features(const arm_mdp_env_t *e, const arm_mdp_state_t *st,
                      float out[ARM_N_CHANNELS][ARM_GRID][ARM_GRID]) {
    int i;

    memset(out, 0, sizeof(float) * ARM_N_CHANNELS * ARM_GRID * ARM_GRID);
    if (arm_cell_in_grid(st->pos)) out[0][st->pos.r][st->pos.c] = 1.0f;
    for (i = 0; i < e->n_targets && i < ARM_MAX_TARGETS; i++) {
        arm_cell_t a = e->targets[i].cell;

        if ((st->remaining >> i & 1u) && arm_cell_in_grid(a))
            out[e->targets[i].type == ARM_TARGET_A ? 1 : 2][a.r][a.c] = 1.0f;
    }
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index(i);

        out[3][a.r][a.c] = e->obstacle[a.r][a.c] ? 1.0f : 0.0f;
    }
    if (arm_cell_in_grid(e->terminal)) out[4][e->terminal.r][e->terminal.c] = 1.0f;
}

void arm_mdp_random_env(arm_mdp_env_t *e, arm_cell_t *start, arm_rng_t *g) {
    arm_cell_t cand[ARM_N_CELLS];
    uint32_t n_cand = 0, n_t, n_b, n_a, i, j;

    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index((int)i);

        if (!e->obstacle[a.r][a.c] && !arm_cell_eq(a, e->terminal)) cand[n_cand++] = a;
    }
    if (n_cand < MDP_RANDOM_MAX_TARGETS + 1) {
        /* Degenerate layout (not a valid scenario's): no targets, first free cell. */
        e->n_targets = 0;
        *start = n_cand > 0 ? cand[0] : e->terminal;
        return;
    }
    n_t = arm_rng_uniform_int(g, MDP_RANDOM_MAX_TARGETS + 1);
    n_b = arm_rng_uniform_int(g, n_t + 1);
    n_a = n_t - n_b;
    for (i = 0; i < n_t; i++) {
        arm_cell_t tmp;

        j = i + arm_rng_uniform_int(g, n_cand - i);
        tmp = cand[i];
        cand[i] = cand[j];
        cand[j] = tmp;
        e->targets[i].cell = cand[i];
        e->targets[i].type = i < n_a ? ARM_TARGET_A : ARM_TARGET_B;
    }
    e->n_targets = (int)n_t;
    j = n_t + arm_rng_uniform_int(g, n_cand - n_t);
    *start = cand[j];
}
