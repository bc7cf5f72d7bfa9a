/*
 * Mission metrics: see core/metrics.h and docs/SYSTEM.md "Metrics".
 */
#include "core/metrics.h"

#include <stdio.h>
#include <string.h>

#include "core/team.h"

#define HIT_ANY    1u
#define HIT_SAMPLE 2u

static void set_err(char *err, size_t errlen, const char *msg) {
    if (err && errlen > 0) snprintf(err, errlen, "%s", msg);
}

void arm_metrics_default_settings(arm_metrics_settings_t *s) {
    s->tol_m = ARM_METRICS_TOL_M;
    s->redundant_rule = ARM_REDUNDANT_ALLOCATED;
    s->capture_rule = ARM_CAPTURE_ALLOCATED;
}

static const char *const k_rule_names[] = { "allocated", "any-pass" };

const char *arm_metrics_redundant_rule_name(arm_redundant_rule_t r) {
    if ((int)r < 0 || (int)r > ARM_REDUNDANT_ANY_PASS) return "?";
    return k_rule_names[r];
}

int arm_metrics_redundant_rule_parse(const char *name, arm_redundant_rule_t *r) {
    if (!name || !r) return ARM_ERR_INVALID;
    for (int i = 0; i <= ARM_REDUNDANT_ANY_PASS; i++)
        if (strcmp(name, k_rule_names[i]) == 0) {
            *r = (arm_redundant_rule_t)i;
            return ARM_OK;
        }
    return ARM_ERR_INVALID;
}

const char *arm_metrics_capture_rule_name(arm_capture_rule_t r) {
    if ((int)r < 0 || (int)r > ARM_CAPTURE_ANY_PASS) return "?";
    return k_rule_names[r];
}

int arm_metrics_capture_rule_parse(const char *name, arm_capture_rule_t *r) {
    arm_redundant_rule_t q;
    if (!r || arm_metrics_redundant_rule_parse(name, &q) != ARM_OK) return ARM_ERR_INVALID;
    *r = q == ARM_REDUNDANT_ANY_PASS ? ARM_CAPTURE_ANY_PASS : ARM_CAPTURE_ALLOCATED;
    return ARM_OK;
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
    if (s->redundant_rule != ARM_REDUNDANT_ALLOCATED &&
        s->redundant_rule != ARM_REDUNDANT_ANY_PASS) {
        set_err(err, errlen, "metrics settings: redundant_rule must be allocated or any-pass");
        return ARM_ERR_RANGE;
    }
    if (s->capture_rule != ARM_CAPTURE_ALLOCATED && s->capture_rule != ARM_CAPTURE_ANY_PASS) {
        set_err(err, errlen, "metrics settings: capture_rule must be allocated or any-pass");
        return ARM_ERR_RANGE;
    }
    return ARM_OK;
}

bool arm_metrics_connected(const double p[][2], int n, const arm_octagon_t *link, double tol) {
    if (n <= 1) return true;
    if (n > ARM_MAX_ROBOTS + 1) return false;
    bool seen[ARM_MAX_ROBOTS + 1] = { false };
    int queue[ARM_MAX_ROBOTS + 1];
    int head = 0, tail = 0, reached = 1;
    seen[0] = true;
    queue[tail++] = 0;
    while (head < tail) {
        int a = queue[head++];
        for (int b = 0; b < n; b++) {
            if (seen[b]) continue;
            if (arm_geom_octagon_contains(link, p[b][0] - p[a][0], p[b][1] - p[a][1], tol)) {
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
    if (rc != ARM_OK) return rc;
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
    arm_geom_octagon(s->params.comm_radius_m, &m->link);
    m->arena = arm_geom_arena_centre_box(&s->params);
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
        m->alloc[e] = ARM_AGENT_NONE;
        if (e < s->n_targets) m->target_cell[e] = s->targets[e].cell;
    }
    m->step = 0;
    return ARM_OK;
}

void arm_metrics_set_allocation(arm_metrics_t *m, const int target_agent[], int n) {
    if (!target_agent || n < 0) n = 0;
    for (int e = 0; e < ARM_MAX_TARGETS; e++)
        m->alloc[e] = e < n && e < m->n_targets ? target_agent[e] : ARM_AGENT_NONE;
}

uint32_t arm_metrics_remaining(const arm_metrics_t *m) {
    uint32_t rem = 0;
    for (int e = 0; e < m->n_targets; e++)
        if (m->captured_by[e] < 0) rem |= 1u << e;
    return rem;
}

/* Record the overlaps at one instant into the interval table. Two bodies collide when the
 * robot centre lies strictly inside the other body grown by the robot's half size, shrunk
 * by tol (touching is no collision); a robot hits the wall when its centre leaves the arena
 * centre box by more than tol. */
static void check_collisions(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2],
                             uint8_t flag) {
    const double tol = m->set.tol_m, s = m->robot_half_m;
    const int n = m->n_robots;
    for (int i = 0; i < n; i++) {
        const double x = robot_xy[i][0], y = robot_xy[i][1];
        for (int j = i + 1; j < n; j++) {
            arm_box_t b = arm_geom_box_centred(robot_xy[j][0], robot_xy[j][1], 2 * s, 2 * s);
            if (arm_geom_box_interior(b, x, y, tol)) m->hit[i][j] |= flag;
        }
        arm_box_t hb = arm_geom_box_centred(human_xy[0], human_xy[1], m->human_half_x_m + s,
                                            m->human_half_y_m + s);
        if (arm_geom_box_interior(hb, x, y, tol)) m->hit[i][ARM_MAX_ROBOTS] |= flag;
        for (int o = 0; o < m->n_obstacles; o++) {
            arm_box_t ob = arm_geom_box_grow(arm_geom_cell_box(m->obstacles[o]), s, s);
            if (arm_geom_box_interior(ob, x, y, tol)) {
                m->hit[i][ARM_MAX_ROBOTS + 1] |= flag;
                break;
            }
        }
        if (!arm_geom_box_contains(m->arena, x, y, tol)) m->hit[i][ARM_MAX_ROBOTS + 2] |= flag;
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
            if (!h) continue;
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
            push(ev, cap, &count, &lost,
                 mk_event(ARM_EVENT_COLLISION, k, i, partner, -1, at_sample));
        }
    }
    memset(m->hit, 0, sizeof(m->hit));

    /* 2. the human's collect */
    if (human_collects) {
        for (int e = 0; e < m->n_targets; e++) {
            if (!arm_cell_eq(m->target_cell[e], human_cell)) continue;
            if (m->captured_by[e] < 0) {
                m->captured_by[e] = human;
                m->captured_step[e] = k;
                c->targets_by_human++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_TARGET_CAPTURED, k, human, -1, e, true));
            } else if (m->captured_by[e] != human && !m->redundant_seen[human][e]) {
                m->redundant_seen[human][e] = 3; /* both rules */
                c->redundant_visits++;
                c->redundant_allocated++;
                c->redundant_any_pass++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_REDUNDANT_VISIT, k, human, m->captured_by[e], e, true));
            }
            break;
        }
    }

    /* 3. robot captures: by default only the robot the tracked plan sends there */
    const bool capture_any = m->set.capture_rule == ARM_CAPTURE_ANY_PASS;
    for (int e = 0; e < m->n_targets; e++) {
        if (m->captured_by[e] >= 0) continue;
        for (int i = 0; i < n; i++) {
            if (!capture_any && m->alloc[e] != i) continue;
            if (arm_geom_box_contains(arm_geom_cell_box(m->target_cell[e]), robot_xy[i][0],
                                      robot_xy[i][1], tol)) {
                m->captured_by[e] = i;
                m->captured_step[e] = k;
                c->targets_by_robots++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_TARGET_CAPTURED, k, i, -1, e, true));
                break;
            }
        }
    }

    /* 4. redundant visits of robots: by default only a robot that the tracked plan sends to
     * the target (a conflict in the allocation), not one passing through its cell */
    const uint8_t main_bit = m->set.redundant_rule == ARM_REDUNDANT_ANY_PASS ? 2u : 1u;
    for (int i = 0; i < n; i++) {
        for (int e = 0; e < m->n_targets; e++) {
            int by = m->captured_by[e];
            if (by < 0 || by == i || m->redundant_seen[i][e] == 3u) continue;
            if (!arm_geom_box_contains(arm_geom_cell_box(m->target_cell[e]), robot_xy[i][0],
                                       robot_xy[i][1], tol))
                continue;
            /* bit 1: the allocated rule, bit 2: any-pass */
            uint8_t now = (uint8_t)(2u | (m->alloc[e] == i ? 1u : 0u));
            uint8_t fresh = (uint8_t)(now & ~m->redundant_seen[i][e]);
            m->redundant_seen[i][e] |= now;
            c->redundant_allocated += (fresh & 1u) != 0;
            c->redundant_any_pass += (fresh & 2u) != 0;
            if (fresh & main_bit) {
                c->redundant_visits++;
                push(ev, cap, &count, &lost,
                     mk_event(ARM_EVENT_REDUNDANT_VISIT, k, i, by, e, true));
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
    if (!arm_metrics_connected(pts, n + 1, &m->link, tol)) {
        c->disconnections++;
        push(ev, cap, &count, &lost, mk_event(ARM_EVENT_DISCONNECTION, k, -1, -1, -1, true));
    }

    c->instants++;
    m->step = k + 1;
    if (n_ev) *n_ev = count;
    return lost ? ARM_ERR_CAPACITY : ARM_OK;
}
