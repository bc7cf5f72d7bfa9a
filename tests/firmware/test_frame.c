/* firmware/frame: COBS + length + CRC framing, round trips and resynchronisation after a
 * corrupted frame, a lost byte, an extra byte and a cut connection. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "core/hash.h"
#include "core/rng.h"
#include "firmware/frame.h"

#define MAX_FRAMES 16

typedef struct got {
    int n_begun, n_ok, n_bad;
    uint8_t type[MAX_FRAMES];
    uint16_t len[MAX_FRAMES];
    uint8_t data[MAX_FRAMES][ARM_FRAME_MAX_PAYLOAD];
    size_t have;
    int refuse_type; /* begin returns false for this type */
} got_t;

static got_t g_got;
static uint8_t g_wire[4 * ARM_FRAME_ENCODED_MAX(ARM_FRAME_MAX_PAYLOAD)];
static uint8_t g_payload[ARM_FRAME_MAX_PAYLOAD];

static bool on_begin(void *u, uint8_t type, uint16_t len) {
    got_t *g = u;
    if (type == g->refuse_type) return false;
    g->type[g->n_ok] = type;
    g->len[g->n_ok] = len;
    g->have = 0;
    g->n_begun++;
    return true;
}
static void on_data(void *u, uint8_t b) {
    got_t *g = u;
    g->data[g->n_ok][g->have++] = b;
}
static void on_end(void *u, bool ok) {
    got_t *g = u;
    if (ok) {
        assert_int_equal(g->have, g->len[g->n_ok]);
        g->n_ok++;
    } else {
        g->n_bad++;
    }
}

static arm_frame_rx_t g_rx;

static void rx_start(void) {
    memset(&g_got, 0, sizeof g_got);
    arm_frame_sink_t s = { on_begin, on_data, on_end, &g_got };
    arm_frame_rx_init(&g_rx, &s);
}

static void push(const uint8_t *b, size_t n) {
    for (size_t i = 0; i < n; i++) arm_frame_rx_push(&g_rx, b[i]);
}

static void test_crc_is_arm_crc32_and_incremental(void **st) {
    (void)st;
    const uint8_t *s = (const uint8_t *)"123456789";
    assert_true(arm_frame_crc32(0, s, 9) == 0xCBF43926u);
    assert_true(arm_frame_crc32(0, s, 9) == arm_crc32(s, 9));
    assert_true(arm_frame_crc32(arm_frame_crc32(0, s, 4), s + 4, 5) == 0xCBF43926u);
}

/* Payloads of every size class (zeros, 0xFF runs, 254-byte blocks, a whole PLAN). */
static void test_round_trip_of_seeded_payloads(void **st) {
    (void)st;
    static const size_t sizes[] = {
        0, 1, 2, 253, 254, 255, 508, 1000, 18345, ARM_FRAME_MAX_PAYLOAD
    };
    arm_rng_t g;
    arm_rng_init(&g, 7);
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        const size_t n = sizes[s];
        for (size_t i = 0; i < n; i++) {
            uint32_t r = arm_rng_uniform_int(&g, 4);
            g_payload[i] = r == 0 ? 0 : r == 1 ? 0xFF : (uint8_t)arm_rng_next(&g);
        }
        size_t w = arm_frame_encode(ARM_FRAME_PLAN, g_payload, n, g_wire, sizeof g_wire);
        assert_true(w > n && w <= ARM_FRAME_ENCODED_MAX(n));
        assert_int_equal(g_wire[0], 0);
        assert_int_equal(g_wire[w - 1], 0);
        for (size_t i = 1; i + 1 < w; i++) assert_true(g_wire[i] != 0); /* COBS: no zero inside */
        rx_start();
        push(g_wire, w);
        assert_int_equal(g_got.n_ok, 1);
        assert_int_equal(g_got.n_bad, 0);
        assert_int_equal(g_got.len[0], n);
        assert_memory_equal(g_got.data[0], g_payload, n);
        assert_int_equal(g_rx.stats.frames_ok, 1);
    }
    assert_int_equal(
        arm_frame_encode(1, g_payload, ARM_FRAME_MAX_PAYLOAD + 1, g_wire, sizeof g_wire), 0);
    assert_int_equal(arm_frame_encode(1, g_payload, 10, g_wire, 16), 0);
}

/* Three frames, the middle one damaged as given; the first and the last always arrive. */
static void three_frames(void (*damage)(uint8_t *wire, size_t *len), uint32_t want_crc,
                         uint32_t want_format) {
    uint8_t a[40], b[300], c[5];
    memset(a, 0x11, sizeof a);
    for (size_t i = 0; i < sizeof b; i++) b[i] = (uint8_t)i;
    memset(c, 0, sizeof c);
    size_t w = arm_frame_encode(ARM_FRAME_STATE, a, sizeof a, g_wire, sizeof g_wire);
    size_t wb = arm_frame_encode(ARM_FRAME_PLAN, b, sizeof b, g_wire + w, sizeof g_wire - w);
    damage(g_wire + w, &wb);
    w += wb;
    w += arm_frame_encode(ARM_FRAME_CMD, c, sizeof c, g_wire + w, sizeof g_wire - w);
    rx_start();
    push(g_wire, w);
    assert_int_equal(g_got.n_ok, 2);
    assert_int_equal(g_got.type[0], ARM_FRAME_STATE);
    assert_int_equal(g_got.type[1], ARM_FRAME_CMD);
    assert_memory_equal(g_got.data[1], c, sizeof c);
    assert_int_equal(g_rx.stats.crc_errors, want_crc);
    assert_int_equal(g_rx.stats.format_errors, want_format);
}

static void flip_payload_byte(uint8_t *w, size_t *n) {
    (void)n;
    w[100] ^= 0x40;
}
static void lose_a_byte(uint8_t *w, size_t *n) {
    memmove(w + 50, w + 51, *n - 51);
    (*n)--;
}
static void add_a_byte(uint8_t *w, size_t *n) {
    memmove(w + 61, w + 60, *n - 60);
    w[60] = 0x33;
    (*n)++;
}
static void cut_short(uint8_t *w, size_t *n) {
    *n = 120;
    w[119] = 0;
} /* a zero mid-frame */

static void test_a_corrupted_frame_is_rejected_and_the_next_is_read(void **st) {
    (void)st;
    three_frames(flip_payload_byte, 1, 0);
    assert_true(g_got.n_bad == 1); /* the sink was told */
}

static void test_a_lost_byte_costs_one_frame(void **st) {
    (void)st;
    three_frames(lose_a_byte, 0, 1); /* the length field and the size disagree */
}

static void test_an_extra_byte_costs_one_frame(void **st) {
    (void)st;
    three_frames(add_a_byte, 0, 1);
}

/* A half-sent frame, then a new connection (a restarted bridge starts with a zero). */
static void test_a_cut_connection_resynchronises(void **st) {
    (void)st;
    three_frames(cut_short, 0, 1);
}

static void test_a_frame_refused_by_the_sink_is_counted(void **st) {
    (void)st;
    rx_start();
    g_got.refuse_type = 9;
    size_t w = arm_frame_encode(9, g_payload, 10, g_wire, sizeof g_wire);
    w += arm_frame_encode(ARM_FRAME_CMD, g_payload, 3, g_wire + w, sizeof g_wire - w);
    push(g_wire, w);
    assert_int_equal(g_got.n_ok, 1);
    assert_int_equal(g_rx.stats.format_errors, 1);
    assert_int_equal(g_got.n_bad, 0); /* never begun, never ended */
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_is_arm_crc32_and_incremental),
        cmocka_unit_test(test_round_trip_of_seeded_payloads),
        cmocka_unit_test(test_a_corrupted_frame_is_rejected_and_the_next_is_read),
        cmocka_unit_test(test_a_lost_byte_costs_one_frame),
        cmocka_unit_test(test_an_extra_byte_costs_one_frame),
        cmocka_unit_test(test_a_cut_connection_resynchronises),
        cmocka_unit_test(test_a_frame_refused_by_the_sink_is_counted),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
