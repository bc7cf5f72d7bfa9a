/*
 * Planar geometry of the ARMCHAIR world (DESIGN.md "The world", docs/PLANNER_MODEL.md):
 * axis-aligned boxes, the regular octagons of the velocity bound and of the communication
 * links, Pontryagin differences of an octagon by a box, the human's one-step safety region,
 * obstacle cells merged into rectangles, and the double-integrator reachability intervals
 * that the planner uses to tighten its MILP.
 *
 * Conventions: metres, seconds; x along columns, y along rows; a cell (c, r) is the closed
 * box [c, c+1] x [r, r+1]. Every function is pure: caller-owned values, no allocation, no
 * globals, reentrant.
 */
#ifndef ARM_GEOMETRY_H
#define ARM_GEOMETRY_H

#include "core/arm_common.h"
#include "core/scenario.h"

#define ARM_OCT_N          8           /* facets of an octagon */
#define ARM_MAX_OBST_RECTS ARM_N_CELLS /* obstacle rectangles after merging, at most one a cell */

/* Closed axis-aligned box [xmin, xmax] x [ymin, ymax]. */
typedef struct arm_box {
    double xmin, xmax, ymin, ymax;
} arm_box_t;

/* Convex polygon as facets n_k . p <= d_k (unit normals). */
typedef struct arm_octagon {
    double nx[ARM_OCT_N], ny[ARM_OCT_N], d[ARM_OCT_N];
} arm_octagon_t;

/* Box of a grid cell: [c, c+1] x [r, r+1]. */
arm_box_t arm_geom_cell_box(arm_cell_t a);

/* Box centred at (cx, cy) with half-widths hx, hy. */
arm_box_t arm_geom_box_centred(double cx, double cy, double hx, double hy);

/* b grown by gx along x and gy along y on each side (negative values shrink). */
arm_box_t arm_geom_box_grow(arm_box_t b, double gx, double gy);

/* Point inside the closed box, with tolerance tol (>= 0 widens the box). */
bool arm_geom_box_contains(arm_box_t b, double x, double y, double tol);

/* Point strictly inside the box shrunk by tol on every side: the closed complement
 * semantics of the avoidance constraints ("touching is allowed") with tolerance tol. */
bool arm_geom_box_interior(arm_box_t b, double x, double y, double tol);

/* Interiors of two boxes overlap (touching boxes do not). */
bool arm_geom_boxes_overlap(arm_box_t a, arm_box_t b);

/* Regular octagon inscribed in the circle of radius radius with vertices at angles k*45 deg:
 * facet normals at 22.5 + k*45 deg, offsets radius * cos(22.5 deg). Used for |v| <= v_max
 * (PLANNER_MODEL "Robots") and the link region C (radius comm_radius_m). */
void arm_geom_octagon(double radius, arm_octagon_t *o);

/* Pontryagin difference o ~ B of o by the box B of half-widths hx, hy centred at the
 * origin: every offset reduced by |n_x| hx + |n_y| hy (exact for a polytope minus a box). */
void arm_geom_octagon_shrink_box(const arm_octagon_t *o, double hx, double hy, arm_octagon_t *out);

/* p in the polygon within tolerance tol: n_k . p <= d_k + tol for every facet. */
bool arm_geom_octagon_contains(const arm_octagon_t *o, double px, double py, double tol);

/* Largest facet excess max_k (n_k . p - d_k): <= 0 inside. */
double arm_geom_octagon_excess(const arm_octagon_t *o, double px, double py);

/* Half-widths of R_bar_h, the human body grown by one cell (1 m) of motion on every side:
 * hx = human_size_x/2 + 1, hy = human_size_y/2 + 1 (PLANNER_MODEL "Connectivity"). */
void arm_geom_human_region_half(const arm_params_t *p, double *hx, double *hy);

/* The box a robot centre must stay out of at step l, centred at the human position of step
 * l-1: R_bar_h grown by the robot body, half-widths hx/2 + 1 + s/2, hy/2 + 1 + s/2. */
arm_box_t arm_geom_human_safety_box(const arm_params_t *p, double hx_m, double hy_m);

/* The link region robot-human, C ~ R_bar_h (robust set of III-D). */
void arm_geom_human_link_region(const arm_params_t *p, arm_octagon_t *out);

/* Box of the robot centre inside the arena: [s/2, 7 - s/2]^2. */
arm_box_t arm_geom_arena_centre_box(const arm_params_t *p);

/* Obstacle cells covered by disjoint rectangles (cells merged along rows, then equal row
 * spans merged along columns; deterministic). A robot body overlaps an obstacle cell iff it
 * overlaps one of these rectangles, so the planner needs one disjunction per rectangle
 * instead of one per cell. Returns the number written to out (<= ARM_MAX_OBST_RECTS). */
int arm_geom_obstacle_rects(const arm_scenario_t *s, arm_box_t out[ARM_MAX_OBST_RECTS]);

/* Reachability of one axis of the double integrator: arm_dyn_reach_axis (core/dynamics.h),
 * where it is defined and documented; kept here under its old name for its callers. */
void arm_geom_reach_axis(double r0, double v0, double T, double a_max, double v_max, int n,
                         double *lo, double *hi, double *vlo, double *vhi);

#endif /* ARM_GEOMETRY_H */
