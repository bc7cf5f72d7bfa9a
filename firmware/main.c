/*
 * armchair-robot: one robot's firmware process.
 *
 *   armchair-robot --id I [--lcm-url URL] [--scenario FILE] [--kp K] [--kd K] [--a-max A]
 *                  [--v-max V] [--watchdog-s S] [--period-s T] [--quiet] [--help]
 *
 * Settings: the defaults of firmware/controller.h, then the scenario's a_max_mps2,
 * v_max_mps and sample_period_s (command period T / 10 until measured; the sim's in-process
 * runner derives its controllers the same way), then the explicit options, whatever their
 * order on the command line.
 *
 * Subscribes PLAN and ROBOT_STATE_<I>, answers every robot state with one ROBOT_CMD_<I>
 * (firmware/robot_node.h, firmware/controller.h). Runs until SIGINT or SIGTERM, then prints
 * its counters to stderr and exits 0. Exit status 2: bad usage; 1: LCM cannot start.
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

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f)
{
    fprintf(f,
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
            "  --help          this text\n",
            ARM_MAX_ROBOTS, ARM_MAX_ROBOTS, ARM_CTRL_DEFAULT_KP_PER_S2,
            ARM_CTRL_DEFAULT_KD_PER_S, ARM_CTRL_DEFAULT_A_MAX_MPS2, ARM_CTRL_DEFAULT_V_MAX_MPS,
            ARM_CTRL_DEFAULT_WATCHDOG_US * 1e-6, ARM_CTRL_DEFAULT_PERIOD_S);
}

static int parse_double(const char *opt, const char *s, double *out)
{
    return arm_cli_real("armchair-robot", opt, s, -DBL_MAX, DBL_MAX, out);
}

static int parse_int(const char *opt, const char *s, int *out)
{
    long long v;
    if (arm_cli_int("armchair-robot", opt, s, INT_MIN, INT_MAX, &v) != 0)
        return -1;
    *out = (int)v;
    return 0;
}

/* Explicit options, applied over the defaults and the scenario. */
typedef struct cli_opts {
    int id;
    const char *url;
    const char *scenario;
    int quiet;
    bool has_kp, has_kd, has_a_max, has_v_max, has_watchdog, has_period;
    double kp, kd, a_max, v_max, watchdog_s, period_s;
} cli_opts_t;

static int build_settings(const cli_opts_t *o, arm_ctrl_settings_t *set)
{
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
    if (o->has_kp)
        set->kp_per_s2 = o->kp;
    if (o->has_kd)
        set->kd_per_s = o->kd;
    if (o->has_a_max)
        set->a_max_mps2 = o->a_max;
    if (o->has_v_max)
        set->v_max_mps = o->v_max;
    if (o->has_watchdog)
        set->watchdog_us = llround(o->watchdog_s * 1e6);
    if (o->has_period) {
        set->sample_period_s = o->period_s;
        set->cmd_period_s = o->period_s / 10.0;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static arm_node_t node; /* ~60 KiB: static storage, not the stack */
    arm_ctrl_settings_t set;
    cli_opts_t o;
    memset(&o, 0, sizeof(o));

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        }
        if (!strcmp(a, "--quiet")) {
            o.quiet = 1;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "armchair-robot: unknown option or missing value: '%s'\n", a);
            usage(stderr);
            return 2;
        }
        const char *v = argv[++i];
        int rc = 0;
        if (!strcmp(a, "--id"))
            rc = parse_int(a, v, &o.id);
        else if (!strcmp(a, "--lcm-url"))
            o.url = v;
        else if (!strcmp(a, "--scenario"))
            o.scenario = v;
        else if (!strcmp(a, "--kp"))
            rc = parse_double(a, v, &o.kp), o.has_kp = true;
        else if (!strcmp(a, "--kd"))
            rc = parse_double(a, v, &o.kd), o.has_kd = true;
        else if (!strcmp(a, "--a-max"))
            rc = parse_double(a, v, &o.a_max), o.has_a_max = true;
        else if (!strcmp(a, "--v-max"))
            rc = parse_double(a, v, &o.v_max), o.has_v_max = true;
        else if (!strcmp(a, "--watchdog-s")) {
            rc = parse_double(a, v, &o.watchdog_s);
            o.has_watchdog = true;
            if (rc == 0 && (o.watchdog_s <= 0.0 || o.watchdog_s > 3600.0)) {
                fprintf(stderr, "armchair-robot: --watchdog-s must be in (0, 3600]\n");
                rc = -1;
            }
        } else if (!strcmp(a, "--period-s")) {
            rc = parse_double(a, v, &o.period_s);
            o.has_period = true;
        } else {
            fprintf(stderr, "armchair-robot: unknown option '%s'\n", a);
            usage(stderr);
            return 2;
        }
        if (rc != 0)
            return 2;
    }
    const int id = o.id;
    const char *url = o.url;
    if (id < 1 || id > ARM_MAX_ROBOTS) {
        fprintf(stderr, "armchair-robot: --id must be given, 1..%d\n", ARM_MAX_ROBOTS);
        usage(stderr);
        return 2;
    }
    if (build_settings(&o, &set) != 0)
        return 2;
    char err[ARM_ERRMSG_LEN];
    if (arm_ctrl_validate_settings(&set, err, sizeof(err)) != ARM_OK) {
        fprintf(stderr, "armchair-robot: %s\n", err);
        return 2;
    }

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
    if (o.quiet)
        node.log = NULL;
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
            if (errno == EINTR)
                continue;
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
    return status;
}
