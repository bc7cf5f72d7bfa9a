/*
 * libFuzzer target: ROBOT_CMD_<id> (firmware -> sim).
 *
 * Input: one encoded armchair_robot_cmd_t (fingerprint first, as on the wire).
 * armchair_robot_cmd_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * No validator exists: the sim's on_cmd (sim/lcm_io.c, static) checks only the robot id,
 * mission and time, and arm_world_substep rejects a non-finite acceleration later; decode
 * + round trip only (fuzz/FINDINGS.md N1).
 */
#include "armchair_robot_cmd_t.h"
#include "fuzz/fuzz_common.h"

static void validate(const armchair_robot_cmd_t *m, const uint8_t *data, size_t size) {
    (void)m;
    (void)data;
    (void)size;
}

FUZZ_LCM_FIXED_TARGET(robot_cmd_t, validate)
