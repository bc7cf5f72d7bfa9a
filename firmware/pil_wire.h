/*
 * ARMCHAIR processor-in-the-loop: the payloads of the CONFIG and STATS frames
 * (firmware/frame.h), shared by the M4 firmware and the host bridge. Big-endian, encoded with
 * lcm_coretypes.h's primitives (as LCM's own fields).
 *
 * CONFIG (host -> MCU, ARM_PIL_CONFIG_BYTES): robot id (int32), then the controller settings
 * (firmware/controller.h) kp, kd, a_max, v_max (double), watchdog_us (int64), sample_period,
 * cmd_period, stop_speed, max_abs_value (double). The bridge sends it at start and once a
 * second; a CONFIG equal to the current one changes nothing (a restarted bridge does not
 * restart the controller), another one re-initialises the node.
 *
 * STATS (MCU -> host): ARM_PIL_STATS_N int64 values, indexed by arm_pil_stat_t.
 */
#ifndef ARM_FIRMWARE_PIL_WIRE_H
#define ARM_FIRMWARE_PIL_WIRE_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/controller.h"

#define ARM_PIL_CONFIG_BYTES (4 + 9 * 8)

typedef enum arm_pil_stat {
    ARM_PIL_ST_VERSION = 0,   /* 1 */
    ARM_PIL_ST_ROBOT_ID,      /* 0 until configured */
    ARM_PIL_ST_FRAMES_OK,     /* frames received whole */
    ARM_PIL_ST_CRC_ERRORS,    /* frames with a wrong CRC */
    ARM_PIL_ST_FORMAT_ERRORS, /* cut, lengthened or unknown frames */
    ARM_PIL_ST_PLANS,         /* PLAN messages decoded (fw stats) */
    ARM_PIL_ST_PLANS_APPLIED,
    ARM_PIL_ST_PLANS_REJECTED,
    ARM_PIL_ST_STATES,
    ARM_PIL_ST_CMDS,
    ARM_PIL_ST_GARBAGE,
    ARM_PIL_ST_STATES_REJECTED,
    ARM_PIL_ST_REPEATS,
    ARM_PIL_ST_REJECTED_TOTAL, /* the controller's lifetime count (rejected_msgs) */
    ARM_PIL_ST_NODE_BYTES,     /* sizeof(arm_fw_node_t) */
    ARM_PIL_ST_STACK_USED,     /* bytes of the stack ever written (painted at reset) */
    ARM_PIL_ST_CALIB_TICKS,    /* SysTick ticks of the calibration loop */
    ARM_PIL_ST_CALIB_INSNS,    /* its instructions */
    ARM_PIL_ST_STEP_COUNT,     /* control steps timed (ROBOT_STATE -> ROBOT_CMD) */
    ARM_PIL_ST_STEP_TICKS,     /* their SysTick ticks, summed */
    ARM_PIL_ST_STEP_TICKS_MAX,
    ARM_PIL_ST_PLAN_COUNT, /* plan decodes timed (payload bytes + end) */
    ARM_PIL_ST_PLAN_TICKS,
    ARM_PIL_ST_PLAN_TICKS_MAX,
    ARM_PIL_ST_TIMER_TICKS, /* ticks of an empty timed interval (subtracted above) */
    ARM_PIL_ST_CONFIGS,     /* CONFIG frames that (re)initialised the node */
    ARM_PIL_STATS_N
} arm_pil_stat_t;

#define ARM_PIL_STATS_BYTES (ARM_PIL_STATS_N * 8)

/* CONFIG payload <-> robot id and settings. encode returns the bytes written or -1. */
int arm_pil_config_encode(uint8_t *buf, size_t cap, int robot_id, const arm_ctrl_settings_t *s);
int arm_pil_config_decode(const uint8_t *buf, size_t len, int *robot_id, arm_ctrl_settings_t *s);

int arm_pil_stats_encode(uint8_t *buf, size_t cap, const int64_t v[ARM_PIL_STATS_N]);
int arm_pil_stats_decode(const uint8_t *buf, size_t len, int64_t v[ARM_PIL_STATS_N]);

/* Names of the stats (for the bridge's report), NULL outside the enum. */
const char *arm_pil_stat_name(int i);

#endif /* ARM_FIRMWARE_PIL_WIRE_H */
