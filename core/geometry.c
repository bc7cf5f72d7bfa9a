/* Planar geometry of the ARMCHAIR world (see geometry.h). */
#include "core/geometry.h"

#include "core/dynamics.h"

#include <math.h>

arm_box_t arm_geom_cell_box(arm_cell_t a) {
    arm_box_t b = { a.c, a.c + 1.0, a.r, a.r + 1.0 };
    return b;
}

arm_box_t arm_geom_box_centred(double cx, double cy, double hx, double hy) {
    arm_box_t b = { cx - hx, cx + hx, cy - hy, cy + hy };
    return b;
}

arm_box_t arm_geom_box_grow(arm_box_t b, double gx, double gy) {
    arm_box_t g = { b.xmin - gx, b.xmax + gx, b.ymin - gy, b.ymax + gy };
    return g;
}

bool arm_geom_box_contains(arm_box_t b, double x, double y, double tol) {
    return x >= b.xmin - tol && x <= b.xmax + tol && y >= b.ymin - tol && y <= b.ymax + tol;
}

bool arm_geom_box_interior(arm_box_t b, double x, double y, double tol) {
    return x > b.xmin + tol && x < b.xmax - tol && y > b.ymin + tol && y < b.ymax - tol;
}

bool arm_geom_boxes_overlap(arm_box_t a, arm_box_t b) {
    return a.xmin < b.xmax && b.xmin < a.xmax && a.ymin < b.ymax && b.ymin < a.ymax;
}

void arm_geom_octagon(double radius, arm_octagon_t *o) {
    const double pi = 3.14159265358979323846;
    double d = radius * cos(pi / 8.0);
    for (int k = 0; k < ARM_OCT_N; k++) {
        double th = pi / 8.0 + k * pi / 4.0;
        o->nx[k] = cos(th);
        o->ny[k] = sin(th);
        o->d[k] = d;
    }
}

void arm_geom_octagon_shrink_box(const arm_octagon_t *o, double hx, double hy, arm_octagon_t *out) {
    for (int k = 0; k < ARM_OCT_N; k++) {
        out->nx[k] = o->nx[k];
        out->ny[k] = o->ny[k];
        out->d[k] = o->d[k] - (fabs(o->nx[k]) * hx + fabs(o->ny[k]) * hy);
    }
}

double arm_geom_octagon_excess(const arm_octagon_t *o, double px, double py) {
    double worst = -INFINITY;
    for (int k = 0; k < ARM_OCT_N; k++) {
        double e = o->nx[k] * px + o->ny[k] * py - o->d[k];
        if (e > worst) worst = e;
    }
    return worst;
}

bool arm_geom_octagon_contains(const arm_octagon_t *o, double px, double py, double tol) {
    return arm_geom_octagon_excess(o, px, py) <= tol;
}

void arm_geom_human_region_half(const arm_params_t *p, double *hx, double *hy) {
    *hx = p->human_size_x_m / 2.0 + 1.0;
    *hy = p->human_size_y_m / 2.0 + 1.0;
}

arm_box_t arm_geom_human_safety_box(const arm_params_t *p, double hx_m, double hy_m) {
    double hx, hy;
    arm_geom_human_region_half(p, &hx, &hy);
    return arm_geom_box_centred(hx_m, hy_m, hx + p->robot_size_m / 2.0, hy + p->robot_size_m / 2.0);
}

void arm_geom_human_link_region(const arm_params_t *p, arm_octagon_t *out) {
    arm_octagon_t c;
    double hx, hy;
    arm_geom_octagon(p->comm_radius_m, &c);
    arm_geom_human_region_half(p, &hx, &hy);
    arm_geom_octagon_shrink_box(&c, hx, hy, out);
}

arm_box_t arm_geom_arena_centre_box(const arm_params_t *p) {
    double h = p->robot_size_m / 2.0;
    arm_box_t b = { h, ARM_GRID - h, h, ARM_GRID - h };
    return b;
}

int arm_geom_obstacle_rects(const arm_scenario_t *s, arm_box_t out[ARM_MAX_OBST_RECTS]) {
    /* Runs of obstacle cells along each row: (row, c0, c1). */
    int run_r[ARM_N_CELLS], run_c0[ARM_N_CELLS], run_c1[ARM_N_CELLS];
    bool used[ARM_N_CELLS];
    int n_runs = 0;
    for (int r = 0; r < ARM_GRID; r++) {
        int c = 0;
        while (c < ARM_GRID) {
            if (!s->obstacle[r][c]) {
                c++;
                continue;
            }
            int c0 = c;
            while (c < ARM_GRID && s->obstacle[r][c]) c++;
            run_r[n_runs] = r;
            run_c0[n_runs] = c0;
            run_c1[n_runs] = c; /* exclusive */
            used[n_runs] = false;
            n_runs++;
        }
    }
    /* Merge runs with the same span on consecutive rows. */
    int n = 0;
    for (int i = 0; i < n_runs; i++) {
        if (used[i]) continue;
        used[i] = true;
        int r1 = run_r[i] + 1; /* exclusive */
        for (int j = i + 1; j < n_runs; j++) {
            if (!used[j] && run_r[j] == r1 && run_c0[j] == run_c0[i] && run_c1[j] == run_c1[i]) {
                used[j] = true;
                r1++;
            }
        }
        arm_box_t b = { run_c0[i], run_c1[i], run_r[i], r1 };
        out[n++] = b;
    }
    return n;
}

void arm_geom_reach_axis(double r0, double v0, double T, double a_max, double v_max, int n,
                         double *lo, double *hi, double *vlo, double *vhi) {
    arm_dyn_reach_axis(r0, v0, T, a_max, v_max, n, lo, hi, vlo, vhi);
}
