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
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "armchair_mission_event_t.h"
#include "armchair_mission_summary_t.h"
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include "core/auth.h"
#include "core/cli.h"
#include "core/rng.h"
#include "lcm_types/channels.h"

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig) {
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f) {
    fprintf(
        f,
        "usage: armchair-fault-proxy relay --sim-url U --planner-url U --robot-url U\n"
        "           [--drop-plan P] [--drop-cmd P] [--drop-state P] [--drop-team P]\n"
        "           [--seed N] [--verbose]\n"
        "       armchair-fault-proxy garbage --lcm-url U [--rate HZ] [--robots N] [--seed N]\n"
        "           [--key FILE]\n"
        "       armchair-fault-proxy attack --lcm-url U [--kinds LIST] [--key FILE] [--log FILE]\n"
        "           [--seed N]\n"
        "  relay: carries TEAM_STATE sim->planner, ROBOT_STATE_<i> sim->firmware, PLAN\n"
        "  planner->firmware and planner->sim, ROBOT_CMD_<i> firmware->sim, dropping each\n"
        "  delivery with its probability P in [0, 1] (seeded, default seed 1).\n"
        "  garbage: publishes bad messages on every channel at HZ (default 200); with --key the\n"
        "  well-formed bad ones are signed with the mission's key (they reach the checks).\n"
        "  attack: forged, replayed, altered messages (docs/SECURITY.md); LIST of forge,\n"
        "  sender (needs --key), capture, flip, replay (needs --log), default forge,capture,flip.\n"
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
        if (lcm_publish(l->to[d], channel, rbuf->data, rbuf->data_size) == 0) l->forwarded[d]++;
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
        { .name = "TEAM_STATE",
          .n_to = 1,
          .to = { pl },
          .to_name = { "planner" },
          .drop = drop[3] },
        { .name = "ROBOT_STATE",
          .n_to = 1,
          .to = { rb },
          .to_name = { "firmware" },
          .drop = drop[2] },
        { .name = "PLAN",
          .n_to = 2,
          .to = { rb, sim },
          .to_name = { "firmware", "sim" },
          .drop = drop[0] },
        { .name = "ROBOT_CMD", .n_to = 1, .to = { sim }, .to_name = { "sim" }, .drop = drop[1] },
    };
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < 2; d++)
            arm_rng_init_stream(&links[k].rng[d], seed * 8 + (uint64_t)(k * 2 + d),
                                ARM_STREAM_FAULT);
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
        fprintf(stderr,
                "armchair-fault-proxy: relay sim %s, planner %s, firmware %s; drop PLAN %g, "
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
            fprintf(stderr, "%s %s->%s %" PRId64 " forwarded %" PRId64 " dropped",
                    k || d ? "," : "", links[k].name, links[k].to_name[d], links[k].forwarded[d],
                    links[k].dropped[d]);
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

static int64_t rnd_i64(arm_rng_t *g) {
    return (int64_t)arm_rng_next(g);
}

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
    g_tmpl_len[T_EVENT] =
        armchair_mission_event_t_encode(g_tmpl[T_EVENT], 0, sizeof g_tmpl[0], &ev);
    g_tmpl_len[T_SUMMARY] =
        armchair_mission_summary_t_encode(g_tmpl[T_SUMMARY], 0, sizeof g_tmpl[0], &su);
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
        if (which == 0)
            m.robot_x[0][0] = bad_real(g);
        else if (which == 1)
            m.n_robots = 10 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2)
            m.utime = -(int64_t)arm_rng_uniform_int(g, 1000000) - 1;
        else
            m.human_c = 7 + (int)arm_rng_uniform_int(g, 100);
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
        if (which == 0)
            m.robot_x[0][1][0] = bad_real(g);
        else if (which == 1)
            m.horizon = 41 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2)
            m.status = 6 + (int)arm_rng_uniform_int(g, 100);
        else
            m.n_robots = 10;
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
        if (which == 0)
            m.x[arm_rng_uniform_int(g, 4)] = bad_real(g);
        else if (which == 1)
            m.substep = 100 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2)
            m.utime = -1;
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
        if (which == 0)
            m.accel_mps2[arm_rng_uniform_int(g, 2)] = bad_real(g);
        else if (which == 1)
            m.robot_id = 10 + (int)arm_rng_uniform_int(g, 1000);
        else if (which == 2)
            m.mode = 4 + (int)arm_rng_uniform_int(g, 100);
        else
            m.accel_mps2[0] = 4.0; /* valid values, another mission */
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

static int run_garbage(const char *url, double rate_hz, int n_robots, uint64_t seed,
                       const char *key_path) {
    static arm_auth_signer_t signer;
    bool sign = key_path != NULL;
    if (sign) {
        arm_auth_key_t k;
        char err[ARM_ERRMSG_LEN];
        if (arm_auth_init() != ARM_OK ||
            arm_auth_key_load(&k, key_path, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-fault-proxy garbage: %s\n", err);
            return 2;
        }
        arm_auth_signer_init(&signer, &k, 0);
        arm_auth_key_wipe(&k);
    }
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
        if (c == 0) {
            t = T_TEAM;
            snprintf(chan, sizeof chan, "%s", ARM_CHAN_TEAM_STATE);
        } else if (c == 1) {
            t = T_PLAN;
            snprintf(chan, sizeof chan, "%s", ARM_CHAN_PLAN);
        } else if (c == 2) {
            t = T_EVENT;
            snprintf(chan, sizeof chan, "%s", ARM_CHAN_MISSION_EVENT);
        } else if (c == 3) {
            t = T_SUMMARY;
            snprintf(chan, sizeof chan, "%s", ARM_CHAN_MISSION_SUMMARY);
        } else if (c < 4 + n_robots) {
            t = T_STATE;
            robot = c - 3;
            arm_chan_robot_state(chan, robot);
        } else {
            t = T_CMD;
            robot = c - 3 - n_robots;
            arm_chan_robot_cmd(chan, robot);
        }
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
            if (sign && len >= 0) { /* an insider: the channel's sender id, the mission's key */
                signer.sender = (uint8_t)arm_auth_channel_sender(chan);
                len = arm_auth_sign(&signer, chan, g_buf, (size_t)len, sizeof g_buf,
                                    arm_auth_wall_us());
            }
        }
        if (len >= 0 && lcm_publish(lcm, chan, g_buf, (unsigned)len) == 0)
            sent[kind]++;
        else
            errors++;
        count++;
        struct timespec ts = { period_ns / 1000000000L, period_ns % 1000000000L };
        nanosleep(&ts, NULL);
    }
    fprintf(stderr,
            "armchair-fault-proxy: garbage sent %" PRId64 " random, %" PRId64
            " fingerprint+random, %" PRId64 " other fingerprint, %" PRId64
            " well-formed bad; %" PRId64 " publish errors\n",
            sent[0], sent[1], sent[2], sent[3], errors);
    lcm_destroy(lcm);
    return 0;
}

/* ---- attack ------------------------------------------------------------------------------
 * An attacker on the same LCM URL (docs/SECURITY.md, the fault suite's attack case). Kinds:
 *   forge    on every TEAM_STATE a well-formed PLAN of that mission and step that drives
 *            every robot towards the human, and a TEAM_STATE with the human moved; on
 *            every ROBOT_STATE_<i> a ROBOT_CMD_<i> accelerating robot i towards the human;
 *            all signed with a key of the attacker's (from --seed) and the right sender id
 *   sender   the same forged PLANs and commands signed with the mission's key (--key: an
 *            insider) under a sender id that is not the channel's (a firmware's for PLAN,
 *            the planner's for ROBOT_CMD, the unused id 31)
 *   capture  every PLAN, ROBOT_CMD_<i> and TEAM_STATE seen is published again at once, byte
 *            for byte, and once more ARM_ATTACK_DELAY captures later
 *   flip     every one seen is published again with one bit flipped, in turn in the tag and
 *            in the encoded message
 *   replay   the PLAN, ROBOT_CMD_<i> and TEAM_STATE events of --log FILE (a recorded
 *            mission), in order, ARM_ATTACK_LOG_BURST per TEAM_STATE seen, round and round
 * Publishes nothing before the first TEAM_STATE it sees. Prints what it sent per kind. */
#define ARM_ATTACK_RING      256   /* captured messages kept */
#define ARM_ATTACK_DELAY     200   /* the delayed copy: this many captures later */
#define ARM_ATTACK_MSG_MAX   20480 /* >= an encoded PLAN (18 345 bytes) + the trailer */
#define ARM_ATTACK_OWN       4096  /* ids of the messages it published (its own echoes) */
#define ARM_ATTACK_LOG_MAX   20000 /* events kept from --log */
#define ARM_ATTACK_LOG_BURST 8
enum { K_FORGE, K_SENDER, K_CAPTURE, K_FLIP, K_REPLAY, K_N };
static const char *k_kind_name[K_N] = { "forge", "sender", "capture", "flip", "replay" };

typedef struct captured {
    char chan[ARM_CHAN_LEN];
    uint32_t len;
    uint8_t *data;
} captured_t;

typedef struct attack {
    lcm_t *lcm;
    bool kind[K_N];
    int n_robots;
    arm_rng_t rng;
    arm_auth_signer_t wrong; /* the attacker's own key */
    bool have_key;
    arm_auth_key_t key; /* the mission's (sender kind) */
    arm_auth_signer_t insider;
    bool started;
    armchair_team_state_t ts; /* the latest TEAM_STATE seen */
    captured_t ring[ARM_ATTACK_RING];
    int64_t captures;
    uint64_t own[ARM_ATTACK_OWN];
    int64_t n_own;
    captured_t *log;
    int n_log, log_next;
    int64_t sent[K_N], errors;
    int64_t sent_chan[4]; /* TEAM_STATE, PLAN, ROBOT_STATE_<i>, ROBOT_CMD_<i> */
    uint8_t buf[ARM_ATTACK_MSG_MAX];
} attack_t;

static uint64_t msg_id(const uint8_t *data, uint32_t len) {
    uint64_t id = 1469598103934665603ULL; /* FNV-1a over the last 40 bytes (counter + tag) */
    for (uint32_t i = len > 40 ? len - 40 : 0; i < len; i++) id = (id ^ data[i]) * 1099511628211ULL;
    return id;
}

static bool is_own(const attack_t *a, const uint8_t *data, uint32_t len) {
    uint64_t id = msg_id(data, len);
    int64_t n = a->n_own < ARM_ATTACK_OWN ? a->n_own : ARM_ATTACK_OWN;
    for (int64_t i = 0; i < n; i++)
        if (a->own[i] == id) return true;
    return false;
}

static void attack_publish(attack_t *a, int kind, const char *chan, const uint8_t *data, int len) {
    if (len <= 0 || lcm_publish(a->lcm, chan, data, (unsigned)len) != 0) {
        a->errors++;
        return;
    }
    a->own[a->n_own++ % ARM_ATTACK_OWN] = msg_id(data, (uint32_t)len);
    a->sent[kind]++;
    int c = !strcmp(chan, ARM_CHAN_TEAM_STATE)   ? 0
            : !strcmp(chan, ARM_CHAN_PLAN)       ? 1
            : !strncmp(chan, "ROBOT_STATE_", 12) ? 2
                                                 : 3;
    a->sent_chan[c]++;
}

/* a->buf[0..len) signed by s as sender (the signer's id changed for this message). */
static void attack_sign_publish(attack_t *a, int kind, arm_auth_signer_t *s, int sender,
                                const char *chan, int len) {
    if (len < 0) {
        a->errors++;
        return;
    }
    s->sender = (uint8_t)sender;
    int n = arm_auth_sign(s, chan, a->buf, (size_t)len, sizeof a->buf, arm_auth_wall_us());
    attack_publish(a, kind, chan, a->buf, n);
}

/* A plan of the mission and step of a->ts that drives every robot to the human. */
static int forged_plan(attack_t *a) {
    static armchair_plan_t m;
    const armchair_team_state_t *t = &a->ts;
    memset(&m, 0, sizeof m);
    m.utime = t->utime;
    m.mission_id = t->mission_id;
    m.step = t->step;
    m.n_robots = t->n_robots;
    m.horizon = 10;
    for (int i = 0; i < t->n_robots && i < 9; i++)
        for (int l = 0; l <= m.horizon; l++) {
            double f = l / (double)m.horizon;
            m.robot_x[i][l][0] = t->robot_x[i][0] + f * (t->human_x_m - t->robot_x[i][0]);
            m.robot_x[i][l][2] = t->robot_x[i][2] + f * (t->human_y_m - t->robot_x[i][2]);
            m.robot_x[i][l][1] = (t->human_x_m - t->robot_x[i][0]) / m.horizon;
            m.robot_x[i][l][3] = (t->human_y_m - t->robot_x[i][2]) / m.horizon;
        }
    m.n_pred = 1;
    m.human_pred_xy[0][0] = t->human_x_m;
    m.human_pred_xy[0][1] = t->human_y_m;
    m.n_targets = t->n_targets;
    for (int e = 0; e < 8; e++) m.target_agent[e] = m.target_step[e] = -1;
    m.status = ARMCHAIR_PLAN_T_STATUS_OPTIMAL;
    return armchair_plan_t_encode(a->buf, 0, sizeof a->buf, &m);
}

/* The command answering state s that accelerates its robot at 2.5 m/s^2 to the human. */
static int forged_cmd(attack_t *a, const armchair_robot_state_t *s) {
    armchair_robot_cmd_t m;
    memset(&m, 0, sizeof m);
    m.utime = s->utime;
    m.mission_id = s->mission_id;
    m.robot_id = s->robot_id;
    m.plan_utime = a->ts.utime;
    m.plan_step = 0;
    m.mode = ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING;
    double dx = a->ts.human_x_m - s->x[0], dy = a->ts.human_y_m - s->x[2];
    double d = sqrt(dx * dx + dy * dy) + 1e-9;
    m.accel_mps2[0] = 2.5 * dx / d;
    m.accel_mps2[1] = 2.5 * dy / d;
    return armchair_robot_cmd_t_encode(a->buf, 0, sizeof a->buf, &m);
}

static void attack_capture(attack_t *a, const char *chan, const uint8_t *data, uint32_t len) {
    if (len > ARM_ATTACK_MSG_MAX || len < ARM_AUTH_TRAILER_BYTES) return;
    captured_t *c = &a->ring[a->captures % ARM_ATTACK_RING];
    snprintf(c->chan, sizeof c->chan, "%s", chan);
    memcpy(c->data, data, len);
    c->len = len;
    a->captures++;
    if (a->kind[K_CAPTURE]) {
        attack_publish(a, K_CAPTURE, chan, data, (int)len);
        if (a->captures > ARM_ATTACK_DELAY) {
            const captured_t *old =
                &a->ring[(a->captures - 1 - ARM_ATTACK_DELAY) % ARM_ATTACK_RING];
            attack_publish(a, K_CAPTURE, old->chan, old->data, (int)old->len);
        }
    }
    if (a->kind[K_FLIP]) {
        memcpy(a->buf, data, len);
        uint32_t bit;
        if (a->captures % 2) /* in the tag */
            bit = (len - ARM_AUTH_TAG_BYTES) * 8 +
                  arm_rng_uniform_int(&a->rng, ARM_AUTH_TAG_BYTES * 8);
        else /* in the encoded message */
            bit = arm_rng_uniform_int(&a->rng, (len - ARM_AUTH_TRAILER_BYTES) * 8);
        a->buf[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        attack_publish(a, K_FLIP, chan, a->buf, (int)len);
    }
}

static void on_attack_team(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    attack_t *a = user;
    if (is_own(a, rbuf->data, rbuf->data_size)) return;
    armchair_team_state_t t;
    if (armchair_team_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &t) < 0) return;
    a->ts = t;
    a->started = true;
    attack_capture(a, chan, rbuf->data, rbuf->data_size);
    if (a->kind[K_FORGE]) {
        attack_sign_publish(a, K_FORGE, &a->wrong, ARM_AUTH_SENDER_PLANNER, ARM_CHAN_PLAN,
                            forged_plan(a));
        armchair_team_state_t f = t;
        f.human_c = f.human_c > 0 ? f.human_c - 1 : f.human_c + 1;
        f.human_x_m = f.human_c + 0.5;
        attack_sign_publish(a, K_FORGE, &a->wrong, ARM_AUTH_SENDER_SIM, ARM_CHAN_TEAM_STATE,
                            armchair_team_state_t_encode(a->buf, 0, sizeof a->buf, &f));
    }
    if (a->kind[K_SENDER]) {
        attack_sign_publish(a, K_SENDER, &a->insider, ARM_AUTH_SENDER_ROBOT(1), ARM_CHAN_PLAN,
                            forged_plan(a));
        attack_sign_publish(a, K_SENDER, &a->insider, ARM_AUTH_MAX_SENDERS - 1, ARM_CHAN_PLAN,
                            forged_plan(a));
    }
    if (a->kind[K_REPLAY] && a->n_log > 0)
        for (int i = 0; i < ARM_ATTACK_LOG_BURST; i++) {
            const captured_t *e = &a->log[a->log_next++ % a->n_log];
            attack_publish(a, K_REPLAY, e->chan, e->data, (int)e->len);
        }
}

static void on_attack_state(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    (void)chan;
    attack_t *a = user;
    if (!a->started || is_own(a, rbuf->data, rbuf->data_size)) return;
    armchair_robot_state_t s;
    if (armchair_robot_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &s) < 0) return;
    if (s.robot_id < 1 || s.robot_id > 9) return;
    char cmd_chan[ARM_CHAN_LEN];
    arm_chan_robot_cmd(cmd_chan, s.robot_id);
    if (a->kind[K_FORGE])
        attack_sign_publish(a, K_FORGE, &a->wrong, ARM_AUTH_SENDER_ROBOT(s.robot_id), cmd_chan,
                            forged_cmd(a, &s));
    if (a->kind[K_SENDER])
        attack_sign_publish(a, K_SENDER, &a->insider, ARM_AUTH_SENDER_PLANNER, cmd_chan,
                            forged_cmd(a, &s));
}

static void on_attack_other(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    attack_t *a = user;
    if (!a->started || is_own(a, rbuf->data, rbuf->data_size)) return;
    attack_capture(a, chan, rbuf->data, rbuf->data_size);
}

/* The PLAN, ROBOT_CMD_<i> and TEAM_STATE events of a log, into a->log. */
static int load_log(attack_t *a, const char *path) {
    lcm_eventlog_t *ev = lcm_eventlog_create(path, "r");
    if (!ev) {
        fprintf(stderr, "armchair-fault-proxy attack: --log %s: cannot open: %s\n", path,
                strerror(errno));
        return -1;
    }
    a->log = calloc(ARM_ATTACK_LOG_MAX, sizeof *a->log);
    lcm_eventlog_event_t *e;
    while (a->log && a->n_log < ARM_ATTACK_LOG_MAX &&
           (e = lcm_eventlog_read_next_event(ev)) != NULL) {
        int s = arm_auth_channel_sender(e->channel);
        bool want = s == ARM_AUTH_SENDER_PLANNER || s >= ARM_AUTH_SENDER_ROBOT0 ||
                    !strcmp(e->channel, ARM_CHAN_TEAM_STATE);
        if (want && e->datalen <= ARM_ATTACK_MSG_MAX && e->channellen < ARM_CHAN_LEN) {
            captured_t *c = &a->log[a->n_log];
            c->data = malloc(e->datalen);
            if (c->data) {
                memcpy(c->data, e->data, e->datalen);
                c->len = (uint32_t)e->datalen;
                snprintf(c->chan, sizeof c->chan, "%s", e->channel);
                a->n_log++;
            }
        }
        lcm_eventlog_free_event(e);
    }
    lcm_eventlog_destroy(ev);
    if (a->n_log == 0) {
        fprintf(stderr,
                "armchair-fault-proxy attack: --log %s: no PLAN, ROBOT_CMD or TEAM_STATE in it\n",
                path);
        return -1;
    }
    return 0;
}

static int parse_kinds(const char *s, bool kind[K_N]) {
    char tmp[128];
    snprintf(tmp, sizeof tmp, "%s", s);
    for (char *save = NULL, *t = strtok_r(tmp, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        int k = 0;
        while (k < K_N && strcmp(t, k_kind_name[k])) k++;
        if (k == K_N) {
            fprintf(stderr,
                    "armchair-fault-proxy attack: --kinds: unknown kind '%s' (forge, sender, "
                    "capture, flip, replay)\n",
                    t);
            return -1;
        }
        kind[k] = true;
    }
    return 0;
}

static int run_attack(const char *url, const char *kinds, const char *key_path,
                      const char *log_path, uint64_t seed) {
    static attack_t a;
    memset(&a, 0, sizeof a);
    if (parse_kinds(kinds, a.kind) != 0) return 2;
    if (arm_auth_init() != ARM_OK) return 1;
    char err[ARM_ERRMSG_LEN];
    if (a.kind[K_SENDER]) {
        if (!key_path) {
            fprintf(stderr, "armchair-fault-proxy attack: the kind 'sender' needs --key FILE (the "
                            "mission's key)\n");
            return 2;
        }
        if (arm_auth_key_load(&a.key, key_path, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-fault-proxy attack: %s\n", err);
            return 2;
        }
        arm_auth_signer_init(&a.insider, &a.key, 0);
    }
    if (a.kind[K_REPLAY]) {
        if (!log_path) {
            fprintf(stderr, "armchair-fault-proxy attack: the kind 'replay' needs --log FILE\n");
            return 2;
        }
        if (load_log(&a, log_path) != 0) return 2;
    }
    arm_rng_init_stream(&a.rng, seed, ARM_STREAM_FAULT);
    arm_auth_key_t wrong;
    for (int i = 0; i < ARM_AUTH_KEY_BYTES; i++) wrong.bytes[i] = (uint8_t)arm_rng_next(&a.rng);
    arm_auth_signer_init(&a.wrong, &wrong, 0);
    for (int i = 0; i < ARM_ATTACK_RING; i++) {
        a.ring[i].data = malloc(ARM_ATTACK_MSG_MAX);
        if (!a.ring[i].data) return 1;
    }
    a.lcm = lcm_create(url);
    if (!a.lcm) {
        fprintf(stderr, "armchair-fault-proxy: cannot create LCM (%s)\n", url ? url : "default");
        return 1;
    }
    lcm_subscription_t *subs[4] = {
        lcm_subscribe(a.lcm, ARM_CHAN_TEAM_STATE, on_attack_team, &a),
        lcm_subscribe(a.lcm, ARM_CHAN_ROBOT_STATE_RE, on_attack_state, &a),
        lcm_subscribe(a.lcm, ARM_CHAN_PLAN, on_attack_other, &a),
        lcm_subscribe(a.lcm, ARM_CHAN_ROBOT_CMD_RE, on_attack_other, &a),
    };
    int status = 0;
    for (int k = 0; k < 4; k++) {
        if (!subs[k])
            status = 1;
        else
            lcm_subscription_set_queue_capacity(subs[k], 10000);
    }
    while (!g_stop && status == 0) {
        int r = lcm_handle_timeout(a.lcm, 200);
        if (r < 0 && !g_stop) status = 1;
    }
    for (int k = 0; k < 4; k++)
        if (subs[k]) lcm_unsubscribe(a.lcm, subs[k]);
    lcm_destroy(a.lcm);
    fprintf(stderr, "armchair-fault-proxy: attack sent");
    for (int k = 0; k < K_N; k++) fprintf(stderr, " %s %" PRId64 ",", k_kind_name[k], a.sent[k]);
    fprintf(stderr, " publish errors %" PRId64 "; %" PRId64 " messages captured\n", a.errors,
            a.captures);
    fprintf(stderr,
            "armchair-fault-proxy: attack channels TEAM_STATE %" PRId64 ", PLAN %" PRId64
            ", ROBOT_STATE %" PRId64 ", ROBOT_CMD %" PRId64 "\n",
            a.sent_chan[0], a.sent_chan[1], a.sent_chan[2], a.sent_chan[3]);
    for (int i = 0; i < ARM_ATTACK_RING; i++) free(a.ring[i].data);
    for (int i = 0; i < a.n_log; i++) free(a.log[i].data);
    free(a.log);
    arm_auth_signer_wipe(&a.insider);
    arm_auth_signer_wipe(&a.wrong);
    arm_auth_key_wipe(&a.key);
    return status;
}

int main(int argc, char **argv) {
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        if (argc < 2)
            fprintf(stderr, "armchair-fault-proxy: a role is required: relay, garbage or attack "
                            "(try --help)\n");
        else
            usage(stdout);
        return argc < 2 ? 2 : 0;
    }
    const char *role = argv[1];
    if (strcmp(role, "relay") && strcmp(role, "garbage") && strcmp(role, "attack")) {
        fprintf(stderr,
                "armchair-fault-proxy: unknown role '%s': relay, garbage or attack "
                "(try --help)\n",
                role);
        return 2;
    }
    const char *sim_url = NULL, *planner_url = NULL, *robot_url = NULL, *url = NULL;
    const char *key_path = NULL, *log_path = NULL, *kinds = "forge,capture,flip";
    double drop[4] = { 0, 0, 0, 0 }, rate = 200.0;
    unsigned long long seed = 1, robots = 2, v = 0;
    int verbose = 0;
    enum {
        O_VERBOSE = 256,
        O_SIM_URL,
        O_PLANNER_URL,
        O_ROBOT_URL,
        O_LCM_URL,
        O_KEY,
        O_LOG,
        O_KINDS,
        O_DROP_PLAN,
        O_DROP_CMD,
        O_DROP_STATE,
        O_DROP_TEAM,
        O_SEED,
        O_ROBOTS,
        O_RATE
    };
    static const struct option options[] = {
        { "verbose", no_argument, NULL, O_VERBOSE },
        { "sim-url", required_argument, NULL, O_SIM_URL },
        { "planner-url", required_argument, NULL, O_PLANNER_URL },
        { "robot-url", required_argument, NULL, O_ROBOT_URL },
        { "lcm-url", required_argument, NULL, O_LCM_URL },
        { "key", required_argument, NULL, O_KEY },
        { "log", required_argument, NULL, O_LOG },
        { "kinds", required_argument, NULL, O_KINDS },
        { "drop-plan", required_argument, NULL, O_DROP_PLAN },
        { "drop-cmd", required_argument, NULL, O_DROP_CMD },
        { "drop-state", required_argument, NULL, O_DROP_STATE },
        { "drop-team", required_argument, NULL, O_DROP_TEAM },
        { "seed", required_argument, NULL, O_SEED },
        { "robots", required_argument, NULL, O_ROBOTS },
        { "rate", required_argument, NULL, O_RATE },
        { NULL, 0, NULL, 0 },
    };
    /* the role is argv[1]; its options follow (core/cli.h) */
    arm_cli_t c;
    arm_cli_init(&c, "armchair-fault-proxy", argc - 1, argv + 1, options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        const char *a = c.name, *val = c.arg;
        int rc = 0;
        switch (id) {
        case ARM_CLI_HELP: usage(stdout); return 0;
        case ARM_CLI_ERROR: return 2;
        case O_VERBOSE: verbose = 1; break;
        case O_SIM_URL: sim_url = val; break;
        case O_PLANNER_URL: planner_url = val; break;
        case O_ROBOT_URL: robot_url = val; break;
        case O_LCM_URL: url = val; break;
        case O_KEY: key_path = val; break;
        case O_LOG: log_path = val; break;
        case O_KINDS: kinds = val; break;
        case O_DROP_PLAN: rc = parse_prob(a, val, &drop[0]); break;
        case O_DROP_CMD: rc = parse_prob(a, val, &drop[1]); break;
        case O_DROP_STATE: rc = parse_prob(a, val, &drop[2]); break;
        case O_DROP_TEAM: rc = parse_prob(a, val, &drop[3]); break;
        case O_SEED: rc = parse_u64(a, val, 0, UINT64_MAX / 16, &seed); break;
        case O_ROBOTS: rc = parse_u64(a, val, 1, 9, &robots); break;
        case O_RATE:
            rc = parse_u64(a, val, 1, 100000, &v);
            rate = (double)v;
            break;
        default: rc = arm_cli_fail(&c, "not handled (a bug)"); break;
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
            fprintf(stderr, "armchair-fault-proxy relay: --sim-url, --planner-url and --robot-url "
                            "are required\n");
            return 2;
        }
        return run_relay(sim_url, planner_url, robot_url, drop, seed, verbose);
    }
    if (!strcmp(role, "garbage")) return run_garbage(url, rate, (int)robots, seed, key_path);
    if (!strcmp(role, "attack")) return run_attack(url, kinds, key_path, log_path, seed);
    return 2; /* not reached: the role was checked first */
}
