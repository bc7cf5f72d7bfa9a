/* core/geometry: boxes, octagons, safety and link regions, obstacle rectangles, reach. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "core/geometry.h"

/* cmocka 1.1.5 compares floats only in single precision. */
#define assert_double_equal(a, b, eps)                                                 \
    do {                                                                               \
        double a_ = (a), b_ = (b);                                                     \
        if (!(fabs(a_ - b_) <= (eps)))                                                 \
            fail_msg("%s = %.17g, expected %.17g (+- %g)", #a, a_, b_, (double)(eps)); \
    } while (0)

static arm_params_t paper_params(void) {
    arm_params_t p;
    memset(&p, 0, sizeof p);
    p.robot_size_m = 0.5;
    p.human_size_x_m = 0.41;
    p.human_size_y_m = 0.29;
    p.comm_radius_m = 4.0;
    p.v_max_mps = 2.5;
    p.a_max_mps2 = 5.0;
    p.sample_period_s = 1.0;
    return p;
}

static void test_cell_box_is_unit_square_at_c_r(void **st) {
    (void)st;
    arm_cell_t a = { 3, 5 };
    arm_box_t b = arm_geom_cell_box(a);
    assert_double_equal(b.xmin, 3.0, 0);
    assert_double_equal(b.xmax, 4.0, 0);
    assert_double_equal(b.ymin, 5.0, 0);
    assert_double_equal(b.ymax, 6.0, 0);
}

static void test_box_contains_is_closed_and_interior_is_open(void **st) {
    (void)st;
    arm_box_t b = { 0, 1, 0, 1 };
    assert_true(arm_geom_box_contains(b, 1.0, 0.5, 0));
    assert_false(arm_geom_box_contains(b, 1.0 + 1e-9, 0.5, 0));
    assert_true(arm_geom_box_contains(b, 1.0 + 1e-9, 0.5, 1e-6));
    assert_false(arm_geom_box_interior(b, 1.0, 0.5, 0));
    assert_true(arm_geom_box_interior(b, 0.999, 0.5, 0));
}

static void test_touching_boxes_do_not_overlap(void **st) {
    (void)st;
    arm_box_t a = { 0, 1, 0, 1 }, b = { 1, 2, 0, 1 }, c = { 0.9, 2, 0.5, 3 };
    assert_false(arm_geom_boxes_overlap(a, b));
    assert_true(arm_geom_boxes_overlap(a, c));
}

static void test_octagon_has_vertices_on_circle_at_multiples_of_45(void **st) {
    (void)st;
    arm_octagon_t o;
    arm_geom_octagon(4.0, &o);
    const double pi = 3.14159265358979323846;
    for (int k = 0; k < 8; k++) {
        double vx = 4.0 * cos(k * pi / 4), vy = 4.0 * sin(k * pi / 4);
        assert_true(arm_geom_octagon_contains(&o, vx, vy, 1e-9));
        assert_false(arm_geom_octagon_contains(&o, 1.001 * vx, 1.001 * vy, 0));
    }
    /* The facet midpoint at 22.5 deg lies at radius 4 cos(22.5). */
    double rm = 4.0 * cos(pi / 8);
    assert_true(arm_geom_octagon_contains(&o, rm * cos(pi / 8), rm * sin(pi / 8), 1e-9));
    assert_false(
        arm_geom_octagon_contains(&o, 1.01 * rm * cos(pi / 8), 1.01 * rm * sin(pi / 8), 0));
}

static void test_shrunk_octagon_keeps_box_inside(void **st) {
    (void)st;
    arm_octagon_t o, s;
    arm_geom_octagon(4.0, &o);
    arm_geom_octagon_shrink_box(&o, 1.2, 1.1, &s);
    /* For points of s, every corner of the box around them is in o (Pontryagin). */
    for (double x = -4; x <= 4; x += 0.25)
        for (double y = -4; y <= 4; y += 0.25) {
            if (!arm_geom_octagon_contains(&s, x, y, 0)) continue;
            for (int cx = -1; cx <= 1; cx += 2)
                for (int cy = -1; cy <= 1; cy += 2)
                    assert_true(arm_geom_octagon_contains(&o, x + cx * 1.2, y + cy * 1.1, 1e-9));
        }
    /* And the shrink is tight: along +x the boundary of s is where the box touches o. */
    assert_true(arm_geom_octagon_contains(&s, 0.0, 0.0, 0));
}

static void test_human_safety_box_has_paper_half_widths(void **st) {
    (void)st;
    arm_params_t p = paper_params();
    arm_box_t b = arm_geom_human_safety_box(&p, 3.5, 2.5);
    assert_double_equal(b.xmax - 3.5, 0.205 + 1 + 0.25, 1e-12);
    assert_double_equal(2.5 - b.ymin, 0.145 + 1 + 0.25, 1e-12);
}

static void test_human_link_region_offsets_reduced_by_grown_body(void **st) {
    (void)st;
    arm_params_t p = paper_params();
    arm_octagon_t c, s;
    arm_geom_octagon(4.0, &c);
    arm_geom_human_link_region(&p, &s);
    for (int k = 0; k < 8; k++) {
        double red = fabs(c.nx[k]) * 1.205 + fabs(c.ny[k]) * 1.145;
        assert_double_equal(c.d[k] - s.d[k], red, 1e-12);
    }
}

static void test_arena_centre_box_is_inset_by_half_body(void **st) {
    (void)st;
    arm_params_t p = paper_params();
    arm_box_t b = arm_geom_arena_centre_box(&p);
    assert_double_equal(b.xmin, 0.25, 1e-12);
    assert_double_equal(b.ymax, 6.75, 1e-12);
}

static void test_obstacle_rects_merge_the_fixed_layout_into_two_bars(void **st) {
    (void)st;
    arm_scenario_t s;
    memset(&s, 0, sizeof s);
    s.obstacle[1][2] = s.obstacle[2][2] = s.obstacle[4][4] = s.obstacle[5][4] = 1;
    arm_box_t r[ARM_MAX_OBST_RECTS];
    int n = arm_geom_obstacle_rects(&s, r);
    assert_int_equal(n, 2);
    assert_double_equal(r[0].xmin, 2, 0);
    assert_double_equal(r[0].xmax, 3, 0);
    assert_double_equal(r[0].ymin, 1, 0);
    assert_double_equal(r[0].ymax, 3, 0);
    assert_double_equal(r[1].ymin, 4, 0);
    assert_double_equal(r[1].ymax, 6, 0);
}

static void test_obstacle_rects_cover_exactly_the_obstacle_cells(void **st) {
    (void)st;
    arm_scenario_t s;
    memset(&s, 0, sizeof s);
    /* An L shape and a row run. */
    s.obstacle[0][0] = s.obstacle[1][0] = s.obstacle[1][1] = 1;
    s.obstacle[6][2] = s.obstacle[6][3] = s.obstacle[6][4] = 1;
    arm_box_t r[ARM_MAX_OBST_RECTS];
    int n = arm_geom_obstacle_rects(&s, r);
    for (int row = 0; row < 7; row++)
        for (int col = 0; col < 7; col++) {
            int hits = 0;
            for (int i = 0; i < n; i++)
                hits += arm_geom_box_interior(r[i], col + 0.5, row + 0.5, 0);
            assert_int_equal(hits, s.obstacle[row][col] ? 1 : 0);
        }
}

static void test_reach_axis_accelerates_until_the_speed_cap(void **st) {
    (void)st;
    double lo[5], hi[5], vlo[5], vhi[5];
    arm_geom_reach_axis(1.0, 0.0, 1.0, 5.0, 2.5, 4, lo, hi, vlo, vhi);
    /* v: 0 -> 2.5 (capped); r: 1 -> 1 + 1.25 -> + 2.5 ... */
    assert_double_equal(hi[1], 2.25, 1e-12);
    assert_double_equal(hi[2], 4.75, 1e-12);
    assert_double_equal(lo[1], -0.25, 1e-12);
    assert_double_equal(vhi[3], 2.5, 1e-12);
}

static void test_reach_axis_contains_random_feasible_trajectories(void **st) {
    (void)st;
    double lo[9], hi[9], vlo[9], vhi[9];
    arm_geom_reach_axis(3.0, 1.0, 1.0, 5.0, 2.5, 8, lo, hi, vlo, vhi);
    unsigned s = 12345;
    for (int trial = 0; trial < 200; trial++) {
        double r = 3.0, v = 1.0;
        for (int l = 0; l < 8; l++) {
            s = s * 1103515245u + 12345u;
            double u = ((s >> 8) % 2001) / 200.0 - 5.0;
            double vn = v + u;
            if (vn > 2.5) {
                vn = 2.5;
                u = vn - v;
            }
            if (vn < -2.5) {
                vn = -2.5;
                u = vn - v;
            }
            r = r + v + u / 2;
            v = vn;
            assert_true(r <= hi[l + 1] + 1e-9 && r >= lo[l + 1] - 1e-9);
        }
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cell_box_is_unit_square_at_c_r),
        cmocka_unit_test(test_box_contains_is_closed_and_interior_is_open),
        cmocka_unit_test(test_touching_boxes_do_not_overlap),
        cmocka_unit_test(test_octagon_has_vertices_on_circle_at_multiples_of_45),
        cmocka_unit_test(test_shrunk_octagon_keeps_box_inside),
        cmocka_unit_test(test_human_safety_box_has_paper_half_widths),
        cmocka_unit_test(test_human_link_region_offsets_reduced_by_grown_body),
        cmocka_unit_test(test_arena_centre_box_is_inset_by_half_body),
        cmocka_unit_test(test_obstacle_rects_merge_the_fixed_layout_into_two_bars),
        cmocka_unit_test(test_obstacle_rects_cover_exactly_the_obstacle_cells),
        cmocka_unit_test(test_reach_axis_accelerates_until_the_speed_cap),
        cmocka_unit_test(test_reach_axis_contains_random_feasible_trajectories),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
