/*
 * The simulated world: see sim/world.h and docs/SYSTEM.md "One step".
 */
#include "sim/world.h"

#include "core/dynamics.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int fail(char *err, size_t errlen, int code, const char *msg) {
    if (err && errlen > 0) snprintf(err, errlen, "%s", msg);
    return code;
}

void arm_world_default_settings(arm_world_settings_t *s) {
    memset(s, 0, sizeof(*s));
    s->seed = 0;
    s->mission_id = 0;
    s->substeps = 0;
    s->max_steps = 0;
    s->no_robots = false;
    arm_metrics_default_settings(&s->metrics);
}

int arm_world_validate_settings(const arm_world_settings_t *s, char *err, size_t errlen) {
    if (!s) return fail(err, errlen, ARM_ERR_INVALID, "world settings: NULL");
    if (s->substeps < 0 || s->substeps > ARM_WORLD_MAX_SUBSTEPS)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "world settings: substeps must be 0 (scenario) or 1..100");
    if (s->max_steps < 0 || s->max_steps > 1000)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "world settings: max_steps must be 0 (scenario) or 1..1000");
    if (s->mission_id < 0)
        return fail(err, errlen, ARM_ERR_RANGE, "world settings: mission_id must be >= 0");
    if (!(s->human_epsilon >= 0.0 && s->human_epsilon <= 1.0))
        return fail(err, errlen, ARM_ERR_RANGE, "world settings: human_epsilon must be in [0, 1]");
    return arm_metrics_validate_settings(&s->metrics, err, errlen);
}

int64_t arm_world_utime(const arm_world_t *w, int step, int substep) {
    int64_t n = (int64_t)step * w->substeps + substep;
    /* exact in integers when S divides T_us (the usual case), else rounded */
    if (w->period_us % w->substeps == 0) return n * (w->period_us / w->substeps);
    return (int64_t)llround((double)n * (double)w->period_us / (double)w->substeps);
}

/* Current positions of the robots as an array of centres. */
static void robot_xy(const arm_world_t *w, double xy[ARM_MAX_ROBOTS][2]) {
    for (int i = 0; i < w->n_robots; i++) {
        xy[i][0] = w->x[i][0];
        xy[i][1] = w->x[i][2];
    }
}

static void score_instant(arm_world_t *w, bool human_collects) {
    double xy[ARM_MAX_ROBOTS][2];
    robot_xy(w, xy);
    int n = 0;
    if (arm_metrics_sample(&w->metrics, xy, w->human_xy, w->human.pos, human_collects, w->ev,
                           ARM_METRICS_MAX_EVENTS, &n) != ARM_OK)
        w->events_lost++;
    w->n_ev = n;
    w->human.remaining = arm_metrics_remaining(&w->metrics);
}

int arm_world_init(arm_world_t *w, const arm_scenario_t *scn, const arm_policy_table_t *pi_star,
                   const arm_world_settings_t *set, char *err, size_t errlen) {
    if (!w || !scn || !pi_star || !set)
        return fail(err, errlen, ARM_ERR_INVALID, "world: NULL argument");
    int rc = arm_world_validate_settings(set, err, errlen);
    if (rc != ARM_OK) return rc;
    if (pi_star->kind != ARM_POLICY_HUMAN)
        return fail(err, errlen, ARM_ERR_MISMATCH, "world: the pi* table is not a human table");
    if (pi_star->n_targets != scn->n_targets ||
        pi_star->layout_hash != arm_scenario_layout_hash(scn))
        return fail(err, errlen, ARM_ERR_MISMATCH,
                    "world: the pi* table is for another layout than the scenario");
    double T = scn->params.sample_period_s;
    int64_t T_us = llround(T * 1e6);
    if (!(T > 0) || T_us <= 0)
        return fail(err, errlen, ARM_ERR_RANGE, "world: sample_period_s must be > 0");

    memset(w, 0, sizeof(*w));
    w->scn = *scn;
    w->set = *set;
    w->pi_star = pi_star;
    arm_mdp_env_from_scenario(&w->env, scn);
    if (set->max_steps > 0) w->env.max_steps = set->max_steps;
    w->n_robots = set->no_robots ? 0 : scn->n_robots;
    w->substeps = set->substeps > 0 ? set->substeps : scn->params.substeps;
    if (w->substeps < 1 || w->substeps > ARM_WORLD_MAX_SUBSTEPS)
        return fail(err, errlen, ARM_ERR_RANGE, "world: substeps out of 1..100");
    w->period_us = T_us;
    w->dt_s = T / w->substeps;
    arm_rng_init_stream(&w->rng, set->seed, ARM_STREAM_HUMAN);
    arm_rng_init_stream(&w->dev_rng, set->seed, ARM_STREAM_DEVIATION);
    rc = arm_metrics_init(&w->metrics, scn, w->n_robots, &set->metrics, err, errlen);
    if (rc != ARM_OK) return rc;
    arm_mdp_reset(&w->env, scn->human_start, &w->human);
    w->human_action = -1;
    w->human_next = w->human.pos;
    w->human_xy[0] = arm_cell_x_m(w->human.pos);
    w->human_xy[1] = arm_cell_y_m(w->human.pos);
    for (int i = 0; i < w->n_robots; i++) {
        w->x[i][0] = arm_cell_x_m(scn->robot_start[i]);
        w->x[i][1] = 0.0;
        w->x[i][2] = arm_cell_y_m(scn->robot_start[i]);
        w->x[i][3] = 0.0;
    }
    w->status = ARM_WORLD_RUNNING;
    score_instant(w, false);
    if (arm_cell_eq(w->human.pos, w->env.terminal)) w->status = ARM_WORLD_DONE_TERMINAL;
    return ARM_OK;
}

void arm_world_team_state(const arm_world_t *w, arm_team_state_t *ts) {
    memset(ts, 0, sizeof(*ts));
    ts->utime = arm_world_utime(w, w->step, w->in_step ? w->substep : 0);
    ts->mission_id = w->set.mission_id;
    ts->step = w->step;
    ts->human_cell = w->human.pos;
    ts->remaining = w->human.remaining;
    ts->n_robots = w->n_robots;
    for (int i = 0; i < w->n_robots; i++) {
        memcpy(ts->robot_x[i], w->x[i], sizeof(ts->robot_x[i]));
        ts->robot_alive[i] = true;
    }
}

int arm_world_begin_step(arm_world_t *w) {
    if (arm_world_done(w) || w->in_step) return ARM_ERR_STATE;
    const float *row = arm_policy_table_lookup(w->pi_star, w->human.pos, w->human.remaining);
    if (!row) return ARM_ERR_INVALID;
    int a = arm_rng_sample(&w->rng, row, ARM_N_ACTIONS);
    if (a < 0) return ARM_ERR_INVALID;
    if (w->set.human_epsilon > 0.0 && arm_rng_uniform01(&w->dev_rng) < w->set.human_epsilon) {
        a = (int)arm_rng_uniform_int(&w->dev_rng, ARM_N_ACTIONS);
        w->human_deviations++;
    }
    w->human_action = a;
    w->human_next = arm_mdp_next_cell(&w->env, w->human.pos, a);
    w->in_step = true;
    w->substep = 0;
    return ARM_OK;
}

void arm_world_robot_state(const arm_world_t *w, int i, double x[4]) {
    memcpy(x, w->x[i], 4 * sizeof(double));
}

static double clamp(double v, double lim) {
    return v > lim ? lim : (v < -lim ? -lim : v);
}

int arm_world_substep(arm_world_t *w, const double acc[][2]) {
    if (!w->in_step) return ARM_ERR_STATE;
    const double dt = w->dt_s, amax = w->scn.params.a_max_mps2;
    for (int i = 0; i < w->n_robots; i++)
        if (!isfinite(acc[i][0]) || !isfinite(acc[i][1])) return ARM_ERR_INVALID;
    for (int i = 0; i < w->n_robots; i++) {
        for (int ax = 0; ax < 2; ax++) {
            double a = clamp(acc[i][ax], amax);
            w->last_acc[i][ax] = a;
        }
        arm_dyn_step(w->x[i], w->last_acc[i], dt, w->x[i]);
    }
    w->substep++;
    if (w->substep < w->substeps) {
        double f = (double)w->substep / (double)w->substeps;
        double x0 = arm_cell_x_m(w->human.pos), y0 = arm_cell_y_m(w->human.pos);
        w->human_xy[0] = x0 + f * (arm_cell_x_m(w->human_next) - x0);
        w->human_xy[1] = y0 + f * (arm_cell_y_m(w->human_next) - y0);
        double xy[ARM_MAX_ROBOTS][2];
        robot_xy(w, xy);
        arm_metrics_substep(&w->metrics, xy, w->human_xy);
        return 0;
    }

    /* instant k+1: the human arrives (and collects), then the instant is scored */
    arm_mdp_state_t next;
    double reward = 0.0;
    int rc = arm_mdp_step(&w->env, &w->human, w->human_action, &next, &reward);
    if (rc != ARM_OK) return rc;
    bool collects = w->human_action == ARM_COLLECT;
    w->human = next;
    w->human_return += reward;
    w->human_xy[0] = arm_cell_x_m(w->human.pos);
    w->human_xy[1] = arm_cell_y_m(w->human.pos);
    w->step++;
    w->substep = 0;
    w->in_step = false;
    w->human_action = -1;
    score_instant(w, collects);
    if (arm_cell_eq(w->human.pos, w->env.terminal))
        w->status = ARM_WORLD_DONE_TERMINAL;
    else if (next.done)
        w->status = ARM_WORLD_DONE_MAX_STEPS;
    return 1;
}

void arm_world_set_plan(arm_world_t *w, const arm_plan_t *plan) {
    if (!plan) {
        arm_metrics_set_allocation(&w->metrics, NULL, 0);
        return;
    }
    int n = plan->n_targets < ARM_MAX_TARGETS ? plan->n_targets : ARM_MAX_TARGETS;
    arm_metrics_set_allocation(&w->metrics, plan->target_agent, n);
}

int arm_world_events(const arm_world_t *w, const arm_event_t **ev) {
    *ev = w->ev;
    return w->n_ev;
}
