/*
 * libFuzzer target: MISSION_SUMMARY (sim -> loggers and tools).
 *
 * Input: one encoded armchair_mission_summary_t (fingerprint first, as on the wire).
 * The type has two strings, so the fixed-size round trip of fuzz_common.h does not apply.
 *   0. arm_check_summary_wire (msg/msg_check.h): the strings' wire form is checked BEFORE
 *      the generated decoder runs.
 *      LCM 1.3.1's __string_decode_array (lcm_coretypes.h) mallocs the announced length
 *      before checking it against the buffer and never checks the terminating NUL: a
 *      negative length is malloc(huge) = NULL then memcpy(NULL, .., (size_t)negative), a
 *      SIGSEGV in a plain build (fuzz/FINDINGS.md F1); length 0 or a missing NUL gives a
 *      string that strlen reads past (F2); a length of 2^31-1 in a 40-byte message
 *      allocates 2 GiB (F3). Every C receiver of a type with strings needs this check;
 *      inputs that fail it are rejected, never decoded;
 *   1. decode with armchair_mission_summary_t_decode into a zeroed struct, and always
 *      armchair_mission_summary_t_decode_cleanup afterwards (a failed decode may have
 *      allocated the first string: zeroing first and cleaning up always is what frees it);
 *   2. on success: the decoded length equals encoded_size, re-encoding gives the input's
 *      bytes, a second decode gives the same fields and strings.
 */
#include "armchair_mission_summary_t.h"
#include "fuzz/fuzz_common.h"
#include "msg/msg_check.h"

typedef armchair_mission_summary_t msg_t;

static void same_fields(const msg_t *a, const msg_t *b) {
    FUZZ_CHECK(a->utime == b->utime && a->mission_id == b->mission_id && a->seed == b->seed,
               "64-bit fields differ");
    FUZZ_CHECK(strcmp(a->scenario, b->scenario) == 0 && strcmp(a->method, b->method) == 0,
               "strings differ");
    const int32_t ia[] = { a->steps,
                           a->end_status,
                           a->targets_total,
                           a->targets_by_human,
                           a->targets_by_robots,
                           a->collisions_sample,
                           a->collisions_strict,
                           a->disconnections,
                           a->redundant_visits,
                           a->planner_fallbacks,
                           a->plans_missing,
                           a->plans_late,
                           a->plans_rejected,
                           a->cmds_substituted,
                           a->cmds_rejected,
                           a->peer_rejections,
                           a->peers_lost,
                           a->duplicate_ids,
                           a->degraded_reasons };
    const int32_t ib[] = { b->steps,
                           b->end_status,
                           b->targets_total,
                           b->targets_by_human,
                           b->targets_by_robots,
                           b->collisions_sample,
                           b->collisions_strict,
                           b->disconnections,
                           b->redundant_visits,
                           b->planner_fallbacks,
                           b->plans_missing,
                           b->plans_late,
                           b->plans_rejected,
                           b->cmds_substituted,
                           b->cmds_rejected,
                           b->peer_rejections,
                           b->peers_lost,
                           b->duplicate_ids,
                           b->degraded_reasons };
    FUZZ_CHECK(memcmp(ia, ib, sizeof ia) == 0, "32-bit fields differ");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    msg_t m1, m2;
    if (!arm_check_summary_wire(data, size)) return 0;
    memset(&m1, 0, sizeof m1);
    int maxlen = size > (size_t)INT32_MAX ? INT32_MAX : (int)size;
    int n = armchair_mission_summary_t_decode(data, 0, maxlen, &m1);
    /* after arm_check_summary_wire, only a wrong fingerprint can make the decoder fail */
    uint64_t fp = 0;
    for (int i = 0; i < 8; i++) fp = fp << 8 | data[i];
    FUZZ_CHECK(n >= 0 || fp != (uint64_t)__armchair_mission_summary_t_get_hash(),
               "decode failed (%d) on a wire-checked message", n);
    if (n >= 0) {
        FUZZ_CHECK((size_t)n <= size, "decoded %d bytes of %zu", n, size);
        int want = armchair_mission_summary_t_encoded_size(&m1);
        FUZZ_CHECK(n == want, "decoded %d bytes, encoded_size %d", n, want);
        uint8_t *buf = malloc((size_t)n);
        FUZZ_CHECK(buf != NULL, "malloc");
        FUZZ_CHECK(armchair_mission_summary_t_encode(buf, 0, n, &m1) == n, "encode");
        FUZZ_CHECK(memcmp(buf, data, (size_t)n) == 0, "re-encoded bytes differ");
        memset(&m2, 0, sizeof m2);
        FUZZ_CHECK(armchair_mission_summary_t_decode(buf, 0, n, &m2) == n, "second decode");
        same_fields(&m1, &m2);
        armchair_mission_summary_t_decode_cleanup(&m2);
        free(buf);
    }
    armchair_mission_summary_t_decode_cleanup(&m1);
    return 0;
}
