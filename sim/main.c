/*
 * armchair-sim: the simulator process (docs/SYSTEM.md "armchair-sim").
 *
 *   armchair-sim --scenario FILE [--table FILE] [--seed N] [--method M] [--no-robots]
 *                [--lockstep | --realtime] [--substeps S] [--max-steps N] [--lcm-url URL]
 *                [--summary FILE] [--dump FILE] [--mission-id N] [--peer-timeout-s S]
 *                [--retry-s S] [--cmd-timeout-ms T] [--plan-timeout-ms T] [--missions N]
 *                [--key FILE | --insecure] [--quiet] [--describe]
 *                [--in-process [--airl-table FILE] [--deterministic]] [--verbose] [--help]
 *                [--capture-rule allocated|any-pass] [--human-epsilon E]
 *                [--model ours|paper] [--without SWITCH]...  (the last two: in-process)
 *
 * Owns the clock and the world (sim/world.h); over LCM (sim/lcm_io.h) it publishes
 * TEAM_STATE, ROBOT_STATE_<i>, MISSION_EVENT and MISSION_SUMMARY and listens to PLAN and
 * ROBOT_CMD_<i>; with --in-process it runs the same mission by library calls (sim/mission.h).
 * Exit status: 0 the mission ran to its end; 1 it was stopped (a peer never answered, an
 * LCM failure, a signal); 2 bad usage or input.
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/cli.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "sim/lcm_io.h"
#include "sim/mission.h"

/* File scope, for the signal handlers only: the stop flag, and the summary's temporary
 * file, which the backstop removes. */
static volatile sig_atomic_t g_stop = 0;
static arm_afile_t g_summary_file;

/* The backstop: still running ARM_STOP_BACKSTOP_S after a signal (a long LP no callback
 * interrupts): remove the temporary summary (unlink is async-signal-safe) and exit 1, so
 * that what the sim writes is complete or absent either way. */
#define ARM_STOP_BACKSTOP_S 1
static void on_alarm(int sig) {
    (void)sig;
    if (g_summary_file.f) unlink(g_summary_file.tmp);
    static const char msg[] = "armchair-sim: still running 1 s after the signal: exit\n";
    if (write(2, msg, sizeof msg - 1) < 0) { /* nothing to do */
    }
    _exit(1);
}

static void on_signal(int sig) {
    (void)sig;
    if (!g_stop) alarm(ARM_STOP_BACKSTOP_S);
    g_stop = 1;
}

typedef struct options {
    const char *scenario;
    const char *table;
    const char *airl_table;
    const char *lcm_url;
    const char *summary;
    const char *dump;
    uint64_t seed;
    arm_method_t method;
    bool no_robots;
    bool realtime;
    bool in_process;
    bool deterministic;
    bool verbose;
    bool describe;
    int substeps;
    int max_steps;
    int64_t mission_id;
    double peer_timeout_s;
    double retry_s;
    int cmd_timeout_ms;
    int cmd_hold_ms;
    int cmd_retry_ms;
    int plan_retry_ms;
    int plan_timeout_ms;
    int pace_ms;
    int missions;
    bool quiet;
    arm_msg_auth_settings_t auth; /* --key FILE / --insecure (over LCM only) */
    /* the paper configuration and the deviating human (docs/SYSTEM.md, CAMPAIGN.md) */
    arm_capture_rule_t capture_rule;
    double human_epsilon;
    arm_planner_model_t model;
    const char *without[8];
    int n_without;
} options_t;

static void usage(FILE *f) {
    fprintf(
        f,
        "usage: armchair-sim --scenario FILE [options]\n"
        "  Simulates one ARMCHAIR mission: the human from pi*, the robots from their\n"
        "  ROBOT_CMDs; publishes TEAM_STATE, ROBOT_STATE_<i>, MISSION_EVENT, MISSION_SUMMARY.\n"
        "options:\n"
        "  --scenario FILE     scenario file (required)\n"
        "  --table FILE        pi* table (default data/tables/<name>.human.tbl, else the\n"
        "                      fixture tests/data/tables/<name>.heur.human.tbl)\n"
        "  --seed N            mission seed, the human's actions (default 1)\n"
        "  --method M          armchair | open-loop | no-support (default armchair); the\n"
        "                      sim only records it, except no-support = --no-robots\n"
        "  --no-robots         no robot support: no robots, no planner, no firmware\n"
        "  --lockstep          wait for PLAN(k) and every ROBOT_CMD of a substep (default)\n"
        "  --realtime          keep wall-clock time; late messages are late\n"
        "  --substeps S        physics substeps per step (default: the scenario's, 10)\n"
        "  --max-steps N       episode limit (default: the scenario's, 30)\n"
        "  --lcm-url URL       LCM provider (default $LCM_DEFAULT_URL or udpm default)\n"
        "  --summary FILE      write the mission's metrics as JSON\n"
        "  --dump FILE         write the trajectory dump (docs/SYSTEM.md)\n"
        "  --mission-id N      mission id (default: from the clock)\n"
        "  --peer-timeout-s S  lockstep: longest wait for one PLAN / ROBOT_CMD (default %g)\n"
        "  --retry-s S         lockstep: repeat TEAM_STATE(0) every S s until PLAN(0)\n"
        "                      (default 0 = never; peers should listen before the start)\n"
        "  --cmd-timeout-ms T  lockstep: a robot that has not answered a state within T ms\n"
        "                      is braked by the sim and counted, and the mission goes on\n"
        "                      (default 0 = off: the peer timeout stops the mission)\n"
        "  --cmd-retry-ms R    lockstep: publish the state again to a robot that has not\n"
        "                      answered within R ms, until the command timeout (default 0)\n"
        "  --plan-retry-ms R   lockstep: publish TEAM_STATE(k) again every R ms until PLAN(k)\n"
        "                      or the plan timeout (default 0)\n"
        "  --cmd-hold-ms T     a missing command: the robot's last tracking command at most\n"
        "                      T ms old is held, else the sim brakes it (default T/2)\n"
        "  --plan-timeout-ms T lockstep: no PLAN(k) within T ms: counted, the step goes on\n"
        "                      without it (default 0 = off: the peer timeout stops it)\n"
        "  --pace-ms P         lockstep: each step lasts at least P ms of wall time, so that\n"
        "                      a test can act at a given step (default 0: no pacing)\n"
        "  --missions N        run N missions back to back on the same LCM subscriptions,\n"
        "                      mission i (0-based) with seed + i and mission id + i\n"
        "                      (default 1); a line per mission on stdout\n"
        "  --quiet             no rejection / fault lines on stderr\n"
        "  --key FILE          over LCM: the mission's key (64 hex digits, mode 0600;\n"
        "                      docs/SECURITY.md): every message published is signed, every\n"
        "                      PLAN and ROBOT_CMD must carry a valid MAC of its one sender and\n"
        "                      a fresh counter (else refused, counted per reason in the\n"
        "                      summary's \"auth\", never used). One of --key and --insecure is\n"
        "                      required over LCM.\n"
        "  --insecure          over LCM: no signing, no verification (the summary says so)\n"
        "  --in-process        no LCM: planner and firmware by library calls\n"
        "  --airl-table FILE   in-process: pi_hat table (default data/tables/<name>.airl.tbl,\n"
        "                      else tests/data/tables/<name>.heur.airl.tbl)\n"
        "  --deterministic     in-process: planner limited by work, as armchair-planner\n"
        "                      --deterministic\n"
        "  --verbose           one line per step on stderr\n"
        "  --capture-rule R    allocated (default: a robot captures a target only when the\n"
        "                      plan it tracks allocates it) | any-pass (any robot centre)\n"
        "  --human-epsilon E   the human takes a uniformly random action with probability\n"
        "                      E in [0, 1] at every step (seeded by --seed; default 0)\n"
        "  --model M           in-process: ours (default) | paper (the paper's model as\n"
        "                      printed; over LCM give armchair-planner --model)\n"
        "  --without SWITCH    in-process: the model minus one switch (repeatable)\n"
        "  --describe          print the scenario's name, robots, targets and the robots'\n"
        "                      bounds as shell assignments, and the tables picked; exit\n"
        "  --help              this text\n"
        "exit status: 0 mission complete, 1 stopped (peer timeout, LCM, signal), 2 bad input\n",
        ARM_LCM_IO_DEFAULT_PEER_TIMEOUT_US * 1e-6);
}

enum {
    O_NO_ROBOTS = 256,
    O_LOCKSTEP,
    O_REALTIME,
    O_IN_PROCESS,
    O_DETERMINISTIC,
    O_VERBOSE,
    O_DESCRIBE,
    O_QUIET,
    O_SCENARIO,
    O_TABLE,
    O_AIRL_TABLE,
    O_LCM_URL,
    O_SUMMARY,
    O_DUMP,
    O_SEED,
    O_METHOD,
    O_SUBSTEPS,
    O_MAX_STEPS,
    O_MISSION_ID,
    O_RETRY_S,
    O_CMD_TIMEOUT_MS,
    O_CMD_RETRY_MS,
    O_PLAN_RETRY_MS,
    O_CMD_HOLD_MS,
    O_PLAN_TIMEOUT_MS,
    O_PACE_MS,
    O_MISSIONS,
    O_CAPTURE_RULE,
    O_HUMAN_EPSILON,
    O_MODEL,
    O_WITHOUT,
    O_PEER_TIMEOUT_S
};

static const struct option sim_options[] = {
    { "no-robots", no_argument, NULL, O_NO_ROBOTS },
    { "lockstep", no_argument, NULL, O_LOCKSTEP },
    { "realtime", no_argument, NULL, O_REALTIME },
    { "in-process", no_argument, NULL, O_IN_PROCESS },
    { "deterministic", no_argument, NULL, O_DETERMINISTIC },
    { "verbose", no_argument, NULL, O_VERBOSE },
    { "describe", no_argument, NULL, O_DESCRIBE },
    { "quiet", no_argument, NULL, O_QUIET },
    { "scenario", required_argument, NULL, O_SCENARIO },
    { "table", required_argument, NULL, O_TABLE },
    { "airl-table", required_argument, NULL, O_AIRL_TABLE },
    { "lcm-url", required_argument, NULL, O_LCM_URL },
    { "summary", required_argument, NULL, O_SUMMARY },
    { "dump", required_argument, NULL, O_DUMP },
    { "seed", required_argument, NULL, O_SEED },
    { "method", required_argument, NULL, O_METHOD },
    { "substeps", required_argument, NULL, O_SUBSTEPS },
    { "max-steps", required_argument, NULL, O_MAX_STEPS },
    { "mission-id", required_argument, NULL, O_MISSION_ID },
    { "retry-s", required_argument, NULL, O_RETRY_S },
    { "cmd-timeout-ms", required_argument, NULL, O_CMD_TIMEOUT_MS },
    { "cmd-retry-ms", required_argument, NULL, O_CMD_RETRY_MS },
    { "plan-retry-ms", required_argument, NULL, O_PLAN_RETRY_MS },
    { "cmd-hold-ms", required_argument, NULL, O_CMD_HOLD_MS },
    { "plan-timeout-ms", required_argument, NULL, O_PLAN_TIMEOUT_MS },
    { "pace-ms", required_argument, NULL, O_PACE_MS },
    { "missions", required_argument, NULL, O_MISSIONS },
    { "capture-rule", required_argument, NULL, O_CAPTURE_RULE },
    { "human-epsilon", required_argument, NULL, O_HUMAN_EPSILON },
    { "model", required_argument, NULL, O_MODEL },
    { "without", required_argument, NULL, O_WITHOUT },
    { "peer-timeout-s", required_argument, NULL, O_PEER_TIMEOUT_S },
    ARM_MSG_AUTH_CLI_OPTIONS,
    { NULL, 0, NULL, 0 },
};

static int parse_options(int argc, char **argv, options_t *o) {
    memset(o, 0, sizeof(*o));
    o->seed = 1;
    o->method = ARM_METHOD_ARMCHAIR;
    o->mission_id = -1;
    o->peer_timeout_s = ARM_LCM_IO_DEFAULT_PEER_TIMEOUT_US * 1e-6;
    o->missions = 1;
    arm_msg_auth_default_settings(&o->auth);
    arm_cli_t c;
    arm_cli_init(&c, "armchair-sim", argc, argv, sim_options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        const char *val = c.arg;
        long long v = 0;
        if (arm_msg_auth_cli_option(&o->auth, id, val)) continue;
        switch (id) {
        case ARM_CLI_HELP: usage(stdout); exit(0);
        case ARM_CLI_ERROR: return -1;
        case O_NO_ROBOTS: o->no_robots = true; break;
        case O_LOCKSTEP: o->realtime = false; break;
        case O_REALTIME: o->realtime = true; break;
        case O_IN_PROCESS: o->in_process = true; break;
        case O_DETERMINISTIC: o->deterministic = true; break;
        case O_VERBOSE: o->verbose = true; break;
        case O_DESCRIBE: o->describe = true; break;
        case O_QUIET: o->quiet = true; break;
        case O_SCENARIO: o->scenario = val; break;
        case O_TABLE: o->table = val; break;
        case O_AIRL_TABLE: o->airl_table = val; break;
        case O_LCM_URL: o->lcm_url = val; break;
        case O_SUMMARY: o->summary = val; break;
        case O_DUMP: o->dump = val; break;
        case O_SEED:
            if (arm_cli_int_arg(&c, 0, LLONG_MAX, &v)) return -1;
            o->seed = (uint64_t)v;
            break;
        case O_METHOD:
            if (arm_method_parse(val, &o->method) != ARM_OK)
                return arm_cli_fail(&c, "expected armchair, open-loop or no-support, got '%s'",
                                    val);
            break;
        case O_SUBSTEPS:
            if (arm_cli_intv_arg(&c, 1, ARM_WORLD_MAX_SUBSTEPS, &o->substeps)) return -1;
            break;
        case O_MAX_STEPS:
            if (arm_cli_intv_arg(&c, 1, 1000, &o->max_steps)) return -1;
            break;
        case O_MISSION_ID:
            if (arm_cli_int_arg(&c, 0, LLONG_MAX, &v)) return -1;
            o->mission_id = v;
            break;
        case O_RETRY_S:
            if (arm_cli_int_arg(&c, 0, 3600, &v)) return -1;
            o->retry_s = (double)v;
            break;
        case O_CMD_TIMEOUT_MS:
            if (arm_cli_intv_arg(&c, 0, 3600000, &o->cmd_timeout_ms)) return -1;
            break;
        case O_CMD_RETRY_MS:
            if (arm_cli_intv_arg(&c, 0, 3600000, &o->cmd_retry_ms)) return -1;
            break;
        case O_PLAN_RETRY_MS:
            if (arm_cli_intv_arg(&c, 0, 3600000, &o->plan_retry_ms)) return -1;
            break;
        case O_CMD_HOLD_MS:
            if (arm_cli_intv_arg(&c, 0, 3600000, &o->cmd_hold_ms)) return -1;
            break;
        case O_PLAN_TIMEOUT_MS:
            if (arm_cli_intv_arg(&c, 0, 3600000, &o->plan_timeout_ms)) return -1;
            break;
        case O_PACE_MS:
            if (arm_cli_intv_arg(&c, 0, 60000, &o->pace_ms)) return -1;
            break;
        case O_MISSIONS:
            if (arm_cli_intv_arg(&c, 1, 1000000, &o->missions)) return -1;
            break;
        case O_CAPTURE_RULE:
            if (arm_metrics_capture_rule_parse(val, &o->capture_rule) != ARM_OK)
                return arm_cli_fail(&c, "expected allocated or any-pass, got '%s'", val);
            break;
        case O_HUMAN_EPSILON:
            if (arm_cli_real_arg(&c, 0.0, 1.0, &o->human_epsilon)) return -1;
            break;
        case O_MODEL:
            if (arm_planner_model_parse(val, &o->model) != ARM_OK)
                return arm_cli_fail(&c, "expected ours or paper, got '%s'", val);
            break;
        case O_WITHOUT: {
            arm_planner_settings_t probe;
            arm_planner_default_settings(&probe);
            if (arm_planner_switch_set(&probe, val, false) != ARM_OK || o->n_without >= 8)
                return arm_cli_fail(&c, "unknown switch '%s' (or more than 8)", val);
            o->without[o->n_without++] = val;
            break;
        }
        case O_PEER_TIMEOUT_S:
            if (arm_cli_int_arg(&c, 1, 3600, &v)) return -1;
            o->peer_timeout_s = (double)v;
            break;
        default: return arm_cli_fail(&c, "not handled (a bug)");
        }
    }
    if (!o->scenario) {
        fprintf(stderr, "armchair-sim: --scenario is required\n");
        return -1;
    }
    if ((o->model != ARM_PLANNER_MODEL_OURS || o->n_without > 0) && !o->in_process) {
        fprintf(stderr, "armchair-sim: --model and --without choose the in-process planner; "
                        "over LCM give them to armchair-planner\n");
        return -1;
    }
    if (o->missions > 1 && o->in_process) {
        fprintf(stderr, "armchair-sim: --missions is for the LCM host, not --in-process\n");
        return -1;
    }
    if (o->method == ARM_METHOD_NO_SUPPORT) o->no_robots = true;
    if (o->no_robots) o->method = ARM_METHOD_NO_SUPPORT;
    return 0;
}

static int64_t clock_mission_id(void) {
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return ((int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000) ^ ((int64_t)getpid() << 40);
}

static void print_result(FILE *f, const arm_mission_result_t *r, const char *scn,
                         arm_method_t method, uint64_t seed) {
    const arm_metrics_counts_t *c = &r->counts;
    fprintf(f,
            "armchair-sim: %s %s seed %" PRIu64 ": %d steps (%s), targets %d/%d (human %d, "
            "robots %d), collisions %d sample / %d strict, disconnections %d, redundant "
            "visits %d, planner fallbacks %d, plans safe at the instants only %d, plans with "
            "no collision promise %d\n",
            scn, arm_method_name(method), seed, r->steps,
            r->end_status == ARM_WORLD_DONE_TERMINAL    ? "reached F"
            : r->end_status == ARM_WORLD_DONE_MAX_STEPS ? "max steps"
                                                        : "stopped",
            r->targets_total, r->n_targets, c->targets_by_human, c->targets_by_robots,
            c->collisions_sample, c->collisions_strict, c->disconnections, c->redundant_visits,
            r->planner_fallbacks, r->plans_samples_only, r->plans_unguaranteed);
}

/* A degraded mission (docs/RELIABILITY.md "Degraded missions"): one line with the reasons,
 * one per process at fault, on stderr ("armchair-sim: DEGRADED" is what run_mission.sh
 * looks for). */
static void report_degraded(const arm_mission_health_t *h, uint64_t seed) {
    if (!h->reasons) return;
    fprintf(stderr, "armchair-sim: DEGRADED mission (seed %" PRIu64 "):", seed);
    for (int k = 0; k < ARM_DEGRADED_N_REASONS; k++)
        if (h->reasons & (1u << k)) fprintf(stderr, " %s", arm_degraded_reason_name(k));
    fputc('\n', stderr);
    static char lines[ARM_MAX_FAULT_LINES][ARM_FAULT_LINE_LEN];
    const int n = arm_mission_health_faults(h, lines, ARM_MAX_FAULT_LINES);
    for (int k = 0; k < n; k++) fprintf(stderr, "armchair-sim: at fault: %s\n", lines[k]);
}

/* summary.json atomically (core/atomic_file.h): complete or absent, never partial. The
 * temporary file was created before the mission (af, so that a bad --summary path fails
 * at once); this writes, syncs and renames it. */
static int write_summary(const options_t *o, arm_afile_t *af, const arm_mission_result_t *r,
                         const char *scn, uint64_t seed, int64_t mission_id,
                         const arm_msg_auth_t *auth) {
    if (!o->summary) return 0;
    char err[ARM_ERRMSG_LEN];
    const char *mode = o->in_process ? "in-process" : (o->realtime ? "realtime" : "lockstep");
    char auth_json[ARM_ERRMSG_LEN];
    if (auth) arm_msg_auth_json(auth, auth_json, sizeof auth_json);
    (void)arm_mission_write_summary_auth(af->f, r, scn, o->method, seed, mission_id, mode,
                                         auth ? auth_json : NULL);
    if (arm_afile_commit(af, err, sizeof err) != ARM_OK) { /* ferror included */
        fprintf(stderr, "armchair-sim: --summary %s (no summary written)\n", err);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv) {
    /* large values in static storage, not on the stack */
    static arm_scenario_t scn;
    static arm_world_t world;
    static arm_lcm_io_t lio;
    static arm_mission_t mission;
    static arm_msg_auth_t auth;
    options_t o;
    char err[ARM_ERRMSG_LEN];
    char path_pi[512], path_hat[512];
    arm_policy_table_t pi_star, pi_hat;
    memset(&pi_star, 0, sizeof pi_star);
    memset(&pi_hat, 0, sizeof pi_hat);

    if (parse_options(argc, argv, &o) != 0)
        return 2; /* the one line naming the problem is printed */
    if (arm_scenario_load(&scn, o.scenario, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-sim: %s\n", err);
        return 2;
    }
    const char *tpath = arm_policy_table_default_path(o.table, scn.name, ARM_POLICY_HUMAN, true,
                                                      path_pi, sizeof path_pi);
    if (o.describe) {
        printf("name=%s\nn_robots=%d\nn_targets=%d\nsample_period_s=%.17g\nsubsteps=%d\n"
               "max_steps=%d\na_max_mps2=%.17g\nv_max_mps=%.17g\nhuman_table=%s\n",
               scn.name, scn.n_robots, scn.n_targets, scn.params.sample_period_s,
               scn.params.substeps, scn.params.max_steps, scn.params.a_max_mps2,
               scn.params.v_max_mps, tpath);
        printf("airl_table=%s\n",
               arm_policy_table_default_path(o.airl_table, scn.name, ARM_POLICY_AIRL, true,
                                             path_hat, sizeof path_hat));
        return 0;
    }
    int trc = arm_policy_table_load(&pi_star, tpath, &scn, ARM_POLICY_HUMAN, err, sizeof err);
    if (trc != ARM_OK) {
        arm_policy_table_missing_hint(trc, o.table, scn.name, ARM_POLICY_HUMAN, o.scenario, err,
                                      sizeof err);
        fprintf(stderr, "armchair-sim: %s\n", err);
        return 2;
    }
    if (o.mission_id < 0) o.mission_id = clock_mission_id() & INT64_MAX;
    if (!o.in_process) {
        if (arm_msg_auth_init(&auth, &o.auth, ARM_AUTH_SENDER_SIM, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-sim: %s\n", err);
            arm_policy_table_destroy(&pi_star);
            return 2;
        }
        if (auth.mode == ARM_MSG_AUTH_INSECURE)
            fprintf(stderr, "armchair-sim: --insecure: PLAN and ROBOT_CMD are not verified and "
                            "nothing is signed; the summary records it\n");
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = on_alarm;
    sigaction(SIGALRM, &sa, NULL);

    FILE *dump = NULL;
    if (o.dump && !(dump = fopen(o.dump, "w"))) {
        fprintf(stderr, "armchair-sim: %s: cannot open: %s\n", o.dump, strerror(errno));
        arm_policy_table_destroy(&pi_star);
        return 2;
    }
    arm_afile_t *const summary_file = &g_summary_file;
    if (o.summary && arm_afile_open(summary_file, o.summary, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-sim: --summary %s\n", err);
        if (dump) fclose(dump);
        arm_policy_table_destroy(&pi_star);
        return 2;
    }
    fprintf(stderr, "armchair-sim: scenario %s, pi* %s, seed %" PRIu64 ", method %s, %s\n",
            scn.name, tpath, o.seed, arm_method_name(o.method),
            o.in_process ? "in-process" : (o.realtime ? "real time" : "lockstep"));

    arm_mission_result_t res;
    memset(&res, 0, sizeof res);
    int status = 0, rc;
    if (o.in_process) {
        arm_mission_settings_t ms;
        arm_mission_default_settings(&ms);
        ms.method = o.method;
        ms.world.substeps = o.substeps;
        ms.world.max_steps = o.max_steps;
        ms.planner.deterministic = o.deterministic;
        ms.world.metrics.capture_rule = o.capture_rule;
        ms.world.human_epsilon = o.human_epsilon;
        arm_planner_apply_model(&ms.planner, o.model);
        for (int k = 0; k < o.n_without; k++)
            arm_planner_switch_set(&ms.planner, o.without[k], false);
        ms.stop = &g_stop; /* also the planner's: a solve in progress ends at once */
        const arm_policy_table_t *hat = NULL;
        if (o.method != ARM_METHOD_NO_SUPPORT) {
            const char *hpath = arm_policy_table_default_path(
                o.airl_table, scn.name, ARM_POLICY_AIRL, true, path_hat, sizeof path_hat);
            if ((rc = arm_policy_table_load(&pi_hat, hpath, &scn, ARM_POLICY_AIRL, err,
                                            sizeof err)) != ARM_OK) {
                arm_policy_table_missing_hint(rc, o.airl_table, scn.name, ARM_POLICY_AIRL,
                                              o.scenario, err, sizeof err);
                fprintf(stderr, "armchair-sim: %s\n", err);
                status = 2;
                goto out;
            }
            hat = &pi_hat;
            fprintf(stderr, "armchair-sim: pi_hat %s\n", hpath);
        }
        rc = arm_mission_init(&mission, &scn, &pi_star, hat, &ms, err, sizeof err);
        if (rc != ARM_OK) {
            fprintf(stderr, "armchair-sim: %s\n", err);
            status = 2;
            goto out;
        }
        rc = arm_mission_run(&mission, o.seed, o.mission_id, dump, &res, err, sizeof err);
        arm_mission_destroy(&mission);
        if (rc != ARM_OK && g_stop) {
            fprintf(stderr, "armchair-sim: stopped by a signal at step %d (no summary)\n",
                    mission.world.step);
            status = 1;
        } else if (rc != ARM_OK) {
            fprintf(stderr, "armchair-sim: %s (%s)\n", err, arm_strerror(rc));
            status = 1;
        }
    } else {
        lcm_t *lcm = lcm_create(o.lcm_url);
        if (!lcm) {
            fprintf(stderr,
                    "armchair-sim: cannot create LCM (url '%s'); on loopback run "
                    "`ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo`\n",
                    o.lcm_url ? o.lcm_url : "default");
            status = 1;
            goto out;
        }
        arm_lcm_io_settings_t ls;
        arm_lcm_io_default_settings(&ls);
        ls.realtime = o.realtime;
        ls.expect_plans = !o.no_robots;
        ls.peer_timeout_us = (int64_t)(o.peer_timeout_s * 1e6);
        ls.retry_us = (int64_t)(o.retry_s * 1e6);
        ls.cmd_timeout_us = (int64_t)o.cmd_timeout_ms * 1000;
        ls.plan_timeout_us = (int64_t)o.plan_timeout_ms * 1000;
        ls.cmd_hold_us = (int64_t)o.cmd_hold_ms * 1000;
        ls.cmd_retry_us = (int64_t)o.cmd_retry_ms * 1000;
        ls.plan_retry_us = (int64_t)o.plan_retry_ms * 1000;
        ls.pace_us = (int64_t)o.pace_ms * 1000;
        ls.verbose = o.verbose;
        ls.quiet = o.quiet;
        ls.auth = &auth;
        for (int mi = 0; mi < o.missions && status == 0; mi++) {
            arm_world_settings_t ws;
            arm_world_default_settings(&ws);
            ws.seed = o.seed + (uint64_t)mi;
            ws.mission_id = o.mission_id + mi;
            ws.substeps = o.substeps;
            ws.max_steps = o.max_steps;
            ws.no_robots = o.no_robots;
            ws.metrics.capture_rule = o.capture_rule;
            ws.human_epsilon = o.human_epsilon;
            rc = arm_world_init(&world, &scn, &pi_star, &ws, err, sizeof err);
            if (rc != ARM_OK) {
                fprintf(stderr, "armchair-sim: %s\n", err);
                status = 2;
                break;
            }
            if (mi == 0) {
                rc = arm_lcm_io_init(&lio, lcm, &world, &ls, err, sizeof err);
                if (rc != ARM_OK) {
                    fprintf(stderr, "armchair-sim: %s\n", err);
                    status = 1;
                    break;
                }
                lio.stop = &g_stop;
            } else {
                arm_lcm_io_new_mission(&lio, &world);
            }
            arm_mission_io_t io;
            arm_lcm_io_bind(&lio, &io);
            rc = arm_mission_drive(&world, &io, dump, &res);
            arm_lcm_io_health(&lio, &res.health);
            if (rc != ARM_OK) {
                fprintf(stderr, "armchair-sim: mission stopped at step %d: %s\n", world.step,
                        lio.err[0] ? lio.err : arm_strerror(rc));
                status = 1;
            } else if (arm_lcm_io_publish_summary(&lio, &res, scn.name, o.method, ws.seed) !=
                       ARM_OK) {
                fprintf(stderr, "armchair-sim: cannot publish MISSION_SUMMARY\n");
                status = 1;
            }
            const arm_lcm_io_stats_t *st = &lio.stats;
            fprintf(stderr,
                    "armchair-sim: published %" PRId64 " TEAM_STATE, %" PRId64
                    " ROBOT_STATE, %" PRId64 " events; received %" PRId64 " plans, %" PRId64
                    " commands; ignored %" PRId64 ", undecodable %" PRId64 ", rejected %" PRId64
                    " plans / %" PRId64 " commands, TEAM_STATE repeats %" PRId64
                    ", ROBOT_STATE repeats %" PRId64 ", late %" PRId64 ", missed %" PRId64
                    " plans / %" PRId64 " commands (held %" PRId64 ", braked %" PRId64
                    "), robot-steps not alive %" PRId64 "\n",
                    st->team_states, st->robot_states, st->events, st->plans, st->cmds, st->ignored,
                    st->garbage, st->rejected_plans, st->rejected_cmds, st->retries,
                    st->state_repeats, st->late_cmds, st->missed_plans, st->missed_cmds,
                    st->held_cmds, st->braked_cmds, st->dead_steps);
            if (st->missed_cmds > 0) {
                fprintf(stderr, "armchair-sim: commands replaced per robot:");
                for (int i = 0; i < world.n_robots; i++)
                    fprintf(stderr, " %d:%" PRId64, i + 1, st->missed_by_robot[i]);
                fputc('\n', stderr);
            }
            if (status == 0) report_degraded(&res.health, ws.seed);
            if (status == 0 && o.missions > 1) {
                print_result(stdout, &res, scn.name, o.method, ws.seed);
                fflush(stdout);
            }
        }
        if (lio.lcm) arm_lcm_io_drain(&lio, ARM_LCM_IO_DRAIN_US);
        char aline[ARM_ERRMSG_LEN];
        arm_msg_auth_format(&auth, aline, sizeof aline);
        fprintf(stderr, "armchair-sim: %s\n", aline);
        arm_lcm_io_cleanup(&lio);
        lcm_destroy(lcm);
        if (o.missions > 1) {
            if (status == 0 &&
                write_summary(&o, summary_file, &res, scn.name, o.seed + (uint64_t)(o.missions - 1),
                              o.mission_id + o.missions - 1, &auth) != 0)
                status = 1;
            goto out;
        }
    }
    if (status == 0) {
        print_result(stdout, &res, scn.name, o.method, o.seed);
        if (write_summary(&o, summary_file, &res, scn.name, o.seed, o.mission_id,
                          o.in_process ? NULL : &auth) != 0)
            status = 1;
    }
out:
    arm_afile_abort(summary_file); /* not committed: no summary (the temporary file goes) */
    if (dump && fclose(dump) != 0 && status == 0) status = 1;
    arm_policy_table_destroy(&pi_hat);
    arm_policy_table_destroy(&pi_star);
    arm_msg_auth_destroy(&auth);
    return status;
}
