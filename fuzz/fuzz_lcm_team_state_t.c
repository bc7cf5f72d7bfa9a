/*
 * libFuzzer target: TEAM_STATE (sim -> planner).
 *
 * Input: one encoded armchair_team_state_t (fingerprint first, as on the wire).
 * armchair_team_state_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * No linkable validator of the LCM message exists yet: the planner's checks (on_team_state
 * in planner/main.c, validate_team in planner/planner.c) are static and the conversion to
 * arm_team_state_t lives in the program; decode + round trip only until a library entry
 * point exists (fuzz/FINDINGS.md N1).
 */
#include "armchair_team_state_t.h"
#include "fuzz/fuzz_common.h"

static void validate(const armchair_team_state_t *m, const uint8_t *data, size_t size) {
    (void)m;
    (void)data;
    (void)size;
}

FUZZ_LCM_FIXED_TARGET(team_state_t, validate)
