/*
 * ARMCHAIR robot firmware: per-robot trajectory tracker (see controller.h).
 */
#include "firmware/controller.h"

#include "core/dynamics.h"

#include <math.h>
#include <string.h>

void arm_ctrl_default_settings(arm_ctrl_settings_t *s) {
    if (!s) return;
    memset(s, 0, sizeof(*s));
    s->kp_per_s2 = ARM_CTRL_DEFAULT_KP_PER_S2;
    s->kd_per_s = ARM_CTRL_DEFAULT_KD_PER_S;
    s->a_max_mps2 = ARM_CTRL_DEFAULT_A_MAX_MPS2;
    s->v_max_mps = ARM_CTRL_DEFAULT_V_MAX_MPS;
    s->watchdog_us = ARM_CTRL_DEFAULT_WATCHDOG_US;
    s->sample_period_s = ARM_CTRL_DEFAULT_PERIOD_S;
    s->cmd_period_s = ARM_CTRL_DEFAULT_CMD_PERIOD_S;
    s->stop_speed_mps = ARM_CTRL_DEFAULT_STOP_SPEED_MPS;
    s->max_abs_value = ARM_CTRL_DEFAULT_MAX_ABS_VALUE;
}

/* dst += src within n bytes (always terminated); no stdio: the target build has none. */
static void append(char *dst, size_t n, const char *src) {
    size_t k = strlen(dst);
    while (*src && k + 1 < n) dst[k++] = *src++;
    dst[k] = '\0';
}

static int setting_error(char *err, size_t n, const char *field, const char *rule) {
    if (err && n > 0) {
        err[0] = '\0';
        append(err, n, "controller settings: ");
        append(err, n, field);
        append(err, n, " must be ");
        append(err, n, rule);
    }
    return ARM_ERR_RANGE;
}

int arm_ctrl_validate_settings(const arm_ctrl_settings_t *s, char *err, size_t n) {
    if (err && n > 0) err[0] = '\0';
    if (!s) return setting_error(err, n, "settings", "non-NULL");
    if (!isfinite(s->kp_per_s2) || s->kp_per_s2 < 0.0 || s->kp_per_s2 > 1e4)
        return setting_error(err, n, "kp_per_s2", "in [0, 1e4]");
    if (!isfinite(s->kd_per_s) || s->kd_per_s < 0.0 || s->kd_per_s > 1e4)
        return setting_error(err, n, "kd_per_s", "in [0, 1e4]");
    if (!isfinite(s->a_max_mps2) || s->a_max_mps2 <= 0.0 || s->a_max_mps2 > 1e3)
        return setting_error(err, n, "a_max_mps2", "in (0, 1e3]");
    if (!isfinite(s->v_max_mps) || s->v_max_mps <= 0.0 || s->v_max_mps > 1e3)
        return setting_error(err, n, "v_max_mps", "in (0, 1e3]");
    if (!isfinite(s->sample_period_s) || s->sample_period_s < 1e-3 || s->sample_period_s > 100.0)
        return setting_error(err, n, "sample_period_s", "in [1e-3, 100]");
    if (s->watchdog_us < 1 || s->watchdog_us > INT64_C(3600000000))
        return setting_error(err, n, "watchdog_us", "in [1, 3.6e9] us");
    if (!isfinite(s->cmd_period_s) || s->cmd_period_s <= 0.0 ||
        s->cmd_period_s > s->sample_period_s)
        return setting_error(err, n, "cmd_period_s", "in (0, sample_period_s]");
    if (!isfinite(s->stop_speed_mps) || s->stop_speed_mps < 0.0 || s->stop_speed_mps > 1.0)
        return setting_error(err, n, "stop_speed_mps", "in [0, 1]");
    if (!isfinite(s->max_abs_value) || s->max_abs_value <= 0.0)
        return setting_error(err, n, "max_abs_value", "finite and > 0");
    return ARM_OK;
}

int arm_ctrl_init(arm_ctrl_t *c, int robot_id, const arm_ctrl_settings_t *s) {
    arm_ctrl_settings_t def;
    if (!c) return ARM_ERR_INVALID;
    if (!s) {
        arm_ctrl_default_settings(&def);
        s = &def;
    }
    if (robot_id < 1 || robot_id > ARM_MAX_ROBOTS) return ARM_ERR_RANGE;
    int rc = arm_ctrl_validate_settings(s, NULL, 0);
    if (rc != ARM_OK) return rc;
    memset(c, 0, sizeof(*c));
    c->set = *s;
    c->robot_id = robot_id;
    c->period_us = llround(s->sample_period_s * 1e6);
    c->cmd_dt_s = s->cmd_period_s;
    c->mode = ARM_CTRL_MODE_HOLDING;
    c->reason = ARM_CTRL_BRAKE_NO_PLAN;
    c->last_error = ARM_OK;
    return ARM_OK;
}

void arm_ctrl_new_mission(arm_ctrl_t *c, int64_t mission_id) {
    if (!c) return;
    c->has_mission = true;
    c->mission_id = mission_id;
    c->has_plan = false;
    memset(&c->plan, 0, sizeof(c->plan));
    c->has_time = false;
    c->first_utime = 0;
    c->last_utime = 0;
    c->cmd_dt_s = c->set.cmd_period_s;
    c->mode = ARM_CTRL_MODE_HOLDING;
    c->reason = ARM_CTRL_BRAKE_NO_PLAN;
    c->plans_accepted = 0;
    c->plans_rejected = 0;
    c->states_rejected = 0;
    c->steps = 0;
}

void arm_ctrl_count_rejection(arm_ctrl_t *c, int err) {
    if (!c) return;
    if (c->rejected_total < INT32_MAX) c->rejected_total++;
    c->last_error = err;
}

static int reject_plan(arm_ctrl_t *c, int err) {
    if (c->plans_rejected < INT32_MAX) c->plans_rejected++;
    arm_ctrl_count_rejection(c, err);
    return err;
}

static bool sane(double v, double bound) {
    return isfinite(v) && fabs(v) <= bound;
}

/* The checks of arm_ctrl_set_plan on one robot's row; n_robots is the plan's. */
int arm_ctrl_set_row(arm_ctrl_t *c, const arm_ctrl_traj_t *row, int n_robots) {
    if (!c) return ARM_ERR_INVALID;
    if (!row) return reject_plan(c, ARM_ERR_INVALID);
    if (!c->has_mission) return reject_plan(c, ARM_ERR_STATE);
    if (row->mission_id != c->mission_id) return reject_plan(c, ARM_ERR_MISMATCH);
    if (n_robots < 1 || n_robots > ARM_MAX_ROBOTS || c->robot_id > n_robots)
        return reject_plan(c, ARM_ERR_RANGE);
    if (row->horizon < 0 || row->horizon > ARM_MAX_HORIZON) return reject_plan(c, ARM_ERR_CAPACITY);
    if (row->t0_us < 0) return reject_plan(c, ARM_ERR_RANGE);
    if (c->has_plan && row->t0_us < c->plan.t0_us) return reject_plan(c, ARM_ERR_STATE);

    const int n = row->horizon;
    const double bound = c->set.max_abs_value;
    for (int l = 0; l <= n; l++)
        for (int j = 0; j < 4; j++)
            if (!sane(row->x[l][j], bound)) return reject_plan(c, ARM_ERR_INVALID);
    for (int l = 0; l < n; l++)
        for (int j = 0; j < 2; j++)
            if (!sane(row->u[l][j], bound)) return reject_plan(c, ARM_ERR_INVALID);

    arm_ctrl_traj_t *t = &c->plan;
    if (t != row) {
        t->t0_us = row->t0_us;
        t->mission_id = row->mission_id;
        t->step = row->step;
        t->horizon = n;
        t->status = row->status;
        memcpy(t->x, row->x, sizeof(double) * 4 * (size_t)(n + 1));
        memcpy(t->u, row->u, sizeof(double) * 2 * (size_t)n);
    }
    c->has_plan = true;
    if (c->plans_accepted < INT32_MAX) c->plans_accepted++;
    return ARM_OK;
}

int arm_ctrl_set_plan(arm_ctrl_t *c, const arm_plan_t *plan) {
    if (!c) return ARM_ERR_INVALID;
    if (!plan) return reject_plan(c, ARM_ERR_INVALID);
    arm_ctrl_traj_t row;
    row.t0_us = plan->utime;
    row.mission_id = plan->mission_id;
    row.step = plan->step;
    row.horizon = plan->horizon;
    row.status = (int)plan->status;
    /* the row is read only when set_row's range checks pass */
    const int i = c->robot_id - 1;
    if (plan->n_robots >= 1 && plan->n_robots <= ARM_MAX_ROBOTS && c->robot_id <= plan->n_robots &&
        plan->horizon >= 0 && plan->horizon <= ARM_MAX_HORIZON) {
        memcpy(row.x, plan->x[i], sizeof(double) * 4 * (size_t)(plan->horizon + 1));
        memcpy(row.u, plan->u[i], sizeof(double) * 2 * (size_t)plan->horizon);
    }
    return arm_ctrl_set_row(c, &row, plan->n_robots);
}

int arm_ctrl_eval(const arm_ctrl_t *c, int64_t utime, double x_ref[4], double u_ff[2], int *step) {
    if (!c || !c->has_plan || c->plan.horizon < 1) return ARM_ERR_STATE;
    const arm_ctrl_traj_t *t = &c->plan;
    const int64_t age = utime - t->t0_us;
    if (age < 0 || age >= (int64_t)t->horizon * c->period_us) return ARM_ERR_STATE;
    const int l = (int)(age / c->period_us);
    const double tau = (double)(age - (int64_t)l * c->period_us) * 1e-6;
    const double *xl = t->x[l];
    const double *ul = t->u[l];
    /* Exact double integrator solution under the constant input of step l. */
    arm_dyn_step(xl, ul, tau, x_ref);
    u_ff[0] = ul[0];
    u_ff[1] = ul[1];
    if (step) *step = l;
    return ARM_OK;
}

static double clamp(double v, double lim) {
    if (!isfinite(v))
        return 0.0; /* never command a non-finite acceleration (callers brake first) */
    if (v > lim) return lim;
    if (v < -lim) return -lim;
    return v;
}

/* Braking along the velocity direction: u = -s v with s <= 1/dt (no reversal within one
 * command period) and max(|u_x|, |u_y|) <= a_max. Returns true when already at rest. */
static bool brake(const arm_ctrl_t *c, const double x[4], double a[2]) {
    const double vx = x[1], vy = x[3];
    const double m = fmax(fabs(vx), fabs(vy));
    double s = 1.0 / c->cmd_dt_s;
    if (m > 0.0 && c->set.a_max_mps2 / m < s) s = c->set.a_max_mps2 / m;
    a[0] = clamp(-s * vx, c->set.a_max_mps2);
    a[1] = clamp(-s * vy, c->set.a_max_mps2);
    return m <= c->set.stop_speed_mps;
}

int arm_ctrl_step(arm_ctrl_t *c, int64_t utime, const double x[4], arm_ctrl_cmd_t *cmd) {
    if (!c || !cmd) return ARM_ERR_INVALID;
    memset(cmd, 0, sizeof(*cmd));
    cmd->utime = utime;
    cmd->mission_id = c->mission_id;
    cmd->robot_id = c->robot_id;
    cmd->plan_utime = c->has_plan ? c->plan.t0_us : -1;
    cmd->plan_step = -1;

    bool ok = x != NULL && utime >= 0;
    for (int j = 0; ok && j < 4; j++) ok = isfinite(x[j]);
    if (!ok) {
        if (c->states_rejected < INT32_MAX) c->states_rejected++;
        arm_ctrl_count_rejection(c, ARM_ERR_INVALID);
        c->mode = ARM_CTRL_MODE_BRAKING;
        c->reason = ARM_CTRL_BRAKE_BAD_STATE;
        cmd->mode = c->mode;
        cmd->rejected_msgs = c->rejected_total;
        return ARM_ERR_INVALID;
    }
    for (int j = 0; j < 4; j++) cmd->ref_x[j] = x[j];

    /* Command period: the spacing of successive states, once measured. */
    if (!c->has_time) {
        c->has_time = true;
        c->first_utime = utime;
    } else if (utime > c->last_utime && utime - c->last_utime <= c->period_us) {
        c->cmd_dt_s = (double)(utime - c->last_utime) * 1e-6;
    }
    c->last_utime = utime;
    if (c->steps < INT32_MAX) c->steps++;

    /* Which regime: tracking, or one of the braking reasons. */
    arm_ctrl_brake_reason_t reason = ARM_CTRL_BRAKE_NONE;
    if (!c->has_plan) {
        reason = ARM_CTRL_BRAKE_NO_PLAN;
    } else {
        const int64_t age = utime - c->plan.t0_us;
        if (age < 0)
            reason = ARM_CTRL_BRAKE_FUTURE;
        else if (age > c->set.watchdog_us)
            reason = ARM_CTRL_BRAKE_STALE;
        else if (age >= (int64_t)c->plan.horizon * c->period_us)
            reason = ARM_CTRL_BRAKE_END;
    }

    if (reason == ARM_CTRL_BRAKE_NONE) {
        double xr[4], uff[2];
        int l = 0;
        (void)arm_ctrl_eval(c, utime, xr, uff, &l); /* covered: checked above */
        double fb[2];
        fb[0] = c->set.kp_per_s2 * (xr[0] - x[0]) + c->set.kd_per_s * (xr[1] - x[1]);
        fb[1] = c->set.kp_per_s2 * (xr[2] - x[2]) + c->set.kd_per_s * (xr[3] - x[3]);
        /* Speed guard: beyond v_max, the feedback may not speed the robot up further (the
         * feed-forward is the plan's and stays exact). */
        const double v2 = x[1] * x[1] + x[3] * x[3];
        const double vm = c->set.v_max_mps * (1.0 + 1e-9);
        if (v2 > vm * vm) {
            const double along = (fb[0] * x[1] + fb[1] * x[3]) / v2;
            if (along > 0.0) {
                fb[0] -= along * x[1];
                fb[1] -= along * x[3];
            }
        }
        const double a[2] = { uff[0] + fb[0], uff[1] + fb[1] };
        if (isfinite(a[0]) && isfinite(a[1])) {
            cmd->accel_mps2[0] = clamp(a[0], c->set.a_max_mps2);
            cmd->accel_mps2[1] = clamp(a[1], c->set.a_max_mps2);
        } else { /* an absurd (finite but huge) state overflowed the feedback: brake */
            (void)brake(c, x, cmd->accel_mps2);
        }
        for (int j = 0; j < 4; j++) cmd->ref_x[j] = xr[j];
        cmd->plan_step = l;
        c->mode = ARM_CTRL_MODE_TRACKING;
    } else {
        const bool at_rest = brake(c, x, cmd->accel_mps2);
        bool fault = true;
        if (reason == ARM_CTRL_BRAKE_NO_PLAN || reason == ARM_CTRL_BRAKE_FUTURE)
            fault = utime - c->first_utime > c->set.watchdog_us;
        if (!fault)
            c->mode = ARM_CTRL_MODE_HOLDING;
        else
            c->mode = at_rest ? ARM_CTRL_MODE_STOPPED : ARM_CTRL_MODE_BRAKING;
    }
    c->reason = reason;
    cmd->mode = c->mode;
    cmd->rejected_msgs = c->rejected_total;
    return ARM_OK;
}

const char *arm_ctrl_mode_name(arm_ctrl_mode_t m) {
    switch (m) {
    case ARM_CTRL_MODE_TRACKING: return "tracking";
    case ARM_CTRL_MODE_HOLDING: return "holding";
    case ARM_CTRL_MODE_BRAKING: return "braking";
    case ARM_CTRL_MODE_STOPPED: return "stopped";
    }
    return "unknown";
}

const char *arm_ctrl_brake_reason_name(arm_ctrl_brake_reason_t r) {
    switch (r) {
    case ARM_CTRL_BRAKE_NONE: return "none";
    case ARM_CTRL_BRAKE_NO_PLAN: return "no plan";
    case ARM_CTRL_BRAKE_STALE: return "stale plan";
    case ARM_CTRL_BRAKE_END: return "plan ended";
    case ARM_CTRL_BRAKE_FUTURE: return "plan in the future";
    case ARM_CTRL_BRAKE_BAD_STATE: return "bad state";
    }
    return "unknown";
}
