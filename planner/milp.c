/* The planning MILP with GLPK (see milp.h). */
#include "planner/milp.h"

#include <float.h>
#include <glpk.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define R_MAX                  ARM_MAX_ROBOTS
#define H_MAX                  ARM_MAX_HORIZON
#define MILP_EPS               1e-9 /* geometric slack of "always / never" decisions, m */
#define MILP_FEAS_TOL          1e-6 /* feasibility of a supplied point, per row */
#define MILP_REPAIR_LINK_SLACK 0.3  /* m: links a repair may close */
#define MILP_MAX_LEXPR         4 /* terms of a geometric side (two robots, position and velocity) */
#define MILP_HULL_TOL          1e-6 /* segment 0 on the nominal box: the checker's tolerance, m */
#define MILP_SOFT_SLACK        5e-7 /* soft overlap: sigma may reach the x0 depth plus this, m */
#define MILP_SOFT_WEIGHT       1.0  /* objective units per m of remaining overlap, per step */
#define MILP_MAX_EDGES         (R_MAX * (R_MAX - 1) / 2 + R_MAX)
/* Work of one tableau-row evaluation of the branching (glp_eval_tab_row: a BTRAN, then a
 * pass over every row and column with each column's nonzeros), in row-iterations per
 * (rows + columns + nonzeros): measured 0.034 against the search's simplex iterations
 * (node work included) on a 2-robot model, rounded up (docs/PLANNER.md "Bounded
 * deterministic mode"). */
#define MILP_EVAL_WORK_PER_NZ 0.05
#define MILP_DTH_EPS          1e-9 /* GLPK's dual ratio test tolerance of the rule */

enum { LINK_ABSENT = 0, LINK_ALWAYS = 1, LINK_BINARY = 2 };

/* A side of a box disjunction: sign * (p_i[axis] - p_j[axis]) <= beta (p_j = 0 if j < 0). */
typedef struct milp_side {
    int col; /* binary column, 0 when the side is a plain row */
    int axis;
    double sign, beta;
    double cbeta; /* the same for the control points P0, P1 (the human's swept box) */
    /* exact first segment (milp.h exact_first_segment): the side's velocity at step 1
     * at most vbeta (big-M vM), which keeps the path of segment 0 on the side exactly */
    bool exact0;
    double vbeta, vM;
} milp_side_t;

typedef struct milp_disj {
    int i, j, l, n;
    milp_side_t side[4];
    bool hull;    /* rows for P0, P1 of segment l-1 -> l as well (l >= 2) */
    int soft_col; /* soft overlap column sigma (0: none), in [0, soft_max] */
    double soft_max;
} milp_disj_t;

typedef struct milp_tgt {
    int i, e, l, col;
} milp_tgt_t;

/* A linear expression of states at one step: sum coef * (p or v)_rob[axis] + cst
 * (var 0: position, 1: velocity). */
typedef struct milp_lexpr {
    int n, l;
    int rob[MILP_MAX_LEXPR], axis[MILP_MAX_LEXPR], var[MILP_MAX_LEXPR];
    double coef[MILP_MAX_LEXPR];
    double cst;
} milp_lexpr_t;

/* A branching candidate. */
typedef struct milp_cand {
    double key; /* distance of the value from 1/2 */
    int j;
} milp_cand_t;

struct arm_milp {
    const arm_scenario_t *scn;
    int n_robots, max_h;
    arm_box_t rects[ARM_MAX_OBST_RECTS];
    int n_rects;
    arm_octagon_t vel_oct, link_oct, human_oct;

    /* capacities and build buffers (1-based like GLPK) */
    int cap_rows, cap_cols, cap_nnz, cap_disj, cap_tgt;
    int n_rows, n_cols, nnz, n_bin;
    int *ia, *ja;
    double *ar;
    int *row_type;
    double *row_lb, *row_ub;
    int *col_type;
    double *col_lb, *col_ub, *col_obj;
    char *col_bin;
    double *pt, *act; /* a point (n_cols + 1) and row activities (n_rows + 1) */
    double *inc;      /* the incumbent to hand over */
    bool has_inc;

    /* the current row under construction */
    int row_start;
    double row_cst;

    /* index maps */
    int col_r[R_MAX][H_MAX + 1][2], col_v[R_MAX][H_MAX + 1][2];
    int col_up[R_MAX][H_MAX][2], col_um[R_MAX][H_MAX][2];
    int col_goal[R_MAX][2];
    double plo[R_MAX][H_MAX + 1][2], phi[R_MAX][H_MAX + 1][2];
    double vlo[R_MAX][H_MAX + 1][2], vhi[R_MAX][H_MAX + 1][2];
    int link_state[H_MAX + 1][MILP_MAX_EDGES], link_col[H_MAX + 1][MILP_MAX_EDGES];
    unsigned frozen_mask; /* bit i: pb.frozen[i] (set by build) */
    int n_edges, edge_i[MILP_MAX_EDGES], edge_j[MILP_MAX_EDGES]; /* j = -1: the human */
    milp_disj_t *disj;
    int n_disj;
    milp_tgt_t *tgt;
    int n_tgt;

    arm_milp_problem_t pb;
    arm_milp_opts_t opts;
    glp_prob *P;
    bool built, infeasible;
    bool overflow; /* a build buffer was too small (ARM_MILP_CAPACITY), never infeasible */

    /* search state (callback) */
    const arm_milp_limits_t *lim;
    bool inc_given;
    double cb_bound;
    int cb_nodes;
    int cb_last_improve;
    bool stopped_by_gap;
    arm_milp_stop_t cb_stop; /* why the callback ended the search */
    /* work of the current solve (deterministic: work_cap is what it may spend) */
    int it0;          /* glp_get_it_cnt at its start */
    double work_cap;  /* row-iterations, INFINITY when not deterministic */
    double eval_work; /* row-iterations of the branching's evaluations */
    int n_evals;
    /* branching buffers (cap_cols + 1) */
    int *br_ind;
    double *br_val;
    milp_cand_t *br_cand;
};

double arm_milp_now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---- capacity ---------------------------------------------------------------------- */

static void milp_capacity(arm_milp_t *m) {
    int n = m->n_robots, H = m->max_h, nt = m->scn->n_targets, nr = m->n_rects;
    int pairs = n * (n - 1) / 2;
    int cuts = n <= ARM_MILP_CUTS_MAX_ROBOTS ? (1 << n) - 1 : pairs + 1;
    /* per box side: the sample and the two control points of the segment (continuous) */
    int rows_step =
        n * (4 + 8 + 13 * nr + 5 + 5 + 4 * nt + 2 + 2) + pairs * (13 + 8) + n * 8 + cuts;
    int cols_step = n * (8 + 4 * nr + 4 + nt + 1) + pairs * 6 + 2 * n;
    int edges = pairs + n;
    m->cap_rows = H * rows_step + nt + 4 * n + 16;
    m->cap_cols = H * cols_step + 4 * n + 16;
    m->cap_nnz =
        H * (n * (4 * 5 + 8 * 2 + 13 * nr * 3 + 5 * 3 + 4 * (2 + nt) + 5 * nt + 2 * 2 + 2 * 2) +
             pairs * (13 * 6 + 8 * 5) + n * 8 * 3 + cuts * edges) +
        nt * n * H + 4 * n * 2 + 16;
    m->cap_disj = H * (n * (nr + 1) + pairs) + 4;
    m->cap_tgt = H * n * nt + 4;
}

int arm_milp_create(arm_milp_t **out, const arm_scenario_t *scn, int n_robots, int max_horizon) {
    if (out == NULL) return ARM_ERR_INVALID;
    *out = NULL;
    if (scn == NULL || n_robots < 1 || n_robots > R_MAX || max_horizon < 1 || max_horizon > H_MAX)
        return ARM_ERR_INVALID;
    arm_milp_t *m = calloc(1, sizeof *m);
    if (m == NULL) return ARM_ERR_NOMEM;
    *out = m;
    m->scn = scn;
    m->n_robots = n_robots;
    m->max_h = max_horizon;
    m->n_rects = arm_geom_obstacle_rects(scn, m->rects);
    milp_capacity(m);
    m->ia = malloc(sizeof(int) * (m->cap_nnz + 1));
    m->ja = malloc(sizeof(int) * (m->cap_nnz + 1));
    m->ar = malloc(sizeof(double) * (m->cap_nnz + 1));
    m->row_type = malloc(sizeof(int) * (m->cap_rows + 1));
    m->row_lb = malloc(sizeof(double) * (m->cap_rows + 1));
    m->row_ub = malloc(sizeof(double) * (m->cap_rows + 1));
    m->act = malloc(sizeof(double) * (m->cap_rows + 1));
    m->col_type = malloc(sizeof(int) * (m->cap_cols + 1));
    m->col_lb = malloc(sizeof(double) * (m->cap_cols + 1));
    m->col_ub = malloc(sizeof(double) * (m->cap_cols + 1));
    m->col_obj = malloc(sizeof(double) * (m->cap_cols + 1));
    m->col_bin = malloc(m->cap_cols + 1);
    m->pt = malloc(sizeof(double) * (m->cap_cols + 1));
    m->inc = malloc(sizeof(double) * (m->cap_cols + 1));
    m->disj = malloc(sizeof(milp_disj_t) * m->cap_disj);
    m->tgt = malloc(sizeof(milp_tgt_t) * m->cap_tgt);
    m->br_ind = malloc(sizeof(int) * (m->cap_cols + 1));
    m->br_val = malloc(sizeof(double) * (m->cap_cols + 1));
    m->br_cand = malloc(sizeof(milp_cand_t) * (m->cap_cols + 1));
    if (!m->ia || !m->ja || !m->ar || !m->row_type || !m->row_lb || !m->row_ub || !m->act ||
        !m->col_type || !m->col_lb || !m->col_ub || !m->col_obj || !m->col_bin || !m->pt ||
        !m->inc || !m->disj || !m->tgt || !m->br_ind || !m->br_val || !m->br_cand) {
        arm_milp_destroy(m);
        *out = NULL;
        return ARM_ERR_NOMEM;
    }
    /* Edges: robot pairs i < j, then robot-human. */
    for (int i = 0; i < n_robots; i++)
        for (int j = i + 1; j < n_robots; j++) {
            m->edge_i[m->n_edges] = i;
            m->edge_j[m->n_edges++] = j;
        }
    for (int i = 0; i < n_robots; i++) {
        m->edge_i[m->n_edges] = i;
        m->edge_j[m->n_edges++] = -1;
    }
    return ARM_OK;
}

void arm_milp_destroy(arm_milp_t *m) {
    if (m == NULL) return;
    if (m->P) glp_delete_prob(m->P);
    free(m->ia);
    free(m->ja);
    free(m->ar);
    free(m->row_type);
    free(m->row_lb);
    free(m->row_ub);
    free(m->act);
    free(m->col_type);
    free(m->col_lb);
    free(m->col_ub);
    free(m->col_obj);
    free(m->col_bin);
    free(m->pt);
    free(m->inc);
    free(m->disj);
    free(m->tgt);
    free(m->br_ind);
    free(m->br_val);
    free(m->br_cand);
    free(m);
}

/* ---- model assembly helpers -------------------------------------------------------- */

static int add_col(arm_milp_t *m, double lb, double ub, double obj, bool bin) {
    if (m->n_cols >= m->cap_cols) {
        m->overflow = true; /* a capacity error, not an infeasible model: refuse to solve */
        return m->n_cols;
    }
    int j = ++m->n_cols;
    m->col_lb[j] = lb;
    m->col_ub[j] = ub;
    m->col_type[j] = lb == ub ? GLP_FX : GLP_DB;
    m->col_obj[j] = obj;
    m->col_bin[j] = bin;
    if (bin) m->n_bin++;
    return j;
}

static void row_begin(arm_milp_t *m) {
    m->row_start = m->nnz;
    m->row_cst = 0.0;
}

static void row_add(arm_milp_t *m, int col, double coef) {
    if (coef == 0.0) return;
    if (m->nnz >= m->cap_nnz) {
        m->overflow = true;
        return;
    }
    int k = ++m->nnz;
    m->ia[k] = m->n_rows + 1;
    m->ja[k] = col;
    m->ar[k] = coef;
}

/* Position term: a constant at l = 0. */
static void row_add_pos(arm_milp_t *m, int i, int l, int axis, double coef) {
    if (l == 0)
        m->row_cst += coef * m->pb.x0[i][axis == 0 ? 0 : 2];
    else
        row_add(m, m->col_r[i][l][axis], coef);
}

static void row_add_vel(arm_milp_t *m, int i, int l, int axis, double coef) {
    if (l == 0)
        m->row_cst += coef * m->pb.x0[i][axis == 0 ? 1 : 3];
    else
        row_add(m, m->col_v[i][l][axis], coef);
}

/* Close the row: lb <= expr + cst <= ub; GLP_FR/LO/UP/DB/FX by the infinities. */
static void row_end(arm_milp_t *m, double lb, double ub) {
    if (m->n_rows >= m->cap_rows) {
        m->overflow = true;
        m->nnz = m->row_start;
        return;
    }
    int r = ++m->n_rows;
    lb -= m->row_cst;
    ub -= m->row_cst;
    int t;
    if (isinf(lb) && isinf(ub))
        t = GLP_FR;
    else if (isinf(ub))
        t = GLP_LO;
    else if (isinf(lb))
        t = GLP_UP;
    else if (lb == ub)
        t = GLP_FX;
    else
        t = GLP_DB;
    m->row_type[r] = t;
    m->row_lb[r] = isinf(lb) ? 0.0 : lb;
    m->row_ub[r] = isinf(ub) ? 0.0 : ub;
}

static void lexpr_range(const arm_milp_t *m, const milp_lexpr_t *e, double *mn, double *mx) {
    double lo = e->cst, hi = e->cst;
    for (int k = 0; k < e->n; k++) {
        int r = e->rob[k], l = e->l, a_ = e->axis[k];
        double a = e->var[k] ? m->vlo[r][l][a_] : m->plo[r][l][a_];
        double b = e->var[k] ? m->vhi[r][l][a_] : m->phi[r][l][a_];
        double c = e->coef[k];
        lo += c > 0 ? c * a : c * b;
        hi += c > 0 ? c * b : c * a;
    }
    *mn = lo;
    *mx = hi;
}

/* Emit "expr - sigma + M b <= beta + M" (b = col, 0 for a plain row "expr - sigma <= beta";
 * sigma = the column scol, none when 0). */
static void emit_le_soft(arm_milp_t *m, const milp_lexpr_t *e, double beta, int bcol, double M,
                         int scol) {
    row_begin(m);
    for (int k = 0; k < e->n; k++) {
        if (e->var[k])
            row_add_vel(m, e->rob[k], e->l, e->axis[k], e->coef[k]);
        else
            row_add_pos(m, e->rob[k], e->l, e->axis[k], e->coef[k]);
    }
    m->row_cst += e->cst;
    if (scol > 0) row_add(m, scol, -1.0);
    if (bcol > 0) {
        row_add(m, bcol, M);
        row_end(m, -INFINITY, beta + M);
    } else {
        row_end(m, -INFINITY, beta);
    }
}

static void emit_le(arm_milp_t *m, const milp_lexpr_t *e, double beta, int bcol, double M) {
    emit_le_soft(m, e, beta, bcol, M, 0);
}

/* Value of e at the point pt (terms at step 0 are the problem's x0). */
static double lexpr_eval(const arm_milp_t *m, const milp_lexpr_t *e, const double *pt) {
    double v = e->cst;
    for (int k = 0; k < e->n; k++) {
        int r = e->rob[k], a = e->axis[k];
        double x;
        if (e->l == 0)
            x = m->pb.x0[r][2 * a + e->var[k]];
        else
            x = pt[e->var[k] ? m->col_v[r][e->l][a] : m->col_r[r][e->l][a]];
        v += e->coef[k] * x;
    }
    return v;
}

static void side_expr(const milp_disj_t *d, const milp_side_t *s, milp_lexpr_t *e) {
    e->n = 1;
    e->l = d->l;
    e->cst = 0.0;
    e->rob[0] = d->i;
    e->axis[0] = s->axis;
    e->var[0] = 0;
    e->coef[0] = s->sign;
    if (d->j >= 0) {
        e->n = 2;
        e->rob[1] = d->j;
        e->axis[1] = s->axis;
        e->var[1] = 0;
        e->coef[1] = -s->sign;
    }
}

/* e (positions r(l) only) plus T/2 times the same terms on v(l): r(l) + v(l) T/2. */
static void add_half_step_velocity(const arm_milp_t *m, milp_lexpr_t *e) {
    double h = m->scn->params.sample_period_s / 2;
    int n0 = e->n;
    for (int k = 0; k < n0; k++) {
        e->rob[e->n] = e->rob[k];
        e->axis[e->n] = e->axis[k];
        e->var[e->n] = 1;
        e->coef[e->n++] = h * e->coef[k];
    }
}

/* A control point of the side's expression: w = 0 the sample at step l (P2 of segment
 * l-1 -> l), w = 1 P0 = the position at l-1, w = 2 P1 = position + T/2 velocity at l-1. */
static void point_expr(const arm_milp_t *m, const milp_disj_t *d, const milp_side_t *s, int w,
                       milp_lexpr_t *e) {
    side_expr(d, s, e);
    if (w == 0) return;
    e->l = d->l - 1;
    if (w == 2) add_half_step_velocity(m, e);
}

/* The terminal control point r(l) + v(l) T/2 of the side's expression at step l (milp.h
 * terminal_room): P1 of a segment after the horizon. */
static void term_expr(const arm_milp_t *m, const milp_disj_t *d, const milp_side_t *s,
                      milp_lexpr_t *e) {
    side_expr(d, s, e);
    add_half_step_velocity(m, e);
}

/* Robot i (minus robot j when j >= 0) outside the open box b at step l (b in the
 * coordinates of p_i - p_j), one side binary per side that can hold. hull: the control
 * points P0, P1 of segment l-1 -> l on the same side (milp.h "continuous"); at l = 1 they
 * are data: the sides they violate are dropped, then (none left) the box without its
 * margin g_nom is tried, then the hull is waived for this box. soft_max > 0: the soft
 * overlap column sigma in [0, soft_max] relaxes every row of the box (milp.h), and before
 * the waiver at l = 1 the side of P0 alone is kept (an overlapping pair does not pass
 * through itself). */
enum { PASS_HULL, PASS_HULL_NOMINAL, PASS_EXACT0, PASS_P0, PASS_NONE };

/* The side's expression on the velocities at step l (the derivative of side_expr). */
static void side_vel_expr(const milp_disj_t *d, const milp_side_t *s, int l, milp_lexpr_t *e) {
    side_expr(d, s, e);
    e->l = l;
    for (int k = 0; k < e->n; k++) e->var[k] = 1;
}

/* Segment 0 on one side, exactly (PASS_EXACT0): with the side's expression e(t) = e0 +
 * ev0 t + eu t^2 / 2 over [0, T] (e0, ev0 data, eu the side's input at step 0, constant
 * over the step) and P0 strictly on it (dist = beta - e0 > 0), e(t) <= beta on [0, T]
 * iff e(T) <= beta (the sample row) and, when P1 = e0 + ev0 T/2 is beyond beta (then
 * ev0 > 0), eu <= -ev0^2 / (2 dist) (the interior maximum e0 + ev0^2 / (2 |eu|) within
 * beta; the other case, a maximum at T, contradicts P1 beyond beta and the sample row).
 * With eu = (ev(1) - ev0) / T: ev(1) <= ev0 - T ev0^2 / (2 dist), a row on the velocities
 * at step 1. Returns false when P0 is not strictly on the side; *exact false when P1 is on
 * it too (no velocity row needed). */
static bool exact0_bound(const arm_milp_t *m, const milp_disj_t *d, const milp_side_t *s,
                         double beta, bool *exact, double *vbeta) {
    double T = m->scn->params.sample_period_s;
    milp_lexpr_t e;
    point_expr(m, d, s, 1, &e);
    double dist = beta - lexpr_eval(m, &e, NULL);
    if (dist <= MILP_EPS) return false;
    side_vel_expr(d, s, 0, &e);
    double ev0 = lexpr_eval(m, &e, NULL);
    *exact = ev0 * T / 2 > dist;
    *vbeta = ev0 - T * ev0 * ev0 / (2 * dist);
    return true;
}
static void add_box_disjunction_hb(arm_milp_t *m, int i, int j, int l, arm_box_t b,
                                   const arm_box_t *hb, bool hull, double g_nom, double soft_max) {
    milp_side_t cand[4] = { { 0, 0, 1.0, b.xmin, b.xmin, false, 0, 0 },
                            { 0, 0, -1.0, -b.xmax, -b.xmax, false, 0, 0 },
                            { 0, 1, 1.0, b.ymin, b.ymin, false, 0, 0 },
                            { 0, 1, -1.0, -b.ymax, -b.ymax, false, 0, 0 } };
    /* the control points P0, P1 against hb (the human's swept box), the sample against b */
    double hbeta[4] = { b.xmin, -b.xmax, b.ymin, -b.ymax };
    if (hb != NULL) {
        hbeta[0] = hb->xmin;
        hbeta[1] = -hb->xmax;
        hbeta[2] = hb->ymin;
        hbeta[3] = -hb->ymax;
    }
    milp_disj_t d;
    memset(&d, 0, sizeof d);
    d.i = i;
    d.j = j;
    d.l = l;
    double sig = soft_max > 0 ? soft_max : 0.0;
    /* terminal_room: an obstacle's box at the last step holds r(N) + v(N) T/2 too */
    const bool term =
        m->opts.terminal_room && !m->opts.stop_at_end && j < 0 && hb == NULL && l == m->pb.horizon;
    double Ms[4][4];
    bool need[4][4];
    int passes[4], n_pass = 0;
    if (hull) passes[n_pass++] = PASS_HULL;
    if (l == 1 && !(hull && m->opts.strict_first_segment)) {
        if (hull) passes[n_pass++] = PASS_HULL_NOMINAL;
        if (hull && sig == 0 && m->opts.exact_first_segment) passes[n_pass++] = PASS_EXACT0;
        if (sig > 0) passes[n_pass++] = PASS_P0;
        passes[n_pass++] = PASS_NONE;
    } else if (!hull) {
        passes[n_pass++] = PASS_NONE;
    }
    for (int q = 0; q < n_pass; q++) {
        int pass = passes[q];
        int w_max = pass == PASS_NONE || pass == PASS_EXACT0 ? 0 : pass == PASS_P0 ? 1 : 2;
        double relax = pass == PASS_HULL_NOMINAL ? g_nom + MILP_HULL_TOL : 0.0;
        d.n = 0;
        for (int k = 0; k < 4; k++) {
            bool always = true, cannot = false;
            double Mk[4] = { 0, 0, 0, 0 };
            bool nk[4] = { false, false, false, false };
            for (int w = 0; w <= w_max; w++) {
                milp_lexpr_t e;
                double mn, mx;
                point_expr(m, &d, &cand[k], w, &e);
                lexpr_range(m, &e, &mn, &mx);
                double beta = w > 0 ? hbeta[k] + relax : cand[k].beta;
                if (mx > beta + MILP_EPS) always = false;
                /* P0, P1 of segment 0 are data, often on the boundary (the previous
                 * solution's active row): they may miss it by the tolerance */
                double tol = w > 0 && l == 1 ? -MILP_HULL_TOL : MILP_EPS;
                if (mn - sig > beta - tol) cannot = true;
                Mk[w] = mx - beta;
                nk[w] = mx > beta + MILP_EPS;
            }
            if (term) {
                milp_lexpr_t e;
                double mn, mx;
                term_expr(m, &d, &cand[k], &e);
                lexpr_range(m, &e, &mn, &mx);
                if (mx > cand[k].beta + MILP_EPS) always = false;
                if (mn > cand[k].beta + MILP_EPS) cannot = true;
                Mk[3] = mx - cand[k].beta;
                nk[3] = mx > cand[k].beta + MILP_EPS;
            }
            bool ex = false;
            double vb = 0, vM = 0;
            if (pass == PASS_EXACT0) {
                /* P0 strictly on the nominal side, the velocity row where P1 is not */
                if (!exact0_bound(m, &d, &cand[k], hbeta[k] + g_nom + MILP_HULL_TOL, &ex, &vb))
                    continue;
                if (ex) {
                    milp_lexpr_t ve;
                    double vmn, vmx;
                    side_vel_expr(&d, &cand[k], 1, &ve);
                    lexpr_range(m, &ve, &vmn, &vmx);
                    if (vmn > vb - MILP_EPS) cannot = true; /* beyond the braking reach */
                    if (vmx > vb + MILP_EPS)
                        always = false;
                    else
                        ex = false;
                    vM = vmx - vb;
                }
            }
            if (always) return; /* always holds: nothing to enforce */
            if (cannot) continue;
            for (int w = 0; w < 4; w++) {
                Ms[d.n][w] = Mk[w];
                need[d.n][w] = nk[w];
            }
            d.side[d.n] = cand[k];
            d.side[d.n].exact0 = ex;
            d.side[d.n].vbeta = vb;
            d.side[d.n].vM = vM;
            d.side[d.n++].cbeta = hbeta[k];
        }
        if (d.n > 0) {
            d.hull = pass == PASS_HULL && l >= 2;
            break;
        }
    }
    if (d.n == 0) {
        m->infeasible = true;
        return;
    }
    if (sig > 0) {
        d.soft_col = add_col(m, 0, sig, MILP_SOFT_WEIGHT, false);
        d.soft_max = sig;
    }
    if (d.n >= 2)
        for (int k = 0; k < d.n; k++) d.side[k].col = add_col(m, 0, 1, 0, true);
    for (int k = 0; k < d.n; k++)
        for (int w = 0; w <= (d.hull ? 2 : 0); w++) {
            if (w > 0 && !need[k][w]) continue; /* this control point always holds */
            milp_lexpr_t e;
            point_expr(m, &d, &d.side[k], w, &e);
            emit_le_soft(m, &e, w > 0 ? d.side[k].cbeta : d.side[k].beta,
                         d.n >= 2 ? d.side[k].col : 0, d.n >= 2 ? Ms[k][w] : 0.0, d.soft_col);
        }
    for (int k = 0; term && k < d.n; k++)
        if (need[k][3]) {
            milp_lexpr_t e;
            term_expr(m, &d, &d.side[k], &e);
            emit_le_soft(m, &e, d.side[k].beta, d.n >= 2 ? d.side[k].col : 0,
                         d.n >= 2 ? Ms[k][3] : 0.0, d.soft_col);
        }
    for (int k = 0; k < d.n; k++)
        if (d.side[k].exact0) {
            milp_lexpr_t e;
            side_vel_expr(&d, &d.side[k], 1, &e);
            emit_le(m, &e, d.side[k].vbeta, d.n >= 2 ? d.side[k].col : 0,
                    d.n >= 2 ? d.side[k].vM : 0.0);
        }
    if (d.n >= 2) {
        row_begin(m);
        for (int k = 0; k < d.n; k++) row_add(m, d.side[k].col, 1.0);
        row_end(m, 1.0, m->opts.exactly_one_side ? 1.0 : INFINITY);
    }
    if (m->n_disj < m->cap_disj)
        m->disj[m->n_disj++] = d;
    else
        m->overflow = true;
}

static void add_box_disjunction(arm_milp_t *m, int i, int j, int l, arm_box_t b, bool hull,
                                double g_nom, double soft_max) {
    add_box_disjunction_hb(m, i, j, l, b, NULL, hull, g_nom, soft_max);
}

/* Link between robot i and robot j (j >= 0) or the human (j < 0) at step l. */
static void add_link(arm_milp_t *m, int edge, int l) {
    int i = m->edge_i[edge], j = m->edge_j[edge];
    if ((m->frozen_mask >> i) & 1u || (j >= 0 && (m->frozen_mask >> j) & 1u)) { /* no node */
        m->link_state[l][edge] = LINK_ABSENT;
        return;
    }
    const arm_octagon_t *o = j >= 0 ? &m->link_oct : &m->human_oct;
    milp_lexpr_t e[ARM_OCT_N];
    double M[ARM_OCT_N];
    bool need[ARM_OCT_N];
    int n_need = 0;
    for (int k = 0; k < ARM_OCT_N; k++) {
        milp_lexpr_t *x = &e[k];
        x->l = l;
        x->n = 0;
        x->cst = 0.0;
        for (int a = 0; a < 2; a++) {
            double c = a == 0 ? o->nx[k] : o->ny[k];
            x->rob[x->n] = i;
            x->axis[x->n] = a;
            x->var[x->n] = 0;
            x->coef[x->n++] = c;
            if (j >= 0) {
                x->rob[x->n] = j;
                x->axis[x->n] = a;
                x->var[x->n] = 0;
                x->coef[x->n++] = -c;
            } else {
                x->cst -= c * m->pb.human_xy[m->opts.human_link_same_step ? l : l - 1][a];
            }
        }
        double mn, mx;
        lexpr_range(m, x, &mn, &mx);
        if (mn > o->d[k] - MILP_EPS) {
            m->link_state[l][edge] = LINK_ABSENT;
            return;
        }
        need[k] = mx > o->d[k] + MILP_EPS;
        M[k] = mx - o->d[k];
        n_need += need[k];
    }
    if (n_need == 0) {
        m->link_state[l][edge] = LINK_ALWAYS;
        return;
    }
    int col = add_col(m, 0, 1, 0, true);
    m->link_state[l][edge] = LINK_BINARY;
    m->link_col[l][edge] = col;
    for (int k = 0; k < ARM_OCT_N; k++)
        if (need[k]) emit_le(m, &e[k], o->d[k], col, M[k]);
}

static void add_connectivity(arm_milp_t *m, int l) {
    int n = m->n_robots;
    bool cuts = m->opts.connectivity == ARM_CONN_CUTS && n <= ARM_MILP_CUTS_MAX_ROBOTS;
    const unsigned frozen = m->frozen_mask;
    if (frozen == (1u << n) - 1u) return; /* nobody to connect */
    if (cuts) {
        for (unsigned S = 1; S < (1u << n); S++) {
            if (S & frozen) continue; /* cuts of the live robots and the human only */
            bool sat = false;
            int n_bin = 0;
            row_begin(m);
            for (int g = 0; g < m->n_edges && !sat; g++) {
                int i = m->edge_i[g], j = m->edge_j[g];
                bool in_i = (S >> i) & 1u, in_j = j >= 0 ? ((S >> j) & 1u) : false;
                if (in_i == in_j) continue;
                if (m->link_state[l][g] == LINK_ALWAYS) sat = true;
                if (m->link_state[l][g] == LINK_BINARY) {
                    row_add(m, m->link_col[l][g], 1.0);
                    n_bin++;
                }
            }
            if (sat) {
                m->nnz = m->row_start;
                continue;
            }
            if (n_bin == 0) {
                m->nnz = m->row_start;
                m->infeasible = true;
                return;
            }
            row_end(m, 1.0, INFINITY);
        }
        return;
    }
    /* Degree condition (corrected) between robots, plus one robot-human link. */
    int pair_edge[R_MAX][R_MAX];
    for (int g = 0; g < m->n_edges; g++)
        if (m->edge_j[g] >= 0) {
            pair_edge[m->edge_i[g]][m->edge_j[g]] = g;
            pair_edge[m->edge_j[g]][m->edge_i[g]] = g;
        }
    int n_live = n - __builtin_popcount(frozen); /* the degree rule over the live robots */
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            if ((frozen >> i) & 1u || (frozen >> j) & 1u) continue;
            double coef[MILP_MAX_EDGES] = { 0 };
            for (int k = 0; k < n; k++) {
                if ((frozen >> k) & 1u) continue;
                if (k != i) coef[pair_edge[i][k]] += 1.0;
                if (k != j) coef[pair_edge[j][k]] += 1.0;
            }
            /* printed: deg_i + deg_j >= n; corrected: + (n - 1) b_ij >= n - 1 */
            const bool printed = m->opts.connectivity == ARM_CONN_DEGREE_PRINTED;
            const double rhs = printed ? n_live : n_live - 1;
            if (!printed) coef[pair_edge[i][j]] += n_live - 1;
            row_begin(m);
            double cst = 0.0;
            for (int g = 0; g < m->n_edges; g++) {
                if (coef[g] == 0.0) continue;
                if (m->link_state[l][g] == LINK_ALWAYS) cst += coef[g];
                if (m->link_state[l][g] == LINK_BINARY) row_add(m, m->link_col[l][g], coef[g]);
            }
            m->row_cst = cst;
            if (cst >= rhs) {
                m->nnz = m->row_start;
                continue;
            }
            if (m->nnz == m->row_start) {
                m->infeasible = true;
                return;
            }
            row_end(m, rhs, INFINITY);
        }
    row_begin(m);
    for (int g = 0; g < m->n_edges; g++) {
        if (m->edge_j[g] >= 0) continue;
        if (m->link_state[l][g] == LINK_ALWAYS) {
            m->nnz = m->row_start;
            return;
        }
        if (m->link_state[l][g] == LINK_BINARY) row_add(m, m->link_col[l][g], 1.0);
    }
    if (m->nnz == m->row_start) {
        m->infeasible = true;
        return;
    }
    row_end(m, 1.0, INFINITY);
}

/* Targets of robot i at step l: at most one, centre in its (shrunk) cell. */
static void add_targets(arm_milp_t *m, int i, int l, int *n_per_target_cols) {
    (void)n_per_target_cols;
    const arm_scenario_t *s = m->scn;
    double g = m->opts.target_margin_m;
    int cols[ARM_MAX_TARGETS], es[ARM_MAX_TARGETS], n = 0;
    arm_box_t boxes[ARM_MAX_TARGETS];
    for (int e = 0; e < s->n_targets; e++) {
        if (!((m->pb.robot_targets >> e) & 1u)) continue;
        arm_box_t b = arm_geom_box_grow(arm_geom_cell_box(s->targets[e].cell), -g, -g);
        if (b.xmax < m->plo[i][l][0] - MILP_EPS || b.xmin > m->phi[i][l][0] + MILP_EPS ||
            b.ymax < m->plo[i][l][1] - MILP_EPS || b.ymin > m->phi[i][l][1] + MILP_EPS)
            continue;
        es[n] = e;
        boxes[n] = b;
        cols[n] = add_col(m, 0, 1, -m->scn->params.gamma_t, true);
        if (m->n_tgt < m->cap_tgt) {
            milp_tgt_t t = { i, e, l, cols[n] };
            m->tgt[m->n_tgt++] = t;
        } else {
            m->overflow = true;
        }
        n++;
    }
    if (n == 0) return;
    if (n >= 2) {
        row_begin(m);
        for (int k = 0; k < n; k++) row_add(m, cols[k], 1.0);
        row_end(m, -INFINITY, 1.0);
    }
    for (int a = 0; a < 2; a++) {
        double lo = m->plo[i][l][a], hi = m->phi[i][l][a];
        int groups = m->opts.aggregate_targets ? 1 : n;
        for (int gi = 0; gi < groups; gi++) {
            int k0 = m->opts.aggregate_targets ? 0 : gi,
                k1 = m->opts.aggregate_targets ? n : gi + 1;
            /* p >= lo + sum (bmin - lo)+ b */
            row_begin(m);
            row_add(m, m->col_r[i][l][a], 1.0);
            bool any = false;
            for (int k = k0; k < k1; k++) {
                double bmin = a == 0 ? boxes[k].xmin : boxes[k].ymin;
                if (bmin - lo > MILP_EPS) {
                    row_add(m, cols[k], -(bmin - lo));
                    any = true;
                }
            }
            if (any)
                row_end(m, lo, INFINITY);
            else
                m->nnz = m->row_start;
            /* p <= hi - sum (hi - bmax)+ b */
            row_begin(m);
            row_add(m, m->col_r[i][l][a], 1.0);
            any = false;
            for (int k = k0; k < k1; k++) {
                double bmax = a == 0 ? boxes[k].xmax : boxes[k].ymax;
                if (hi - bmax > MILP_EPS) {
                    row_add(m, cols[k], hi - bmax);
                    any = true;
                }
            }
            if (any)
                row_end(m, -INFINITY, hi);
            else
                m->nnz = m->row_start;
        }
    }
    (void)es;
}

/* ---- build ------------------------------------------------------------------------- */

/* The box swept by the human's body (human_size_x/y) moving from a to b, grown by grow. */
static arm_box_t human_swept_box(const arm_params_t *p, const double a[2], const double b[2],
                                 double grow) {
    double hx = p->human_size_x_m / 2 + grow, hy = p->human_size_y_m / 2 + grow;
    arm_box_t r = { fmin(a[0], b[0]) - hx, fmax(a[0], b[0]) + hx, fmin(a[1], b[1]) - hy,
                    fmax(a[1], b[1]) + hy };
    return r;
}

/* The phases of arm_milp_build, in its order; each appends its columns and rows. */

/* Phase 0: the problem and options kept, counts and column maps cleared, the octagons. */
static void build_reset(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots;
    m->pb = *pb;
    m->opts = *o;
    m->frozen_mask = 0;
    for (int i = 0; i < n; i++)
        if (pb->frozen[i]) m->frozen_mask |= 1u << i;
    m->n_rows = m->n_cols = m->nnz = m->n_bin = 0;
    m->n_disj = m->n_tgt = 0;
    m->infeasible = false;
    m->overflow = false;
    m->has_inc = false;
    m->built = false;
    memset(m->col_r, 0, sizeof m->col_r);
    memset(m->col_v, 0, sizeof m->col_v);
    memset(m->col_goal, 0, sizeof m->col_goal);
    memset(m->link_state, 0, sizeof m->link_state);

    arm_geom_octagon(p->v_max_mps, &m->vel_oct);
    arm_octagon_t c;
    arm_geom_octagon(p->comm_radius_m, &c);
    arm_geom_octagon_shrink_box(&c, o->margin_m, o->margin_m, &m->link_oct);
    arm_octagon_t hc;
    arm_geom_human_link_region(p, &hc);
    arm_geom_octagon_shrink_box(&hc, o->margin_m, o->margin_m, &m->human_oct);
}

/* Phase 1: reach intervals within the arena and the speed cap (m->plo/phi/vlo/vhi);
 * a frozen robot's trajectory is data. Sets m->infeasible on an empty interval. */
static void build_bounds(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = pb->horizon;
    double T = p->sample_period_s;
    arm_box_t arena = arm_geom_arena_centre_box(p);
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 2; a++) {
            if (pb->frozen[i]) {
                for (int l = 0; l <= N; l++) {
                    m->plo[i][l][a] = m->phi[i][l][a] =
                        l == 0 ? pb->x0[i][2 * a] : pb->frozen_x[i][l][2 * a];
                    m->vlo[i][l][a] = m->vhi[i][l][a] =
                        l == 0 ? pb->x0[i][2 * a + 1] : pb->frozen_x[i][l][2 * a + 1];
                }
                continue;
            }
            double lo[H_MAX + 1], hi[H_MAX + 1], vl[H_MAX + 1], vh[H_MAX + 1];
            arm_geom_reach_axis(pb->x0[i][2 * a], pb->x0[i][2 * a + 1], T, p->a_max_mps2,
                                p->v_max_mps, N, lo, hi, vl, vh);
            double amin = a == 0 ? arena.xmin : arena.ymin, amax = a == 0 ? arena.xmax : arena.ymax;
            for (int l = 0; l <= N; l++) {
                if (l == 0) {
                    m->plo[i][0][a] = m->phi[i][0][a] = pb->x0[i][2 * a];
                    m->vlo[i][0][a] = m->vhi[i][0][a] = pb->x0[i][2 * a + 1];
                    continue;
                }
                m->plo[i][l][a] = fmax(lo[l], amin);
                m->phi[i][l][a] = fmin(hi[l], amax);
                m->vlo[i][l][a] = fmax(vl[l], -p->v_max_mps);
                m->vhi[i][l][a] = fmin(vh[l], p->v_max_mps);
                if (l == N && o->stop_at_end) m->vlo[i][l][a] = m->vhi[i][l][a] = 0.0;
                if (m->plo[i][l][a] > m->phi[i][l][a] + MILP_EPS ||
                    m->vlo[i][l][a] > m->vhi[i][l][a] + MILP_EPS)
                    m->infeasible = true;
                if (m->plo[i][l][a] > m->phi[i][l][a]) m->plo[i][l][a] = m->phi[i][l][a];
                if (m->vlo[i][l][a] > m->vhi[i][l][a]) m->vlo[i][l][a] = m->vhi[i][l][a];
            }
        }
}

/* Phase 2: position, velocity and acceleration (u+, u-) columns. */
static void build_motion_columns(arm_milp_t *m, const arm_milp_problem_t *pb,
                                 const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = pb->horizon;
    (void)o;
    for (int i = 0; i < n; i++) {
        for (int l = 1; l <= N; l++)
            for (int a = 0; a < 2; a++) {
                m->col_r[i][l][a] = add_col(m, m->plo[i][l][a], m->phi[i][l][a], 0, false);
                m->col_v[i][l][a] = add_col(m, m->vlo[i][l][a], m->vhi[i][l][a], 0, false);
            }
        for (int l = 0; l < N; l++)
            for (int a = 0; a < 2; a++) {
                if (pb->frozen[i]) {
                    double up = fmax(pb->frozen_u[i][l][a], 0.0),
                           um = fmax(-pb->frozen_u[i][l][a], 0.0);
                    m->col_up[i][l][a] = add_col(m, up, up, p->gamma_u, false);
                    m->col_um[i][l][a] = add_col(m, um, um, p->gamma_u, false);
                    continue;
                }
                m->col_up[i][l][a] = add_col(m, 0, p->a_max_mps2, p->gamma_u, false);
                m->col_um[i][l][a] = add_col(m, 0, p->a_max_mps2, p->gamma_u, false);
            }
    }
}

/* Phase 3: double-integrator dynamics and the velocity octagon (not for a frozen
 * robot: its columns are data). */
static void build_dynamics(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = pb->horizon;
    double T = p->sample_period_s;
    (void)o;
    for (int i = 0; i < n; i++)
        for (int l = 0; l < N && !pb->frozen[i]; l++)
            for (int a = 0; a < 2; a++) {
                row_begin(m);
                row_add_vel(m, i, l + 1, a, 1.0);
                row_add_vel(m, i, l, a, -1.0);
                row_add(m, m->col_up[i][l][a], -T);
                row_add(m, m->col_um[i][l][a], T);
                row_end(m, 0.0, 0.0);
                row_begin(m);
                row_add_pos(m, i, l + 1, a, 1.0);
                row_add_pos(m, i, l, a, -1.0);
                row_add_vel(m, i, l, a, -T);
                row_add(m, m->col_up[i][l][a], -T * T / 2);
                row_add(m, m->col_um[i][l][a], T * T / 2);
                row_end(m, 0.0, 0.0);
            }
    for (int i = 0; i < n; i++)
        for (int l = 1; l <= N && !pb->frozen[i]; l++)
            for (int k = 0; k < ARM_OCT_N; k++) {
                const arm_octagon_t *v = &m->vel_oct;
                double mx =
                    (v->nx[k] > 0 ? v->nx[k] * m->vhi[i][l][0] : v->nx[k] * m->vlo[i][l][0]) +
                    (v->ny[k] > 0 ? v->ny[k] * m->vhi[i][l][1] : v->ny[k] * m->vlo[i][l][1]);
                if (mx <= v->d[k]) continue;
                row_begin(m);
                row_add(m, m->col_v[i][l][0], v->nx[k]);
                row_add(m, m->col_v[i][l][1], v->ny[k]);
                row_end(m, -INFINITY, v->d[k]);
            }
}

/* Phase 4: avoidance of obstacles, the human's safety box and robot pairs at each
 * sample; with o->continuous the segments between the samples too (milp.h). */
static void build_avoidance(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = pb->horizon;
    double g = o->margin_m, s = p->robot_size_m;
    bool hull = o->continuous;
    double soft[R_MAX][R_MAX];
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double d0 = fmax(fabs(pb->x0[i][0] - pb->x0[j][0]), fabs(pb->x0[i][2] - pb->x0[j][2]));
            soft[i][j] = o->soft_overlap && d0 < s + g ? s + g - d0 + MILP_SOFT_SLACK : 0.0;
        }
    for (int l = 1; l <= N; l++)
        for (int i = 0; i < n; i++) {
            hull = o->continuous && (o->continuous_steps <= 0 || l <= o->continuous_steps);
            /* a frozen robot has no rows of its own, only its pairs with live robots */
            for (int k = 0; k < m->n_rects && !pb->frozen[i]; k++)
                add_box_disjunction(m, i, -1, l,
                                    arm_geom_box_grow(m->rects[k], s / 2 + g, s / 2 + g), hull, g,
                                    0.0);
            if (!pb->frozen[i] && (!o->human_box_first_step_only || l == 1)) {
                arm_box_t hb =
                    arm_geom_human_safety_box(p, pb->human_xy[l - 1][0], pb->human_xy[l - 1][1]);
                hb = arm_geom_box_grow(hb, g, g);
                double dx = fmin(pb->x0[i][0] - hb.xmin, hb.xmax - pb->x0[i][0]);
                double dy = fmin(pb->x0[i][2] - hb.ymin, hb.ymax - pb->x0[i][2]);
                double depth = fmin(dx, dy); /* > 0: x0 inside this box */
                /* Between the samples (hull, not for the fallbacks' step-1 box): the path of
                 * segment l-1 -> l clear of the box swept by her body walking h(l-1) -> h(l)
                 * as predicted, grown by the robot's half size (inside hb: one binary). */
                arm_box_t sw = human_swept_box(p, pb->human_xy[l - 1], pb->human_xy[l], s / 2 + g);
                add_box_disjunction_hb(
                    m, i, -1, l, hb, &sw,
                    hull && (o->human_continuous || l <= o->human_first_steps) &&
                        !o->human_box_first_step_only,
                    g, o->soft_overlap && depth > 0 ? depth + MILP_SOFT_SLACK : 0.0);
            }
            for (int j = i + 1; j < n; j++) {
                if (pb->frozen[i] && pb->frozen[j]) continue; /* nobody plans that pair */
                arm_box_t rb = arm_geom_box_centred(0, 0, s + g, s + g);
                add_box_disjunction(m, i, j, l, rb, hull, g, soft[i][j]);
            }
        }
}

/* Phase 5: the arena between the samples: P1 = r(l) + T/2 v(l) inside it (l >= 1; at
 * l = 0 P1 is data: inside, the exact braking row of segment 0, or the segment waived).
 * P0 and P2 are inside by the bounds. */
static void build_arena_between(arm_milp_t *m, const arm_milp_problem_t *pb,
                                const arm_milp_opts_t *o) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = pb->horizon;
    double T = p->sample_period_s;
    arm_box_t arena = arm_geom_arena_centre_box(p);
    bool hull = o->continuous;
    if (hull && o->strict_first_segment)
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 2 && !pb->frozen[i]; a++) {
                double amin = a == 0 ? arena.xmin : arena.ymin,
                       amax = a == 0 ? arena.xmax : arena.ymax;
                double p1 = pb->x0[i][2 * a] + T / 2 * pb->x0[i][2 * a + 1];
                if (p1 < amin - MILP_EPS || p1 > amax + MILP_EPS) m->infeasible = true;
            }
    /* Segment 0 with P1 (data) outside the arena on an axis and P0 inside: the path stays
     * inside iff the velocity at step 1 is within the bound of exact0_bound (the wall as
     * the side); beyond the braking reach the segment is waived as before. */
    if (hull && !o->strict_first_segment && o->exact_first_segment)
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 2 && !pb->frozen[i]; a++) {
                double amin = a == 0 ? arena.xmin : arena.ymin,
                       amax = a == 0 ? arena.xmax : arena.ymax;
                double x = pb->x0[i][2 * a], v = pb->x0[i][2 * a + 1], p1 = x + T / 2 * v;
                if (p1 > amax && amax - x > MILP_EPS) {
                    double vb = v - T * v * v / (2 * (amax - x));
                    if (m->vlo[i][1][a] <= vb - MILP_EPS && m->vhi[i][1][a] > vb) {
                        row_begin(m);
                        row_add(m, m->col_v[i][1][a], 1.0);
                        row_end(m, -INFINITY, vb);
                    }
                } else if (p1 < amin && x - amin > MILP_EPS) {
                    double vb = v + T * v * v / (2 * (x - amin));
                    if (m->vhi[i][1][a] >= vb + MILP_EPS && m->vlo[i][1][a] < vb) {
                        row_begin(m);
                        row_add(m, m->col_v[i][1][a], 1.0);
                        row_end(m, vb, INFINITY);
                    }
                }
            }
    /* terminal_room: P1 of a segment after the horizon, r(N) + v(N) T/2, in the arena too
     * (whatever the model between the instants: the sampled and first-step retries too) */
    const bool term = o->terminal_room && !o->stop_at_end;
    for (int i = 0; i < n; i++)
        for (int l = 1; l <= N && !pb->frozen[i]; l++) {
            bool inner = hull && l < N && (o->continuous_steps <= 0 || l < o->continuous_steps);
            if (!inner && !(term && l == N)) continue;
            for (int a = 0; a < 2; a++) {
                double amin = a == 0 ? arena.xmin : arena.ymin,
                       amax = a == 0 ? arena.xmax : arena.ymax;
                double lo = m->plo[i][l][a] + T / 2 * m->vlo[i][l][a];
                double hi = m->phi[i][l][a] + T / 2 * m->vhi[i][l][a];
                bool nlo = lo<amin - MILP_EPS, nhi = hi> amax + MILP_EPS;
                if (!nlo && !nhi) continue;
                row_begin(m);
                row_add(m, m->col_r[i][l][a], 1.0);
                row_add(m, m->col_v[i][l][a], T / 2);
                row_end(m, nlo ? amin : -INFINITY, nhi ? amax : INFINITY);
            }
        }
}

/* Phase 6: target visits, each target at most once over the horizon. */
static void build_targets(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    int n = m->n_robots, N = pb->horizon;
    if (o->with_targets) {
        for (int l = 1; l <= N; l++)
            for (int i = 0; i < n; i++)
                if (!pb->frozen[i]) add_targets(m, i, l, NULL);
        for (int e = 0; e < m->scn->n_targets; e++) {
            int cnt = 0;
            for (int t = 0; t < m->n_tgt; t++) cnt += m->tgt[t].e == e;
            if (cnt < 2) continue;
            row_begin(m);
            for (int t = 0; t < m->n_tgt; t++)
                if (m->tgt[t].e == e) row_add(m, m->tgt[t].col, 1.0);
            row_end(m, -INFINITY, 1.0);
        }
    }
}

/* Phase 7: links and connectivity at every step. */
static void build_links(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    int N = pb->horizon;
    if (o->with_connectivity) {
        for (int l = 1; l <= N; l++) {
            for (int e = 0; e < m->n_edges; e++) add_link(m, e, l);
            add_connectivity(m, l);
        }
    }
}

/* Phase 8: the rollout's guidance term |r_i(N) - goal_i| (L1, two columns a robot). */
static void build_guidance(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    int n = m->n_robots, N = pb->horizon;
    (void)o;
    if (pb->goal_weight > 0) {
        for (int i = 0; i < n; i++) {
            if (!pb->has_goal[i] || pb->frozen[i]) continue;
            for (int a = 0; a < 2; a++) {
                int d = add_col(m, 0, 2 * ARM_GRID, pb->goal_weight, false);
                m->col_goal[i][a] = d;
                row_begin(m);
                row_add(m, d, 1.0);
                row_add(m, m->col_r[i][N][a], -1.0);
                row_end(m, -pb->goal[i][a], INFINITY);
                row_begin(m);
                row_add(m, d, 1.0);
                row_add(m, m->col_r[i][N][a], 1.0);
                row_end(m, pb->goal[i][a], INFINITY);
            }
        }
    }
}

/* Phase 9: the rows and columns handed to a new GLPK problem, scaled. */
static void build_load_glpk(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    (void)o;
    if (m->P) glp_delete_prob(m->P);
    m->P = glp_create_prob();
    glp_set_obj_dir(m->P, GLP_MIN);
    glp_set_obj_coef(m->P, 0, pb->objective_constant);
    if (m->n_rows > 0) glp_add_rows(m->P, m->n_rows);
    glp_add_cols(m->P, m->n_cols);
    for (int r = 1; r <= m->n_rows; r++)
        glp_set_row_bnds(m->P, r, m->row_type[r], m->row_lb[r], m->row_ub[r]);
    for (int j = 1; j <= m->n_cols; j++) {
        if (m->col_bin[j]) glp_set_col_kind(m->P, j, GLP_BV);
        glp_set_col_bnds(m->P, j, m->col_type[j], m->col_lb[j], m->col_ub[j]);
        glp_set_obj_coef(m->P, j, m->col_obj[j]);
    }
    if (m->nnz > 0) glp_load_matrix(m->P, m->nnz, m->ia, m->ja, m->ar);
    int term = glp_term_out(GLP_OFF); /* glp_scale_prob reports whatever msg_lev says */
    glp_scale_prob(m->P, GLP_SF_AUTO);
    glp_term_out(term);
}

int arm_milp_build(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o) {
    if (m == NULL || pb == NULL || o == NULL) return ARM_ERR_INVALID;
    if (pb->n_robots != m->n_robots || pb->horizon < 1 || pb->horizon > m->max_h)
        return ARM_ERR_INVALID;
    build_reset(m, pb, o);
    build_bounds(m, pb, o);
    build_motion_columns(m, pb, o);
    build_dynamics(m, pb, o);
    build_avoidance(m, pb, o);
    build_arena_between(m, pb, o);
    build_targets(m, pb, o);
    build_links(m, pb, o);
    build_guidance(m, pb, o);
    build_load_glpk(m, pb, o);
    m->built = true;
    return m->overflow ? ARM_ERR_CAPACITY : ARM_OK;
}

void arm_milp_get_capacity(const arm_milp_t *m, arm_milp_size_t *sz) {
    sz->rows = m->cap_rows;
    sz->cols = m->cap_cols;
    sz->binaries = m->cap_cols;
    sz->nonzeros = m->cap_nnz;
}

void arm_milp_get_size(const arm_milp_t *m, arm_milp_size_t *sz) {
    sz->rows = m->n_rows;
    sz->cols = m->n_cols;
    sz->binaries = m->n_bin;
    sz->nonzeros = m->nnz;
}

/* ---- points ------------------------------------------------------------------------ */

/* Worst violation of pt over the rows and column bounds. */
static double point_violation(arm_milp_t *m, const double *pt) {
    double worst = 0.0;
    for (int j = 1; j <= m->n_cols; j++) {
        worst = fmax(worst, m->col_lb[j] - pt[j]);
        worst = fmax(worst, pt[j] - m->col_ub[j]);
        if (m->col_bin[j] && pt[j] != 0.0 && pt[j] != 1.0) return INFINITY;
    }
    for (int r = 1; r <= m->n_rows; r++) m->act[r] = 0.0;
    for (int k = 1; k <= m->nnz; k++) m->act[m->ia[k]] += m->ar[k] * pt[m->ja[k]];
    for (int r = 1; r <= m->n_rows; r++) {
        int t = m->row_type[r];
        if (t == GLP_LO || t == GLP_DB || t == GLP_FX)
            worst = fmax(worst, m->row_lb[r] - m->act[r]);
        if (t == GLP_UP || t == GLP_DB || t == GLP_FX)
            worst = fmax(worst, m->act[r] - m->row_ub[r]);
    }
    return worst;
}

static double point_objective(const arm_milp_t *m, const double *pt) {
    double z = m->pb.objective_constant;
    for (int j = 1; j <= m->n_cols; j++) z += m->col_obj[j] * pt[j];
    return z;
}

/* Binaries of pt from its continuous part (positions must be filled). A link counts when
 * its facet excess is at most link_slack (MILP_DERIVE_TOL for an exact point; more for a
 * point the repair LP may move). */
#define MILP_DERIVE_TOL 1e-7
static void derive_binaries(arm_milp_t *m, double *pt, double link_slack) {
    for (int j = 1; j <= m->n_cols; j++)
        if (m->col_bin[j]) pt[j] = 0.0;
    for (int k = 0; k < m->n_disj; k++) {
        const milp_disj_t *d = &m->disj[k];
        if (d->n < 2 && d->soft_col == 0) continue;
        int best = 0;
        double best_v = INFINITY;
        for (int q = 0; q < d->n; q++) {
            double v = -INFINITY;
            for (int w = 0; w <= (d->hull ? 2 : 0); w++) {
                milp_lexpr_t e;
                point_expr(m, d, &d->side[q], w, &e);
                v = fmax(v, lexpr_eval(m, &e, pt) - (w > 0 ? d->side[q].cbeta : d->side[q].beta));
            }
            if (d->side[q].exact0) {
                milp_lexpr_t e;
                side_vel_expr(d, &d->side[q], d->l, &e);
                v = fmax(v, lexpr_eval(m, &e, pt) - d->side[q].vbeta);
            }
            if (v <= MILP_DERIVE_TOL) {
                best = q;
                best_v = v;
                break;
            }
            if (v < best_v) {
                best_v = v;
                best = q;
            }
        }
        if (d->n >= 2) pt[d->side[best].col] = 1.0;
        if (d->soft_col) pt[d->soft_col] = fmin(fmax(best_v, 0.0), d->soft_max);
    }
    if (m->opts.with_connectivity) {
        for (int l = 1; l <= m->pb.horizon; l++)
            for (int g = 0; g < m->n_edges; g++) {
                if (m->link_state[l][g] != LINK_BINARY) continue;
                int i = m->edge_i[g], j = m->edge_j[g];
                double dx = pt[m->col_r[i][l][0]], dy = pt[m->col_r[i][l][1]];
                const arm_octagon_t *o = j >= 0 ? &m->link_oct : &m->human_oct;
                if (j >= 0) {
                    dx -= pt[m->col_r[j][l][0]];
                    dy -= pt[m->col_r[j][l][1]];
                } else {
                    int lh = m->opts.human_link_same_step ? l : l - 1;
                    dx -= m->pb.human_xy[lh][0];
                    dy -= m->pb.human_xy[lh][1];
                }
                pt[m->link_col[l][g]] =
                    arm_geom_octagon_contains(o, dx, dy, link_slack) ? 1.0 : 0.0;
            }
    }
    /* Targets greedily in step order (tgt is built in step order). */
    uint32_t taken = 0;
    bool busy[R_MAX][H_MAX + 1];
    memset(busy, 0, sizeof busy);
    double gm = m->opts.target_margin_m;
    for (int t = 0; t < m->n_tgt; t++) {
        const milp_tgt_t *q = &m->tgt[t];
        if ((taken >> q->e) & 1u || busy[q->i][q->l]) continue;
        arm_box_t b = arm_geom_box_grow(arm_geom_cell_box(m->scn->targets[q->e].cell), -gm, -gm);
        if (arm_geom_box_contains(b, pt[m->col_r[q->i][q->l][0]], pt[m->col_r[q->i][q->l][1]],
                                  MILP_DERIVE_TOL)) {
            pt[q->col] = 1.0;
            taken |= 1u << q->e;
            busy[q->i][q->l] = true;
        }
    }
}

/* ---- deterministic work ------------------------------------------------------------ */

/* Row-iterations a deterministic solve of m may spend: max_iterations x rows, at most what
 * is left in the account (milp.h arm_milp_limits_t). */
static double work_budget(const arm_milp_t *m, const arm_milp_limits_t *lim) {
    double rows = m->n_rows > 0 ? m->n_rows : 1;
    double w = lim->max_iterations > 0 ? (double)lim->max_iterations * rows : INFINITY;
    if (lim->work_left) w = fmin(w, fmax(*lim->work_left, 0.0));
    return w;
}

static void work_take(const arm_milp_limits_t *lim, double w) {
    if (lim == NULL || lim->work_left == NULL) return;
    *lim->work_left -= w;
    if (*lim->work_left < 0) *lim->work_left = 0;
}

/* Work of the current solve so far (row-iterations): its simplex iterations x rows and the
 * branching's evaluations. */
static double work_spent(const arm_milp_t *m, glp_prob *P) {
    double rows = m->n_rows > 0 ? m->n_rows : 1;
    return (glp_get_it_cnt(P) - m->it0) * rows + m->eval_work;
}

bool arm_milp_set_incumbent(arm_milp_t *m, const double (*x)[ARM_MAX_HORIZON + 1][4],
                            const double (*u)[ARM_MAX_HORIZON][2], bool repair,
                            const arm_milp_limits_t *lim) {
    if (m == NULL || !m->built || m->infeasible || m->overflow || x == NULL || u == NULL)
        return false;
    int n = m->n_robots, N = m->pb.horizon;
    double *pt = m->pt;
    for (int j = 1; j <= m->n_cols; j++) pt[j] = 0.0;
    for (int i = 0; i < n; i++) {
        /* a frozen robot's trajectory is the problem's, whatever the caller passed */
        const double(*xi)[4] = m->pb.frozen[i] ? m->pb.frozen_x[i] : x[i];
        const double(*ui)[2] = m->pb.frozen[i] ? m->pb.frozen_u[i] : u[i];
        for (int l = 1; l <= N; l++)
            for (int a = 0; a < 2; a++) {
                pt[m->col_r[i][l][a]] = xi[l][2 * a];
                pt[m->col_v[i][l][a]] = xi[l][2 * a + 1];
            }
        for (int l = 0; l < N; l++)
            for (int a = 0; a < 2; a++) {
                pt[m->col_up[i][l][a]] = fmax(ui[l][a], 0.0);
                pt[m->col_um[i][l][a]] = fmax(-ui[l][a], 0.0);
            }
        for (int a = 0; a < 2; a++)
            if (m->col_goal[i][a]) pt[m->col_goal[i][a]] = fabs(x[i][N][2 * a] - m->pb.goal[i][a]);
    }
    derive_binaries(m, pt, MILP_DERIVE_TOL);
    double viol = point_violation(m, pt);
    bool raw_ok = viol <= MILP_FEAS_TOL;
    if (raw_ok) {
        memcpy(m->inc, pt, sizeof(double) * (m->n_cols + 1));
        m->has_inc = true;
    }
    if (!repair) return raw_ok;
    /* Deterministic: the repair LP is limited to the work left (none left: no repair). */
    bool det = lim && lim->deterministic;
    bool bounded = det && lim->bounded;
    double rows = m->n_rows > 0 ? m->n_rows : 1;
    double it_cap = bounded ? floor(work_budget(m, lim) / rows)
                    : det   ? (lim->max_iterations > 0 ? lim->max_iterations : INFINITY)
                            : INFINITY;
    if (it_cap < 1) return raw_ok;
    /* Fix the binaries (for an infeasible point, links within reach of a small move count)
     * and find the best continuous part for them: repairs small violations and polishes
     * the effort of a feasible point. */
    if (!raw_ok) derive_binaries(m, pt, MILP_REPAIR_LINK_SLACK);
    for (int j = 1; j <= m->n_cols; j++)
        if (m->col_bin[j]) glp_set_col_bnds(m->P, j, GLP_FX, pt[j], pt[j]);
    glp_smcp sm;
    glp_init_smcp(&sm);
    sm.msg_lev = lim && lim->verbosity >= 2 ? GLP_MSG_ON : GLP_MSG_OFF;
    sm.meth = GLP_DUALP;
    if (det)
        sm.it_lim = it_cap < INT_MAX ? (int)it_cap : INT_MAX;
    else if (lim) {
        double left_ms = (lim->deadline_s - arm_milp_now_s()) * 1e3;
        sm.tm_lim = left_ms < 1 ? 1 : (int)left_ms;
    }
    if (lim && lim->stop && *lim->stop) sm.tm_lim = 1;
    int term = glp_term_out(lim && lim->verbosity >= 2 ? GLP_ON : GLP_OFF);
    int it_before = glp_get_it_cnt(m->P);
    int ret = glp_simplex(m->P, &sm);
    glp_term_out(term);
    if (bounded) work_take(lim, (glp_get_it_cnt(m->P) - it_before) * rows);
    bool ok = ret == 0 && glp_get_status(m->P) == GLP_OPT;
    if (ok)
        for (int j = 1; j <= m->n_cols; j++)
            if (!m->col_bin[j])
                pt[j] = fmin(fmax(glp_get_col_prim(m->P, j), m->col_lb[j]), m->col_ub[j]);
    for (int j = 1; j <= m->n_cols; j++)
        if (m->col_bin[j]) glp_set_col_bnds(m->P, j, GLP_DB, 0.0, 1.0);
    if (ok && point_violation(m, pt) <= MILP_FEAS_TOL &&
        (!raw_ok || point_objective(m, pt) < point_objective(m, m->inc))) {
        memcpy(m->inc, pt, sizeof(double) * (m->n_cols + 1));
        m->has_inc = true;
    }
    return m->has_inc;
}

/* ---- solve ------------------------------------------------------------------------- */

const char *arm_milp_stop_name(arm_milp_stop_t s) {
    static const char *const names[] = { "none",  "work", "nodes",  "time",
                                         "stall", "gap",  "signal", "lp" };
    return (unsigned)s < sizeof names / sizeof names[0] ? names[s] : "?";
}

static int cmp_cand_key(const void *a, const void *b) {
    const milp_cand_t *x = a, *y = b;
    if (x->key != y->key) return x->key < y->key ? -1 : 1;
    return (x->j > y->j) - (x->j < y->j);
}

static int cmp_cand_j(const void *a, const void *b) {
    const milp_cand_t *x = a, *y = b;
    return (x->j > y->j) - (x->j < y->j);
}

/* Objective change (>= 0, minimisation) of the first dual simplex step after the basic
 * column j with value x gets the bound floor(x) (dir -1) or ceil(x) (dir +1), from its
 * tableau row (ind, val, len): the Driebeck-Tomlin estimate with Tomlin's rounding for an
 * integer entering column. DBL_MAX when the ratio test finds no entering column (that
 * branch is infeasible). */
static double dth_change(glp_prob *P, int n_rows, const int *ind, const double *val, int len,
                         double x, int dir) {
    int pos = glp_dual_rtest(P, len, ind, val, dir, MILP_DTH_EPS);
    if (pos == 0) return DBL_MAX;
    int k = ind[pos];
    double dk_move = ((dir < 0 ? floor(x) : ceil(x)) - x) / val[pos];
    if (k > n_rows && glp_get_col_kind(P, k - n_rows) != GLP_CV &&
        fabs(dk_move - floor(dk_move + 0.5)) > 1e-3)
        dk_move = dk_move > 0 ? ceil(dk_move) : floor(dk_move);
    int stat = k <= n_rows ? glp_get_row_stat(P, k) : glp_get_col_stat(P, k - n_rows);
    double d = k <= n_rows ? glp_get_row_dual(P, k) : glp_get_col_dual(P, k - n_rows);
    /* reduced costs of the wrong sign (round-off at a degenerate basis) count as 0 */
    if ((stat == GLP_NL && d < 0) || (stat == GLP_NU && d > 0) || stat == GLP_NF) d = 0;
    double dz = d * dk_move;
    return dz > 0 ? dz : 0;
}

/* The branching of GLP_IBRANCH (br_tech GLP_BR_DTH): among the fractional columns, the one
 * whose worse branch degrades the objective most (Driebeck-Tomlin), its better branch
 * next; when no evaluated column degrades it measurably, the most fractional column.
 * Deterministic: at most as many tableau rows as the work left pays for, the most
 * fractional candidates first (ties by index); else every candidate in index order until
 * the deadline. Unbounded, the choice is GLPK's own DTH rule's. */
static void dth_branch(arm_milp_t *m, glp_tree *T) {
    const arm_milp_limits_t *lim = m->lim;
    glp_prob *P = glp_ios_get_prob(T);
    if (glp_get_status(P) != GLP_OPT || !glp_bf_exists(P)) return; /* GLPK's rule then */
    int n_rows = glp_get_num_rows(P), n_cols = glp_get_num_cols(P);
    if (n_cols > m->cap_cols) return;
    int nc = 0, mf = 0, mf_next = GLP_DN_BRNCH;
    double most = DBL_MAX;
    for (int j = 1; j <= n_cols; j++) {
        if (!glp_ios_can_branch(T, j)) continue;
        double x = glp_get_col_prim(P, j), mid = floor(x) + 0.5;
        if (most > fabs(x - mid)) {
            most = fabs(x - mid);
            mf = j;
            mf_next = x < mid ? GLP_DN_BRNCH : GLP_UP_BRNCH;
        }
        m->br_cand[nc].key = fabs(x - mid);
        m->br_cand[nc++].j = j;
    }
    if (nc == 0) return;
    double cost = MILP_EVAL_WORK_PER_NZ * ((double)n_rows + n_cols + glp_get_num_nz(P));
    int n_eval = nc;
    if (lim->deterministic) {
        double left = m->work_cap - work_spent(m, P);
        double afford = left > 0 ? floor(left / cost) : 0;
        if (afford < n_eval) {
            n_eval = (int)afford;
            qsort(m->br_cand, nc, sizeof m->br_cand[0], cmp_cand_key);
            qsort(m->br_cand, n_eval, sizeof m->br_cand[0], cmp_cand_j);
        }
    }
    int best = 0, best_next = GLP_DN_BRNCH;
    double degrad = -1.0;
    for (int c = 0; c < n_eval; c++) {
        if (!lim->deterministic &&
            (arm_milp_now_s() >= lim->deadline_s || (lim->stop && *lim->stop)))
            break;
        int j = m->br_cand[c].j;
        if (glp_get_col_stat(P, j) != GLP_BS) continue; /* fractional means basic */
        double x = glp_get_col_prim(P, j);
        int len = glp_eval_tab_row(P, n_rows + j, m->br_ind, m->br_val);
        m->n_evals++;
        m->eval_work += cost;
        double dn = dth_change(P, n_rows, m->br_ind, m->br_val, len, x, -1);
        double up = dth_change(P, n_rows, m->br_ind, m->br_val, len, x, +1);
        if (degrad < dn || degrad < up) {
            best = j;
            best_next = dn < up ? GLP_DN_BRNCH : GLP_UP_BRNCH;
            degrad = dn < up ? up : dn;
            if (degrad == DBL_MAX) break; /* an infeasible branch: no need to look further */
        }
    }
    if (best == 0 || degrad < 1e-6 * (1.0 + 0.001 * fabs(glp_get_obj_val(P)))) {
        best = mf;
        best_next = mf_next;
    }
    glp_ios_branch_upon(T, best, best_next);
}

static void milp_callback(glp_tree *T, void *info) {
    arm_milp_t *m = info;
    const arm_milp_limits_t *lim = m->lim;
    int reason = glp_ios_reason(T);
    int a_cnt, n_cnt, t_cnt;
    glp_ios_tree_size(T, &a_cnt, &n_cnt, &t_cnt);
    m->cb_nodes = t_cnt;
    if (reason == GLP_IHEUR && m->has_inc && !m->inc_given) {
        m->inc_given = true;
        glp_ios_heur_sol(T, m->inc);
        m->cb_last_improve = t_cnt;
    }
    if (reason == GLP_IBINGO) m->cb_last_improve = t_cnt;
    int best = glp_ios_best_node(T);
    if (best != 0) {
        double b = glp_ios_node_bound(T, best);
        if (b > m->cb_bound) m->cb_bound = b;
    }
    if (lim->stop && *lim->stop) { /* a signal: stop now, with what the search has */
        m->cb_stop = ARM_MILP_STOP_SIGNAL;
        glp_ios_terminate(T);
        return;
    }
    /* Do not stop before the incumbent has been handed over (the root's IHEUR). */
    if (m->has_inc && !m->inc_given) return;
    if (reason == GLP_IBINGO || reason == GLP_ISELECT || reason == GLP_IHEUR) {
        glp_prob *P = glp_ios_get_prob(T);
        int st = glp_mip_status(P);
        if ((st == GLP_FEAS || st == GLP_OPT) && best != 0 &&
            glp_mip_obj_val(P) - m->cb_bound <= lim->abs_gap) {
            m->stopped_by_gap = true;
            m->cb_stop = ARM_MILP_STOP_GAP;
            glp_ios_terminate(T);
            return;
        }
    }
    if (lim->stall_nodes > 0 && t_cnt - m->cb_last_improve >= lim->stall_nodes) {
        int st = glp_mip_status(glp_ios_get_prob(T));
        if (st == GLP_FEAS || st == GLP_OPT) {
            m->cb_stop = ARM_MILP_STOP_STALL;
            glp_ios_terminate(T);
            return;
        }
    }
    if (lim->deterministic) {
        if (lim->max_nodes > 0 && t_cnt >= lim->max_nodes) {
            m->cb_stop = ARM_MILP_STOP_NODES;
            glp_ios_terminate(T);
            return;
        }
        glp_prob *P = glp_ios_get_prob(T);
        if (lim->bounded ? work_spent(m, P) >= m->work_cap
                         : lim->max_iterations > 0 && glp_get_it_cnt(P) >= lim->max_iterations) {
            m->cb_stop = ARM_MILP_STOP_WORK;
            glp_ios_terminate(T);
            return;
        }
    } else if (arm_milp_now_s() >= lim->deadline_s) {
        m->cb_stop = ARM_MILP_STOP_TIME;
        glp_ios_terminate(T);
        return;
    }
    if (reason == GLP_IBRANCH && lim->bounded && lim->br_tech == GLP_BR_DTH) dth_branch(m, T);
}

static void solution_from_point(arm_milp_t *m, const double *pt, arm_milp_solution_t *sol) {
    const arm_params_t *p = &m->scn->params;
    int n = m->n_robots, N = m->pb.horizon;
    sol->horizon = N;
    double effort = 0.0;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < 4; k++) sol->x[i][0][k] = m->pb.x0[i][k];
        for (int l = 1; l <= N; l++)
            for (int a = 0; a < 2; a++) {
                sol->x[i][l][2 * a] = pt[m->col_r[i][l][a]];
                sol->x[i][l][2 * a + 1] = pt[m->col_v[i][l][a]];
            }
        for (int l = 0; l < N; l++)
            for (int a = 0; a < 2; a++) {
                sol->u[i][l][a] = pt[m->col_up[i][l][a]] - pt[m->col_um[i][l][a]];
                effort += fabs(sol->u[i][l][a]);
            }
    }
    for (int e = 0; e < ARM_MAX_TARGETS; e++) sol->target_robot[e] = sol->target_step[e] = -1;
    int n_taken = 0;
    for (int t = 0; t < m->n_tgt; t++) {
        const milp_tgt_t *q = &m->tgt[t];
        if (pt[q->col] > 0.5 && sol->target_robot[q->e] < 0) {
            sol->target_robot[q->e] = q->i;
            sol->target_step[q->e] = q->l;
            n_taken++;
        }
    }
    sol->objective = m->pb.objective_constant + p->gamma_u * effort - p->gamma_t * n_taken;
}

static int milp_solve(arm_milp_t *m, const arm_milp_limits_t *lim, arm_milp_solution_t *sol);

/* GLPK prints some messages ("Constructing conflict graph...") whatever msg_lev says: its
 * terminal output is switched by verbosity for the call only. The work account is settled
 * here, whatever path the solve took. */
int arm_milp_solve(arm_milp_t *m, const arm_milp_limits_t *lim, arm_milp_solution_t *sol) {
    if (m == NULL || lim == NULL || sol == NULL) return ARM_ERR_INVALID;
    if (!m->built) return ARM_ERR_STATE;
    m->lim = lim;
    m->it0 = m->P ? glp_get_it_cnt(m->P) : 0;
    m->work_cap = lim->deterministic && lim->bounded ? work_budget(m, lim) : INFINITY;
    m->eval_work = 0.0;
    m->n_evals = 0;
    m->cb_stop = ARM_MILP_STOP_NONE;
    int term = glp_term_out(lim->verbosity >= 2 ? GLP_ON : GLP_OFF);
    int rc = milp_solve(m, lim, sol);
    glp_term_out(term);
    if (m->P && !m->overflow && !m->infeasible) {
        sol->work = work_spent(m, m->P);
        sol->branch_evals = m->n_evals;
        if (lim->deterministic && lim->bounded) work_take(lim, sol->work);
    }
    return rc;
}

/* Iteration limit of an LP of the current solve: what is left of its work (deterministic). */
static int lp_it_lim(const arm_milp_t *m) {
    double rows = m->n_rows > 0 ? m->n_rows : 1;
    double it = floor((m->work_cap - work_spent(m, m->P)) / rows);
    return it < 0 ? 0 : it < INT_MAX ? (int)it : INT_MAX;
}

static int milp_solve(arm_milp_t *m, const arm_milp_limits_t *lim, arm_milp_solution_t *sol) {
    memset(sol, 0, sizeof *sol);
    sol->horizon = m->pb.horizon;
    sol->best_bound = -INFINITY;
    sol->gap = INFINITY;
    sol->stop = ARM_MILP_STOP_NONE;
    if (m->overflow) {
        sol->result = ARM_MILP_CAPACITY;
        return ARM_OK;
    }
    if (m->infeasible) {
        sol->result = ARM_MILP_INFEASIBLE;
        return ARM_OK;
    }
    int msg = lim->verbosity >= 2 ? GLP_MSG_ON : lim->verbosity == 1 ? GLP_MSG_ERR : GLP_MSG_OFF;
    glp_smcp sm;
    glp_init_smcp(&sm);
    sm.msg_lev = msg;
    sm.meth = GLP_DUALP;
    int ret = GLP_EITLIM, lp = GLP_UNDEF;
    bool bounded = lim->deterministic && lim->bounded;
    /* The root LP: a bounded deterministic solve with nothing left does not start it. */
    if (!bounded || lp_it_lim(m) >= 1) {
        if (bounded) {
            sm.it_lim = lp_it_lim(m);
        } else if (lim->deterministic) {
            sm.it_lim = lim->max_iterations > 0 ? lim->max_iterations : INT_MAX;
        } else {
            double left_ms = (lim->deadline_s - arm_milp_now_s()) * 1e3;
            sm.tm_lim = left_ms < 1 ? 1 : (int)left_ms;
        }
        if (lim->stop && *lim->stop) sm.tm_lim = 1;
        ret = glp_simplex(m->P, &sm);
        lp = glp_get_status(m->P);
        if (ret == GLP_EBADB || ret == GLP_ESING || ret == GLP_ECOND) {
            glp_std_basis(m->P);
            if (bounded) sm.it_lim = lp_it_lim(m);
            ret = bounded && sm.it_lim < 1 ? GLP_EITLIM : glp_simplex(m->P, &sm);
            lp = glp_get_status(m->P);
        }
    }
    if (ret == 0 && lp == GLP_NOFEAS) {
        sol->result = ARM_MILP_INFEASIBLE;
        sol->iterations = glp_get_it_cnt(m->P);
        return ARM_OK;
    }
    bool root_ok = ret == 0 && lp == GLP_OPT;
    if (!root_ok)
        sol->stop = lim->stop && *lim->stop ? ARM_MILP_STOP_SIGNAL
                    : ret == GLP_EITLIM     ? ARM_MILP_STOP_WORK
                    : ret == GLP_ETMLIM     ? ARM_MILP_STOP_TIME
                                            : ARM_MILP_STOP_LP;
    if (root_ok) {
        glp_iocp io;
        glp_init_iocp(&io);
        io.msg_lev = msg;
        io.br_tech = lim->br_tech;
        io.bt_tech = lim->bt_tech;
        io.presolve = GLP_OFF;
        io.clq_cuts = lim->clique_cuts ? GLP_ON : GLP_OFF;
        io.mir_cuts = lim->mir_cuts ? GLP_ON : GLP_OFF;
        io.gmi_cuts = lim->gomory_cuts ? GLP_ON : GLP_OFF;
        io.cov_cuts = lim->cover_cuts ? GLP_ON : GLP_OFF;
        io.fp_heur = lim->fp_heur ? GLP_ON : GLP_OFF;
        io.mip_gap = lim->mip_gap;
        if (!lim->deterministic) {
            double left_ms = (lim->deadline_s - arm_milp_now_s()) * 1e3;
            io.tm_lim = left_ms < 1 ? 1 : (int)left_ms;
        }
        io.cb_func = milp_callback;
        io.cb_info = m;
        m->inc_given = false;
        m->cb_bound = -INFINITY;
        m->cb_nodes = 0;
        m->cb_last_improve = 0;
        m->stopped_by_gap = false;
        ret = glp_intopt(m->P, &io);
        int st = glp_mip_status(m->P);
        sol->nodes = m->cb_nodes;
        sol->iterations = glp_get_it_cnt(m->P);
        sol->used_incumbent = m->inc_given;
        sol->stop = m->cb_stop != ARM_MILP_STOP_NONE ? m->cb_stop
                    : ret == GLP_ETMLIM              ? ARM_MILP_STOP_TIME
                    : ret == GLP_EMIPGAP             ? ARM_MILP_STOP_GAP
                                                     : ARM_MILP_STOP_NONE;
        if (st == GLP_OPT || st == GLP_FEAS) {
            for (int j = 1; j <= m->n_cols; j++) m->pt[j] = glp_mip_col_val(m->P, j);
            for (int j = 1; j <= m->n_cols; j++)
                if (m->col_bin[j]) m->pt[j] = m->pt[j] > 0.5 ? 1.0 : 0.0;
            double z = glp_mip_obj_val(m->P);
            solution_from_point(m, m->pt, sol);
            bool proven = st == GLP_OPT && ret == 0;
            double bound = proven ? z : m->cb_bound;
            if (bound > z) bound = z;
            sol->best_bound = bound;
            sol->gap = fabs(z - bound) / (1e-9 + fabs(z));
            if (proven || m->stopped_by_gap || ret == GLP_EMIPGAP || sol->gap <= lim->mip_gap ||
                z - bound <= lim->abs_gap)
                sol->result = ARM_MILP_OPTIMAL;
            else
                sol->result = ARM_MILP_FEASIBLE;
            return ARM_OK;
        }
        if (st == GLP_NOFEAS && ret == 0) {
            sol->result = ARM_MILP_INFEASIBLE;
            return ARM_OK;
        }
    }
    /* No solution from the search: the checked incumbent, if any. (Not bounded: the
     * iteration count of before, 0 when the search did not run.) */
    if (bounded || root_ok) sol->iterations = glp_get_it_cnt(m->P);
    if (m->has_inc) {
        solution_from_point(m, m->inc, sol);
        double z = point_objective(m, m->inc);
        sol->used_incumbent = true;
        sol->best_bound = root_ok ? fmin(glp_get_obj_val(m->P), z) : -INFINITY;
        sol->gap = isinf(sol->best_bound) ? INFINITY : fabs(z - sol->best_bound) / (1e-9 + fabs(z));
        sol->result = ARM_MILP_FEASIBLE;
        return ARM_OK;
    }
    sol->result = ARM_MILP_NO_SOLUTION;
    return ARM_OK;
}
