/*
 * ARMCHAIR serial framing: LCM message bytes over a UART (processor-in-the-loop,
 * docs/FIRMWARE.md "Framing"). Used on both ends: the Cortex-M4 firmware (firmware/m4/)
 * and the host bridge (armchair-pil-bridge, pil/bridge.c).
 *
 * A frame is the block
 *     type (1 byte) | length n (2 bytes, big-endian) | payload (n bytes) | CRC-32 (4, BE)
 * where the CRC (IEEE, zlib's, over type, length and payload) is that of core/policy_table.h's
 * arm_crc32, COBS-encoded (no zero byte inside) and followed by one zero byte. The sender
 * also puts a zero byte before each frame. A receiver therefore resynchronises at the next
 * zero byte whatever happened before it: a corrupted, cut or lengthened frame (a lost or an
 * extra byte) is rejected and counted, and the frame after it is read normally; a new
 * connection (a restarted bridge) starts with a zero byte and ends any half-received frame.
 *
 * The receiver is streaming: it hands the payload to a sink byte by byte as it arrives
 * (the firmware decodes an 18 KiB PLAN without buffering it) and says at the end whether
 * the frame was good; a sink must not act on a payload before the end says so.
 *
 * Memory: caller-owned structs, no allocation, no stdio. Thread-safety: one per thread.
 */
#ifndef ARM_FIRMWARE_FRAME_H
#define ARM_FIRMWARE_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define ARM_FRAME_MAX_PAYLOAD 20000 /* bytes: a PLAN (18346) with room */
#define ARM_FRAME_OVERHEAD    7     /* type, length, CRC */
/* Bytes arm_frame_encode may write for a payload of n bytes (two zeros, COBS codes). */
#define ARM_FRAME_ENCODED_MAX(n) ((n) + ARM_FRAME_OVERHEAD + ((n) + ARM_FRAME_OVERHEAD) / 254 + 3)

/* Frame types. */
typedef enum arm_frame_type {
    ARM_FRAME_PLAN = 1,      /* host -> MCU: an encoded armchair_plan_t (PLAN) */
    ARM_FRAME_STATE = 2,     /* host -> MCU: an encoded armchair_robot_state_t */
    ARM_FRAME_CMD = 3,       /* MCU -> host: an encoded armchair_robot_cmd_t */
    ARM_FRAME_CONFIG = 4,    /* host -> MCU: robot id and controller settings (pil_wire.h) */
    ARM_FRAME_STATS_REQ = 5, /* host -> MCU: empty; answered by ARM_FRAME_STATS */
    ARM_FRAME_STATS = 6      /* MCU -> host: the firmware's counters and timings */
} arm_frame_type_t;

/* Receiver counters. */
typedef struct arm_frame_stats {
    uint32_t frames_ok;     /* delivered with end(ok = true) */
    uint32_t crc_errors;    /* whole frame, wrong CRC */
    uint32_t format_errors; /* length field and size disagree, too long, bad COBS */
    uint32_t bytes;         /* bytes pushed */
} arm_frame_stats_t;

/* Where a receiver delivers: begin when type and length are in (return false to ignore
 * the frame: counted as a format error), data for every payload byte, end once per begun
 * frame (ok: complete, the length and CRC right). */
typedef struct arm_frame_sink {
    bool (*begin)(void *user, uint8_t type, uint16_t len);
    void (*data)(void *user, uint8_t byte);
    void (*end)(void *user, bool ok);
    void *user;
} arm_frame_sink_t;

typedef struct arm_frame_rx {
    arm_frame_sink_t sink;
    uint8_t code;    /* COBS code of the current block */
    uint8_t left;    /* data bytes left in the block */
    bool have_block; /* a code byte has been read in this frame */
    bool begun;      /* sink.begin returned true for this frame */
    bool dropping;   /* bad frame: ignore bytes until the next zero */
    uint32_t n;      /* decoded bytes of this frame */
    uint8_t type;
    uint16_t len;
    uint32_t crc;    /* running CRC of type, length, payload */
    uint32_t crc_rx; /* the frame's CRC as received */
    arm_frame_stats_t stats;
} arm_frame_rx_t;

/* Incremental CRC-32 (IEEE): crc = arm_frame_crc32(0, a, n) equals arm_crc32(a, n), and
 * arm_frame_crc32(arm_frame_crc32(0, a, n), b, m) that of a followed by b. */
uint32_t arm_frame_crc32(uint32_t crc, const uint8_t *buf, size_t len);

void arm_frame_rx_init(arm_frame_rx_t *r, const arm_frame_sink_t *sink);

/* One received byte. */
void arm_frame_rx_push(arm_frame_rx_t *r, uint8_t byte);

/* Encode one frame into out[0..cap): returns the bytes written (a zero, the COBS block, a
 * zero), or 0 when len > ARM_FRAME_MAX_PAYLOAD or cap < ARM_FRAME_ENCODED_MAX(len). */
size_t arm_frame_encode(uint8_t type, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

#endif /* ARM_FIRMWARE_FRAME_H */
