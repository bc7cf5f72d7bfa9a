/*
 * libFuzzer target: PLAN messages as the firmware receives them.
 *
 * Input: one encoded armchair_plan_t (fingerprint first, as on the wire).
 *   1. armchair_plan_t_decode, then the LCM round trip of fuzz_common.h;
 *   2. the check and the conversion of msg/ (arm_check_plan_msg, as the sim runs it, and
 *      arm_plan_from_lcm, as the firmware and the sim convert): the same verdict; an
 *      accepted plan obeys the core's capacities (counts in range, allocation entries in
 *      range, every copied number finite, the rest of arm_plan_t zero / none);
 *   3. the receiver: an accepted plan goes to the trajectory tracker of robot 1 and of the
 *      last robot (arm_ctrl_set_plan, firmware/controller.c), which is stepped at the plan's
 *      sampling instants, in between, and past its end, from the plan's own states: every
 *      command is finite, within +-a_max per axis, in a known mode, for the right robot;
 *   4. the M4 firmware's streaming row decoder (firmware/plan_rx.c) on the same bytes, fed
 *      in two pieces, for robot 1 and robot 9: the verdict of arm_plan_from_lcm, code for
 *      code, and on acceptance that robot's row and header exactly.
 */
#include "armchair_plan_t.h"
#include "firmware/controller.h"
#include "firmware/plan_rx.h"
#include "fuzz/fuzz_common.h"
#include "msg/msg_check.h"
#include "msg/msg_convert.h"

static void check_cmd(const arm_ctrl_t *c, const arm_ctrl_cmd_t *cmd, int64_t utime) {
    FUZZ_CHECK(cmd->robot_id == c->robot_id, "command for robot %d, expected %d", cmd->robot_id,
               c->robot_id);
    FUZZ_CHECK(cmd->utime == utime, "command answers utime %lld, expected %lld",
               (long long)cmd->utime, (long long)utime);
    FUZZ_CHECK(cmd->mode >= ARM_CTRL_MODE_TRACKING && cmd->mode <= ARM_CTRL_MODE_STOPPED, "mode %d",
               (int)cmd->mode);
    for (int j = 0; j < 2; j++) {
        FUZZ_CHECK(isfinite(cmd->accel_mps2[j]), "acceleration %d not finite", j);
        FUZZ_CHECK(fabs(cmd->accel_mps2[j]) <= c->set.a_max_mps2 * (1 + 1e-12),
                   "acceleration %g beyond a_max %g", cmd->accel_mps2[j], c->set.a_max_mps2);
    }
}

/* t0 + k * period, or false when it does not fit in int64 (the harness never overflows). */
static bool time_at(int64_t t0, int64_t k, int64_t period, int64_t *out) {
    int64_t d;
    if (__builtin_mul_overflow(k, period, &d)) return false;
    return !__builtin_add_overflow(t0, d, out);
}

static void track(const arm_plan_t *plan, int robot_id) {
    arm_ctrl_t c;
    arm_ctrl_cmd_t cmd;
    FUZZ_CHECK(arm_ctrl_init(&c, robot_id, NULL) == ARM_OK, "ctrl init");
    arm_ctrl_new_mission(&c, plan->mission_id);
    int rc = arm_ctrl_set_plan(&c, plan);
    FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "set_plan returned %d", rc);
    const int i = robot_id - 1;
    const int64_t T = c.period_us;
    for (int64_t l = 0; l <= (int64_t)plan->horizon + 2; l++) {
        for (int half = 0; half < 2; half++) {
            int64_t t;
            if (!time_at(plan->utime, 2 * l + half, T / 2, &t)) return;
            int ls = (int)(l <= plan->horizon ? l : plan->horizon);
            double x[4];
            if (i < plan->n_robots)
                memcpy(x, plan->x[i][ls], sizeof x);
            else
                memset(x, 0, sizeof x);
            int src = arm_ctrl_step(&c, t, x, &cmd);
            FUZZ_CHECK(src == ARM_OK || src == ARM_ERR_INVALID, "step returned %d", src);
            check_cmd(&c, &cmd, t);
            double xr[4], uf[2];
            int step = -1;
            if (arm_ctrl_eval(&c, t, xr, uf, &step) == ARM_OK)
                FUZZ_CHECK(step >= 0 && step < (plan->horizon > 0 ? plan->horizon : 1),
                           "eval step %d of horizon %d", step, plan->horizon);
        }
    }
}

static void validate(const armchair_plan_t *m, const uint8_t *data, size_t size) {
    (void)data;
    (void)size;
    static arm_plan_t p;
    char why[128];
    memset(why, 0x5A, sizeof why);
    int shared = arm_check_plan_msg(m, 0, why, sizeof why);
    FUZZ_CHECK(shared == ARM_OK || (shared < 0 && shared > ARM_ERR_LAST), "check gave %d", shared);
    if (shared != ARM_OK) fuzz_check_errmsg(why, sizeof why);
    memset(&p, 0x5A, sizeof p);
    int rc = arm_plan_from_lcm(m, 0, &p, NULL, 0);
    FUZZ_CHECK(shared == rc, "arm_check_plan_msg gives %d, arm_plan_from_lcm %d", shared, rc);
    FUZZ_CHECK(rc == ARM_OK || rc == ARM_ERR_INVALID || rc == ARM_ERR_CAPACITY ||
                   rc == ARM_ERR_RANGE,
               "arm_plan_from_lcm returned %d", rc);
    static arm_plan_rx_t rx;
    for (int id = 1; id <= ARM_MAX_ROBOTS; id += ARM_MAX_ROBOTS - 1) {
        FUZZ_CHECK(arm_plan_rx_begin(&rx, id) == ARM_OK, "rx begin");
        const size_t half = size / 3;
        arm_plan_rx_feed(&rx, data, half);
        arm_plan_rx_feed(&rx, data + half, size - half);
        const int rrc = arm_plan_rx_end(&rx);
        FUZZ_CHECK(rrc == rc, "plan_rx gives %d, arm_plan_from_lcm %d", rrc, rc);
        if (rc != ARM_OK || id > p.n_robots) continue;
        const arm_ctrl_traj_t *t = &rx.row.traj;
        FUZZ_CHECK(t->t0_us == p.utime && t->mission_id == p.mission_id && t->step == p.step &&
                       t->horizon == p.horizon && t->status == (int)p.status &&
                       rx.row.n_robots == p.n_robots,
                   "plan_rx header differs");
        FUZZ_CHECK(memcmp(t->x, p.x[id - 1], sizeof(double) * 4 * (size_t)(p.horizon + 1)) == 0 &&
                       memcmp(t->u, p.u[id - 1], sizeof(double) * 2 * (size_t)p.horizon) == 0,
                   "plan_rx row of robot %d differs", id);
    }
    if (rc != ARM_OK) return;
    FUZZ_CHECK(p.n_robots >= 0 && p.n_robots <= ARM_MAX_ROBOTS, "n_robots %d", p.n_robots);
    FUZZ_CHECK(p.horizon >= 0 && p.horizon <= ARM_MAX_HORIZON, "horizon %d", p.horizon);
    FUZZ_CHECK(p.n_pred >= 0 && p.n_pred <= ARM_MAX_HORIZON + 1, "n_pred %d", p.n_pred);
    FUZZ_CHECK(p.n_targets >= 0 && p.n_targets <= ARM_MAX_TARGETS, "n_targets %d", p.n_targets);
    FUZZ_CHECK(p.status >= ARM_PLAN_OPTIMAL && p.status <= ARM_PLAN_DONE, "status %d",
               (int)p.status);
    FUZZ_CHECK(p.utime >= 0, "utime %lld", (long long)p.utime);
    for (int i = 0; i < ARM_MAX_ROBOTS; i++) {
        for (int l = 0; l <= ARM_MAX_HORIZON; l++)
            for (int j = 0; j < 4; j++) {
                double v = p.x[i][l][j];
                if (i < p.n_robots && l <= p.horizon)
                    FUZZ_CHECK(isfinite(v) && v == m->robot_x[i][l][j], "x copied wrongly");
                else
                    FUZZ_CHECK(v == 0.0, "x[%d][%d][%d] outside the plan is %g", i, l, j, v);
            }
        for (int l = 0; l < ARM_MAX_HORIZON; l++)
            for (int j = 0; j < 2; j++) {
                double v = p.u[i][l][j];
                if (i < p.n_robots && l < p.horizon)
                    FUZZ_CHECK(isfinite(v) && v == m->robot_u[i][l][j], "u copied wrongly");
                else
                    FUZZ_CHECK(v == 0.0, "u[%d][%d][%d] outside the plan is %g", i, l, j, v);
            }
    }
    for (int l = 0; l < p.n_pred; l++) {
        FUZZ_CHECK(isfinite(p.human_pred[l][0]) && isfinite(p.human_pred[l][1]),
                   "prediction %d not finite", l);
        FUZZ_CHECK(arm_cell_in_grid(p.human_pred_cell[l]), "prediction cell %d outside", l);
    }
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        if (e < p.n_targets) {
            FUZZ_CHECK(p.target_agent[e] >= ARM_AGENT_NONE && p.target_agent[e] <= p.n_robots,
                       "target_agent[%d] = %d", e, p.target_agent[e]);
            FUZZ_CHECK(p.target_step[e] >= -1 && p.target_step[e] <= ARM_MAX_HORIZON + 1,
                       "target_step[%d] = %d", e, p.target_step[e]);
        } else {
            FUZZ_CHECK(p.target_agent[e] == ARM_AGENT_NONE && p.target_step[e] == -1,
                       "unused target entry %d", e);
        }
    }
    track(&p, 1);
    if (p.n_robots > 1) track(&p, p.n_robots);
}

FUZZ_LCM_FIXED_TARGET(plan_t, validate)
