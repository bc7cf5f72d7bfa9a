/*
 * The step loop of one mission (docs/SYSTEM.md "One step"), written once and driven
 * through an I/O interface by both hosts of the sim:
 *   - the in-process runner (sim/mission.h): the planner library and one firmware
 *     controller per robot called directly, no LCM; what Monte Carlo campaigns use;
 *   - the LCM host (sim/lcm_io.h): TEAM_STATE / PLAN and ROBOT_STATE / ROBOT_CMD over LCM
 *     with the armchair-planner and armchair-robot processes.
 * The loop, the world and the scoring are the same code in both, so the same scenario,
 * tables, seed and settings give the same mission bit for bit (the integration suite
 * compares an in-process run with a logged LCM run).
 *
 * Memory: nothing allocates; the world is the caller's.
 */
#ifndef ARM_SIM_STEP_LOOP_H
#define ARM_SIM_STEP_LOOP_H

#include <stdio.h>

#include "core/arm_common.h"
#include "core/metrics.h"
#include "core/team.h"
#include "firmware/controller.h"
#include "sim/world.h"

typedef enum arm_method {
    ARM_METHOD_ARMCHAIR = 0,
    ARM_METHOD_OPEN_LOOP = 1,
    ARM_METHOD_NO_SUPPORT = 2
} arm_method_t;

/* "armchair", "open-loop", "no-support" ("?" outside the enum). */
const char *arm_method_name(arm_method_t m);
/* ARM_OK and *m, or ARM_ERR_INVALID for an unknown name. */
int arm_method_parse(const char *name, arm_method_t *m);

/* Why a mission is degraded (docs/RELIABILITY.md "Degraded missions"): bits of
 * arm_mission_health_t.reasons, one per count below that is > 0. */
typedef enum arm_degraded_reason {
    ARM_DEGRADED_PLANS_MISSING = 1 << 0,      /* steps that went on without their plan */
    ARM_DEGRADED_PLANS_LATE = 1 << 1,         /* plans that came after their step was over */
    ARM_DEGRADED_PLANS_REJECTED = 1 << 2,     /* PLAN messages the sim rejected */
    ARM_DEGRADED_CMDS_SUBSTITUTED = 1 << 3,   /* robot commands the sim replaced (hold / brake) */
    ARM_DEGRADED_CMDS_REJECTED = 1 << 4,      /* ROBOT_CMD messages the sim rejected */
    ARM_DEGRADED_PEER_REJECTIONS = 1 << 5,    /* messages the planner / firmware rejected */
    ARM_DEGRADED_PEERS_LOST = 1 << 6,         /* robots not alive for a step after step 0 */
    ARM_DEGRADED_DUPLICATE_IDS = 1 << 7,      /* robot ids answered by more than one process */
    ARM_DEGRADED_DUPLICATE_PLANNERS = 1 << 8, /* TEAM_STATEs answered by more than one planner */
    ARM_DEGRADED_N_REASONS = 9
} arm_degraded_reason_t;

/* "plans-missing", "plans-late", ... for bit k of arm_degraded_reason_t ("?" outside). */
const char *arm_degraded_reason_name(int k);

/* How well the peers supported a mission: what the LCM host counted (all zero in process,
 * where nothing can be lost). A mission is degraded when reasons != 0. */
typedef struct arm_mission_health {
    int plans_missing; /* lockstep: plan timeouts; real time: steps k >= 1 without a
                                fresh plan */
    int plans_late;    /* a plan for step k arriving after the sim left step k + 1
                                (real time: still used; lockstep: too late to use) */
    int plans_rejected;
    int cmds_substituted; /* lockstep: lost or late commands replaced; real time: robot-
                                substeps without a command in their slot */
    int cmds_rejected;
    int peer_rejections;    /* growth over the mission of the rejected_msgs counters the
                                planner (PLAN) and the firmware (ROBOT_CMD) report */
    int peers_lost;         /* robots with at least one step not alive */
    int duplicate_ids;      /* robots with more answers to a state than states sent */
    int duplicate_plans;    /* PLANs beyond the TEAM_STATEs sent for their step: a second
                                armchair-planner on the LCM URL */
    int planner_rejections; /* of peer_rejections: the planner's */
    int cmds_substituted_by_robot[ARM_MAX_ROBOTS];
    int rejections_by_robot[ARM_MAX_ROBOTS]; /* of peer_rejections: firmware i's */
    bool robot_lost[ARM_MAX_ROBOTS];
    bool robot_duplicate[ARM_MAX_ROBOTS];
    unsigned reasons; /* arm_degraded_reason_t bits */
} arm_mission_health_t;

/* Set h->reasons from the counts. */
void arm_mission_health_finish(arm_mission_health_t *h);

#define ARM_FAULT_LINE_LEN  160
#define ARM_MAX_FAULT_LINES (1 + 3 * ARM_MAX_ROBOTS + 1)

/* The processes at fault, one line each ("armchair-planner: 13 steps without a plan",
 * "armchair-robot --id 2: 40 commands substituted, lost", ...) into out[0..max); returns
 * the number of lines (0 for a healthy mission). */
int arm_mission_health_faults(const arm_mission_health_t *h, char out[][ARM_FAULT_LINE_LEN],
                              int max);

/* What a mission scores (the MISSION_SUMMARY / summary.json values). */
typedef struct arm_mission_result {
    arm_metrics_counts_t counts;
    int steps; /* K: sampling instants after the start */
    arm_world_status_t end_status;
    int targets_total;           /* captured by anyone */
    int n_targets;               /* in the scenario */
    int planner_fallbacks;       /* plans with a fallback or rejected-input status */
    int plans;                   /* plans received */
    int plans_samples_only;      /* of them with guarantee ARM_GUARANTEE_SAMPLES (core/team.h) */
    int plans_unguaranteed;      /* of them with ARM_GUARANTEE_NONE, DONE plans not counted */
    double human_return;         /* the human's MDP return */
    int events_lost;             /* events beyond a capacity (0 expected) */
    int human_deviations;        /* steps the human took an epsilon-random action */
    arm_mission_health_t health; /* filled by the LCM host after the loop; zero in process */
} arm_mission_result_t;

/* The host side of the loop. Every callback returns ARM_OK or a negative arm_err_t that
 * stops the mission with that code. */
typedef struct arm_mission_io {
    void *ctx;
    /* The team at instant k (final = the mission is over: no plan is expected). Write the
     * answering plan into *plan and set *have_plan when there is one (lockstep: always,
     * unless there are no robots). The plan must be complete as received: its allocation
     * (n_targets, target_agent[]) goes to the metrics (arm_world_set_plan); without a plan
     * the previous one stays the tracked one. */
    int (*team_state)(void *ctx, const arm_team_state_t *ts, arm_world_status_t status, bool final,
                      arm_plan_t *plan, bool *have_plan);
    /* The robot states of substep (step, substep) at utime; write one command per robot
     * into cmd[0..n) (acceleration used by the world: cmd[i].accel_mps2). Called even when
     * n = 0 (real time keeps the clock). */
    int (*robot_states)(void *ctx, int step, int substep, int64_t utime, int n, const double x[][4],
                        arm_ctrl_cmd_t cmd[]);
    /* One mission event, reported at utime (NULL: ignored). */
    void (*event)(void *ctx, int64_t utime, const arm_event_t *e);
} arm_mission_io_t;

/* Run the loop on an initialised world until it ends. dump (may be NULL) receives the
 * trajectory dump of docs/SYSTEM.md "Trajectory dump". */
int arm_mission_drive(arm_world_t *w, const arm_mission_io_t *io, FILE *dump,
                      arm_mission_result_t *res);

/* Fill res from a finished (or stopped) world; used by arm_mission_drive. */
void arm_mission_result_from_world(const arm_world_t *w, arm_mission_result_t *res);

/* Write res as the summary JSON of docs/SYSTEM.md "Summary". */
int arm_mission_write_summary(FILE *f, const arm_mission_result_t *res, const char *scenario,
                              arm_method_t method, uint64_t seed, int64_t mission_id,
                              const char *mode);

/* The same with an "auth" member (auth_json: a JSON object, msg/msg_auth.h
 * arm_msg_auth_json; NULL: none, as above): how the messages of the mission were
 * authenticated and how many were refused, per reason. */
int arm_mission_write_summary_auth(FILE *f, const arm_mission_result_t *res, const char *scenario,
                                   arm_method_t method, uint64_t seed, int64_t mission_id,
                                   const char *mode, const char *auth_json);

#endif /* ARM_SIM_STEP_LOOP_H */
