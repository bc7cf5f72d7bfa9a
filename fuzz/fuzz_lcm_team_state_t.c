/*
 * libFuzzer target: TEAM_STATE (sim -> planner).
 *
 * Input: one encoded armchair_team_state_t (fingerprint first, as on the wire).
 * armchair_team_state_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * Then the validator armchair-planner runs on it, arm_check_team_state_msg (msg/msg_check.h),
 * for the message's own counts and for env2's (2 robots, 4 targets): ARM_OK only when every
 * field the planner reads is in range and finite (checked here independently), a
 * NUL-terminated reason otherwise.
 */
#include "armchair_team_state_t.h"
#include "fuzz/fuzz_common.h"
#include "msg/msg_check.h"

static void check_ok(const armchair_team_state_t *m) {
    FUZZ_CHECK(m->n_robots >= 0 && m->n_robots <= ARM_MAX_ROBOTS, "n_robots %d", m->n_robots);
    FUZZ_CHECK(m->n_targets >= 0 && m->n_targets <= ARM_MAX_TARGETS, "n_targets %d", m->n_targets);
    FUZZ_CHECK(m->utime >= 0 && m->step >= 0, "time or step negative");
    FUZZ_CHECK(m->human_c >= 0 && m->human_c < ARM_GRID && m->human_r >= 0 && m->human_r < ARM_GRID,
               "human cell outside");
    FUZZ_CHECK(isfinite(m->human_x_m) && isfinite(m->human_y_m), "human position");
    for (int e = 0; e < m->n_targets; e++)
        FUZZ_CHECK(m->target_captured_by[e] >= -1 && m->target_captured_by[e] <= m->n_robots,
                   "captured_by");
    for (int i = 0; i < m->n_robots; i++)
        for (int j = 0; j < 4; j++)
            FUZZ_CHECK(isfinite(m->robot_x[i][j]) && fabs(m->robot_x[i][j]) <= 1e3, "robot state");
}

static void validate(const armchair_team_state_t *m, const uint8_t *data, size_t size) {
    (void)data;
    (void)size;
    const int sizes[2][2] = { { m->n_robots, m->n_targets }, { 2, 4 } };
    for (int k = 0; k < 2; k++) {
        char why[128];
        memset(why, 0x5A, sizeof why);
        int rc = arm_check_team_state_msg(m, sizes[k][0], sizes[k][1], why, sizeof why);
        FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "check returned %d", rc);
        if (rc == ARM_OK)
            check_ok(m);
        else
            fuzz_check_errmsg(why, sizeof why);
    }
}

FUZZ_LCM_FIXED_TARGET(team_state_t, validate)
