/* Tests of core/polytope: H-polygons, Minkowski sum, Pontryagin difference, and the paper's
 * robust sets built generally, compared with the specialised forms of core/geometry. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "core/geometry.h"
#include "core/polytope.h"
#include "core/rng.h"
#include "core/scenario.h"

/* cmocka 1.1.5 compares floats only in single precision. */
#define assert_double_equal(a, b, eps)                                                 \
    do {                                                                               \
        double a_ = (a), b_ = (b);                                                     \
        if (!(fabs(a_ - b_) <= (eps)))                                                 \
            fail_msg("%s = %.17g, expected %.17g (+- %g)", #a, a_, b_, (double)(eps)); \
    } while (0)

static void box_has_four_facets_and_its_area(void **state) {
    (void)state;
    arm_poly_t b;
    assert_int_equal(arm_poly_box(&b, 1.0, 3.0, -1.0, 0.5), ARM_OK);
    assert_int_equal(b.n, 4);
    assert_double_equal(arm_poly_area(&b), 3.0, 1e-12);
    assert_true(arm_poly_contains(&b, 2.0, 0.0, 0.0));
    assert_true(arm_poly_contains(&b, 3.0, 0.5, 1e-12)); /* corner */
    assert_false(arm_poly_contains(&b, 3.01, 0.0, 1e-9));
    assert_int_equal(arm_poly_box(&b, 1.0, 1.0, 0.0, 1.0), ARM_ERR_INVALID);
}

static void octagon_vertices_lie_on_the_circle_at_multiples_of_45_deg(void **state) {
    (void)state;
    arm_poly_t o;
    double vx[ARM_POLY_MAX_FACETS], vy[ARM_POLY_MAX_FACETS];
    assert_int_equal(arm_poly_regular(&o, 8, 4.0, 0.0), ARM_OK);
    int n = arm_poly_vertices(&o, vx, vy);
    assert_int_equal(n, 8);
    int hits = 0;
    for (int k = 0; k < n; k++) {
        assert_double_equal(hypot(vx[k], vy[k]), 4.0, 1e-9);
        double a = atan2(vy[k], vx[k]) / (M_PI / 4.0);
        assert_double_equal(a, round(a), 1e-9);
        hits++;
    }
    assert_int_equal(hits, 8);
    assert_double_equal(arm_poly_area(&o), 2.0 * sqrt(2.0) * 16.0, 1e-9);
}

static void octagon_equals_the_geometry_octagon(void **state) {
    (void)state;
    arm_poly_t o;
    arm_octagon_t g;
    assert_int_equal(arm_poly_regular(&o, 8, 4.0, 0.0), ARM_OK);
    arm_geom_octagon(4.0, &g);
    arm_rng_t r;
    arm_rng_init(&r, 11);
    for (int i = 0; i < 20000; i++) {
        double x = 10.0 * arm_rng_uniform01(&r) - 5.0, y = 10.0 * arm_rng_uniform01(&r) - 5.0;
        assert_int_equal(arm_poly_contains(&o, x, y, 1e-12),
                         arm_geom_octagon_contains(&g, x, y, 1e-12));
    }
}

static void minkowski_of_boxes_adds_half_widths(void **state) {
    (void)state;
    arm_poly_t a, b, s;
    assert_int_equal(arm_poly_box_centred(&a, 1.0, 2.0, 0.205, 0.145), ARM_OK);
    assert_int_equal(arm_poly_box_centred(&b, 0.0, 0.0, 1.0, 1.0), ARM_OK);
    assert_int_equal(arm_poly_minkowski(&a, &b, &s), ARM_OK);
    assert_int_equal(s.n, 4);
    assert_double_equal(arm_poly_support(&s, 1, 0), 1.0 + 1.205, 1e-12);
    assert_double_equal(arm_poly_support(&s, 0, -1), -(2.0 - 1.145), 1e-12);
}

static void safety_region_built_generally_equals_the_planner_box(void **state) {
    (void)state;
    arm_params_t p;
    arm_params_default(&p);
    arm_poly_t body, motion, robot, rbar, safe;
    assert_int_equal(
        arm_poly_box_centred(&body, 3.5, 2.5, p.human_size_x_m / 2, p.human_size_y_m / 2), ARM_OK);
    assert_int_equal(arm_poly_box_centred(&motion, 0, 0, 1.0, 1.0), ARM_OK); /* one cell */
    assert_int_equal(arm_poly_box_centred(&robot, 0, 0, p.robot_size_m / 2, p.robot_size_m / 2),
                     ARM_OK);
    assert_int_equal(arm_poly_minkowski(&body, &motion, &rbar), ARM_OK); /* R_bar_h */
    assert_int_equal(arm_poly_minkowski(&rbar, &robot, &safe), ARM_OK);  /* (+) R_i */
    arm_box_t g = arm_geom_human_safety_box(&p, 3.5, 2.5);
    assert_double_equal(arm_poly_support(&safe, 1, 0), g.xmax, 1e-12);
    assert_double_equal(-arm_poly_support(&safe, -1, 0), g.xmin, 1e-12);
    assert_double_equal(arm_poly_support(&safe, 0, 1), g.ymax, 1e-12);
    assert_double_equal(-arm_poly_support(&safe, 0, -1), g.ymin, 1e-12);
    /* about 2.91 x 2.79 m, as in the prototype notes */
    assert_double_equal(g.xmax - g.xmin, 2.91, 1e-9);
    assert_double_equal(g.ymax - g.ymin, 2.79, 1e-9);
}

static void shrunk_link_region_equals_the_planner_region(void **state) {
    (void)state;
    arm_params_t p;
    arm_params_default(&p);
    arm_poly_t c, rbar, cbar;
    assert_int_equal(arm_poly_regular(&c, 8, p.comm_radius_m, 0.0), ARM_OK);
    assert_int_equal(
        arm_poly_box_centred(&rbar, 0, 0, p.human_size_x_m / 2 + 1.0, p.human_size_y_m / 2 + 1.0),
        ARM_OK);
    assert_int_equal(arm_poly_pontryagin(&c, &rbar, &cbar), ARM_OK); /* C ~ R_bar_h */
    arm_octagon_t g;
    arm_geom_human_link_region(&p, &g);
    arm_rng_t r;
    arm_rng_init(&r, 5);
    for (int i = 0; i < 20000; i++) {
        double x = 8.0 * arm_rng_uniform01(&r) - 4.0, y = 8.0 * arm_rng_uniform01(&r) - 4.0;
        assert_int_equal(arm_poly_contains(&cbar, x, y, 1e-12),
                         arm_geom_octagon_contains(&g, x, y, 1e-12));
    }
    /* the defining property: p + R_bar_h inside C for p in C_bar (vertices suffice) */
    double vx[ARM_POLY_MAX_FACETS], vy[ARM_POLY_MAX_FACETS], bx[ARM_POLY_MAX_FACETS],
        by[ARM_POLY_MAX_FACETS];
    int n = arm_poly_vertices(&cbar, vx, vy), m = arm_poly_vertices(&rbar, bx, by);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < m; j++)
            assert_true(arm_poly_contains(&c, vx[i] + bx[j], vy[i] + by[j], 1e-9));
}

static void minkowski_octagon_box_has_twelve_facets_and_adds_supports(void **state) {
    (void)state;
    arm_poly_t o, b, s;
    assert_int_equal(arm_poly_regular(&o, 8, 2.0, 0.0), ARM_OK);
    assert_int_equal(arm_poly_box_centred(&b, 0.3, -0.2, 0.4, 0.7), ARM_OK);
    assert_int_equal(arm_poly_minkowski(&o, &b, &s), ARM_OK);
    assert_int_equal(s.n, 12);
    for (int k = 0; k < 64; k++) {
        double a = k * 2.0 * M_PI / 64.0, ux = cos(a), uy = sin(a);
        assert_double_equal(arm_poly_support(&s, ux, uy),
                            arm_poly_support(&o, ux, uy) + arm_poly_support(&b, ux, uy), 1e-9);
    }
}

static void pontryagin_undoes_minkowski(void **state) {
    (void)state;
    arm_poly_t a, b, s, back;
    assert_int_equal(arm_poly_regular(&a, 6, 1.5, 0.1), ARM_OK);
    assert_int_equal(arm_poly_box_centred(&b, 0, 0, 0.3, 0.2), ARM_OK);
    assert_int_equal(arm_poly_minkowski(&a, &b, &s), ARM_OK);
    assert_int_equal(arm_poly_pontryagin(&s, &b, &back), ARM_OK);
    assert_int_equal(back.n, a.n);
    assert_double_equal(arm_poly_area(&back), arm_poly_area(&a), 1e-9);
    for (int k = 0; k < 32; k++) {
        double t = k * 2.0 * M_PI / 32.0;
        assert_double_equal(arm_poly_support(&back, cos(t), sin(t)),
                            arm_poly_support(&a, cos(t), sin(t)), 1e-9);
    }
}

static void pontryagin_by_a_too_large_shape_is_empty(void **state) {
    (void)state;
    arm_poly_t a, b, out;
    assert_int_equal(arm_poly_box(&a, 0, 1, 0, 1), ARM_OK);
    assert_int_equal(arm_poly_box_centred(&b, 0, 0, 0.6, 0.1), ARM_OK);
    assert_int_equal(arm_poly_pontryagin(&a, &b, &out), ARM_ERR_INVALID);
}

static void redundant_rows_are_removed(void **state) {
    (void)state;
    const double nx[6] = { 1, 0, -1, 0, 1, 1 }, ny[6] = { 0, 1, 0, -1, 1, 0 };
    const double d[6] = { 1, 1, 1, 1, 5, 3 }; /* x + y <= 5 and x <= 3 do not cut */
    arm_poly_t p;
    assert_int_equal(arm_poly_from_rows(&p, 6, nx, ny, d), ARM_OK);
    assert_int_equal(p.n, 4);
    assert_double_equal(arm_poly_area(&p), 4.0, 1e-12);
}

static void unbounded_or_empty_rows_are_rejected(void **state) {
    (void)state;
    arm_poly_t p;
    const double nx[3] = { 1, 0, -1 }, ny[3] = { 0, 1, 0 }, d[3] = { 1, 1, 1 }; /* open below */
    assert_int_equal(arm_poly_from_rows(&p, 3, nx, ny, d), ARM_ERR_INVALID);
    const double ex[4] = { 1, 0, -1, 0 }, ey[4] = { 0, 1, 0, -1 }, ed[4] = { -1, 1, -1, 1 };
    assert_int_equal(arm_poly_from_rows(&p, 4, ex, ey, ed), ARM_ERR_INVALID); /* x<=-1, x>=1 */
    const double nn[3] = { NAN, 0, -1 }, nd[3] = { 1, 1, 1 };
    assert_int_equal(arm_poly_from_rows(&p, 3, nn, ny, nd), ARM_ERR_INVALID);
    assert_int_equal(arm_poly_regular(&p, 2, 1.0, 0.0), ARM_ERR_CAPACITY);
}

static void translate_moves_membership(void **state) {
    (void)state;
    arm_poly_t o;
    assert_int_equal(arm_poly_regular(&o, 8, 1.0, 0.0), ARM_OK);
    arm_poly_translate(&o, 3.0, -2.0);
    assert_true(arm_poly_contains(&o, 3.0, -2.0, 0.0));
    assert_true(arm_poly_contains(&o, 4.0, -2.0, 1e-9));
    assert_false(arm_poly_contains(&o, 0.0, 0.0, 0.0));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(box_has_four_facets_and_its_area),
        cmocka_unit_test(octagon_vertices_lie_on_the_circle_at_multiples_of_45_deg),
        cmocka_unit_test(octagon_equals_the_geometry_octagon),
        cmocka_unit_test(minkowski_of_boxes_adds_half_widths),
        cmocka_unit_test(safety_region_built_generally_equals_the_planner_box),
        cmocka_unit_test(shrunk_link_region_equals_the_planner_region),
        cmocka_unit_test(minkowski_octagon_box_has_twelve_facets_and_adds_supports),
        cmocka_unit_test(pontryagin_undoes_minkowski),
        cmocka_unit_test(pontryagin_by_a_too_large_shape_is_empty),
        cmocka_unit_test(redundant_rows_are_removed),
        cmocka_unit_test(unbounded_or_empty_rows_are_rejected),
        cmocka_unit_test(translate_moves_membership),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
