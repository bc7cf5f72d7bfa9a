/*
 * bench-planner: solve a fixed, seeded set of planning instances drawn from missions on
 * env1 and env2 (every step of every mission) and print, per family (scenario x robots),
 * the model size, the whole planning time per step (prediction + build + heuristics +
 * solve: median, p95, max), the share proven optimal, the share within 1 % (final gap),
 * the mean gap and the fallbacks, and two honest measures of optimality (issue 13 item 5):
 * - "targets proven": the share of steps whose plan's target count is proven optimal, that
 *   is the search's bound excludes one more target at any effort (objective - gamma_u
 *   effort - gamma_t < bound);
 * - "effort within 5 %": on a fixed sample of instances (the reference file, default
 *   bench/planner_reference.txt), the share whose plan, solved afresh with this run's
 *   settings (no previous plan: the rollout's incumbent), takes as many targets as the
 *   best known plan with a control effort at most 5 % above it. The best known plans come
 *   from --write-reference: a deterministic solve of each sample instance with a long work
 *   limit (--reference-work, default 2e8 row-iterations), no stall rule, gaps 1e-4. An
 *   instance whose human prediction differs from the stored one (other tables) is counted
 *   as stale and left out.
 *
 * Missions: the human samples pi* (the human table) with a seeded generator (stream 1 of
 * FORMATS.md), the robots follow their plans exactly (x <- plan x(1)), a robot captures a
 * target when its centre is in the target's cell at a sampling instant; a mission ends at F
 * or max_steps. Tables: data/tables/<scn>.{airl,human}.tbl, else the fixtures
 * tests/data/tables/<scn>.heur.{airl,human}.tbl.
 *
 * Times: the wall clock of the planner's stages (what the 1 s step sees) and the thread's
 * CPU time around arm_planner_step (the planner's own work: on a shared machine the wall
 * clock also counts the other processes; compare CPU figures between runs, and use
 * --deterministic so that the load does not change the searches either).
 *
 * Usage: bench-planner [--missions M] [--seed S] [--robots LIST] [--time-limit-ms T]
 *                      [--deterministic] [--no-continuous] [--scenario PATH]... [--verbose]
 *                      [--reference FILE | --no-reference]
 *                      [--write-reference FILE [--reference-work W]]
 * The full reference sample is written by
 *   bench-planner --robots 2,3,4,5 --missions 1 --max-steps 9 --deterministic
 *                 --write-reference bench/planner_reference.txt
 * (seed 1, both scenarios; its sample: mission 0, steps BENCH_REF_STEPS, of each family);
 * the committed file's header names the command that wrote it.
 */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/cli.h"
#include "core/geometry.h"
#include "core/mdp.h"
#include "core/policy_table.h"
#include "core/rng.h"
#include "core/scenario.h"
#include "planner/milp.h"
#include "planner/planner.h"

#define BENCH_MAX_STEPS 4096
#define BENCH_MAX_SCN   4
#define BENCH_REF_MAX   256
#define BENCH_REF_STEPS \
    { 0, 4, 8 }            /* the reference sample: these steps of mission 0 */
#define BENCH_REF_TOL 0.05 /* effort within 5 % of the best known */

typedef struct sample {
    double ms, cpu_ms;
    double gap;
    int status, rows, cols, bins, horizon;
    bool targets_proven;
} sample_t;

/* One instance of the reference sample and its best known plan. */
typedef struct ref_inst {
    char scn[64];
    int n_robots;
    arm_team_state_t team;
    int n_pred;
    arm_cell_t pred[ARM_MAX_HORIZON + 1];
    int targets;      /* robots' targets of the best known plan */
    double effort;    /* its sum of |u|, m/s^2 */
    double objective; /* its objective */
    int status;       /* its plan status */
} ref_inst_t;

static ref_inst_t refs[BENCH_REF_MAX];
static int n_refs;
static FILE *ref_out;         /* --write-reference */
static double ref_work = 2e8; /* --reference-work */

static sample_t samples[BENCH_MAX_STEPS];
static int bench_max_steps = 1000;

/* CPU time of this thread, ms: the planner's own work, whatever else loads the machine. */
static double cpu_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Robots' targets and control effort of a plan. */
static int plan_robot_targets(const arm_plan_t *pl) {
    int t = 0;
    for (int e = 0; e < pl->n_targets; e++)
        t += pl->target_agent[e] >= 0 && pl->target_agent[e] < pl->n_robots;
    return t;
}

static double plan_effort(const arm_plan_t *pl) {
    double e = 0.0;
    for (int i = 0; i < pl->n_robots; i++)
        for (int l = 0; l < pl->horizon; l++) e += fabs(pl->u[i][l][0]) + fabs(pl->u[i][l][1]);
    return e;
}

static bool plan_is_milp(const arm_plan_t *pl) {
    return pl->status == ARM_PLAN_OPTIMAL || pl->status == ARM_PLAN_FEASIBLE;
}

/* The target count is proven optimal: a plan with one more target would cost at least
 * objective - gamma_u effort - gamma_t (effort >= 0), which the bound excludes. */
static bool targets_proven(const arm_scenario_t *s, const arm_plan_t *pl) {
    if (!plan_is_milp(pl) || !isfinite(pl->best_bound)) return false;
    double more = pl->objective - s->params.gamma_u * plan_effort(pl) - s->params.gamma_t;
    return more < pl->best_bound - 1e-7;
}

/* ---- the reference sample ----------------------------------------------------------- */

static void ref_write(FILE *f, const ref_inst_t *r) {
    const arm_team_state_t *t = &r->team;
    fprintf(f, "inst %s %d %d %d %d 0x%x %d", r->scn, r->n_robots, t->step, t->human_cell.c,
            t->human_cell.r, (unsigned)t->remaining, r->n_pred);
    for (int q = 0; q < r->n_pred; q++) fprintf(f, " %d,%d", r->pred[q].c, r->pred[q].r);
    for (int i = 0; i < r->n_robots; i++)
        for (int k = 0; k < 4; k++) fprintf(f, " %a", t->robot_x[i][k]);
    fprintf(f, " best %d %.9g %.9g %d\n", r->targets, r->effort, r->objective, r->status);
    fflush(f);
}

/* One line of the reference file; false (and a message naming the line) when malformed. */
static bool ref_parse(char *line, const char *path, int lineno, ref_inst_t *r) {
    memset(r, 0, sizeof *r);
    char *save = NULL, *tok = strtok_r(line, " \t\n", &save);
    int field = 0;
#define NEXT() (tok = strtok_r(NULL, " \t\n", &save), field++, tok)
#define FAIL()                                                                               \
    do {                                                                                     \
        fprintf(stderr, "bench-planner: %s:%d: malformed reference line (field %d)\n", path, \
                lineno, field);                                                              \
        return false;                                                                        \
    } while (0)
    if (tok == NULL || strcmp(tok, "inst") != 0) FAIL();
    if (!NEXT() || strlen(tok) >= sizeof r->scn) FAIL();
    strcpy(r->scn, tok);
    int hc, hr, np;
    unsigned rem;
    if (!NEXT() || sscanf(tok, "%d", &r->n_robots) != 1 || r->n_robots < 1 ||
        r->n_robots > ARM_MAX_ROBOTS)
        FAIL();
    if (!NEXT() || sscanf(tok, "%d", &r->team.step) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%d", &hc) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%d", &hr) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%x", &rem) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%d", &np) != 1 || np < 0 || np > ARM_MAX_HORIZON + 1) FAIL();
    r->team.human_cell.c = hc;
    r->team.human_cell.r = hr;
    r->team.remaining = rem;
    r->n_pred = np;
    for (int q = 0; q < np; q++) {
        int c, rr;
        if (!NEXT() || sscanf(tok, "%d,%d", &c, &rr) != 2) FAIL();
        r->pred[q].c = c;
        r->pred[q].r = rr;
    }
    r->team.n_robots = r->n_robots;
    for (int i = 0; i < r->n_robots; i++) {
        r->team.robot_alive[i] = true;
        for (int k = 0; k < 4; k++) {
            char *end;
            if (!NEXT()) FAIL();
            r->team.robot_x[i][k] = strtod(tok, &end);
            if (*end != '\0' || !isfinite(r->team.robot_x[i][k])) FAIL();
        }
    }
    if (!NEXT() || strcmp(tok, "best") != 0) FAIL();
    if (!NEXT() || sscanf(tok, "%d", &r->targets) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%lf", &r->effort) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%lf", &r->objective) != 1) FAIL();
    if (!NEXT() || sscanf(tok, "%d", &r->status) != 1) FAIL();
    if (NEXT()) FAIL();
#undef NEXT
#undef FAIL
    r->team.utime = (int64_t)r->team.step * 1000000;
    return true;
}

static int ref_load(const char *path) {
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr,
                "bench-planner: %s: cannot open the reference file (--no-reference to run "
                "without it)\n",
                path);
        return -1;
    }
    char line[8192];
    int lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || line[0] == '\n') continue;
        if (n_refs >= BENCH_REF_MAX) {
            fprintf(stderr, "bench-planner: %s: more than %d instances\n", path, BENCH_REF_MAX);
            fclose(f);
            return -1;
        }
        if (!ref_parse(line, path, lineno, &refs[n_refs])) {
            fclose(f);
            return -1;
        }
        n_refs++;
    }
    fclose(f);
    return 0;
}

/* One planner step on team afresh (a new planner: no previous plan). */
static void solve_fresh(const arm_scenario_t *s, const arm_policy_table_t *airl, int n,
                        const arm_planner_settings_t *set, const arm_team_state_t *team,
                        arm_plan_t *pl) {
    char err[ARM_ERRMSG_LEN];
    arm_planner_t *p = NULL;
    if (arm_planner_create(&p, s, n, airl, set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "bench-planner: %s\n", err);
        exit(1);
    }
    arm_planner_step(p, team, pl);
    arm_planner_destroy(p);
}

/* The best known plan of a sample instance: a deterministic solve with a long work limit
 * (ref_work), no stall rule, gaps 1e-4. */
static void ref_solve(const arm_scenario_t *s, const arm_policy_table_t *airl,
                      const arm_planner_settings_t *bench_set, ref_inst_t *r) {
    arm_planner_settings_t set = *bench_set;
    set.deterministic = true;
    set.work_bound = true; /* the whole step within ref_work */
    set.det_max_work = ref_work;
    set.det_max_nodes = 1000000;
    set.det_max_iterations = 1000000000;
    set.stall_nodes = 0;
    set.mip_gap = 1e-4;
    set.abs_gap = 1e-4;
    static arm_plan_t pl;
    solve_fresh(s, airl, r->n_robots, &set, &r->team, &pl);
    r->n_pred = pl.n_pred;
    memcpy(r->pred, pl.human_pred_cell, sizeof r->pred);
    r->targets = plan_robot_targets(&pl);
    r->effort = plan_effort(&pl);
    r->objective = pl.objective;
    r->status = pl.status;
}

/* The run's settings on the family's reference instances: as many targets as the best
 * known plan with an effort within 5 % of it (or more targets), better than it, fewer
 * targets (or no MILP plan), stale (another prediction). */
typedef struct ref_stats {
    int n, within, better, fewer, stale;
} ref_stats_t;

static void ref_compare(const arm_scenario_t *s, const arm_policy_table_t *airl, int n_robots,
                        const arm_planner_settings_t *set, ref_stats_t *rs) {
    memset(rs, 0, sizeof *rs);
    static arm_plan_t pl;
    for (int k = 0; k < n_refs; k++) {
        const ref_inst_t *r = &refs[k];
        if (r->n_robots != n_robots || strcmp(r->scn, s->name) != 0) continue;
        solve_fresh(s, airl, n_robots, set, &r->team, &pl);
        bool same_pred = pl.n_pred == r->n_pred;
        for (int q = 0; same_pred && q < r->n_pred; q++)
            same_pred = arm_cell_eq(pl.human_pred_cell[q], r->pred[q]);
        if (!same_pred) {
            rs->stale++;
            continue;
        }
        rs->n++;
        int t = plan_robot_targets(&pl);
        double e = plan_effort(&pl);
        if (!plan_is_milp(&pl) || t < r->targets) {
            rs->fewer++;
            continue;
        }
        if (t > r->targets || e < r->effort - 1e-6) rs->better++;
        if (t > r->targets || e <= (1.0 + BENCH_REF_TOL) * r->effort + 1e-6) rs->within++;
    }
}

static int load_table(arm_policy_table_t *t, const arm_scenario_t *s, const char *kind, int k) {
    char path[512], err[ARM_ERRMSG_LEN];
    snprintf(path, sizeof path, "data/tables/%s.%s.tbl", s->name, kind);
    if (arm_policy_table_load(t, path, s, k, err, sizeof err) == ARM_OK) return ARM_OK;
    snprintf(path, sizeof path, "tests/data/tables/%s.heur.%s.tbl", s->name, kind);
    int rc = arm_policy_table_load(t, path, s, k, err, sizeof err);
    if (rc != ARM_OK) fprintf(stderr, "bench-planner: %s\n", err);
    return rc;
}

/* Start states of n robots: the scenario's starts, then free cells clear of the human. */
static void robot_starts(const arm_scenario_t *s, int n, double x[][4]) {
    static const int extra[][2] = { { 0, 3 }, { 3, 6 }, { 6, 0 }, { 0, 6 }, { 5, 2 },
                                    { 3, 3 }, { 1, 5 }, { 6, 2 }, { 5, 6 } };
    int k = 0;
    for (int i = 0; i < n && i < s->n_robots; i++, k++) {
        x[k][0] = arm_cell_x_m(s->robot_start[i]);
        x[k][2] = arm_cell_y_m(s->robot_start[i]);
        x[k][1] = x[k][3] = 0;
    }
    arm_box_t hb = arm_geom_human_safety_box(&s->params, arm_cell_x_m(s->human_start),
                                             arm_cell_y_m(s->human_start));
    for (size_t e = 0; k < n && e < sizeof extra / sizeof extra[0]; e++) {
        arm_cell_t c = { extra[e][0], extra[e][1] };
        if (arm_scenario_is_obstacle(s, c) || arm_scenario_target_at(s, c) >= 0 ||
            arm_cell_eq(c, s->terminal) || arm_geom_box_interior(hb, c.c + 0.5, c.r + 0.5, 0))
            continue;
        bool clash = false;
        for (int j = 0; j < k; j++)
            if (fabs(x[j][0] - (c.c + 0.5)) < 1 && fabs(x[j][2] - (c.r + 0.5)) < 1) clash = true;
        if (clash) continue;
        x[k][0] = c.c + 0.5;
        x[k][2] = c.r + 0.5;
        x[k][1] = x[k][3] = 0;
        k++;
    }
}

typedef struct family_stats {
    int n, n_opt, n_within1, n_fallback, n_shifted, n_targets_proven;
    double gap_sum;
    int gap_n;
    double rows, cols, bins, hor;
    int rows_max, cols_max, bins_max, hor_max;
    int targets_robot, targets_human, targets_total;
} family_stats_t;

static void run_family(const arm_scenario_t *s, const arm_policy_table_t *airl,
                       const arm_policy_table_t *human, int n_robots, int missions, uint64_t seed,
                       const arm_planner_settings_t *set, bool verbose) {
    char err[ARM_ERRMSG_LEN];
    arm_planner_t *p = NULL;
    if (arm_planner_create(&p, s, n_robots, airl, set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "bench-planner: %s\n", err);
        exit(1);
    }
    arm_mdp_env_t env;
    arm_mdp_env_from_scenario(&env, s);
    family_stats_t fs;
    memset(&fs, 0, sizeof fs);
    static arm_plan_t plan;
    static const int ref_steps[] = BENCH_REF_STEPS;
    static ref_inst_t pending[sizeof ref_steps / sizeof ref_steps[0]];
    int n_pending = 0;
    int ns = 0;
    for (int mi = 0; mi < missions; mi++) {
        arm_rng_t g;
        arm_rng_init_stream(&g, seed + (uint64_t)mi, ARM_STREAM_HUMAN);
        arm_team_state_t team;
        memset(&team, 0, sizeof team);
        team.mission_id = (int64_t)(seed * 1000 + mi);
        team.n_robots = n_robots;
        for (int i = 0; i < n_robots; i++) team.robot_alive[i] = true;
        robot_starts(s, n_robots, team.robot_x);
        arm_mdp_state_t hs;
        arm_mdp_reset(&env, s->human_start, &hs);
        arm_planner_reset(p);
        for (int k = 0; !hs.done && ns < BENCH_MAX_STEPS && k < bench_max_steps; k++) {
            team.step = k;
            team.utime = (int64_t)k * 1000000;
            team.human_cell = hs.pos;
            team.remaining = hs.remaining;
            for (size_t q = 0; ref_out && mi == 0 && q < sizeof ref_steps / sizeof ref_steps[0];
                 q++)
                if (ref_steps[q] == k) {
                    ref_inst_t *r = &pending[n_pending++];
                    memset(r, 0, sizeof *r);
                    snprintf(r->scn, sizeof r->scn, "%s", s->name);
                    r->n_robots = n_robots;
                    r->team = team;
                    r->team.mission_id = 0;
                }
            double c0 = cpu_now_ms();
            arm_planner_step(p, &team, &plan);
            double c1 = cpu_now_ms();
            sample_t *q = &samples[ns++];
            q->ms = plan.predict_ms + plan.build_ms + plan.solve_ms;
            q->cpu_ms = c1 - c0;
            q->status = plan.status;
            q->gap = plan.gap;
            q->targets_proven = targets_proven(s, &plan);
            arm_planner_last_model_size(p, &q->rows, &q->cols, &q->bins);
            q->horizon = plan.horizon;
            if (verbose)
                printf("  m%d k%2d N=%2d rows=%4d cols=%4d bins=%4d %-16s obj=%8.4f gap=%.2e "
                       "nodes=%5d %7.1f ms (pred %.2f build %.2f solve %.1f)\n",
                       mi, k, plan.horizon, q->rows, q->cols, q->bins,
                       arm_plan_status_name(plan.status), plan.objective, plan.gap, plan.nodes,
                       q->ms, plan.predict_ms, plan.build_ms, plan.solve_ms);
            /* Robots follow the plan; then the human acts; then captures. */
            for (int i = 0; i < n_robots; i++)
                if (plan.horizon >= 1)
                    memcpy(team.robot_x[i], plan.x[i][1], sizeof team.robot_x[i]);
            const float *row = arm_policy_table_lookup(human, hs.pos, hs.remaining);
            int a = arm_rng_sample(&g, row, ARM_N_ACTIONS);
            arm_mdp_state_t nx;
            double rw;
            uint32_t before = hs.remaining;
            arm_mdp_step(&env, &hs, a, &nx, &rw);
            fs.targets_human += __builtin_popcount(before & ~nx.remaining);
            hs = nx;
            for (int e = 0; e < s->n_targets; e++) {
                if (!((hs.remaining >> e) & 1u)) continue;
                arm_box_t b = arm_geom_cell_box(s->targets[e].cell);
                for (int i = 0; i < n_robots; i++)
                    if (arm_geom_box_contains(b, team.robot_x[i][0], team.robot_x[i][2], 0)) {
                        hs.remaining &= ~(1u << e);
                        fs.targets_robot++;
                        break;
                    }
            }
        }
        fs.targets_total += s->n_targets;
    }
    /* Statistics. */
    static double ms[BENCH_MAX_STEPS], cms[BENCH_MAX_STEPS];
    for (int i = 0; i < ns; i++) {
        const sample_t *q = &samples[i];
        ms[i] = q->ms;
        cms[i] = q->cpu_ms;
        fs.n++;
        fs.n_opt += q->status == ARM_PLAN_OPTIMAL;
        fs.n_targets_proven += q->targets_proven;
        bool solved = q->status == ARM_PLAN_OPTIMAL || q->status == ARM_PLAN_FEASIBLE;
        if (solved && (q->status == ARM_PLAN_OPTIMAL || q->gap <= 0.01)) fs.n_within1++;
        if (solved && isfinite(q->gap)) {
            fs.gap_sum += q->gap;
            fs.gap_n++;
        }
        fs.n_fallback +=
            q->status == ARM_PLAN_FALLBACK_SHIFTED || q->status == ARM_PLAN_FALLBACK_BRAKE;
        fs.n_shifted += q->status == ARM_PLAN_FALLBACK_SHIFTED;
        fs.rows += q->rows;
        fs.cols += q->cols;
        fs.bins += q->bins;
        fs.hor += q->horizon;
        if (q->rows > fs.rows_max) fs.rows_max = q->rows;
        if (q->cols > fs.cols_max) fs.cols_max = q->cols;
        if (q->bins > fs.bins_max) fs.bins_max = q->bins;
        if (q->horizon > fs.hor_max) fs.hor_max = q->horizon;
    }
    qsort(ms, ns, sizeof ms[0], cmp_double);
    qsort(cms, ns, sizeof cms[0], cmp_double);
    double med = ns ? ms[ns / 2] : 0, p95 = ns ? ms[(int)ceil(0.95 * ns) - 1] : 0,
           mx = ns ? ms[ns - 1] : 0;
    double cmed = ns ? cms[ns / 2] : 0, cp95 = ns ? cms[(int)ceil(0.95 * ns) - 1] : 0,
           cmx = ns ? cms[ns - 1] : 0;
    printf("%-13s %d robots: %4d steps | N mean %4.1f max %2d | rows %5.0f (max %5d) cols %5.0f "
           "(max %5d) bins %4.0f (max %4d) | ms median %6.1f p95 %6.1f max %6.1f | cpu ms median "
           "%6.1f p95 %6.1f max %6.1f | optimal %5.1f%% within-1%% %5.1f%% mean gap %.2e | "
           "targets proven %5.1f%% | fallbacks %d (shifted %d) | targets robots %d human %d of "
           "%d",
           s->name, n_robots, fs.n, fs.hor / fs.n, fs.hor_max, fs.rows / fs.n, fs.rows_max,
           fs.cols / fs.n, fs.cols_max, fs.bins / fs.n, fs.bins_max, med, p95, mx, cmed, cp95, cmx,
           100.0 * fs.n_opt / fs.n, 100.0 * fs.n_within1 / fs.n,
           fs.gap_n ? fs.gap_sum / fs.gap_n : 0.0, 100.0 * fs.n_targets_proven / fs.n,
           fs.n_fallback, fs.n_shifted, fs.targets_robot, fs.targets_human, fs.targets_total);
    if (n_refs > 0) {
        ref_stats_t rs;
        ref_compare(s, airl, n_robots, set, &rs);
        if (rs.n > 0)
            printf(" | effort within 5%% of best known %5.1f%% (%d of %d; better %d, fewer "
                   "targets %d, stale %d)",
                   100.0 * rs.within / rs.n, rs.within, rs.n, rs.better, rs.fewer, rs.stale);
        else
            printf(" | effort within 5%% of best known: no reference instance (stale %d)",
                   rs.stale);
    }
    printf("\n");
    fflush(stdout);
    for (int q = 0; q < n_pending; q++) {
        ref_solve(s, airl, set, &pending[q]);
        ref_write(ref_out, &pending[q]);
        fprintf(stderr,
                "bench-planner: reference %s %d robots step %d: %d targets, effort %.4f, %s\n",
                s->name, n_robots, pending[q].team.step, pending[q].targets, pending[q].effort,
                arm_plan_status_name((arm_plan_status_t)pending[q].status));
    }
    arm_planner_destroy(p);
}

/* A command-line integer through the shared strict parser (core/cli.h). */
static int bench_int(const char *opt, const char *v, long long lo, long long hi, int *out) {
    long long x;
    if (arm_cli_int("bench-planner", opt, v, lo, hi, &x) != 0) return -1;
    *out = (int)x;
    return 0;
}

int main(int argc, char **argv) {
    int missions = 4;
    uint64_t seed = 1;
    int robots[8] = { 2, 3 }, n_rob = 2;
    const char *scns[BENCH_MAX_SCN] = { "scenarios/env1_sparse.scn", "scenarios/env2_grouped.scn" };
    int n_scn = 2, user_scn = 0;
    bool verbose = false;
    const char *ref_path = "bench/planner_reference.txt", *write_ref = NULL;
    bool ref_explicit = false; /* --reference: a missing file is an error, else a note */
    arm_planner_settings_t set;
    arm_planner_default_settings(&set);
    enum {
        O_MISSIONS = 256,
        O_SEED,
        O_TIME_LIMIT_MS,
        O_DETERMINISTIC,
        O_NO_WARM_START,
        O_NO_ROLLOUT,
        O_NO_CONTINUOUS,
        O_DEGREE,
        O_BRANCHING,
        O_BACKTRACKING,
        O_STALL_NODES,
        O_MIP_GAP,
        O_VERBOSE,
        O_GLPK_VERBOSE,
        O_MAX_STEPS,
        O_SCENARIO,
        O_ROBOTS,
        O_HUMAN_CONTINUOUS,
        O_DET_MAX_WORK,
        O_REFERENCE,
        O_NO_REFERENCE,
        O_WRITE_REFERENCE,
        O_REFERENCE_WORK,
        O_WORK_BOUND,
        O_NO_WORK_BOUND
    };
    static const struct option options[] = {
        { "missions", required_argument, NULL, O_MISSIONS },
        { "seed", required_argument, NULL, O_SEED },
        { "time-limit-ms", required_argument, NULL, O_TIME_LIMIT_MS },
        { "deterministic", no_argument, NULL, O_DETERMINISTIC },
        { "no-warm-start", no_argument, NULL, O_NO_WARM_START },
        { "no-rollout", no_argument, NULL, O_NO_ROLLOUT },
        { "no-continuous", no_argument, NULL, O_NO_CONTINUOUS },
        { "degree", no_argument, NULL, O_DEGREE },
        { "branching", required_argument, NULL, O_BRANCHING },
        { "backtracking", required_argument, NULL, O_BACKTRACKING },
        { "stall-nodes", required_argument, NULL, O_STALL_NODES },
        { "mip-gap", required_argument, NULL, O_MIP_GAP },
        { "verbose", no_argument, NULL, O_VERBOSE },
        { "glpk-verbose", no_argument, NULL, O_GLPK_VERBOSE },
        { "max-steps", required_argument, NULL, O_MAX_STEPS },
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "robots", required_argument, NULL, O_ROBOTS },
        { "human-continuous", no_argument, NULL, O_HUMAN_CONTINUOUS },
        { "det-max-work", required_argument, NULL, O_DET_MAX_WORK },
        { "reference", required_argument, NULL, O_REFERENCE },
        { "no-reference", no_argument, NULL, O_NO_REFERENCE },
        { "write-reference", required_argument, NULL, O_WRITE_REFERENCE },
        { "reference-work", required_argument, NULL, O_REFERENCE_WORK },
        { "work-bound", no_argument, NULL, O_WORK_BOUND },
        { "no-work-bound", no_argument, NULL, O_NO_WORK_BOUND },
        { NULL, 0, NULL, 0 },
    };
    const char *usage_text =
        "usage: bench-planner [--missions M] [--seed S] [--robots 2,3] "
        "[--time-limit-ms T] [--deterministic] [--no-warm-start] [--no-rollout] "
        "[--no-continuous] [--human-continuous] [--det-max-work W] [--work-bound | "
        "--no-work-bound] "
        "[--degree] [--branching 0..4] [--backtracking 0..3] [--stall-nodes N] [--mip-gap G] "
        "[--max-steps N] [--scenario PATH]... [--verbose] [--glpk-verbose] "
        "[--reference FILE | --no-reference] [--write-reference FILE [--reference-work W]] "
        "[--help]\n"
        "  --reference FILE        best known plans of a fixed sample (default "
        "bench/planner_reference.txt):\n"
        "                          prints the share of them solved within 5 % of their effort\n"
        "  --write-reference FILE  write that sample (mission 0, steps 0, 4, 8 of each family)\n"
        "                          with deterministic solves of W row-iterations (default 2e8)\n"
        "  --work-bound            planner setting work_bound (issue 13 item 3: one work\n"
        "                          account per step, every LP and the branching bounded)\n"
        "  --no-work-bound         without it\n";
    arm_cli_t c; /* core/cli.h */
    arm_cli_init(&c, "bench-planner", argc, argv, options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        long long v;
        int iv;
        switch (id) {
        case ARM_CLI_HELP: fputs(usage_text, stdout); return 0;
        case ARM_CLI_ERROR: return 2;
        case O_MISSIONS:
            if (arm_cli_intv_arg(&c, 1, 1000000, &missions)) return 2;
            break;
        case O_SEED:
            if (arm_cli_int_arg(&c, 0, LLONG_MAX, &v)) return 2;
            seed = (uint64_t)v;
            break;
        case O_TIME_LIMIT_MS:
            if (arm_cli_intv_arg(&c, 1, 60000, &set.time_limit_ms)) return 2;
            break;
        case O_DETERMINISTIC: set.deterministic = true; break;
        case O_NO_WARM_START: set.warm_start = false; break;
        case O_NO_ROLLOUT: set.rollout = false; break;
        case O_NO_CONTINUOUS: set.continuous = false; break;
        case O_HUMAN_CONTINUOUS: set.human_continuous = true; break;
        case O_DET_MAX_WORK:
            if (arm_cli_real_arg(&c, 0.0, 1e12, &set.det_max_work)) return 2;
            break;
        case O_REFERENCE:
            ref_path = c.arg;
            ref_explicit = true;
            break;
        case O_NO_REFERENCE: ref_path = NULL; break;
        case O_WORK_BOUND: set.work_bound = true; break;
        case O_NO_WORK_BOUND: set.work_bound = false; break;
        case O_WRITE_REFERENCE: write_ref = c.arg; break;
        case O_REFERENCE_WORK:
            if (arm_cli_real_arg(&c, 1e4, 1e12, &ref_work)) return 2;
            break;
        case O_DEGREE: set.connectivity = ARM_PLANNER_CONN_DEGREE; break;
        case O_BRANCHING:
            if (arm_cli_intv_arg(&c, 0, 4, &iv)) return 2;
            set.branching = (arm_planner_branch_t)iv;
            break;
        case O_BACKTRACKING:
            if (arm_cli_intv_arg(&c, 0, 3, &iv)) return 2;
            set.backtracking = (arm_planner_backtrack_t)iv;
            break;
        case O_STALL_NODES:
            if (arm_cli_intv_arg(&c, 0, 1000000, &set.stall_nodes)) return 2;
            break;
        case O_MIP_GAP:
            if (arm_cli_real_arg(&c, 0.0, 1.0, &set.mip_gap)) return 2;
            break;
        case O_VERBOSE: verbose = true; break;
        case O_GLPK_VERBOSE: set.verbosity = 2; break;
        case O_MAX_STEPS:
            if (arm_cli_intv_arg(&c, 1, 1000, &bench_max_steps)) return 2;
            break;
        case O_SCENARIO:
            if (!user_scn) n_scn = 0;
            user_scn = 1;
            if (n_scn >= BENCH_MAX_SCN) {
                arm_cli_fail(&c, "at most %d", BENCH_MAX_SCN);
                return 2;
            }
            scns[n_scn++] = c.arg;
            break;
        case O_ROBOTS: {
            n_rob = 0;
            /* a copy: strtok_r cuts what it reads, and the reference file's header prints argv */
            char list[64];
            if (snprintf(list, sizeof list, "%s", c.arg) >= (int)sizeof list) {
                arm_cli_fail(&c, "expected at most 8 team sizes like 2,3, got '%s'", c.arg);
                return 2;
            }
            char *save = NULL;
            for (char *t = strtok_r(list, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
                if (n_rob >= 8) {
                    arm_cli_fail(&c, "at most 8 team sizes");
                    return 2;
                }
                if (bench_int("--robots", t, 1, ARM_MAX_ROBOTS, &robots[n_rob++])) return 2;
            }
            if (n_rob == 0) {
                arm_cli_fail(&c, "expected team sizes like 2,3, got '%s'", c.arg);
                return 2;
            }
            break;
        }
        default: arm_cli_fail(&c, "not handled (a bug)"); return 2;
        }
    }
    char err[ARM_ERRMSG_LEN];
    if (arm_planner_validate_settings(&set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "bench-planner: %s\n", err);
        return 2;
    }
    if (write_ref) {
        ref_path = NULL; /* the sample is being written, not compared */
        ref_out = fopen(write_ref, "w");
        if (ref_out == NULL) {
            fprintf(stderr, "bench-planner: %s: cannot write the reference file\n", write_ref);
            return 1;
        }
        fprintf(ref_out, "# bench-planner reference sample: best known plans (issue 13 item 5)\n"
                         "# written by:");
        for (int a = 0; a < argc; a++) fprintf(ref_out, " %s", argv[a]);
        fprintf(ref_out,
                "\n# each instance: a deterministic solve of %g row-iterations, no stall rule, "
                "gaps 1e-4\n"
                "# inst SCENARIO ROBOTS STEP HUMAN_C HUMAN_R REMAINING N_PRED CELL... "
                "(rx vx ry vy)*ROBOTS best TARGETS EFFORT OBJECTIVE STATUS\n",
                ref_work);
    }
    if (ref_path && !ref_explicit && access(ref_path, R_OK) != 0) {
        fprintf(stderr, "bench-planner: %s: no reference file, no effort figures\n", ref_path);
        ref_path = NULL;
    }
    if (ref_path && ref_load(ref_path) != 0) return 1;
    printf("bench-planner: %d missions per family, seed %llu, time limit %d ms%s%s\n", missions,
           (unsigned long long)seed, set.time_limit_ms, set.deterministic ? ", deterministic" : "",
           set.work_bound ? ", work bound" : ", no work bound");
    for (int k = 0; k < n_scn; k++) {
        arm_scenario_t s;
        if (arm_scenario_load(&s, scns[k], err, sizeof err) != ARM_OK) {
            fprintf(stderr, "bench-planner: %s\n", err);
            return 1;
        }
        arm_policy_table_t airl, human;
        memset(&airl, 0, sizeof airl);
        memset(&human, 0, sizeof human);
        if (load_table(&airl, &s, "airl", ARM_POLICY_AIRL) != ARM_OK ||
            load_table(&human, &s, "human", ARM_POLICY_HUMAN) != ARM_OK)
            return 1;
        for (int r = 0; r < n_rob; r++)
            run_family(&s, &airl, &human, robots[r], missions, seed, &set, verbose);
        arm_policy_table_destroy(&airl);
        arm_policy_table_destroy(&human);
    }
    if (ref_out) fclose(ref_out);
    return 0;
}
