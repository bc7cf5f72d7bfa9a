/*
 * Convex polygons in H-representation, P = { p : n_k . p <= d_k, k = 0..n-1 }, with the set
 * operations of the paper (Section II, III-D): Minkowski sum (bodies grown by shapes) and
 * Pontryagin difference (regions shrunk by shapes), point membership, vertices and support.
 *
 * The planner and the metrics use the specialised forms of core/geometry.h (boxes, octagons,
 * octagon ~ box); this module is the general construction those forms are checked against
 * (tests/core/test_polytope.c): e.g. R_bar_h = R_h (+) [-1,1]^2, the safety box
 * R_bar_h (+) R_robot, and C_bar = C ~ R_bar_h.
 *
 * Representation: unit normals sorted by angle in [0, 2 pi), no two parallel facets of the
 * same direction, every facet supporting (no redundant rows) and the polygon bounded and
 * non-empty. Constructors and operations return ARM_OK or a negative arm_err_t
 * (ARM_ERR_CAPACITY past ARM_POLY_MAX_FACETS, ARM_ERR_INVALID for an empty or unbounded
 * result). Values are caller-owned; nothing allocates.
 */
#ifndef ARM_POLYTOPE_H
#define ARM_POLYTOPE_H

#include "core/arm_common.h"

#define ARM_POLY_MAX_FACETS 32

typedef struct arm_poly {
    int n;                          /* facets */
    double nx[ARM_POLY_MAX_FACETS]; /* unit normal, x */
    double ny[ARM_POLY_MAX_FACETS]; /* unit normal, y */
    double d[ARM_POLY_MAX_FACETS];  /* offset, m */
} arm_poly_t;

/* Axis-aligned box [xmin, xmax] x [ymin, ymax] (xmin < xmax, ymin < ymax). */
int arm_poly_box(arm_poly_t *p, double xmin, double xmax, double ymin, double ymax);

/* Box of half-widths hx, hy centred at (cx, cy). */
int arm_poly_box_centred(arm_poly_t *p, double cx, double cy, double hx, double hy);

/* Regular polygon with m vertices (3..ARM_POLY_MAX_FACETS) inscribed in the circle of
 * radius r centred at the origin, vertices at angles phase + k 2pi/m. The link and velocity
 * octagons: m = 8, phase 0 (vertices at k*45 deg). */
int arm_poly_regular(arm_poly_t *p, int m, double r, double phase_rad);

/* Build from arbitrary rows (normals need not be unit; redundant rows are removed).
 * ARM_ERR_INVALID when the rows describe an empty, degenerate or unbounded set. */
int arm_poly_from_rows(arm_poly_t *p, int n, const double nx[], const double ny[],
                       const double d[]);

/* Vertices in counter-clockwise order (one per facet: facet k meets facet k+1 at vertex k).
 * Returns the count. */
int arm_poly_vertices(const arm_poly_t *p, double vx[ARM_POLY_MAX_FACETS],
                      double vy[ARM_POLY_MAX_FACETS]);

/* Support function h_P(u) = max over P of u . p. */
double arm_poly_support(const arm_poly_t *p, double ux, double uy);

/* u . p <= d_k + tol for every facet. */
bool arm_poly_contains(const arm_poly_t *p, double x, double y, double tol);

/* Minkowski sum A (+) B = { a + b }: the union of both normal sets with offsets
 * h_A(n) + h_B(n) (exact for convex polygons). */
int arm_poly_minkowski(const arm_poly_t *a, const arm_poly_t *b, arm_poly_t *out);

/* Pontryagin difference A ~ B = { p : p + B subset of A }: A's normals with offsets
 * d_k - h_B(n_k) (exact), redundant rows removed. */
int arm_poly_pontryagin(const arm_poly_t *a, const arm_poly_t *b, arm_poly_t *out);

/* The translate P + (tx, ty). */
void arm_poly_translate(arm_poly_t *p, double tx, double ty);

/* Area, m^2 (from the vertices). */
double arm_poly_area(const arm_poly_t *p);

#endif /* ARM_POLYTOPE_H */
