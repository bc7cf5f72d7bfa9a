/*
 * armchair-campaign: a Monte Carlo campaign of ARMCHAIR missions (docs/CAMPAIGN.md).
 *
 *   armchair-campaign --scenario FILE --method armchair|open-loop|no-support
 *                     [--missions N] [--seed BASE] [--shard i/n] [--out DIR]
 *                     [--human-table FILE] [--airl-table FILE]
 *                     [--redundant-rule allocated|any-pass] [--capture-rule allocated|any-pass]
 *                     [--model ours|paper] [--without SWITCH]... [--human-epsilon E]
 *                     [--robots N] [--work-bound|--no-work-bound] [--quiet] [--help]
 *
 * Mission i (0 <= i < N) uses seed BASE + i and mission id BASE + i; shard i/n runs the
 * missions whose index is i modulo n. Every mission runs in this process through the
 * sim's in-process runner (sim/mission.h: arm_mission_init / arm_mission_run, the same
 * step loop as the LCM processes) with the planner in deterministic mode (limits by work,
 * not wall time), so a row depends on (scenario, tables, method, seed) only.
 *
 * One CSV row per finished mission is appended (written in one piece and flushed) to
 *   DIR/<scenario>.<method>.shard-<i>-of-<n>.csv
 * whose first lines are a comment header with the configuration fingerprint (scenario,
 * table and settings checksums). A rerun with the same fingerprint skips the missions
 * already in the file (a torn last line is cut off); a different fingerprint is refused.
 *
 * Solve-time statistics: the program is linked with -Wl,--wrap=arm_planner_step
 * (mk/campaign.mk), so every plan the runner obtains passes through __wrap_arm_planner_step
 * below, which records its status, nodes and times and calls the real function unchanged.
 *
 * Exit status: 0 every requested mission of the shard is in the file; 1 a mission or a
 * write failed; 2 bad usage or input (including a fingerprint mismatch).
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/types.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/cli.h"
#include "core/geometry.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "planner/checker.h"
#include "planner/planner.h"
#include "sim/mission.h"

#define CAMPAIGN_FORMAT       "armchair-campaign 2"
#define CAMPAIGN_MAX_WITHOUT  8
#define CAMPAIGN_MAX_MISSIONS 10000000
#define CAMPAIGN_MAX_PLANS    1024 /* plans per mission kept for statistics (max_steps <= 1000) */

/* ---- per-plan statistics through the linker wrap -------------------------------------- */

typedef struct plan_stats {
    int n;            /* plans seen */
    int by_status[6]; /* ARM_PLAN_OPTIMAL .. ARM_PLAN_DONE */
    long long nodes_total;
    int nodes_max;
    double solve_ms_sum, solve_ms_max;
    double step_ms_sum, step_ms_max; /* predict + build + solve */
} plan_stats_t;

/* The statistics of the mission being run (NULL: not recording). */
static plan_stats_t *g_plan_stats = NULL;
/* --step-cpu: one line per plan (mission index, step, status, CPU ms, wall ms), or NULL. */
static FILE *g_step_cpu = NULL;
static long long g_mission_index = 0;

static double thread_cpu_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

/* ---- the causes of the strict collisions (column strict_causes) ------------------------ */

/* Each strict collision of a mission as one token STEP:ROBOT:KIND:CAUSE:PLAN[:inside]
 * (docs/CAMPAIGN.md): the step whose substeps made it, the robot (1-based), the partner's
 * kind, the cause (planner/checker.h arm_check_contact: plan, deviation, tracking) and the
 * plan the robots tracked over that step (contact_plan_name); ":inside" when the robot
 * started the step inside the box her body swept (robot-human). Classified at the next
 * planner call (the world has scored the step by then) and after the mission. */
#define CAUSES_LEN 1536
typedef struct cause_log {
    const arm_mission_t *mission;
    bool have;             /* plan and team hold the step before the world's latest events */
    arm_plan_t plan;       /* the plan of the last planner call */
    arm_team_state_t team; /* the team state it answered */
    char text[CAUSES_LEN];
    size_t len;
    int dropped; /* tokens that did not fit */
} cause_log_t;

static cause_log_t *g_causes = NULL;
_Static_assert(ARM_CHECK_PARTNER_OBSTACLE == ARM_AGENT_OBSTACLE &&
                   ARM_CHECK_PARTNER_WALL == ARM_AGENT_WALL,
               "the checker names a contact's partner as the world's events do");

/* The plan the robots tracked, by status and guarantee. */
static const char *contact_plan_name(const arm_plan_t *p) {
    switch (p->status) {
    case ARM_PLAN_OPTIMAL:
    case ARM_PLAN_FEASIBLE:
        return p->guarantee == ARM_GUARANTEE_CONTINUOUS   ? "milp-continuous"
               : p->guarantee == ARM_GUARANTEE_PATHS      ? "milp-paths"
               : p->guarantee == ARM_GUARANTEE_FIRST_STEP ? "milp-first-step"
                                                          : "milp-samples";
    case ARM_PLAN_FALLBACK_SHIFTED: return "shifted";
    case ARM_PLAN_FALLBACK_BRAKE:
        return p->guarantee == ARM_GUARANTEE_NONE ? "brake-analytic" : "brake-milp";
    case ARM_PLAN_REJECTED_INPUT: return "rejected";
    case ARM_PLAN_DONE: return "done";
    }
    return "?";
}

static const char *contact_kind_name(int partner, int n_robots) {
    if (partner >= 0 && partner < n_robots) return "robot";
    if (partner == n_robots) return "human";
    return partner == ARM_AGENT_OBSTACLE ? "obstacle" : "wall";
}

/* Classify the collision events the world holds (those of the step the stored plan
 * answered); human_next: her cell at the instant that ended it. */
static void causes_take(cause_log_t *c, arm_cell_t human_next) {
    if (!c->have) return;
    const arm_world_t *w = &c->mission->world;
    const arm_event_t *ev;
    int n_ev = arm_world_events(w, &ev);
    for (int e = 0; e < n_ev; e++) {
        if (ev[e].type != ARM_EVENT_COLLISION || ev[e].step != c->team.step + 1) continue;
        arm_contact_report_t r;
        const char *cause = "?";
        bool inside = false;
        if (arm_check_contact(&c->mission->scn, &c->team, &c->plan, human_next, ev[e].agent_a,
                              ev[e].agent_b, w->metrics.set.tol_m, &r) == ARM_OK) {
            cause = arm_contact_cause_name(r.cause);
            inside = r.inside_at_start;
        }
        char tok[96];
        int n = snprintf(tok, sizeof tok, "%s%d:%d:%s:%s:%s%s", c->len ? " " : "", c->team.step,
                         ev[e].agent_a + 1, contact_kind_name(ev[e].agent_b, c->plan.n_robots),
                         cause, contact_plan_name(&c->plan), inside ? ":inside" : "");
        if (n > 0 && c->len + (size_t)n < sizeof c->text - 8) {
            memcpy(c->text + c->len, tok, (size_t)n + 1);
            c->len += (size_t)n;
        } else {
            c->dropped++;
        }
    }
    c->have = false;
}

int __real_arm_planner_step(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan);
int __wrap_arm_planner_step(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan);

int __wrap_arm_planner_step(arm_planner_t *p, const arm_team_state_t *team, arm_plan_t *plan) {
    cause_log_t *c = g_causes;
    if (c) causes_take(c, team->human_cell); /* the step before this one */
    double c0 = g_step_cpu ? thread_cpu_ms() : 0.0;
    int rc = __real_arm_planner_step(p, team, plan);
    if (rc == ARM_OK && g_step_cpu)
        fprintf(g_step_cpu, "%lld %d %d %.3f %.3f\n", g_mission_index, team->step,
                (int)plan->status, thread_cpu_ms() - c0,
                plan->predict_ms + plan->build_ms + plan->solve_ms);
    if (rc == ARM_OK && c) {
        c->plan = *plan;
        c->team = *team;
        c->have = true;
    }
    plan_stats_t *s = g_plan_stats;
    if (rc == ARM_OK && s) {
        s->n++;
        if ((int)plan->status >= 0 && (int)plan->status < 6) s->by_status[plan->status]++;
        s->nodes_total += plan->nodes;
        if (plan->nodes > s->nodes_max) s->nodes_max = plan->nodes;
        double step_ms = plan->predict_ms + plan->build_ms + plan->solve_ms;
        s->solve_ms_sum += plan->solve_ms;
        s->step_ms_sum += step_ms;
        if (plan->solve_ms > s->solve_ms_max) s->solve_ms_max = plan->solve_ms;
        if (step_ms > s->step_ms_max) s->step_ms_max = step_ms;
    }
    return rc;
}

/* ---- options -------------------------------------------------------------------------- */

typedef struct options {
    const char *scenario;
    const char *human_table;
    const char *airl_table;
    const char *out;
    arm_method_t method;
    bool have_method;
    long long missions;
    uint64_t seed;
    int shard, n_shards;
    arm_redundant_rule_t redundant_rule;
    arm_capture_rule_t capture_rule;
    arm_planner_model_t model;
    const char *without[CAMPAIGN_MAX_WITHOUT];
    int n_without;
    double human_epsilon;
    bool quiet;
    bool human_continuous, first_step_retry, no_sampled_retry; /* planner switches */
    int work_bound;       /* -1 the planner's default, 0 --no-work-bound, 1 --work-bound */
    int human_step_check; /* -1 the planner's default, 0 --no-human-step-check, 1 on */
    int robots;           /* 0 the scenario's robots, else this many (--robots) */
    const char *step_cpu; /* --step-cpu FILE, or NULL */
    double det_max_work;  /* --det-max-work W, or -1: the planner's default */
} options_t;

static void usage(FILE *f) {
    fprintf(f,
            "usage: armchair-campaign --scenario FILE --method M [options]\n"
            "  Runs Monte Carlo missions in this process (the sim's in-process runner, planner\n"
            "  in deterministic mode) and appends one CSV row per mission (docs/CAMPAIGN.md).\n"
            "options:\n"
            "  --scenario FILE     scenario file (required)\n"
            "  --method M          armchair | open-loop | no-support (required)\n"
            "  --missions N        missions of the whole campaign, indices 0..N-1 (default 1000)\n"
            "  --seed BASE         mission i uses seed BASE + i (default 1)\n"
            "  --shard i/n         run the missions with index = i mod n (default 0/1)\n"
            "  --out DIR           output folder, created if missing (default out/campaign)\n"
            "  --human-table FILE  pi* table (default data/tables/<name>.human.tbl when present,\n"
            "                      else tests/data/tables/<name>.heur.human.tbl)\n"
            "  --airl-table FILE   pi_hat table (default data/tables/<name>.airl.tbl when\n"
            "                      present, else tests/data/tables/<name>.heur.airl.tbl)\n"
            "  --redundant-rule R  allocated (default: a robot's visit counts when its plan\n"
            "                      allocates the target to it) | any-pass (any robot centre\n"
            "                      on a target captured by another agent)\n"
            "  --capture-rule R    allocated (default: a robot captures a target only when its\n"
            "                      plan allocates it) | any-pass (any robot centre in the cell)\n"
            "  --model M           ours (default) | paper (the paper's model as printed)\n"
            "  --without SWITCH    the model minus one switch (repeatable, after --model):\n"
            "                      continuous, sampled-retry, shifted-fallback,\n"
            "                      cut-connectivity, self-loop-guard, human-link-prev,\n"
            "                      sampled-check\n"
            "  --human-epsilon E   the simulated human takes a uniformly random action with\n"
            "                      probability E in [0, 1] at every step (seeded; default 0)\n"
            "  --human-continuous  planner: paths clear of the predicted human's swept body too\n"
            "  --first-step-retry  planner: the first-step retry before the sampled one\n"
            "  --no-sampled-retry  planner: no sampled retry (fallbacks instead)\n"
            "  --work-bound        planner: one deterministic work account per step, every\n"
            "                      LP stopped at its limit (work_bound; docs/PLANNER.md)\n"
            "  --no-work-bound     planner: without it (the session-5 behaviour)\n"
            "  --human-step-check  planner: a plan whose first step crosses the predicted\n"
            "                      human is solved again with her swept box on that step\n"
            "                      (human_step_check)\n"
            "  --no-human-step-check  planner: without that retry\n"
            "  --det-max-work W    planner: the deterministic work of a step, simplex\n"
            "                      iterations x rows, 0 = off (default 1e7)\n"
            "  --robots N          N robots (1..%d): the scenario's starts, then the free cells\n"
            "                      bench-planner adds (default: the scenario's robots)\n"
            "  --step-cpu FILE     append one line per plan: mission index, step, plan status,\n"
            "                      the step's CPU ms (arm_planner_step's thread) and wall ms\n"
            "  --quiet             no progress line\n"
            "  --help              this text\n"
            "output: DIR/<scenario>.<method>.shard-<i>-of-<n>.csv; a rerun skips the missions\n"
            "already there (same configuration only).\n"
            "exit status: 0 done, 1 a mission or a write failed, 2 bad usage or input\n",
            ARM_MAX_ROBOTS);
}

static int parse_shard(const char *s, int *i, int *n) {
    char *end = NULL;
    errno = 0;
    long a = strtol(s, &end, 10);
    if (errno || end == s || *end != '/') return -1;
    const char *t = end + 1;
    long b = strtol(t, &end, 10);
    if (errno || end == t || *end != '\0' || b < 1 || b > 100000 || a < 0 || a >= b) return -1;
    *i = (int)a;
    *n = (int)b;
    return 0;
}

static int parse_options(int argc, char **argv, options_t *o) {
    memset(o, 0, sizeof(*o));
    o->out = "out/campaign";
    arm_metrics_settings_t mdef;
    arm_metrics_default_settings(&mdef);
    o->redundant_rule = mdef.redundant_rule;
    o->capture_rule = mdef.capture_rule;
    o->model = ARM_PLANNER_MODEL_OURS;
    o->missions = 1000;
    o->seed = 1;
    o->shard = 0;
    o->n_shards = 1;
    o->work_bound = -1;
    o->human_step_check = -1;
    o->det_max_work = -1;
    enum {
        O_QUIET = 256,
        O_SCENARIO,
        O_HUMAN_TABLE,
        O_AIRL_TABLE,
        O_OUT,
        O_METHOD,
        O_REDUNDANT_RULE,
        O_CAPTURE_RULE,
        O_MODEL,
        O_WITHOUT,
        O_HUMAN_EPSILON,
        O_MISSIONS,
        O_SEED,
        O_SHARD,
        O_HUMAN_CONTINUOUS,
        O_FIRST_STEP_RETRY,
        O_NO_SAMPLED_RETRY,
        O_WORK_BOUND,
        O_NO_WORK_BOUND,
        O_HUMAN_STEP_CHECK,
        O_NO_HUMAN_STEP_CHECK,
        O_ROBOTS,
        O_STEP_CPU,
        O_DET_MAX_WORK
    };
    static const struct option options[] = {
        { "quiet", no_argument, NULL, O_QUIET },
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "human-table", required_argument, NULL, O_HUMAN_TABLE },
        { "airl-table", required_argument, NULL, O_AIRL_TABLE },
        { "out", required_argument, NULL, O_OUT },
        { "method", required_argument, NULL, O_METHOD },
        { "redundant-rule", required_argument, NULL, O_REDUNDANT_RULE },
        { "capture-rule", required_argument, NULL, O_CAPTURE_RULE },
        { "model", required_argument, NULL, O_MODEL },
        { "without", required_argument, NULL, O_WITHOUT },
        { "human-epsilon", required_argument, NULL, O_HUMAN_EPSILON },
        { "missions", required_argument, NULL, O_MISSIONS },
        { "seed", required_argument, NULL, O_SEED },
        { "shard", required_argument, NULL, O_SHARD },
        { "human-continuous", no_argument, NULL, O_HUMAN_CONTINUOUS },
        { "first-step-retry", no_argument, NULL, O_FIRST_STEP_RETRY },
        { "no-sampled-retry", no_argument, NULL, O_NO_SAMPLED_RETRY },
        { "work-bound", no_argument, NULL, O_WORK_BOUND },
        { "no-work-bound", no_argument, NULL, O_NO_WORK_BOUND },
        { "human-step-check", no_argument, NULL, O_HUMAN_STEP_CHECK },
        { "no-human-step-check", no_argument, NULL, O_NO_HUMAN_STEP_CHECK },
        { "robots", required_argument, NULL, O_ROBOTS },
        { "step-cpu", required_argument, NULL, O_STEP_CPU },
        { "det-max-work", required_argument, NULL, O_DET_MAX_WORK },
        { NULL, 0, NULL, 0 },
    };
    arm_cli_t c; /* core/cli.h */
    arm_cli_init(&c, "armchair-campaign", argc, argv, options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        const char *val = c.arg;
        long long v = 0;
        switch (id) {
        case ARM_CLI_HELP: usage(stdout); exit(0);
        case ARM_CLI_ERROR: return -1;
        case O_QUIET: o->quiet = true; break;
        case O_HUMAN_CONTINUOUS: o->human_continuous = true; break;
        case O_FIRST_STEP_RETRY: o->first_step_retry = true; break;
        case O_NO_SAMPLED_RETRY: o->no_sampled_retry = true; break;
        case O_WORK_BOUND: o->work_bound = 1; break;
        case O_NO_WORK_BOUND: o->work_bound = 0; break;
        case O_HUMAN_STEP_CHECK: o->human_step_check = 1; break;
        case O_NO_HUMAN_STEP_CHECK: o->human_step_check = 0; break;
        case O_STEP_CPU: o->step_cpu = val; break;
        case O_DET_MAX_WORK:
            if (arm_cli_real_arg(&c, 0.0, 1e12, &o->det_max_work)) return -1;
            break;
        case O_ROBOTS:
            if (arm_cli_int_arg(&c, 1, ARM_MAX_ROBOTS, &v)) return -1;
            o->robots = (int)v;
            break;
        case O_SCENARIO: o->scenario = val; break;
        case O_HUMAN_TABLE: o->human_table = val; break;
        case O_AIRL_TABLE: o->airl_table = val; break;
        case O_OUT: o->out = val; break;
        case O_METHOD:
            if (arm_method_parse(val, &o->method) != ARM_OK)
                return arm_cli_fail(&c, "expected armchair, open-loop or no-support, got '%s'",
                                    val);
            o->have_method = true;
            break;
        case O_REDUNDANT_RULE:
            if (arm_metrics_redundant_rule_parse(val, &o->redundant_rule) != ARM_OK)
                return arm_cli_fail(&c, "expected allocated or any-pass, got '%s'", val);
            break;
        case O_CAPTURE_RULE:
            if (arm_metrics_capture_rule_parse(val, &o->capture_rule) != ARM_OK)
                return arm_cli_fail(&c, "expected allocated or any-pass, got '%s'", val);
            break;
        case O_MODEL:
            if (arm_planner_model_parse(val, &o->model) != ARM_OK)
                return arm_cli_fail(&c, "expected ours or paper, got '%s'", val);
            break;
        case O_WITHOUT: {
            arm_planner_settings_t probe;
            arm_planner_default_settings(&probe);
            if (arm_planner_switch_set(&probe, val, false) != ARM_OK)
                return arm_cli_fail(&c,
                                    "unknown switch '%s' (continuous, sampled-retry, "
                                    "shifted-fallback, cut-connectivity, self-loop-guard, "
                                    "human-link-prev, sampled-check)",
                                    val);
            if (o->n_without >= CAMPAIGN_MAX_WITHOUT)
                return arm_cli_fail(&c, "at most %d", CAMPAIGN_MAX_WITHOUT);
            o->without[o->n_without++] = val;
            break;
        }
        case O_HUMAN_EPSILON:
            if (arm_cli_real_arg(&c, 0.0, 1.0, &o->human_epsilon)) return -1;
            break;
        case O_MISSIONS:
            if (arm_cli_int_arg(&c, 1, CAMPAIGN_MAX_MISSIONS, &v)) return -1;
            o->missions = v;
            break;
        case O_SEED:
            if (arm_cli_int_arg(&c, 0, LLONG_MAX - CAMPAIGN_MAX_MISSIONS, &v)) return -1;
            o->seed = (uint64_t)v;
            break;
        case O_SHARD:
            if (parse_shard(val, &o->shard, &o->n_shards))
                return arm_cli_fail(&c, "expected i/n with 0 <= i < n, got '%s'", val);
            break;
        default: return arm_cli_fail(&c, "not handled (a bug)");
        }
    }
    if (!o->scenario) {
        fprintf(stderr, "armchair-campaign: --scenario is required\n");
        return -1;
    }
    if (!o->have_method) {
        fprintf(stderr, "armchair-campaign: --method is required\n");
        return -1;
    }
    return 0;
}

/* ---- files ------------------------------------------------------------------------------ */

/* FNV-1a 64 of a whole file (ARM_OK), for the configuration fingerprint (not CRC-32: a
 * table ends with its own CRC-32, so the CRC-32 of every table file is the same residue). */
static int file_hash(const char *path, uint64_t *hash) {
    FILE *f = fopen(path, "rb");
    if (!f) return ARM_ERR_IO;
    uint8_t *buf = NULL;
    size_t len = 0, cap = 0;
    int rc = ARM_OK;
    for (;;) {
        if (len == cap) {
            size_t ncap = cap ? 2 * cap : 65536;
            uint8_t *nb = realloc(buf, ncap);
            if (!nb) {
                rc = ARM_ERR_NOMEM;
                break;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0) {
            if (ferror(f)) rc = ARM_ERR_IO;
            break;
        }
    }
    fclose(f);
    if (rc == ARM_OK) *hash = arm_fnv1a64(buf, len);
    free(buf);
    return rc;
}

static int mkdir_p(const char *path) {
    char tmp[1024];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof tmp) return -1;
    memcpy(tmp, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (tmp[i] == '/' || tmp[i] == '\0') {
            char c = tmp[i];
            tmp[i] = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
            tmp[i] = c;
        }
    }
    return 0;
}

/* ---- the row format --------------------------------------------------------------------- */

/* Column names; the order of write_row. Columns ending in _ms are wall/CPU timings (they
 * vary from run to run); every other column is a function of the configuration and seed. */
static const char *const k_columns =
    "index,seed,scenario,method,steps,end_status,n_targets,targets_total,targets_by_human,"
    "targets_by_robots,collisions_sample,collisions_strict,"
    "coll_sample_robot_robot,coll_sample_robot_human,coll_sample_robot_obstacle,"
    "coll_sample_robot_wall,coll_strict_robot_robot,coll_strict_robot_human,"
    "coll_strict_robot_obstacle,coll_strict_robot_wall,disconnections,redundant_visits,"
    "redundant_allocated,redundant_any_pass,human_deviations,instants,planner_fallbacks,plans,"
    "plans_optimal,plans_feasible,plans_fallback_shifted,"
    "plans_fallback_brake,plans_rejected_input,plans_done,nodes_total,nodes_max,human_return,"
    "events_lost,solve_mean_ms,solve_max_ms,plan_step_mean_ms,plan_step_max_ms,mission_wall_ms,"
    "mission_cpu_ms,plans_samples_only,plans_unguaranteed,strict_causes";

static double now_s(clockid_t clk) {
    struct timespec ts;
    clock_gettime(clk, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One CSV line into buf (with the newline); returns its length, or -1 when it does not fit. */
static int format_row(char *buf, size_t len, long long index, uint64_t seed, const char *scn,
                      arm_method_t method, const arm_mission_result_t *r, const plan_stats_t *ps,
                      double wall_ms, double cpu_ms, const char *causes) {
    const arm_metrics_counts_t *c = &r->counts;
    double np = ps->n > 0 ? (double)ps->n : 1.0;
    int n = snprintf(
        buf, len,
        "%lld,%" PRIu64
        ",%s,%s,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,"
        "%d,%d,%d,%d,%d,%d,%lld,%d,%.17g,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%s\n",
        index, seed, scn, arm_method_name(method), r->steps, (int)r->end_status, r->n_targets,
        r->targets_total, c->targets_by_human, c->targets_by_robots, c->collisions_sample,
        c->collisions_strict, c->collisions_sample_by_kind[ARM_COLL_ROBOT_ROBOT],
        c->collisions_sample_by_kind[ARM_COLL_ROBOT_HUMAN],
        c->collisions_sample_by_kind[ARM_COLL_ROBOT_OBSTACLE],
        c->collisions_sample_by_kind[ARM_COLL_ROBOT_WALL],
        c->collisions_strict_by_kind[ARM_COLL_ROBOT_ROBOT],
        c->collisions_strict_by_kind[ARM_COLL_ROBOT_HUMAN],
        c->collisions_strict_by_kind[ARM_COLL_ROBOT_OBSTACLE],
        c->collisions_strict_by_kind[ARM_COLL_ROBOT_WALL], c->disconnections, c->redundant_visits,
        c->redundant_allocated, c->redundant_any_pass, r->human_deviations, c->instants,
        r->planner_fallbacks, r->plans, ps->by_status[ARM_PLAN_OPTIMAL],
        ps->by_status[ARM_PLAN_FEASIBLE], ps->by_status[ARM_PLAN_FALLBACK_SHIFTED],
        ps->by_status[ARM_PLAN_FALLBACK_BRAKE], ps->by_status[ARM_PLAN_REJECTED_INPUT],
        ps->by_status[ARM_PLAN_DONE], ps->nodes_total, ps->nodes_max, r->human_return,
        r->events_lost, ps->solve_ms_sum / np, ps->solve_ms_max, ps->step_ms_sum / np,
        ps->step_ms_max, wall_ms, cpu_ms, r->plans_samples_only, r->plans_unguaranteed,
        causes[0] ? causes : "-");
    if (n < 0 || (size_t)n >= len) return -1;
    return n;
}

/* ---- resume ------------------------------------------------------------------------------ */

/* Read an existing row file: check its header against ours, mark the finished indices in
 * done[] (size missions; indices beyond are counted but ignored), cut a torn last line.
 * Returns 0, or -1 with a message on stderr (a mismatch, an unreadable file). */
static int load_existing(FILE *f, const char *path, const char *fingerprint, long long missions,
                         uint64_t base_seed, int shard, int n_shards, uint8_t *done,
                         long long *n_done) {
    char line[16384];
    long long lineno = 0;
    long good_end = 0; /* offset after the last complete line */
    bool saw_format = false, saw_config = false, saw_columns = false;
    *n_done = 0;
    rewind(f);
    while (fgets(line, sizeof line, f)) {
        size_t len = strlen(line);
        lineno++;
        if (len == 0 || line[len - 1] != '\n')
            break; /* torn last line (or an absurdly long one): cut below */
        line[len - 1] = '\0';
        if (lineno == 1) {
            if (strcmp(line, "# " CAMPAIGN_FORMAT) != 0) {
                fprintf(stderr,
                        "armchair-campaign: %s: not a campaign row file (first line "
                        "'%s')\n",
                        path, line);
                return -1;
            }
            saw_format = true;
        } else if (!strncmp(line, "# config ", 9)) {
            if (strcmp(line + 9, fingerprint) != 0) {
                fprintf(stderr,
                        "armchair-campaign: %s: written with another configuration:\n"
                        "  file: %s\n  this: %s\n"
                        "  (use another --out, or remove the file to start over)\n",
                        path, line + 9, fingerprint);
                return -1;
            }
            saw_config = true;
        } else if (line[0] == '#') {
            /* informational comment */
        } else if (!saw_columns) {
            if (strcmp(line, k_columns) != 0) {
                fprintf(stderr, "armchair-campaign: %s: unexpected column header\n", path);
                return -1;
            }
            saw_columns = true;
        } else {
            char *end = NULL;
            long long idx = strtoll(line, &end, 10);
            unsigned long long seed = 0;
            if (end == line || *end != ',' || sscanf(end + 1, "%llu", &seed) != 1 || idx < 0 ||
                idx % n_shards != shard || seed != base_seed + (uint64_t)idx) {
                fprintf(stderr, "armchair-campaign: %s:%lld: bad row (index, seed or shard)\n",
                        path, lineno);
                return -1;
            }
            if (idx < missions && !done[idx]) {
                done[idx] = 1;
                (*n_done)++;
            }
        }
        good_end = ftell(f);
    }
    if (ferror(f)) {
        fprintf(stderr, "armchair-campaign: %s: read error\n", path);
        return -1;
    }
    if (!saw_format || !saw_config || !saw_columns) {
        /* An empty or header-torn file: start it again. */
        good_end = 0;
    }
    if (fseek(f, 0, SEEK_END) == 0 && ftell(f) > good_end && good_end > 0)
        fprintf(stderr,
                "armchair-campaign: %s: a torn last line (%ld bytes, an interrupted "
                "write) cut; its mission runs again\n",
                path, ftell(f) - good_end);
    if (ftruncate(fileno(f), good_end) != 0) {
        fprintf(stderr, "armchair-campaign: %s: cannot cut the torn tail: %s\n", path,
                strerror(errno));
        return -1;
    }
    if (good_end == 0) {
        *n_done = 0;
        memset(done, 0, (size_t)missions);
    }
    if (fseek(f, 0, SEEK_END) != 0) return -1;
    return 0;
}

/* ---- progress ---------------------------------------------------------------------------- */

static void fmt_duration(char *buf, size_t len, double s) {
    if (!(s >= 0) || s > 1e8) {
        snprintf(buf, len, "?");
        return;
    }
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, len, "%ldh%02ldm%02lds", t / 3600, (t / 60) % 60, t % 60);
    else if (t >= 60)
        snprintf(buf, len, "%ldm%02lds", t / 60, t % 60);
    else
        snprintf(buf, len, "%lds", t);
}

typedef struct progress {
    bool tty, quiet;
    const char *label;
    long long todo;    /* missions to run in this invocation */
    long long resumed; /* already in the file */
    long long total;   /* missions of this shard */
    double t0, last_print;
} progress_t;

static void progress_show(progress_t *p, long long ran, bool final) {
    if (p->quiet) return;
    double t = now_s(CLOCK_MONOTONIC);
    if (!final && !p->tty && t - p->last_print < 10.0) return;
    p->last_print = t;
    double el = t - p->t0;
    double rate = el > 0 ? (double)ran / el : 0.0;
    char eta[32], elapsed[32];
    fmt_duration(eta, sizeof eta, rate > 0 ? (double)(p->todo - ran) / rate : -1.0);
    fmt_duration(elapsed, sizeof elapsed, el);
    int width = 24;
    long long doneall = p->resumed + ran;
    int fill = p->total > 0 ? (int)((double)width * (double)doneall / (double)p->total) : width;
    char bar[32];
    for (int i = 0; i < width; i++) bar[i] = i < fill ? '#' : '.';
    bar[width] = '\0';
    fprintf(stderr,
            "%s%s [%s] %lld/%lld missions (%lld resumed), %.3f missions/s, "
            "elapsed %s, ETA %s%s",
            p->tty ? "\r" : "", p->label, bar, doneall, p->total, p->resumed, rate, elapsed,
            final ? "0s" : eta, p->tty && !final ? "  " : "\n");
    fflush(stderr);
}

/* ---- more robots ------------------------------------------------------------------------ */

/* n robots on s (--robots): the scenario's first n starts, then the free cells that
 * bench-planner's robot_starts adds, in its order (not an obstacle, a target, the terminal
 * or under the human's safety box at her start; one cell clear of every start so far).
 * ARM_OK, or ARM_ERR_INVALID when the list runs out. */
static int more_robots(arm_scenario_t *s, int n, char *err, size_t errlen) {
    static const int extra[][2] = { { 0, 3 }, { 3, 6 }, { 6, 0 }, { 0, 6 }, { 5, 2 },
                                    { 3, 3 }, { 1, 5 }, { 6, 2 }, { 5, 6 } };
    int k = n < s->n_robots ? n : s->n_robots;
    arm_box_t hb = arm_geom_human_safety_box(&s->params, arm_cell_x_m(s->human_start),
                                             arm_cell_y_m(s->human_start));
    for (size_t e = 0; k < n && e < sizeof extra / sizeof extra[0]; e++) {
        arm_cell_t c = { extra[e][0], extra[e][1] };
        if (arm_scenario_is_obstacle(s, c) || arm_scenario_target_at(s, c) >= 0 ||
            arm_cell_eq(c, s->terminal) || arm_geom_box_interior(hb, c.c + 0.5, c.r + 0.5, 0))
            continue;
        bool clash = false;
        for (int j = 0; j < k; j++)
            if (abs(s->robot_start[j].c - c.c) < 1 && abs(s->robot_start[j].r - c.r) < 1)
                clash = true;
        if (!clash) s->robot_start[k++] = c;
    }
    if (k < n) {
        snprintf(err, errlen, "--robots %d: only %d start cells on %s", n, k, s->name);
        return ARM_ERR_INVALID;
    }
    s->n_robots = n;
    return ARM_OK;
}

/* ---- main -------------------------------------------------------------------------------- */

static volatile sig_atomic_t g_stop = 0;

/* A mission in progress stops at its next step and its solve at its next callback
 * (mission settings' stop); the backstop exits if the process still runs 1 s later. A row
 * is written and flushed whole after its mission: an interrupted mission
 * has none, and a torn row (a full disk) is cut when the campaign resumes. */
static void on_alarm(int sig) {
    (void)sig;
    static const char msg[] = "armchair-campaign: still running 1 s after the signal: exit\n";
    if (write(2, msg, sizeof msg - 1) < 0) { /* nothing to do */
    }
    _exit(1);
}

static void on_signal(int sig) {
    (void)sig;
    if (!g_stop) alarm(1);
    g_stop = 1;
}

int main(int argc, char **argv) {
    static arm_scenario_t scn;
    static arm_mission_t mission;
    static cause_log_t causes;
    options_t o;
    char err[ARM_ERRMSG_LEN];
    char path_pi[512], path_hat[512], path_out[1200], fingerprint[1024], label[256];
    arm_policy_table_t pi_star, pi_hat;
    memset(&pi_star, 0, sizeof pi_star);
    memset(&pi_hat, 0, sizeof pi_hat);
    int status = 0;
    FILE *out = NULL;
    uint8_t *done = NULL;
    bool mission_ready = false;

    if (parse_options(argc, argv, &o) != 0) return 2; /* one line naming the problem is printed */
    if (arm_scenario_load(&scn, o.scenario, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-campaign: %s\n", err);
        return 2;
    }
    const char *tpi = arm_policy_table_default_path(o.human_table, scn.name, ARM_POLICY_HUMAN, true,
                                                    path_pi, sizeof path_pi);
    int trc = arm_policy_table_load(&pi_star, tpi, &scn, ARM_POLICY_HUMAN, err, sizeof err);
    if (trc != ARM_OK) {
        arm_policy_table_missing_hint(trc, o.human_table, scn.name, ARM_POLICY_HUMAN, o.scenario,
                                      err, sizeof err);
        fprintf(stderr, "armchair-campaign: %s\n", err);
        return 2;
    }
    const char *that = NULL;
    if (o.method != ARM_METHOD_NO_SUPPORT) {
        that = arm_policy_table_default_path(o.airl_table, scn.name, ARM_POLICY_AIRL, true,
                                             path_hat, sizeof path_hat);
        trc = arm_policy_table_load(&pi_hat, that, &scn, ARM_POLICY_AIRL, err, sizeof err);
        if (trc != ARM_OK) {
            arm_policy_table_missing_hint(trc, o.airl_table, scn.name, ARM_POLICY_AIRL, o.scenario,
                                          err, sizeof err);
            fprintf(stderr, "armchair-campaign: %s\n", err);
            status = 2;
            goto out;
        }
    }
    if (o.robots > 0 && more_robots(&scn, o.robots, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-campaign: %s\n", err);
        status = 2;
        goto out;
    }
    uint64_t h_scn = 0, h_pi = 0, h_hat = 0;
    if (file_hash(o.scenario, &h_scn) != ARM_OK || file_hash(tpi, &h_pi) != ARM_OK ||
        (that && file_hash(that, &h_hat) != ARM_OK)) {
        fprintf(stderr, "armchair-campaign: cannot read the scenario or a table again\n");
        status = 2;
        goto out;
    }

    arm_mission_settings_t ms;
    arm_mission_default_settings(&ms);
    ms.method = o.method;
    ms.planner.deterministic = true;
    if (o.human_continuous) ms.planner.human_continuous = true;
    if (o.first_step_retry) ms.planner.first_step_retry = true;
    if (o.no_sampled_retry) ms.planner.sampled_retry = false;
    if (o.work_bound >= 0) ms.planner.work_bound = o.work_bound != 0;
    if (o.human_step_check >= 0) ms.planner.human_step_check = o.human_step_check != 0;
    if (o.det_max_work >= 0) ms.planner.det_max_work = o.det_max_work;
    ms.world.metrics.redundant_rule = o.redundant_rule;
    ms.world.metrics.capture_rule = o.capture_rule;
    ms.world.human_epsilon = o.human_epsilon;
    arm_planner_apply_model(&ms.planner, o.model);
    for (int k = 0; k < o.n_without; k++) arm_planner_switch_set(&ms.planner, o.without[k], false);
    ms.stop = &g_stop;
    int rc =
        arm_mission_init(&mission, &scn, &pi_star, that ? &pi_hat : NULL, &ms, err, sizeof err);
    if (rc != ARM_OK) {
        fprintf(stderr, "armchair-campaign: %s\n", err);
        status = 2;
        goto out;
    }
    mission_ready = true;
    {
        const arm_planner_settings_t *p = &mission.set.planner;
        const arm_world_settings_t *w = &mission.set.world;
        /* the model: its preset name (or "custom") and every switch, e.g.
         * continuous:1,sampled-retry:1,... (no-support has no planner: "-") */
        char switches[256] = "-";
        const char *model_label = "-";
        arm_planner_model_t mm;
        if (o.method != ARM_METHOD_NO_SUPPORT) {
            size_t at = 0;
            for (int k = 0; arm_planner_switch_name(k) && at < sizeof switches; k++)
                at += (size_t)snprintf(switches + at, sizeof switches - at, "%s%s:%d", k ? "," : "",
                                       arm_planner_switch_name(k),
                                       arm_planner_switch_get(p, arm_planner_switch_name(k)));
            model_label = arm_planner_settings_model(p, &mm) == ARM_OK ? arm_planner_model_name(mm)
                                                                       : "custom";
        }
        snprintf(fingerprint, sizeof fingerprint,
                 "scenario=%s scenario_fnv=%016" PRIx64 " method=%s base_seed=%" PRIu64
                 " shard=%d/%d human_fnv=%016" PRIx64 " airl_fnv=%016" PRIx64
                 " substeps=%d max_steps=%d planner=deterministic "
                 "horizon_max=%d det_max_nodes=%d det_max_iterations=%d mip_gap=%g "
                 "abs_gap=%g margin_m=%g redundant_rule=%s tol_m=%g capture_rule=%s "
                 "model=%s switches=%s human_epsilon=%g human_continuous=%d "
                 "first_step_retry=%d sampled_retry=%d det_max_work=%g work_bound=%d "
                 "robots=%d human_step_check=%d",
                 scn.name, h_scn, arm_method_name(o.method), o.seed, o.shard, o.n_shards, h_pi,
                 h_hat, w->substeps > 0 ? w->substeps : scn.params.substeps,
                 w->max_steps > 0 ? w->max_steps : scn.params.max_steps, p->horizon_max,
                 p->det_max_nodes, p->det_max_iterations, p->mip_gap, p->abs_gap, p->margin_m,
                 arm_metrics_redundant_rule_name(w->metrics.redundant_rule), w->metrics.tol_m,
                 arm_metrics_capture_rule_name(w->metrics.capture_rule), model_label, switches,
                 w->human_epsilon, p->human_continuous, p->first_step_retry, p->sampled_retry,
                 p->det_max_work, p->work_bound, scn.n_robots, p->human_step_check);
    }

    if (mkdir_p(o.out) != 0) {
        fprintf(stderr, "armchair-campaign: %s: cannot create: %s\n", o.out, strerror(errno));
        status = 2;
        goto out;
    }
    snprintf(path_out, sizeof path_out, "%s/%s.%s.shard-%d-of-%d.csv", o.out, scn.name,
             arm_method_name(o.method), o.shard, o.n_shards);
    out = fopen(path_out, "a+");
    if (!out) {
        fprintf(stderr, "armchair-campaign: %s: cannot open: %s\n", path_out, strerror(errno));
        status = 2;
        goto out;
    }
    if (flock(fileno(out), LOCK_EX | LOCK_NB) != 0) {
        fprintf(stderr, "armchair-campaign: %s: another campaign process writes it\n", path_out);
        status = 2;
        goto out;
    }
    done = calloc((size_t)o.missions, 1);
    if (!done) {
        fprintf(stderr, "armchair-campaign: out of memory\n");
        status = 1;
        goto out;
    }
    long long n_done = 0;
    if (load_existing(out, path_out, fingerprint, o.missions, o.seed, o.shard, o.n_shards, done,
                      &n_done) != 0) {
        status = 2;
        goto out;
    }
    /* from here every write is a whole record appended by one arm_afile_append (rows and
     * header lines never torn by a full disk; see core/atomic_file.h) */
    const bool new_file = ftell(out) == 0;
    if (new_file) {
        char head[4096 + sizeof fingerprint];
        int hn = snprintf(head, sizeof head,
                          "# " CAMPAIGN_FORMAT "\n# config %s\n"
                          "# tables human=%s airl=%s\n%s\n",
                          fingerprint, tpi, that ? that : "-", k_columns);
        if (hn < 0 || (size_t)hn >= sizeof head ||
            arm_afile_append(fileno(out), path_out, head, (size_t)hn, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-campaign: %s (no row file left)\n", err);
            unlink(path_out); /* it was ours and empty: no partial file */
            status = 1;
            goto out;
        }
    }

    long long shard_total = 0;
    for (long long i = o.shard; i < o.missions; i += o.n_shards) shard_total++;
    if (shard_total > n_done) {
        /* Which build wrote the rows that follow (the aggregation warns when the rows of
         * one group come from several builds: the code is not in the fingerprint). */
        uint64_t h_exe = 0;
        char host[128] = "?", when[32] = "?";
        (void)file_hash("/proc/self/exe", &h_exe);
        (void)gethostname(host, sizeof host - 1);
        time_t now = time(NULL);
        struct tm tmv;
        if (gmtime_r(&now, &tmv)) strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tmv);
        char run_line[512];
        int rn = snprintf(run_line, sizeof run_line,
                          "# run exe_fnv=%016" PRIx64 " host=%s "
                          "started=%s missions=%lld\n",
                          h_exe, host, when, o.missions);
        if (rn < 0 || (size_t)rn >= sizeof run_line ||
            arm_afile_append(fileno(out), path_out, run_line, (size_t)rn, err, sizeof err) !=
                ARM_OK) {
            fprintf(stderr, "armchair-campaign: %s\n", err);
            if (new_file) unlink(path_out); /* a header and no row: nothing worth keeping */
            status = 1;
            goto out;
        }
    }
    snprintf(label, sizeof label, "%s %s %d/%d", scn.name, arm_method_name(o.method), o.shard,
             o.n_shards);
    progress_t pg = { isatty(2) != 0,         o.quiet, label,
                      shard_total - n_done,   n_done,  shard_total,
                      now_s(CLOCK_MONOTONIC), 0.0 };
    if (!o.quiet)
        fprintf(stderr, "armchair-campaign: %s -> %s (pi* %s, pi_hat %s)\n", label, path_out, tpi,
                that ? that : "-");

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = on_alarm;
    sigaction(SIGALRM, &sa, NULL);

    if (o.step_cpu) {
        g_step_cpu = fopen(o.step_cpu, "a");
        if (!g_step_cpu) {
            fprintf(stderr, "armchair-campaign: --step-cpu %s: cannot open: %s\n", o.step_cpu,
                    strerror(errno));
            status = 2;
            goto out;
        }
    }
    long long ran = 0;
    double cpu0 = now_s(CLOCK_PROCESS_CPUTIME_ID), wall0 = now_s(CLOCK_MONOTONIC);
    progress_show(&pg, 0, false);
    for (long long i = o.shard; i < o.missions && !g_stop; i += o.n_shards) {
        if (done[i]) continue;
        uint64_t seed = o.seed + (uint64_t)i;
        arm_mission_result_t res;
        plan_stats_t ps;
        memset(&res, 0, sizeof res);
        memset(&ps, 0, sizeof ps);
        double w0 = now_s(CLOCK_MONOTONIC), c0 = now_s(CLOCK_PROCESS_CPUTIME_ID);
        g_plan_stats = &ps;
        causes.mission = &mission;
        causes.have = false;
        causes.len = 0;
        causes.text[0] = '\0';
        causes.dropped = 0;
        g_causes = &causes;
        g_mission_index = i;
        rc = arm_mission_run(&mission, seed, (int64_t)seed, NULL, &res, err, sizeof err);
        if (rc == ARM_OK) causes_take(&causes, mission.world.human.pos); /* the last step */
        if (causes.dropped)
            snprintf(causes.text + causes.len, sizeof causes.text - causes.len, " +%d",
                     causes.dropped);
        g_causes = NULL;
        g_plan_stats = NULL;
        double wall_ms = 1e3 * (now_s(CLOCK_MONOTONIC) - w0);
        double cpu_ms = 1e3 * (now_s(CLOCK_PROCESS_CPUTIME_ID) - c0);
        if (rc != ARM_OK && g_stop) break; /* interrupted: no row; "stopped by a signal" below */
        if (rc != ARM_OK) {
            fprintf(stderr, "%sarmchair-campaign: mission %lld (seed %" PRIu64 "): %s (%s)\n",
                    pg.tty ? "\n" : "", i, seed, err, arm_strerror(rc));
            status = 1;
            break;
        }
        char row[2048 + CAUSES_LEN];
        int n = format_row(row, sizeof row, i, seed, scn.name, o.method, &res, &ps, wall_ms, cpu_ms,
                           causes.text);
        if (n < 0) {
            fprintf(stderr, "%sarmchair-campaign: mission %lld: row too long\n", pg.tty ? "\n" : "",
                    i);
            status = 1;
            break;
        }
        if (arm_afile_append(fileno(out), path_out, row, (size_t)n, err, sizeof err) != ARM_OK) {
            fprintf(stderr,
                    "%sarmchair-campaign: %s; the rows before it are complete, a rerun "
                    "resumes at mission %lld\n",
                    pg.tty ? "\n" : "", err, i);
            status = 1;
            break;
        }
        ran++;
        if (g_step_cpu) fflush(g_step_cpu); /* a mission's lines whole, for a reader meanwhile */
        progress_show(&pg, ran, false);
    }
    double wall = now_s(CLOCK_MONOTONIC) - wall0, cpu = now_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0;
    if (!o.quiet) {
        progress_show(&pg, ran, true);
        fprintf(stderr,
                "armchair-campaign: %s: %lld missions run in %.1f s wall, %.1f s CPU: %.3f "
                "missions/s, %.3f missions per CPU-second\n",
                label, ran, wall, cpu, wall > 0 ? (double)ran / wall : 0.0,
                cpu > 0 ? (double)ran / cpu : 0.0);
    }
    if (status == 0 && g_stop) {
        fprintf(stderr,
                "armchair-campaign: stopped by a signal after %lld missions; rerun to "
                "resume\n",
                ran);
        status = 1;
    }
out:
    if (g_step_cpu && fclose(g_step_cpu) != 0 && status == 0) {
        fprintf(stderr, "armchair-campaign: --step-cpu %s: close failed\n", o.step_cpu);
        status = 1;
    }
    free(done);
    if (out && fclose(out) != 0 && status == 0) {
        fprintf(stderr, "armchair-campaign: %s: close failed\n", path_out);
        status = 1;
    }
    if (mission_ready) arm_mission_destroy(&mission);
    arm_policy_table_destroy(&pi_hat);
    arm_policy_table_destroy(&pi_star);
    return status;
}
