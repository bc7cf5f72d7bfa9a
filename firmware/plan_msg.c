/*
 * ARMCHAIR robot firmware: decoded LCM message checks and conversion (see plan_msg.h).
 */
#include "firmware/plan_msg.h"

#include <math.h>
#include <string.h>

#include "armchair_robot_cmd_t.h"
#include "firmware/controller.h"

/* The firmware's modes are the wire's modes. */
_Static_assert(ARM_CTRL_MODE_TRACKING == ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING, "mode values");
_Static_assert(ARM_CTRL_MODE_HOLDING == ARMCHAIR_ROBOT_CMD_T_MODE_HOLDING, "mode values");
_Static_assert(ARM_CTRL_MODE_BRAKING == ARMCHAIR_ROBOT_CMD_T_MODE_BRAKING, "mode values");
_Static_assert(ARM_CTRL_MODE_STOPPED == ARMCHAIR_ROBOT_CMD_T_MODE_STOPPED, "mode values");
/* The wire's capacities are the core's. */
_Static_assert(sizeof(((armchair_plan_t *)0)->robot_x) ==
                   sizeof(double) * ARM_MAX_ROBOTS * (ARM_MAX_HORIZON + 1) * 4, "plan x");
_Static_assert(sizeof(((armchair_plan_t *)0)->robot_u) ==
                   sizeof(double) * ARM_MAX_ROBOTS * ARM_MAX_HORIZON * 2, "plan u");
_Static_assert(sizeof(((armchair_plan_t *)0)->target_agent) == ARM_MAX_TARGETS, "targets");
_Static_assert(ARMCHAIR_PLAN_T_GUARANTEE_NONE == ARM_GUARANTEE_NONE &&
                   ARMCHAIR_PLAN_T_GUARANTEE_SAMPLES == ARM_GUARANTEE_SAMPLES &&
                   ARMCHAIR_PLAN_T_GUARANTEE_FIRST_STEP == ARM_GUARANTEE_FIRST_STEP &&
                   ARMCHAIR_PLAN_T_GUARANTEE_PATHS == ARM_GUARANTEE_PATHS &&
                   ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS == ARM_GUARANTEE_CONTINUOUS,
               "plan guarantee values");
_Static_assert(ARMCHAIR_PLAN_T_STATUS_OPTIMAL == ARM_PLAN_OPTIMAL &&
                   ARMCHAIR_PLAN_T_STATUS_DONE == ARM_PLAN_DONE, "plan status values");

static int cell_of(double v)
{
    double f = floor(v);
    if (f < 0.0)
        return 0;
    if (f > ARM_GRID - 1)
        return ARM_GRID - 1;
    return (int)f;
}

int arm_ctrl_plan_from_lcm(const armchair_plan_t *msg, arm_plan_t *out)
{
    if (!msg || !out)
        return ARM_ERR_INVALID;
    if (msg->n_robots < 0 || msg->n_robots > ARM_MAX_ROBOTS)
        return ARM_ERR_CAPACITY;
    if (msg->horizon < 0 || msg->horizon > ARM_MAX_HORIZON)
        return ARM_ERR_CAPACITY;
    if (msg->n_pred < 0 || msg->n_pred > ARM_MAX_HORIZON + 1)
        return ARM_ERR_CAPACITY;
    if (msg->n_targets < 0 || msg->n_targets > ARM_MAX_TARGETS)
        return ARM_ERR_CAPACITY;
    if (msg->utime < 0)
        return ARM_ERR_RANGE;
    if (msg->status < ARM_PLAN_OPTIMAL || msg->status > ARM_PLAN_DONE)
        return ARM_ERR_RANGE;
    if (msg->guarantee < ARM_GUARANTEE_NONE || msg->guarantee > ARM_GUARANTEE_CONTINUOUS)
        return ARM_ERR_RANGE;

    const int nr = msg->n_robots, n = msg->horizon;
    for (int i = 0; i < nr; i++) {
        for (int l = 0; l <= n; l++)
            for (int j = 0; j < 4; j++)
                if (!isfinite(msg->robot_x[i][l][j]))
                    return ARM_ERR_INVALID;
        for (int l = 0; l < n; l++)
            for (int j = 0; j < 2; j++)
                if (!isfinite(msg->robot_u[i][l][j]))
                    return ARM_ERR_INVALID;
    }
    for (int l = 0; l < msg->n_pred; l++)
        if (!isfinite(msg->human_pred_xy[l][0]) || !isfinite(msg->human_pred_xy[l][1]))
            return ARM_ERR_INVALID;
    for (int e = 0; e < msg->n_targets; e++) {
        if (msg->target_agent[e] < ARM_AGENT_NONE || msg->target_agent[e] > nr)
            return ARM_ERR_RANGE;
        if (msg->target_step[e] < -1 || msg->target_step[e] > ARM_MAX_HORIZON + 1)
            return ARM_ERR_RANGE;
    }

    memset(out, 0, sizeof(*out));
    out->utime = msg->utime;
    out->mission_id = msg->mission_id;
    out->step = msg->step;
    out->n_robots = nr;
    out->horizon = n;
    for (int i = 0; i < nr; i++) {
        memcpy(out->x[i], msg->robot_x[i], sizeof(double) * 4 * (size_t)(n + 1));
        memcpy(out->u[i], msg->robot_u[i], sizeof(double) * 2 * (size_t)n);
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

int arm_ctrl_check_state_msg(const armchair_robot_state_t *msg, int robot_id)
{
    if (!msg)
        return ARM_ERR_INVALID;
    if (msg->robot_id != robot_id)
        return ARM_ERR_MISMATCH;
    if (msg->utime < 0)
        return ARM_ERR_INVALID;
    for (int j = 0; j < 4; j++)
        if (!isfinite(msg->x[j]))
            return ARM_ERR_INVALID;
    return ARM_OK;
}
