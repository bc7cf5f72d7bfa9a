/*
 * ARMCHAIR planner: the public API used by the LCM process (planner/main.c) and by the
 * sim's in-process batch runner. One step = Algorithm 1 on pi_hat (planner/prediction.h),
 * then the MPC-MIP of Section III-C with the robust sets of III-D (planner/milp.h, the
 * semantics of docs/PLANNER_MODEL.md), solved with GLPK within the step's budget.
 *
 * Lifecycle (OSQP-like):
 *   arm_planner_settings_t s; arm_planner_default_settings(&s);  ... edit s ...
 *   arm_planner_validate_settings(&s, err, sizeof err);          (create validates too)
 *   arm_planner_create(&p, scn, n_robots, airl, &s, err, sizeof err);
 *   for every TEAM_STATE: arm_planner_step(p, &team, &plan);
 *   arm_planner_reset(p) at a new mission (a new mission_id resets by itself);
 *   arm_planner_destroy(p)                                       (NULL-safe)
 *
 * Errors and status are apart: functions return ARM_OK or a negative arm_err_t
 * (core/arm_common.h) for misuse and resources; the outcome of a step is plan->status
 * (arm_plan_status_t, core/team.h), and arm_planner_step always fills a safe plan:
 *   ARM_PLAN_OPTIMAL          solved, proven within mip_gap (relative) or abs_gap;
 *   ARM_PLAN_FEASIBLE         a feasible MILP plan, the budget ran out before the proof;
 *   ARM_PLAN_FALLBACK_SHIFTED no MILP plan in time (or the MILP is infeasible): the previous
 *                             plan (the mission's last MILP or shifted plan) shifted to this
 *                             step, re-simulated from the measured state, still safe by the
 *                             fallback contract of PLANNER_MODEL (nominal boxes, between the
 *                             instants too with continuous, the human's box at step 1);
 *   ARM_PLAN_FALLBACK_BRAKE   otherwise: a braking plan to a stop within brake_horizon steps
 *                             (a small MILP keeping the robots clear where possible, never
 *                             deeper into an overlap the measured state already has, else
 *                             maximum deceleration per axis, kept inside the arena);
 *   ARM_PLAN_REJECTED_INPUT   the team state failed validation (wrong robot count, NaN,
 *                             a robot outside the arena, a bad human cell or target set):
 *                             a braking plan, or a horizon-0 hold when the state is not
 *                             even finite (x(0) finite: the robot's last accepted value, or
 *                             0, for a non-finite component); counted in
 *                             arm_planner_rejected_count;
 *   ARM_PLAN_DONE             the human is on the terminal cell: horizon 0, hold.
 *
 * Robots that are not alive (team->robot_alive[i] false: the firmware is silent and the
 * sim brakes the robot) are not planned: their trajectory is the brake from the measured
 * state, they take no target and relay nothing, and the live robots plan around them
 * (docs/PLANNER_MODEL.md "Robots that are not alive"). A caller must fill robot_alive.
 *
 * Open-loop mode (the open-loop MIP baseline): one solve at the first step of a mission;
 * afterwards the stored plan's remainder shifted to the current step (states, inputs,
 * prediction and allocation), and past its end a braking plan.
 *
 * Memory: create allocates everything (GLPK allocates its own problem objects per step);
 * a step allocates nothing else. Not thread-safe per planner; distinct planners may run
 * in distinct threads (GLPK 5 keeps its environment per thread).
 */
#ifndef ARM_PLANNER_H
#define ARM_PLANNER_H

#include <signal.h>

#include "core/arm_common.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "core/team.h"

/* Branching and backtracking of the branch and bound (GLPK's br_tech, bt_tech). */
typedef enum arm_planner_branch {
    ARM_BRANCH_FFV = 0, /* first fractional variable */
    ARM_BRANCH_LFV = 1, /* last fractional variable */
    ARM_BRANCH_MFV = 2, /* most fractional variable */
    ARM_BRANCH_DTH = 3, /* Driebeck-Tomlin heuristic (default; time checks between nodes) */
    ARM_BRANCH_PCH = 4  /* hybrid pseudocost (its initialisation has no time check) */
} arm_planner_branch_t;

typedef enum arm_planner_backtrack {
    ARM_BACKTRACK_DFS = 0, /* depth first (default) */
    ARM_BACKTRACK_BFS = 1, /* breadth first */
    ARM_BACKTRACK_BLB = 2, /* best local bound */
    ARM_BACKTRACK_BPH = 3  /* best projection */
} arm_planner_backtrack_t;

typedef enum arm_planner_connectivity {
    ARM_PLANNER_CONN_CUTS = 0,   /* exact: every cut of {robots, human} crossed by a link */
    ARM_PLANNER_CONN_DEGREE = 1, /* sufficient: corrected degree condition + a human link */
    /* the paper's (22)-(24) as printed: deg_i + deg_j >= n_a for every robot pair (robot-
     * robot links only) + at least one robot-human link. Equals DEGREE for 2 robots
     * (both force b_12 = 1); for n_a >= 3 it forces a complete robot graph. */
    ARM_PLANNER_CONN_DEGREE_PRINTED = 2
} arm_planner_connectivity_t;

/* Model presets (arm_planner_apply_model): the same switches set two ways. */
typedef enum arm_planner_model {
    /* ours (the default settings): the paper plus each addition below switched on */
    ARM_PLANNER_MODEL_OURS = 0,
    /* the paper as printed (docs/PLANNER_MODEL.md "The paper configuration"):
     * connectivity DEGREE_PRINTED, continuous off, sampled_retry off, shifted_fallback
     * off (no MILP plan: the braking plan), pred_skip_stays off, human_link_prev_step off */
    ARM_PLANNER_MODEL_PAPER = 1
} arm_planner_model_t;

typedef struct arm_planner_settings {
    /* Horizon and prediction */
    int horizon_max;        /* cap on N (1..ARM_MAX_HORIZON; also capped by the
                                 scenario's horizon_max). Default 30 */
    bool pred_unroll_loops; /* a loop of Algorithm 1: false = stop the prediction before
                                 the repeated state (default); true = follow the cycle to
                                 the cap */
    /* Budget and search */
    int time_limit_ms;      /* wall budget of a whole step (prediction, build, heuristics,
                                 solve), 1..60000. Default 300 */
    double mip_gap;         /* relative gap at which a plan counts as optimal (the objective
                                 is dominated by -gamma_t per target). Default 0.01 */
    double abs_gap;         /* absolute gap, objective units (gamma_u = 0.01 per m/s^2 of
                                 |u|_1). Default 0.01 */
    bool deterministic;     /* limits by work (nodes, simplex iterations), not wall time:
                                 the same input gives the same plan whatever the load.
                                 Default false */
    int stall_nodes;        /* stop the search when the incumbent has not improved for this
                                 many nodes (0 = never): the LP bound of the effort term is
                                 weak, so proving it is time wasted in real time (measured).
                                 Counted in nodes, so deterministic too. Default 40 */
    int det_max_nodes;      /* deterministic: branch-and-bound nodes per step. Default 400 */
    int det_max_iterations; /* deterministic: simplex iterations per step. Default 60000 */
    arm_planner_branch_t branching;         /* default ARM_BRANCH_DTH */
    arm_planner_backtrack_t backtracking;   /* default ARM_BACKTRACK_DFS */
    bool clique_cuts;                       /* default true */
    bool mir_cuts, gomory_cuts, cover_cuts; /* default false (slower here, measured) */
    bool fp_heur;                           /* GLPK's feasibility pump. Default false */
    /* Incumbents */
    bool warm_start;    /* previous plan shifted by one step, as the first incumbent
                                 (binaries derived from its geometry, repaired by an LP with
                                 the binaries fixed, checked before GLPK sees it). Default true */
    bool rollout;       /* constructive heuristic when no warm start is feasible:
                                 2-step MILPs with a pull towards the nearest free target,
                                 first move kept. Default true */
    int rollout_window; /* steps of each rollout MILP, 1..4. Default 2 */
    /* Formulation */
    arm_planner_connectivity_t connectivity; /* default ARM_PLANNER_CONN_CUTS (DEGREE beyond
                                 6 robots whatever this says) */
    double margin_m;           /* safety margin added to every avoidance box and taken off
                                 every link region, m, 0..0.2. Default 0.02 */
    double target_margin_m;    /* a robot must be this far inside a target cell, m,
                                 0..0.45. Default 0.05 (robust to half-open cell tests) */
    bool continuous;           /* keep the robots clear between the sampling instants too:
                                 over each step the path is a quadratic Bezier curve whose
                                 control points are held on the side of every obstacle and
                                 robot-pair box that the next sample takes, and inside the
                                 arena (PLANNER_MODEL "Between sampling instants"; beyond the
                                 paper). false = the paper's sampled constraints. Default true */
    bool pred_skip_stays;      /* Algorithm 1: at a self-loop of pi_hat's argmax (a stay
                                 that changes nothing), take the most likely action that
                                 changes the state (ARM_PRED_LOOP_SKIP_STAYS). Default true */
    bool sampled_retry;        /* when the continuous model finds no plan, solve the
                                 sampled model (the paper's) before falling back; such a plan
                                 has plan->sampled_only set and ARM_GUARANTEE_SAMPLES.
                                 Default true */
    bool human_link_prev_step; /* robot-human link of plan step l: robot at l, human at
                                 l - 1 (as the safety region P_i(k+1) uses the human at k;
                                 ours, default true). false = the paper's printed index:
                                 robot and human both at l (PLANNER_MODEL "Connectivity") */
    bool exactly_one_side;     /* box disjunctions: exactly one side binary. Default true */
    bool aggregate_targets;    /* target rows per (robot, step). Default true */
    /* Fallbacks and modes */
    int brake_horizon;     /* steps of a braking plan, 1..10. Default 3 */
    bool shifted_fallback; /* no MILP plan: first try the previous plan shifted (checked
                                 by the fallback contract) before braking. Default true;
                                 false = brake at once (the paper: "stop moving") */
    bool open_loop;        /* open-loop MIP baseline. Default false */
    int verbosity;         /* 0 silent, 1 GLPK errors, 2 GLPK progress. Default 0 */
    /* Interruption */
    const volatile sig_atomic_t *stop; /* when *stop != 0 (a signal handler's flag) every
                                 GLPK solve of the step ends at its next branch-and-bound
                                 callback and an LP not yet started gets 1 ms: the step
                                 returns soon with what it has (a fallback, most often).
                                 Borrowed; NULL (default) = never */
    /* Between the instants and the human (issue 13; plan->guarantee says what a plan got) */
    bool human_continuous;    /* with continuous: each step's path also clear of the box the
                                 predicted human's body sweeps over it (PLANNER_MODEL);
                                 plans ARM_GUARANTEE_CONTINUOUS. Default false: measured,
                                 it trades robot-human contacts for more retries, whose
                                 sampled plans hit obstacles (docs/PLANNER.md) */
    bool paths_retry;         /* when that model finds no plan, solve it without the human's
                                 swept boxes (her safety box at the instants only) before the
                                 next retry; such a plan is ARM_GUARANTEE_PATHS. Default
                                 true */
    bool first_step_retry;    /* then the model with the between-instant rows (arena,
                                 obstacles, robot pairs) on the first step only, the one the
                                 robots track until the next plan, before the sampled retry;
                                 such a plan is ARM_GUARANTEE_FIRST_STEP. Default false
                                 (measured: no fewer contacts, more disconnections) */
    bool sampled_check;       /* a sampled-retry plan is checked between the instants with
                                 the plan checker (arm_check_plan_opts: arena, obstacles,
                                 robot pairs along the paths): clear along every step, it is
                                 published as ARM_GUARANTEE_PATHS; along the first step only
                                 (the one the robots track until the next plan), as
                                 ARM_GUARANTEE_FIRST_STEP; else it is dropped, the first-step
                                 retry is tried (unless it ran already), then the fallbacks.
                                 So no plan safe only at the instants is published as a MILP
                                 plan. Default true (ours; irrelevant without sampled_retry) */
    bool exact_first_segment; /* with continuous: at step 0 a box side or wall that the
                                 measured position is on but P1 = r + v T/2 is not is kept by
                                 the exact braking condition on the velocity at step 1
                                 (milp.h exact_first_segment) instead of being waived.
                                 Default true */
    bool recover_check;       /* a FIRST_STEP plan (a sampled-retry plan clear along its
                                 first step only, or the first-step retry's) is published
                                 only when from its step-1 state every robot can still brake
                                 to rest clear of the arena's walls, the obstacles and the
                                 other robots (a braking path checked at 64 instants a step:
                                 the hardest and the planner's analytic brake, then a braking
                                 MILP that may turn, planner.c recover_clear); else the
                                 plan is dropped as if its check had failed (the first-step
                                 retry, then the fallbacks). Without it such a plan may leave
                                 the next plan's segment 0 trapped (docs/PLANNER.md).
                                 Default true (ours; the paper preset off) */
    bool terminal_room;       /* with continuous: a one-step plan (N = 1: the human is
                                 predicted at F next) ends with room to stop: r(1) + v(1) T/2
                                 in the arena and on the side of every obstacle that r(1)
                                 takes (milp.h terminal_room), so the next plan's segment 0
                                 is not trapped when she does not reach F as predicted
                                 (docs/PLANNER.md "The strict collisions that are left").
                                 Default true (ours; the paper preset off) */
    int human_first_steps;    /* with continuous and human_continuous off: the main model
                                 holds the paths of its first k steps clear of the box her
                                 body sweeps over each (milp.h human_first_steps; segment 0
                                 is waived where the measured state already heads into her
                                 box, so it is step 2 of a plan that keeps the robot off
                                 her path at the next plan's start); when that model has no
                                 plan, paths_retry solves it without. 0 = off. Default 0
                                 (measured: env2's robot-human contacts go, env1 gets
                                 fallbacks and brakes; docs/PLANNER.md) */
    bool human_step_check;    /* with continuous, human_continuous off and human_first_steps
                                 0: a main-model plan whose first step (the one the robots
                                 track until the next plan) brings a robot's body into the
                                 predicted human's body as she walks h(0) -> h(1) (sampled
                                 at 64 instants) is solved again with her swept box on that
                                 step (human_first_steps = 1: the hull rows, else the exact
                                 braking row of exact_first_segment); the retry's plan
                                 replaces it when its first step is clear of her, else the
                                 first plan stays (ARM_GUARANTEE_PATHS either way). Other
                                 steps are untouched. Default in planner.c (docs/PLANNER.md
                                 "A retry when the first step crosses her (session 6)") */
    /* Deterministic work bound (issue 13): simplex iterations times model rows, summed over
     * the step's main and retry solves (root LP, repair LP and branch-and-bound of each);
     * each solve gets at most what is left divided by its row count (at least 100, at
     * most det_max_iterations). A machine-independent proxy of the LP work (an iteration
     * costs about its rows' worth). 0 = off (det_max_iterations per solve as before).
     * Default 1e7 (session 6; 5e6 before: with work_bound it made 6 of 200 env1 missions
     * brake, docs/PLANNER.md "The work bound by default (session 6)"). */
    double det_max_work;
    /* Issue 13 item 3 (docs/PLANNER.md "Bounded deterministic mode (item 3, session 5)"):
     * det_max_work becomes one account for every solve of a step (main, retries, rollout
     * windows, the repair LPs; the braking MILP a reserve of a quarter), every LP the
     * planner starts stops at the exact iteration limit of what is left, and the branching
     * is ours (milp.h): bounded by the work left (deterministic) or by the deadline (wall
     * clock). Default true since session 6 (campaign rows equal to those without it on
     * 200 + 200 missions but 2 of env1, every step bounded; docs/PLANNER.md "The work
     * bound by default (session 6)"); false with det_max_work 5e6 is the session-5
     * planner (armchair-campaign / bench-planner --no-work-bound --det-max-work 5e6). */
    bool work_bound;
} arm_planner_settings_t;

void arm_planner_default_settings(arm_planner_settings_t *s);

/* Set the model switches of s to a preset (connectivity, continuous, sampled_retry,
 * shifted_fallback, pred_skip_stays, human_link_prev_step, sampled_check; paper: also
 * human_continuous, first_step_retry and recover_check off); every other field is kept.
 * ARM_OK, or ARM_ERR_RANGE for an unknown model. */
int arm_planner_apply_model(arm_planner_settings_t *s, arm_planner_model_t model);

/* "ours", "paper" ("?" outside the enum) / ARM_OK and *m, or ARM_ERR_INVALID. */
const char *arm_planner_model_name(arm_planner_model_t m);
int arm_planner_model_parse(const char *name, arm_planner_model_t *m);

/* The model switches by name, for ablations ("ours minus X", campaign --without X):
 *   continuous        the rows between the sampling instants (continuous; off also
 *                     turns sampled_retry off, which needs it)
 *   sampled-retry     the sampled-model retry (sampled_retry)
 *   shifted-fallback  the shifted previous plan as a fallback (shifted_fallback)
 *   cut-connectivity  on: CUTS; off: DEGREE (the corrected degree condition)
 *   self-loop-guard   Algorithm 1's self-loop guard (pred_skip_stays)
 *   human-link-prev   the human at l - 1 in the robot-human link (human_link_prev_step)
 *   sampled-check     a sampled-retry plan checked between the instants (sampled_check)
 * arm_planner_switch_set: ARM_OK, or ARM_ERR_INVALID for an unknown name.
 * arm_planner_switch_get: 1 on, 0 off, -1 unknown name. arm_planner_switch_name(i) for
 * i = 0.. lists them (NULL past the last). */
int arm_planner_switch_set(arm_planner_settings_t *s, const char *name, bool on);
int arm_planner_switch_get(const arm_planner_settings_t *s, const char *name);
const char *arm_planner_switch_name(int i);

/* The preset whose switches s has (ARM_OK and *m), or ARM_ERR_INVALID when it matches
 * neither (a custom mix, e.g. an ablation). */
int arm_planner_settings_model(const arm_planner_settings_t *s, arm_planner_model_t *m);

/* ARM_OK, or ARM_ERR_RANGE with a message naming the first bad field in err. */
int arm_planner_validate_settings(const arm_planner_settings_t *s, char *err, size_t errlen);

typedef struct arm_planner arm_planner_t; /* opaque */

/* Create a planner for scenario scn (copied) with n_robots robots (1..ARM_MAX_ROBOTS) and
 * the AIRL table airl (borrowed: it must outlive the planner; it must match the scenario's
 * target count and layout hash). s NULL means the defaults. Errors: ARM_ERR_INVALID (NULL,
 * robot count), ARM_ERR_RANGE (settings), ARM_ERR_MISMATCH (table), ARM_ERR_NOMEM; err
 * says which. *out is NULL on failure. */
int arm_planner_create(arm_planner_t **out, const arm_scenario_t *scn, int n_robots,
                       const arm_policy_table_t *airl, const arm_planner_settings_t *s, char *err,
                       size_t errlen);

/* Plan for one team state. Always fills *plan (see the statuses above). Returns ARM_OK, or
 * ARM_ERR_INVALID when p, team or plan is NULL (then nothing is written). */
int arm_planner_step(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan);

/* The recover_check of a plan (whatever the setting says): true when from plan's step-1
 * state x(1) every robot can still brake to rest clear of the arena's walls, the obstacles
 * and the other robots (team->robot_alive says which robots are planned; the others brake
 * as the sim brakes them); false when no braking path was found clear (a robot too fast
 * towards a box side, a wall or a robot to brake or turn in time), or on NULL arguments or
 * a plan of another team size. A plan of horizon 0 is recoverable (it has no x(1)). It
 * may solve a small braking MILP (within time_limit_ms, or the deterministic node cap). */
bool arm_planner_plan_recoverable(arm_planner_t *p, const arm_team_state_t *team,
                                  const arm_plan_t *plan);

/* Forget the previous plan and the open-loop plan: a new mission. */
void arm_planner_reset(arm_planner_t *p);

void arm_planner_destroy(arm_planner_t *p);

/* Team states rejected since create. */
int arm_planner_rejected_count(const arm_planner_t *p);

/* Reason of the last rejection ("" when none). */
const char *arm_planner_last_reject(const arm_planner_t *p);

/* Model size of the last MILP built (zeros when none). */
void arm_planner_last_model_size(const arm_planner_t *p, int *rows, int *cols, int *binaries);

/* Short name of a plan status ("optimal", "feasible", ...). */
const char *arm_plan_status_name(int status);

#endif /* ARM_PLANNER_H */
