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

/* What a mission scores (the MISSION_SUMMARY / summary.json values). */
typedef struct arm_mission_result {
    arm_metrics_counts_t counts;
    int steps;               /* K: sampling instants after the start */
    arm_world_status_t end_status;
    int targets_total;       /* captured by anyone */
    int n_targets;           /* in the scenario */
    int planner_fallbacks;   /* plans with a fallback or rejected-input status */
    int plans;               /* plans received */
    int plans_samples_only;  /* of them with guarantee ARM_GUARANTEE_SAMPLES (core/team.h) */
    int plans_unguaranteed;  /* of them with ARM_GUARANTEE_NONE, DONE plans not counted */
    double human_return;     /* the human's MDP return */
    int events_lost;         /* events beyond a capacity (0 expected) */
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
    int (*team_state)(void *ctx, const arm_team_state_t *ts, arm_world_status_t status,
                      bool final, arm_plan_t *plan, bool *have_plan);
    /* The robot states of substep (step, substep) at utime; write one command per robot
     * into cmd[0..n) (acceleration used by the world: cmd[i].accel_mps2). Called even when
     * n = 0 (real time keeps the clock). */
    int (*robot_states)(void *ctx, int step, int substep, int64_t utime, int n,
                        const double x[][4], arm_ctrl_cmd_t cmd[]);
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

#endif /* ARM_SIM_STEP_LOOP_H */
