/*
 * The in-process mission runner: one mission = the world + the planner library + one
 * firmware controller per robot, by library calls, no LCM; the step loop is the shared
 * one of sim/step_loop.h, so a mission here equals the same mission run by the LCM
 * processes in lockstep. What Monte Carlo campaigns use.
 *
 * Methods: armchair (closed-loop MPC-MIP), open-loop (the planner's open_loop setting: one
 * solve at k = 0, then that plan), no-support (no robots, no planner).
 *
 * Memory: arm_mission_t is caller-owned (keep it off small stacks: ~ 40 KiB);
 * arm_mission_init allocates only through the planner library (arm_planner_create);
 * arm_mission_run allocates nothing beyond what the planner does per solve.
 */
#ifndef ARM_SIM_MISSION_H
#define ARM_SIM_MISSION_H

#include <signal.h>

#include "core/policy_table.h"
#include "core/scenario.h"
#include "planner/planner.h"
#include "sim/step_loop.h"

/* ---- the in-process runner ------------------------------------------------------------ */

typedef struct arm_mission_settings {
    arm_method_t method;
    arm_world_settings_t world;        /* no_robots is set from the method */
    arm_planner_settings_t planner;    /* open_loop is set from the method */
    arm_ctrl_settings_t ctrl;          /* sample_period_s, a_max, v_max from the scenario */
    const volatile sig_atomic_t *stop; /* when *stop != 0 (a signal handler's flag) the
                                       mission stops at its next step (arm_mission_run:
                                       ARM_ERR_STATE, "interrupted") and the planner's solve
                                       in progress ends at its next callback (the planner's
                                       stop is set to it); borrowed, NULL = never */
} arm_mission_settings_t;

typedef struct arm_mission {
    arm_mission_settings_t set;
    arm_scenario_t scn;
    const arm_policy_table_t *pi_star;
    const arm_policy_table_t *pi_hat;
    arm_planner_t *planner; /* NULL for no-support */
    arm_ctrl_t ctrl[ARM_MAX_ROBOTS];
    arm_world_t world;
    arm_plan_t plan; /* scratch: the latest plan */
    int n_robots;
} arm_mission_t;

void arm_mission_default_settings(arm_mission_settings_t *s);
int arm_mission_validate_settings(const arm_mission_settings_t *s, char *err, size_t errlen);

/* Prepare a runner for scenario scn with pi* (the human) and pi_hat (the planner's model;
 * may be NULL for no-support). The tables must outlive m. */
int arm_mission_init(arm_mission_t *m, const arm_scenario_t *scn, const arm_policy_table_t *pi_star,
                     const arm_policy_table_t *pi_hat, const arm_mission_settings_t *set, char *err,
                     size_t errlen);

/* Run one mission with this seed and mission id (the planner is reset, the controllers
 * start a new mission). dump may be NULL. */
int arm_mission_run(arm_mission_t *m, uint64_t seed, int64_t mission_id, FILE *dump,
                    arm_mission_result_t *res, char *err, size_t errlen);

/* NULL-safe, idempotent. */
void arm_mission_destroy(arm_mission_t *m);

#endif /* ARM_SIM_MISSION_H */
