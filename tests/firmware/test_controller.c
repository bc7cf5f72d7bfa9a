/* firmware/controller: tracking, exact feed-forward, saturation, watchdog, plan rejection. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "firmware/controller.h"

/* cmocka 1.1.5 compares floats only in single precision. */
#define assert_double_equal(a, b, eps)                                                 \
    do {                                                                               \
        double a_ = (a), b_ = (b);                                                     \
        if (!(fabs(a_ - b_) <= (eps)))                                                 \
            fail_msg("%s = %.17g, expected %.17g (+- %g)", #a, a_, b_, (double)(eps)); \
    } while (0)

#define T_US     1000000
#define SUBSTEPS 10
#define DT_US    (T_US / SUBSTEPS)
#define MISSION  77

/* Plans are ~18 KiB: keep them off the stack. */
static arm_plan_t g_plan;

/* Exact double integrator over dt under constant a. */
static void integrate(double x[4], const double a[2], double dt) {
    x[0] += x[1] * dt + 0.5 * a[0] * dt * dt;
    x[1] += a[0] * dt;
    x[2] += x[3] * dt + 0.5 * a[1] * dt * dt;
    x[3] += a[1] * dt;
}

/* A plan for n_robots robots, horizon n, start t0: robot i starts at x0[i] and applies
 * u(l) = input(i, l); states by the exact discrete dynamics. */
typedef void (*input_fn)(int i, int l, double u[2]);
static void make_plan(arm_plan_t *p, int n_robots, int n, int64_t t0, int64_t mission,
                      const double x0[][4], input_fn input) {
    memset(p, 0, sizeof(*p));
    p->utime = t0;
    p->mission_id = mission;
    p->step = (int)(t0 / T_US);
    p->n_robots = n_robots;
    p->horizon = n;
    p->status = ARM_PLAN_OPTIMAL;
    for (int i = 0; i < n_robots; i++) {
        double x[4];
        memcpy(x, x0[i], sizeof(x));
        memcpy(p->x[i][0], x, sizeof(x));
        for (int l = 0; l < n; l++) {
            double u[2];
            input(i, l, u);
            p->u[i][l][0] = u[0];
            p->u[i][l][1] = u[1];
            integrate(x, u, 1.0);
            memcpy(p->x[i][l + 1], x, sizeof(x));
        }
    }
}

static void wiggly_input(int i, int l, double u[2]) {
    u[0] = 4.0 * sin(0.7 * l + i);
    u[1] = -3.0 * cos(0.45 * l - i);
    if (l % 5 == 4) u[0] = 5.0; /* at the bound */
}

static void zero_input(int i, int l, double u[2]) {
    (void)i;
    (void)l;
    u[0] = u[1] = 0.0;
}

static void full_input(int i, int l, double u[2]) {
    (void)i;
    (void)l;
    u[0] = 5.0;
    u[1] = -5.0;
}

static void new_ctrl(arm_ctrl_t *c, int id) {
    assert_int_equal(arm_ctrl_init(c, id, NULL), ARM_OK);
    arm_ctrl_new_mission(c, MISSION);
}

/* ---------------------------------------------------------------- settings, init */

static void test_defaults_are_valid(void **st) {
    (void)st;
    arm_ctrl_settings_t s;
    arm_ctrl_default_settings(&s);
    char err[128];
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_OK);
    assert_double_equal(s.a_max_mps2, 5.0, 0);
    assert_double_equal(s.v_max_mps, 2.5, 0);
    assert_true(s.watchdog_us == 2 * T_US);
    assert_double_equal(s.sample_period_s, 1.0, 0);
}

static void test_validator_names_the_field(void **st) {
    (void)st;
    arm_ctrl_settings_t s;
    char err[128];
    arm_ctrl_default_settings(&s);
    s.kp_per_s2 = -1.0;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "kp_per_s2"));
    arm_ctrl_default_settings(&s);
    s.kd_per_s = NAN;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "kd_per_s"));
    arm_ctrl_default_settings(&s);
    s.a_max_mps2 = 0.0;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "a_max_mps2"));
    arm_ctrl_default_settings(&s);
    s.v_max_mps = INFINITY;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "v_max_mps"));
    arm_ctrl_default_settings(&s);
    s.watchdog_us = 0;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "watchdog_us"));
    arm_ctrl_default_settings(&s);
    s.sample_period_s = 0.0;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "sample_period_s"));
    arm_ctrl_default_settings(&s);
    s.cmd_period_s = 2.0;
    assert_int_equal(arm_ctrl_validate_settings(&s, err, sizeof(err)), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "cmd_period_s"));
    assert_int_equal(arm_ctrl_validate_settings(NULL, err, sizeof(err)), ARM_ERR_RANGE);
}

static void test_init_checks_robot_id(void **st) {
    (void)st;
    arm_ctrl_t c;
    assert_int_equal(arm_ctrl_init(&c, 0, NULL), ARM_ERR_RANGE);
    assert_int_equal(arm_ctrl_init(&c, ARM_MAX_ROBOTS + 1, NULL), ARM_ERR_RANGE);
    assert_int_equal(arm_ctrl_init(NULL, 1, NULL), ARM_ERR_INVALID);
    arm_ctrl_settings_t s;
    arm_ctrl_default_settings(&s);
    s.a_max_mps2 = -1;
    assert_int_equal(arm_ctrl_init(&c, 1, &s), ARM_ERR_RANGE);
    assert_int_equal(arm_ctrl_init(&c, ARM_MAX_ROBOTS, NULL), ARM_OK);
    assert_false(c.has_mission);
    assert_false(c.has_plan);
}

/* ---------------------------------------------------------------- tracking */

/* Fixture: robot 2 of a two-robot plan with inputs up to the bound, started on the plan and
 * integrated exactly at 10 substeps. Assert: u = u_ff and the sampled states are hit. */
static void test_exact_tracking_from_on_plan_start(void **st) {
    (void)st;
    const double x0[2][4] = { { 1.0, 0.0, 1.0, 0.0 }, { 0.7, -0.3, 2.2, 0.4 } };
    const int n = 12;
    make_plan(&g_plan, 2, n, 0, MISSION, x0, wiggly_input);
    arm_ctrl_settings_t set;
    arm_ctrl_default_settings(&set);
    set.watchdog_us = 100 * (int64_t)T_US; /* one plan for the whole run */
    arm_ctrl_t c;
    assert_int_equal(arm_ctrl_init(&c, 2, &set), ARM_OK);
    arm_ctrl_new_mission(&c, MISSION);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);

    double x[4];
    memcpy(x, x0[1], sizeof(x));
    arm_ctrl_cmd_t cmd;
    for (int l = 0; l < n; l++) {
        for (int j = 0; j < 4; j++) assert_double_equal(x[j], g_plan.x[1][l][j], 1e-9);
        for (int s = 0; s < SUBSTEPS; s++) {
            int64_t t = (int64_t)l * T_US + (int64_t)s * DT_US;
            assert_int_equal(arm_ctrl_step(&c, t, x, &cmd), ARM_OK);
            assert_int_equal(cmd.mode, ARM_CTRL_MODE_TRACKING);
            assert_int_equal(cmd.plan_step, l);
            assert_true(cmd.plan_utime == 0);
            assert_true(cmd.utime == t);
            assert_double_equal(cmd.accel_mps2[0], g_plan.u[1][l][0], 1e-9);
            assert_double_equal(cmd.accel_mps2[1], g_plan.u[1][l][1], 1e-9);
            integrate(x, cmd.accel_mps2, DT_US * 1e-6);
        }
    }
    for (int j = 0; j < 4; j++) assert_double_equal(x[j], g_plan.x[1][n][j], 1e-9);
    assert_int_equal(c.rejected_total, 0);
}

/* Receding horizon as in the sim: every period a new plan from the measured state. */
static void test_exact_tracking_receding_horizon(void **st) {
    (void)st;
    double x0[1][4] = { { 3.5, 0.0, 0.5, 0.0 } };
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    double x[4];
    memcpy(x, x0[0], sizeof(x));
    arm_ctrl_cmd_t cmd;
    for (int k = 0; k < 8; k++) {
        memcpy(x0[0], x, sizeof(x));
        make_plan(&g_plan, 1, 5, (int64_t)k * T_US, MISSION, x0, wiggly_input);
        assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
        for (int s = 0; s < SUBSTEPS; s++) {
            assert_int_equal(arm_ctrl_step(&c, (int64_t)k * T_US + s * DT_US, x, &cmd), ARM_OK);
            assert_int_equal(cmd.plan_step, 0);
            integrate(x, cmd.accel_mps2, DT_US * 1e-6);
        }
        for (int j = 0; j < 4; j++) assert_double_equal(x[j], g_plan.x[0][1][j], 1e-9);
    }
}

/* A straight reference at constant velocity, re-sent every period (shifted start), tracked
 * from a start 0.3 m / 0.2 m/s off: the error decays below 1e-3 within 10 s. */
static void test_converges_from_perturbed_start(void **st) {
    (void)st;
    const double ref0[4] = { 0.5, 0.4, 1.0, 0.25 };
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    double x[4] = { ref0[0] + 0.3, ref0[1] - 0.2, ref0[2] - 0.25, ref0[3] + 0.2 };
    const double e0 = fabs(x[0] - ref0[0]) + fabs(x[2] - ref0[2]);
    arm_ctrl_cmd_t cmd;
    double err = 0.0;
    for (int k = 0; k < 12; k++) {
        double xk[1][4] = { { ref0[0] + ref0[1] * k, ref0[1], ref0[2] + ref0[3] * k, ref0[3] } };
        make_plan(&g_plan, 1, 3, (int64_t)k * T_US, MISSION, xk, zero_input);
        assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
        for (int s = 0; s < SUBSTEPS; s++) {
            assert_int_equal(arm_ctrl_step(&c, (int64_t)k * T_US + s * DT_US, x, &cmd), ARM_OK);
            assert_int_equal(cmd.mode, ARM_CTRL_MODE_TRACKING);
            assert_true(fabs(cmd.accel_mps2[0]) <= 5.0 && fabs(cmd.accel_mps2[1]) <= 5.0);
            integrate(x, cmd.accel_mps2, DT_US * 1e-6);
        }
        const double t = k + 1.0;
        err = fabs(x[0] - (ref0[0] + ref0[1] * t)) + fabs(x[1] - ref0[1]) +
              fabs(x[2] - (ref0[2] + ref0[3] * t)) + fabs(x[3] - ref0[3]);
        if (k == 1) assert_true(err < e0 + 0.4); /* no blow-up */
    }
    assert_true(err < 1e-3);
}

static void test_saturation_per_axis(void **st) {
    (void)st;
    const double x0[1][4] = { { 3.0, 0.0, 3.0, 0.0 } };
    make_plan(&g_plan, 1, 2, 0, MISSION, x0, full_input);
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    arm_ctrl_cmd_t cmd;
    /* Behind the plan in x (feedback pushes +x beyond u_ff = 5), ahead in y (pushes -y). */
    double x[4] = { 2.0, -1.0, 4.0, 1.0 };
    assert_int_equal(arm_ctrl_step(&c, 0, x, &cmd), ARM_OK);
    assert_double_equal(cmd.accel_mps2[0], 5.0, 0);
    assert_double_equal(cmd.accel_mps2[1], -5.0, 0);
    /* Far ahead in x: feedback wins over u_ff and saturates at -5. */
    double x2[4] = { 6.0, 1.0, 3.0, 0.0 };
    assert_int_equal(arm_ctrl_step(&c, DT_US, x2, &cmd), ARM_OK);
    assert_double_equal(cmd.accel_mps2[0], -5.0, 0);
    /* Custom bound. */
    arm_ctrl_settings_t s;
    arm_ctrl_default_settings(&s);
    s.a_max_mps2 = 2.0;
    assert_int_equal(arm_ctrl_init(&c, 1, &s), ARM_OK);
    arm_ctrl_new_mission(&c, MISSION);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    assert_int_equal(arm_ctrl_step(&c, 0, x0[0], &cmd), ARM_OK);
    assert_double_equal(cmd.accel_mps2[0], 2.0, 0);
    assert_double_equal(cmd.accel_mps2[1], -2.0, 0);
}

static void test_speed_guard_never_pushes_beyond_v_max(void **st) {
    (void)st;
    const double x0[1][4] = { { 1.0, 0.0, 1.0, 0.0 } };
    make_plan(&g_plan, 1, 3, 0, MISSION, x0, zero_input);
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    /* Moving at 3 m/s along -x, far on the +x side: feedback wants to go faster along -x. */
    double x[4] = { 4.0, -3.0, 1.0, 0.0 };
    arm_ctrl_cmd_t cmd;
    assert_int_equal(arm_ctrl_step(&c, 0, x, &cmd), ARM_OK);
    const double along = cmd.accel_mps2[0] * x[1] + cmd.accel_mps2[1] * x[3];
    assert_true(along <= 1e-12);
}

/* ---------------------------------------------------------------- evaluation */

static void test_evaluation_between_samples(void **st) {
    (void)st;
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    memset(&g_plan, 0, sizeof(g_plan));
    g_plan.utime = 5 * T_US;
    g_plan.mission_id = MISSION;
    g_plan.n_robots = 1;
    g_plan.horizon = 2;
    const double xa[4] = { 1.0, 1.0, 2.0, -1.0 };
    const double ua[2] = { 2.0, -4.0 };
    memcpy(g_plan.x[0][0], xa, sizeof(xa));
    g_plan.u[0][0][0] = ua[0];
    g_plan.u[0][0][1] = ua[1];
    /* Sample 1 deliberately not A x + B u: evaluation restarts from it in step 1. */
    const double xb[4] = { 3.0, 0.5, 0.0, 0.0 };
    memcpy(g_plan.x[0][1], xb, sizeof(xb));
    g_plan.u[0][1][0] = -1.0;
    g_plan.u[0][1][1] = 1.5;
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);

    double xr[4], uf[2];
    int l = -1;
    const double tau = 0.35;
    assert_int_equal(arm_ctrl_eval(&c, 5 * T_US + 350000, xr, uf, &l), ARM_OK);
    assert_int_equal(l, 0);
    assert_double_equal(xr[0], 1.0 + 1.0 * tau + 0.5 * 2.0 * tau * tau, 1e-12);
    assert_double_equal(xr[1], 1.0 + 2.0 * tau, 1e-12);
    assert_double_equal(xr[2], 2.0 - 1.0 * tau - 0.5 * 4.0 * tau * tau, 1e-12);
    assert_double_equal(xr[3], -1.0 - 4.0 * tau, 1e-12);
    assert_double_equal(uf[0], 2.0, 0);
    assert_double_equal(uf[1], -4.0, 0);

    /* At a sample instant, the next step's sample and input. */
    assert_int_equal(arm_ctrl_eval(&c, 6 * T_US, xr, uf, &l), ARM_OK);
    assert_int_equal(l, 1);
    for (int j = 0; j < 4; j++) assert_double_equal(xr[j], xb[j], 0);
    assert_double_equal(uf[0], -1.0, 0);
    assert_int_equal(arm_ctrl_eval(&c, 6 * T_US + 800000, xr, uf, &l), ARM_OK);
    assert_double_equal(xr[0], 3.0 + 0.5 * 0.8 - 0.5 * 0.64, 1e-12);
    assert_double_equal(xr[3], 1.5 * 0.8, 1e-12);

    /* Outside [t0, t0 + N T). */
    assert_int_equal(arm_ctrl_eval(&c, 5 * T_US - 1, xr, uf, &l), ARM_ERR_STATE);
    assert_int_equal(arm_ctrl_eval(&c, 7 * T_US, xr, uf, &l), ARM_ERR_STATE);

    /* The command on the reference is the feed-forward, and it reports the reference. */
    arm_ctrl_cmd_t cmd;
    assert_int_equal(arm_ctrl_eval(&c, 5 * T_US + 350000, xr, uf, &l), ARM_OK);
    assert_int_equal(arm_ctrl_step(&c, 5 * T_US + 350000, xr, &cmd), ARM_OK);
    assert_double_equal(cmd.accel_mps2[0], 2.0, 1e-12);
    assert_double_equal(cmd.accel_mps2[1], -4.0, 1e-12);
    assert_double_equal(cmd.ref_x[1], xr[1], 0);
}

/* ---------------------------------------------------------------- watchdog */

static void test_watchdog_brakes_after_two_periods(void **st) {
    (void)st;
    const double x0[1][4] = { { 1.0, 2.0, 1.0, 1.0 } };
    make_plan(&g_plan, 1, 10, 0, MISSION, x0, zero_input);
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    double x[4];
    memcpy(x, x0[0], sizeof(x));
    arm_ctrl_cmd_t cmd;
    int64_t t = 0;
    /* Fixture: no new plan. Up to and including t0 + 2 T: tracking. */
    for (; t <= 2 * T_US; t += DT_US) {
        assert_int_equal(arm_ctrl_step(&c, t, x, &cmd), ARM_OK);
        assert_int_equal(cmd.mode, ARM_CTRL_MODE_TRACKING);
        integrate(x, cmd.accel_mps2, DT_US * 1e-6);
    }
    /* After: braking along the velocity, never reversing, at most a_max per axis. */
    int braking = 0;
    double vprev = hypot(x[1], x[3]);
    for (; t <= 6 * T_US; t += DT_US) {
        const double dir = atan2(x[3], x[1]);
        assert_int_equal(arm_ctrl_step(&c, t, x, &cmd), ARM_OK);
        assert_true(cmd.plan_step == -1);
        assert_true(fabs(cmd.accel_mps2[0]) <= 5.0 + 1e-12);
        assert_true(fabs(cmd.accel_mps2[1]) <= 5.0 + 1e-12);
        if (cmd.mode == ARM_CTRL_MODE_BRAKING) {
            braking++;
            const double vx0 = x[1], vy0 = x[3];
            integrate(x, cmd.accel_mps2, DT_US * 1e-6);
            assert_true(x[1] * vx0 >= -1e-12 && x[3] * vy0 >= -1e-12); /* no reversal */
            if (hypot(x[1], x[3]) > 1e-9)
                assert_double_equal(atan2(x[3], x[1]), dir, 1e-9); /* straight line */
        } else {
            assert_int_equal(cmd.mode, ARM_CTRL_MODE_STOPPED);
            integrate(x, cmd.accel_mps2, DT_US * 1e-6);
        }
        assert_true(hypot(x[1], x[3]) <= vprev + 1e-12);
        vprev = hypot(x[1], x[3]);
    }
    /* 2 m/s at 5 m/s^2 along the dominant axis: 0.4 s, 4 substeps (+1 to land on 0). */
    assert_true(braking >= 4 && braking <= 5);
    assert_int_equal(c.mode, ARM_CTRL_MODE_STOPPED);
    assert_int_equal(c.reason, ARM_CTRL_BRAKE_STALE);
    assert_double_equal(x[1], 0.0, 1e-9);
    assert_double_equal(x[3], 0.0, 1e-9);

    /* A new plan brings it back to tracking. */
    const double xk[1][4] = { { x[0], x[1], x[2], x[3] } };
    make_plan(&g_plan, 1, 3, t, MISSION, xk, zero_input);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    assert_int_equal(arm_ctrl_step(&c, t, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_TRACKING);
}

static void test_watchdog_without_any_plan(void **st) {
    (void)st;
    arm_ctrl_t c;
    new_ctrl(&c, 3);
    double x[4] = { 2.0, 0.0, 2.0, 0.0 };
    arm_ctrl_cmd_t cmd;
    /* The mission's first state at 10 s: holding for two periods, then stopped. */
    const int64_t t0 = 10 * T_US;
    assert_int_equal(arm_ctrl_step(&c, t0, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_HOLDING);
    assert_true(cmd.plan_utime == -1);
    assert_double_equal(cmd.accel_mps2[0], 0.0, 0);
    assert_int_equal(arm_ctrl_step(&c, t0 + 2 * T_US, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_HOLDING);
    assert_int_equal(arm_ctrl_step(&c, t0 + 2 * T_US + DT_US, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_STOPPED);
    /* Moving without a plan: braking, then stopped. */
    x[1] = -1.0;
    assert_int_equal(arm_ctrl_step(&c, t0 + 2 * T_US + 2 * DT_US, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_BRAKING);
    assert_double_equal(cmd.accel_mps2[0], 5.0, 0);
    assert_double_equal(cmd.accel_mps2[1], 0.0, 0);
    /* Slow: stops within one command period (dt measured = 0.1 s). */
    x[1] = -0.2;
    assert_int_equal(arm_ctrl_step(&c, t0 + 2 * T_US + 3 * DT_US, x, &cmd), ARM_OK);
    assert_double_equal(cmd.accel_mps2[0], 2.0, 1e-9);
}

static void test_plan_end_passed_brakes(void **st) {
    (void)st;
    const double x0[1][4] = { { 1.0, 1.0, 1.0, 0.0 } };
    make_plan(&g_plan, 1, 1, 0, MISSION, x0, zero_input);
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    arm_ctrl_cmd_t cmd;
    double x[4] = { 1.9, 1.0, 1.0, 0.0 };
    assert_int_equal(arm_ctrl_step(&c, 900000, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_TRACKING);
    x[0] = 2.0;
    assert_int_equal(arm_ctrl_step(&c, T_US, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_BRAKING);
    assert_int_equal(c.reason, ARM_CTRL_BRAKE_END);
    assert_double_equal(cmd.accel_mps2[0], -5.0, 0);
    /* Horizon 0: accepted, but there is nothing to track. */
    make_plan(&g_plan, 1, 0, T_US, MISSION, x0, zero_input);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    assert_int_equal(arm_ctrl_step(&c, T_US + DT_US, x, &cmd), ARM_OK);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_BRAKING);
}

/* ---------------------------------------------------------------- rejection */

static void expect_rejected(arm_ctrl_t *c, const arm_plan_t *p, int code) {
    const int32_t before = c->rejected_total, pr = c->plans_rejected;
    const int64_t t0 = c->plan.t0_us;
    const bool had = c->has_plan;
    assert_int_equal(arm_ctrl_set_plan(c, p), code);
    assert_int_equal(c->rejected_total, before + 1);
    assert_int_equal(c->plans_rejected, pr + 1);
    assert_int_equal(c->last_error, code);
    assert_true(c->has_plan == had);
    assert_true(c->plan.t0_us == t0); /* the current plan stays */
}

static void test_rejects_bad_trajectories(void **st) {
    (void)st;
    const double x0[2][4] = { { 1.0, 0.0, 1.0, 0.0 }, { 3.0, 0.0, 3.0, 0.0 } };
    arm_ctrl_t c;
    assert_int_equal(arm_ctrl_init(&c, 2, NULL), ARM_OK);
    make_plan(&g_plan, 2, 4, 3 * T_US, MISSION, x0, zero_input);
    expect_rejected(&c, &g_plan, ARM_ERR_STATE); /* no mission yet */
    arm_ctrl_new_mission(&c, MISSION);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    assert_true(c.plan.t0_us == 3 * T_US);

    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.x[1][2][0] = NAN; /* NaN state of this robot */
    expect_rejected(&c, &g_plan, ARM_ERR_INVALID);
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.u[1][3][1] = INFINITY; /* infinite input */
    expect_rejected(&c, &g_plan, ARM_ERR_INVALID);
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.x[1][1][1] = 1e9; /* absurd */
    expect_rejected(&c, &g_plan, ARM_ERR_INVALID);
    make_plan(&g_plan, 1, 4, 4 * T_US, MISSION, x0, zero_input); /* robot 2 not in it */
    expect_rejected(&c, &g_plan, ARM_ERR_RANGE);
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.n_robots = ARM_MAX_ROBOTS + 1;
    expect_rejected(&c, &g_plan, ARM_ERR_RANGE);
    g_plan.n_robots = 0;
    expect_rejected(&c, &g_plan, ARM_ERR_RANGE);
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.horizon = ARM_MAX_HORIZON + 1;
    expect_rejected(&c, &g_plan, ARM_ERR_CAPACITY);
    g_plan.horizon = -1;
    expect_rejected(&c, &g_plan, ARM_ERR_CAPACITY);
    make_plan(&g_plan, 2, 4, 2 * T_US, MISSION, x0, zero_input); /* older start time */
    expect_rejected(&c, &g_plan, ARM_ERR_STATE);
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION + 1, x0, zero_input); /* other mission */
    expect_rejected(&c, &g_plan, ARM_ERR_MISMATCH);
    make_plan(&g_plan, 2, 4, -5, MISSION, x0, zero_input);
    expect_rejected(&c, &g_plan, ARM_ERR_RANGE);
    expect_rejected(&c, NULL, ARM_ERR_INVALID);

    /* Only this robot's row matters to the tracker; beyond the horizon nothing is read. */
    make_plan(&g_plan, 2, 4, 4 * T_US, MISSION, x0, zero_input);
    g_plan.x[0][1][0] = NAN;
    g_plan.x[1][5][0] = NAN;
    g_plan.u[1][4][0] = NAN;
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    /* Same start time again: replaces. */
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    assert_int_equal(c.plans_accepted, 3);
    assert_int_equal(c.plans_rejected, 12); /* the first was before the mission */
    assert_int_equal(c.rejected_total, 13);

    /* A new mission keeps the lifetime count, drops the plan and the per-mission counts. */
    arm_ctrl_new_mission(&c, MISSION + 1);
    assert_false(c.has_plan);
    assert_int_equal(c.plans_rejected, 0);
    assert_int_equal(c.rejected_total, 13);
    arm_ctrl_cmd_t cmd;
    double x[4] = { 3.0, 0.0, 3.0, 0.0 };
    assert_int_equal(arm_ctrl_step(&c, 0, x, &cmd), ARM_OK);
    assert_int_equal(cmd.rejected_msgs, 13);
    assert_true(cmd.mission_id == MISSION + 1);
}

static void test_rejects_bad_state(void **st) {
    (void)st;
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    arm_ctrl_cmd_t cmd;
    double x[4] = { 1.0, NAN, 1.0, 0.0 };
    assert_int_equal(arm_ctrl_step(&c, 0, x, &cmd), ARM_ERR_INVALID);
    assert_int_equal(cmd.mode, ARM_CTRL_MODE_BRAKING);
    assert_double_equal(cmd.accel_mps2[0], 0.0, 0);
    assert_double_equal(cmd.accel_mps2[1], 0.0, 0);
    assert_int_equal(cmd.rejected_msgs, 1);
    assert_int_equal(c.states_rejected, 1);
    x[1] = 0.0;
    assert_int_equal(arm_ctrl_step(&c, -1, x, &cmd), ARM_ERR_INVALID);
    assert_int_equal(arm_ctrl_step(&c, 0, NULL, &cmd), ARM_ERR_INVALID);
    assert_int_equal(cmd.rejected_msgs, 3);
    assert_int_equal(arm_ctrl_step(&c, 0, x, NULL), ARM_ERR_INVALID);
    assert_int_equal(arm_ctrl_step(&c, 0, x, &cmd), ARM_OK);
}

/* Fuzz finding F4: a finite but absurd state overflowed the feedback into a NaN command. */
static void test_absurd_state_gives_a_finite_bounded_command(void **st) {
    (void)st;
    const double x0[1][4] = { { 3.0, 0.0, 3.0, 0.0 } };
    make_plan(&g_plan, 1, 2, 0, MISSION, x0, zero_input);
    arm_ctrl_t c;
    new_ctrl(&c, 1);
    assert_int_equal(arm_ctrl_set_plan(&c, &g_plan), ARM_OK);
    arm_ctrl_cmd_t cmd;
    double x[4] = { -1e308, 1.0, 0.5, -1e27 };
    assert_int_equal(arm_ctrl_step(&c, DT_US, x, &cmd), ARM_OK);
    for (int j = 0; j < 2; j++) {
        assert_true(isfinite(cmd.accel_mps2[j]));
        assert_true(fabs(cmd.accel_mps2[j]) <= 5.0);
    }
}

static void test_names(void **st) {
    (void)st;
    assert_string_equal(arm_ctrl_mode_name(ARM_CTRL_MODE_STOPPED), "stopped");
    assert_string_equal(arm_ctrl_brake_reason_name(ARM_CTRL_BRAKE_STALE), "stale plan");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_are_valid),
        cmocka_unit_test(test_validator_names_the_field),
        cmocka_unit_test(test_init_checks_robot_id),
        cmocka_unit_test(test_exact_tracking_from_on_plan_start),
        cmocka_unit_test(test_exact_tracking_receding_horizon),
        cmocka_unit_test(test_converges_from_perturbed_start),
        cmocka_unit_test(test_saturation_per_axis),
        cmocka_unit_test(test_speed_guard_never_pushes_beyond_v_max),
        cmocka_unit_test(test_evaluation_between_samples),
        cmocka_unit_test(test_watchdog_brakes_after_two_periods),
        cmocka_unit_test(test_watchdog_without_any_plan),
        cmocka_unit_test(test_plan_end_passed_brakes),
        cmocka_unit_test(test_rejects_bad_trajectories),
        cmocka_unit_test(test_rejects_bad_state),
        cmocka_unit_test(test_absurd_state_gives_a_finite_bounded_command),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
