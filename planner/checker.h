/*
 * Independent plan checker: verifies numerically that a plan satisfies the planning model of
 * docs/PLANNER_MODEL.md (the MILP of the paper's Section III-C with the robust sets of
 * III-D). It is written from that page only, shares no code with the MILP builder
 * (planner/milp.c) nor with core/geometry, and links neither GLPK nor any other planner
 * module: its geometry (octagons, boxes, cells) is its own. Used by the tests to judge the
 * plans that the real planner returns.
 *
 * Two entry points:
 *
 *   arm_check_plan         a MILP solution (status ARM_PLAN_OPTIMAL / ARM_PLAN_FEASIBLE):
 *                          every family below.
 *   arm_check_plan_safety  a fallback plan (FALLBACK_SHIFTED, FALLBACK_BRAKE,
 *                          REJECTED_INPUT, DONE), which is no MILP solution and need not
 *                          collect targets nor keep the network connected: only that the
 *                          robots move legally and hit nothing (see its comment).
 *
 * Conventions (PLANNER_MODEL.md): plan steps l = 0..N with N = plan->horizon; states
 * x[i][0..N], inputs u[i][0..N-1]; geometric constraints hold at the sampling instants
 * l = 1..N, and ARENA, OBSTACLE and ROBOT_ROBOT also between them (option continuous,
 * "Between sampling instants" below). The human position at step l is plan->human_pred[l] for l < n_pred, and the
 * last predicted position beyond. Every inequality and equality is checked with the absolute
 * tolerance ARM_CHECK_TOL (m, m/s, m/s^2); the objective with ARM_CHECK_OBJ_TOL, relative
 * ARM_CHECK_OBJ_RTOL, whichever is larger.
 *
 * Families, each counted apart in the report (ARM_CHECK_*):
 *
 *   STRUCTURE   horizon in 1..min(horizon_max, ARM_MAX_HORIZON); n_robots in
 *               1..ARM_MAX_ROBOTS and equal to the team state's; n_targets equal to the
 *               scenario's; n_pred in 1..ARM_MAX_HORIZON + 1; step, utime and mission_id
 *               equal to the team state's. When STRUCTURE fails nothing else is checked
 *               (array bounds would not be safe).
 *   FINITE      every x[i][0..N], u[i][0..N-1], human_pred[0..n_pred-1] and the objective
 *               are finite numbers. When FINITE fails the numeric families are skipped.
 *   PREDICTION  the human prediction is a path of Algorithm 1: human_pred_cell[0] is the
 *               team's human cell; each cell is a free grid cell (no obstacle); consecutive
 *               cells are equal or 4-neighbours; human_pred[l] is the centre of
 *               human_pred_cell[l]; the terminal F appears only as the last cell, and is the
 *               last cell unless pred_truncated; N = clamp(n_pred - 1, 1, horizon_max); a
 *               stay (h(l) == h(l+1)) followed later by a move must be a collect of a
 *               remaining target not yet collected (see "human collections" below).
 *   INITIAL     x[i][0] equals team->robot_x[i] (every component).
 *   DYNAMICS    x[i][l+1] = A x[i][l] + B u[i][l], l = 0..N-1 (A, B of the double
 *               integrator with T = sample_period_s).
 *   INPUT       |u_x|, |u_y| <= a_max, l = 0..N-1.
 *   VELOCITY    (v_x, v_y) at l = 1..N inside the octagon of radius v_max with vertices at
 *               k*45 deg: n_k . v <= v_max cos(22.5 deg) for the normals at 22.5 + k*45 deg.
 *   ARENA       s/2 <= r_x, r_y <= 7 - s/2 (s = robot_size_m), l = 1..N.
 *   OBSTACLE    the robot body is clear of every obstacle cell [c,c+1]x[r,r+1] (one of the
 *               four separating inequalities holds), l = 1..N.
 *   ROBOT_ROBOT |dx| >= s or |dy| >= s for every pair, l = 1..N.
 *               Between sampling instants (continuous): over step l (l = 0..N-1, t in
 *               [0, T]) robot i's centre is r(l) + v(l) t + u(l) t^2/2 (the plan's own
 *               x and u), and the three families above hold along it: ARENA exactly (the
 *               interior extreme of each axis' parabola), OBSTACLE and ROBOT_ROBOT at
 *               63 interior instants per step (an independent, numerical check of the
 *               path; the planner's linear condition is PLANNER_MODEL's control points).
 *               Step 0 starts from the measured state and is waived (PLANNER_MODEL): along
 *               an axis for ARENA when P0 = r(0) or P1 = r(0) + v(0) T/2 is outside
 *               [s/2, 7 - s/2] on it; for OBSTACLE (that robot, every cell) when some
 *               obstacle cell has no separating inequality that holds for both P0 and P1;
 *               for ROBOT_ROBOT (that pair) when none of |d| >= s holds for both
 *               P0_i - P0_j and P1_i - P1_j (each within ARM_CHECK_TOL).
 *   HUMAN_SAFETY at step l the robot centre is outside the open box centred at the human's
 *               position at step l-1 with half-widths hx/2 + 1 + s/2, hy/2 + 1 + s/2
 *               (hx, hy = human_size_x_m, human_size_y_m); touching is allowed, l = 1..N.
 *               Between sampling instants (human_between, MILP plans): over step l the
 *               human walks from h(l) to h(l+1) at constant speed, and at 63 interior
 *               instants the robot's centre is outside the open box of half-widths
 *               hx/2 + s/2, hy/2 + s/2 around her (no contact with her body); step 0 is
 *               waived for a robot when no side of the box swept by her body over step 0,
 *               grown by s/2, holds for both its P0 and P1.
 *   TARGET      the allocation is well formed and its implications hold: target_agent in
 *               ARM_AGENT_NONE..n_robots; an assigned target has target_step in 1..N; a
 *               robot's centre lies in the closed cell of the target at target_step; a
 *               target given to the human (agent n_robots) is collected by the prediction
 *               at that step (h(step-1) == h(step) == the target's cell, a collect, see
 *               below).
 *   REMAINING   only remaining targets (bit e of team->remaining) are assigned.
 *   ONCE        every target is taken at most once: no robot is assigned a target that the
 *               human's prediction collects, and every collection of the prediction is
 *               assigned to the human (the human's predicted collections are fixed and
 *               count, in the allocation and in the cost).
 *   CONNECTIVITY at every step l = 1..N the graph of the robots and the human is connected
 *               (breadth-first search), with robot-robot edges r_i(l) - r_j(l) in the
 *               octagon C (radius comm_radius_m, vertices at k*45 deg) and robot-human
 *               edges r_i(l) - h(l-1) in C ~ R_bar_h (each facet offset reduced by
 *               |n_x| (hx/2 + 1) + |n_y| (hy/2 + 1)). The amount reported is the smallest
 *               facet excess of a link that would join a cut-off vertex.
 *   OBJECTIVE   gamma_u * sum |u_x| + |u_y| - gamma_t * (number of assigned targets)
 *               equals plan->objective; the recomputed value is in the report either way.
 *
 * Human collections. The prediction carries cells, not actions, so the checker infers the
 * collects from the MDP: policy and transitions are deterministic functions of (cell,
 * remaining set) in Algorithm 1, so a stay that is NOT a collect of a remaining target
 * (a blocked move, a collect on nothing) repeats the same state forever: the path cannot
 * move again. Hence a stay h(l) == h(l+1) followed later by a move is a certain collect,
 * taken at step l + 1, of the target on that cell (which must be remaining and not yet
 * collected, else PREDICTION). A stay in the final run of equal cells of a truncated
 * prediction is ambiguous (a collect, or the loop that truncated it): it may be assigned to
 * the human or not, but not to a robot (ONCE), since the human may take it.
 *
 * Amounts: each violation's amount is in the family's units (m, m/s, m/s^2, objective
 * units; 1 for discrete facts). Messages name the family, the robot (1-based, as the
 * user-facing numbering of FORMATS.md), the step and the amount.
 *
 * Robots that are not alive (team->robot_alive[i] false; PLANNER_MODEL "Robots that are
 * not alive"): the planner does not steer them, so ARENA, OBSTACLE, VELOCITY and
 * HUMAN_SAFETY are checked for live robots only, ROBOT_ROBOT for pairs with at least one
 * live robot, CONNECTIVITY over the graph of the live robots and the human (a dead robot
 * relays nothing), and TARGET also fails when a target is allocated to a dead robot.
 * DYNAMICS, INPUT and INITIAL apply to every robot. A caller must fill robot_alive.
 *
 * Not checked (outside PLANNER_MODEL.md): the solver fields (best_bound, gap, nodes,
 * times), pred_truncated beyond the rules above, and the robust human safety box (grown by
 * a cell) between sampling instants (her body is, with continuous).
 *
 * arm_check_plan reads the plan's guarantee (core/team.h): CONTINUOUS checks both options,
 * PATHS continuous without human_between, FIRST_STEP continuous over the first step only, SAMPLES
 * or NONE (or sampled_only) neither.
 *
 * Nothing is allocated; the functions are reentrant (no globals).
 */
#ifndef ARM_CHECKER_H
#define ARM_CHECKER_H

#include "core/arm_common.h"
#include "core/scenario.h"
#include "core/team.h"

#define ARM_CHECK_TOL      1e-6 /* absolute tolerance of every (in)equality */
#define ARM_CHECK_OBJ_TOL  1e-6 /* absolute tolerance of the objective */
#define ARM_CHECK_OBJ_RTOL 1e-9 /* relative tolerance of the objective */
#define ARM_CHECK_MAX_MSGS 8    /* messages kept per report (the first ones) */
#define ARM_CHECK_MSG_LEN  256

typedef enum arm_check_family {
    ARM_CHECK_STRUCTURE = 0,
    ARM_CHECK_FINITE,
    ARM_CHECK_PREDICTION,
    ARM_CHECK_INITIAL,
    ARM_CHECK_DYNAMICS,
    ARM_CHECK_INPUT,
    ARM_CHECK_VELOCITY,
    ARM_CHECK_ARENA,
    ARM_CHECK_OBSTACLE,
    ARM_CHECK_ROBOT_ROBOT,
    ARM_CHECK_HUMAN_SAFETY,
    ARM_CHECK_TARGET,
    ARM_CHECK_REMAINING,
    ARM_CHECK_ONCE,
    ARM_CHECK_CONNECTIVITY,
    ARM_CHECK_OBJECTIVE,
    ARM_CHECK_N_FAMILIES
} arm_check_family_t;

/* What to check beyond the families that always apply. */
typedef struct arm_check_opts {
    bool continuous;      /* ARENA, OBSTACLE, ROBOT_ROBOT between the sampling instants too */
    bool human_between;   /* HUMAN_SAFETY against the predicted human's body between the
                           instants too (arm_check_plan_opts only) */
    int continuous_steps; /* both only over the first k steps (0 = every step) */
} arm_check_opts_t;

/* Defaults: continuous and human_between for a MILP plan (fallback false), sampled only
 * for a fallback plan (fallback true: the maximum-deceleration brake of last resort does
 * not promise it). */
void arm_check_default_opts(arm_check_opts_t *o, bool fallback);

typedef struct arm_check_report {
    int n_violations;                   /* all families together */
    int count[ARM_CHECK_N_FAMILIES];    /* violations per family */
    double worst[ARM_CHECK_N_FAMILIES]; /* largest amount per family (0 when none) */
    char first[ARM_CHECK_MSG_LEN];      /* first message, "" when none */
    int n_msgs;                         /* messages kept in msg, <= ARM_CHECK_MAX_MSGS */
    char msg[ARM_CHECK_MAX_MSGS][ARM_CHECK_MSG_LEN]; /* the first n_msgs messages */
    double objective_recomputed;                     /* NAN when not computed (STRUCTURE/FINITE) */
    /* Human collections inferred from the prediction (see above), per target: the plan
     * step at which the prediction collects it, or 0; human_maybe has bit e set when that
     * collect is the ambiguous one of a truncated prediction's final stay. Filled by
     * arm_check_plan only (zero otherwise). */
    int human_collect_step[ARM_MAX_TARGETS];
    uint32_t human_maybe;
} arm_check_report_t;

/* Check plan, a MILP solution, against every family above, for scenario scn and the team
 * state it answers, continuous included (the planner's default; a plan made with its
 * continuous setting off needs arm_check_plan_opts). rep (required) is filled whatever
 * the outcome. Returns ARM_OK when no violation was found, ARM_ERR_INVALID when at least
 * one was (see rep), ARM_ERR_INVALID as well with no report change when an argument is
 * NULL. */
int arm_check_plan(const arm_scenario_t *scn, const arm_team_state_t *team, const arm_plan_t *plan,
                   arm_check_report_t *rep);

/* The same with explicit options o (required). */
int arm_check_plan_opts(const arm_scenario_t *scn, const arm_team_state_t *team,
                        const arm_plan_t *plan, const arm_check_opts_t *o, arm_check_report_t *rep);

/* Check a fallback plan for safety only: STRUCTURE (horizon 0..ARM_MAX_HORIZON, n_robots,
 * n_targets in 0..ARM_MAX_TARGETS, step/utime/mission_id; n_pred is not used), FINITE (x, u), INITIAL (only the
 * team-state components that are finite: a REJECTED_INPUT plan may answer a state with
 * NaN), DYNAMICS, INPUT, VELOCITY, and collision freedom at l = 1..N: ARENA, OBSTACLE,
 * ROBOT_ROBOT, and HUMAN_SAFETY at step 1 only, against the box around the team's measured
 * human cell (the human is where it was measured at step 0; later steps depend on a
 * prediction that a fallback plan does not follow). "Not worse" where the measured state
 * already violates (PLANNER_MODEL "Fallback plans"): a pair that overlaps in the plan's
 * step 0 (L-inf distance d0 < s) is held to d0 instead of s in ROBOT_ROBOT, a robot inside
 * that safety box at step 0 (depth d0) may be at most d0 deep at step 1 in HUMAN_SAFETY. Between the sampling instants only with
 * arm_check_plan_safety_opts and continuous set (same rules as above, d0 for s for such a
 * pair). Targets, connectivity and the objective are not checked; objective_recomputed is
 * the input cost alone. Horizon 0 (a DONE hold) checks only the structure and the initial
 * state. Returns as arm_check_plan. */
int arm_check_plan_safety(const arm_scenario_t *scn, const arm_team_state_t *team,
                          const arm_plan_t *plan, arm_check_report_t *rep);

/* The same with explicit options o (required). */
int arm_check_plan_safety_opts(const arm_scenario_t *scn, const arm_team_state_t *team,
                               const arm_plan_t *plan, const arm_check_opts_t *o,
                               arm_check_report_t *rep);

/* Short lower-case name of a family ("dynamics", "human safety", ...); "?" outside. */
const char *arm_check_family_name(arm_check_family_t f);

/* ---- why a contact happened (issue 13: the causes of the strict collisions) ---------------- */

/* Partners of a contact, as the world's collision events name them (core/metrics.h):
 * 0..n_robots-1 a robot, n_robots the human, and these two. */
#define ARM_CHECK_PARTNER_OBSTACLE (-1)
#define ARM_CHECK_PARTNER_WALL     (-2)

typedef enum arm_contact_cause {
    /* (b) the plan's own first-step path (x(0), u(0) of the plan the robot tracks) makes
     * the contact: with the obstacle, the wall, the other robot's first-step path, or the
     * human walking from h(0) to her predicted h(1) (the plan's prediction) */
    ARM_CONTACT_PLAN = 0,
    /* (a) robot-human only: her cell at the next instant is not the predicted one and the
     * plan's path is clear of her predicted body: she walked into it */
    ARM_CONTACT_DEVIATION,
    /* neither: the plan's path is clear of the partner (and of her predicted body, she
     * walked as predicted), so the robot's actual path left its plan (tracking) */
    ARM_CONTACT_TRACKING,
    ARM_CONTACT_N_CAUSES
} arm_contact_cause_t;

typedef struct arm_contact_report {
    arm_contact_cause_t cause;
    bool human_followed;  /* her actual next cell is the predicted h(1) (robot-human only) */
    bool inside_at_start; /* robot-human only: the robot's centre at the step's start is
                           * inside the box her body sweeps over the step (her actual move)
                           * grown by the robot's half size: no first-step path avoids her
                           * if she makes that move at once */
    double depth;         /* the plan path's deepest overlap with the partner over the step
                           * (the predicted human for robot-human), m; <= 0 clear */
} arm_contact_report_t;

/* Classify a contact of robot `robot` with `partner` during the step that `plan` answers
 * (team: its team state; human_next: her actual cell at the next instant). The plan's
 * first step is sampled at 65 instants of [0, T] (both instants included) with the
 * world's rule (core/metrics.h): a contact is a centre strictly inside the partner's body
 * grown by the robot's half size, less tol_m; the wall, a centre out of [s/2, 7 - s/2]^2
 * by more than tol_m; the human walks from h(0) to h(1) at constant speed. A plan of
 * horizon 0 (a hold) is a robot standing still. Returns ARM_OK, or ARM_ERR_INVALID for a
 * NULL argument or a robot / partner out of range (rep unchanged). */
int arm_check_contact(const arm_scenario_t *scn, const arm_team_state_t *team,
                      const arm_plan_t *plan, arm_cell_t human_next, int robot, int partner,
                      double tol_m, arm_contact_report_t *rep);

/* "plan", "deviation", "tracking"; "?" outside. */
const char *arm_contact_cause_name(arm_contact_cause_t c);

#endif /* ARM_CHECKER_H */
