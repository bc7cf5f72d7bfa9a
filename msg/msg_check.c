/* Checks of decoded LCM messages (see msg_check.h). */
#include "msg/msg_check.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

__attribute__((format(printf, 3, 4))) static int check_fail(char *why, size_t n, const char *fmt,
                                                            ...) {
    if (why && n > 0) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(why, n, fmt, ap);
        va_end(ap);
    }
    return 0;
}

bool arm_check_real(double v) {
    return isfinite(v) && fabs(v) <= ARM_CHECK_MAX_ABS;
}

bool arm_check_utime(int64_t u) {
    return u >= 0 && u <= ARM_CHECK_MAX_UTIME;
}

/* ROBOT_CMD_<id> as the sim receives it; n_robots = the team size (1..9). */
int arm_check_robot_cmd_msg(const armchair_robot_cmd_t *m, int n_robots, char *why, size_t n) {
    if (!m) return check_fail(why, n, "NULL"), ARM_ERR_INVALID;
    if (m->robot_id < 1 || m->robot_id > n_robots || m->robot_id > ARM_MAX_ROBOTS)
        return check_fail(why, n, "robot id %d outside 1..%d", (int)m->robot_id, n_robots),
               ARM_ERR_RANGE;
    if (!arm_check_utime(m->utime))
        return check_fail(why, n, "utime %lld out of range", (long long)m->utime), ARM_ERR_RANGE;
    if (m->mode < ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING || m->mode > ARMCHAIR_ROBOT_CMD_T_MODE_STOPPED)
        return check_fail(why, n, "unknown mode %d", (int)m->mode), ARM_ERR_RANGE;
    if (m->plan_step < -1 || m->plan_step > ARM_MAX_HORIZON)
        return check_fail(why, n, "plan step %d outside -1..%d", (int)m->plan_step,
                          ARM_MAX_HORIZON),
               ARM_ERR_RANGE;
    if (m->plan_utime < -1 || m->plan_utime > ARM_CHECK_MAX_UTIME)
        return check_fail(why, n, "plan utime %lld out of range", (long long)m->plan_utime),
               ARM_ERR_RANGE;
    for (int a = 0; a < 2; a++)
        if (!arm_check_real(m->accel_mps2[a]))
            return check_fail(why, n, "acceleration[%d] = %g not finite or absurd", a,
                              m->accel_mps2[a]),
                   ARM_ERR_INVALID;
    if (m->rejected_msgs < 0)
        return check_fail(why, n, "rejected_msgs %d < 0", (int)m->rejected_msgs), ARM_ERR_RANGE;
    return ARM_OK;
}

/* PLAN: counts, enumerations, this team's size (n_robots > 0: must match), finite rows of
 * every robot, predictions, allocation. Diagnostics (objective, bound, gap, timings) may be
 * NaN and are not read. */
int arm_check_plan_msg(const armchair_plan_t *m, int n_robots, char *why, size_t n) {
    if (!m) return check_fail(why, n, "NULL"), ARM_ERR_INVALID;
    if (m->n_robots < 1 || m->n_robots > ARM_MAX_ROBOTS ||
        (n_robots > 0 && m->n_robots != n_robots))
        return check_fail(why, n, "%d robots, expected %d", (int)m->n_robots, n_robots),
               ARM_ERR_CAPACITY;
    if (m->horizon < 0 || m->horizon > ARM_MAX_HORIZON)
        return check_fail(why, n, "horizon %d outside 0..%d", (int)m->horizon, ARM_MAX_HORIZON),
               ARM_ERR_CAPACITY;
    if (m->n_pred < 0 || m->n_pred > ARM_MAX_HORIZON + 1)
        return check_fail(why, n, "n_pred %d outside 0..%d", (int)m->n_pred, ARM_MAX_HORIZON + 1),
               ARM_ERR_CAPACITY;
    if (m->n_targets < 0 || m->n_targets > ARM_MAX_TARGETS)
        return check_fail(why, n, "n_targets %d outside 0..%d", (int)m->n_targets, ARM_MAX_TARGETS),
               ARM_ERR_CAPACITY;
    if (m->step < 0 || m->step > ARM_CHECK_MAX_STEP)
        return check_fail(why, n, "step %d outside 0..%d", (int)m->step, ARM_CHECK_MAX_STEP),
               ARM_ERR_RANGE;
    if (!arm_check_utime(m->utime))
        return check_fail(why, n, "utime %lld out of range", (long long)m->utime), ARM_ERR_RANGE;
    if (m->status < ARMCHAIR_PLAN_T_STATUS_OPTIMAL || m->status > ARMCHAIR_PLAN_T_STATUS_DONE)
        return check_fail(why, n, "unknown status %d", (int)m->status), ARM_ERR_RANGE;
    if (m->guarantee < ARMCHAIR_PLAN_T_GUARANTEE_NONE ||
        m->guarantee > ARMCHAIR_PLAN_T_GUARANTEE_CONTINUOUS)
        return check_fail(why, n, "unknown guarantee %d", (int)m->guarantee), ARM_ERR_RANGE;
    if (m->pred_truncated != 0 && m->pred_truncated != 1)
        return check_fail(why, n, "pred_truncated %d", (int)m->pred_truncated), ARM_ERR_RANGE;
    for (int i = 0; i < m->n_robots; i++) {
        for (int l = 0; l <= m->horizon; l++)
            for (int j = 0; j < 4; j++)
                if (!arm_check_real(m->robot_x[i][l][j]))
                    return check_fail(why, n, "robot %d state %d not finite or absurd", i + 1, l),
                           ARM_ERR_INVALID;
        for (int l = 0; l < m->horizon; l++)
            for (int j = 0; j < 2; j++)
                if (!arm_check_real(m->robot_u[i][l][j]))
                    return check_fail(why, n, "robot %d input %d not finite or absurd", i + 1, l),
                           ARM_ERR_INVALID;
    }
    for (int l = 0; l < m->n_pred; l++)
        if (!arm_check_real(m->human_pred_xy[l][0]) || !arm_check_real(m->human_pred_xy[l][1]))
            return check_fail(why, n, "prediction %d not finite or absurd", l), ARM_ERR_INVALID;
    for (int e = 0; e < m->n_targets; e++) {
        if (m->target_agent[e] < -1 || m->target_agent[e] > m->n_robots)
            return check_fail(why, n, "target %d agent %d", e + 1, (int)m->target_agent[e]),
                   ARM_ERR_RANGE;
        if (m->target_step[e] < -1 || m->target_step[e] > ARM_MAX_HORIZON + 1)
            return check_fail(why, n, "target %d step %d", e + 1, (int)m->target_step[e]),
                   ARM_ERR_RANGE;
    }
    if (m->rejected_msgs < 0)
        return check_fail(why, n, "rejected_msgs %d < 0", (int)m->rejected_msgs), ARM_ERR_RANGE;
    return ARM_OK;
}

/* TEAM_STATE as armchair-planner receives it: n_robots and n_targets are the planner's
 * (the scenario's target cells and types are compared by the planner). */
int arm_check_team_state_msg(const armchair_team_state_t *m, int n_robots, int n_targets, char *why,
                             size_t n) {
    if (!m) return check_fail(why, n, "NULL"), ARM_ERR_INVALID;
    if (m->n_robots != n_robots || m->n_robots < 0 || m->n_robots > ARM_MAX_ROBOTS)
        return check_fail(why, n, "%d robots, expected %d", (int)m->n_robots, n_robots),
               ARM_ERR_CAPACITY;
    if (m->n_targets != n_targets || m->n_targets < 0 || m->n_targets > ARM_MAX_TARGETS)
        return check_fail(why, n, "%d targets, the scenario has %d", (int)m->n_targets, n_targets),
               ARM_ERR_CAPACITY;
    if (m->step < 0 || m->step > ARM_CHECK_MAX_STEP)
        return check_fail(why, n, "step %d outside 0..%d", (int)m->step, ARM_CHECK_MAX_STEP),
               ARM_ERR_RANGE;
    if (!arm_check_utime(m->utime))
        return check_fail(why, n, "utime %lld out of range", (long long)m->utime), ARM_ERR_RANGE;
    if (m->status < ARMCHAIR_TEAM_STATE_T_STATUS_RUNNING ||
        m->status > ARMCHAIR_TEAM_STATE_T_STATUS_DONE_MAX_STEPS)
        return check_fail(why, n, "unknown status %d", (int)m->status), ARM_ERR_RANGE;
    if (m->human_c < 0 || m->human_c >= ARM_GRID || m->human_r < 0 || m->human_r >= ARM_GRID)
        return check_fail(why, n, "human cell (%d,%d) outside the grid", (int)m->human_c,
                          (int)m->human_r),
               ARM_ERR_RANGE;
    if (!arm_check_real(m->human_x_m) || !arm_check_real(m->human_y_m))
        return check_fail(why, n, "human position not finite or absurd"), ARM_ERR_INVALID;
    for (int e = 0; e < m->n_targets; e++) {
        if (m->target_type[e] != 0 && m->target_type[e] != 1)
            return check_fail(why, n, "target %d type %d", e + 1, (int)m->target_type[e]),
                   ARM_ERR_RANGE;
        if (m->target_remaining[e] != 0 && m->target_remaining[e] != 1)
            return check_fail(why, n, "target %d remaining %d", e + 1, (int)m->target_remaining[e]),
                   ARM_ERR_RANGE;
        if (m->target_captured_by[e] < -1 || m->target_captured_by[e] > m->n_robots)
            return check_fail(why, n, "target %d captured by %d", e + 1,
                              (int)m->target_captured_by[e]),
                   ARM_ERR_RANGE;
    }
    for (int i = 0; i < m->n_robots; i++) {
        for (int j = 0; j < 4; j++)
            if (!arm_check_real(m->robot_x[i][j]))
                return check_fail(why, n, "robot %d state not finite or absurd", i + 1),
                       ARM_ERR_INVALID;
        if (m->robot_alive[i] != 0 && m->robot_alive[i] != 1)
            return check_fail(why, n, "robot %d alive %d", i + 1, (int)m->robot_alive[i]),
                   ARM_ERR_RANGE;
    }
    return ARM_OK;
}

/* ROBOT_STATE_<id> as firmware robot_id receives it. ARM_ERR_MISMATCH: another robot's. */
int arm_check_robot_state_msg(const armchair_robot_state_t *m, int robot_id, char *why, size_t n) {
    if (!m) return check_fail(why, n, "NULL"), ARM_ERR_INVALID;
    if (m->robot_id != robot_id)
        return check_fail(why, n, "for robot %d", (int)m->robot_id), ARM_ERR_MISMATCH;
    if (!arm_check_utime(m->utime))
        return check_fail(why, n, "utime %lld out of range", (long long)m->utime), ARM_ERR_INVALID;
    if (m->step < 0 || m->step > ARM_CHECK_MAX_STEP || m->substep < 0 ||
        m->substep >= ARM_CHECK_MAX_SUBSTEPS)
        return check_fail(why, n, "step %d substep %d out of range", (int)m->step, (int)m->substep),
               ARM_ERR_INVALID;
    for (int j = 0; j < 4; j++)
        if (!arm_check_real(m->x[j]))
            return check_fail(why, n, "x[%d] = %g not finite or absurd", j, m->x[j]),
                   ARM_ERR_INVALID;
    return ARM_OK;
}

static int32_t be32(const uint8_t *p) {
    return (int32_t)(((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) |
                     (uint32_t)p[3]);
}

/* One LCM string at *pos: int32 length L (NUL included), then L bytes whose only NUL is the
 * last. Advances *pos. */
static bool string_ok(const uint8_t *data, size_t size, size_t *pos) {
    if (size - *pos < 4) return false;
    int32_t len = be32(data + *pos);
    *pos += 4;
    if (len < 1 || (size_t)len > size - *pos) return false;
    const uint8_t *s = data + *pos;
    if (s[len - 1] != 0 || memchr(s, 0, (size_t)len - 1) != NULL) return false;
    *pos += (size_t)len;
    return true;
}

/* Wire layout of mission_summary_t: fingerprint, utime, mission_id, seed (8 bytes each),
 * scenario, method (strings), then ARM_SUMMARY_WIRE_INTS int32. */
bool arm_check_summary_wire(const uint8_t *data, size_t size) {
    size_t pos = 4 * 8;
    if (!data || size < pos) return false;
    return string_ok(data, size, &pos) && string_ok(data, size, &pos) &&
           size - pos >= ARM_SUMMARY_WIRE_INTS * 4;
}
