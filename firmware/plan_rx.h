/*
 * ARMCHAIR robot firmware: a streaming decoder of the PLAN wire format that keeps only this
 * robot's row (what lets the node fit a microcontroller: ~2 KiB instead of the ~18 KiB
 * message, docs/FIRMWARE.md "Target build").
 *
 * The bytes of one encoded armchair_plan_t (lcm-gen's layout: the 8-byte fingerprint, then
 * the fields in .lcm order, big-endian, fixed arrays) are fed in pieces of any size. Each
 * element is decoded with lcm_coretypes.h's primitives as soon as its bytes are in; the
 * fingerprint is lcm-gen's (__armchair_plan_t_get_hash). Of the arrays only row
 * robot_id - 1 of robot_x / robot_u is stored; every other value is checked on the fly and
 * dropped. arm_plan_rx_end then answers exactly as armchair_plan_t_decode followed by
 * arm_plan_from_lcm(msg, 0, ...) (msg/msg_convert.h, i.e. arm_check_plan_msg) would, with the
 * same codes in the same precedence (tests/firmware/test_plan_rx.c compares them on valid
 * and corrupted plans):
 *   ARM_ERR_FORMAT    fewer bytes than the encoding, or a wrong fingerprint (undecodable)
 *   ARM_ERR_CAPACITY  n_robots outside 1..9, horizon, n_pred or n_targets outside the
 *                     capacities
 *   ARM_ERR_RANGE     step, utime, status, guarantee or pred_truncated out of range (then, after the
 *                     value checks, a target_agent / target_step out of range, or
 *                     rejected_msgs < 0)
 *   ARM_ERR_INVALID   a robot state / input (rows < n_robots, states 0..N, inputs 0..N-1)
 *                     or human prediction (l < n_pred) not finite or beyond
 *                     ARM_CHECK_MAX_ABS
 * Bytes beyond the encoding are ignored (as lcm's decoder ignores them).
 *
 * Memory: the struct is ~2.1 KiB, caller-owned; nothing is allocated; no stdio.
 * Thread-safety: one decoder per thread.
 */
#ifndef ARM_FIRMWARE_PLAN_RX_H
#define ARM_FIRMWARE_PLAN_RX_H

#include <stddef.h>
#include <stdint.h>

#include "core/arm_common.h"
#include "firmware/controller.h"

/* Bytes of an encoded armchair_plan_t (every array is fixed: the size is constant). */
#define ARM_PLAN_WIRE_BYTES 18346

/* One robot's row of a plan and the header fields the firmware uses. */
typedef struct arm_plan_row {
    arm_ctrl_traj_t traj; /* t0_us, mission_id, step, horizon, status, x, u of the row */
    int n_robots;         /* of the plan (the row exists only if robot_id <= n_robots) */
    int guarantee;        /* arm_plan_guarantee_t of the plan (core/team.h) */
} arm_plan_row_t;

typedef struct arm_plan_rx {
    int robot_id;    /* 1..ARM_MAX_ROBOTS: the row kept */
    uint32_t pos;    /* bytes of the encoding consumed so far */
    uint32_t fed;    /* bytes fed, trailing ones included */
    uint8_t elem[8]; /* bytes of the element being assembled */
    int field, index, elem_len, elem_have;
    /* header fields as decoded (validity is judged at the end) */
    int32_t n_robots, horizon, n_pred, n_targets, status, step, rejected;
    int8_t truncated, guarantee;
    int64_t utime;
    bool bad_hash, bad_value, bad_target;
    arm_plan_row_t row; /* this robot's row, valid after arm_plan_rx_end == ARM_OK */
} arm_plan_rx_t;

/* Start decoding one message for robot robot_id (ARM_ERR_RANGE outside 1..9). */
int arm_plan_rx_begin(arm_plan_rx_t *d, int robot_id);

/* Feed the next len bytes of the message. */
void arm_plan_rx_feed(arm_plan_rx_t *d, const uint8_t *data, size_t len);

/* End of the message: ARM_OK (d->row holds the row and the header) or a code above. */
int arm_plan_rx_end(arm_plan_rx_t *d);

#endif /* ARM_FIRMWARE_PLAN_RX_H */
