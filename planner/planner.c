/* ARMCHAIR planner: prediction, MILP, incumbents, fallbacks (see planner.h). */
#include "planner/planner.h"

#include <glpk.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/dynamics.h"
#include "core/geometry.h"
#include "core/mdp.h"
#include "planner/checker.h"
#include "planner/milp.h"
#include "planner/prediction.h"

#define SMALL_HORIZON       10  /* the workspace of rollout and braking MILPs */
#define ROLLOUT_GOAL_WEIGHT 0.2 /* objective units per m of L1 distance to the goal */
#define ROLLOUT_MAX_NODES   200
#define ROLLOUT_BACKTRACKS  4 /* dead ends: retries from an earlier step, longer window */
#define ROLLOUT_MAX_WINDOW  6
#define BRAKE_MAX_NODES     200
#define BRAKE_WORK_SHARE    0.25 /* work_bound: the braking MILP's reserve, of det_max_work */
#define RECOVER_MAX_FOLLOW  4    /* recover_clear: the plan followed up to step 4, then a brake */

struct arm_planner {
    arm_scenario_t scn;
    arm_mdp_env_t env;
    const arm_policy_table_t *airl;
    int n_robots;
    int h_cap;
    arm_planner_settings_t set;
    double work_left; /* deterministic: row-iterations left in this step (det_max_work) */
    arm_milp_opts_t opts;
    arm_milp_t *milp, *small;
    arm_milp_problem_t pb, spb;
    arm_milp_solution_t sol, ssol;
    arm_milp_solution_t sol_keep; /* human_step_check: the main solution while it retries */
    arm_prediction_t pred;
    /* previous plan (warm start, shifted fallback) */
    bool has_prev;
    arm_plan_t prev;
    /* open loop */
    bool ol_have;
    arm_plan_t ol;
    /* a sampled-retry plan under its between-instant check (sampled_check) */
    arm_plan_t scratch;
    /* recover_check: the last first-step plan of this step that failed it (used instead of
     * a braking fallback, never instead of a shifted one) */
    bool has_reserve;
    arm_plan_t reserve;
    bool mission_known;
    int64_t mission_id;
    int rejected;
    char reject_msg[ARM_ERRMSG_LEN];
    /* last accepted team state of this mission (the hold plan of a non-finite one) */
    bool has_last;
    double last_x[ARM_MAX_ROBOTS][4];
    arm_milp_size_t last_size;
    /* robots planned at this step (TEAM_STATE robot_alive); the others are frozen */
    bool alive[ARM_MAX_ROBOTS];
    /* rollout scratch */
    double rx[ARM_MAX_ROBOTS][ARM_MAX_HORIZON + 1][4];
    double ru[ARM_MAX_ROBOTS][ARM_MAX_HORIZON][2];
};

static void set_err(char *err, size_t errlen, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "%s", msg);
}

void arm_planner_default_settings(arm_planner_settings_t *s) {
    memset(s, 0, sizeof *s);
    s->horizon_max = ARM_MAX_HORIZON > 30 ? 30 : ARM_MAX_HORIZON;
    s->pred_unroll_loops = false;
    s->time_limit_ms = 300;
    s->mip_gap = 0.01;
    s->abs_gap = 0.01;
    s->deterministic = false;
    s->stall_nodes = 40;
    s->det_max_nodes = 400;
    s->det_max_iterations = 60000;
    s->branching = ARM_BRANCH_DTH;
    s->backtracking = ARM_BACKTRACK_DFS;
    s->clique_cuts = true;
    s->warm_start = true;
    s->rollout = true;
    s->rollout_window = 2;
    s->connectivity = ARM_PLANNER_CONN_CUTS;
    s->margin_m = 0.02;
    s->target_margin_m = 0.05;
    s->continuous = true;
    s->terminal_room = true;
    s->human_first_steps = 0;
    s->human_step_check = true;
    s->sampled_retry = true;
    s->pred_skip_stays = true;
    s->exactly_one_side = true;
    s->aggregate_targets = true;
    s->human_link_prev_step = true;
    s->brake_horizon = 3;
    s->shifted_fallback = true;
    s->open_loop = false;
    s->verbosity = 0;
    s->human_continuous = false;
    s->paths_retry = true;
    s->first_step_retry = false;
    s->sampled_check = true;
    s->exact_first_segment = true;
    s->recover_check = true;
    s->det_max_work = 1e7; /* docs/PLANNER.md "The work bound by default (session 6)" */
    s->work_bound = true;
}

int arm_planner_validate_settings(const arm_planner_settings_t *s, char *err, size_t errlen) {
    char buf[160];
    if (s == NULL) {
        set_err(err, errlen, "settings: NULL");
        return ARM_ERR_INVALID;
    }
#define BAD(...)                                \
    do {                                        \
        snprintf(buf, sizeof buf, __VA_ARGS__); \
        set_err(err, errlen, buf);              \
        return ARM_ERR_RANGE;                   \
    } while (0)
    if (s->horizon_max < 1 || s->horizon_max > ARM_MAX_HORIZON)
        BAD("horizon_max = %d: must be in 1..%d", s->horizon_max, ARM_MAX_HORIZON);
    if (s->time_limit_ms < 1 || s->time_limit_ms > 60000)
        BAD("time_limit_ms = %d: must be in 1..60000", s->time_limit_ms);
    if (!(s->mip_gap >= 0 && s->mip_gap <= 1)) BAD("mip_gap = %g: must be in [0, 1]", s->mip_gap);
    if (!(s->abs_gap >= 0 && s->abs_gap <= 100))
        BAD("abs_gap = %g: must be in [0, 100]", s->abs_gap);
    if (s->stall_nodes < 0) BAD("stall_nodes = %d: must be >= 0", s->stall_nodes);
    if (s->det_max_nodes < 1) BAD("det_max_nodes = %d: must be >= 1", s->det_max_nodes);
    if (s->det_max_iterations < 100)
        BAD("det_max_iterations = %d: must be >= 100", s->det_max_iterations);
    if (!(s->det_max_work >= 0 && s->det_max_work <= 1e12))
        BAD("det_max_work = %g: must be in [0, 1e12] (0 = off)", s->det_max_work);
    if ((int)s->branching < 0 || s->branching > ARM_BRANCH_PCH)
        BAD("branching = %d: must be an arm_planner_branch_t", (int)s->branching);
    if ((int)s->backtracking < 0 || s->backtracking > ARM_BACKTRACK_BPH)
        BAD("backtracking = %d: must be an arm_planner_backtrack_t", (int)s->backtracking);
    if (s->rollout_window < 1 || s->rollout_window > 4)
        BAD("rollout_window = %d: must be in 1..4", s->rollout_window);
    if ((int)s->connectivity < 0 || s->connectivity > ARM_PLANNER_CONN_DEGREE_PRINTED)
        BAD("connectivity = %d: must be an arm_planner_connectivity_t", (int)s->connectivity);
    if (!(s->margin_m >= 0 && s->margin_m <= 0.2))
        BAD("margin_m = %g: must be in [0, 0.2]", s->margin_m);
    if (!(s->target_margin_m >= 0 && s->target_margin_m <= 0.45))
        BAD("target_margin_m = %g: must be in [0, 0.45]", s->target_margin_m);
    if (s->human_first_steps < 0 || s->human_first_steps > ARM_MAX_HORIZON)
        BAD("human_first_steps = %d: must be in 0..%d", s->human_first_steps, ARM_MAX_HORIZON);
    if (s->brake_horizon < 1 || s->brake_horizon > SMALL_HORIZON)
        BAD("brake_horizon = %d: must be in 1..%d", s->brake_horizon, SMALL_HORIZON);
    if (s->verbosity < 0 || s->verbosity > 2) BAD("verbosity = %d: must be in 0..2", s->verbosity);
    if (s->pred_unroll_loops && s->pred_skip_stays)
        BAD("pred_unroll_loops and pred_skip_stays: at most one loop rule of Algorithm 1");
#undef BAD
    set_err(err, errlen, "");
    return ARM_OK;
}

/* ---- model presets and named switches ------------------------------------------------ */

int arm_planner_apply_model(arm_planner_settings_t *s, arm_planner_model_t model) {
    if (s == NULL) return ARM_ERR_INVALID;
    bool ours = model == ARM_PLANNER_MODEL_OURS;
    if (!ours && model != ARM_PLANNER_MODEL_PAPER) return ARM_ERR_RANGE;
    s->connectivity = ours ? ARM_PLANNER_CONN_CUTS : ARM_PLANNER_CONN_DEGREE_PRINTED;
    s->continuous = ours;
    s->sampled_retry = ours;
    s->shifted_fallback = ours;
    s->pred_skip_stays = ours;
    s->human_link_prev_step = ours;
    s->sampled_check = ours;
    if (!ours) {
        s->pred_unroll_loops = false;
        s->human_continuous = false; /* ours' extras: off in the model as printed */
        s->first_step_retry = false;
        s->recover_check = false;
        s->terminal_room = false;
        s->human_first_steps = 0;
        s->human_step_check = false;
    }
    return ARM_OK;
}

static const char *const k_model_names[] = { "ours", "paper" };

const char *arm_planner_model_name(arm_planner_model_t m) {
    return (int)m >= 0 && m <= ARM_PLANNER_MODEL_PAPER ? k_model_names[m] : "?";
}

int arm_planner_model_parse(const char *name, arm_planner_model_t *m) {
    if (name == NULL || m == NULL) return ARM_ERR_INVALID;
    for (int i = 0; i <= ARM_PLANNER_MODEL_PAPER; i++)
        if (strcmp(name, k_model_names[i]) == 0) {
            *m = (arm_planner_model_t)i;
            return ARM_OK;
        }
    return ARM_ERR_INVALID;
}

static const char *const k_switch_names[] = { "continuous",       "sampled-retry",
                                              "shifted-fallback", "cut-connectivity",
                                              "self-loop-guard",  "human-link-prev",
                                              "sampled-check" };
#define N_SWITCHES ((int)(sizeof k_switch_names / sizeof k_switch_names[0]))

const char *arm_planner_switch_name(int i) {
    return i >= 0 && i < N_SWITCHES ? k_switch_names[i] : NULL;
}

static int switch_index(const char *name) {
    for (int i = 0; name != NULL && i < N_SWITCHES; i++)
        if (strcmp(name, k_switch_names[i]) == 0) return i;
    return -1;
}

int arm_planner_switch_set(arm_planner_settings_t *s, const char *name, bool on) {
    int i = switch_index(name);
    if (s == NULL || i < 0) return ARM_ERR_INVALID;
    switch (i) {
    case 0:
        s->continuous = on;
        if (!on) s->sampled_retry = false;
        break;
    case 1: s->sampled_retry = on; break;
    case 2: s->shifted_fallback = on; break;
    case 3: s->connectivity = on ? ARM_PLANNER_CONN_CUTS : ARM_PLANNER_CONN_DEGREE; break;
    case 4: s->pred_skip_stays = on; break;
    case 5: s->human_link_prev_step = on; break;
    default: s->sampled_check = on; break;
    }
    return ARM_OK;
}

int arm_planner_switch_get(const arm_planner_settings_t *s, const char *name) {
    int i = switch_index(name);
    if (s == NULL || i < 0) return -1;
    switch (i) {
    case 0: return s->continuous;
    case 1: return s->sampled_retry;
    case 2: return s->shifted_fallback;
    case 3: return s->connectivity == ARM_PLANNER_CONN_CUTS;
    case 4: return s->pred_skip_stays;
    case 5: return s->human_link_prev_step;
    default: return s->sampled_check;
    }
}

int arm_planner_settings_model(const arm_planner_settings_t *s, arm_planner_model_t *m) {
    if (s == NULL || m == NULL) return ARM_ERR_INVALID;
    for (int k = 0; k <= ARM_PLANNER_MODEL_PAPER; k++) {
        arm_planner_settings_t t = *s;
        arm_planner_apply_model(&t, (arm_planner_model_t)k);
        if (t.connectivity == s->connectivity && t.continuous == s->continuous &&
            t.sampled_retry == s->sampled_retry && t.shifted_fallback == s->shifted_fallback &&
            t.pred_skip_stays == s->pred_skip_stays &&
            t.human_link_prev_step == s->human_link_prev_step &&
            t.sampled_check == s->sampled_check && t.pred_unroll_loops == s->pred_unroll_loops) {
            *m = (arm_planner_model_t)k;
            return ARM_OK;
        }
    }
    return ARM_ERR_INVALID;
}

const char *arm_plan_status_name(int status) {
    static const char *names[] = { "optimal",        "feasible",       "fallback-shifted",
                                   "fallback-brake", "rejected-input", "done" };
    return status >= 0 && status <= ARM_PLAN_DONE ? names[status] : "?";
}

int arm_planner_create(arm_planner_t **out, const arm_scenario_t *scn, int n_robots,
                       const arm_policy_table_t *airl, const arm_planner_settings_t *s, char *err,
                       size_t errlen) {
    char buf[ARM_ERRMSG_LEN];
    if (out == NULL) {
        set_err(err, errlen, "planner: out is NULL");
        return ARM_ERR_INVALID;
    }
    *out = NULL;
    if (scn == NULL || airl == NULL) {
        set_err(err, errlen, "planner: scenario or table is NULL");
        return ARM_ERR_INVALID;
    }
    if (n_robots < 1 || n_robots > ARM_MAX_ROBOTS) {
        snprintf(buf, sizeof buf, "planner: %d robots: must be in 1..%d", n_robots, ARM_MAX_ROBOTS);
        set_err(err, errlen, buf);
        return ARM_ERR_INVALID;
    }
    arm_planner_settings_t def;
    if (s == NULL) {
        arm_planner_default_settings(&def);
        s = &def;
    }
    int rc = arm_planner_validate_settings(s, err, errlen);
    if (rc != ARM_OK) return rc;
    if (airl->n_targets != scn->n_targets || airl->probs == NULL) {
        snprintf(buf, sizeof buf, "planner: table has %d targets, scenario %s has %d",
                 airl->n_targets, scn->name, scn->n_targets);
        set_err(err, errlen, buf);
        return ARM_ERR_MISMATCH;
    }
    if (airl->layout_hash != 0 && airl->layout_hash != arm_scenario_layout_hash(scn)) {
        snprintf(buf, sizeof buf, "planner: table is for scenario %s (hash %016llx), not %s",
                 airl->scenario_name, (unsigned long long)airl->layout_hash, scn->name);
        set_err(err, errlen, buf);
        return ARM_ERR_MISMATCH;
    }
    arm_planner_t *p = calloc(1, sizeof *p);
    if (p == NULL) {
        set_err(err, errlen, "planner: out of memory");
        return ARM_ERR_NOMEM;
    }
    p->scn = *scn;
    p->airl = airl;
    p->n_robots = n_robots;
    p->set = *s;
    arm_mdp_env_from_scenario(&p->env, &p->scn);
    p->h_cap = s->horizon_max;
    if (scn->params.horizon_max >= 1 && scn->params.horizon_max < p->h_cap)
        p->h_cap = scn->params.horizon_max;
    p->opts.connectivity = s->connectivity == ARM_PLANNER_CONN_DEGREE ? ARM_CONN_DEGREE
                           : s->connectivity == ARM_PLANNER_CONN_DEGREE_PRINTED
                               ? ARM_CONN_DEGREE_PRINTED
                               : ARM_CONN_CUTS;
    p->opts.human_link_same_step = !s->human_link_prev_step;
    p->opts.margin_m = s->margin_m;
    p->opts.target_margin_m = s->target_margin_m;
    p->opts.exactly_one_side = s->exactly_one_side;
    p->opts.continuous = s->continuous;
    p->opts.strict_first_segment = false;
    p->opts.human_box_first_step_only = false;
    p->opts.human_continuous = s->continuous && s->human_continuous;
    p->opts.continuous_steps = 0;
    p->opts.exact_first_segment = s->continuous && s->exact_first_segment;
    p->opts.terminal_room = false; /* per step (arm_planner_step) */
    p->opts.human_first_steps = s->continuous && !s->human_continuous ? s->human_first_steps : 0;
    p->opts.soft_overlap = false;
    p->opts.aggregate_targets = s->aggregate_targets;
    p->opts.with_targets = true;
    p->opts.with_connectivity = true;
    p->opts.stop_at_end = false;
    rc = arm_milp_create(&p->milp, &p->scn, n_robots, p->h_cap);
    if (rc == ARM_OK) rc = arm_milp_create(&p->small, &p->scn, n_robots, SMALL_HORIZON);
    if (rc != ARM_OK) {
        set_err(err, errlen, "planner: cannot allocate the MILP workspace");
        arm_planner_destroy(p);
        return rc;
    }
    *out = p;
    set_err(err, errlen, "");
    return ARM_OK;
}

void arm_planner_destroy(arm_planner_t *p) {
    if (p == NULL) return;
    arm_milp_destroy(p->milp);
    arm_milp_destroy(p->small);
    free(p);
}

void arm_planner_reset(arm_planner_t *p) {
    if (p == NULL) return;
    p->has_prev = false;
    p->ol_have = false;
    p->mission_known = false;
    p->has_last = false;
}

int arm_planner_rejected_count(const arm_planner_t *p) {
    return p ? p->rejected : 0;
}

const char *arm_planner_last_reject(const arm_planner_t *p) {
    return p ? p->reject_msg : "";
}

void arm_planner_last_model_size(const arm_planner_t *p, int *rows, int *cols, int *binaries) {
    if (rows) *rows = p ? p->last_size.rows : 0;
    if (cols) *cols = p ? p->last_size.cols : 0;
    if (binaries) *binaries = p ? p->last_size.binaries : 0;
}

/* ---- helpers ----------------------------------------------------------------------- */

/* Deterministic work bound: the iteration cap of the next solve of m from what is left of
 * the step's det_max_work, and the work a solve spent. With work_bound the account is the
 * MILP's (limits_from sets lim->work_left): these two do nothing. */
static void work_cap(const arm_planner_t *p, const arm_milp_t *m, arm_milp_limits_t *lim) {
    if (!p->set.deterministic || p->set.det_max_work <= 0 || p->set.work_bound) return;
    arm_milp_size_t sz;
    arm_milp_get_size(m, &sz);
    double it = p->work_left / (sz.rows > 0 ? sz.rows : 1);
    if (it < 100) it = 100;
    if (it < lim->max_iterations) lim->max_iterations = (int)it;
}

static void work_spend(arm_planner_t *p, const arm_milp_t *m, const arm_milp_solution_t *s) {
    if (p->set.work_bound) return;
    arm_milp_size_t sz;
    arm_milp_get_size(m, &sz);
    p->work_left -= (double)s->iterations * (sz.rows > 0 ? sz.rows : 1);
    if (p->work_left < 0) p->work_left = 0;
}

/* work_bound: every solve and repair LP of a step in deterministic mode (main, retries,
 * rollout windows) draws on the step's account p->work_left (milp.h
 * arm_milp_limits_t.work_left); the braking MILP on a reserve of its own (plan_brake). */
static void limits_from(arm_planner_t *p, double deadline, int max_nodes, arm_milp_limits_t *lim) {
    static const int br[] = { GLP_BR_FFV, GLP_BR_LFV, GLP_BR_MFV, GLP_BR_DTH, GLP_BR_PCH };
    static const int bt[] = { GLP_BT_DFS, GLP_BT_BFS, GLP_BT_BLB, GLP_BT_BPH };
    const arm_planner_settings_t *s = &p->set;
    memset(lim, 0, sizeof *lim);
    lim->deterministic = s->deterministic;
    lim->bounded = s->work_bound;
    lim->work_left =
        s->work_bound && s->deterministic && s->det_max_work > 0 ? &p->work_left : NULL;
    lim->deadline_s = deadline;
    lim->max_nodes = max_nodes;
    lim->max_iterations = s->det_max_iterations;
    lim->stall_nodes = s->stall_nodes;
    lim->mip_gap = s->mip_gap;
    lim->abs_gap = s->abs_gap;
    lim->br_tech = br[s->branching];
    lim->bt_tech = bt[s->backtracking];
    lim->clique_cuts = s->clique_cuts;
    lim->mir_cuts = s->mir_cuts;
    lim->gomory_cuts = s->gomory_cuts;
    lim->cover_cuts = s->cover_cuts;
    lim->fp_heur = s->fp_heur;
    lim->verbosity = s->verbosity;
    lim->stop = s->stop;
    if (s->stop && *s->stop) { /* interrupted: every later solve of the step gets no time */
        lim->deterministic = false;
        lim->work_left = NULL;
        lim->deadline_s = arm_milp_now_s();
    }
}

/* One step of the double integrator (core/dynamics.h). */
static void integrate(const double x[4], const double u[2], double T, double out[4]) {
    arm_dyn_step(x, u, T, out);
}

/* Braking input of one step, per axis: to rest at the end of the step (u = -v/T), harder
 * when the robot would otherwise cross the arena's wall on the way (the path's extreme
 * r - v^2 / 2u kept inside the arena centre box), at most a_max. */
static void brake_input(const arm_planner_t *p, const double x[4], double u[2]) {
    double T = p->scn.params.sample_period_s, a_max = p->scn.params.a_max_mps2;
    arm_box_t arena = arm_geom_arena_centre_box(&p->scn.params);
    for (int a = 0; a < 2; a++) {
        double r = x[2 * a], v = x[2 * a + 1];
        double want = -v / T;
        double room =
            v > 0 ? (a == 0 ? arena.xmax : arena.ymax) - r : r - (a == 0 ? arena.xmin : arena.ymin);
        if (v != 0.0 && fabs(v) * T / 2 > room) {
            double need = room > 0 ? v * v / (2 * room) : INFINITY; /* |u| keeping it inside */
            if (need > fabs(want)) want = v > 0 ? -need : need;
        }
        u[a] = want > a_max ? a_max : want < -a_max ? -a_max : want;
    }
}

/* A robot that is not alive (its firmware silent: the sim brakes it) is not planned: its
 * trajectory in every MILP of the step is the braking one from b->x0, as data (milp.h
 * frozen), and the live robots plan around it. */
static void freeze_dead(const arm_planner_t *p, arm_milp_problem_t *b) {
    double T = p->scn.params.sample_period_s;
    for (int i = 0; i < p->n_robots; i++) {
        b->frozen[i] = !p->alive[i];
        if (p->alive[i]) continue;
        memcpy(b->frozen_x[i][0], b->x0[i], sizeof b->frozen_x[i][0]);
        for (int l = 0; l < b->horizon; l++) {
            brake_input(p, b->frozen_x[i][l], b->frozen_u[i][l]);
            integrate(b->frozen_x[i][l], b->frozen_u[i][l], T, b->frozen_x[i][l + 1]);
        }
    }
}

static void plan_header(const arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan) {
    memset(plan, 0, sizeof *plan);
    plan->utime = team->utime;
    plan->mission_id = team->mission_id;
    plan->step = team->step;
    plan->n_robots = p->n_robots;
    plan->n_targets = p->scn.n_targets;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        plan->target_agent[e] = ARM_AGENT_NONE;
        plan->target_step[e] = -1;
    }
    plan->best_bound = NAN;
    plan->gap = NAN;
}

static void plan_set_prediction(const arm_planner_t *p, arm_plan_t *plan) {
    const arm_prediction_t *pr = &p->pred;
    plan->n_pred = pr->n + 1;
    for (int l = 0; l <= pr->n; l++) {
        plan->human_pred[l][0] = pr->xy[l][0];
        plan->human_pred[l][1] = pr->xy[l][1];
        plan->human_pred_cell[l] = pr->cell[l];
    }
    plan->pred_truncated = pr->truncated;
}

/* Cost of a plan from its inputs and allocation (PLANNER_MODEL "Cost"). */
static double plan_objective(const arm_planner_t *p, const arm_plan_t *plan) {
    double effort = 0.0;
    for (int i = 0; i < plan->n_robots; i++)
        for (int l = 0; l < plan->horizon; l++)
            effort += fabs(plan->u[i][l][0]) + fabs(plan->u[i][l][1]);
    int taken = 0;
    for (int e = 0; e < plan->n_targets; e++) taken += plan->target_agent[e] != ARM_AGENT_NONE;
    return p->scn.params.gamma_u * effort - p->scn.params.gamma_t * taken;
}

/* Maximum-deceleration braking for h steps from the team's states. */
static void plan_analytic_brake(const arm_planner_t *p, const double x0[][4], int h,
                                arm_plan_t *plan) {
    double T = p->scn.params.sample_period_s;
    plan->horizon = h;
    for (int i = 0; i < p->n_robots; i++) {
        memcpy(plan->x[i][0], x0[i], sizeof plan->x[i][0]);
        for (int l = 0; l < h; l++) {
            brake_input(p, plan->x[i][l], plan->u[i][l]);
            integrate(plan->x[i][l], plan->u[i][l], T, plan->x[i][l + 1]);
        }
    }
}

/* Braking plan: a small MILP (stop at the end, clear of obstacles, robots and the human's
 * box around its measured position, between the samples too when continuous is set; a
 * robot pair or a robot and the human's box already overlapping in the team state are
 * separated where possible and never brought deeper, milp.h soft_overlap), else maximum
 * deceleration. */
/* What the MILP models of the planner's current options promise between the instants;
 * fallback: the fallback models (the human's box at step 1 only). */
static arm_plan_guarantee_t model_guarantee(const arm_planner_t *p, bool fallback) {
    if (!p->opts.continuous) return ARM_GUARANTEE_SAMPLES;
    return p->opts.human_continuous && !fallback ? ARM_GUARANTEE_CONTINUOUS : ARM_GUARANTEE_PATHS;
}

/* The braking MILP's problem in p->spb (horizon brake_horizon, the human at (hx, hy) at every
 * step, dead robots frozen) and its options: no targets, no connectivity, stop at the end.
 * The caller sets b->x0 and the options that differ. */
static arm_milp_problem_t *brake_problem(arm_planner_t *p, double hx, double hy,
                                         arm_milp_opts_t *o) {
    arm_milp_problem_t *b = &p->spb;
    memset(b, 0, sizeof *b);
    b->scn = &p->scn;
    b->n_robots = p->n_robots;
    b->horizon = p->set.brake_horizon;
    for (int l = 0; l <= b->horizon; l++) {
        b->human_xy[l][0] = hx;
        b->human_xy[l][1] = hy;
    }
    *o = p->opts;
    o->with_targets = false;
    o->with_connectivity = false;
    o->stop_at_end = true;
    return b;
}

static void plan_brake(arm_planner_t *p, const arm_team_state_t *team, double deadline,
                       arm_plan_t *plan) {
    int h = p->set.brake_horizon;
    arm_milp_opts_t o;
    arm_milp_problem_t *b =
        brake_problem(p, arm_cell_x_m(team->human_cell), arm_cell_y_m(team->human_cell), &o);
    memcpy(b->x0, team->robot_x, sizeof b->x0);
    freeze_dead(p, b);
    o.soft_overlap = true;
    arm_milp_limits_t lim;
    limits_from(p, deadline, BRAKE_MAX_NODES, &lim);
    lim.deadline_s = fmax(deadline, arm_milp_now_s() + 0.05); /* a braking plan gets 50 ms */
    double reserve = p->set.det_max_work * BRAKE_WORK_SHARE;  /* work_bound: its own */
    if (lim.work_left) lim.work_left = &reserve;
    if (arm_milp_build(p->small, b, &o) == ARM_OK) {
        plan_analytic_brake(p, team->robot_x, h, plan);
        arm_milp_set_incumbent(p->small, (const double(*)[ARM_MAX_HORIZON + 1][4]) plan->x,
                               (const double(*)[ARM_MAX_HORIZON][2])plan->u, false, &lim);
        if (arm_milp_solve(p->small, &lim, &p->ssol) == ARM_OK &&
            (p->ssol.result == ARM_MILP_OPTIMAL || p->ssol.result == ARM_MILP_FEASIBLE)) {
            plan->horizon = h;
            memcpy(plan->x, p->ssol.x, sizeof plan->x);
            memcpy(plan->u, p->ssol.u, sizeof plan->u);
            plan->guarantee = model_guarantee(p, true);
            return;
        }
    }
    plan_analytic_brake(p, team->robot_x, h, plan);
    plan->guarantee = ARM_GUARANTEE_NONE; /* no collision promise */
}

/* The previous plan shifted to step k and re-simulated from the measured states, length h. */
static bool shifted_previous(const arm_planner_t *p, const arm_team_state_t *team, int h,
                             double x[][ARM_MAX_HORIZON + 1][4], double u[][ARM_MAX_HORIZON][2]) {
    if (!p->has_prev || p->prev.mission_id != team->mission_id) return false;
    int d = team->step - p->prev.step;
    if (d < 1 || d > p->prev.horizon) return false;
    double T = p->scn.params.sample_period_s;
    for (int i = 0; i < p->n_robots; i++) {
        memcpy(x[i][0], team->robot_x[i], sizeof x[i][0]);
        for (int l = 0; l < h; l++) {
            int q = l + d;
            if (q < p->prev.horizon && p->alive[i]) {
                u[i][l][0] = p->prev.u[i][q][0];
                u[i][l][1] = p->prev.u[i][q][1];
            } else {
                brake_input(p, x[i][l], u[i][l]);
            }
            integrate(x[i][l], u[i][l], T, x[i][l + 1]);
        }
    }
    return true;
}

/* Greedy goals: each robot the nearest free target (L1), distinct while targets last. */
static void rollout_goals(const arm_planner_t *p, const double x[][ARM_MAX_HORIZON + 1][4], int l,
                          uint32_t avail, arm_milp_problem_t *b) {
    bool assigned[ARM_MAX_ROBOTS] = { false };
    for (int i = 0; i < p->n_robots; i++) b->has_goal[i] = false;
    for (;;) {
        int bi = -1, be = -1;
        double bd = INFINITY;
        for (int i = 0; i < p->n_robots; i++) {
            if (assigned[i] || !p->alive[i]) continue;
            for (int e = 0; e < p->scn.n_targets; e++) {
                if (!((avail >> e) & 1u)) continue;
                double d = fabs(x[i][l][0] - arm_cell_x_m(p->scn.targets[e].cell)) +
                           fabs(x[i][l][2] - arm_cell_y_m(p->scn.targets[e].cell));
                if (d < bd) {
                    bd = d;
                    bi = i;
                    be = e;
                }
            }
        }
        if (bi < 0) break;
        assigned[bi] = true;
        avail &= ~(1u << be);
        b->has_goal[bi] = true;
        b->goal[bi][0] = arm_cell_x_m(p->scn.targets[be].cell);
        b->goal[bi][1] = arm_cell_y_m(p->scn.targets[be].cell);
    }
}

/* Rollout: small MILPs of rollout_window steps, first move kept, N times. A window that is
 * infeasible (a dead end of the myopic windows: a robot too fast near a wall, an obstacle
 * or the human's box, the more so with the continuous constraints) sends the rollout one
 * step back with a window 2 steps longer (up to ROLLOUT_MAX_WINDOW, ROLLOUT_BACKTRACKS
 * times per rollout); past the dead end the window is the normal one again. */
static bool rollout(arm_planner_t *p, double deadline) {
    const arm_milp_problem_t *full = &p->pb;
    int N = full->horizon, W = p->set.rollout_window;
    uint32_t avail = full->robot_targets, avail_at[ARM_MAX_HORIZON + 1];
    int wl = W, fail_l = -1, backtracks = 0;
    arm_milp_opts_t o = p->opts;
    arm_milp_limits_t lim;
    limits_from(p, deadline, ROLLOUT_MAX_NODES, &lim);
    lim.stall_nodes = 10;
    lim.abs_gap = fmax(lim.abs_gap, 0.05);
    for (int i = 0; i < p->n_robots; i++) memcpy(p->rx[i][0], full->x0[i], sizeof p->rx[i][0]);
    for (int l = 0; l < N;) {
        if (!p->set.deterministic && arm_milp_now_s() > deadline) return false;
        avail_at[l] = avail;
        arm_milp_problem_t *b = &p->spb;
        memset(b, 0, sizeof *b);
        b->scn = &p->scn;
        b->n_robots = p->n_robots;
        b->horizon = wl < N - l ? wl : N - l;
        for (int i = 0; i < p->n_robots; i++) memcpy(b->x0[i], p->rx[i][l], sizeof b->x0[i]);
        for (int q = 0; q <= b->horizon; q++) {
            b->human_xy[q][0] = full->human_xy[l + q][0];
            b->human_xy[q][1] = full->human_xy[l + q][1];
        }
        b->robot_targets = avail;
        b->goal_weight = ROLLOUT_GOAL_WEIGHT;
        rollout_goals(p, p->rx, l, avail, b);
        freeze_dead(p, b);
        o.strict_first_segment = l > 0; /* an inner segment of the full plan */
        o.terminal_room = p->opts.terminal_room && l + b->horizon == N; /* the plan's end */
        o.human_first_steps = p->opts.human_first_steps - l > 0 ? p->opts.human_first_steps - l : 0;
        if (arm_milp_build(p->small, b, &o) != ARM_OK) return false;
        if (arm_milp_solve(p->small, &lim, &p->ssol) != ARM_OK) return false;
        if (p->ssol.result != ARM_MILP_OPTIMAL && p->ssol.result != ARM_MILP_FEASIBLE) {
            if (backtracks >= ROLLOUT_BACKTRACKS || (l == 0 && wl >= ROLLOUT_MAX_WINDOW))
                return false;
            backtracks++;
            if (l > fail_l) fail_l = l;
            if (l > 0) l--;
            wl = wl + 2 < ROLLOUT_MAX_WINDOW ? wl + 2 : ROLLOUT_MAX_WINDOW;
            avail = avail_at[l];
            continue;
        }
        double T = p->scn.params.sample_period_s;
        for (int i = 0; i < p->n_robots; i++) {
            p->ru[i][l][0] = p->ssol.u[i][0][0];
            p->ru[i][l][1] = p->ssol.u[i][0][1];
            integrate(p->rx[i][l], p->ru[i][l], T, p->rx[i][l + 1]);
        }
        for (int e = 0; e < p->scn.n_targets; e++)
            if (p->ssol.target_step[e] == 1) avail &= ~(1u << e);
        l++;
        if (l > fail_l) wl = W;
    }
    return true;
}

/* ---- validation -------------------------------------------------------------------- */

static bool team_finite(const arm_planner_t *p, const arm_team_state_t *t) {
    if (t->n_robots != p->n_robots) return false;
    for (int i = 0; i < p->n_robots; i++)
        for (int k = 0; k < 4; k++)
            if (!isfinite(t->robot_x[i][k])) return false;
    return true;
}

static bool validate_team(arm_planner_t *p, const arm_team_state_t *t) {
    char *m = p->reject_msg;
    size_t ml = sizeof p->reject_msg;
    if (t->n_robots != p->n_robots) {
        snprintf(m, ml, "team state has %d robots, the planner %d", t->n_robots, p->n_robots);
        return false;
    }
    if (t->step < 0) {
        snprintf(m, ml, "step %d < 0", t->step);
        return false;
    }
    for (int i = 0; i < p->n_robots; i++) {
        for (int k = 0; k < 4; k++)
            if (!isfinite(t->robot_x[i][k])) {
                snprintf(m, ml, "robot %d: state component %d is not finite", i + 1, k);
                return false;
            }
        if (t->robot_x[i][0] < 0 || t->robot_x[i][0] > ARM_GRID || t->robot_x[i][2] < 0 ||
            t->robot_x[i][2] > ARM_GRID) {
            snprintf(m, ml, "robot %d at (%g, %g): outside the arena", i + 1, t->robot_x[i][0],
                     t->robot_x[i][2]);
            return false;
        }
        if (fabs(t->robot_x[i][1]) > 2 * p->scn.params.v_max_mps ||
            fabs(t->robot_x[i][3]) > 2 * p->scn.params.v_max_mps) {
            snprintf(m, ml, "robot %d: speed (%g, %g) beyond twice v_max", i + 1, t->robot_x[i][1],
                     t->robot_x[i][3]);
            return false;
        }
    }
    if (!arm_cell_in_grid(t->human_cell) || p->scn.obstacle[t->human_cell.r][t->human_cell.c]) {
        snprintf(m, ml, "human cell (%d, %d) is outside the grid or an obstacle", t->human_cell.c,
                 t->human_cell.r);
        return false;
    }
    uint32_t all = p->scn.n_targets > 0 ? (1u << p->scn.n_targets) - 1u : 0u;
    if (t->remaining & ~all) {
        snprintf(m, ml, "remaining set 0x%x names targets beyond the scenario's %d",
                 (unsigned)t->remaining, p->scn.n_targets);
        return false;
    }
    return true;
}

/* ---- the step ---------------------------------------------------------------------- */

/* The previous plan (warm start, shifted fallback) is the last MILP or shifted plan of the
 * mission; a braking step keeps it (shifted further, re-simulated from the braked state,
 * it is checked like any other before use), a rejection or the end of a mission drops it. */
static void finish_plan(arm_planner_t *p, arm_plan_t *plan, double t0) {
    (void)t0;
    if (plan->status == ARM_PLAN_OPTIMAL || plan->status == ARM_PLAN_FEASIBLE ||
        plan->status == ARM_PLAN_FALLBACK_SHIFTED) {
        p->prev = *plan;
        p->has_prev = true;
    }
}

/* Hold plan for a team state that is not even finite (or has the wrong robot count):
 * horizon 0 (every firmware brakes on its own), x(0) finite: per component the team
 * state's value where finite, else the robot's last accepted state, else 0. */
static void plan_hold(const arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan) {
    plan->horizon = 0;
    for (int i = 0; i < p->n_robots; i++)
        for (int k = 0; k < 4; k++) {
            double v = team->robot_x[i][k];
            if (!isfinite(v) || i >= team->n_robots) v = p->has_last ? p->last_x[i][k] : 0.0;
            plan->x[i][0][k] = isfinite(v) ? v : 0.0;
        }
}

/* Open loop: the stored plan shifted to the current step. */
static void open_loop_shift(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan) {
    const arm_plan_t *o = &p->ol;
    int d = team->step - o->step;
    plan_header(p, team, plan);
    if (d < 0 || d >= o->horizon) {
        plan_brake(p, team, arm_milp_now_s() + p->set.time_limit_ms * 1e-3, plan);
        plan->status = ARM_PLAN_FALLBACK_BRAKE;
        plan->objective = plan_objective(p, plan);
        return;
    }
    plan->horizon = o->horizon - d;
    for (int i = 0; i < p->n_robots; i++) {
        for (int l = 0; l <= plan->horizon; l++)
            memcpy(plan->x[i][l], o->x[i][l + d], sizeof plan->x[i][l]);
        for (int l = 0; l < plan->horizon; l++)
            memcpy(plan->u[i][l], o->u[i][l + d], sizeof plan->u[i][l]);
    }
    int np = o->n_pred - d;
    if (np < 1) np = 1;
    plan->n_pred = np;
    for (int l = 0; l < np; l++) {
        int q = l + d < o->n_pred ? l + d : o->n_pred - 1;
        memcpy(plan->human_pred[l], o->human_pred[q], sizeof plan->human_pred[l]);
        plan->human_pred_cell[l] = o->human_pred_cell[q];
    }
    plan->pred_truncated = o->pred_truncated;
    for (int e = 0; e < o->n_targets; e++)
        if (o->target_agent[e] != ARM_AGENT_NONE && o->target_step[e] - d >= 1) {
            plan->target_agent[e] = o->target_agent[e];
            plan->target_step[e] = o->target_step[e] - d;
        }
    plan->status = o->status;
    plan->guarantee = o->guarantee;
    plan->objective = plan_objective(p, plan);
    plan->best_bound = o->best_bound;
    plan->gap = o->gap;
}

/* The MILP solution p->sol as plan's horizon N, states, inputs, allocation and cost. */
static void fill_solution(arm_planner_t *p, arm_plan_t *plan, int N, uint32_t human_taken) {
    const arm_milp_solution_t *s = &p->sol;
    plan->horizon = N;
    memcpy(plan->x, s->x, sizeof plan->x);
    memcpy(plan->u, s->u, sizeof plan->u);
    for (int e = 0; e < p->scn.n_targets; e++) {
        if ((human_taken >> e) & 1u) {
            plan->target_agent[e] = p->n_robots;
            plan->target_step[e] = p->pred.take_step[e];
        } else if (s->target_robot[e] >= 0) {
            plan->target_agent[e] = s->target_robot[e];
            plan->target_step[e] = s->target_step[e];
        }
    }
    plan->objective = plan_objective(p, plan);
    plan->best_bound = s->best_bound;
    plan->gap = s->gap;
}

/* Steps 0..steps-1 of the paths x, u (constant input over each step) sampled at 64 instants
 * a step: no live robot's body (alive[i]) leaves the arena or enters an obstacle rectangle
 * or another robot's body (nominal sizes, tolerance 1e-6). */
static bool paths_clear(const arm_planner_t *p, const bool *alive,
                        const double (*x)[ARM_MAX_HORIZON + 1][4],
                        const double (*u)[ARM_MAX_HORIZON][2], int steps) {
    const arm_params_t *pr = &p->scn.params;
    double T = pr->sample_period_s, h = pr->robot_size_m / 2, tol = 1e-6;
    arm_box_t rect[ARM_MAX_OBST_RECTS];
    int n_rect = arm_geom_obstacle_rects(&p->scn, rect);
    double pos[ARM_MAX_ROBOTS][2];
    for (int l = 0; l < steps; l++)
        for (int k = 1; k <= 64; k++) {
            double t = T * k / 64.0;
            for (int i = 0; i < p->n_robots; i++)
                for (int a = 0; a < 2; a++)
                    pos[i][a] = x[i][l][2 * a] + x[i][l][2 * a + 1] * t + 0.5 * u[i][l][a] * t * t;
            for (int i = 0; i < p->n_robots; i++) {
                if (!alive[i]) continue;
                for (int a = 0; a < 2; a++)
                    if (pos[i][a] < h - tol || pos[i][a] > ARM_GRID - h + tol) return false;
                for (int r = 0; r < n_rect; r++)
                    if (pos[i][0] > rect[r].xmin - h + tol && pos[i][0] < rect[r].xmax + h - tol &&
                        pos[i][1] > rect[r].ymin - h + tol && pos[i][1] < rect[r].ymax + h - tol)
                        return false;
                for (int j = i + 1; j < p->n_robots; j++)
                    if (fabs(pos[i][0] - pos[j][0]) < 2 * h - tol &&
                        fabs(pos[i][1] - pos[j][1]) < 2 * h - tol)
                        return false;
            }
        }
    return true;
}

/* Segment 0 of plan c (from the measured state) by paths_clear. The checker waives
 * segment 0 where the MILP's hull rows cannot hold it; the sampled model has no such rows,
 * so its first segment is judged here on the path itself. */
static bool segment0_clear(const arm_planner_t *p, const arm_team_state_t *team,
                           const arm_plan_t *c) {
    return paths_clear(p, team->robot_alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) c->x,
                       (const double(*)[ARM_MAX_HORIZON][2])c->u, 1);
}

/* human_step_check: steps 0..steps-1 of the paths x, u against the predicted human's body
 * walking h(l) -> h(l+1) at constant speed, 64 instants a step: no live robot's body
 * overlaps hers. */
static bool human_steps_clear(const arm_planner_t *p, const bool *alive,
                              const double (*x)[ARM_MAX_HORIZON + 1][4],
                              const double (*u)[ARM_MAX_HORIZON][2], int steps) {
    const arm_params_t *pr = &p->scn.params;
    double T = pr->sample_period_s, h = pr->robot_size_m / 2, tol = 1e-6;
    double wx = pr->human_size_x_m / 2 + h, wy = pr->human_size_y_m / 2 + h;
    for (int l = 0; l < steps && l < p->pb.horizon; l++) {
        const double *h0 = p->pb.human_xy[l], *h1 = p->pb.human_xy[l + 1];
        for (int k = 1; k <= 64; k++) {
            double t = T * k / 64.0, f = k / 64.0;
            double hx = h0[0] + (h1[0] - h0[0]) * f, hy = h0[1] + (h1[1] - h0[1]) * f;
            for (int i = 0; i < p->n_robots; i++) {
                if (!alive[i]) continue;
                double rx = x[i][l][0] + x[i][l][1] * t + 0.5 * u[i][l][0] * t * t;
                double ry = x[i][l][2] + x[i][l][3] * t + 0.5 * u[i][l][1] * t * t;
                if (fabs(rx - hx) < wx - tol && fabs(ry - hy) < wy - tol) return false;
            }
        }
    }
    return true;
}

/* Braking laws of recover_clear, per robot from x[l0] for up to SMALL_HORIZON steps (until
 * every robot is at rest); *steps gets l0 + their count. Per axis, while the velocity
 * keeps the sign it has in x[l0]: the deceleration |v|/T + lambda (a_max - |v|/T) (at most a_max;
 * lambda 1: the hardest, whose forward reach is v^2 / 2 a_max but which turns the robot
 * back within the step), then to rest in one step; lambda < 0: brake_input (the planner's
 * analytic brake: to rest in one step where a_max allows, harder before a wall). A robot
 * that is not alive brakes by brake_input (the sim's brake, as freeze_dead). */
static void recover_brake_paths(const arm_planner_t *p, const bool *alive, double lambda, int l0,
                                double x[][ARM_MAX_HORIZON + 1][4], double u[][ARM_MAX_HORIZON][2],
                                int *steps) {
    double T = p->scn.params.sample_period_s, a_max = p->scn.params.a_max_mps2;
    int n = l0;
    for (int l = l0; l < l0 + SMALL_HORIZON && l < ARM_MAX_HORIZON; l++) {
        bool moving = false;
        for (int i = 0; i < p->n_robots; i++)
            if (fabs(x[i][l][1]) > 1e-9 || fabs(x[i][l][3]) > 1e-9) moving = true;
        if (!moving) break;
        for (int i = 0; i < p->n_robots; i++) {
            brake_input(p, x[i][l], u[i][l]);
            if (lambda >= 0 && alive[i])
                for (int a = 0; a < 2; a++) {
                    double v = x[i][l][2 * a + 1], s0 = x[i][l0][2 * a + 1];
                    if (v * s0 <= 0) continue; /* turned or at rest: brake_input's rest */
                    double dec = fabs(v) / T + lambda * (a_max - fabs(v) / T);
                    if (dec > a_max) dec = a_max;
                    u[i][l][a] = v > 0 ? -dec : dec;
                }
            integrate(x[i][l], u[i][l], T, x[i][l + 1]);
            for (int a = 0; a < 2; a++) /* a velocity within rounding of 0 is rest */
                if (fabs(x[i][l + 1][2 * a + 1]) < 1e-9) x[i][l + 1][2 * a + 1] = 0.0;
        }
        n = l + 1;
    }
    *steps = n;
}

/* recover_check: can every robot still brake to rest, clear of the arena's walls, the
 * obstacles and the other robots (the human is the next plan's business: she moves), from
 * the step-1 state x(1) of plan c? Tried in turn, each path checked by paths_clear: for
 * q = 1..RECOVER_MAX_FOLLOW, the plan's own path from x(1) to x(q) (while it is clear) then
 * the braking laws of recover_brake_paths from x(q) (the analytic brake, then lambda 0.5,
 * 1, 0.25, 0.75; all robots at once); then the
 * braking MILP of plan_brake from x(1) (it may turn; its rows waive a trapped segment 0,
 * so its solution is judged on the path too). false: no braking path found clear, the
 * next plan's segment 0 may be trapped (the robot too fast towards a box side or a wall to
 * brake or turn in time). */
static bool recover_clear(arm_planner_t *p, const arm_team_state_t *team, const arm_plan_t *c,
                          double deadline) {
    if (c->horizon < 1) return true;
    const bool *alive = team->robot_alive;
    double(*x)[ARM_MAX_HORIZON + 1][4] = p->rx; /* scratch of the rollout, free here */
    double(*u)[ARM_MAX_HORIZON][2] = p->ru;
    static const double lambdas[] = { -1.0, 0.5, 1.0, 0.25, 0.75 };
    int q_max = c->horizon < RECOVER_MAX_FOLLOW ? c->horizon : RECOVER_MAX_FOLLOW;
    for (int q = 1; q <= q_max; q++) { /* the plan followed from x(1) to x(q), then a brake */
        for (int i = 0; i < p->n_robots; i++) {
            for (int l = 0; l < q; l++) memcpy(x[i][l], c->x[i][1 + l], sizeof x[i][l]);
            for (int l = 0; l + 1 < q; l++) memcpy(u[i][l], c->u[i][1 + l], sizeof u[i][l]);
        }
        if (q > 1 && !paths_clear(p, alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                  (const double(*)[ARM_MAX_HORIZON][2])u, q - 1))
            break; /* the plan's own path from x(1) is not clear beyond here */
        for (int k = 0; k < (int)(sizeof lambdas / sizeof lambdas[0]); k++) {
            int steps = 0;
            recover_brake_paths(p, alive, lambdas[k], q - 1, x, u, &steps);
            if (paths_clear(p, alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                            (const double(*)[ARM_MAX_HORIZON][2])u, steps)) {
                if (p->set.verbosity >= 2)
                    fprintf(stderr,
                            "planner: recover check: the plan to step %d, then brake lambda %g: "
                            "clear\n",
                            q, lambdas[k]);
                return true;
            }
        }
    }
    /* The braking MILP (plan_brake's model without the human: her box rows dropped by
     * placing her far outside the arena), from x(1). */
    int h = p->set.brake_horizon;
    arm_milp_opts_t o;
    arm_milp_problem_t *b = brake_problem(p, -100.0 * ARM_GRID, -100.0 * ARM_GRID, &o);
    for (int i = 0; i < p->n_robots; i++) memcpy(b->x0[i], c->x[i][1], sizeof b->x0[i]);
    freeze_dead(p, b);
    o.soft_overlap = false;
    o.human_continuous = false;
    o.continuous_steps = 0;
    arm_milp_limits_t lim;
    limits_from(p, deadline, BRAKE_MAX_NODES, &lim);
    lim.deadline_s = fmax(deadline, arm_milp_now_s() + 0.05); /* as a braking plan */
    bool ok = false;
    if (arm_milp_build(p->small, b, &o) == ARM_OK) {
        if (arm_milp_solve(p->small, &lim, &p->ssol) == ARM_OK &&
            (p->ssol.result == ARM_MILP_OPTIMAL || p->ssol.result == ARM_MILP_FEASIBLE))
            ok = paths_clear(p, alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->ssol.x,
                             (const double(*)[ARM_MAX_HORIZON][2])p->ssol.u, h);
    }
    if (p->set.verbosity >= 2)
        fprintf(stderr, "planner: recover check: braking MILP from step 1 %s\n",
                ok ? "clear" : "found no clear path: the plan is dropped");
    return ok;
}

bool arm_planner_plan_recoverable(arm_planner_t *p, const arm_team_state_t *team,
                                  const arm_plan_t *plan) {
    if (p == NULL || team == NULL || plan == NULL) return false;
    if (plan->n_robots != p->n_robots || team->n_robots != p->n_robots) return false;
    if (plan->horizon < 0 || plan->horizon > ARM_MAX_HORIZON) return false;
    return recover_clear(p, team, plan, arm_milp_now_s() + p->set.time_limit_ms * 1e-3);
}

/* sampled_check: the sampled-retry solution p->sol checked between the instants by the
 * plan checker (arena, obstacles, robot pairs along the paths, its step-0 waiver as the
 * MILP's): PATHS when clear along every step, FIRST_STEP when along the first one only,
 * else SAMPLES. Only those three families are read (the plan is the sampled model's). */
static arm_plan_guarantee_t sampled_plan_check(arm_planner_t *p, const arm_team_state_t *team,
                                               const arm_plan_t *plan, int N,
                                               uint32_t human_taken) {
    arm_plan_t *c = &p->scratch;
    *c = *plan;
    c->status = p->sol.result == ARM_MILP_OPTIMAL ? ARM_PLAN_OPTIMAL : ARM_PLAN_FEASIBLE;
    fill_solution(p, c, N, human_taken);
    if (!segment0_clear(p, team, c)) {
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: sampled plan: its first segment is not clear\n");
        return ARM_GUARANTEE_SAMPLES;
    }
    arm_check_opts_t o = { .continuous = true, .human_between = false, .continuous_steps = 0 };
    arm_check_report_t rep;
    for (int k = 0; k < 2; k++) {
        o.continuous_steps = k == 0 ? 0 : 1;
        arm_check_plan_opts(&p->scn, team, c, &o, &rep);
        int bad = rep.count[ARM_CHECK_STRUCTURE] + rep.count[ARM_CHECK_FINITE] +
                  rep.count[ARM_CHECK_ARENA] + rep.count[ARM_CHECK_OBSTACLE] +
                  rep.count[ARM_CHECK_ROBOT_ROBOT];
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: sampled plan %s: %s\n",
                    k == 0 ? "along every step" : "along the first step",
                    bad ? rep.first : "clear");
        if (bad == 0) return k == 0 ? ARM_GUARANTEE_PATHS : ARM_GUARANTEE_FIRST_STEP;
    }
    return ARM_GUARANTEE_SAMPLES;
}

/* One retry model of the step: p->pb solved under the model options o (p->opts stays the
 * planner's after it; the rollout and the incumbent check run under o), with the budget
 * of limits_from and work_cap in *lim (a fresh one in deterministic mode, else what is left
 * of the step's); incumbent: the shifted previous plan when warm (and warm_start), else the
 * rollout. Its nodes count into plan->nodes. true when it found a plan (in p->sol). */
static bool solve_variant(arm_planner_t *p, const arm_team_state_t *team, const arm_milp_opts_t *o,
                          bool warm, double deadline, arm_milp_limits_t *lim, arm_plan_t *plan) {
    const arm_milp_problem_t *pb = &p->pb;
    arm_milp_opts_t keep = p->opts;
    p->opts = *o;
    arm_milp_build(p->milp, pb, &p->opts);
    limits_from(p, deadline, p->set.det_max_nodes, lim);
    work_cap(p, p->milp, lim);
    bool inc = false;
    if (warm && p->set.warm_start && shifted_previous(p, team, pb->horizon, p->rx, p->ru))
        inc = arm_milp_set_incumbent(p->milp, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->rx,
                                     (const double(*)[ARM_MAX_HORIZON][2])p->ru, true, lim);
    if (!inc && p->set.rollout && rollout(p, deadline))
        arm_milp_set_incumbent(p->milp, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->rx,
                               (const double(*)[ARM_MAX_HORIZON][2])p->ru, true, lim);
    arm_milp_solve(p->milp, lim, &p->sol);
    work_spend(p, p->milp, &p->sol);
    p->opts = keep;
    plan->nodes += p->sol.nodes;
    return p->sol.result == ARM_MILP_OPTIMAL || p->sol.result == ARM_MILP_FEASIBLE;
}

/* The first-step retry (first_step_retry, and sampled_check's when a sampled plan fails
 * its check): the between-instant rows for the arena, the obstacles and the robot pairs on
 * the first `steps` steps only (the first is what the robots track before the next plan);
 * the samples after them (the human's box at the instants). Its own budget (the caller's
 * limits are not touched). true when it found a plan (in p->sol). */
static bool first_step_retry(arm_planner_t *p, const arm_team_state_t *team, int steps,
                             double deadline, arm_plan_t *plan) {
    arm_milp_limits_t lim;
    arm_milp_opts_t o = p->opts;
    o.continuous_steps = steps;
    o.human_continuous = false;
    o.human_first_steps = 0;
    bool ok = solve_variant(p, team, &o, false, deadline, &lim, plan);
    if (p->set.verbosity >= 2)
        fprintf(stderr, "planner: first-step retry (%d step%s) %s\n", steps, steps > 1 ? "s" : "",
                ok ? "found a plan" : "failed");
    return ok;
}

/* Phase 3 of a step: p->pb from the team state and the prediction, horizon N. Returns the
 * targets the prediction gives the human (bits of team->remaining). */
static uint32_t step_problem(arm_planner_t *p, const arm_team_state_t *team, int N) {
    arm_milp_problem_t *pb = &p->pb;
    memset(pb, 0, sizeof *pb);
    pb->scn = &p->scn;
    pb->n_robots = p->n_robots;
    pb->horizon = N;
    memcpy(pb->x0, team->robot_x, sizeof pb->x0);
    for (int l = 0; l <= N; l++) {
        const double *h = arm_prediction_xy(&p->pred, l);
        pb->human_xy[l][0] = h[0];
        pb->human_xy[l][1] = h[1];
    }
    uint32_t human_taken = p->pred.taken & team->remaining;
    pb->robot_targets = team->remaining & ~human_taken;
    /* A truncated prediction ending in a stay may be a collect there (PLANNER_MODEL): that
     * target is never a robot's. */
    if (p->pred.truncated && p->pred.n >= 1 &&
        arm_cell_eq(p->pred.cell[p->pred.n], p->pred.cell[p->pred.n - 1])) {
        int e = arm_scenario_target_at(&p->scn, p->pred.cell[p->pred.n]);
        if (e >= 0) pb->robot_targets &= ~(1u << e);
    }
    int n_human = __builtin_popcount(human_taken);
    pb->objective_constant = -p->scn.params.gamma_t * n_human;
    freeze_dead(p, pb);
    return human_taken;
}

/* recover_check failed for the first-step plan c (filled from p->sol): keep it as the
 * step's reserve (step_fallback). */
static void keep_reserve(arm_planner_t *p, const arm_plan_t *c) {
    p->reserve = *c;
    p->reserve.status = p->sol.result == ARM_MILP_OPTIMAL ? ARM_PLAN_OPTIMAL : ARM_PLAN_FEASIBLE;
    p->reserve.guarantee = ARM_GUARANTEE_FIRST_STEP;
    p->reserve.sampled_only = false;
    p->has_reserve = true;
}

/* Phase 6 of a step, no MILP plan: the fallbacks. */
static void step_fallback(arm_planner_t *p, const arm_team_state_t *team, int N, double deadline,
                          arm_milp_limits_t *lim_io, arm_plan_t *plan) {
    arm_milp_limits_t lim = *lim_io;
    const arm_milp_problem_t *pb = &p->pb;
    /* Fallbacks: the shifted previous plan if it is still safe for the measured state
     * (the fallback contract of PLANNER_MODEL: dynamics, bounds, arena, obstacles and
     * robots at every step (and between them with continuous) on the nominal boxes,
     * the human's box at step 1 around the measured cell), else braking. The margins
     * are the MILP's room for tracking errors, which the re-simulation from the
     * measured state now contains; the new prediction's later boxes are the MILP's
     * business (it failed). */
    bool shifted = false;
    int h = N;
    if (p->set.shifted_fallback && p->has_prev && shifted_previous(p, team, h, p->rx, p->ru)) {
        arm_milp_problem_t *b = &p->spb;
        *b = *pb;
        b->horizon = h < SMALL_HORIZON ? h : SMALL_HORIZON;
        arm_milp_opts_t o = p->opts;
        o.with_targets = false;
        o.with_connectivity = false;
        o.human_box_first_step_only = true;
        o.terminal_room = false; /* its end is a cut of the previous plan, not an end */
        o.margin_m = 0.0;
        o.soft_overlap = true;
        if (arm_milp_build(p->small, b, &o) == ARM_OK &&
            arm_milp_set_incumbent(p->small, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->rx,
                                   (const double(*)[ARM_MAX_HORIZON][2])p->ru, false, &lim)) {
            shifted = true;
            plan->horizon = b->horizon;
            for (int i = 0; i < p->n_robots; i++) {
                memcpy(plan->x[i], p->rx[i], sizeof plan->x[i]);
                memcpy(plan->u[i], p->ru[i], sizeof plan->u[i]);
            }
        }
    }
    if (shifted) {
        plan->status = ARM_PLAN_FALLBACK_SHIFTED;
        plan->guarantee = model_guarantee(p, true); /* the fallback contract, checked above */
    } else if (p->has_reserve) {
        /* A first-step plan that failed recover_check (clear along the step the robots
         * track; its step-1 state may trap the next plan) rather than stopping the team: a
         * brake here breaks the links more often than the trap hurts (docs/PLANNER.md). */
        const arm_plan_t *r = &p->reserve;
        plan->horizon = r->horizon;
        memcpy(plan->x, r->x, sizeof plan->x);
        memcpy(plan->u, r->u, sizeof plan->u);
        memcpy(plan->target_agent, r->target_agent, sizeof plan->target_agent);
        memcpy(plan->target_step, r->target_step, sizeof plan->target_step);
        plan->best_bound = r->best_bound;
        plan->gap = r->gap;
        plan->status = r->status;
        plan->guarantee = ARM_GUARANTEE_FIRST_STEP;
        plan->sampled_only = false;
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: no shifted fallback: the first-step plan that failed the "
                            "recover check instead of a brake\n");
    } else {
        plan_brake(p, team, deadline, plan);
        plan->status = ARM_PLAN_FALLBACK_BRAKE;
    }
    plan->objective = plan_objective(p, plan);
    *lim_io = lim;
}

/* Phase 5 of a step, the main model found no plan: the retry models in turn (paths_retry,
 * first_step_retry, sampled_retry with sampled_check). true when one found a plan (in
 * p->sol); *paths_only / *first_only say which guarantee it has (neither: the sampled
 * model's, plan->sampled_only). */
static bool step_retries(arm_planner_t *p, const arm_team_state_t *team, int N,
                         uint32_t human_taken, double deadline, arm_milp_limits_t *lim_io,
                         arm_plan_t *plan, bool *paths_only, bool *first_only) {
    arm_milp_limits_t lim = *lim_io;
    bool solved = false;
    if (!solved && p->opts.continuous &&
        (p->opts.human_continuous || p->opts.human_first_steps > 0) && p->set.paths_retry) {
        /* No plan clear of the human's swept boxes (she walks into a robot's way, or it is
         * in a pocket beside her path): the same model with her safety box at the instants
         * only keeps the obstacles and robot pairs clear along the paths. Incumbents as for
         * the main model; fresh budget (deterministic mode) or what is left of the step's. */
        arm_milp_opts_t o = p->opts;
        o.human_continuous = false;
        o.human_first_steps = 0;
        solved = *paths_only = solve_variant(p, team, &o, true, deadline, &lim, plan);
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: paths retry %s\n", solved ? "found a plan" : "failed");
    }
    bool first_tried = false;
    if (!solved && p->opts.continuous && p->set.first_step_retry) {
        solved = *first_only = first_step_retry(p, team, 1, deadline, plan);
        first_tried = true;
    }
    if (!solved && p->opts.continuous && p->set.sampled_retry) {
        /* The continuous-time model has no plan (often a robot skimming an obstacle or the
         * human's box that the between-sample rows cannot clear in one step): the paper's
         * sampled model keeps the team connected where a fallback would not. Fresh budget
         * (deterministic mode) or what is left of the step's. */
        arm_milp_opts_t o = p->opts;
        o.continuous = false;
        solved = solve_variant(p, team, &o, false, deadline, &lim, plan);
        plan->sampled_only = solved;
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: sampled retry %s\n", solved ? "found a plan" : "failed");
        if (solved && p->set.sampled_check) {
            /* What the sampled plan is between the instants, by the checker. */
            arm_plan_guarantee_t g = sampled_plan_check(p, team, plan, N, human_taken);
            plan->sampled_only = false;
            if (g == ARM_GUARANTEE_FIRST_STEP && p->set.recover_check &&
                !recover_clear(p, team, &p->scratch, deadline)) {
                keep_reserve(p, &p->scratch);
                g = ARM_GUARANTEE_SAMPLES; /* its step-1 state may trap the next plan */
            }
            if (g == ARM_GUARANTEE_PATHS) {
                *paths_only = true;
            } else if (g == ARM_GUARANTEE_FIRST_STEP) {
                *first_only = true;
            } else {
                solved = false;
                if (!first_tried) {
                    solved = *first_only = first_step_retry(p, team, 1, deadline, plan);
                    first_tried = true;
                }
            }
        }
    }
    if (solved && *first_only && first_tried && p->set.recover_check) {
        /* The first-step retry's plan: the same recoverability check; when it fails, the
         * retry holding two steps (its step-1 state has a clear segment of its own), checked
         * likewise; the fallbacks else. */
        arm_plan_t *c = &p->scratch;
        *c = *plan;
        fill_solution(p, c, N, human_taken);
        if (!recover_clear(p, team, c, deadline)) {
            keep_reserve(p, c);
            solved = *first_only = false;
            if (N >= 2 && first_step_retry(p, team, 2, deadline, plan)) {
                *c = *plan;
                fill_solution(p, c, N, human_taken);
                solved = *first_only = recover_clear(p, team, c, deadline);
                if (!solved) keep_reserve(p, c);
            }
        }
    }
    *lim_io = lim;
    return solved;
}

/* human_step_check: the main model's solution p->sol, its first HUMAN_CHECK_STEPS steps
 * against the predicted human's walking body; crossing her, the model again with her swept
 * box on those steps. The retry's solution replaces p->sol when those steps are clear of
 * her. Two steps: a robot that is to cross her path at step 1 -> 2 often cannot brake clear
 * once step 1 is reached (env2 seed 180), so the plan one step earlier must see it. */
#define HUMAN_CHECK_STEPS 2
static void human_step_retry(arm_planner_t *p, const arm_team_state_t *team, double deadline,
                             arm_milp_limits_t *lim, arm_plan_t *plan) {
    if (!p->set.human_step_check || !p->opts.continuous || p->opts.human_continuous ||
        p->opts.human_first_steps > 0 || p->pb.horizon < 1)
        return;
    if (human_steps_clear(p, team->robot_alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->sol.x,
                          (const double(*)[ARM_MAX_HORIZON][2])p->sol.u, HUMAN_CHECK_STEPS))
        return;
    p->sol_keep = p->sol;
    arm_milp_opts_t o = p->opts;
    o.human_first_steps = HUMAN_CHECK_STEPS;
    bool ok =
        solve_variant(p, team, &o, true, deadline, lim, plan) &&
        human_steps_clear(p, team->robot_alive, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->sol.x,
                          (const double(*)[ARM_MAX_HORIZON][2])p->sol.u, HUMAN_CHECK_STEPS);
    if (!ok) p->sol = p->sol_keep;
    if (p->set.verbosity >= 2)
        fprintf(stderr, "planner: step %d: the first steps cross the predicted human: %s\n",
                team->step, ok ? "retry with her swept box" : "no clear retry, plan kept");
}

/* One planner step, in phases: 1 admission (a new mission resets, a bad team state gets a
 * REJECTED_INPUT plan), open loop's stored plan; 2 the prediction (Algorithm 1; DONE at
 * F); 3 the MILP instance (step_problem); 4 the main model: build, incumbent (warm start,
 * else rollout), solve; 5 the retries (step_retries); 6 a MILP plan with its guarantee, or
 * the fallbacks (step_fallback). */
int arm_planner_step(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan) {
    if (p == NULL || team == NULL || plan == NULL) return ARM_ERR_INVALID;
    double t0 = arm_milp_now_s();
    double deadline = t0 + p->set.time_limit_ms * 1e-3;
    plan_header(p, team, plan);
    p->work_left = p->set.det_max_work;
    p->has_reserve = false;

    /* Phase 1: admission. */
    if (!p->mission_known || team->mission_id != p->mission_id) {
        arm_planner_reset(p);
        p->mission_known = true;
        p->mission_id = team->mission_id;
    }
    if (!validate_team(p, team)) {
        p->rejected++;
        plan->status = ARM_PLAN_REJECTED_INPUT;
        if (team_finite(p, team))
            plan_analytic_brake(p, team->robot_x, p->set.brake_horizon, plan);
        else
            plan_hold(p, team, plan);
        plan->objective = plan_objective(p, plan);
        p->has_prev = false;
        return ARM_OK;
    }
    p->reject_msg[0] = '\0';
    for (int i = 0; i < p->n_robots; i++) p->alive[i] = team->robot_alive[i];
    memcpy(p->last_x, team->robot_x, sizeof p->last_x);
    p->has_last = true;

    if (p->set.open_loop && p->ol_have) {
        open_loop_shift(p, team, plan);
        plan->solve_ms = (arm_milp_now_s() - t0) * 1e3;
        return ARM_OK;
    }

    /* Phase 2: the prediction. */
    int rc = arm_predict_human(&p->env, p->airl, team->human_cell, team->remaining, p->h_cap,
                               p->set.pred_unroll_loops ? ARM_PRED_LOOP_UNROLL
                               : p->set.pred_skip_stays ? ARM_PRED_LOOP_SKIP_STAYS
                                                        : ARM_PRED_LOOP_STOP,
                               &p->pred);
    double t1 = arm_milp_now_s();
    plan->predict_ms = (t1 - t0) * 1e3;
    if (rc != ARM_OK) { /* cannot happen after validation; stay safe */
        plan_analytic_brake(p, team->robot_x, p->set.brake_horizon, plan);
        plan->status = ARM_PLAN_FALLBACK_BRAKE;
        plan->objective = plan_objective(p, plan);
        return ARM_OK;
    }
    plan_set_prediction(p, plan);
    if (arm_cell_eq(team->human_cell, p->scn.terminal)) {
        plan->horizon = 0;
        for (int i = 0; i < p->n_robots; i++)
            memcpy(plan->x[i][0], team->robot_x[i], sizeof plan->x[i][0]);
        plan->status = ARM_PLAN_DONE;
        plan->objective = 0.0;
        p->has_prev = false;
        return ARM_OK;
    }

    /* Phase 3: the MILP instance of this step (horizon, human, targets, frozen robots). */
    int N = p->pred.n < 1 ? 1 : p->pred.n > p->h_cap ? p->h_cap : p->pred.n;
    uint32_t human_taken = step_problem(p, team, N);
    /* terminal_room: a one-step plan's end state is the next plan's start (the mission
     * goes on when she does not reach F as predicted) */
    p->opts.terminal_room = p->set.continuous && p->set.terminal_room && N == 1;
    arm_milp_problem_t *pb = &p->pb;

    /* Phase 4: the main model. */
    if (arm_milp_build(p->milp, pb, &p->opts) == ARM_ERR_CAPACITY)
        fprintf(stderr,
                "planner: step %d: the MILP does not fit its workspace (a capacity "
                "error, not infeasibility): fallback plan\n",
                team->step);
    arm_milp_get_size(p->milp, &p->last_size);
    double t2 = arm_milp_now_s();
    plan->build_ms = (t2 - t1) * 1e3;

    arm_milp_limits_t lim;
    limits_from(p, deadline, p->set.det_max_nodes, &lim);
    work_cap(p, p->milp, &lim);
    bool have_inc = false;
    if (p->set.warm_start) {
        double(*x)[ARM_MAX_HORIZON + 1][4] = p->rx;
        double(*u)[ARM_MAX_HORIZON][2] = p->ru;
        if (shifted_previous(p, team, N, x, u))
            have_inc = arm_milp_set_incumbent(p->milp, (const double(*)[ARM_MAX_HORIZON + 1][4]) x,
                                              (const double(*)[ARM_MAX_HORIZON][2])u, true, &lim);
        if (p->set.verbosity >= 2)
            fprintf(stderr, "planner: warm start %s\n", have_inc ? "accepted" : "none");
        if (!have_inc && p->set.rollout) {
            bool ok = rollout(p, deadline);
            if (ok)
                have_inc =
                    arm_milp_set_incumbent(p->milp, (const double(*)[ARM_MAX_HORIZON + 1][4]) p->rx,
                                           (const double(*)[ARM_MAX_HORIZON][2])p->ru, true, &lim);
            if (p->set.verbosity >= 2)
                fprintf(stderr, "planner: rollout %s, incumbent %s (%.1f ms)\n",
                        ok ? "done" : "failed", have_inc ? "accepted" : "rejected",
                        (arm_milp_now_s() - t2) * 1e3);
        }
    }
    arm_milp_solve(p->milp, &lim, &p->sol);
    work_spend(p, p->milp, &p->sol);
    const arm_milp_solution_t *s = &p->sol;
    plan->nodes = s->nodes;
    bool solved = s->result == ARM_MILP_OPTIMAL || s->result == ARM_MILP_FEASIBLE;
    /* Phase 5: the retry models when the main one has no plan. */
    bool paths_only = false, first_only = false;
    if (!solved)
        solved =
            step_retries(p, team, N, human_taken, deadline, &lim, plan, &paths_only, &first_only);
    else
        human_step_retry(p, team, deadline, &lim, plan);

    /* Phase 6: the plan. */
    if (solved) {
        plan->status = s->result == ARM_MILP_OPTIMAL ? ARM_PLAN_OPTIMAL : ARM_PLAN_FEASIBLE;
        plan->guarantee = plan->sampled_only ? ARM_GUARANTEE_SAMPLES
                          : first_only       ? ARM_GUARANTEE_FIRST_STEP
                          : paths_only       ? ARM_GUARANTEE_PATHS
                                             : model_guarantee(p, false);
        fill_solution(p, plan, N, human_taken);
    } else {
        step_fallback(p, team, N, deadline, &lim, plan);
    }
    plan->solve_ms = (arm_milp_now_s() - t2) * 1e3;
    finish_plan(p, plan, t0);
    if (p->set.open_loop &&
        (plan->status == ARM_PLAN_OPTIMAL || plan->status == ARM_PLAN_FEASIBLE)) {
        p->ol = *plan;
        p->ol_have = true;
    }
    return ARM_OK;
}
