/*
 * The team at one sampling instant and a plan for it: the C-side values that the sim, the
 * planner, the checker and the firmware exchange (mirrors of armchair_team_state_t and
 * armchair_plan_t in lcm_types/, without LCM). Fixed capacities, no allocation.
 *
 * Indices: robots 0..n_robots-1 (robot id = index + 1); the human is agent n_robots.
 * Robot state vector x = [rx m, vx m/s, ry m, vy m/s]; input u = [ax, ay] m/s^2.
 * Plan step l is at time t0 + l*T; states x[0..horizon], inputs u[0..horizon-1].
 */
#ifndef ARM_TEAM_H
#define ARM_TEAM_H

#include "core/arm_common.h"

typedef struct arm_team_state {
    int64_t utime; /* simulated time of instant k, us */
    int64_t mission_id;
    int step;              /* k */
    arm_cell_t human_cell; /* human cell at instant k (on a cell centre) */
    uint32_t remaining;    /* bit e = target e not yet captured */
    int n_robots;
    double robot_x[ARM_MAX_ROBOTS][4];
    bool robot_alive[ARM_MAX_ROBOTS]; /* false: the robot's firmware is not responding */
} arm_team_state_t;

typedef enum arm_plan_status {
    ARM_PLAN_OPTIMAL = 0,          /* proven optimal within the gap tolerance */
    ARM_PLAN_FEASIBLE = 1,         /* feasible, time limit hit before proof */
    ARM_PLAN_FALLBACK_SHIFTED = 2, /* no new plan: previous plan shifted by one step */
    ARM_PLAN_FALLBACK_BRAKE = 3,   /* no new plan: braking to a stop */
    ARM_PLAN_REJECTED_INPUT = 4,   /* team state rejected; braking plan */
    ARM_PLAN_DONE = 5              /* mission over (human at F): hold */
} arm_plan_status_t;

/* What a plan promises between the sampling instants (plan_t.guarantee; PLANNER_MODEL
 * "Between sampling instants"), in increasing order. Orthogonal to the status: a MILP
 * plan's model, or a fallback's contract, holds
 *   SAMPLES     at the sampling instants only (the paper's sampled model);
 *   FIRST_STEP  and along the paths of the first step (the one the robots track until the
 *               next plan) for the arena, the obstacles and the robot pairs; at the
 *               instants only after it (the human's box at the instants);
 *   PATHS       and along the paths for the arena, the obstacles and the robot pairs (the
 *               human's box at the instants only);
 *   CONTINUOUS  and along the paths clear of the predicted human's body too (the box she
 *               sweeps over each step), for a MILP plan.
 * NONE: no collision promise (the maximum-deceleration brake, a hold, DONE, a plan of
 * unknown origin: 0 is what a zeroed message carries). */
typedef enum arm_plan_guarantee {
    ARM_GUARANTEE_NONE = 0,
    ARM_GUARANTEE_SAMPLES = 1,
    ARM_GUARANTEE_FIRST_STEP = 2,
    ARM_GUARANTEE_PATHS = 3,
    ARM_GUARANTEE_CONTINUOUS = 4
} arm_plan_guarantee_t;

#define ARM_AGENT_NONE (-1)

typedef struct arm_plan {
    int64_t utime; /* start time t0 = utime of the team state, us */
    int64_t mission_id;
    int step; /* k of the team state it answers */
    int n_robots;
    int horizon; /* N, 0..ARM_MAX_HORIZON */
    double x[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4];
    double u[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
    /* Human prediction (Algorithm 1), positions at the sampling instants 0..n_pred-1. */
    int n_pred;
    double human_pred[ARM_MAX_HORIZON + 1][2];
    arm_cell_t human_pred_cell[ARM_MAX_HORIZON + 1];
    bool pred_truncated; /* N_max or a loop hit before F */
    /* Allocation: per target, the agent that takes it (ARM_AGENT_NONE, 0..n_robots-1,
     * n_robots = human) and the plan step at which it does. */
    int n_targets;
    int target_agent[ARM_MAX_TARGETS];
    int target_step[ARM_MAX_TARGETS];
    arm_plan_status_t status;
    /* An OPTIMAL / FEASIBLE plan of the sampled model only (the paper's: avoidance at the
     * sampling instants): the continuous-time model had no solution within the budget and
     * the planner's sampled retry found one (planner setting sampled_retry). */
    bool sampled_only;
    arm_plan_guarantee_t guarantee; /* set by the planner for every plan */
    double objective, best_bound, gap;
    int nodes;
    double predict_ms, build_ms, solve_ms;
} arm_plan_t;

#endif /* ARM_TEAM_H */
