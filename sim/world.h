/*
 * The simulated world of one mission (docs/SYSTEM.md "One step"): the human, sampled from
 * pi* with the seed's ARM_STREAM_HUMAN generator and moving at constant speed from cell
 * centre to cell centre during each step; the robots' double integrators, integrated
 * exactly per physics substep under a constant commanded acceleration; target captures and
 * the mission metrics (core/metrics.h); the mission's end.
 *
 * Life of a world: arm_world_init (instant 0 is scored), then per step k while running:
 *   arm_world_team_state (TEAM_STATE(k)) ... arm_world_set_plan (PLAN(k), when one came)
 *   ... arm_world_begin_step (the human draws its action) ... for each substep j: arm_world_robot_state (ROBOT_STATE at t_k + j dt),
 *   arm_world_substep (integrate under the commands; after the last substep the instant
 *   k+1 is scored and arm_world_events lists what happened).
 * Both hosts of the sim (the LCM process and the in-process runner) drive it this way, so
 * the same scenario, table, seed and commands give the same mission bit for bit.
 *
 * Memory: arm_world_t is a plain value the caller owns (about 10 KiB); nothing allocates.
 * It keeps a pointer to the pi* table, which must outlive it.
 */
#ifndef ARM_SIM_WORLD_H
#define ARM_SIM_WORLD_H

#include "core/arm_common.h"
#include "core/mdp.h"
#include "core/metrics.h"
#include "core/policy_table.h"
#include "core/rng.h"
#include "core/scenario.h"
#include "core/team.h"

#define ARM_WORLD_MAX_SUBSTEPS 100

/* Mission status: the values of armchair_team_state_t's STATUS_* constants. */
typedef enum arm_world_status {
    ARM_WORLD_RUNNING = 0,
    ARM_WORLD_DONE_TERMINAL = 1, /* the human reached F */
    ARM_WORLD_DONE_MAX_STEPS = 2 /* max_steps steps without reaching F */
} arm_world_status_t;

typedef struct arm_world_settings {
    uint64_t seed;      /* mission seed: the human's actions come from its HUMAN stream */
    int64_t mission_id; /* copied into every state and event */
    int substeps;       /* physics substeps per step, 1..ARM_WORLD_MAX_SUBSTEPS; 0 = scenario */
    int max_steps;      /* episode limit, 1..1000; 0 = scenario's max_steps */
    bool no_robots;     /* no robot support: the scenario's robots are left out */
    /* A human who deviates from pi*: at every step, after the pi* draw (always made, so
     * the HUMAN stream is the same for every epsilon), with probability human_epsilon the
     * action is replaced by one drawn uniformly from the ARM_N_ACTIONS actions. Both draws
     * come from the seed's ARM_STREAM_DEVIATION generator (one uniform, and one integer when
     * it deviates). In [0, 1]; default 0 (pi* as trained, no draw). */
    double human_epsilon;
    arm_metrics_settings_t metrics;
} arm_world_settings_t;

typedef struct arm_world {
    arm_scenario_t scn;
    arm_mdp_env_t env;
    const arm_policy_table_t *pi_star;
    arm_world_settings_t set;
    arm_rng_t rng;
    arm_rng_t dev_rng;    /* ARM_STREAM_DEVIATION (human_epsilon) */
    int human_deviations; /* steps whose action was the random one */
    arm_metrics_t metrics;
    int n_robots;
    int substeps;
    int64_t period_us; /* T in us */
    double dt_s;       /* T / substeps, s */
    /* Time: instant `step`; inside a step, `substep` substeps have been integrated. */
    int step;
    int substep;
    bool in_step;
    arm_world_status_t status;
    arm_mdp_state_t human;                  /* at instant `step` (remaining = world's remaining) */
    int human_action;                       /* action of the current step, -1 outside a step */
    arm_cell_t human_next;                  /* cell at instant step + 1 */
    double human_xy[2];                     /* current centre of the human body, m */
    double human_return;                    /* sum of the human's MDP rewards */
    double x[ARM_MAX_ROBOTS][4];            /* robots [rx, vx, ry, vy] at the current time */
    double last_acc[ARM_MAX_ROBOTS][2];     /* accelerations applied in the latest substep */
    arm_event_t ev[ARM_METRICS_MAX_EVENTS]; /* events of the latest sampling instant */
    int n_ev;
    int events_lost; /* events beyond the capacity (never expected) */
} arm_world_t;

void arm_world_default_settings(arm_world_settings_t *s);
int arm_world_validate_settings(const arm_world_settings_t *s, char *err, size_t errlen);

/* Start the mission: human at H, robots at rest on their start cell centres, every target
 * remaining; instant 0 is scored (robot captures, connectivity, collisions at instant 0).
 * pi_star must be a human (pi*) table of this scenario's layout. */
int arm_world_init(arm_world_t *w, const arm_scenario_t *scn, const arm_policy_table_t *pi_star,
                   const arm_world_settings_t *set, char *err, size_t errlen);

/* Simulated time of substep j of step k, us: round((k * S + j) * T_us / S). */
int64_t arm_world_utime(const arm_world_t *w, int step, int substep);

/* The team at the current sampling instant (valid between steps). */
void arm_world_team_state(const arm_world_t *w, arm_team_state_t *ts);

/* Start step k: the human draws its action from pi*(cell, remaining) (one draw per step;
 * then, with human_epsilon > 0, the deviation draw of arm_world_settings_t).
 * ARM_ERR_STATE when the mission is over or a step is in progress; ARM_ERR_INVALID when the
 * table has no row for the state. */
int arm_world_begin_step(arm_world_t *w);

/* State of robot i (0-based) at the current time (the start of the next substep). */
void arm_world_robot_state(const arm_world_t *w, int i, double x[4]);

/* Integrate the next substep with acc[i] = [ax, ay] for every robot (clamped to
 * +-a_max per axis; may be NULL when there are no robots), move the human, check
 * collisions. After the last substep the human arrives (its MDP step), the instant k+1 is
 * scored and the mission may end; returns 1 then, 0 for an inner substep.
 * ARM_ERR_STATE outside a step; ARM_ERR_INVALID for a non-finite acceleration. */
int arm_world_substep(arm_world_t *w, const double acc[][2]);

static inline bool arm_world_done(const arm_world_t *w) {
    return w->status != ARM_WORLD_RUNNING;
}

/* The plan the robots track from now on (the latest one received): its allocation
 * (plan->target_agent[0..plan->n_targets)) is what the redundant-visit rule of the
 * metrics checks at the next scored instants (core/metrics.h). NULL clears it. */
void arm_world_set_plan(arm_world_t *w, const arm_plan_t *plan);

/* Events of the latest scored instant (valid until the next instant is scored). */
int arm_world_events(const arm_world_t *w, const arm_event_t **ev);

/* Targets captured so far and by whom (-1, a robot index, n_robots = the human). */
static inline int arm_world_captured_by(const arm_world_t *w, int target) {
    return w->metrics.captured_by[target];
}

#endif /* ARM_SIM_WORLD_H */
