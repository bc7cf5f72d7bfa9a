/* core/dynamics: the exact discretisation of the double integrator, its coefficients, the
 * evaluation order every caller shares, and the reach intervals. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "core/dynamics.h"

#define assert_double_equal(a, b, eps)                                                 \
    do {                                                                               \
        double a_ = (a), b_ = (b);                                                     \
        if (!(fabs(a_ - b_) <= (eps)))                                                 \
            fail_msg("%s = %.17g, expected %.17g (+- %g)", #a, a_, b_, (double)(eps)); \
    } while (0)

static void test_step_is_the_closed_form_per_axis(void **st) {
    (void)st;
    const double x[4] = { 1.0, 2.0, -3.0, 0.5 }, u[2] = { 4.0, -1.0 };
    double y[4];
    arm_dyn_step(x, u, 0.5, y);
    assert_double_equal(y[0], 1.0 + 2.0 * 0.5 + 0.5 * 4.0 * 0.25, 0.0);
    assert_double_equal(y[1], 2.0 + 4.0 * 0.5, 0.0);
    assert_double_equal(y[2], -3.0 + 0.5 * 0.5 - 0.5 * 0.25, 0.0);
    assert_double_equal(y[3], 0.5 - 0.5, 0.0);
}

/* Ten substeps of dt equal one step of 10 dt (to rounding): the discretisation is exact. */
static void test_substeps_compose_to_one_step(void **st) {
    (void)st;
    const double x0[4] = { 0.3, -1.2, 6.1, 2.2 }, u[2] = { -4.5, 3.7 };
    double a[4], b[4];
    memcpy(a, x0, sizeof a);
    for (int k = 0; k < 10; k++) arm_dyn_step(a, u, 0.1, a);
    arm_dyn_step(x0, u, 1.0, b);
    for (int c = 0; c < 4; c++) assert_double_equal(a[c], b[c], 1e-12);
}

/* The evaluation order is the sim's old one (r + v dt + ((0.5 u) dt) dt), bit for bit: the
 * in-process runner and the LCM processes, the host and the target firmware agree on it. */
static void test_step_keeps_the_historical_evaluation_order(void **st) {
    (void)st;
    const double x[4] = { 0.1, 0.7, 0.3, -0.9 }, u[2] = { 0.37, -4.99 };
    const double dt = 0.1;
    volatile double vdt = dt; /* no constant folding of the reference */
    double y[4];
    arm_dyn_step(x, u, dt, y);
    assert_true(y[0] == x[0] + x[1] * vdt + 0.5 * u[0] * vdt * vdt);
    assert_true(y[1] == x[1] + u[0] * vdt);
    assert_true(y[2] == x[2] + x[3] * vdt + 0.5 * u[1] * vdt * vdt);
    assert_true(y[3] == x[3] + u[1] * vdt);
}

static void test_step_may_write_in_place(void **st) {
    (void)st;
    double x[4] = { 1.0, 1.0, 2.0, -1.0 }, ref[4];
    const double u[2] = { 2.0, 2.0 };
    arm_dyn_step(x, u, 1.0, ref);
    arm_dyn_step(x, u, 1.0, x);
    assert_memory_equal(x, ref, sizeof x);
}

/* With T = 1 s (every shipped scenario) the MILP's coefficient form
 * r + dt v + (dt^2/2) u gives the same bits as the step. */
static void test_coefficients_agree_with_the_step_at_one_second(void **st) {
    (void)st;
    arm_dyn_coeffs_t c = arm_dyn_coeffs(1.0);
    assert_double_equal(c.pos_per_vel_s, 1.0, 0.0);
    assert_double_equal(c.pos_per_input_s2, 0.5, 0.0);
    assert_double_equal(c.vel_per_input_s, 1.0, 0.0);
    const double x[4] = { 2.25, -1.3, 4.7, 2.49 }, u[2] = { 3.3, -0.7 };
    double y[4];
    arm_dyn_step(x, u, 1.0, y);
    assert_true(y[0] == x[0] + c.pos_per_vel_s * x[1] + c.pos_per_input_s2 * u[0]);
    assert_true(y[2] == x[2] + c.pos_per_vel_s * x[3] + c.pos_per_input_s2 * u[1]);
    c = arm_dyn_coeffs(0.2);
    assert_double_equal(c.pos_per_input_s2, 0.02, 1e-17);
}

static void test_reach_accelerates_until_the_speed_cap(void **st) {
    (void)st;
    double lo[5], hi[5], vlo[5], vhi[5];
    arm_dyn_reach_axis(1.0, 0.0, 1.0, 5.0, 2.5, 4, lo, hi, vlo, vhi);
    assert_double_equal(vhi[1], 2.5, 0.0);
    assert_double_equal(vlo[1], -2.5, 0.0);
    assert_double_equal(hi[1], 1.0 + 1.25, 1e-15);
    assert_double_equal(hi[4], 1.0 + 1.25 + 3 * 2.5, 1e-15);
    assert_double_equal(lo[4], 1.0 - 1.25 - 3 * 2.5, 1e-15);
}

/* Every trajectory of bounded input and speed stays inside the reach interval. */
static void test_reach_contains_bang_bang_trajectories(void **st) {
    (void)st;
    enum { N = 8 };
    double lo[N + 1], hi[N + 1], vlo[N + 1], vhi[N + 1];
    arm_dyn_reach_axis(3.0, 1.0, 1.0, 5.0, 2.5, N, lo, hi, vlo, vhi);
    for (unsigned pat = 0; pat < (1u << N); pat++) {
        double x[4] = { 3.0, 1.0, 0.0, 0.0 };
        for (int l = 0; l < N; l++) {
            double want = (pat >> l & 1u) ? 5.0 : -5.0;
            /* the largest input keeping |v| <= v_max */
            double umax = (2.5 - x[1]), umin = (-2.5 - x[1]);
            double a = want > umax ? umax : want < umin ? umin : want;
            const double u[2] = { a, 0.0 };
            arm_dyn_step(x, u, 1.0, x);
            assert_true(x[0] >= lo[l + 1] - 1e-12 && x[0] <= hi[l + 1] + 1e-12);
            assert_true(x[1] >= vlo[l + 1] - 1e-12 && x[1] <= vhi[l + 1] + 1e-12);
        }
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_is_the_closed_form_per_axis),
        cmocka_unit_test(test_substeps_compose_to_one_step),
        cmocka_unit_test(test_step_keeps_the_historical_evaluation_order),
        cmocka_unit_test(test_step_may_write_in_place),
        cmocka_unit_test(test_coefficients_agree_with_the_step_at_one_second),
        cmocka_unit_test(test_reach_accelerates_until_the_speed_cap),
        cmocka_unit_test(test_reach_contains_bang_bang_trajectories),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
