/*
 * Mission metrics: see core/metrics.h and docs/SYSTEM.md "Metrics".
 */
#include "core/metrics.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define HIT_ANY 1u
#define HIT_SAMPLE 2u

/* cos(22.5 deg) and the facet normals of the link octagon, at 22.5 + k*45 deg. */
#define COS_22_5 0.92387953251128673848
#define SIN_22_5 0.38268343236508978178

static const double k_facet[8][2] = {
    { COS_22_5, SIN_22_5 },   { SIN_22_5, COS_22_5 },   { -SIN_22_5, COS_22_5 },
    { -COS_22_5, SIN_22_5 },  { -COS_22_5, -SIN_22_5 }, { -SIN_22_5, -COS_22_5 },
    { SIN_22_5, -COS_22_5 },  { COS_22_5, -SIN_22_5 },
};

static void set_err(char *err, size_t errlen, const char *msg) {
    if (err && errlen > 0)
        snprintf(err, errlen, "%s", msg);
}

void arm_metrics_default_settings(arm_metrics_settings_t *s) {
    s->tol_m = ARM_METRICS_TOL_M;
}

int arm_metrics_validate_settings(const arm_metrics_settings_t *s, char *err, size_t errlen) {
    if (!s) {
        set_err(err, errlen, "metrics settings: NULL");
        return ARM_ERR_INVALID;
    }
    if (!(s->tol_m >= 0.0 && s->tol_m <= 0.01)) {
        set_err(err, errlen, "metrics settings: tol_m must be in [0, 0.01] m");
        return ARM_ERR_RANGE;
    }
    return ARM_OK;
}

bool arm_geom_boxes_overlap(const double a[2], const double ha[2], const double b[2],
                            const double hb[2], double tol) {
    return fabs(a[0] - b[0]) < ha[0] + hb[0] - tol && fabs(a[1] - b[1]) < ha[1] + hb[1] - tol;
}

bool arm_geom_in_octagon(const double p[2], double r, double tol) {
    double d = r * COS_22_5 + tol;
    for (int k = 0; k < 8; k++)
        if (k_facet[k][0] * p[0] + k_facet[k][1] * p[1] > d)
            return false;
    return true;
}

bool arm_geom_in_cell(const double p[2], arm_cell_t cell, double tol) {
    return p[0] >= cell.c - tol && p[0] <= cell.c + 1 + tol && p[1] >= cell.r - tol &&
           p[1] <= cell.r + 1 + tol;
}

bool arm_geom_connected(const double p[][2], int n, double r, double tol) {
    if (n <= 1)
        return true;
    if (n > ARM_MAX_ROBOTS + 1)
        return false;
    bool seen[ARM_MAX_ROBOTS + 1] = { false };
    int queue[ARM_MAX_ROBOTS + 1];
    int head = 0, tail = 0, reached = 1;
    seen[0] = true;
    queue[tail++] = 0;
    while (head < tail) {
        int a = queue[head++];
        for (int b = 0; b < n; b++) {
            if (seen[b])
                continue;
            double d[2] = { p[b][0] - p[a][0], p[b][1] - p[a][1] };
            if (arm_geom_in_octagon(d, r, tol)) {
                seen[b] = true;
                queue[tail++] = b;
                reached++;
            }
        }
    }
    return reached == n;
}

int arm_metrics_init(arm_metrics_t *m, const arm_scenario_t *s, int n_robots,
                     const arm_metrics_settings_t *set, char *err, size_t errlen) {
    if (!m || !s || !set) {
        set_err(err, errlen, "metrics: NULL argument");
        return ARM_ERR_INVALID;
    }
    int rc = arm_metrics_validate_settings(set, err, errlen);
    if (rc != ARM_OK)
        return rc;
    if (n_robots < 0 || n_robots > ARM_MAX_ROBOTS) {
        set_err(err, errlen, "metrics: n_robots must be in 0..9");
        return ARM_ERR_RANGE;
    }
    if (s->n_targets < 0 || s->n_targets > ARM_MAX_TARGETS) {
        set_err(err, errlen, "metrics: scenario has more than 8 targets");
        return ARM_ERR_CAPACITY;
    }
    memset(m, 0, sizeof(*m));
    m->set = *set;
    m->n_robots = n_robots;
    m->robot_half_m = 0.5 * s->params.robot_size_m;
    m->human_half_x_m = 0.5 * s->params.human_size_x_m;
    m->human_half_y_m = 0.5 * s->params.human_size_y_m;
    m->comm_radius_m = s->params.comm_radius_m;
    for (int r = 0; r < ARM_GRID; r++)
        for (int c = 0; c < ARM_GRID; c++)
            if (s->obstacle[r][c]) {
                arm_cell_t cell = { c, r };
                m->obstacles[m->n_obstacles++] = cell;
            }
    m->n_targets = s->n_targets;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        m->captured_by[e] = -1;
        m->captured_step[e] = -1;
        if (e < s->n_targets)
            m->target_cell[e] = s->targets[e].cell;
    }
    m->step = 0;
    return ARM_OK;
}

uint32_t arm_metrics_remaining(const arm_metrics_t *m) {
    uint32_t rem = 0;
    for (int e = 0; e < m->n_targets; e++)
        if (m->captured_by[e] < 0)
            rem |= 1u << e;
    return rem;
}

/* Record the overlaps at one instant into the interval table. */
static void check_collisions(arm_metrics_t *m, const double robot_xy[][2],
                             const double human_xy[2], uint8_t flag) {
    const double tol = m->set.tol_m;
    const double hr[2] = { m->robot_half_m, m->robot_half_m };
    const double hh[2] = { m->human_half_x_m, m->human_half_y_m };
    const double hc[2] = { 0.5, 0.5 };
    const int n = m->n_robots;
    for (int i = 0; i < n; i++) {
        const double *p = robot_xy[i];
        for (int j = i + 1; j < n; j++)
            if (arm_geom_boxes_overlap(p, hr, robot_xy[j], hr, tol))
                m->hit[i][j] |= flag;
        if (arm_geom_boxes_overlap(p, hr, human_xy, hh, tol))
            m->hit[i][ARM_MAX_ROBOTS] |= flag;
        for (int o = 0; o < m->n_obstacles; o++) {
            double oc[2] = { m->obstacles[o].c + 0.5, m->obstacles[o].r + 0.5 };
            if (arm_geom_boxes_overlap(p, hr, oc, hc, tol)) {
                m->hit[i][ARM_MAX_ROBOTS + 1] |= flag;
                break;
            }
        }
        double lo = m->robot_half_m - tol, hi = ARM_GRID - m->robot_half_m + tol;
        if (p[0] < lo || p[0] > hi || p[1] < lo || p[1] > hi)
            m->hit[i][ARM_MAX_ROBOTS + 2] |= flag;
    }
}

void arm_metrics_substep(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2]) {
    check_collisions(m, robot_xy, human_xy, HIT_ANY);
}

/* Append an event; counts overflow in *lost. */
static void push(arm_event_t *ev, int cap, int *n, int *lost, arm_event_t e) {
    if (*n < cap && ev)
        ev[(*n)++] = e;
    else
        (*lost)++;
}

static arm_event_t mk_event(arm_event_type_t type, int step, int a, int b, int target,
                            bool at_sample) {
    arm_event_t e = { type, step, a, b, target, at_sample };
    return e;
}

int arm_metrics_sample(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2],
                       arm_cell_t human_cell, bool human_collects, arm_event_t *ev, int cap,
                       int *n_ev) {
    const int n = m->n_robots, human = m->n_robots, k = m->step;
    const double tol = m->set.tol_m;
    int count = 0, lost = 0;
    arm_metrics_counts_t *c = &m->counts;

    /* 1. collisions of the interval */
    check_collisions(m, robot_xy, human_xy, HIT_ANY | HIT_SAMPLE);
    for (int i = 0; i < n; i++) {
        for (int q = 0; q < ARM_METRICS_N_PARTNERS; q++) {
            uint8_t h = m->hit[i][q];
            if (!h)
                continue;
            int partner, kind;
            if (q < ARM_MAX_ROBOTS) {
                partner = q;
                kind = ARM_COLL_ROBOT_ROBOT;
            } else if (q == ARM_MAX_ROBOTS) {
                partner = human;
                kind = ARM_COLL_ROBOT_HUMAN;
            } else if (q == ARM_MAX_ROBOTS + 1) {
                partner = ARM_AGENT_OBSTACLE;
                kind = ARM_COLL_ROBOT_OBSTACLE;
            } else {
                partner = ARM_AGENT_WALL;
                kind = ARM_COLL_ROBOT_WALL;
            }
            bool at_sample = (h & HIT_SAMPLE) != 0;
            c->collisions_strict++;
            c->collisions_strict_by_kind[kind]++;
            if (at_sample) {
                c->collisions_sample++;
                c->collisions_sample_by_kind[kind]++;
            }
            push(ev, cap, &count, &lost, mk_event(ARM_EVENT_COLLISION, k, i, partner, -1, at_sample));
        }
    }
    memset(m->hit, 0, sizeof(m->hit));

    /* 2. the human's collect */
    if (human_collects) {
        for (int e = 0; e < m->n_targets; e++) {
            if (!arm_cell_eq(m->target_cell[e], human_cell))
                continue;
            if (m->captured_by[e] < 0) {
                m->captured_by[e] = human;
                m->captured_step[e] = k;
                c->targets_by_human++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_TARGET_CAPTURED, k, human, -1, e, true));
            } else if (m->captured_by[e] != human && !m->redundant_seen[human][e]) {
                m->redundant_seen[human][e] = 1;
                c->redundant_visits++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_REDUNDANT_VISIT, k, human, m->captured_by[e], e, true));
            }
            break;
        }
    }

    /* 3. robot captures */
    for (int e = 0; e < m->n_targets; e++) {
        if (m->captured_by[e] >= 0)
            continue;
        for (int i = 0; i < n; i++) {
            if (arm_geom_in_cell(robot_xy[i], m->target_cell[e], tol)) {
                m->captured_by[e] = i;
                m->captured_step[e] = k;
                c->targets_by_robots++;
                push(ev, cap, &count, &lost, mk_event(ARM_EVENT_TARGET_CAPTURED, k, i, -1, e, true));
                break;
            }
        }
    }

    /* 4. redundant visits of robots */
    for (int i = 0; i < n; i++) {
        for (int e = 0; e < m->n_targets; e++) {
            int by = m->captured_by[e];
            if (by < 0 || by == i || m->redundant_seen[i][e])
                continue;
            if (arm_geom_in_cell(robot_xy[i], m->target_cell[e], tol)) {
                m->redundant_seen[i][e] = 1;
                c->redundant_visits++;
                push(ev, cap, &count, &lost, mk_event(ARM_EVENT_REDUNDANT_VISIT, k, i, by, e, true));
            }
        }
    }

    /* 5. connectivity of robots + human */
    double pts[ARM_MAX_ROBOTS + 1][2];
    for (int i = 0; i < n; i++) {
        pts[i][0] = robot_xy[i][0];
        pts[i][1] = robot_xy[i][1];
    }
    pts[n][0] = human_xy[0];
    pts[n][1] = human_xy[1];
    if (!arm_geom_connected(pts, n + 1, m->comm_radius_m, tol)) {
        c->disconnections++;
        push(ev, cap, &count, &lost, mk_event(ARM_EVENT_DISCONNECTION, k, -1, -1, -1, true));
    }

    c->instants++;
    m->step = k + 1;
    if (n_ev)
        *n_ev = count;
    return lost ? ARM_ERR_CAPACITY : ARM_OK;
}
