/*
 * ARMCHAIR serial framing (see frame.h).
 */
#include "firmware/frame.h"

#include <string.h>

uint32_t arm_frame_crc32(uint32_t crc, const uint8_t *buf, size_t len) {
    /* Reflected polynomial 0xEDB88320, one nibble at a time (as arm_crc32). */
    static const uint32_t nib[16] = {
        0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
        0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
        0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
    };
    crc = ~crc;
    for (size_t i = 0; i < len; i++) {
        crc ^= buf[i];
        crc = (crc >> 4) ^ nib[crc & 0xFu];
        crc = (crc >> 4) ^ nib[crc & 0xFu];
    }
    return ~crc;
}

static void reset(arm_frame_rx_t *r) {
    r->code = 0;
    r->left = 0;
    r->have_block = false;
    r->begun = false;
    r->dropping = false;
    r->n = 0;
    r->type = 0;
    r->len = 0;
    r->crc = 0;
    r->crc_rx = 0;
}

void arm_frame_rx_init(arm_frame_rx_t *r, const arm_frame_sink_t *sink) {
    memset(r, 0, sizeof *r);
    if (sink) r->sink = *sink;
    reset(r);
}

static void drop(arm_frame_rx_t *r) {
    if (r->begun && r->sink.end) r->sink.end(r->sink.user, false);
    r->begun = false;
    r->dropping = true;
}

/* One decoded byte of the frame's block. */
static void decoded(arm_frame_rx_t *r, uint8_t b) {
    const uint32_t k = r->n++;
    if (k < 3) {
        r->crc = arm_frame_crc32(r->crc, &b, 1);
        if (k == 0)
            r->type = b;
        else
            r->len = (uint16_t)(r->len << 8 | b);
        if (k == 2) {
            bool ok = r->len <= ARM_FRAME_MAX_PAYLOAD &&
                      (!r->sink.begin || r->sink.begin(r->sink.user, r->type, r->len));
            if (!ok) {
                r->stats.format_errors++;
                drop(r);
                return;
            }
            r->begun = true;
        }
        return;
    }
    if (k < 3u + r->len) {
        r->crc = arm_frame_crc32(r->crc, &b, 1);
        if (r->sink.data) r->sink.data(r->sink.user, b);
        return;
    }
    if (k < 3u + r->len + 4u) {
        r->crc_rx = r->crc_rx << 8 | b;
        return;
    }
    r->stats.format_errors++; /* longer than its length says */
    drop(r);
}

static void frame_end(arm_frame_rx_t *r) {
    if (r->dropping || (!r->have_block && r->n == 0)) {
        reset(r); /* the end of a dropped frame, or an empty one (a separator) */
        return;
    }
    const bool complete = r->left == 0 && r->begun && r->n == 3u + r->len + 4u;
    if (!complete) {
        r->stats.format_errors++;
        drop(r);
    } else if (r->crc != r->crc_rx) {
        r->stats.crc_errors++;
        drop(r);
    } else {
        r->stats.frames_ok++;
        if (r->sink.end) r->sink.end(r->sink.user, true);
    }
    reset(r);
}

void arm_frame_rx_push(arm_frame_rx_t *r, uint8_t byte) {
    r->stats.bytes++;
    if (byte == 0) {
        frame_end(r);
        return;
    }
    if (r->dropping) return;
    if (r->left == 0) { /* a code byte: the previous block's implied zero comes first */
        if (r->have_block && r->code != 0xFF) {
            decoded(r, 0);
            if (r->dropping) return;
        }
        r->code = byte;
        r->left = (uint8_t)(byte - 1);
        r->have_block = true;
        return;
    }
    r->left--;
    decoded(r, byte);
}

/* COBS writer over out[0..cap). */
typedef struct cobs_out {
    uint8_t *out;
    size_t cap, pos, code_at;
    uint8_t code;
} cobs_out_t;

static void cobs_put(cobs_out_t *w, uint8_t b) {
    if (b != 0) {
        w->out[w->pos++] = b;
        w->code++;
    }
    if (b == 0 || w->code == 0xFF) {
        w->out[w->code_at] = w->code;
        w->code_at = w->pos++;
        w->code = 1;
    }
}

size_t arm_frame_encode(uint8_t type, const uint8_t *payload, size_t len, uint8_t *out,
                        size_t cap) {
    if (len > ARM_FRAME_MAX_PAYLOAD || !out || cap < ARM_FRAME_ENCODED_MAX(len) ||
        (len > 0 && !payload))
        return 0;
    uint8_t head[3] = { type, (uint8_t)(len >> 8), (uint8_t)len };
    uint32_t crc = arm_frame_crc32(0, head, 3);
    crc = arm_frame_crc32(crc, payload, len);
    const uint8_t tail[4] = { (uint8_t)(crc >> 24), (uint8_t)(crc >> 16), (uint8_t)(crc >> 8),
                              (uint8_t)crc };
    out[0] = 0;
    cobs_out_t w = { out, cap, 2, 1, 1 };
    for (int i = 0; i < 3; i++) cobs_put(&w, head[i]);
    for (size_t i = 0; i < len; i++) cobs_put(&w, payload[i]);
    for (int i = 0; i < 4; i++) cobs_put(&w, tail[i]);
    out[w.code_at] = w.code;
    out[w.pos++] = 0;
    return w.pos;
}
