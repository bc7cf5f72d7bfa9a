/*
 * libFuzzer target: TEAM_STATE (sim -> planner).
 *
 * Input: one encoded armchair_team_state_t (fingerprint first, as on the wire).
 * armchair_team_state_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * No validator of the LCM message exists yet: the planner's check (validate_team in planner/planner.c) is static and works on arm_team_state_t, and no TEAM_STATE -> arm_team_state_t conversion has been written; decode + round trip only until one is.
 */
#include "armchair_team_state_t.h"
#include "fuzz/fuzz_common.h"

static void validate(const armchair_team_state_t *m, const uint8_t *data, size_t size) {
    (void)m;
    (void)data;
    (void)size;
}

FUZZ_LCM_FIXED_TARGET(team_state_t, validate)
