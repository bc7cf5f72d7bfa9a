/*
 * ARMCHAIR robot firmware: node logic without a transport (see fw_node.h).
 */
#include "firmware/fw_node.h"

#include <math.h>
#include <string.h>

#include "armchair_plan_t.h"
#include "msg/msg_check.h" /* ARM_CHECK_* (its functions format text: not called here) */

static void emit(arm_fw_node_t *n, arm_fw_event_t *ev) {
    if (n->on_event) n->on_event(n->event_user, ev);
}

static void emit_plan(arm_fw_node_t *n, arm_fw_event_kind_t kind, int err,
                      const arm_ctrl_traj_t *t) {
    arm_fw_event_t ev = { .kind = kind, .err = err };
    ev.mission_id = t->mission_id;
    ev.step = t->step;
    ev.utime = t->t0_us;
    emit(n, &ev);
}

/* A plan the controller took: counted, by what it promises between the instants. */
static void applied(arm_fw_node_t *n, const arm_plan_row_t *row) {
    n->stats.plans_applied++;
    if (row->guarantee == ARM_GUARANTEE_SAMPLES)
        n->stats.plans_samples_only++;
    else if (row->guarantee == ARM_GUARANTEE_NONE && row->traj.status != ARM_PLAN_DONE)
        n->stats.plans_unguaranteed++;
}

static int encode_cmd(arm_fw_node_t *n, int64_t utime, int64_t mission_id);

int arm_fw_init(arm_fw_node_t *n, int robot_id, const arm_ctrl_settings_t *s) {
    if (!n) return ARM_ERR_INVALID;
    memset(n, 0, sizeof(*n));
    int rc = arm_ctrl_init(&n->ctrl, robot_id, s);
    if (rc != ARM_OK) return rc;
    n->robot_id = robot_id;
    if (armchair_robot_cmd_t_encoded_size(&n->cmd_msg) > ARM_FW_CMD_BUF_LEN)
        return ARM_ERR_CAPACITY;
    /* lcm-gen computes each type's fingerprint on first use: do it now, not in a step */
    (void)__armchair_plan_t_get_hash();
    (void)__armchair_robot_state_t_get_hash();
    (void)__armchair_robot_cmd_t_get_hash();
    return arm_plan_rx_begin(&n->rx, robot_id);
}

void arm_fw_plan_begin(arm_fw_node_t *n) {
    if (n) (void)arm_plan_rx_begin(&n->rx, n->robot_id);
}

void arm_fw_plan_feed(arm_fw_node_t *n, const uint8_t *data, size_t len) {
    if (n) arm_plan_rx_feed(&n->rx, data, len);
}

int arm_fw_plan_end(arm_fw_node_t *n) {
    if (!n) return ARM_ERR_INVALID;
    n->stats.plans++;
    n->plan_cmd = false;
    int rc = arm_plan_rx_end(&n->rx);
    const arm_plan_row_t *row = &n->rx.row;
    if (rc == ARM_ERR_FORMAT) {
        n->stats.garbage++;
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_FORMAT);
        arm_fw_event_t ev = { .kind = ARM_FW_EV_PLAN_UNDECODABLE, .err = rc };
        ev.len = n->rx.fed;
        emit(n, &ev);
        return rc;
    }
    if (rc != ARM_OK) {
        n->stats.plans_rejected++;
        arm_ctrl_count_rejection(&n->ctrl, rc);
        emit_plan(n, ARM_FW_EV_PLAN_INVALID, rc, &row->traj);
        return rc;
    }
    if (!n->ctrl.has_mission || row->traj.mission_id != n->ctrl.mission_id) {
        /* Possibly the first plan of the next mission: keep it until a state says so. */
        if (n->has_pending) {
            arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_MISMATCH);
            n->stats.plans_rejected++;
            emit_plan(n, ARM_FW_EV_PLAN_SUPERSEDED, ARM_ERR_MISMATCH, &n->pending.traj);
        }
        n->pending = *row;
        n->has_pending = true;
        return ARM_OK;
    }
    rc = arm_ctrl_set_row(&n->ctrl, &row->traj, row->n_robots);
    if (rc != ARM_OK) {
        n->stats.plans_rejected++;
        emit_plan(n, ARM_FW_EV_PLAN_REJECTED, rc, &row->traj);
        return rc;
    }
    applied(n, row);
    /* Act at once: a plan for the step of the latest state answered (it came late). */
    if (n->has_last && n->last_mission == row->traj.mission_id && n->last_step == row->traj.step &&
        n->last_utime >= row->traj.t0_us) {
        (void)arm_ctrl_step(&n->ctrl, n->last_utime, n->last_x, &n->cmd);
        rc = encode_cmd(n, n->last_utime, n->last_mission);
        n->plan_cmd = rc == ARM_OK;
        return rc;
    }
    return ARM_OK;
}

int arm_fw_on_plan_bytes(arm_fw_node_t *n, const void *data, size_t len) {
    if (!n || (!data && len > 0)) return ARM_ERR_INVALID;
    arm_fw_plan_begin(n);
    arm_fw_plan_feed(n, (const uint8_t *)data, len);
    return arm_fw_plan_end(n);
}

static void start_mission(arm_fw_node_t *n, int64_t mission_id) {
    arm_ctrl_new_mission(&n->ctrl, mission_id);
    n->stats.missions++;
    if (!n->has_pending) return;
    n->has_pending = false;
    if (n->pending.traj.mission_id != mission_id) {
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_MISMATCH);
        n->stats.plans_rejected++;
        emit_plan(n, ARM_FW_EV_PLAN_OTHER_MISSION, ARM_ERR_MISMATCH, &n->pending.traj);
        return;
    }
    int rc = arm_ctrl_set_row(&n->ctrl, &n->pending.traj, n->pending.n_robots);
    if (rc != ARM_OK) {
        n->stats.plans_rejected++;
        emit_plan(n, ARM_FW_EV_PLAN_PENDING_REJECTED, rc, &n->pending.traj);
    } else {
        applied(n, &n->pending);
    }
}

/* The firmware's modes are the wire's modes. */
_Static_assert(ARM_CTRL_MODE_TRACKING == ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING, "mode values");
_Static_assert(ARM_CTRL_MODE_HOLDING == ARMCHAIR_ROBOT_CMD_T_MODE_HOLDING, "mode values");
_Static_assert(ARM_CTRL_MODE_BRAKING == ARMCHAIR_ROBOT_CMD_T_MODE_BRAKING, "mode values");
_Static_assert(ARM_CTRL_MODE_STOPPED == ARMCHAIR_ROBOT_CMD_T_MODE_STOPPED, "mode values");

/* The values rule of arm_check_robot_state_msg (msg/msg_check.h), without its text (the
 * target has no stdio); tests/firmware/test_fw_node.c holds the two to the same verdicts. */
static bool state_values_valid(const armchair_robot_state_t *m) {
    if (m->utime < 0 || m->utime > ARM_CHECK_MAX_UTIME) return false;
    if (m->step < 0 || m->step > ARM_CHECK_MAX_STEP || m->substep < 0 ||
        m->substep >= ARM_CHECK_MAX_SUBSTEPS)
        return false;
    for (int j = 0; j < 4; j++)
        if (!isfinite(m->x[j]) || fabs(m->x[j]) > ARM_CHECK_MAX_ABS) return false;
    return true;
}

/* Context: only a mission's first state (utime 0) switches missions; within a mission
 * times increase and fall in the step they name. 0 when in context. */
static arm_fw_context_t state_context(const arm_fw_node_t *n, const armchair_robot_state_t *m) {
    const int64_t T = n->ctrl.period_us;
    if (n->ctrl.has_mission && m->mission_id != n->ctrl.mission_id &&
        (m->utime != 0 || m->step != 0 || m->substep != 0))
        return ARM_FW_CTX_NOT_FIRST;
    if (n->ctrl.has_mission && m->mission_id == n->ctrl.mission_id && n->ctrl.has_time &&
        m->utime <= n->ctrl.last_utime)
        return ARM_FW_CTX_NOT_AFTER;
    if (m->utime < (int64_t)m->step * T || m->utime >= ((int64_t)m->step + 1) * T)
        return ARM_FW_CTX_OUTSIDE_STEP;
    return (arm_fw_context_t)0;
}

int arm_fw_on_state_bytes(arm_fw_node_t *n, const void *data, size_t len) {
    if (!n || (!data && len > 0)) return ARM_ERR_INVALID;
    n->stats.states++;
    if (len > 0 && len == n->last_state_len && n->cmd_len > 0 &&
        memcmp(data, n->last_state, len) == 0) {
        n->stats.repeats++;
        return ARM_OK;
    }
    armchair_robot_state_t *m = &n->state_msg;
    if (len > INT32_MAX || armchair_robot_state_t_decode(data, 0, (int)len, m) < 0) {
        n->stats.garbage++;
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_FORMAT);
        arm_fw_event_t ev = { .kind = ARM_FW_EV_STATE_UNDECODABLE, .err = ARM_ERR_FORMAT };
        ev.len = len;
        emit(n, &ev);
        return ARM_ERR_FORMAT;
    }
    armchair_robot_state_t_decode_cleanup(m);
    if (m->robot_id != n->robot_id) {
        n->stats.states_rejected++;
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_MISMATCH);
        arm_fw_event_t ev = { .kind = ARM_FW_EV_STATE_OTHER_ROBOT, .err = ARM_ERR_MISMATCH };
        ev.robot_id = m->robot_id;
        emit(n, &ev);
        return ARM_ERR_MISMATCH;
    }
    const bool valid = state_values_valid(m);
    if (valid) {
        arm_fw_context_t ctx = state_context(n, m);
        if (ctx != 0) {
            n->stats.states_rejected++;
            arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_STATE);
            arm_fw_event_t ev = { .kind = ARM_FW_EV_STATE_OUT_OF_CONTEXT, .err = ARM_ERR_STATE };
            ev.context = ctx;
            ev.mission_id = m->mission_id;
            ev.step = m->step;
            ev.utime = m->utime;
            emit(n, &ev);
            return ARM_ERR_STATE;
        }
        if (!n->ctrl.has_mission || m->mission_id != n->ctrl.mission_id)
            start_mission(n, m->mission_id);
    }

    int rc;
    if (valid) {
        rc = arm_ctrl_step(&n->ctrl, m->utime, m->x, &n->cmd);
    } else {
        /* Invalid values (non-finite, absurd, times or steps out of range): the controller
         * answers as for a non-finite state, zero acceleration and MODE_BRAKING, counted;
         * nothing of the state is used and the mission does not change. */
        static const double k_nan_state[4] = { NAN, NAN, NAN, NAN };
        rc = arm_ctrl_step(&n->ctrl, m->utime, k_nan_state, &n->cmd);
    }
    if (rc != ARM_OK) {
        n->stats.states_rejected++;
        arm_fw_event_t ev = { .kind = ARM_FW_EV_STATE_INVALID, .err = rc };
        ev.utime = m->utime;
        ev.step = m->step;
        ev.state_valid = valid;
        emit(n, &ev);
    }
    /* Answer it, whatever it held: lockstep waits for exactly one command per state. */
    n->has_last = valid && rc == ARM_OK;
    if (n->has_last) {
        n->last_utime = m->utime;
        n->last_mission = m->mission_id;
        n->last_step = m->step;
        memcpy(n->last_x, m->x, sizeof n->last_x);
    }
    int erc = encode_cmd(n, m->utime, m->mission_id);
    if (erc != ARM_OK) return erc;
    n->last_state_len = 0;
    if (len <= sizeof n->last_state) {
        memcpy(n->last_state, data, len);
        n->last_state_len = len;
    }
    return rc;
}

/* n->cmd as ROBOT_CMD_<id> for the state at utime of mission mission_id, in n->cmd_buf. */
static int encode_cmd(arm_fw_node_t *n, int64_t utime, int64_t mission_id) {
    armchair_robot_cmd_t *c = &n->cmd_msg;
    c->utime = utime;
    c->mission_id = mission_id;
    c->robot_id = n->robot_id;
    c->plan_utime = n->cmd.plan_utime;
    c->plan_step = n->cmd.plan_step;
    c->mode = (int32_t)n->cmd.mode;
    c->accel_mps2[0] = n->cmd.accel_mps2[0];
    c->accel_mps2[1] = n->cmd.accel_mps2[1];
    c->rejected_msgs = n->cmd.rejected_msgs;
    n->cmd_len = armchair_robot_cmd_t_encode(n->cmd_buf, 0, ARM_FW_CMD_BUF_LEN, c);
    if (n->cmd_len < 0) {
        n->cmd_len = 0;
        n->stats.publish_errors++;
        arm_fw_event_t ev = { .kind = ARM_FW_EV_CMD_ENCODE, .err = ARM_ERR_IO };
        emit(n, &ev);
        return ARM_ERR_IO;
    }
    return ARM_OK;
}
