/*
 * libFuzzer target: the host side of the PIL serial framing (firmware/frame.c as
 * armchair-pil-bridge runs it, pil/main.c).
 *
 * Input: the bytes the emulated MCU sends up the UART, pushed one by one into a receiver
 * whose sink is the bridge's (CMD and STATS frames accepted, the payload buffered).
 * Properties: every frame the receiver delivers as good has exactly the length its header
 * announced, and encoding that payload again (arm_frame_encode) and decoding it with a fresh
 * receiver gives one good frame with the same type and bytes; a refused or broken frame is
 * never delivered as good; the counters add up (each frame ended is counted once, and
 * there are no more of them than zero bytes in the input, plus one).
 * Second, the sender: the input taken as a payload is encoded, decoded whole (one good
 * frame, the same bytes), and decoded with one byte dropped or flipped at an
 * input-chosen place (never a good frame with other bytes).
 */
#include "firmware/frame.h"
#include "fuzz/fuzz_common.h"

typedef struct sink_state {
    uint8_t type;
    uint16_t len;
    size_t have;
    uint8_t buf[ARM_FRAME_MAX_PAYLOAD];
    int ok, bad;
} sink_state_t;

static bool s_begin(void *u, uint8_t type, uint16_t len) {
    sink_state_t *s = u;
    s->type = type;
    s->len = len;
    s->have = 0;
    return type == ARM_FRAME_CMD || type == ARM_FRAME_STATS;
}
static void s_data(void *u, uint8_t b) {
    sink_state_t *s = u;
    FUZZ_CHECK(s->have < s->len, "more payload bytes than announced");
    s->buf[s->have++] = b;
}
static void s_end(void *u, bool ok) {
    sink_state_t *s = u;
    if (ok)
        s->ok++;
    else
        s->bad++;
}

static sink_state_t g_a, g_b;
static uint8_t g_wire[ARM_FRAME_ENCODED_MAX(ARM_FRAME_MAX_PAYLOAD)];

/* Decode wire[0..n) with a fresh receiver into g_b. */
static arm_frame_rx_t decode_fresh(const uint8_t *wire, size_t n) {
    arm_frame_rx_t r;
    const arm_frame_sink_t sk = { s_begin, s_data, s_end, &g_b };
    memset(&g_b, 0, sizeof g_b);
    arm_frame_rx_init(&r, &sk);
    for (size_t i = 0; i < n; i++) arm_frame_rx_push(&r, wire[i]);
    return r;
}

static void check_reencode(void) {
    size_t w = arm_frame_encode(g_a.type, g_a.buf, g_a.len, g_wire, sizeof g_wire);
    FUZZ_CHECK(w > 0, "a delivered payload of %u bytes does not encode", g_a.len);
    arm_frame_rx_t r = decode_fresh(g_wire, w);
    FUZZ_CHECK(g_b.ok == 1 && r.stats.frames_ok == 1, "re-encoded frame not read back");
    FUZZ_CHECK(g_b.type == g_a.type && g_b.len == g_a.len && memcmp(g_b.buf, g_a.buf, g_a.len) == 0,
               "re-encoded frame differs");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    /* 1. the receiver on arbitrary bytes */
    arm_frame_rx_t rx;
    const arm_frame_sink_t sk = { s_begin, s_data, s_end, &g_a };
    memset(&g_a, 0, sizeof g_a);
    arm_frame_rx_init(&rx, &sk);
    size_t zeros = 0;
    for (size_t i = 0; i < size; i++) {
        const int ok_before = g_a.ok;
        arm_frame_rx_push(&rx, data[i]);
        zeros += data[i] == 0;
        if (g_a.ok != ok_before) {
            FUZZ_CHECK(g_a.have == g_a.len, "good frame of %zu bytes announced %u", g_a.have,
                       g_a.len);
            FUZZ_CHECK(g_a.type == ARM_FRAME_CMD || g_a.type == ARM_FRAME_STATS,
                       "refused type delivered");
            check_reencode();
        }
    }
    FUZZ_CHECK(rx.stats.bytes == size, "bytes counted %u of %zu", rx.stats.bytes, size);
    FUZZ_CHECK((size_t)g_a.ok == rx.stats.frames_ok, "good frames %d vs counted %u", g_a.ok,
               rx.stats.frames_ok);
    FUZZ_CHECK((size_t)rx.stats.frames_ok + rx.stats.crc_errors + rx.stats.format_errors <=
                   zeros + 1,
               "more frames ended than zero bytes");
    FUZZ_CHECK(g_a.bad <= (int)(rx.stats.crc_errors + rx.stats.format_errors),
               "bad ends not counted");

    /* 2. the sender: the input as a CMD payload */
    size_t n = size < ARM_FRAME_MAX_PAYLOAD ? size : ARM_FRAME_MAX_PAYLOAD;
    size_t w = arm_frame_encode(ARM_FRAME_CMD, data, n, g_wire, sizeof g_wire);
    FUZZ_CHECK(w > n && w <= ARM_FRAME_ENCODED_MAX(n), "encoded size %zu for %zu", w, n);
    arm_frame_rx_t r = decode_fresh(g_wire, w);
    FUZZ_CHECK(g_b.ok == 1 && g_b.len == n && memcmp(g_b.buf, data, n) == 0, "round trip");
    (void)r;
    if (size >= 2 && w > 4) {
        size_t k = 1 + (size_t)(data[0] | data[1] << 8) % (w - 2);
        bool flip = data[0] & 1;
        if (flip) {
            g_wire[k] ^= (uint8_t)(1u << (data[1] % 8));
        } else {
            memmove(g_wire + k, g_wire + k + 1, w - k - 1);
            w--;
        }
        decode_fresh(g_wire, w);
        FUZZ_CHECK(g_b.ok == 0 || (g_b.len == n && memcmp(g_b.buf, data, n) == 0),
                   "a damaged frame read as good with other bytes");
    }
    return 0;
}
