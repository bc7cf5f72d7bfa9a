/*
 * Mission metrics (DESIGN.md "Metrics", precise rules in docs/SYSTEM.md "Metrics"): the
 * scorer that the sim feeds with the agents' positions at every physics substep and every
 * sampling instant. It decides target captures (and so the remaining-target set the human
 * sees), counts collisions (strict = any substep, sample = sampling instants), network
 * disconnections and redundant visits, and writes one event per thing that happened.
 *
 * Agents: robots 0..n_robots-1, the human n_robots; collision partners also
 * ARM_AGENT_OBSTACLE (all obstacle cells as one partner) and ARM_AGENT_WALL (the arena
 * boundary as one partner).
 *
 * Time: interval k is (t_k, t_{k+1}]: its substep instants and, last, the sampling instant
 * k+1. Instant 0 is an interval of its own. A colliding pair counts once per interval.
 *
 * Memory: arm_metrics_t is a plain value the caller owns; nothing allocates. Not
 * thread-safe per instance; instances are independent.
 */
#ifndef ARM_METRICS_H
#define ARM_METRICS_H

#include "core/arm_common.h"
#include "core/geometry.h"
#include "core/scenario.h"

/* Default geometric tolerance, m: an overlap must exceed it to be a collision, a link or a
 * cell containment may miss by it. Equals the planner checker's tolerance. */
#define ARM_METRICS_TOL_M 1e-6

#define ARM_AGENT_OBSTACLE (-1)
#define ARM_AGENT_WALL     (-2)

/* Partners of one robot in the collision table: robots 0..8, human, obstacles, wall. */
#define ARM_METRICS_N_PARTNERS (ARM_MAX_ROBOTS + 3)
/* Most events one sampling instant can produce: every collision pair (36 robot-robot plus
 * 3 per robot), every capture, every (agent, target) redundant visit, one disconnection. */
#define ARM_METRICS_MAX_EVENTS                                                          \
    (ARM_MAX_ROBOTS * (ARM_MAX_ROBOTS - 1) / 2 + 3 * ARM_MAX_ROBOTS + ARM_MAX_TARGETS + \
     (ARM_MAX_ROBOTS + 1) * ARM_MAX_TARGETS + 1)

/* Event types: the values of armchair_mission_event_t's constants. */
typedef enum arm_event_type {
    ARM_EVENT_TARGET_CAPTURED = 0,
    ARM_EVENT_REDUNDANT_VISIT = 1,
    ARM_EVENT_COLLISION = 2,
    ARM_EVENT_DISCONNECTION = 3,
    ARM_EVENT_END = 4,
    ARM_EVENT_PLANNER_FALLBACK = 5
} arm_event_type_t;

/* Collision kinds, for the per-kind breakdown. */
typedef enum arm_collision_kind {
    ARM_COLL_ROBOT_ROBOT = 0,
    ARM_COLL_ROBOT_HUMAN = 1,
    ARM_COLL_ROBOT_OBSTACLE = 2,
    ARM_COLL_ROBOT_WALL = 3,
    ARM_COLL_N_KINDS = 4
} arm_collision_kind_t;

typedef struct arm_event {
    arm_event_type_t type;
    int step;       /* sampling instant the event is reported at */
    int agent_a;    /* robot index, or the human (n_robots); -1 none */
    int agent_b;    /* partner: robot, human, ARM_AGENT_OBSTACLE, ARM_AGENT_WALL; -1 none */
    int target;     /* target index, -1 none */
    bool at_sample; /* collisions: also overlapping at the sampling instant */
} arm_event_t;

/* Which robot visits of a target captured by another agent are redundant (docs/SYSTEM.md
 * "Metrics", rule 4). The human's rule is the same under both. */
typedef enum arm_redundant_rule {
    /* default: only when the plan the robot is tracking allocates that target to it (a
     * conflict in target allocation, the paper's definition) */
    ARM_REDUNDANT_ALLOCATED = 0,
    /* any robot centre in the target's cell, allocated or merely passing through (the
     * rule before; kept for comparison) */
    ARM_REDUNDANT_ANY_PASS = 1
} arm_redundant_rule_t;

/* When a robot captures a target (docs/SYSTEM.md "Metrics", rule 3; "Why a capture is an
 * allocated visit"). The world's remaining set follows the metrics, so this is also what
 * the human sees. */
typedef enum arm_capture_rule {
    /* default: a robot centre in the target's closed cell while the plan it tracks
     * allocates that target to it (the paper's target binaries, eq. 19-20): passing
     * through a cell the plan leaves to the human or to another robot captures nothing */
    ARM_CAPTURE_ALLOCATED = 0,
    /* any robot centre in the cell of a remaining target captures it (the rule before) */
    ARM_CAPTURE_ANY_PASS = 1
} arm_capture_rule_t;

typedef struct arm_metrics_settings {
    double tol_m; /* geometric tolerance, m, in [0, 0.01]; default ARM_METRICS_TOL_M */
    arm_redundant_rule_t redundant_rule; /* default ARM_REDUNDANT_ALLOCATED */
    arm_capture_rule_t capture_rule;     /* default ARM_CAPTURE_ALLOCATED */
} arm_metrics_settings_t;

typedef struct arm_metrics_counts {
    int instants;          /* sampling instants scored (0..K) */
    int collisions_sample; /* pair-intervals overlapping at the sampling instant */
    int collisions_strict; /* pair-intervals overlapping at any substep or the instant */
    int collisions_sample_by_kind[ARM_COLL_N_KINDS];
    int collisions_strict_by_kind[ARM_COLL_N_KINDS];
    int disconnections; /* sampling instants with the agent graph not connected */
    int targets_by_human;
    int targets_by_robots;
    int redundant_visits;    /* under the settings' redundant_rule (the events) */
    int redundant_allocated; /* the same visits counted under each rule (both reported) */
    int redundant_any_pass;
} arm_metrics_counts_t;

typedef struct arm_metrics {
    arm_metrics_settings_t set;
    int n_robots;
    double robot_half_m;   /* half of robot_size_m */
    double human_half_x_m; /* half of human_size_x_m */
    double human_half_y_m; /* half of human_size_y_m */
    arm_octagon_t link;    /* link region C (radius comm_radius_m) */
    arm_box_t arena;       /* where a robot centre may be: [s/2, 7 - s/2]^2 */
    int n_obstacles;
    arm_cell_t obstacles[ARM_N_CELLS];
    int n_targets;
    arm_cell_t target_cell[ARM_MAX_TARGETS];
    int captured_by[ARM_MAX_TARGETS];   /* -1, a robot, or n_robots (human) */
    int captured_step[ARM_MAX_TARGETS]; /* instant of the capture, -1 */
    uint8_t redundant_seen[ARM_MAX_ROBOTS + 1][ARM_MAX_TARGETS]; /* bit per rule */
    /* Allocation of the plan the robots track (arm_metrics_set_allocation): per target the
     * agent it goes to (ARM_AGENT_NONE = -1 nobody or no plan yet, 0..n_robots-1 a robot,
     * n_robots the human). */
    int alloc[ARM_MAX_TARGETS];
    /* Current interval: pairs seen overlapping; bit 0 at any instant, bit 1 at the sample. */
    uint8_t hit[ARM_MAX_ROBOTS][ARM_METRICS_N_PARTNERS];
    int step; /* sampling instant that closes the current interval */
    arm_metrics_counts_t counts;
} arm_metrics_t;

void arm_metrics_default_settings(arm_metrics_settings_t *s);
int arm_metrics_validate_settings(const arm_metrics_settings_t *s, char *err, size_t errlen);

/* "allocated", "any-pass" ("?" outside the enum). */
const char *arm_metrics_redundant_rule_name(arm_redundant_rule_t r);
/* ARM_OK and *r, or ARM_ERR_INVALID for an unknown name. */
int arm_metrics_redundant_rule_parse(const char *name, arm_redundant_rule_t *r);
/* The same names for the capture rule. */
const char *arm_metrics_capture_rule_name(arm_capture_rule_t r);
int arm_metrics_capture_rule_parse(const char *name, arm_capture_rule_t *r);

/* Prepare m for scenario s with n_robots robots (0..ARM_MAX_ROBOTS; 0 = no robot support).
 * Every target remaining, counts zero, the current interval is instant 0, no allocation. */
int arm_metrics_init(arm_metrics_t *m, const arm_scenario_t *s, int n_robots,
                     const arm_metrics_settings_t *set, char *err, size_t errlen);

/* Collisions at one substep instant inside the current interval. robot_xy[i] = centre of
 * robot i, human_xy = centre of the human body. */
void arm_metrics_substep(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2]);

/* The sampling instant that closes the current interval (step = m->step), in this order:
 * 1. collisions at the instant, then one COLLISION event per pair hit in the interval;
 * 2. the human's collect (human_collects: it chose collect for the step that ends here; at
 *    instant 0 pass false): a remaining target on human_cell is captured by the human; a
 *    target there already captured by a robot is a redundant visit of the human;
 * 3. robot captures: each remaining target whose closed cell (grown by tol) holds a robot
 *    centre goes to the lowest such robot index; under the default capture rule
 *    ARM_CAPTURE_ALLOCATED only a robot to which the allocation last set
 *    (arm_metrics_set_allocation) gives that target;
 * 4. redundant visits: a robot whose centre is in the closed cell of a target captured by
 *    another agent (at or before this instant), once per (robot, target); under the
 *    default rule ARM_REDUNDANT_ALLOCATED only when the allocation last set gives that
 *    target to that robot (counts.redundant_allocated and redundant_any_pass hold both
 *    rules' counts; redundant_visits and the events follow the settings' rule);
 * 5. connectivity of the graph of every agent under octagon links.
 * Events go to ev[0..cap); *n_ev gets how many. Then the next interval begins (step + 1).
 * Returns ARM_OK, or ARM_ERR_CAPACITY when cap was too small (counts are still right). */
int arm_metrics_sample(arm_metrics_t *m, const double robot_xy[][2], const double human_xy[2],
                       arm_cell_t human_cell, bool human_collects, arm_event_t *ev, int cap,
                       int *n_ev);

/* The allocation of the plan the robots track from now on: target_agent[e] for e < n (as
 * arm_plan_t.target_agent), ARM_AGENT_NONE for the other targets; NULL or n = 0 clears it.
 * Kept until the next call. The sim calls it with the plan of step k before the substeps
 * of step k, so the visits scored at instant k+1 are judged against that plan. */
void arm_metrics_set_allocation(arm_metrics_t *m, const int target_agent[], int n);

/* Remaining-target mask: bit e set while target e is not captured. */
uint32_t arm_metrics_remaining(const arm_metrics_t *m);

/* The graph on n points (n <= ARM_MAX_ROBOTS + 1) with an edge when p_i - p_j lies in the
 * link octagon link (core/geometry.h, within tol) is connected (true for n <= 1). */
bool arm_metrics_connected(const double p[][2], int n, const arm_octagon_t *link, double tol);

#endif /* ARM_METRICS_H */
