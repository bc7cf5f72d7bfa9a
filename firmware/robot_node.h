/*
 * ARMCHAIR robot firmware: the LCM side of one robot (what armchair-robot runs).
 *
 * Subscribes PLAN and ROBOT_STATE_<id>; every message is decoded into the node's own
 * structs (no pointer into an LCM buffer survives a handler), checked, and passed to the
 * controller. Every ROBOT_STATE_<id> that decodes and names this robot is answered by
 * exactly one ROBOT_CMD_<id> with the same utime and mission id, encoded into the node's
 * fixed buffer and sent with lcm_publish (no allocation per message).
 *
 * Missions: only the sim's robot states switch missions, and only a mission's first state
 * (utime 0, step 0, substep 0) does: a state with a new mission id restarts the controller
 * (arm_ctrl_new_mission); without a mission yet (a restarted process) any valid state
 * starts one. Within a mission state times must increase and fall within the step they
 * name; other states are rejected and not answered. A plan of another mission than the
 * current one (the first plan of a mission arrives before its first robot state) is kept
 * in a single pending slot and applied when a state of that mission arrives; a pending plan
 * that is replaced or not adopted counts as rejected.
 *
 * A state equal byte for byte to the last one answered (the sim asking again after a lost
 * command) is answered with the same command bytes again, not recomputed (stats.repeats).
 * States are checked by arm_ctrl_check_state_msg and arm_check_robot_state_msg
 * (sim/fault_check.h: finite and not absurd, |x| <= 1e3, step and substep in range); an
 * invalid one is answered with zero acceleration, MODE_BRAKING, and nothing of it is used.
 * Rejections (undecodable bytes, a state for another robot, an invalid plan or state) are
 * counted in the controller (rejected_msgs of every command) and logged to stderr at most
 * once per ARM_NODE_LOG_INTERVAL_MS with a count of the suppressed lines.
 *
 * Footprint: sizeof(arm_node_t) ~ 60 KiB (a decoded plan, two converted plans); keep it in
 * static storage. Not thread-safe: one thread runs lcm_handle for the node.
 */
#ifndef ARM_FIRMWARE_ROBOT_NODE_H
#define ARM_FIRMWARE_ROBOT_NODE_H

#include <stdio.h>
#include <lcm/lcm.h>

#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "core/team.h"
#include "firmware/controller.h"
#include "lcm_types/channels.h"

#define ARM_NODE_CMD_BUF_LEN 256      /* >= armchair_robot_cmd_t_encoded_size (64 bytes) */
#define ARM_NODE_LOG_INTERVAL_MS 1000 /* at most one rejection line per interval */
#define ARM_NODE_QUEUE 1000           /* subscription queue capacity, messages */
#define ARM_NODE_STATE_BUF_LEN 128    /* >= armchair_robot_state_t_encoded_size (68 bytes) */

typedef struct arm_node_stats {
    int64_t plans;          /* PLAN messages received */
    int64_t plans_applied;  /* accepted by the controller */
    int64_t plans_samples_only; /* of them, guarantee SAMPLES (safe at the instants only) */
    int64_t plans_unguaranteed; /* of them, guarantee NONE and not DONE (no promise) */
    int64_t states;         /* ROBOT_STATE_<id> messages received */
    int64_t cmds;           /* ROBOT_CMD_<id> published (or encoded, without LCM) */
    int64_t missions;       /* mission switches */
    int64_t garbage;        /* undecodable messages */
    int64_t plans_rejected; /* invalid or of no adopted mission */
    int64_t states_rejected;/* for another robot or with invalid values */
    int64_t publish_errors; /* encode or lcm_publish failures */
    int64_t repeats;        /* states equal to the last one answered: answered again */
    int64_t plan_cmds;      /* commands sent on a plan's arrival (the latest state of its
                               step answered again on the new plan; see arm_node_on_plan_bytes) */
} arm_node_stats_t;

typedef struct arm_node {
    lcm_t *lcm;                       /* borrowed; NULL: encode only (tests) */
    int robot_id;
    char chan_state[ARM_CHAN_LEN];
    char chan_cmd[ARM_CHAN_LEN];
    arm_ctrl_t ctrl;
    armchair_plan_t plan_msg;         /* decode target of PLAN */
    arm_plan_t plan;                  /* converted plan */
    bool has_pending;
    arm_plan_t pending;               /* newest plan of a mission not started yet */
    armchair_robot_state_t state_msg; /* decode target of ROBOT_STATE_<id> */
    arm_ctrl_cmd_t cmd;               /* latest command */
    armchair_robot_cmd_t cmd_msg;     /* its wire form */
    uint8_t cmd_buf[ARM_NODE_CMD_BUF_LEN];
    int cmd_len;                      /* bytes of the latest encoded command */
    uint8_t last_state[ARM_NODE_STATE_BUF_LEN]; /* the last state answered, as received */
    size_t last_state_len;            /* 0: none */
    bool has_last;                    /* the last valid state answered: */
    int64_t last_utime, last_mission; /*   its time, mission, step and state */
    int last_step;
    double last_x[4];
    lcm_subscription_t *sub_plan;
    lcm_subscription_t *sub_state;
    arm_node_stats_t stats;
    FILE *log;                        /* rejection log (stderr); NULL: silent */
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
 * on_plan: ARM_OK (applied or kept pending) or the rejection's code. A plan applied after
 * a state of its own step was answered (real time: the sim does not wait for the plan, so
 * the substep-0 state goes out first) acts at once: the latest state is answered again on
 * the new plan, one more ROBOT_CMD with that state's utime (stats.plan_cmds); the sim
 * takes it in that substep's slot (a command for the same utime on a newer plan). In
 * lockstep the plan precedes its step's states: nothing extra is sent.
 * on_state: ARM_OK when a command was published (n->cmd, n->cmd_msg, n->cmd_buf hold it),
 * ARM_ERR_FORMAT (undecodable) / ARM_ERR_MISMATCH (other robot) when there is no answer,
 * ARM_ERR_INVALID when the state was invalid (answered with a zero braking command),
 * ARM_ERR_IO when publishing failed. */
int arm_node_on_plan_bytes(arm_node_t *n, const void *data, size_t len);
int arm_node_on_state_bytes(arm_node_t *n, const void *data, size_t len);

/* One summary line of the counters. */
void arm_node_print_stats(const arm_node_t *n, FILE *f);

#endif /* ARM_FIRMWARE_ROBOT_NODE_H */
