/* Planner values <-> LCM messages (see plan_lcm.h). */
#include "planner/plan_lcm.h"

#include <string.h>

void arm_team_state_from_lcm(const armchair_team_state_t *m, arm_team_state_t *t) {
    memset(t, 0, sizeof *t);
    t->utime = m->utime;
    t->mission_id = m->mission_id;
    t->step = m->step;
    t->human_cell.c = m->human_c;
    t->human_cell.r = m->human_r;
    int nt = m->n_targets < 0 ? 0 : m->n_targets > ARM_MAX_TARGETS ? ARM_MAX_TARGETS : m->n_targets;
    for (int e = 0; e < nt; e++)
        if (m->target_remaining[e]) t->remaining |= 1u << e;
    t->n_robots = m->n_robots;
    int nr = m->n_robots < 0 ? 0 : m->n_robots > ARM_MAX_ROBOTS ? ARM_MAX_ROBOTS : m->n_robots;
    for (int i = 0; i < nr; i++) {
        memcpy(t->robot_x[i], m->robot_x[i], sizeof t->robot_x[i]);
        t->robot_alive[i] = m->robot_alive[i] != 0;
    }
}

void arm_plan_to_lcm(const arm_plan_t *p, armchair_plan_t *m) {
    memset(m, 0, sizeof *m);
    m->utime = p->utime;
    m->mission_id = p->mission_id;
    m->step = p->step;
    m->n_robots = p->n_robots;
    m->horizon = p->horizon;
    memcpy(m->robot_x, p->x, sizeof m->robot_x);
    memcpy(m->robot_u, p->u, sizeof m->robot_u);
    m->n_pred = p->n_pred;
    memcpy(m->human_pred_xy, p->human_pred, sizeof m->human_pred_xy);
    m->pred_truncated = p->pred_truncated;
    m->n_targets = p->n_targets;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        m->target_agent[e] = (int8_t)(e < p->n_targets ? p->target_agent[e] : -1);
        m->target_step[e] = (int8_t)(e < p->n_targets ? p->target_step[e] : -1);
    }
    m->status = p->status;
    m->objective = p->objective;
    m->best_bound = p->best_bound;
    m->gap = p->gap;
    m->nodes = p->nodes;
    m->predict_ms = p->predict_ms;
    m->build_ms = p->build_ms;
    m->solve_ms = p->solve_ms;
    m->guarantee = (int8_t)p->guarantee;
}
