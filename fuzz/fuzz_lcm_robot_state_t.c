/*
 * libFuzzer target: ROBOT_STATE_<id> messages as the firmware receives them.
 *
 * Input: one encoded armchair_robot_state_t.
 *   1. armchair_robot_state_t_decode, then the LCM round trip of fuzz_common.h;
 *   2. the validator: arm_check_robot_state_msg (msg/msg_check.h) for the message's own
 *      robot id and for robot 1: ARM_OK only for a finite state within 1e3 (F4), utime >= 0
 *      and the right id, ARM_ERR_MISMATCH for another robot's, a NUL-terminated reason;
 *   3. the receiver: the state is fed to a tracker of that robot (id 1 when the message's id
 *      is out of range) that holds a valid hover plan of the same mission starting at
 *      utime 0, twice (the second time 0.1 s later, measuring the command period), and
 *      once to a tracker without a plan: every command is finite, within +-a_max, in a
 *      known mode, for the right robot and time.
 */
#include "armchair_robot_state_t.h"
#include "firmware/controller.h"
#include "fuzz/fuzz_common.h"
#include "msg/msg_check.h"

/* A state beyond the plan bound (|x| > max_abs_value). F4 (fuzz/FINDINGS.md): such a state
 * once gave a NaN command; fixed in df0b001, checked on every input since. */
static bool absurd_state(const double x[4]) {
    for (int j = 0; j < 4; j++)
        if (fabs(x[j]) > ARM_CTRL_DEFAULT_MAX_ABS_VALUE) return true;
    return false;
}

static void check_cmd(const arm_ctrl_t *c, const arm_ctrl_cmd_t *cmd, int64_t utime,
                      const double x[4]) {
    (void)x;
    FUZZ_CHECK(cmd->robot_id == c->robot_id, "command for robot %d", cmd->robot_id);
    FUZZ_CHECK(cmd->utime == utime, "command answers another time");
    FUZZ_CHECK(cmd->mode >= ARM_CTRL_MODE_TRACKING && cmd->mode <= ARM_CTRL_MODE_STOPPED, "mode %d",
               (int)cmd->mode);
    for (int j = 0; j < 2; j++) {
        FUZZ_CHECK(isfinite(cmd->accel_mps2[j]), "acceleration %d not finite", j);
        FUZZ_CHECK(fabs(cmd->accel_mps2[j]) <= c->set.a_max_mps2 * (1 + 1e-12),
                   "acceleration %g beyond a_max", cmd->accel_mps2[j]);
    }
}

static void hover_plan(arm_plan_t *p, int64_t mission_id, int n_robots) {
    memset(p, 0, sizeof *p);
    p->utime = 0;
    p->mission_id = mission_id;
    p->n_robots = n_robots;
    p->horizon = 5;
    for (int i = 0; i < n_robots; i++)
        for (int l = 0; l <= p->horizon; l++) {
            p->x[i][l][0] = 1.5 + i * 0.5;
            p->x[i][l][2] = 0.5;
        }
    p->n_targets = 0;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        p->target_agent[e] = ARM_AGENT_NONE;
        p->target_step[e] = -1;
    }
    p->status = ARM_PLAN_OPTIMAL;
}

static void validate(const armchair_robot_state_t *m, const uint8_t *data, size_t size) {
    (void)data;
    (void)size;
    char why[128];
    memset(why, 0x5A, sizeof why);
    int rc = arm_check_robot_state_msg(m, m->robot_id, why, sizeof why);
    bool finite = isfinite(m->x[0]) && isfinite(m->x[1]) && isfinite(m->x[2]) && isfinite(m->x[3]);
    if (rc == ARM_OK)
        FUZZ_CHECK(finite && m->utime >= 0 && !absurd_state(m->x),
                   "arm_check_robot_state_msg accepted a bad state");
    else
        fuzz_check_errmsg(why, sizeof why);
    int rc1 = arm_check_robot_state_msg(m, 1, NULL, 0);
    if (m->robot_id != 1)
        FUZZ_CHECK(rc1 == ARM_ERR_MISMATCH, "another robot's state accepted (%d)", rc1);

    int id = m->robot_id >= 1 && m->robot_id <= ARM_MAX_ROBOTS ? m->robot_id : 1;
    static arm_plan_t plan;
    hover_plan(&plan, m->mission_id, id);
    arm_ctrl_t c;
    arm_ctrl_cmd_t cmd;
    FUZZ_CHECK(arm_ctrl_init(&c, id, NULL) == ARM_OK, "ctrl init");
    arm_ctrl_new_mission(&c, m->mission_id);
    FUZZ_CHECK(arm_ctrl_set_plan(&c, &plan) == ARM_OK, "hover plan rejected");
    int src = arm_ctrl_step(&c, m->utime, m->x, &cmd);
    FUZZ_CHECK(src == ARM_OK || src == ARM_ERR_INVALID, "step returned %d", src);
    FUZZ_CHECK(src == ARM_OK || rc != ARM_OK, "arm_check_robot_state_msg rejects what step takes");
    check_cmd(&c, &cmd, m->utime, m->x);
    int64_t t2;
    if (!__builtin_add_overflow(m->utime, (int64_t)100000, &t2)) {
        src = arm_ctrl_step(&c, t2, m->x, &cmd);
        FUZZ_CHECK(src == ARM_OK || src == ARM_ERR_INVALID, "second step returned %d", src);
        check_cmd(&c, &cmd, t2, m->x);
    }

    FUZZ_CHECK(arm_ctrl_init(&c, id, NULL) == ARM_OK, "ctrl init");
    arm_ctrl_new_mission(&c, m->mission_id);
    src = arm_ctrl_step(&c, m->utime, m->x, &cmd);
    check_cmd(&c, &cmd, m->utime, m->x);
}

FUZZ_LCM_FIXED_TARGET(robot_state_t, validate)
