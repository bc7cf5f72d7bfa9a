/*
 * ARMCHAIR robot firmware: the per-robot trajectory tracker.
 *
 * One arm_ctrl_t per robot, owned by the caller (the armchair-robot process holds one, the
 * sim's in-process runner holds one per robot). It keeps a fixed-size copy of the latest
 * valid plan row for its robot and, at every robot state, evaluates that trajectory at the
 * state's simulated time and computes an acceleration command:
 *
 *     u = u_ff(l) + Kp (p_ref(t) - p) + Kd (v_ref(t) - v),   saturated to |u_x|, |u_y| <= a_max
 *
 * where l = floor((t - t0) / T) is the plan step and (p_ref, v_ref) is the exact double
 * integrator solution from the plan's sampled state x(l) under its constant input u(l):
 *     p_ref = p(l) + v(l) tau + u(l) tau^2 / 2,  v_ref = v(l) + u(l) tau,  tau = t - t0 - l T.
 * A robot that starts on the plan and is integrated exactly therefore gets u = u_ff and
 * arrives at the plan's sampled states up to rounding (feed-forward is exact).
 *
 * Watchdog: when the latest valid plan started more than watchdog_us before the state's time,
 * or its end (t0 + N T) is reached, or no plan arrived in this mission for watchdog_us since
 * its first state, the robot brakes to a stop along its current velocity direction with at
 * most a_max per axis (MODE_BRAKING), then reports MODE_STOPPED. Before the first plan of a
 * mission (within the watchdog window) it brakes the same way but reports MODE_HOLDING.
 *
 * Memory: nothing is allocated; the struct holds everything (footprint ~ 2 KiB:
 * (ARM_MAX_HORIZON + 1) * 4 + ARM_MAX_HORIZON * 2 doubles plus a few scalars).
 * Thread-safety: none; one controller is used by one thread at a time.
 * Errors: action functions return ARM_OK (0) or a negative arm_err_t (core/arm_common.h).
 */
#ifndef ARM_FIRMWARE_CONTROLLER_H
#define ARM_FIRMWARE_CONTROLLER_H

#include "core/arm_common.h"
#include "core/team.h"

/* Defaults of arm_ctrl_settings_t (critically damped, natural frequency 2 rad/s). */
#define ARM_CTRL_DEFAULT_KP_PER_S2      4.0
#define ARM_CTRL_DEFAULT_KD_PER_S       4.0
#define ARM_CTRL_DEFAULT_A_MAX_MPS2     5.0
#define ARM_CTRL_DEFAULT_V_MAX_MPS      2.5
#define ARM_CTRL_DEFAULT_WATCHDOG_US    2000000 /* two sampling periods */
#define ARM_CTRL_DEFAULT_PERIOD_S       1.0
#define ARM_CTRL_DEFAULT_CMD_PERIOD_S   0.1 /* T / 10 substeps, until measured */
#define ARM_CTRL_DEFAULT_STOP_SPEED_MPS 1e-3
#define ARM_CTRL_DEFAULT_MAX_ABS_VALUE  1e3 /* plan sanity bound, m, m/s, m/s^2 */

/* Command modes: the values of armchair_robot_cmd_t's MODE_* constants. */
typedef enum arm_ctrl_mode {
    ARM_CTRL_MODE_TRACKING = 0, /* following a valid plan */
    ARM_CTRL_MODE_HOLDING = 1,  /* waiting for the mission's first plan: braking, not a fault */
    ARM_CTRL_MODE_BRAKING = 2,  /* watchdog: no valid plan covers now; decelerating */
    ARM_CTRL_MODE_STOPPED = 3   /* watchdog: at rest (max(|vx|,|vy|) <= stop_speed) */
} arm_ctrl_mode_t;

/* Why the controller is not tracking (diagnostics). */
typedef enum arm_ctrl_brake_reason {
    ARM_CTRL_BRAKE_NONE = 0,     /* tracking */
    ARM_CTRL_BRAKE_NO_PLAN = 1,  /* no valid plan in this mission yet */
    ARM_CTRL_BRAKE_STALE = 2,    /* latest plan older than watchdog_us */
    ARM_CTRL_BRAKE_END = 3,      /* latest plan's end passed */
    ARM_CTRL_BRAKE_FUTURE = 4,   /* latest plan starts after the state's time */
    ARM_CTRL_BRAKE_BAD_STATE = 5 /* the state itself was invalid (non-finite, utime < 0) */
} arm_ctrl_brake_reason_t;

typedef struct arm_ctrl_settings {
    double kp_per_s2;       /* position gain Kp, 1/s^2, >= 0 */
    double kd_per_s;        /* velocity gain Kd, 1/s, >= 0 */
    double a_max_mps2;      /* per-axis acceleration bound, m/s^2, > 0 */
    double v_max_mps;       /* speed bound, m/s, > 0: beyond it the feedback term may not
                             * add speed (the plan's feed-forward is kept as is) */
    int64_t watchdog_us;    /* a plan older than this (or none for this long) brakes, us */
    double sample_period_s; /* T of the plans, s, > 0 (whole microseconds) */
    double cmd_period_s;    /* command period assumed until two states measure it, s */
    double stop_speed_mps;  /* braking ends (STOPPED) below this per-axis speed, m/s */
    double max_abs_value;   /* plans with |state| or |input| above this are rejected */
} arm_ctrl_settings_t;

/* This robot's row of the latest valid plan. */
typedef struct arm_ctrl_traj {
    int64_t t0_us; /* start time of the plan (utime of its team state), us */
    int64_t mission_id;
    int step;                         /* k of the team state it answers */
    int horizon;                      /* N: states x[0..N], inputs u[0..N-1] */
    int status;                       /* arm_plan_status_t of the plan */
    double x[ARM_MAX_HORIZON + 1][4]; /* [rx m, vx m/s, ry m, vy m/s] at t0 + l T */
    double u[ARM_MAX_HORIZON][2];     /* [ax, ay] m/s^2 over [t0 + l T, t0 + (l+1) T) */
} arm_ctrl_traj_t;

typedef struct arm_ctrl {
    arm_ctrl_settings_t set;
    int robot_id;      /* 1..ARM_MAX_ROBOTS; plan row robot_id - 1 */
    int64_t period_us; /* T in us */
    bool has_mission;
    int64_t mission_id;
    bool has_plan;
    arm_ctrl_traj_t plan;
    bool has_time;        /* a valid state of this mission was seen */
    int64_t first_utime;  /* first valid state time of this mission, us */
    int64_t last_utime;   /* latest valid state time, us */
    double cmd_dt_s;      /* measured command period (state spacing), s */
    arm_ctrl_mode_t mode; /* of the latest command */
    arm_ctrl_brake_reason_t reason;
    /* Per-mission counters (reset by arm_ctrl_new_mission). */
    int32_t plans_accepted;
    int32_t plans_rejected;
    int32_t states_rejected;
    int32_t steps;
    /* Lifetime: every rejection (plans, states, arm_ctrl_count_rejection), never reset. */
    int32_t rejected_total;
    int last_error; /* code of the latest rejection, ARM_OK if none */
} arm_ctrl_t;

/* One command: the answer to one robot state. */
typedef struct arm_ctrl_cmd {
    int64_t utime; /* time of the state it answers, us */
    int64_t mission_id;
    int robot_id;
    int64_t plan_utime; /* t0 of the plan tracked, -1 when none */
    int plan_step;      /* l of that plan, -1 when not tracking */
    arm_ctrl_mode_t mode;
    double accel_mps2[2];  /* [ax, ay], |.| <= a_max */
    double ref_x[4];       /* reference state at utime when tracking, else the state */
    int32_t rejected_msgs; /* = rejected_total */
} arm_ctrl_cmd_t;

/* Fill s with the ARM_CTRL_DEFAULT_* values. */
void arm_ctrl_default_settings(arm_ctrl_settings_t *s);

/* ARM_OK, or ARM_ERR_RANGE with the offending field named in err (may be NULL). */
int arm_ctrl_validate_settings(const arm_ctrl_settings_t *s, char *err, size_t n);

/* Initialise c for robot robot_id (1..ARM_MAX_ROBOTS) with settings s (NULL: defaults).
 * No mission yet: call arm_ctrl_new_mission before arm_ctrl_set_plan.
 * ARM_ERR_INVALID (NULL c), ARM_ERR_RANGE (robot id, settings). */
int arm_ctrl_init(arm_ctrl_t *c, int robot_id, const arm_ctrl_settings_t *s);

/* Start mission mission_id: drop the plan and the watchdog time, reset the per-mission
 * counters; the lifetime rejection count stays. */
void arm_ctrl_new_mission(arm_ctrl_t *c, int64_t mission_id);

/* Validate plan and keep a copy of this robot's row. On failure the current plan stays,
 * the rejection is counted and the code returned:
 *   ARM_ERR_INVALID  NULL argument, a non-finite or absurd (> max_abs_value) state/input
 *   ARM_ERR_STATE    no mission started, or plan starts before the current plan (stale)
 *   ARM_ERR_MISMATCH plan of another mission
 *   ARM_ERR_RANGE    n_robots outside 1..ARM_MAX_ROBOTS or without this robot; utime < 0
 *   ARM_ERR_CAPACITY horizon outside 0..ARM_MAX_HORIZON
 * A plan with the same start time as the current one replaces it. */
int arm_ctrl_set_plan(arm_ctrl_t *c, const arm_plan_t *plan);

/* The command for the robot state x = [rx, vx, ry, vy] at simulated time utime (us).
 * Always fills cmd. Returns ARM_OK, or ARM_ERR_INVALID for a non-finite state or a
 * negative utime (then cmd has zero acceleration, MODE_BRAKING, and the rejection counts). */
int arm_ctrl_step(arm_ctrl_t *c, int64_t utime, const double x[4], arm_ctrl_cmd_t *cmd);

/* Count a rejection made outside the controller (e.g. an undecodable message). */
void arm_ctrl_count_rejection(arm_ctrl_t *c, int err);

/* arm_ctrl_set_plan for one robot's row alone (what the target firmware keeps,
 * firmware/plan_rx.h): row is this robot's trajectory with the plan's header (t0_us =
 * utime, mission, step, horizon, status), n_robots the plan's team size. The same checks,
 * codes and counting as arm_ctrl_set_plan (which calls it). */
int arm_ctrl_set_row(arm_ctrl_t *c, const arm_ctrl_traj_t *row, int n_robots);

/* Reference state and input of the current plan at utime: ARM_OK and x_ref, u_ff, *step
 * filled, or ARM_ERR_STATE when no plan covers utime (no watchdog check). */
int arm_ctrl_eval(const arm_ctrl_t *c, int64_t utime, double x_ref[4], double u_ff[2], int *step);

/* Static names for logs. */
const char *arm_ctrl_mode_name(arm_ctrl_mode_t m);
const char *arm_ctrl_brake_reason_name(arm_ctrl_brake_reason_t r);

#endif /* ARM_FIRMWARE_CONTROLLER_H */
