/*
 * libFuzzer target: ROBOT_CMD_<id> (firmware -> sim).
 *
 * Input: one encoded armchair_robot_cmd_t (fingerprint first, as on the wire).
 * armchair_robot_cmd_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * Then the validator the sim runs on it, arm_check_robot_cmd_msg (msg/msg_check.h), for a
 * team of 9 and of 2: ARM_OK only for a robot id in the team, a known mode, a finite
 * acceleration within 1e3 (checked here independently), a NUL-terminated reason otherwise.
 */
#include "armchair_robot_cmd_t.h"
#include "fuzz/fuzz_common.h"
#include "msg/msg_check.h"

static void validate(const armchair_robot_cmd_t *m, const uint8_t *data, size_t size) {
    (void)data;
    (void)size;
    const int teams[2] = { 9, 2 };
    for (int k = 0; k < 2; k++) {
        char why[128];
        memset(why, 0x5A, sizeof why);
        int rc = arm_check_robot_cmd_msg(m, teams[k], why, sizeof why);
        FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "check returned %d", rc);
        if (rc != ARM_OK) {
            fuzz_check_errmsg(why, sizeof why);
            continue;
        }
        FUZZ_CHECK(m->robot_id >= 1 && m->robot_id <= teams[k], "robot id %d", m->robot_id);
        FUZZ_CHECK(m->mode >= ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING &&
                       m->mode <= ARMCHAIR_ROBOT_CMD_T_MODE_STOPPED,
                   "mode %d", m->mode);
        for (int j = 0; j < 2; j++)
            FUZZ_CHECK(isfinite(m->accel_mps2[j]) && fabs(m->accel_mps2[j]) <= 1e3,
                       "acceleration %g", m->accel_mps2[j]);
        FUZZ_CHECK(m->utime >= 0, "utime");
    }
}

FUZZ_LCM_FIXED_TARGET(robot_cmd_t, validate)
