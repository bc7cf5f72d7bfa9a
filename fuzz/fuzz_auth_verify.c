/*
 * libFuzzer target: the verifying decoder of every receiver (core/auth.h + the LCM decode
 * that follows it, docs/SECURITY.md).
 *
 * Input: [channel u8][message with its trailer]: channel % 4 picks PLAN, ROBOT_CMD_1,
 * TEAM_STATE or ROBOT_STATE_2. The verifier holds the fixed key bytes 0..31 (the seeds of
 * fuzz/make_corpus.py are signed with it), a fixed clock and a 60 s first-message age.
 * Properties:
 *   - the verdict is one of the enum, counted once, and the sender is -1 or the trailer's;
 *   - ARM_AUTH_OK only for the channel's one sender, with payload_len = size - 48; the same
 *     bytes verified again are never accepted (a replay);
 *   - an accepted payload decodes or fails cleanly with the channel's generated decoder,
 *     within the payload (never reading the trailer);
 *   - the input's message signed again by the channel's sender verifies, with one bit of it
 *     flipped (picked by the input) it does not, and unsigned it is ARM_AUTH_MISSING.
 */
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include "core/auth.h"
#include "fuzz/fuzz_common.h"

#define FUZZ_NOW_US  1800000000000000ULL
#define FUZZ_MSG_MAX (64 * 1024)

static const char *k_chan[4] = { "PLAN", "ROBOT_CMD_1", "TEAM_STATE", "ROBOT_STATE_2" };

static int decode(int c, const uint8_t *p, size_t n) {
    static armchair_plan_t pl;
    static armchair_robot_cmd_t rc;
    static armchair_team_state_t ts;
    static armchair_robot_state_t rs;
    switch (c) {
    case 0: return armchair_plan_t_decode(p, 0, (int)n, &pl);
    case 1: return armchair_robot_cmd_t_decode(p, 0, (int)n, &rc);
    case 2: return armchair_team_state_t_decode(p, 0, (int)n, &ts);
    default: return armchair_robot_state_t_decode(p, 0, (int)n, &rs);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static arm_auth_verifier_t v;
    static uint8_t buf[FUZZ_MSG_MAX + ARM_AUTH_TRAILER_BYTES];
    static bool init;
    if (!init) {
        FUZZ_CHECK(arm_auth_init() == ARM_OK, "sodium_init");
        init = true;
    }
    if (size < 1 || size - 1 > FUZZ_MSG_MAX) return 0;
    const int c = data[0] % 4;
    const char *chan = k_chan[c];
    const uint8_t *msg = data + 1;
    const size_t len = size - 1;
    arm_auth_key_t key;
    for (int i = 0; i < ARM_AUTH_KEY_BYTES; i++) key.bytes[i] = (uint8_t)i;
    arm_auth_verifier_init(&v, &key, ARM_AUTH_DEFAULT_MAX_AGE_US);
    const int want = arm_auth_channel_sender(chan);
    const uint32_t allowed = ARM_AUTH_BIT(want);

    /* the input as received */
    memcpy(buf, msg, len);
    size_t plen = 12345;
    int sender = -7;
    arm_auth_verdict_t r =
        arm_auth_verify(&v, chan, buf, len, allowed, FUZZ_NOW_US, &plen, &sender);
    FUZZ_CHECK(r >= ARM_AUTH_OK && r < ARM_AUTH_N_VERDICTS, "verdict %d", (int)r);
    FUZZ_CHECK(v.counts[r] == 1, "counted %lld", (long long)v.counts[r]);
    FUZZ_CHECK(sender >= -1 && sender < 256, "sender %d", sender);
    if (r == ARM_AUTH_OK) {
        FUZZ_CHECK(sender == want, "accepted sender %d on %s", sender, chan);
        FUZZ_CHECK(plen == len - ARM_AUTH_TRAILER_BYTES, "payload %zu of %zu", plen, len);
        int d = decode(c, buf, plen);
        FUZZ_CHECK(d < 0 || (size_t)d <= plen, "decoded %d of %zu", d, plen);
        r = arm_auth_verify(&v, chan, buf, len, allowed, FUZZ_NOW_US, NULL, NULL);
        FUZZ_CHECK(r != ARM_AUTH_OK, "the same bytes accepted twice");
    } else {
        FUZZ_CHECK(plen == 0, "payload %zu on a refusal", plen);
    }

    /* the input's message (without a trailer, if it has one) signed again */
    size_t body = len >= ARM_AUTH_TRAILER_BYTES ? len - ARM_AUTH_TRAILER_BYTES : len;
    arm_auth_signer_t s;
    arm_auth_signer_init(&s, &key, want);
    memcpy(buf, msg, body);
    r = arm_auth_verify(&v, chan, buf, body, allowed, FUZZ_NOW_US, NULL, NULL);
    FUZZ_CHECK(body >= ARM_AUTH_TRAILER_BYTES || r == ARM_AUTH_MISSING, "short unsigned: %d",
               (int)r);
    int n = arm_auth_sign(&s, chan, buf, body, sizeof buf, FUZZ_NOW_US + 1000000);
    FUZZ_CHECK(n == (int)(body + ARM_AUTH_TRAILER_BYTES), "signed %d", n);
    if (len > 0) {
        size_t bit = (size_t)msg[len - 1] * 131u % ((size_t)n * 8);
        buf[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        r = arm_auth_verify(&v, chan, buf, (size_t)n, allowed, FUZZ_NOW_US, NULL, NULL);
        FUZZ_CHECK(r != ARM_AUTH_OK, "a flipped bit %zu accepted", bit);
        buf[bit / 8] ^= (uint8_t)(1u << (bit % 8));
    }
    r = arm_auth_verify(&v, chan, buf, (size_t)n, allowed, FUZZ_NOW_US, &plen, NULL);
    FUZZ_CHECK(r == ARM_AUTH_OK || r == ARM_AUTH_REPLAYED, "re-signed: %d", (int)r);
    int64_t total = 0;
    for (int i = 0; i < ARM_AUTH_N_VERDICTS; i++) total += v.counts[i];
    FUZZ_CHECK(total >= 3, "counts %lld", (long long)total);
    return 0;
}
