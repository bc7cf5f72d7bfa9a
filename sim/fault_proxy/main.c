/*
 * armchair-fault-proxy: fault injection on the LCM links of a running mission
 * (docs/RELIABILITY.md). Two roles:
 *
 *   armchair-fault-proxy relay --sim-url U --planner-url U --robot-url U
 *       [--drop-plan P] [--drop-cmd P] [--drop-state P] [--drop-team P] [--seed N] [--verbose]
 *     The sim, the planner and the firmware each run on their own LCM URL (distinct ports);
 *     the relay carries TEAM_STATE sim -> planner, ROBOT_STATE_<i> sim -> firmware, PLAN
 *     planner -> firmware and planner -> sim (firmware first, so the firmware still sees
 *     PLAN(k) before the states of step k) and ROBOT_CMD_<i> firmware -> sim. Each delivery
 *     is dropped with its probability, from a seeded generator per link and destination
 *     (core/rng.h stream ARM_STREAM_FAULT): the same message sequence loses the same
 *     messages. Nothing else is changed or delayed.
 *
 *   armchair-fault-proxy garbage --lcm-url U [--rate HZ] [--robots N] [--seed N]
 *     Publishes bad messages on every channel of the system (TEAM_STATE, PLAN,
 *     ROBOT_STATE_<i>, ROBOT_CMD_<i>, MISSION_EVENT, MISSION_SUMMARY) at HZ (default 200):
 *     in turn random bytes, the channel type's fingerprint with a random payload, another
 *     type's fingerprint, and a well-formed message with plausible values and one field made
 *     bad (NaN, huge, out of range, another mission, a time that goes back).
 *
 * Both run until SIGINT / SIGTERM and then print their counters on stderr. Exit status 0;
 * 1 when LCM cannot start; 2 bad usage.
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/lcm.h>

#include "armchair_mission_event_t.h"
#include "armchair_mission_summary_t.h"
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include "core/cli.h"
#include "core/rng.h"
#include "lcm_types/channels.h"

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig) {
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f) {
    fprintf(f,
            "usage: armchair-fault-proxy relay --sim-url U --planner-url U --robot-url U\n"
            "           [--drop-plan P] [--drop-cmd P] [--drop-state P] [--drop-team P]\n"
            "           [--seed N] [--verbose]\n"
            "       armchair-fault-proxy garbage --lcm-url U [--rate HZ] [--robots N] [--seed N]\n"
            "  relay: carries TEAM_STATE sim->planner, ROBOT_STATE_<i> sim->firmware, PLAN\n"
            "  planner->firmware and planner->sim, ROBOT_CMD_<i> firmware->sim, dropping each\n"
            "  delivery with its probability P in [0, 1] (seeded, default seed 1).\n"
            "  garbage: publishes bad messages on every channel at HZ (default 200).\n"
            "  Both run until SIGINT / SIGTERM, then print their counters.\n");
}

static int parse_prob(const char *opt, const char *s, double *p) {
    return arm_cli_real("armchair-fault-proxy", opt, s, 0.0, 1.0, p);
}

static int parse_u64(const char *opt, const char *s, unsigned long long lo, unsigned long long hi,
                     unsigned long long *out) {
    long long v;
    if (arm_cli_int("armchair-fault-proxy", opt, s, (long long)lo,
                    hi > (unsigned long long)LLONG_MAX ? LLONG_MAX : (long long)hi, &v) != 0)
        return -1;
    *out = (unsigned long long)v;
    return 0;
}

/* ---- relay ------------------------------------------------------------------------------ */

typedef struct link {
    const char *name;
    int n_to;
    lcm_t *to[2];
    const char *to_name[2];
    double drop;
    arm_rng_t rng[2];
    int64_t forwarded[2], dropped[2];
} link_t;

static void forward(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    link_t *l = user;
    for (int d = 0; d < l->n_to; d++) {
        if (l->drop > 0.0 && arm_rng_uniform01(&l->rng[d]) < l->drop) {
            l->dropped[d]++;
            continue;
        }
        if (lcm_publish(l->to[d], channel, rbuf->data, rbuf->data_size) == 0)
            l->forwarded[d]++;
    }
}

static int run_relay(const char *sim_url, const char *planner_url, const char *robot_url,
                     const double drop[4], uint64_t seed, int verbose) {
    lcm_t *sim = lcm_create(sim_url), *pl = lcm_create(planner_url), *rb = lcm_create(robot_url);
    if (!sim || !pl || !rb) {
        fprintf(stderr, "armchair-fault-proxy: cannot create LCM (%s, %s, %s)\n", sim_url,
                planner_url, robot_url);
        if (sim) lcm_destroy(sim);
        if (pl) lcm_destroy(pl);
        if (rb) lcm_destroy(rb);
        return 1;
    }
    /* drop[]: plan, cmd, state, team */
    link_t links[4] = {
        { .name = "TEAM_STATE", .n_to = 1, .to = { pl }, .to_name = { "planner" }, .drop = drop[3] },
        { .name = "ROBOT_STATE", .n_to = 1, .to = { rb }, .to_name = { "firmware" }, .drop = drop[2] },
        { .name = "PLAN", .n_to = 2, .to = { rb, sim }, .to_name = { "firmware", "sim" }, .drop = drop[0] },
        { .name = "ROBOT_CMD", .n_to = 1, .to = { sim }, .to_name = { "sim" }, .drop = drop[1] },
    };
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < 2; d++)
            arm_rng_init_stream(&links[k].rng[d], seed * 8 + (uint64_t)(k * 2 + d), ARM_STREAM_FAULT);
    lcm_subscription_t *subs[4] = {
        lcm_subscribe(sim, ARM_CHAN_TEAM_STATE, forward, &links[0]),
        lcm_subscribe(sim, ARM_CHAN_ROBOT_STATE_RE, forward, &links[1]),
        lcm_subscribe(pl, ARM_CHAN_PLAN, forward, &links[2]),
        lcm_subscribe(rb, ARM_CHAN_ROBOT_CMD_RE, forward, &links[3]),
    };
    int status = 0;
    for (int k = 0; k < 4; k++) {
        if (!subs[k]) {
            fprintf(stderr, "armchair-fault-proxy: cannot subscribe\n");
            status = 1;
        } else {
            lcm_subscription_set_queue_capacity(subs[k], 10000);
        }
    }
    if (verbose)
        fprintf(stderr, "armchair-fault-proxy: relay sim %s, planner %s, firmware %s; drop PLAN %g, "
                        "ROBOT_CMD %g, ROBOT_STATE %g, TEAM_STATE %g, seed %" PRIu64 "\n",
                sim_url, planner_url, robot_url, drop[0], drop[1], drop[2], drop[3], seed);
    lcm_t *all[3] = { sim, pl, rb };
    while (!g_stop && status == 0) {
        fd_set fds;
        FD_ZERO(&fds);
        int maxfd = -1;
        for (int k = 0; k < 3; k++) {
            int fd = lcm_get_fileno(all[k]);
            FD_SET(fd, &fds);
            if (fd > maxfd) maxfd = fd;
        }
        struct timeval tv = { 0, 200000 };
        int n = select(maxfd + 1, &fds, NULL, NULL, &tv);
        if (n < 0) {
            if (errno == EINTR) continue;
            perror("armchair-fault-proxy: select");
            status = 1;
            break;
        }
        for (int k = 0; k < 3 && n > 0; k++)
            if (FD_ISSET(lcm_get_fileno(all[k]), &fds) && lcm_handle(all[k]) != 0) {
                fprintf(stderr, "armchair-fault-proxy: lcm_handle failed\n");
                status = 1;
            }
    }
    lcm_unsubscribe(sim, subs[0]);
    lcm_unsubscribe(sim, subs[1]);
    lcm_unsubscribe(pl, subs[2]);
    lcm_unsubscribe(rb, subs[3]);
    fprintf(stderr, "armchair-fault-proxy: relay");
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < links[k].n_to; d++)
            fprintf(stderr, "%s %s->%s %" PRId64 " forwarded %" PRId64 " dropped", k || d ? "," : "",
                    links[k].name, links[k].to_name[d], links[k].forwarded[d], links[k].dropped[d]);
    fputc('\n', stderr);
    lcm_destroy(sim);
    lcm_destroy(pl);
    lcm_destroy(rb);
    return status;
}

/* ---- garbage ---------------------------------------------------------------------------- */

enum { T_TEAM, T_PLAN, T_STATE, T_CMD, T_EVENT, T_SUMMARY, T_N };

static uint8_t g_buf[1 << 16];
static uint8_t g_tmpl[T_N][1 << 15]; /* encodings of a zero message of each type */
static int g_tmpl_len[T_N];

static int64_t rnd_i64(arm_rng_t *g) { return (int64_t)arm_rng_next(g); }

static double bad_real(arm_rng_t *g) {
    static const double v[] = { NAN, INFINITY, -INFINITY, 1e300, -1e300, 1e4, -5e3, 1.0e-310 };
    return v[arm_rng_uniform_int(g, sizeof v / sizeof v[0])];
}

/* A zero message of each type, encoded: the fingerprints and sizes. */
static void make_templates(void) {
    static armchair_team_state_t ts;
    static armchair_plan_t pl;
    static armchair_robot_state_t rs;
    static armchair_robot_cmd_t rc;
    static armchair_mission_event_t ev;
    static armchair_mission_summary_t su;
    su.scenario = (char *)"";
    su.method = (char *)"";
    g_tmpl_len[T_TEAM] = armchair_team_state_t_encode(g_tmpl[T_TEAM], 0, sizeof g_tmpl[0], &ts);
    g_tmpl_len[T_PLAN] = armchair_plan_t_encode(g_tmpl[T_PLAN], 0, sizeof g_tmpl[0], &pl);
    g_tmpl_len[T_STATE] = armchair_robot_state_t_encode(g_tmpl[T_STATE], 0, sizeof g_tmpl[0], &rs);
    g_tmpl_len[T_CMD] = armchair_robot_cmd_t_encode(g_tmpl[T_CMD], 0, sizeof g_tmpl[0], &rc);
    g_tmpl_len[T_EVENT] = armchair_mission_event_t_encode(g_tmpl[T_EVENT], 0, sizeof g_tmpl[0], &ev);
    g_tmpl_len[T_SUMMARY] = armchair_mission_summary_t_encode(g_tmpl[T_SUMMARY], 0, sizeof g_tmpl[0], &su);
}

/* A well-formed message of type t with plausible values and one bad field. */
static int plausible_bad(arm_rng_t *g, int t, int robot_id, int n_robots) {
    const int which = (int)arm_rng_uniform_int(g, 4);
    const int64_t mission = rnd_i64(g) & INT64_MAX;
    const int step = (int)arm_rng_uniform_int(g, 20);
    switch (t) {
    case T_TEAM: {
        static armchair_team_state_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.step = step;
        m.utime = (int64_t)step * 1000000;
        m.human_c = m.human_r = 3;
        m.human_x_m = m.human_y_m = 3.5;
        m.n_robots = n_robots;
        m.n_targets = 0;
        for (int i = 0; i < n_robots; i++) {
            m.robot_x[i][0] = 1.5 + i;
            m.robot_x[i][2] = 1.5;
            m.robot_alive[i] = 1;
        }
        if (which == 0) m.robot_x[0][0] = bad_real(g);
        else if (which == 1) m.n_robots = 10 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2) m.utime = -(int64_t)arm_rng_uniform_int(g, 1000000) - 1;
        else m.human_c = 7 + (int)arm_rng_uniform_int(g, 100);
        return armchair_team_state_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    case T_PLAN: {
        static armchair_plan_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.step = step;
        m.utime = (int64_t)step * 1000000;
        m.n_robots = n_robots;
        m.horizon = 3;
        for (int i = 0; i < n_robots; i++)
            for (int l = 0; l <= 3; l++) {
                m.robot_x[i][l][0] = 1.5 + i;
                m.robot_x[i][l][2] = 1.5;
            }
        if (which == 0) m.robot_x[0][1][0] = bad_real(g);
        else if (which == 1) m.horizon = 41 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2) m.status = 6 + (int)arm_rng_uniform_int(g, 100);
        else m.n_robots = 10;
        return armchair_plan_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    case T_STATE: {
        armchair_robot_state_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.robot_id = robot_id;
        m.step = step;
        m.utime = (int64_t)step * 1000000;
        m.x[0] = 1.5;
        m.x[2] = 1.5;
        if (which == 0) m.x[arm_rng_uniform_int(g, 4)] = bad_real(g);
        else if (which == 1) m.substep = 100 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2) m.utime = -1;
        else { /* valid values, another mission, not its first state */
            m.utime += 100000;
            m.substep = 1;
        }
        return armchair_robot_state_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    case T_CMD: {
        armchair_robot_cmd_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.robot_id = robot_id;
        m.utime = (int64_t)step * 1000000;
        m.plan_utime = -1;
        m.plan_step = -1;
        m.mode = ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING;
        if (which == 0) m.accel_mps2[arm_rng_uniform_int(g, 2)] = bad_real(g);
        else if (which == 1) m.robot_id = 10 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2) m.mode = 4 + (int)arm_rng_uniform_int(g, 100);
        else m.accel_mps2[0] = 4.0; /* valid values, another mission */
        return armchair_robot_cmd_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    case T_EVENT: {
        armchair_mission_event_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.type = (int32_t)arm_rng_uniform_int(g, 1000);
        return armchair_mission_event_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    default: {
        armchair_mission_summary_t m;
        memset(&m, 0, sizeof m);
        m.mission_id = mission;
        m.scenario = (char *)"garbage";
        m.method = (char *)"garbage";
        m.steps = -(int32_t)arm_rng_uniform_int(g, 100);
        return armchair_mission_summary_t_encode(g_buf, 0, sizeof g_buf, &m);
    }
    }
}

static int run_garbage(const char *url, double rate_hz, int n_robots, uint64_t seed) {
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "armchair-fault-proxy: cannot create LCM (%s)\n", url ? url : "default");
        return 1;
    }
    make_templates();
    arm_rng_t g;
    arm_rng_init_stream(&g, seed, ARM_STREAM_FAULT);
    const int n_chan = 4 + 2 * n_robots;
    int64_t sent[4] = { 0, 0, 0, 0 }, errors = 0;
    const long period_ns = (long)(1e9 / rate_hz);
    int64_t count = 0;
    while (!g_stop) {
        /* channel: TEAM_STATE, PLAN, MISSION_EVENT, MISSION_SUMMARY, ROBOT_STATE_i, ROBOT_CMD_i */
        int c = (int)arm_rng_uniform_int(&g, (uint32_t)n_chan);
        char chan[ARM_CHAN_LEN];
        int t, robot = 1 + (int)arm_rng_uniform_int(&g, (uint32_t)n_robots);
        if (c == 0) { t = T_TEAM; snprintf(chan, sizeof chan, "%s", ARM_CHAN_TEAM_STATE); }
        else if (c == 1) { t = T_PLAN; snprintf(chan, sizeof chan, "%s", ARM_CHAN_PLAN); }
        else if (c == 2) { t = T_EVENT; snprintf(chan, sizeof chan, "%s", ARM_CHAN_MISSION_EVENT); }
        else if (c == 3) { t = T_SUMMARY; snprintf(chan, sizeof chan, "%s", ARM_CHAN_MISSION_SUMMARY); }
        else if (c < 4 + n_robots) { t = T_STATE; robot = c - 3; arm_chan_robot_state(chan, robot); }
        else { t = T_CMD; robot = c - 3 - n_robots; arm_chan_robot_cmd(chan, robot); }
        int kind = (int)(count % 4), len = 0;
        if (kind == 0) { /* random bytes */
            len = (int)arm_rng_uniform_int(&g, 400);
            for (int i = 0; i < len; i++) g_buf[i] = (uint8_t)arm_rng_next(&g);
        } else if (kind == 1 || kind == 2) { /* a fingerprint (this type's or another's) + random */
            int tt = kind == 1 ? t : (t + 1 + (int)arm_rng_uniform_int(&g, T_N - 1)) % T_N;
            len = g_tmpl_len[tt];
            if (tt == T_SUMMARY) len += (int)arm_rng_uniform_int(&g, 64);
            memcpy(g_buf, g_tmpl[tt], 8);
            for (int i = 8; i < len; i++) g_buf[i] = (uint8_t)arm_rng_next(&g);
        } else {
            len = plausible_bad(&g, t, robot, n_robots);
        }
        if (len >= 0 && lcm_publish(lcm, chan, g_buf, (unsigned)len) == 0)
            sent[kind]++;
        else
            errors++;
        count++;
        struct timespec ts = { period_ns / 1000000000L, period_ns % 1000000000L };
        nanosleep(&ts, NULL);
    }
    fprintf(stderr, "armchair-fault-proxy: garbage sent %" PRId64 " random, %" PRId64
                    " fingerprint+random, %" PRId64 " other fingerprint, %" PRId64
                    " well-formed bad; %" PRId64 " publish errors\n",
            sent[0], sent[1], sent[2], sent[3], errors);
    lcm_destroy(lcm);
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const char *role = argv[1];
    const char *sim_url = NULL, *planner_url = NULL, *robot_url = NULL, *url = NULL;
    double drop[4] = { 0, 0, 0, 0 }, rate = 200.0;
    unsigned long long seed = 1, robots = 2, v = 0;
    int verbose = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--verbose")) { verbose = 1; continue; }
        if (i + 1 >= argc) {
            fprintf(stderr, "armchair-fault-proxy: unknown option or missing value '%s'\n", a);
            return 2;
        }
        const char *val = argv[++i];
        int rc = 0;
        if (!strcmp(a, "--sim-url")) sim_url = val;
        else if (!strcmp(a, "--planner-url")) planner_url = val;
        else if (!strcmp(a, "--robot-url")) robot_url = val;
        else if (!strcmp(a, "--lcm-url")) url = val;
        else if (!strcmp(a, "--drop-plan")) rc = parse_prob(a, val, &drop[0]);
        else if (!strcmp(a, "--drop-cmd")) rc = parse_prob(a, val, &drop[1]);
        else if (!strcmp(a, "--drop-state")) rc = parse_prob(a, val, &drop[2]);
        else if (!strcmp(a, "--drop-team")) rc = parse_prob(a, val, &drop[3]);
        else if (!strcmp(a, "--seed")) rc = parse_u64(a, val, 0, UINT64_MAX / 16, &seed);
        else if (!strcmp(a, "--robots")) rc = parse_u64(a, val, 1, 9, &robots);
        else if (!strcmp(a, "--rate")) {
            rc = parse_u64(a, val, 1, 100000, &v);
            rate = (double)v;
        } else {
            fprintf(stderr, "armchair-fault-proxy: unknown option '%s'\n", a);
            return 2;
        }
        if (rc) return 2;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    if (!strcmp(role, "relay")) {
        if (!sim_url || !planner_url || !robot_url) {
            fprintf(stderr, "armchair-fault-proxy relay: --sim-url, --planner-url and --robot-url are required\n");
            return 2;
        }
        return run_relay(sim_url, planner_url, robot_url, drop, seed, verbose);
    }
    if (!strcmp(role, "garbage"))
        return run_garbage(url, rate, (int)robots, seed);
    fprintf(stderr, "armchair-fault-proxy: unknown role '%s' (relay or garbage)\n", role);
    usage(stderr);
    return 2;
}
