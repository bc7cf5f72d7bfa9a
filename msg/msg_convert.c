/* Core values <-> LCM messages (see msg_convert.h). */
#include "msg/msg_convert.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "msg/msg_check.h"

/* The wire's capacities are the core's. */
_Static_assert(sizeof(((armchair_plan_t *)0)->robot_x) ==
                   sizeof(double) * ARM_MAX_ROBOTS * (ARM_MAX_HORIZON + 1) * 4,
               "plan x");
_Static_assert(sizeof(((armchair_plan_t *)0)->robot_u) ==
                   sizeof(double) * ARM_MAX_ROBOTS * ARM_MAX_HORIZON * 2,
               "plan u");
_Static_assert(sizeof(((armchair_plan_t *)0)->target_agent) == ARM_MAX_TARGETS, "targets");
_Static_assert(ARMCHAIR_PLAN_T_STATUS_OPTIMAL == ARM_PLAN_OPTIMAL &&
                   ARMCHAIR_PLAN_T_STATUS_DONE == ARM_PLAN_DONE,
               "plan status values");
_Static_assert(ARMCHAIR_PLAN_T_GUARANTEE_NONE == ARM_GUARANTEE_NONE &&
                   ARMCHAIR_PLAN_T_GUARANTEE_SAMPLES == ARM_GUARANTEE_SAMPLES &&
                   ARMCHAIR_PLAN_T_GUARANTEE_FIRST_STEP == ARM_GUARANTEE_FIRST_STEP &&
                   ARMCHAIR_PLAN_T_GUARANTEE_PATHS == ARM_GUARANTEE_PATHS &&
                   ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS == ARM_GUARANTEE_CONTINUOUS,
               "plan guarantee values");

static int cell_of(double v) {
    double f = floor(v);
    if (f < 0.0) return 0;
    if (f > ARM_GRID - 1) return ARM_GRID - 1;
    return (int)f;
}

int arm_plan_from_lcm(const armchair_plan_t *msg, int n_robots, arm_plan_t *out, char *why,
                      size_t n) {
    if (!out) {
        if (why && n > 0) snprintf(why, n, "NULL");
        return ARM_ERR_INVALID;
    }
    int rc = arm_check_plan_msg(msg, n_robots, why, n);
    if (rc != ARM_OK) return rc;
    const int nr = msg->n_robots, hz = msg->horizon;
    memset(out, 0, sizeof(*out));
    out->utime = msg->utime;
    out->mission_id = msg->mission_id;
    out->step = msg->step;
    out->n_robots = nr;
    out->horizon = hz;
    for (int i = 0; i < nr; i++) {
        memcpy(out->x[i], msg->robot_x[i], sizeof(double) * 4 * (size_t)(hz + 1));
        memcpy(out->u[i], msg->robot_u[i], sizeof(double) * 2 * (size_t)hz);
    }
    out->n_pred = msg->n_pred;
    for (int l = 0; l < msg->n_pred; l++) {
        out->human_pred[l][0] = msg->human_pred_xy[l][0];
        out->human_pred[l][1] = msg->human_pred_xy[l][1];
        out->human_pred_cell[l].c = cell_of(msg->human_pred_xy[l][0]);
        out->human_pred_cell[l].r = cell_of(msg->human_pred_xy[l][1]);
    }
    out->pred_truncated = msg->pred_truncated != 0;
    out->n_targets = msg->n_targets;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        out->target_agent[e] = e < msg->n_targets ? msg->target_agent[e] : ARM_AGENT_NONE;
        out->target_step[e] = e < msg->n_targets ? msg->target_step[e] : -1;
    }
    out->status = (arm_plan_status_t)msg->status;
    out->objective = msg->objective;
    out->best_bound = msg->best_bound;
    out->gap = msg->gap;
    out->nodes = msg->nodes;
    out->predict_ms = msg->predict_ms;
    out->build_ms = msg->build_ms;
    out->solve_ms = msg->solve_ms;
    out->guarantee = (arm_plan_guarantee_t)msg->guarantee;
    out->sampled_only = out->guarantee == ARM_GUARANTEE_SAMPLES &&
                        (out->status == ARM_PLAN_OPTIMAL || out->status == ARM_PLAN_FEASIBLE);
    return ARM_OK;
}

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
