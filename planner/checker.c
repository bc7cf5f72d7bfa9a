/*
 * Independent plan checker (see checker.h). Written from docs/PLANNER_MODEL.md only; the
 * geometry here is deliberately its own (no core/geometry, no planner/milp).
 */
#include "planner/checker.h"

#include "core/dynamics.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ARENA_M 7.0

static const char *const family_names[ARM_CHECK_N_FAMILIES] = {
    [ARM_CHECK_STRUCTURE] = "structure",       [ARM_CHECK_FINITE] = "finite",
    [ARM_CHECK_PREDICTION] = "prediction",     [ARM_CHECK_INITIAL] = "initial state",
    [ARM_CHECK_DYNAMICS] = "dynamics",         [ARM_CHECK_INPUT] = "input bound",
    [ARM_CHECK_VELOCITY] = "velocity octagon", [ARM_CHECK_ARENA] = "arena",
    [ARM_CHECK_OBSTACLE] = "obstacle",         [ARM_CHECK_ROBOT_ROBOT] = "robot-robot",
    [ARM_CHECK_HUMAN_SAFETY] = "human safety", [ARM_CHECK_TARGET] = "target",
    [ARM_CHECK_REMAINING] = "remaining",       [ARM_CHECK_ONCE] = "at most once",
    [ARM_CHECK_CONNECTIVITY] = "connectivity", [ARM_CHECK_OBJECTIVE] = "objective",
};

const char *arm_check_family_name(arm_check_family_t f) {
    if ((int)f < 0 || f >= ARM_CHECK_N_FAMILIES) return "?";
    return family_names[f];
}

/* Record one violation of family f with the given amount; the message is prefixed with the
 * family name. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static void
violate(arm_check_report_t *rep, arm_check_family_t f, double amount, const char *fmt, ...) {
    char body[ARM_CHECK_MSG_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    if (isnan(amount)) amount = INFINITY; /* a NaN compared as a violation */
    rep->n_violations++;
    rep->count[f]++;
    if (!(rep->worst[f] >= amount)) rep->worst[f] = amount; /* also replaces NaN */
    if (rep->n_msgs < ARM_CHECK_MAX_MSGS) {
        snprintf(rep->msg[rep->n_msgs], ARM_CHECK_MSG_LEN, "%s: %.*s", family_names[f],
                 ARM_CHECK_MSG_LEN - 32, body);
        if (rep->n_msgs == 0) memcpy(rep->first, rep->msg[0], ARM_CHECK_MSG_LEN);
        rep->n_msgs++;
    }
}

static void report_init(arm_check_report_t *rep) {
    memset(rep, 0, sizeof *rep);
    rep->objective_recomputed = NAN;
}

/* ---- geometry of the model (own implementation) ------------------------------------ */

/* Largest facet excess of p over the regular octagon of circumradius radius, vertices at
 * k*45 deg (facet normals at 22.5 + k*45 deg, offset radius*cos(22.5 deg)), each offset
 * reduced by |n_x|*shrink_x + |n_y|*shrink_y (Minkowski difference with a centred box of
 * those half-widths). <= 0 means inside. */
static double octagon_excess(double px, double py, double radius, double shrink_x,
                             double shrink_y) {
    const double d = radius * cos(M_PI / 8.0);
    double worst = -INFINITY;
    for (int k = 0; k < 8; k++) {
        double a = M_PI / 8.0 + k * M_PI / 4.0;
        double nx = cos(a), ny = sin(a);
        double e = nx * px + ny * py - (d - (fabs(nx) * shrink_x + fabs(ny) * shrink_y));
        if (e > worst) worst = e;
    }
    return worst;
}

/* Depth by which the point (px, py) lies inside the open box centred at (cx, cy) with
 * half-widths (wx, wy): > 0 inside (the smaller of the two axis penetrations), <= 0 outside
 * or on the boundary. */
static double box_depth(double px, double py, double cx, double cy, double wx, double wy) {
    double ix = wx - fabs(px - cx);
    double iy = wy - fabs(py - cy);
    return ix < iy ? ix : iy;
}

/* Index of the scenario target on cell a, or -1 (own lookup: the checker needs nothing of
 * core/ beyond the scenario's values and inline helpers). */
static int target_on(const arm_scenario_t *scn, arm_cell_t a) {
    for (int e = 0; e < scn->n_targets; e++)
        if (arm_cell_eq(scn->targets[e].cell, a)) return e;
    return -1;
}

/* Human position at plan step l (last predicted position beyond the prediction). */
static void human_at(const arm_plan_t *plan, int l, double *hx, double *hy) {
    int m = l < plan->n_pred ? l : plan->n_pred - 1;
    if (m < 0) m = 0;
    *hx = plan->human_pred[m][0];
    *hy = plan->human_pred[m][1];
}

/* ---- structure --------------------------------------------------------------------- */

static void check_structure(const arm_scenario_t *scn, const arm_team_state_t *team,
                            const arm_plan_t *plan, int min_h, int max_h, bool milp,
                            arm_check_report_t *rep) {
    if (plan->horizon < min_h || plan->horizon > max_h)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "horizon %d outside %d..%d", plan->horizon, min_h,
                max_h);
    if (plan->n_robots < 1 || plan->n_robots > ARM_MAX_ROBOTS)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "n_robots %d outside 1..%d", plan->n_robots,
                ARM_MAX_ROBOTS);
    if (plan->n_robots != team->n_robots)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "n_robots %d, team state has %d", plan->n_robots,
                team->n_robots);
    if (scn->n_targets < 0 || scn->n_targets > ARM_MAX_TARGETS)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "scenario n_targets %d outside 0..%d", scn->n_targets,
                ARM_MAX_TARGETS);
    else if (milp ? plan->n_targets != scn->n_targets
                  : plan->n_targets < 0 || plan->n_targets > ARM_MAX_TARGETS)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "n_targets %d, scenario has %d", plan->n_targets,
                scn->n_targets);
    if (milp && (plan->n_pred < 1 || plan->n_pred > ARM_MAX_HORIZON + 1))
        violate(rep, ARM_CHECK_STRUCTURE, 1, "n_pred %d outside 1..%d", plan->n_pred,
                ARM_MAX_HORIZON + 1);
    if (plan->step != team->step)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "step %d answers team state step %d", plan->step,
                team->step);
    if (plan->utime != team->utime)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "utime %lld, team state %lld", (long long)plan->utime,
                (long long)team->utime);
    if (plan->mission_id != team->mission_id)
        violate(rep, ARM_CHECK_STRUCTURE, 1, "mission_id %lld, team state %lld",
                (long long)plan->mission_id, (long long)team->mission_id);
}

static void check_finite(const arm_plan_t *plan, bool with_pred, arm_check_report_t *rep) {
    const int n = plan->horizon;
    for (int i = 0; i < plan->n_robots; i++) {
        for (int l = 0; l <= n; l++)
            for (int c = 0; c < 4; c++)
                if (!isfinite(plan->x[i][l][c]))
                    violate(rep, ARM_CHECK_FINITE, 1, "robot %d step %d: x[%d] = %g", i + 1, l, c,
                            plan->x[i][l][c]);
        for (int l = 0; l < n; l++)
            for (int c = 0; c < 2; c++)
                if (!isfinite(plan->u[i][l][c]))
                    violate(rep, ARM_CHECK_FINITE, 1, "robot %d step %d: u[%d] = %g", i + 1, l, c,
                            plan->u[i][l][c]);
    }
    if (with_pred) {
        for (int l = 0; l < plan->n_pred; l++)
            for (int c = 0; c < 2; c++)
                if (!isfinite(plan->human_pred[l][c]))
                    violate(rep, ARM_CHECK_FINITE, 1, "human step %d: human_pred[%d] = %g", l, c,
                            plan->human_pred[l][c]);
        if (!isfinite(plan->objective))
            violate(rep, ARM_CHECK_FINITE, 1, "objective = %g", plan->objective);
    }
}

/* ---- robots: initial state, dynamics, bounds --------------------------------------- */

static void check_initial(const arm_team_state_t *team, const arm_plan_t *plan, bool skip_nonfinite,
                          arm_check_report_t *rep) {
    static const char *const comp[4] = { "rx", "vx", "ry", "vy" };
    for (int i = 0; i < plan->n_robots; i++)
        for (int c = 0; c < 4; c++) {
            double want = team->robot_x[i][c];
            if (skip_nonfinite && !isfinite(want)) continue;
            double d = fabs(plan->x[i][0][c] - want);
            if (!(d <= ARM_CHECK_TOL))
                violate(rep, ARM_CHECK_INITIAL, d,
                        "robot %d step 0: %s = %.9g, team state %.9g (off by %.3g)", i + 1, comp[c],
                        plan->x[i][0][c], want, d);
        }
}

static void check_dynamics(const arm_params_t *p, const arm_plan_t *plan, arm_check_report_t *rep) {
    static const char *const comp[4] = { "rx", "vx", "ry", "vy" };
    const double t = p->sample_period_s;
    for (int i = 0; i < plan->n_robots; i++)
        for (int l = 0; l < plan->horizon; l++) {
            const double *x = plan->x[i][l], *u = plan->u[i][l], *y = plan->x[i][l + 1];
            double want[4];
            arm_dyn_step(x, u, t, want);
            for (int c = 0; c < 4; c++) {
                double d = fabs(y[c] - want[c]);
                if (!(d <= ARM_CHECK_TOL))
                    violate(rep, ARM_CHECK_DYNAMICS, d,
                            "robot %d step %d: %s = %.9g, A x + B u gives %.9g (off by %.3g)",
                            i + 1, l + 1, comp[c], y[c], want[c], d);
            }
        }
}

/* A robot that the team state reports not alive is not planned (PLANNER_MODEL "Robots
 * that are not alive"): it brakes, and only the rules that concern the live robots and
 * it together apply (dynamics, inputs, the live robots' separation from it). */
static bool live(const arm_team_state_t *team, int i) {
    return team->robot_alive[i];
}

static void check_bounds(const arm_params_t *p, const arm_team_state_t *team,
                         const arm_plan_t *plan, arm_check_report_t *rep) {
    for (int i = 0; i < plan->n_robots; i++) {
        for (int l = 0; l < plan->horizon; l++)
            for (int c = 0; c < 2; c++) {
                double e = fabs(plan->u[i][l][c]) - p->a_max_mps2;
                if (e > ARM_CHECK_TOL)
                    violate(rep, ARM_CHECK_INPUT, e,
                            "robot %d step %d: |u_%c| = %.9g > a_max %.9g (by %.3g)", i + 1, l,
                            c ? 'y' : 'x', fabs(plan->u[i][l][c]), p->a_max_mps2, e);
            }
        for (int l = 1; l <= plan->horizon && live(team, i); l++) {
            double e = octagon_excess(plan->x[i][l][1], plan->x[i][l][3], p->v_max_mps, 0, 0);
            if (e > ARM_CHECK_TOL)
                violate(rep, ARM_CHECK_VELOCITY, e,
                        "robot %d step %d: v = (%.6g, %.6g) outside the octagon (by %.3g)", i + 1,
                        l, plan->x[i][l][1], plan->x[i][l][3], e);
        }
    }
}

/* ---- collision freedom ------------------------------------------------------------- */

/* Between the sampling instants (PLANNER_MODEL "Between sampling instants"): over step l
 * (t in [0, T]) the centre of robot i is x(l) + v(l) t + u(l) t^2 / 2 per axis. Paths are
 * judged at CONT_SAMPLES - 1 interior instants per step (the samples themselves are the
 * sampled families' business), the arena exactly (the extreme of each axis' parabola). */
#define CONT_SAMPLES 64

static double path_at(const arm_plan_t *plan, int i, int l, int axis, double t) {
    const double *x = plan->x[i][l];
    return arm_dyn_axis_pos(x[ARM_DYN_POS(axis)], x[ARM_DYN_VEL(axis)], plan->u[i][l][axis], t);
}

/* Control points P0 and P1 = P0 + v T/2 of robot i's step 0 (the measured state). */
static void step0_points(const arm_plan_t *plan, int i, double t_s, double p0[2], double p1[2]) {
    for (int a = 0; a < 2; a++) {
        p0[a] = plan->x[i][0][2 * a];
        p1[a] = p0[a] + plan->x[i][0][2 * a + 1] * t_s / 2;
    }
}

/* Some side of the box [xmin, xmax] x [ymin, ymax] (a point on it is outside the open box)
 * holds, within the tolerance, for both points a and b. */
static bool common_side(const double a[2], const double b[2], double xmin, double xmax, double ymin,
                        double ymax) {
    const double t = ARM_CHECK_TOL;
    return (a[0] <= xmin + t && b[0] <= xmin + t) || (a[0] >= xmax - t && b[0] >= xmax - t) ||
           (a[1] <= ymin + t && b[1] <= ymin + t) || (a[1] >= ymax - t && b[1] >= ymax - t);
}

/* A box's centre over one step: robot `robot`'s path (robot >= 0), else the point going
 * from a to b at constant speed (a fixed point when a = b). */
typedef struct mover {
    int robot;
    double a[2], b[2];
} mover_t;

/* The deepest overlap of robot i's centre over step l with the open box of half-widths
 * (wx, wy) around c, at the CONT_SAMPLES - 1 interior instants: its depth (0 when clear)
 * and, in *at, its time. */
static double worst_between(const arm_plan_t *plan, int i, int l, double ts, mover_t c, double wx,
                            double wy, double *at) {
    double worst = 0, worst_t = 0;
    for (int k = 1; k < CONT_SAMPLES; k++) {
        double t = ts * k / CONT_SAMPLES, f = (double)k / CONT_SAMPLES, cx, cy;
        if (c.robot >= 0) {
            cx = path_at(plan, c.robot, l, 0, t);
            cy = path_at(plan, c.robot, l, 1, t);
        } else {
            cx = c.a[0] + f * (c.b[0] - c.a[0]);
            cy = c.a[1] + f * (c.b[1] - c.a[1]);
        }
        double d = box_depth(path_at(plan, i, l, 0, t), path_at(plan, i, l, 1, t), cx, cy, wx, wy);
        if (d > worst) {
            worst = d;
            worst_t = t;
        }
    }
    *at = worst_t;
    return worst;
}

/* segs: the steps checked between the instants (0 none, plan->horizon all). */
static void check_arena_obstacles(const arm_scenario_t *scn, const arm_team_state_t *team,
                                  const arm_plan_t *plan, int segs, arm_check_report_t *rep) {
    const double hs = scn->params.robot_size_m / 2;
    for (int i = 0; i < plan->n_robots; i++)
        for (int l = 1; l <= plan->horizon && live(team, i); l++) {
            double rx = plan->x[i][l][0], ry = plan->x[i][l][2];
            double e = hs - rx;
            if (hs - ry > e) e = hs - ry;
            if (rx - (ARENA_M - hs) > e) e = rx - (ARENA_M - hs);
            if (ry - (ARENA_M - hs) > e) e = ry - (ARENA_M - hs);
            if (e > ARM_CHECK_TOL)
                violate(rep, ARM_CHECK_ARENA, e,
                        "robot %d step %d: centre (%.6g, %.6g) outside [%g, %g]^2 (by %.3g)", i + 1,
                        l, rx, ry, hs, ARENA_M - hs, e);
            for (int r = 0; r < ARM_GRID; r++)
                for (int c = 0; c < ARM_GRID; c++) {
                    if (!scn->obstacle[r][c]) continue;
                    /* body overlaps the cell by the smallest of the four separations */
                    double d = box_depth(rx, ry, c + 0.5, r + 0.5, 0.5 + hs, 0.5 + hs);
                    if (d > ARM_CHECK_TOL)
                        violate(rep, ARM_CHECK_OBSTACLE, d,
                                "robot %d step %d: body at (%.6g, %.6g) overlaps obstacle "
                                "(%d, %d) (by %.3g)",
                                i + 1, l, rx, ry, c, r, d);
                }
        }
    if (segs <= 0) return;
    const double ts = scn->params.sample_period_s;
    for (int i = 0; i < plan->n_robots; i++) {
        if (!live(team, i)) continue;
        double p0[2], p1[2];
        step0_points(plan, i, ts, p0, p1);
        /* Step 0 starts from the measured state: waived along an axis where P0 or P1 is
         * outside the arena, and for the obstacles when some cell has no side that holds
         * for both P0 and P1. */
        bool waive_axis[2], waive_obst = false;
        for (int a = 0; a < 2; a++)
            waive_axis[a] = p0[a] < hs - ARM_CHECK_TOL || p0[a] > ARENA_M - hs + ARM_CHECK_TOL ||
                            p1[a] < hs - ARM_CHECK_TOL || p1[a] > ARENA_M - hs + ARM_CHECK_TOL;
        for (int r = 0; r < ARM_GRID; r++)
            for (int c = 0; c < ARM_GRID; c++)
                if (scn->obstacle[r][c] &&
                    !common_side(p0, p1, c - hs, c + 1 + hs, r - hs, r + 1 + hs))
                    waive_obst = true;
        for (int l = 0; l < plan->horizon && l < segs; l++) {
            for (int a = 0; a < 2; a++) {
                if (l == 0 && waive_axis[a]) continue;
                double v = plan->x[i][l][2 * a + 1], u = plan->u[i][l][a];
                if (u == 0.0) continue; /* linear: its extremes are the samples */
                double t = -v / u;
                if (!(t > 0 && t < ts)) continue;
                double q = path_at(plan, i, l, a, t);
                double e = q < hs ? hs - q : q - (ARENA_M - hs);
                if (e > ARM_CHECK_TOL)
                    violate(rep, ARM_CHECK_ARENA, e,
                            "robot %d between steps %d and %d: centre %c = %.6g at t = %.3g s "
                            "outside [%g, %g] (by %.3g)",
                            i + 1, l, l + 1, a ? 'y' : 'x', q, t, hs, ARENA_M - hs, e);
            }
            if (l == 0 && waive_obst) continue;
            for (int r = 0; r < ARM_GRID; r++)
                for (int c = 0; c < ARM_GRID; c++) {
                    if (!scn->obstacle[r][c]) continue;
                    const mover_t cell = { -1, { c + 0.5, r + 0.5 }, { c + 0.5, r + 0.5 } };
                    double worst_t,
                        worst = worst_between(plan, i, l, ts, cell, 0.5 + hs, 0.5 + hs, &worst_t);
                    if (worst > ARM_CHECK_TOL)
                        violate(rep, ARM_CHECK_OBSTACLE, worst,
                                "robot %d between steps %d and %d: body overlaps obstacle "
                                "(%d, %d) at t = %.3g s (by %.3g)",
                                i + 1, l, l + 1, c, r, worst_t, worst);
                }
        }
    }
}

/* Robot pairs: |dx| >= s or |dy| >= s. not_worse (fallback plans): a pair already closer
 * than s in the plan's initial state (L-inf distance d0 < s) is held to d0 instead of s
 * (its overlap may not deepen). */
static void check_robot_robot(const arm_scenario_t *scn, const arm_team_state_t *team,
                              const arm_plan_t *plan, int segs, bool not_worse,
                              arm_check_report_t *rep) {
    const double ts = scn->params.sample_period_s;
    for (int i = 0; i < plan->n_robots; i++)
        for (int j = i + 1; j < plan->n_robots; j++) {
            if (!live(team, i) && !live(team, j)) continue; /* nobody plans that pair */
            double s = scn->params.robot_size_m;
            double d0 = fmax(fabs(plan->x[i][0][0] - plan->x[j][0][0]),
                             fabs(plan->x[i][0][2] - plan->x[j][0][2]));
            bool relaxed = not_worse && d0 < s;
            if (relaxed) s = d0;
            for (int l = 1; l <= plan->horizon; l++) {
                double d = box_depth(plan->x[i][l][0], plan->x[i][l][2], plan->x[j][l][0],
                                     plan->x[j][l][2], s, s);
                if (d > ARM_CHECK_TOL)
                    violate(rep, ARM_CHECK_ROBOT_ROBOT, d,
                            "robots %d and %d step %d: bodies overlap (by %.3g)%s", i + 1, j + 1, l,
                            d, relaxed ? " beyond their overlap at step 0" : "");
            }
            if (segs <= 0) continue;
            /* Step 0: waived when no side of the pair's box holds for both P0 and P1 of the
             * relative motion. */
            double a0[2], a1[2], b0[2], b1[2], p0[2], p1[2];
            step0_points(plan, i, ts, a0, a1);
            step0_points(plan, j, ts, b0, b1);
            for (int a = 0; a < 2; a++) {
                p0[a] = a0[a] - b0[a];
                p1[a] = a1[a] - b1[a];
            }
            bool waive0 = !common_side(p0, p1, -s, s, -s, s);
            const mover_t other = { .robot = j };
            for (int l = waive0 ? 1 : 0; l < plan->horizon && l < segs; l++) {
                double worst_t, worst = worst_between(plan, i, l, ts, other, s, s, &worst_t);
                if (worst > ARM_CHECK_TOL)
                    violate(rep, ARM_CHECK_ROBOT_ROBOT, worst,
                            "robots %d and %d between steps %d and %d: bodies overlap at t = "
                            "%.3g s (by %.3g)%s",
                            i + 1, j + 1, l, l + 1, worst_t, worst,
                            relaxed ? " beyond their overlap at step 0" : "");
            }
        }
}

/* Robot centre at step l against the safety box around the human position (hx, hy) of
 * step l-1. not_worse (fallback plans): a robot already inside that box at step 0 (depth
 * d0) may stay in it up to d0. */
static void check_human_safety_step(const arm_params_t *p, const arm_team_state_t *team,
                                    const arm_plan_t *plan, int l, double hx, double hy,
                                    bool not_worse, arm_check_report_t *rep) {
    const double wx = p->human_size_x_m / 2 + 1 + p->robot_size_m / 2;
    const double wy = p->human_size_y_m / 2 + 1 + p->robot_size_m / 2;
    for (int i = 0; i < plan->n_robots; i++) {
        if (!live(team, i)) continue;
        double rx = plan->x[i][l][0], ry = plan->x[i][l][2];
        double d = box_depth(rx, ry, hx, hy, wx, wy);
        double d0 = not_worse ? box_depth(plan->x[i][0][0], plan->x[i][0][2], hx, hy, wx, wy) : 0;
        if (d0 < 0) d0 = 0;
        if (d - d0 > ARM_CHECK_TOL)
            violate(rep, ARM_CHECK_HUMAN_SAFETY, d - d0,
                    "robot %d step %d: centre (%.6g, %.6g) inside the safety box of the "
                    "human at (%.6g, %.6g) (by %.3g)%s",
                    i + 1, l, rx, ry, hx, hy, d - d0, d0 > 0 ? " beyond its depth at step 0" : "");
    }
}

/* Between the sampling instants (continuous, MILP plans): over step l the human walks from
 * h(l) to h(l+1) at constant speed (PLANNER_MODEL); at CONT_SAMPLES - 1 interior instants
 * the robot centre is outside the open box of half-widths hx/2 + s/2, hy/2 + s/2 around
 * her. Step 0 is waived for a robot when no side of the box swept by her over step 0
 * (grown by s/2) holds for both its P0 and P1 (it starts inside, or heads in). */
static void check_human_between(const arm_params_t *p, const arm_team_state_t *team,
                                const arm_plan_t *plan, int segs, arm_check_report_t *rep) {
    const double wx = p->human_size_x_m / 2 + p->robot_size_m / 2;
    const double wy = p->human_size_y_m / 2 + p->robot_size_m / 2;
    const double ts = p->sample_period_s;
    for (int i = 0; i < plan->n_robots; i++) {
        if (!live(team, i)) continue;
        for (int l = 0; l < plan->horizon && l < segs; l++) {
            double ax, ay, bx, by;
            human_at(plan, l, &ax, &ay);
            human_at(plan, l + 1, &bx, &by);
            if (l == 0) {
                double p0[2], p1[2];
                step0_points(plan, i, ts, p0, p1);
                if (!common_side(p0, p1, fmin(ax, bx) - wx, fmax(ax, bx) + wx, fmin(ay, by) - wy,
                                 fmax(ay, by) + wy))
                    continue;
            }
            const mover_t human = { -1, { ax, ay }, { bx, by } };
            double worst_t, worst = worst_between(plan, i, l, ts, human, wx, wy, &worst_t);
            if (worst > ARM_CHECK_TOL)
                violate(rep, ARM_CHECK_HUMAN_SAFETY, worst,
                        "robot %d between steps %d and %d: body overlaps the predicted human "
                        "at t = %.3g s (by %.3g)",
                        i + 1, l, l + 1, worst_t, worst);
        }
    }
}

/* ---- human prediction and its collections ------------------------------------------ */

static void check_prediction(const arm_scenario_t *scn, const arm_team_state_t *team,
                             const arm_plan_t *plan, arm_check_report_t *rep) {
    const int np = plan->n_pred;
    const arm_cell_t *h = plan->human_pred_cell;
    if (!arm_cell_eq(h[0], team->human_cell))
        violate(rep, ARM_CHECK_PREDICTION, 1, "step 0: cell (%d, %d), team human cell (%d, %d)",
                h[0].c, h[0].r, team->human_cell.c, team->human_cell.r);
    for (int l = 0; l < np; l++) {
        if (arm_scenario_is_obstacle(scn, h[l])) {
            violate(rep, ARM_CHECK_PREDICTION, 1, "step %d: cell (%d, %d) is not a free cell", l,
                    h[l].c, h[l].r);
            continue;
        }
        double dx = fabs(plan->human_pred[l][0] - arm_cell_x_m(h[l]));
        double dy = fabs(plan->human_pred[l][1] - arm_cell_y_m(h[l]));
        double d = dx > dy ? dx : dy;
        if (!(d <= ARM_CHECK_TOL))
            violate(rep, ARM_CHECK_PREDICTION, d,
                    "step %d: position (%.6g, %.6g) is not the centre of cell (%d, %d)", l,
                    plan->human_pred[l][0], plan->human_pred[l][1], h[l].c, h[l].r);
        if (l > 0 && abs(h[l].c - h[l - 1].c) + abs(h[l].r - h[l - 1].r) > 1)
            violate(rep, ARM_CHECK_PREDICTION, 1,
                    "step %d: jump from (%d, %d) to (%d, %d), not one move", l, h[l - 1].c,
                    h[l - 1].r, h[l].c, h[l].r);
        if (arm_cell_eq(h[l], scn->terminal) && l < np - 1)
            violate(rep, ARM_CHECK_PREDICTION, 1, "step %d: at F before the last step %d", l,
                    np - 1);
    }
    if (!plan->pred_truncated && !arm_cell_eq(h[np - 1], scn->terminal))
        violate(rep, ARM_CHECK_PREDICTION, 1,
                "last cell (%d, %d) is not F and the prediction is not truncated", h[np - 1].c,
                h[np - 1].r);
    int want_n = np - 1;
    if (want_n < 1) want_n = 1;
    if (want_n > scn->params.horizon_max) want_n = scn->params.horizon_max;
    if (plan->horizon != want_n)
        violate(rep, ARM_CHECK_PREDICTION, 1,
                "horizon %d, expected clamp(n_pred - 1 = %d, 1, horizon_max = %d) = %d",
                plan->horizon, np - 1, scn->params.horizon_max, want_n);

    /* Collections. tail = first index of the final run of equal cells. */
    int tail = np - 1;
    while (tail > 0 && arm_cell_eq(h[tail - 1], h[np - 1])) tail--;
    uint32_t taken = 0;
    for (int l = 0; l + 1 < np; l++) {
        if (!arm_cell_eq(h[l], h[l + 1])) continue;
        bool certain = l < tail;
        if (!certain && l != tail) break; /* later stays of the final run: the loop */
        int e = target_on(scn, h[l]);
        bool ok =
            e >= 0 && e < scn->n_targets && ((team->remaining >> e) & 1u) && !((taken >> e) & 1u);
        if (ok) {
            taken |= 1u << e;
            rep->human_collect_step[e] = l + 1;
            if (!certain) rep->human_maybe |= 1u << e;
        } else if (certain) {
            violate(rep, ARM_CHECK_PREDICTION, 1,
                    "steps %d-%d: stay on (%d, %d) without a remaining target to collect, "
                    "yet the path moves on",
                    l, l + 1, h[l].c, h[l].r);
        }
    }
}

/* ---- targets ----------------------------------------------------------------------- */

static void check_targets(const arm_scenario_t *scn, const arm_team_state_t *team,
                          const arm_plan_t *plan, arm_check_report_t *rep) {
    const int human = plan->n_robots;
    for (int e = 0; e < scn->n_targets; e++) {
        int a = plan->target_agent[e], s = plan->target_step[e];
        arm_cell_t cell = scn->targets[e].cell;
        if (a == ARM_AGENT_NONE) {
            if (rep->human_collect_step[e] > 0 && !((rep->human_maybe >> e) & 1u))
                violate(rep, ARM_CHECK_ONCE, 1,
                        "target %d: the prediction collects it at step %d, not assigned to "
                        "the human",
                        e, rep->human_collect_step[e]);
            continue;
        }
        if (a < 0 || a > human) {
            violate(rep, ARM_CHECK_TARGET, 1, "target %d: agent %d outside -1..%d", e, a, human);
            continue;
        }
        if (!((team->remaining >> e) & 1u))
            violate(rep, ARM_CHECK_REMAINING, 1,
                    "target %d: assigned to agent %d but already captured", e, a);
        if (s < 1 || s > plan->horizon) {
            violate(rep, ARM_CHECK_TARGET, 1, "target %d: step %d outside 1..%d", e, s,
                    plan->horizon);
            continue;
        }
        if (a == human) {
            if (rep->human_collect_step[e] != s)
                violate(rep, ARM_CHECK_TARGET, 1,
                        "target %d: human at step %d, but the prediction %s", e, s,
                        rep->human_collect_step[e] > 0 ? "collects it at another step"
                                                       : "does not collect it");
            continue;
        }
        if (!live(team, a))
            violate(rep, ARM_CHECK_TARGET, 1,
                    "target %d: assigned to robot %d, which the team state reports not alive", e,
                    a + 1);
        if (rep->human_collect_step[e] > 0)
            violate(rep, ARM_CHECK_ONCE, 1,
                    "target %d: assigned to robot %d, but the human's prediction %s it at "
                    "step %d",
                    e, a + 1, ((rep->human_maybe >> e) & 1u) ? "may collect" : "collects",
                    rep->human_collect_step[e]);
        double rx = plan->x[a][s][0], ry = plan->x[a][s][2];
        double ex = fabs(rx - (cell.c + 0.5)) - 0.5;
        double ey = fabs(ry - (cell.r + 0.5)) - 0.5;
        double ev = ex > ey ? ex : ey;
        if (ev > ARM_CHECK_TOL)
            violate(rep, ARM_CHECK_TARGET, ev,
                    "target %d: robot %d step %d centre (%.6g, %.6g) outside cell (%d, %d) "
                    "(by %.3g)",
                    e, a + 1, s, rx, ry, cell.c, cell.r, ev);
    }
}

/* ---- connectivity ------------------------------------------------------------------ */

static double link_excess(const arm_params_t *p, const arm_plan_t *plan, int l, int u, int v) {
    const int human = plan->n_robots;
    if (u == human || v == human) {
        int i = u == human ? v : u;
        double hx, hy;
        human_at(plan, l - 1, &hx, &hy);
        return octagon_excess(plan->x[i][l][0] - hx, plan->x[i][l][2] - hy, p->comm_radius_m,
                              p->human_size_x_m / 2 + 1, p->human_size_y_m / 2 + 1);
    }
    return octagon_excess(plan->x[u][l][0] - plan->x[v][l][0], plan->x[u][l][2] - plan->x[v][l][2],
                          p->comm_radius_m, 0, 0);
}

static void check_connectivity(const arm_params_t *p, const arm_team_state_t *team,
                               const arm_plan_t *plan, arm_check_report_t *rep) {
    const int nv = plan->n_robots + 1; /* robots, then the human */
    int n_dead = 0;
    for (int i = 0; i < plan->n_robots; i++) n_dead += !live(team, i);
    for (int l = 1; l <= plan->horizon; l++) {
        double ex[ARM_MAX_ROBOTS + 1][ARM_MAX_ROBOTS + 1];
        for (int u = 0; u < nv; u++)
            for (int v = u + 1; v < nv; v++) ex[u][v] = ex[v][u] = link_excess(p, plan, l, u, v);
        bool seen[ARM_MAX_ROBOTS + 1] = { false };
        int queue[ARM_MAX_ROBOTS + 1], head = 0, tail = 0, n_seen = 1 + n_dead;
        for (int i = 0; i < plan->n_robots; i++) seen[i] = !live(team, i); /* no nodes */
        seen[nv - 1] = true;
        queue[tail++] = nv - 1;
        while (head < tail) {
            int u = queue[head++];
            for (int v = 0; v < nv; v++)
                if (!seen[v] && ex[u][v] <= ARM_CHECK_TOL) {
                    seen[v] = true;
                    queue[tail++] = v;
                    n_seen++;
                }
        }
        if (n_seen == nv) continue;
        double best = INFINITY;
        int cut = -1;
        for (int u = 0; u < nv; u++)
            for (int v = 0; v < nv; v++)
                if (seen[u] && !seen[v] && (u == nv - 1 || live(team, u)) && ex[u][v] < best) {
                    best = ex[u][v];
                    cut = v;
                }
        violate(rep, ARM_CHECK_CONNECTIVITY, best,
                "step %d: %d of %d live agents reached from the human; robot %d cut off "
                "(nearest link short by %.3g)",
                l, n_seen - n_dead, nv - n_dead, cut + 1, best);
    }
}

/* ---- objective --------------------------------------------------------------------- */

static double input_cost(const arm_params_t *p, const arm_plan_t *plan) {
    double j = 0;
    for (int i = 0; i < plan->n_robots; i++)
        for (int l = 0; l < plan->horizon; l++)
            j += p->gamma_u * (fabs(plan->u[i][l][0]) + fabs(plan->u[i][l][1]));
    return j;
}

static void check_objective(const arm_params_t *p, const arm_plan_t *plan,
                            arm_check_report_t *rep) {
    int n_taken = 0;
    for (int e = 0; e < plan->n_targets; e++)
        if (plan->target_agent[e] != ARM_AGENT_NONE) n_taken++;
    double j = input_cost(p, plan) - p->gamma_t * n_taken;
    rep->objective_recomputed = j;
    double d = fabs(j - plan->objective);
    double tol = ARM_CHECK_OBJ_RTOL * fabs(j);
    if (tol < ARM_CHECK_OBJ_TOL) tol = ARM_CHECK_OBJ_TOL;
    if (!(d <= tol))
        violate(rep, ARM_CHECK_OBJECTIVE, d,
                "reported %.12g, recomputed %.12g (%d targets) (off by %.3g)", plan->objective, j,
                n_taken, d);
}

/* ---- entry points ------------------------------------------------------------------ */

void arm_check_default_opts(arm_check_opts_t *o, bool fallback) {
    memset(o, 0, sizeof *o);
    o->continuous = !fallback;
    o->human_between = !fallback;
    o->continuous_steps = 0;
}

/* Steps checked between the instants under o. */
static int cont_segments(const arm_check_opts_t *o, const arm_plan_t *plan) {
    if (!o->continuous) return 0;
    return o->continuous_steps > 0 ? o->continuous_steps : plan->horizon;
}

int arm_check_plan(const arm_scenario_t *scn, const arm_team_state_t *team, const arm_plan_t *plan,
                   arm_check_report_t *rep) {
    arm_check_opts_t o;
    arm_check_default_opts(&o, false);
    /* what the plan declares (core/team.h) */
    if (plan != NULL && (plan->sampled_only || plan->guarantee < ARM_GUARANTEE_PATHS))
        o.continuous = false;
    if (plan != NULL && (plan->sampled_only || plan->guarantee < ARM_GUARANTEE_CONTINUOUS))
        o.human_between = false;
    if (plan != NULL && !plan->sampled_only && plan->guarantee == ARM_GUARANTEE_FIRST_STEP) {
        o.continuous = true;
        o.continuous_steps = 1;
    }
    return arm_check_plan_opts(scn, team, plan, &o, rep);
}

int arm_check_plan_safety(const arm_scenario_t *scn, const arm_team_state_t *team,
                          const arm_plan_t *plan, arm_check_report_t *rep) {
    arm_check_opts_t o;
    arm_check_default_opts(&o, true);
    return arm_check_plan_safety_opts(scn, team, plan, &o, rep);
}

int arm_check_plan_opts(const arm_scenario_t *scn, const arm_team_state_t *team,
                        const arm_plan_t *plan, const arm_check_opts_t *o,
                        arm_check_report_t *rep) {
    if (!scn || !team || !plan || !o || !rep) return ARM_ERR_INVALID;
    report_init(rep);
    const arm_params_t *p = &scn->params;
    int max_h = p->horizon_max < ARM_MAX_HORIZON ? p->horizon_max : ARM_MAX_HORIZON;
    check_structure(scn, team, plan, 1, max_h, true, rep);
    if (rep->n_violations) return ARM_ERR_INVALID;
    check_finite(plan, true, rep);
    if (rep->n_violations) return ARM_ERR_INVALID;

    check_prediction(scn, team, plan, rep);
    check_initial(team, plan, false, rep);
    check_dynamics(p, plan, rep);
    check_bounds(p, team, plan, rep);
    check_arena_obstacles(scn, team, plan, cont_segments(o, plan), rep);
    check_robot_robot(scn, team, plan, cont_segments(o, plan), false, rep);
    for (int l = 1; l <= plan->horizon; l++) {
        double hx, hy;
        human_at(plan, l - 1, &hx, &hy);
        check_human_safety_step(p, team, plan, l, hx, hy, false, rep);
    }
    if (o->human_between) check_human_between(p, team, plan, cont_segments(o, plan), rep);
    check_targets(scn, team, plan, rep);
    check_connectivity(p, team, plan, rep);
    check_objective(p, plan, rep);
    return rep->n_violations ? ARM_ERR_INVALID : ARM_OK;
}

int arm_check_plan_safety_opts(const arm_scenario_t *scn, const arm_team_state_t *team,
                               const arm_plan_t *plan, const arm_check_opts_t *o,
                               arm_check_report_t *rep) {
    if (!scn || !team || !plan || !o || !rep) return ARM_ERR_INVALID;
    report_init(rep);
    const arm_params_t *p = &scn->params;
    check_structure(scn, team, plan, 0, ARM_MAX_HORIZON, false, rep);
    if (rep->n_violations) return ARM_ERR_INVALID;
    check_finite(plan, false, rep);
    if (rep->n_violations) return ARM_ERR_INVALID;

    check_initial(team, plan, true, rep);
    check_dynamics(p, plan, rep);
    check_bounds(p, team, plan, rep);
    check_arena_obstacles(scn, team, plan, cont_segments(o, plan), rep);
    check_robot_robot(scn, team, plan, cont_segments(o, plan), true, rep);
    if (plan->horizon >= 1)
        check_human_safety_step(p, team, plan, 1, arm_cell_x_m(team->human_cell),
                                arm_cell_y_m(team->human_cell), true, rep);
    rep->objective_recomputed = input_cost(p, plan);
    return rep->n_violations ? ARM_ERR_INVALID : ARM_OK;
}

/* ---- why a contact happened -------------------------------------------------------- */

const char *arm_contact_cause_name(arm_contact_cause_t c) {
    static const char *const names[ARM_CONTACT_N_CAUSES] = { "plan", "deviation", "tracking" };
    if ((int)c < 0 || c >= ARM_CONTACT_N_CAUSES) return "?";
    return names[c];
}

/* Robot i's centre at time t of the plan's step 0 (standing still for a hold). */
static void step0_at(const arm_plan_t *plan, int i, double t, double *x, double *y) {
    if (plan->horizon < 1) {
        *x = plan->x[i][0][0];
        *y = plan->x[i][0][2];
        return;
    }
    *x = path_at(plan, i, 0, 0, t);
    *y = path_at(plan, i, 0, 1, t);
}

int arm_check_contact(const arm_scenario_t *scn, const arm_team_state_t *team,
                      const arm_plan_t *plan, arm_cell_t human_next, int robot, int partner,
                      double tol_m, arm_contact_report_t *rep) {
    if (!scn || !team || !plan || !rep) return ARM_ERR_INVALID;
    const int n = plan->n_robots;
    if (n < 1 || n > ARM_MAX_ROBOTS || robot < 0 || robot >= n || partner == robot || partner > n ||
        partner < ARM_CHECK_PARTNER_WALL)
        return ARM_ERR_INVALID;
    const arm_params_t *p = &scn->params;
    const double s = p->robot_size_m / 2, ts = p->sample_period_s;
    const double wx = p->human_size_x_m / 2 + s, wy = p->human_size_y_m / 2 + s;
    /* her predicted move (the plan's) and her actual one */
    double ax, ay, bx, by;
    human_at(plan, 0, &ax, &ay);
    human_at(plan, 1, &bx, &by);
    const double cx = arm_cell_x_m(human_next), cy = arm_cell_y_m(human_next);
    arm_contact_report_t r = { ARM_CONTACT_PLAN, false, false, -INFINITY };
    const int samples = CONT_SAMPLES;
    for (int k = 0; k <= samples; k++) {
        double t = ts * k / samples, f = (double)k / samples, x, y, d;
        step0_at(plan, robot, t, &x, &y);
        if (partner >= 0 && partner < n) {
            double ox, oy;
            step0_at(plan, partner, t, &ox, &oy);
            d = box_depth(x, y, ox, oy, 2 * s, 2 * s);
        } else if (partner == n) {
            d = box_depth(x, y, ax + f * (bx - ax), ay + f * (by - ay), wx, wy);
        } else if (partner == ARM_CHECK_PARTNER_OBSTACLE) {
            d = -INFINITY;
            for (int rr = 0; rr < ARM_GRID; rr++)
                for (int c = 0; c < ARM_GRID; c++)
                    if (scn->obstacle[rr][c])
                        d = fmax(d, box_depth(x, y, c + 0.5, rr + 0.5, 0.5 + s, 0.5 + s));
        } else { /* the wall: out of the centre box by d */
            d = fmax(fmax(s - x, x - (ARENA_M - s)), fmax(s - y, y - (ARENA_M - s)));
        }
        if (d > r.depth) r.depth = d;
    }
    const bool plan_hits = r.depth > tol_m;
    if (partner == n) {
        int m = plan->n_pred > 1 ? 1 : 0;
        r.human_followed = arm_cell_eq(plan->human_pred_cell[m], human_next);
        double x0 = plan->x[robot][0][0], y0 = plan->x[robot][0][2];
        double hx0 = arm_cell_x_m(team->human_cell), hy0 = arm_cell_y_m(team->human_cell);
        r.inside_at_start = x0 > fmin(hx0, cx) - wx + tol_m && x0 < fmax(hx0, cx) + wx - tol_m &&
                            y0 > fmin(hy0, cy) - wy + tol_m && y0 < fmax(hy0, cy) + wy - tol_m;
        r.cause = plan_hits          ? ARM_CONTACT_PLAN
                  : r.human_followed ? ARM_CONTACT_TRACKING
                                     : ARM_CONTACT_DEVIATION;
    } else {
        r.cause = plan_hits ? ARM_CONTACT_PLAN : ARM_CONTACT_TRACKING;
    }
    *rep = r;
    return ARM_OK;
}
