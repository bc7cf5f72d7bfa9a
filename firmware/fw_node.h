/*
 * ARMCHAIR robot firmware: the node logic of one robot without a transport, shared by the
 * host process (firmware/robot_node.h puts it on LCM) and the Cortex-M4 image
 * (firmware/m4/, its bytes come over a UART, docs/FIRMWARE.md "Target build").
 *
 * In: the encoded bytes of PLAN (fed in pieces, as they arrive) and of ROBOT_STATE_<id>
 * (one whole message). Out: for every state that decodes and names this robot, exactly one
 * encoded ROBOT_CMD_<id> in n->cmd_buf (n->cmd_len bytes) with the same utime and mission
 * id. The rules (missions, pending plan, repeats, context checks, answers to invalid
 * states) are docs/FIRMWARE.md "armchair-robot"'s; the plan is decoded by
 * firmware/plan_rx.h and only this robot's row is kept.
 *
 * Rejections are counted (n->stats, the controller's rejected_total) and reported through
 * the optional event callback with numbers only (no text, no stdio: the host formats the
 * log lines, the target counts).
 *
 * Memory: sizeof(arm_fw_node_t) ~ 6.5 KiB (controller with its row, the decoder's staging
 * row, a pending row, a command buffer, the last state's bytes); caller-owned, nothing is
 * allocated. Not thread-safe.
 */
#ifndef ARM_FIRMWARE_FW_NODE_H
#define ARM_FIRMWARE_FW_NODE_H

#include <stddef.h>
#include <stdint.h>

#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "firmware/controller.h"
#include "firmware/plan_rx.h"

#define ARM_FW_CMD_BUF_LEN   96  /* >= armchair_robot_cmd_t_encoded_size (64 bytes) */
#define ARM_FW_STATE_BUF_LEN 128 /* >= armchair_robot_state_t_encoded_size (68 bytes) */

typedef struct arm_fw_stats {
    int64_t plans;              /* PLAN messages received */
    int64_t plans_applied;      /* accepted by the controller */
    int64_t plans_samples_only; /* of them, guarantee SAMPLES (safe at the instants only) */
    int64_t plans_unguaranteed; /* of them, guarantee NONE and not DONE (no promise) */
    int64_t states;             /* ROBOT_STATE_<id> messages received */
    int64_t cmds;               /* ROBOT_CMD_<id> sent: counted by the transport */
    int64_t missions;           /* mission switches */
    int64_t garbage;            /* undecodable messages */
    int64_t plans_rejected;     /* invalid or of no adopted mission */
    int64_t states_rejected;    /* for another robot or with invalid values */
    int64_t publish_errors;     /* encode or transport failures */
    int64_t repeats;            /* states equal to the last one answered: answered again */
    int64_t plan_cmds;          /* of cmds, those sent on a plan's arrival (the latest state of
                               its step answered again on the new plan; see
                               arm_fw_plan_end): counted by the transport */
} arm_fw_stats_t;

/* What an event reports (the host turns each into one rate-limited log line). */
typedef enum arm_fw_event_kind {
    ARM_FW_EV_PLAN_UNDECODABLE = 1,  /* len */
    ARM_FW_EV_PLAN_INVALID,          /* err, mission_id, step: the message's own checks */
    ARM_FW_EV_PLAN_SUPERSEDED,       /* err, mission_id, step, utime: a pending plan replaced */
    ARM_FW_EV_PLAN_OTHER_MISSION,    /* the pending plan was not of the mission started */
    ARM_FW_EV_PLAN_REJECTED,         /* err ...: the controller refused the plan */
    ARM_FW_EV_PLAN_PENDING_REJECTED, /* err ...: the controller refused the pending plan */
    ARM_FW_EV_STATE_UNDECODABLE,     /* len */
    ARM_FW_EV_STATE_OTHER_ROBOT,     /* robot_id: not answered */
    ARM_FW_EV_STATE_OUT_OF_CONTEXT,  /* context (below), mission_id, step, utime: not answered */
    ARM_FW_EV_STATE_INVALID,         /* err, utime, step: answered braking */
    ARM_FW_EV_CMD_ENCODE             /* the command did not encode */
} arm_fw_event_kind_t;

typedef enum arm_fw_context {
    ARM_FW_CTX_NOT_FIRST = 1, /* a state of another mission that is not its first (utime 0) */
    ARM_FW_CTX_NOT_AFTER,     /* utime not after the previous state's */
    ARM_FW_CTX_OUTSIDE_STEP   /* utime outside the step it names */
} arm_fw_context_t;

typedef struct arm_fw_event {
    arm_fw_event_kind_t kind;
    int err; /* arm_err_t */
    int64_t mission_id, utime;
    int step, robot_id;
    size_t len;
    arm_fw_context_t context;
    bool state_valid; /* STATE_INVALID: false when the state's values were invalid
                          * (the message is in n->state_msg), true when the controller
                          * refused a valid one */
} arm_fw_event_t;

typedef void (*arm_fw_event_fn)(void *user, const arm_fw_event_t *ev);

typedef struct arm_fw_node {
    int robot_id;
    arm_ctrl_t ctrl;
    arm_plan_rx_t rx; /* decoder of the PLAN being received */
    bool has_pending;
    arm_plan_row_t pending;           /* newest row of a mission not started yet */
    armchair_robot_state_t state_msg; /* decode target of ROBOT_STATE_<id> */
    arm_ctrl_cmd_t cmd;               /* latest command */
    armchair_robot_cmd_t cmd_msg;     /* its wire form */
    uint8_t cmd_buf[ARM_FW_CMD_BUF_LEN];
    int cmd_len;                              /* bytes of the latest encoded command, 0: none */
    uint8_t last_state[ARM_FW_STATE_BUF_LEN]; /* the last state answered, as received */
    size_t last_state_len;                    /* 0: none */
    bool has_last;                            /* the last valid state answered: */
    int64_t last_utime, last_mission;         /*   its time, mission, step and state */
    int last_step;
    double last_x[4];
    bool plan_cmd; /* arm_fw_plan_end encoded a command to send */
    arm_fw_stats_t stats;
    arm_fw_event_fn on_event; /* NULL: no events */
    void *event_user;
} arm_fw_node_t;

/* Initialise n for robot robot_id with controller settings s (NULL: defaults).
 * ARM_OK, ARM_ERR_INVALID, ARM_ERR_RANGE (id, settings), ARM_ERR_CAPACITY. */
int arm_fw_init(arm_fw_node_t *n, int robot_id, const arm_ctrl_settings_t *s);

/* A PLAN message in pieces: begin, feed any number of times, then end (or begin again to
 * drop a message that did not arrive whole: nothing of it is used). end returns ARM_OK when
 * the plan was applied or kept pending, else the rejection's code.
 * Act at once: a plan applied after a state of its own step was answered (real time: the
 * sim does not wait for the plan, so the substep-0 state goes out first) answers the latest
 * state again on the new plan: end encodes one more ROBOT_CMD with that state's utime in
 * n->cmd_buf and sets n->plan_cmd (false otherwise); the transport sends it and counts it
 * in stats.cmds and stats.plan_cmds. The sim takes it in that substep's slot (a command
 * for the same utime on a newer plan). In lockstep the plan precedes its step's states:
 * nothing extra is encoded. */
void arm_fw_plan_begin(arm_fw_node_t *n);
void arm_fw_plan_feed(arm_fw_node_t *n, const uint8_t *data, size_t len);
int arm_fw_plan_end(arm_fw_node_t *n);

/* A whole PLAN message at once (begin, feed, end). */
int arm_fw_on_plan_bytes(arm_fw_node_t *n, const void *data, size_t len);

/* One ROBOT_STATE_<id> message. ARM_OK when a command was encoded (n->cmd, n->cmd_msg,
 * n->cmd_buf hold it; a repeat answers the previous bytes again: n->stats.repeats),
 * ARM_ERR_FORMAT (undecodable) / ARM_ERR_MISMATCH (other robot) / ARM_ERR_STATE (out of
 * context) when there is no answer, ARM_ERR_INVALID when the state was invalid (answered
 * with a zero braking command), ARM_ERR_IO when the command did not encode. */
int arm_fw_on_state_bytes(arm_fw_node_t *n, const void *data, size_t len);

#endif /* ARM_FIRMWARE_FW_NODE_H */
