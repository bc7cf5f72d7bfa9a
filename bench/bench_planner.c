/*
 * bench-planner: solve a fixed, seeded set of planning instances drawn from missions on
 * env1 and env2 (every step of every mission) and print, per family (scenario x robots),
 * the model size, the whole planning time per step (prediction + build + heuristics +
 * solve: median, p95, max), the share proven optimal, the share within 1 % (final gap),
 * the mean gap and the fallbacks.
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
 */
#include <math.h>
#include <limits.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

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

typedef struct sample {
    double ms, cpu_ms;
    double gap;
    int status, rows, cols, bins, horizon;
} sample_t;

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
    int n, n_opt, n_within1, n_fallback, n_shifted;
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
            double c0 = cpu_now_ms();
            arm_planner_step(p, &team, &plan);
            double c1 = cpu_now_ms();
            sample_t *q = &samples[ns++];
            q->ms = plan.predict_ms + plan.build_ms + plan.solve_ms;
            q->cpu_ms = c1 - c0;
            q->status = plan.status;
            q->gap = plan.gap;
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
           "fallbacks %d (shifted %d) | targets robots %d human %d of %d\n",
           s->name, n_robots, fs.n, fs.hor / fs.n, fs.hor_max, fs.rows / fs.n, fs.rows_max,
           fs.cols / fs.n, fs.cols_max, fs.bins / fs.n, fs.bins_max, med, p95, mx, cmed, cp95, cmx,
           100.0 * fs.n_opt / fs.n, 100.0 * fs.n_within1 / fs.n,
           fs.gap_n ? fs.gap_sum / fs.gap_n : 0.0, fs.n_fallback, fs.n_shifted, fs.targets_robot,
           fs.targets_human, fs.targets_total);
    fflush(stdout);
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
        O_DET_MAX_WORK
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
        { NULL, 0, NULL, 0 },
    };
    const char *usage_text =
        "usage: bench-planner [--missions M] [--seed S] [--robots 2,3] "
        "[--time-limit-ms T] [--deterministic] [--no-warm-start] [--no-rollout] "
        "[--no-continuous] [--human-continuous] [--det-max-work W] "
        "[--degree] [--branching 0..4] [--backtracking 0..3] [--stall-nodes N] [--mip-gap G] "
        "[--max-steps N] [--scenario PATH]... [--verbose] [--glpk-verbose] [--help]\n";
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
            char *list = (char *)c.arg; /* argv is writable */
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
    printf("bench-planner: %d missions per family, seed %llu, time limit %d ms%s\n", missions,
           (unsigned long long)seed, set.time_limit_ms, set.deterministic ? ", deterministic" : "");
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
    return 0;
}
