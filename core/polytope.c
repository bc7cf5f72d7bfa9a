/* Convex polygons in H-representation (core/polytope.h). */
#include "core/polytope.h"

#include <math.h>

#define ARM_POLY_EPS 1e-12

static double angle_of(double nx, double ny) {
    double a = atan2(ny, nx);
    return a < 0.0 ? a + 2.0 * M_PI : a;
}

/* Intersection of the lines of facets i and j of p; false when (nearly) parallel. */
static bool meet(const double nx[], const double ny[], const double d[], int i, int j, double *x,
                 double *y) {
    double det = nx[i] * ny[j] - ny[i] * nx[j];
    if (fabs(det) < ARM_POLY_EPS) return false;
    *x = (d[i] * ny[j] - ny[i] * d[j]) / det;
    *y = (nx[i] * d[j] - d[i] * nx[j]) / det;
    return true;
}

static double gap(const double ang[], int i, int j) {
    double g = ang[j] - ang[i];
    return g <= 0.0 ? g + 2.0 * M_PI : g;
}

int arm_poly_from_rows(arm_poly_t *p, int n, const double nx[], const double ny[],
                       const double d[]) {
    double ax[2 * ARM_POLY_MAX_FACETS], ay[2 * ARM_POLY_MAX_FACETS], ad[2 * ARM_POLY_MAX_FACETS];
    double ang[2 * ARM_POLY_MAX_FACETS];
    if (n < 3) return ARM_ERR_INVALID;
    if (n > 2 * ARM_POLY_MAX_FACETS) return ARM_ERR_CAPACITY;
    int m = 0;
    for (int k = 0; k < n; k++) {
        double len = hypot(nx[k], ny[k]);
        if (!isfinite(len) || !isfinite(d[k]) || len < ARM_POLY_EPS) return ARM_ERR_INVALID;
        double ux = nx[k] / len, uy = ny[k] / len, a = angle_of(ux, uy), dd = d[k] / len;
        int pos = m;
        while (pos > 0 && ang[pos - 1] > a) /* insertion sort by angle */
            pos--;
        if (pos > 0 && fabs(ang[pos - 1] - a) < 1e-12) { /* same direction: keep the tighter */
            if (dd < ad[pos - 1]) ad[pos - 1] = dd;
            continue;
        }
        if (pos < m && fabs(ang[pos] - a) < 1e-12) {
            if (dd < ad[pos]) ad[pos] = dd;
            continue;
        }
        for (int q = m; q > pos; q--) {
            ax[q] = ax[q - 1];
            ay[q] = ay[q - 1];
            ad[q] = ad[q - 1];
            ang[q] = ang[q - 1];
        }
        ax[pos] = ux;
        ay[pos] = uy;
        ad[pos] = dd;
        ang[pos] = a;
        m++;
    }
    if (m >= 2 && fabs(ang[m - 1] - 2.0 * M_PI - ang[0]) < 1e-12) { /* 2pi wrap duplicate */
        if (ad[m - 1] < ad[0]) ad[0] = ad[m - 1];
        m--;
    }
    if (m < 3) return ARM_ERR_INVALID;
    for (int k = 0; k < m; k++) /* bounded: every angular gap below pi */
        if (gap(ang, k, (k + 1) % m) >= M_PI - 1e-12) return ARM_ERR_INVALID;
    bool removed = true;
    while (removed && m > 3) {
        removed = false;
        for (int k = 0; k < m && !removed; k++) {
            int pr = (k + m - 1) % m, nxk = (k + 1) % m;
            double x, y;
            if (gap(ang, pr, nxk) >= M_PI - 1e-12) continue; /* k is needed for boundedness */
            if (!meet(ax, ay, ad, pr, nxk, &x, &y)) continue;
            if (ax[k] * x + ay[k] * y <= ad[k] + 1e-12) { /* k does not cut: redundant */
                for (int q = k; q < m - 1; q++) {
                    ax[q] = ax[q + 1];
                    ay[q] = ay[q + 1];
                    ad[q] = ad[q + 1];
                    ang[q] = ang[q + 1];
                }
                m--;
                removed = true;
            }
        }
    }
    /* Non-empty with positive area: every vertex satisfies every row, edges have length. */
    double vx[2 * ARM_POLY_MAX_FACETS], vy[2 * ARM_POLY_MAX_FACETS];
    for (int k = 0; k < m; k++) {
        if (!meet(ax, ay, ad, k, (k + 1) % m, &vx[k], &vy[k])) return ARM_ERR_INVALID;
        for (int q = 0; q < m; q++)
            if (ax[q] * vx[k] + ay[q] * vy[k] > ad[q] + 1e-9) return ARM_ERR_INVALID;
    }
    double area2 = 0.0;
    for (int k = 0; k < m; k++) {
        int j = (k + 1) % m;
        area2 += vx[k] * vy[j] - vx[j] * vy[k];
    }
    if (!(area2 > 1e-12)) return ARM_ERR_INVALID;
    if (m > ARM_POLY_MAX_FACETS) return ARM_ERR_CAPACITY;
    p->n = m;
    for (int k = 0; k < m; k++) {
        p->nx[k] = ax[k];
        p->ny[k] = ay[k];
        p->d[k] = ad[k];
    }
    return ARM_OK;
}

int arm_poly_box(arm_poly_t *p, double xmin, double xmax, double ymin, double ymax) {
    if (!(xmin < xmax) || !(ymin < ymax)) return ARM_ERR_INVALID;
    const double nx[4] = { 1, 0, -1, 0 }, ny[4] = { 0, 1, 0, -1 };
    const double d[4] = { xmax, ymax, -xmin, -ymin };
    return arm_poly_from_rows(p, 4, nx, ny, d);
}

int arm_poly_box_centred(arm_poly_t *p, double cx, double cy, double hx, double hy) {
    return arm_poly_box(p, cx - hx, cx + hx, cy - hy, cy + hy);
}

int arm_poly_regular(arm_poly_t *p, int m, double r, double phase_rad) {
    double nx[ARM_POLY_MAX_FACETS], ny[ARM_POLY_MAX_FACETS], d[ARM_POLY_MAX_FACETS];
    if (m < 3 || m > ARM_POLY_MAX_FACETS) return ARM_ERR_CAPACITY;
    if (!(r > 0.0) || !isfinite(r) || !isfinite(phase_rad)) return ARM_ERR_INVALID;
    for (int k = 0; k < m; k++) { /* facet between vertices k and k+1 */
        double a = phase_rad + (k + 0.5) * 2.0 * M_PI / m;
        nx[k] = cos(a);
        ny[k] = sin(a);
        d[k] = r * cos(M_PI / m);
    }
    return arm_poly_from_rows(p, m, nx, ny, d);
}

int arm_poly_vertices(const arm_poly_t *p, double vx[ARM_POLY_MAX_FACETS],
                      double vy[ARM_POLY_MAX_FACETS]) {
    for (int k = 0; k < p->n; k++)
        if (!meet(p->nx, p->ny, p->d, k, (k + 1) % p->n, &vx[k], &vy[k]))
            vx[k] = vy[k] = NAN; /* cannot happen for a valid polygon */
    return p->n;
}

double arm_poly_support(const arm_poly_t *p, double ux, double uy) {
    double vx[ARM_POLY_MAX_FACETS], vy[ARM_POLY_MAX_FACETS];
    int n = arm_poly_vertices(p, vx, vy);
    double h = -INFINITY;
    for (int k = 0; k < n; k++) h = fmax(h, ux * vx[k] + uy * vy[k]);
    return h;
}

bool arm_poly_contains(const arm_poly_t *p, double x, double y, double tol) {
    for (int k = 0; k < p->n; k++)
        if (p->nx[k] * x + p->ny[k] * y > p->d[k] + tol) return false;
    return true;
}

int arm_poly_minkowski(const arm_poly_t *a, const arm_poly_t *b, arm_poly_t *out) {
    double nx[2 * ARM_POLY_MAX_FACETS], ny[2 * ARM_POLY_MAX_FACETS], d[2 * ARM_POLY_MAX_FACETS];
    int n = 0;
    for (int k = 0; k < a->n; k++, n++) {
        nx[n] = a->nx[k];
        ny[n] = a->ny[k];
        d[n] = a->d[k] + arm_poly_support(b, nx[n], ny[n]);
    }
    for (int k = 0; k < b->n; k++, n++) {
        nx[n] = b->nx[k];
        ny[n] = b->ny[k];
        d[n] = b->d[k] + arm_poly_support(a, nx[n], ny[n]);
    }
    return arm_poly_from_rows(out, n, nx, ny, d);
}

int arm_poly_pontryagin(const arm_poly_t *a, const arm_poly_t *b, arm_poly_t *out) {
    double d[ARM_POLY_MAX_FACETS];
    for (int k = 0; k < a->n; k++) d[k] = a->d[k] - arm_poly_support(b, a->nx[k], a->ny[k]);
    return arm_poly_from_rows(out, a->n, a->nx, a->ny, d);
}

void arm_poly_translate(arm_poly_t *p, double tx, double ty) {
    for (int k = 0; k < p->n; k++) p->d[k] += p->nx[k] * tx + p->ny[k] * ty;
}

double arm_poly_area(const arm_poly_t *p) {
    double vx[ARM_POLY_MAX_FACETS], vy[ARM_POLY_MAX_FACETS];
    int n = arm_poly_vertices(p, vx, vy);
    double a2 = 0.0;
    for (int k = 0; k < n; k++) {
        int j = (k + 1) % n;
        a2 += vx[k] * vy[j] - vx[j] * vy[k];
    }
    return 0.5 * a2;
}
