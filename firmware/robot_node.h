/*
 * ARMCHAIR robot firmware: the LCM side of one robot (what armchair-robot runs).
 *
 * The node logic is firmware/fw_node.h's (transport-free, the same code as the Cortex-M4
 * image's); this module puts it on LCM: it subscribes PLAN and ROBOT_STATE_<id>, hands the
 * received bytes to the core (no pointer into an LCM buffer survives a handler), publishes
 * the core's ROBOT_CMD_<id> bytes with lcm_publish (no allocation per message), and turns
 * the core's rejection events into log lines on stderr, at most one per
 * ARM_NODE_LOG_INTERVAL_MS with a count of the suppressed lines.
 *
 * The rules (one command per state of this robot with its utime and mission id; missions
 * switched only by a mission's first state; a pending plan of a mission not started yet;
 * repeats answered with the same bytes; states out of context not answered; invalid states
 * answered braking) are fw_node.h's and docs/FIRMWARE.md's.
 *
 * Authentication (n->auth, msg/msg_auth.h; armchair-robot --key; docs/SECURITY.md) is this
 * wrapper's, not the core's: every PLAN and ROBOT_STATE_<id> is verified before the core
 * sees it (a missing or bad MAC, a sender that is not the channel's, a replayed or stale
 * counter: refused, counted in auth_refused and in the controller's rejections, logged,
 * never used, never answered), the core gets the message without its trailer (so the sim's
 * repeat, which carries a new counter, is still a repeat), and every command published (a
 * repeat too) is signed. The MCU image runs the core alone: there the bridge is the trusted
 * boundary (docs/SECURITY.md "The microcontroller").
 *
 * Footprint: sizeof(arm_node_t) ~ 7 KiB (the core keeps only this robot's plan row).
 * Not thread-safe: one thread runs lcm_handle for the node.
 */
#ifndef ARM_FIRMWARE_ROBOT_NODE_H
#define ARM_FIRMWARE_ROBOT_NODE_H

#include <stdio.h>
#include <lcm/lcm.h>

#include "armchair_plan_t.h"
#include "firmware/fw_node.h"
#include "lcm_types/channels.h"
#include "msg/msg_auth.h"

#define ARM_NODE_LOG_INTERVAL_MS 1000 /* at most one rejection line per interval */
#define ARM_NODE_QUEUE           1000 /* subscription queue capacity, messages */
#define ARM_NODE_OUT_BUF_LEN     (ARM_FW_CMD_BUF_LEN + ARM_AUTH_TRAILER_BYTES) /* a signed command */

typedef arm_fw_stats_t arm_node_stats_t;

typedef struct arm_node {
    arm_fw_node_t core; /* the node logic: controller, plan row, command */
    lcm_t *lcm;         /* borrowed; NULL: encode only (tests) */
    int robot_id;
    char chan_state[ARM_CHAN_LEN];
    char chan_cmd[ARM_CHAN_LEN];
    lcm_subscription_t *sub_plan;
    lcm_subscription_t *sub_state;
    FILE *log;            /* rejection log (stderr); NULL: silent */
    arm_msg_auth_t *auth; /* borrowed: verify first, sign commands; NULL: neither */
    int64_t auth_refused; /* messages refused by authentication, never used */
    uint8_t out_buf[ARM_NODE_OUT_BUF_LEN]; /* the command as published (signed) */
    int64_t log_last_ms;
    int64_t log_suppressed;
} arm_node_t;

/* Initialise n for robot robot_id with controller settings s (NULL: defaults) and, when
 * lcm is not NULL, subscribe PLAN and ROBOT_STATE_<id> on it. ARM_OK, ARM_ERR_INVALID,
 * ARM_ERR_RANGE (id, settings), ARM_ERR_IO (subscription failed; n is cleaned up). */
int arm_node_init(arm_node_t *n, lcm_t *lcm, int robot_id, const arm_ctrl_settings_t *s);

/* Unsubscribe (NULL-safe, idempotent). The lcm_t stays the caller's. */
void arm_node_cleanup(arm_node_t *n);

/* The handlers' bodies, callable without LCM: data[0..len) is one encoded message.
 * on_plan: ARM_OK (applied or kept pending) or the rejection's code; both give
 * ARM_ERR_CHECKSUM for a message refused by authentication (n->auth). A plan applied after
 * a state of its own step was answered acts at once (arm_fw_plan_end, fw_node.h): the
 * latest state is answered again on the new plan, one more ROBOT_CMD with that state's
 * utime (stats.cmds and stats.plan_cmds; ARM_ERR_IO when publishing it failed). In
 * lockstep the plan precedes its step's states: nothing extra is sent.
 * on_state: ARM_OK when a command was published (n->core.cmd, .cmd_msg, .cmd_buf hold it),
 * ARM_ERR_FORMAT (undecodable) / ARM_ERR_MISMATCH (other robot) when there is no answer,
 * ARM_ERR_INVALID when the state was invalid (answered with a zero braking command),
 * ARM_ERR_IO when publishing failed. */
int arm_node_on_plan_bytes(arm_node_t *n, const void *data, size_t len);
int arm_node_on_state_bytes(arm_node_t *n, const void *data, size_t len);

/* One summary line of the counters. */
void arm_node_print_stats(const arm_node_t *n, FILE *f);

#endif /* ARM_FIRMWARE_ROBOT_NODE_H */
