/*
 * The MILP of the paper's Section III-C with the robust sets of III-D, as fixed by
 * docs/PLANNER_MODEL.md, built with GLPK's C API for any number of robots. Internal to the
 * planner library (planner.h is the public API); glp_prob and its 1-based arrays stay here.
 *
 * Variables, per robot i and plan step l (x(0) is data, not a variable):
 *   rx, vx, ry, vy (l = 1..N)       bounded by the arena, |v| <= v_max and the reach
 *                                   intervals of the double integrator from x(0);
 *   u = u+ - u-, u+/u- in [0, a_max] (l = 0..N-1); cost gamma_u (u+ + u-) = gamma_u |u|_1;
 *   box binaries (obstacle rectangles, the human's safety box, robot-robot separation):
 *                                   one per side that the reach box can satisfy, with
 *                                   "exactly one side" (sum = 1); a single possible side
 *                                   becomes a plain row, a side always satisfied drops
 *                                   the whole disjunction;
 *   target binaries b(i, e, l)      only for remaining targets not collected by the
 *                                   human's prediction, and only where the reach box meets
 *                                   the target cell (aggregated rows: per (i, l) at most
 *                                   one target, and 4 rows "centre in the chosen cell");
 *   link binaries (i, j, l), (i, h, l): absent when the octagon cannot be met within the
 *                                   bounds, the constant 1 when every bound point is in it.
 * Every big-M is per row, computed from the column bounds (tight), so implication rows
 * that cannot bind are not written.
 *
 * Between sampling instants (opts.continuous): each side row of an obstacle rectangle or a
 * robot pair's box at step l has two companions with the same binary, for the control
 * points P0 = r(l-1) and P1 = r(l-1) + v(l-1) T/2 of the step's Bezier curve (P2 = r(l)),
 * and P1 = r(l) + v(l) T/2 is held in the arena (l >= 1). At l = 1 (P0, P1 are data) the
 * sides they violate are dropped instead, with the fallbacks described at opts.continuous.
 * With opts.human_continuous the same for the box the human's body sweeps over the step
 * (inside her sampled safety box, whose side binary it shares).
 *
 * Connectivity, per step l = 1..N, over the graph of the robots and the human:
 *   ARM_CONN_CUTS  (exact) every cut (S, V \ S) with S a nonempty set of robots is crossed
 *                  by a link: sum of crossing link binaries >= 1 (2^n - 1 rows per step);
 *                  a graph is connected iff every cut is crossed. For n_robots > 
 *                  ARM_MILP_CUTS_MAX_ROBOTS the planner uses ARM_CONN_DEGREE instead.
 *   ARM_CONN_DEGREE (sufficient, the paper's structure corrected): for robots i < j,
 *                  deg_i + deg_j >= (n - 1)(1 - b_ij) (a non-adjacent pair has a common
 *                  neighbour, so the robot graph has diameter <= 2), and at least one robot
 *                  linked to the human. The paper asks deg_i + deg_j >= n for every pair,
 *                  which for n >= 3 forces a complete robot graph.
 * The objective is gamma_u |u|_1 - gamma_t (number of targets), with the human's predicted
 * collections as the constant term.
 */
#ifndef ARM_MILP_H
#define ARM_MILP_H

#include <signal.h>
#include <stdbool.h>

#include "core/arm_common.h"
#include "core/geometry.h"
#include "core/scenario.h"

#define ARM_MILP_CUTS_MAX_ROBOTS 6 /* exact cut rows up to this team size (63 rows a step) */

typedef enum arm_conn_mode {
    ARM_CONN_CUTS = 0,          /* exact: every cut crossed */
    ARM_CONN_DEGREE = 1,        /* sufficient: corrected degree condition + one robot-human link */
    ARM_CONN_DEGREE_PRINTED = 2 /* the paper's (22)-(24) as printed: deg_i + deg_j >= n
                                   for every robot pair + one robot-human link */
} arm_conn_mode_t;

/* Formulation options (the planner settings carry them). */
typedef struct arm_milp_opts {
    arm_conn_mode_t connectivity;
    double margin_m;        /* avoidance boxes grown, link regions shrunk by this, m */
    double target_margin_m; /* target cells shrunk by this on each side, m */
    bool exactly_one_side;  /* sum of box binaries = 1 (else >= 1) */
    bool aggregate_targets; /* per (robot, step) rows (else 4 rows per target binary) */
    /* Families that a fallback model switches off. */
    bool with_targets;
    bool with_connectivity;
    bool stop_at_end; /* v(N) = 0: a braking plan */
    /* Between sampling instants (PLANNER_MODEL "Between sampling instants"): over [l, l+1]
     * the path is the quadratic Bezier curve P0 = r(l), P1 = r(l) + v(l) T/2, P2 = r(l+1);
     * P0 and P1 are held on the side of every obstacle rectangle and robot-pair box that
     * the sample r(l+1) takes (same binary), and P1 in the arena. Segment 0 (P0, P1 are
     * data): the sides that P0, P1 do not satisfy are dropped; when none is left, the
     * nominal box (without margin_m) is tried, then the segment is waived for that box. */
    bool continuous;
    /* continuous, segment 0 held like any other (the box with its margin, P1 in the arena,
     * no nominal box, no waiver): the rollout's windows after its first, whose segment 0
     * is an inner segment of the full plan. */
    bool strict_first_segment;
    /* Fallback models: the human's safety box at step 1 only (the fallback contract). */
    bool human_box_first_step_only;
    /* Fallback models: a robot pair already closer than the separation in x0 (L-inf
     * distance d0 < s + margin), or a robot already inside the human's (grown) safety box
     * in x0 by depth d, gets that box shrunk by a penalised sigma(l) in [0, s + margin - d0]
     * (resp. [0, d]): separated where possible, never deeper than in x0 (PLANNER_MODEL
     * "Fallback plans"); at l = 1 the side of x0 is kept when no side holds for P0 and P1
     * (no passing through). */
    bool soft_overlap;
    /* Robot-human link of step l: false (ours) robot at l, human at l - 1 (the index of
     * the safety region P_i(k+1)); true the paper's printed index, both at l. */
    bool human_link_same_step;
    /* continuous: the path of each step also clear of the box swept by the predicted
     * human's body over it (h(l-1) -> h(l), grown by the robot's half size and margin_m):
     * P0, P1 on the side of it that the sample takes of her safety box (same binary; the
     * swept box lies inside the safety box). Not for the fallback models' step-1 box. */
    bool human_continuous;
    /* continuous on the first continuous_steps steps only (segments 0..k-1), the samples
     * alone after them; 0 = every step. The first-step retry's model (planner.h). */
    int continuous_steps;
    /* continuous, segment 0 (not strict_first_segment): a box side or an arena wall that
     * P0 is strictly on and P1 (data) is not is kept with the exact condition on the
     * velocity at step 1 that holds the constant-acceleration path of segment 0 on it
     * (milp.c exact0_bound), before the nominal box's waiver: a robot heading into an
     * obstacle, a robot or a wall brakes clear of it where its reach allows. */
    bool exact_first_segment;
    /* Room at the end of the horizon (issue 13): the control point r(N) + v(N) T/2 of a
     * segment after the last step held in the arena and on the side of every obstacle box
     * that r(N) takes (same binary), so that from x(N) the robot can stop within one step
     * (u = -v(N)/T, |v| <= a_max T) along a straight path clear of the walls and obstacles:
     * the next plan's segment 0 is not trapped when the human does not end the mission as
     * predicted. In every model (continuous or not); not with stop_at_end (P1 = r(N)).
     * The planner sets it for one-step plans (planner.h terminal_room). */
    bool terminal_room;
    /* continuous, human_continuous off: the swept box of human_continuous on the first
     * human_first_steps steps only (l = 1..k: her body from h(l-1) to h(l)), the later
     * steps with her box at the instants; 0 = none. Segment 0 starts from the measured
     * state (waived when that is already heading into her box), so the step that keeps a
     * robot off her path is often segment 1, whose end is the next plan's start. */
    int human_first_steps;
} arm_milp_opts_t;

/* One instance to plan. */
typedef struct arm_milp_problem {
    const arm_scenario_t *scn;
    int n_robots;                            /* 1..ARM_MAX_ROBOTS */
    int horizon;                             /* N, 1..ARM_MAX_HORIZON */
    double x0[ARM_MAX_ROBOTS][4];            /* measured states */
    double human_xy[ARM_MAX_HORIZON + 1][2]; /* human position at plan steps 0..N */
    uint32_t robot_targets;                  /* targets the robots may take (mask) */
    double objective_constant;               /* e.g. -gamma_t * human collections */
    /* Optional guidance term (the rollout heuristic): goal_weight * |r_i(N) - goal_i|_1
     * for robots with has_goal[i]. */
    double goal_weight;
    bool has_goal[ARM_MAX_ROBOTS];
    double goal[ARM_MAX_ROBOTS][2];
    /* Robots that are not planned (TEAM_STATE robot_alive = 0: the firmware is silent and
     * the sim brakes the robot): robot i with frozen[i] keeps the trajectory frozen_x[i],
     * frozen_u[i] (steps 0..N, 0..N-1; frozen_x[i][0] must equal x0[i]) as data. It takes
     * no target, is no node of the network (its links do not exist, the cuts run over the
     * live robots and the human), and has no rows of its own (arena, obstacles, the
     * human's box, speed); the live robots keep clear of it (robot-pair rows, between the
     * samples too with continuous). */
    bool frozen[ARM_MAX_ROBOTS];
    double frozen_x[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4];
    double frozen_u[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
} arm_milp_problem_t;

/* Solve limits and search settings.
 *
 * Deterministic work (docs/PLANNER.md "Bounded deterministic mode"): a solve's work is
 * counted in row-iterations, simplex iterations x the model's rows (every LP: the repair
 * LP of arm_milp_set_incumbent, the root LP, the node LPs of the search) plus the
 * branching's tableau-row evaluations (Driebeck-Tomlin, each counted as
 * MILP_EVAL_WORK_PER_NZ x (rows + columns + nonzeros)). Every LP that arm_milp_solve or
 * arm_milp_set_incumbent start themselves gets the exact iteration limit of what is left
 * (glp_smcp.it_lim); the node LPs inside glp_intopt cannot be limited (GLPK 5.0's glp_iocp
 * has no iteration limit and its node solver sets only tm_lim), so the search is ended at
 * the first callback after the limit: it overshoots by at most one node LP (a warm-started
 * dual simplex from the parent's basis). The branching evaluations are bounded by the
 * work left before they start (the most fractional candidates first). */
typedef struct arm_milp_limits {
    bool deterministic;   /* work limits (iterations, nodes), never wall time */
    bool bounded;         /* the bounds described above (planner setting work_bound): the
                                work account and max_iterations per solve, our branching
                                with br_tech GLP_BR_DTH. false: the limits of before (the
                                root and repair LPs get it_lim = max_iterations, the search
                                ends when the problem's iteration count since its build
                                reaches it, GLPK's own branching) */
    double deadline_s;    /* wall-clock deadline (arm_milp_now_s scale); ignored when
                                deterministic; also checked between the branching's
                                tableau-row evaluations */
    int max_nodes;        /* deterministic: branch-and-bound nodes */
    int max_iterations;   /* deterministic: simplex iterations of one solve (root LP
                                included; branching evaluations counted as their work
                                divided by the rows) */
    double *work_left;    /* bounded, deterministic: a work account in row-iterations shared by
                                the solves that point at it (a planner step's); each
                                solve or repair LP is limited to what is left and takes
                                off what it spent (never below 0). NULL = max_iterations
                                alone */
    int stall_nodes;      /* stop when the incumbent has not improved for this many
                                nodes (0 = never); deterministic in both modes */
    double mip_gap;       /* relative gap tolerance */
    double abs_gap;       /* absolute gap tolerance (objective units) */
    int br_tech, bt_tech; /* GLPK GLP_BR_*, GLP_BT_* */
    bool clique_cuts, mir_cuts, gomory_cuts, cover_cuts;
    bool fp_heur;                      /* GLPK's feasibility pump */
    int verbosity;                     /* 0 silent; 1 GLPK errors; 2 GLPK progress */
    const volatile sig_atomic_t *stop; /* non-zero (a signal handler's flag): the branch
                                and bound ends at its next callback (glp_ios_terminate), an
                                LP not started yet gets 1 ms; NULL = never */
} arm_milp_limits_t;

/* Why a solve stopped (arm_milp_solution_t.stop). */
typedef enum arm_milp_stop {
    ARM_MILP_STOP_NONE = 0,   /* ended by itself: proven, infeasible, or the tree exhausted */
    ARM_MILP_STOP_WORK = 1,   /* deterministic: the work account or max_iterations, in an LP
                                 (its it_lim) or between nodes */
    ARM_MILP_STOP_NODES = 2,  /* deterministic: max_nodes */
    ARM_MILP_STOP_TIME = 3,   /* wall clock: deadline_s */
    ARM_MILP_STOP_STALL = 4,  /* stall_nodes without a better incumbent */
    ARM_MILP_STOP_GAP = 5,    /* abs_gap reached (counted as optimal) */
    ARM_MILP_STOP_SIGNAL = 6, /* lim->stop */
    ARM_MILP_STOP_LP = 7      /* the root LP failed (numerical trouble), not a limit */
} arm_milp_stop_t;

const char *arm_milp_stop_name(arm_milp_stop_t s);

typedef enum arm_milp_result {
    ARM_MILP_OPTIMAL = 0,     /* proven within mip_gap / abs_gap */
    ARM_MILP_FEASIBLE = 1,    /* incumbent, limit hit */
    ARM_MILP_NO_SOLUTION = 2, /* limit hit, no incumbent */
    ARM_MILP_INFEASIBLE = 3,  /* proven infeasible (in the model or by bounds) */
    ARM_MILP_CAPACITY = 4     /* the model did not fit the workspace (a bug of the capacity
                                formula, never a property of the instance): not solved */
} arm_milp_result_t;

/* Solution in plan form. */
typedef struct arm_milp_solution {
    arm_milp_result_t result;
    int horizon;
    double x[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4];
    double u[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
    int target_robot[ARM_MAX_TARGETS]; /* robot taking e, -1 */
    int target_step[ARM_MAX_TARGETS];  /* its step, -1 */
    double objective, best_bound, gap;
    int nodes, iterations; /* search nodes; simplex iterations of the problem since its
                              build (the repair LP included) */
    arm_milp_stop_t stop;  /* why it stopped */
    double work;           /* row-iterations this solve spent (the repair LP of the
                              incumbent counted at arm_milp_set_incumbent) */
    int branch_evals;      /* tableau rows evaluated by the branching */
    bool used_incumbent;   /* the supplied incumbent was accepted */
} arm_milp_solution_t;

typedef struct arm_milp arm_milp_t; /* opaque: GLPK problem, index maps, buffers */

/* Model size of the last build. */
typedef struct arm_milp_size {
    int rows, cols, binaries, nonzeros;
} arm_milp_size_t;

/* The workspace's capacities (rows, cols, nonzeros; binaries = cols). */
void arm_milp_get_capacity(const arm_milp_t *m, arm_milp_size_t *sz);

/* Allocate a workspace for n_robots robots on scenario scn, horizons up to max_horizon.
 * All buffers are sized here (no allocation later except GLPK's own). */
int arm_milp_create(arm_milp_t **out, const arm_scenario_t *scn, int n_robots, int max_horizon);
void arm_milp_destroy(arm_milp_t *m);

/* Build the model of pb (replacing the previous one). ARM_OK also when the bounds alone
 * prove the instance infeasible (then arm_milp_solve answers ARM_MILP_INFEASIBLE);
 * ARM_ERR_CAPACITY when a row, column, nonzero, disjunction or target buffer overflowed
 * (then arm_milp_solve answers ARM_MILP_CAPACITY: a capacity error, not infeasibility). */
int arm_milp_build(arm_milp_t *m, const arm_milp_problem_t *pb, const arm_milp_opts_t *o);

void arm_milp_get_size(const arm_milp_t *m, arm_milp_size_t *sz);

/* Turn a trajectory (x[i][0..N], u[i][0..N-1] of the last build's horizon, x[i][0] equal to
 * the problem's x0) into a full MILP point: binaries from the geometry (each box: the first
 * side that holds, else the least violated one; targets greedily in step order; links where
 * in range). When repair is set and the point violates a row, the binaries are fixed and an
 * LP finds the best continuous part for them. Returns true when the resulting point is
 * feasible for every row and bound (checked, tolerance 1e-7): then it is kept as the
 * incumbent for the next arm_milp_solve. */
bool arm_milp_set_incumbent(arm_milp_t *m, const double (*x)[ARM_MAX_HORIZON + 1][4],
                            const double (*u)[ARM_MAX_HORIZON][2], bool repair,
                            const arm_milp_limits_t *lim);

/* Solve the last build: root LP (dual simplex, glp_smcp.it_lim from the work left in
 * deterministic mode, tm_lim from the deadline otherwise), then branch and bound on that
 * basis with presolve off, the incumbent (if any) supplied at the first heuristic callback,
 * the limits of lim. bounded, with br_tech GLP_BR_DTH the branching is ours (the callback's
 * GLP_IBRANCH): the Driebeck-Tomlin rule, bounded by the work left (deterministic: at most
 * that many tableau-row evaluations, the most fractional candidates first) or by the
 * deadline (checked before each evaluation); unbounded, it picks what GLPK's own rule
 * picks. A bounded deterministic solve with no work left solves nothing (its incumbent or
 * NO_SOLUTION, stop WORK). Fills sol. Returns ARM_OK (see sol->result and sol->stop), or
 * ARM_ERR_STATE when nothing was built. */
int arm_milp_solve(arm_milp_t *m, const arm_milp_limits_t *lim, arm_milp_solution_t *sol);

/* Monotonic wall clock, seconds. */
double arm_milp_now_s(void);

#endif /* ARM_MILP_H */
