/*
 * armchair-robot: one robot's firmware process.
 *
 *   armchair-robot --id I [--lcm-url URL] [--scenario FILE] [--kp K] [--kd K] [--a-max A]
 *                  [--v-max V] [--watchdog-s S] [--period-s T] [--quiet]
 *                  (--key FILE | --insecure) [--help]
 *
 * Settings: the defaults of firmware/controller.h, then the scenario's a_max_mps2,
 * v_max_mps and sample_period_s (command period T / 10 until measured; the sim's in-process
 * runner derives its controllers the same way), then the explicit options, whatever their
 * order on the command line.
 *
 * Subscribes PLAN and ROBOT_STATE_<I>, answers every robot state with one ROBOT_CMD_<I>
 * (firmware/robot_node.h, firmware/controller.h). Runs until SIGINT or SIGTERM, then prints
 * its counters to stderr and exits 0. Messages are verified and signed with the mission's
 * key (msg/msg_auth.h, docs/SECURITY.md) unless --insecure. Exit status 2: bad usage (a key
 * file others can read included); 1: LCM cannot start.
 */
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>

#include "core/cli.h"
#include "core/scenario.h"
#include "firmware/robot_node.h"

/* The one file-scope variable: a signal handler can reach nothing else. */
static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig) {
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f) {
    fprintf(
        f,
        "usage: armchair-robot --id I [options]\n"
        "  Firmware of robot I (1..%d): tracks its row of PLAN and answers every\n"
        "  ROBOT_STATE_<I> with one ROBOT_CMD_<I>.\n"
        "options:\n"
        "  --id I          robot id, 1..%d (required)\n"
        "  --lcm-url URL   LCM provider (default: $LCM_DEFAULT_URL or udpm default)\n"
        "  --scenario FILE take a_max, v_max and the period from this scenario file\n"
        "  --kp K          position gain, 1/s^2 (default %g)\n"
        "  --kd K          velocity gain, 1/s (default %g)\n"
        "  --a-max A       per-axis acceleration bound, m/s^2 (default %g)\n"
        "  --v-max V       speed bound, m/s (default %g)\n"
        "  --watchdog-s S  brake when the latest plan is older than S s (default %g)\n"
        "  --period-s T    sampling period of the plans, s (default %g)\n"
        "  --quiet         no rejection log on stderr\n"
        "  --key FILE      the mission's key (64 hex digits, mode 0600; docs/SECURITY.md):\n"
        "                  PLAN and ROBOT_STATE_<I> must carry a valid MAC of the planner / the\n"
        "                  sim and a fresh counter (else refused, counted, never used);\n"
        "                  ROBOT_CMD_<I> is signed. One of --key and --insecure is required.\n"
        "  --insecure      no signing, no verification (anyone on the network is obeyed)\n"
        "  --help          this text\n",
        ARM_MAX_ROBOTS, ARM_MAX_ROBOTS, ARM_CTRL_DEFAULT_KP_PER_S2, ARM_CTRL_DEFAULT_KD_PER_S,
        ARM_CTRL_DEFAULT_A_MAX_MPS2, ARM_CTRL_DEFAULT_V_MAX_MPS,
        ARM_CTRL_DEFAULT_WATCHDOG_US * 1e-6, ARM_CTRL_DEFAULT_PERIOD_S);
}

static int parse_double(const char *opt, const char *s, double *out) {
    return arm_cli_real("armchair-robot", opt, s, -DBL_MAX, DBL_MAX, out);
}

static int parse_int(const char *opt, const char *s, int *out) {
    long long v;
    if (arm_cli_int("armchair-robot", opt, s, INT_MIN, INT_MAX, &v) != 0) return -1;
    *out = (int)v;
    return 0;
}

/* Explicit options, applied over the defaults and the scenario. */
typedef struct cli_opts {
    int id;
    const char *url;
    const char *scenario;
    int quiet;
    arm_msg_auth_settings_t auth;
    bool has_kp, has_kd, has_a_max, has_v_max, has_watchdog, has_period;
    double kp, kd, a_max, v_max, watchdog_s, period_s;
} cli_opts_t;

static int build_settings(const cli_opts_t *o, arm_ctrl_settings_t *set) {
    arm_ctrl_default_settings(set);
    if (o->scenario) {
        static arm_scenario_t scn; /* ~1 KiB; static like the node */
        char err[ARM_ERRMSG_LEN];
        if (arm_scenario_load(&scn, o->scenario, err, sizeof(err)) != ARM_OK) {
            fprintf(stderr, "armchair-robot: %s\n", err);
            return -1;
        }
        set->a_max_mps2 = scn.params.a_max_mps2;
        set->v_max_mps = scn.params.v_max_mps;
        set->sample_period_s = scn.params.sample_period_s;
        set->cmd_period_s = scn.params.sample_period_s / 10.0;
    }
    if (o->has_kp) set->kp_per_s2 = o->kp;
    if (o->has_kd) set->kd_per_s = o->kd;
    if (o->has_a_max) set->a_max_mps2 = o->a_max;
    if (o->has_v_max) set->v_max_mps = o->v_max;
    if (o->has_watchdog) set->watchdog_us = llround(o->watchdog_s * 1e6);
    if (o->has_period) {
        set->sample_period_s = o->period_s;
        set->cmd_period_s = o->period_s / 10.0;
    }
    return 0;
}

int main(int argc, char **argv) {
    static arm_node_t node; /* ~60 KiB: static storage, not the stack */
    arm_ctrl_settings_t set;
    cli_opts_t o;
    memset(&o, 0, sizeof(o));
    arm_msg_auth_default_settings(&o.auth);

    enum {
        O_QUIET = 256,
        O_ID,
        O_LCM_URL,
        O_SCENARIO,
        O_KP,
        O_KD,
        O_A_MAX,
        O_V_MAX,
        O_WATCHDOG_S,
        O_PERIOD_S
    };
    static const struct option options[] = {
        { "quiet", no_argument, NULL, O_QUIET },
        { "id", required_argument, NULL, O_ID },
        { "lcm-url", required_argument, NULL, O_LCM_URL },
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "kp", required_argument, NULL, O_KP },
        { "kd", required_argument, NULL, O_KD },
        { "a-max", required_argument, NULL, O_A_MAX },
        { "v-max", required_argument, NULL, O_V_MAX },
        { "watchdog-s", required_argument, NULL, O_WATCHDOG_S },
        { "period-s", required_argument, NULL, O_PERIOD_S },
        ARM_MSG_AUTH_CLI_OPTIONS,
        { NULL, 0, NULL, 0 },
    };
    arm_cli_t cli; /* core/cli.h: a usage error is one line and exit 2 */
    arm_cli_init(&cli, "armchair-robot", argc, argv, options, "", false);
    for (int opt; (opt = arm_cli_next(&cli)) != ARM_CLI_END;) {
        const char *a = cli.name, *v = cli.arg;
        int rc = 0;
        if (arm_msg_auth_cli_option(&o.auth, opt, v)) continue;
        switch (opt) {
        case ARM_CLI_HELP: usage(stdout); return 0;
        case ARM_CLI_ERROR: return 2;
        case O_QUIET: o.quiet = 1; break;
        case O_ID: rc = parse_int(a, v, &o.id); break;
        case O_LCM_URL: o.url = v; break;
        case O_SCENARIO: o.scenario = v; break;
        case O_KP: rc = parse_double(a, v, &o.kp), o.has_kp = true; break;
        case O_KD: rc = parse_double(a, v, &o.kd), o.has_kd = true; break;
        case O_A_MAX: rc = parse_double(a, v, &o.a_max), o.has_a_max = true; break;
        case O_V_MAX: rc = parse_double(a, v, &o.v_max), o.has_v_max = true; break;
        case O_WATCHDOG_S:
            rc = parse_double(a, v, &o.watchdog_s);
            o.has_watchdog = true;
            if (rc == 0 && (o.watchdog_s <= 0.0 || o.watchdog_s > 3600.0)) {
                fprintf(stderr, "armchair-robot: --watchdog-s must be in (0, 3600]\n");
                rc = -1;
            }
            break;
        case O_PERIOD_S:
            rc = parse_double(a, v, &o.period_s);
            o.has_period = true;
            break;
        default: rc = arm_cli_fail(&cli, "not handled (a bug)"); break;
        }
        if (rc != 0) return 2;
    }
    const int id = o.id;
    const char *url = o.url;
    if (id < 1 || id > ARM_MAX_ROBOTS) {
        fprintf(stderr, "armchair-robot: --id must be given, 1..%d (try --help)\n", ARM_MAX_ROBOTS);
        return 2;
    }
    if (build_settings(&o, &set) != 0) return 2;
    char err[ARM_ERRMSG_LEN];
    if (arm_ctrl_validate_settings(&set, err, sizeof(err)) != ARM_OK) {
        fprintf(stderr, "armchair-robot: %s\n", err);
        return 2;
    }
    static arm_msg_auth_t auth;
    if (arm_msg_auth_init(&auth, &o.auth, ARM_AUTH_SENDER_ROBOT(id), err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-robot %d: %s\n", id, err);
        return 2;
    }
    if (auth.mode == ARM_MSG_AUTH_INSECURE)
        fprintf(stderr,
                "armchair-robot %d: --insecure: PLAN and ROBOT_STATE_%d are not verified; "
                "anyone on the LCM network can steer this robot\n",
                id, id);

    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal; /* no SA_RESTART: select() returns EINTR */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "armchair-robot %d: cannot create LCM (url '%s')\n", id,
                url ? url : "default");
        return 1;
    }
    int rc = arm_node_init(&node, lcm, id, &set);
    if (rc != ARM_OK) {
        fprintf(stderr, "armchair-robot %d: init failed: %s\n", id, arm_strerror(rc));
        lcm_destroy(lcm);
        return 1;
    }
    if (o.quiet) node.log = NULL;
    node.auth = &auth;
    fprintf(stderr, "armchair-robot %d: listening on %s and %s, answering on %s\n", id,
            ARM_CHAN_PLAN, node.chan_state, node.chan_cmd);

    const int fd = lcm_get_fileno(lcm);
    int status = 0;
    while (!g_stop) {
        fd_set fds;
        FD_ZERO(&fds);
        FD_SET(fd, &fds);
        struct timeval tv = { 0, 200000 };
        int n = select(fd + 1, &fds, NULL, NULL, &tv);
        if (n < 0) {
            if (errno == EINTR) continue;
            perror("armchair-robot: select");
            status = 1;
            break;
        }
        if (n > 0 && lcm_handle(lcm) != 0) {
            fprintf(stderr, "armchair-robot %d: lcm_handle failed\n", id);
            status = 1;
            break;
        }
    }
    arm_node_print_stats(&node, stderr);
    arm_node_cleanup(&node);
    lcm_destroy(lcm);
    arm_msg_auth_destroy(&auth);
    return status;
}
