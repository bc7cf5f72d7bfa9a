/*
 * ARMCHAIR robot firmware on a Cortex-M4F (docs/FIRMWARE.md "Target build"): the node logic
 * of firmware/fw_node.h behind the serial framing of firmware/frame.h, polled from one loop.
 *
 * Frames in: CONFIG (robot id and settings: (re)initialises the node unless equal to the
 * current one), PLAN (streamed into the row decoder, applied only when the frame's CRC is
 * right), STATE (answered by one CMD frame), STATS_REQ (answered by STATS). A frame that
 * fails its length or CRC is dropped and counted, and counts as a rejected message
 * (rejected_msgs of the next commands); a PLAN so lost is never applied and the watchdog
 * brakes as on a stale plan. Until the first CONFIG nothing is answered.
 *
 * Timing: SysTick (processor clock) around the control step (arm_fw_on_state_bytes) and
 * the plan decode (the payload fed in chunks, then the end); a calibration loop of known
 * instruction count converts ticks into instructions (QEMU -icount: the virtual clock
 * counts instructions).
 */
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "firmware/frame.h"
#include "firmware/fw_node.h"
#include "firmware/m4/board.h"
#include "firmware/m4/uart.h"
#include "firmware/pil_wire.h"

#define M4_CHUNK         256    /* plan bytes fed to the decoder at a time */
#define M4_SMALL_BUF     128    /* STATE and CONFIG payloads */
#define M4_CALIB_LOOPS   10000u /* iterations of the calibration loop (2 instructions each) */
#define M4_TIMER_SAMPLES 1024u  /* empty intervals timed for the timer's own cost */

extern uint32_t __stack_bottom[], __stack_top[]; /* firmware/m4/m4.ld */

typedef struct m4_app {
    arm_fw_node_t node;
    arm_frame_rx_t rx;
    bool configured;
    int robot_id;
    arm_ctrl_settings_t set;
    uint8_t type; /* of the frame being received */
    uint8_t small[M4_SMALL_BUF];
    uint16_t small_len;
    uint8_t chunk[M4_CHUNK];
    uint16_t chunk_len;
    uint32_t plan_ticks; /* of the plan being decoded */
    uint8_t out[ARM_FRAME_ENCODED_MAX(ARM_PIL_STATS_BYTES)];
    int64_t st[ARM_PIL_STATS_N];
} m4_app_t;

static inline uint32_t ticks_now(void) {
    return ARM_M4_SYST_CVR;
}
static inline uint32_t ticks_since(uint32_t t0) {
    return (t0 - ARM_M4_SYST_CVR) & 0xFFFFFFu;
}

static void timer_init(m4_app_t *a) {
    ARM_M4_SYST_RVR = 0xFFFFFFu;
    ARM_M4_SYST_CVR = 0;
    ARM_M4_SYST_CSR = 0x5u; /* enabled, processor clock, no interrupt */
    uint32_t n = M4_CALIB_LOOPS;
    const uint32_t t0 = ticks_now();
    __asm volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
    a->st[ARM_PIL_ST_CALIB_TICKS] = ticks_since(t0);
    a->st[ARM_PIL_ST_CALIB_INSNS] = 2 * (int64_t)M4_CALIB_LOOPS;
    int64_t empty = 0;
    for (uint32_t k = 0; k < M4_TIMER_SAMPLES; k++) {
        const uint32_t t = ticks_now();
        empty += ticks_since(t);
    }
    a->st[ARM_PIL_ST_TIMER_TICKS] = empty; /* over M4_TIMER_SAMPLES intervals */
}

static void send(m4_app_t *a, uint8_t type, const uint8_t *p, size_t n) {
    size_t w = arm_frame_encode(type, p, n, a->out, sizeof a->out);
    if (w > 0) arm_m4_uart_write(a->out, w);
}

static uint32_t stack_used(void) {
    const uint32_t *p = __stack_bottom;
    while (p < __stack_top && *p == ARM_M4_STACK_PAINT) p++;
    return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

static void send_stats(m4_app_t *a) {
    int64_t *v = a->st;
    const arm_fw_stats_t *s = &a->node.stats;
    v[ARM_PIL_ST_VERSION] = 1;
    v[ARM_PIL_ST_ROBOT_ID] = a->configured ? a->robot_id : 0;
    v[ARM_PIL_ST_FRAMES_OK] = a->rx.stats.frames_ok;
    v[ARM_PIL_ST_CRC_ERRORS] = a->rx.stats.crc_errors;
    v[ARM_PIL_ST_FORMAT_ERRORS] = a->rx.stats.format_errors;
    v[ARM_PIL_ST_PLANS] = s->plans;
    v[ARM_PIL_ST_PLANS_APPLIED] = s->plans_applied;
    v[ARM_PIL_ST_PLANS_REJECTED] = s->plans_rejected;
    v[ARM_PIL_ST_STATES] = s->states;
    v[ARM_PIL_ST_CMDS] = s->cmds;
    v[ARM_PIL_ST_GARBAGE] = s->garbage;
    v[ARM_PIL_ST_STATES_REJECTED] = s->states_rejected;
    v[ARM_PIL_ST_REPEATS] = s->repeats;
    v[ARM_PIL_ST_REJECTED_TOTAL] = a->node.ctrl.rejected_total;
    v[ARM_PIL_ST_NODE_BYTES] = (int64_t)sizeof a->node;
    v[ARM_PIL_ST_STACK_USED] = stack_used();
    uint8_t p[ARM_PIL_STATS_BYTES];
    if (arm_pil_stats_encode(p, sizeof p, v) == ARM_PIL_STATS_BYTES)
        send(a, ARM_FRAME_STATS, p, sizeof p);
}

static void on_config(m4_app_t *a) {
    int id;
    arm_ctrl_settings_t s;
    if (arm_pil_config_decode(a->small, a->small_len, &id, &s) < 0) return;
    if (a->configured && id == a->robot_id && memcmp(&s, &a->set, sizeof s) == 0) {
        send_stats(a); /* the same configuration (a restarted bridge): keep going */
        return;
    }
    if (arm_fw_init(&a->node, id, &s) != ARM_OK) {
        a->configured = false;
        send_stats(a);
        return;
    }
    a->configured = true;
    a->robot_id = id;
    a->set = s;
    a->st[ARM_PIL_ST_CONFIGS]++;
    send_stats(a);
}

static void plan_flush(m4_app_t *a) {
    if (a->chunk_len == 0) return;
    const uint32_t t0 = ticks_now();
    arm_fw_plan_feed(&a->node, a->chunk, a->chunk_len);
    a->plan_ticks += ticks_since(t0);
    a->chunk_len = 0;
}

static bool on_begin(void *user, uint8_t type, uint16_t len) {
    m4_app_t *a = user;
    a->type = type;
    a->small_len = 0;
    a->chunk_len = 0;
    a->plan_ticks = 0;
    switch (type) {
    case ARM_FRAME_PLAN:
        if (a->configured) arm_fw_plan_begin(&a->node);
        return true;
    case ARM_FRAME_STATE:
    case ARM_FRAME_CONFIG: return len <= M4_SMALL_BUF;
    case ARM_FRAME_STATS_REQ: return true;
    default: return false; /* counted by the receiver */
    }
}

static void on_data(void *user, uint8_t b) {
    m4_app_t *a = user;
    if (a->type == ARM_FRAME_PLAN) {
        if (!a->configured) return;
        a->chunk[a->chunk_len++] = b;
        if (a->chunk_len == M4_CHUNK) plan_flush(a);
    } else if (a->small_len < M4_SMALL_BUF) {
        a->small[a->small_len++] = b;
    }
}

static void on_end(void *user, bool ok) {
    m4_app_t *a = user;
    if (!ok)
        return; /* a frame lost on the wire (counted in main): its PLAN is never applied,
                 * the next begin starts the decoder afresh */
    switch (a->type) {
    case ARM_FRAME_PLAN: {
        if (!a->configured) return;
        plan_flush(a);
        const uint32_t t0 = ticks_now();
        (void)arm_fw_plan_end(&a->node);
        a->plan_ticks += ticks_since(t0);
        if (a->node.plan_cmd) { /* act at once: the latest state answered on the new plan */
            send(a, ARM_FRAME_CMD, a->node.cmd_buf, (size_t)a->node.cmd_len);
            a->node.stats.cmds++;
            a->node.stats.plan_cmds++;
        }
        a->st[ARM_PIL_ST_PLAN_COUNT]++;
        a->st[ARM_PIL_ST_PLAN_TICKS] += a->plan_ticks;
        if (a->plan_ticks > a->st[ARM_PIL_ST_PLAN_TICKS_MAX])
            a->st[ARM_PIL_ST_PLAN_TICKS_MAX] = a->plan_ticks;
        return;
    }
    case ARM_FRAME_STATE: {
        if (!a->configured) return;
        const uint32_t t0 = ticks_now();
        const int rc = arm_fw_on_state_bytes(&a->node, a->small, a->small_len);
        const uint32_t dt = ticks_since(t0);
        a->st[ARM_PIL_ST_STEP_COUNT]++;
        a->st[ARM_PIL_ST_STEP_TICKS] += dt;
        if (dt > a->st[ARM_PIL_ST_STEP_TICKS_MAX]) a->st[ARM_PIL_ST_STEP_TICKS_MAX] = dt;
        if (rc == ARM_OK || rc == ARM_ERR_INVALID) {
            send(a, ARM_FRAME_CMD, a->node.cmd_buf, (size_t)a->node.cmd_len);
            a->node.stats.cmds++;
        }
        return;
    }
    case ARM_FRAME_CONFIG: on_config(a); return;
    case ARM_FRAME_STATS_REQ: send_stats(a); return;
    default: return;
    }
}

int main(void) {
    static m4_app_t app; /* the whole state of the firmware, in .bss */
    m4_app_t *a = &app;
    arm_m4_uart_init();
    timer_init(a);
    const arm_frame_sink_t sink = { on_begin, on_data, on_end, a };
    arm_frame_rx_init(&a->rx, &sink);
    uint32_t wire_errors = 0; /* frames lost on the wire, already counted */
    for (;;) {
        const int c = arm_m4_uart_getc();
        if (c < 0) continue;
        arm_frame_rx_push(&a->rx, (uint8_t)c);
        /* every frame the receiver rejects is a rejected message (rejected_msgs) */
        while (a->configured && wire_errors < a->rx.stats.crc_errors + a->rx.stats.format_errors) {
            arm_ctrl_count_rejection(&a->node.ctrl, ARM_ERR_CHECKSUM);
            wire_errors++;
        }
    }
}
