/*
 * libFuzzer target: MISSION_EVENT (sim -> loggers).
 *
 * Input: one encoded armchair_mission_event_t (fingerprint first, as on the wire).
 * armchair_mission_event_t_decode, then the LCM round trip of fuzz_common.h (canonical re-encoding,
 * identical second decode, short buffers rejected).
 * No C process receives it (the Python log tools read it); decode + round trip only.
 */
#include "armchair_mission_event_t.h"
#include "fuzz/fuzz_common.h"

static void validate(const armchair_mission_event_t *m, const uint8_t *data, size_t size) {
    (void)m;
    (void)data;
    (void)size;
}

FUZZ_LCM_FIXED_TARGET(mission_event_t, validate)
