/*
 * bench-auth: the cost of message authentication (core/auth.h, docs/SECURITY.md).
 *
 * For each message of the system, encoded at its real size (TEAM_STATE, PLAN,
 * ROBOT_STATE_<i>, ROBOT_CMD_<i>, MISSION_EVENT), the thread CPU time of signing (append
 * the HMAC-SHA-512-256 trailer) and of verifying (tag, constant-time compare, window), and
 * for reference of the LCM encode and decode of the same message: median and p95 over
 * --iters repetitions, in microseconds. Then the cost per step of a lockstep mission with
 * --robots n and --substeps s (one TEAM_STATE, one PLAN, n*s ROBOT_STATEs and n*s
 * ROBOT_CMDs; each message signed once and verified by each of its receivers: TEAM_STATE
 * by the planner, PLAN by the sim and n firmwares, ROBOT_STATE_<i> by firmware i,
 * ROBOT_CMD_<i> by the sim), per process and in all, against the 1 s sampling period; and
 * the firmware's share (verify 1 PLAN and s states, sign s commands per step).
 *
 * Usage: bench-auth [--iters N] [--robots N] [--substeps S]
 * Prints a table on stdout. Times are CPU time of this thread (CLOCK_THREAD_CPUTIME_ID),
 * so a loaded machine changes them little; state nproc and the load with any figure.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "armchair_mission_event_t.h"
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include <sodium.h>

#include "core/cli.h"
#include "core/auth.h"
#include "lcm_types/channels.h"

#define BENCH_MAX_ITERS 200000
#define BENCH_BUF_BYTES (64 * 1024)
#define BENCH_BATCH     16 /* operations per timed sample (the clock's own cost is ~0.1 us) */

enum { M_TEAM, M_PLAN, M_STATE, M_CMD, M_EVENT, M_N };
static const char *k_name[M_N] = { "TEAM_STATE", "PLAN", "ROBOT_STATE_1", "ROBOT_CMD_1",
                                   "MISSION_EVENT" };

typedef struct figures {
    int bytes;
    double sign_med, sign_p95, verify_med, verify_p95, enc_med, dec_med;
} figures_t;

static double samples[BENCH_MAX_ITERS];
static uint8_t g_buf[BENCH_BUF_BYTES];
static uint8_t g_signed[BENCH_BATCH][BENCH_BUF_BYTES];
static armchair_team_state_t g_ts;
static armchair_plan_t g_plan;
static armchair_robot_state_t g_rs;
static armchair_robot_cmd_t g_rc;
static armchair_mission_event_t g_ev;

static double cpu_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void quantiles(int n, double *med, double *p95) {
    qsort(samples, (size_t)n, sizeof samples[0], cmp_double);
    *med = samples[n / 2];
    *p95 = samples[(int)(0.95 * (n - 1))];
}

static void fill_messages(void) {
    memset(&g_ts, 0, sizeof g_ts);
    g_ts.utime = 5000000;
    g_ts.mission_id = 1234;
    g_ts.step = 5;
    g_ts.n_targets = 6;
    g_ts.n_robots = 2;
    for (int i = 0; i < 9; i++)
        for (int k = 0; k < 4; k++) g_ts.robot_x[i][k] = 0.25 * i + k;
    memset(&g_plan, 0, sizeof g_plan);
    g_plan.utime = 5000000;
    g_plan.mission_id = 1234;
    g_plan.step = 5;
    g_plan.n_robots = 2;
    g_plan.horizon = 30;
    g_plan.n_pred = 31;
    for (int i = 0; i < 9; i++)
        for (int l = 0; l < 41; l++)
            for (int k = 0; k < 4; k++) g_plan.robot_x[i][l][k] = 0.01 * (i + l + k);
    memset(&g_rs, 0, sizeof g_rs);
    g_rs.utime = 5100000;
    g_rs.mission_id = 1234;
    g_rs.robot_id = 1;
    g_rs.step = 5;
    g_rs.substep = 1;
    memset(&g_rc, 0, sizeof g_rc);
    g_rc.utime = 5100000;
    g_rc.mission_id = 1234;
    g_rc.robot_id = 1;
    g_rc.plan_utime = 5000000;
    memset(&g_ev, 0, sizeof g_ev);
    g_ev.utime = 5000000;
    g_ev.mission_id = 1234;
}

static int encode(int m, uint8_t *buf) {
    switch (m) {
    case M_TEAM: return armchair_team_state_t_encode(buf, 0, BENCH_BUF_BYTES, &g_ts);
    case M_PLAN: return armchair_plan_t_encode(buf, 0, BENCH_BUF_BYTES, &g_plan);
    case M_STATE: return armchair_robot_state_t_encode(buf, 0, BENCH_BUF_BYTES, &g_rs);
    case M_CMD: return armchair_robot_cmd_t_encode(buf, 0, BENCH_BUF_BYTES, &g_rc);
    default: return armchair_mission_event_t_encode(buf, 0, BENCH_BUF_BYTES, &g_ev);
    }
}

static int decode(int m, const uint8_t *buf, int len) {
    static armchair_team_state_t ts;
    static armchair_plan_t pl;
    static armchair_robot_state_t rs;
    static armchair_robot_cmd_t rc;
    static armchair_mission_event_t ev;
    switch (m) {
    case M_TEAM: return armchair_team_state_t_decode(buf, 0, len, &ts);
    case M_PLAN: return armchair_plan_t_decode(buf, 0, len, &pl);
    case M_STATE: return armchair_robot_state_t_decode(buf, 0, len, &rs);
    case M_CMD: return armchair_robot_cmd_t_decode(buf, 0, len, &rc);
    default: return armchair_mission_event_t_decode(buf, 0, len, &ev);
    }
}

/* What one timed batch works on (measure's state for the steps below). */
typedef struct bench_ctx {
    int m, len, slen, bad;
    const char *chan;
    arm_auth_signer_t *s;
    arm_auth_verifier_t *v;
    uint64_t now;
} bench_ctx_t;
typedef void (*bench_step_fn)(bench_ctx_t *c);

/* The one timing loop: n samples, each BENCH_BATCH operations of run (timed, thread CPU
 * time) after prepare (untimed; may be NULL); per-operation times into samples[], their
 * median and 95th percentile into *med, *p95. */
static void time_batches(int n, bench_ctx_t *c, bench_step_fn prepare, bench_step_fn run,
                         double *med, double *p95) {
    for (int it = 0; it < n; it++) {
        if (prepare) prepare(c);
        double t0 = cpu_us();
        run(c);
        samples[it] = (cpu_us() - t0) / BENCH_BATCH;
    }
    quantiles(n, med, p95);
}

/* sign: each message into its own buffer (kept for verify) */
static void step_sign(bench_ctx_t *c) {
    for (int b = 0; b < BENCH_BATCH; b++) {
        memcpy(g_signed[b], g_buf, (size_t)c->len);
        c->slen =
            arm_auth_sign(c->s, c->chan, g_signed[b], (size_t)c->len, BENCH_BUF_BYTES, c->now);
        c->bad += c->slen < 0;
    }
}

/* verify: fresh signatures each sample (a replay would stop at the window) */
static void step_verify(bench_ctx_t *c) {
    for (int b = 0; b < BENCH_BATCH; b++)
        c->bad += arm_auth_verify(c->v, c->chan, g_signed[b], (size_t)c->slen, 0xffffffffu, c->now,
                                  NULL, NULL) != ARM_AUTH_OK;
}

static void step_encode(bench_ctx_t *c) {
    for (int b = 0; b < BENCH_BATCH; b++) encode(c->m, g_signed[b]);
}

static void step_decode(bench_ctx_t *c) {
    for (int b = 0; b < BENCH_BATCH; b++) decode(c->m, g_buf, c->len);
}

static int measure(int m, int iters, const arm_auth_key_t *key, figures_t *f) {
    arm_auth_signer_t s;
    static arm_auth_verifier_t v;
    bench_ctx_t c = { .m = m, .chan = k_name[m], .s = &s, .v = &v };
    c.len = encode(m, g_buf);
    if (c.len < 0) return -1;
    f->bytes = c.len;
    arm_auth_signer_init(&s, key, ARM_AUTH_SENDER_SIM);
    arm_auth_verifier_init(&v, key, 0);
    c.now = arm_auth_wall_us();
    const int n = iters / BENCH_BATCH;
    double p95;
    time_batches(n, &c, NULL, step_sign, &f->sign_med, &f->sign_p95);
    time_batches(n, &c, step_sign, step_verify, &f->verify_med, &f->verify_p95);
    time_batches(n, &c, NULL, step_encode, &f->enc_med, &p95);
    time_batches(n, &c, NULL, step_decode, &f->dec_med, &p95);
    return c.bad ? -1 : 0;
}

int main(int argc, char **argv) {
    int iters = 20000, robots = 2, substeps = 10;
    enum { O_ITERS = 256, O_ROBOTS, O_SUBSTEPS };
    static const struct option options[] = {
        { "iters", required_argument, NULL, O_ITERS },
        { "robots", required_argument, NULL, O_ROBOTS },
        { "substeps", required_argument, NULL, O_SUBSTEPS },
        { NULL, 0, NULL, 0 },
    };
    arm_cli_t c; /* core/cli.h */
    arm_cli_init(&c, "bench-auth", argc, argv, options, "", false);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        int rc;
        switch (id) {
        case ARM_CLI_HELP:
            printf("usage: bench-auth [--iters N (%d..%d)] [--robots N (1..9)] "
                   "[--substeps S (1..100)]\n",
                   BENCH_BATCH * 10, BENCH_MAX_ITERS);
            return 0;
        case ARM_CLI_ERROR: return 2;
        case O_ITERS: rc = arm_cli_intv_arg(&c, BENCH_BATCH * 10, BENCH_MAX_ITERS, &iters); break;
        case O_ROBOTS: rc = arm_cli_intv_arg(&c, 1, 9, &robots); break;
        case O_SUBSTEPS: rc = arm_cli_intv_arg(&c, 1, 100, &substeps); break;
        default: rc = arm_cli_fail(&c, "not handled (a bug)"); break;
        }
        if (rc != 0) return 2;
    }
    if (arm_auth_init() != ARM_OK) {
        fprintf(stderr, "bench-auth: libsodium cannot start\n");
        return 1;
    }
    arm_auth_key_t key;
    for (int i = 0; i < ARM_AUTH_KEY_BYTES; i++) key.bytes[i] = (uint8_t)(37 * i + 11);
    fill_messages();
    figures_t f[M_N];
    printf("bench-auth: HMAC-SHA-512-256 (libsodium %s), trailer %d bytes, %d iterations, "
           "thread CPU time, us\n\n",
           sodium_version_string(), ARM_AUTH_TRAILER_BYTES, iters);
    printf("| message | bytes | sign median | sign p95 | verify median | verify p95 | "
           "LCM encode median | LCM decode median |\n|---|---|---|---|---|---|---|---|\n");
    for (int m = 0; m < M_N; m++) {
        if (measure(m, iters, &key, &f[m]) != 0) {
            fprintf(stderr, "bench-auth: %s: encode, sign or verify failed\n", k_name[m]);
            return 1;
        }
        printf("| %s | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", k_name[m], f[m].bytes,
               f[m].sign_med, f[m].sign_p95, f[m].verify_med, f[m].verify_p95, f[m].enc_med,
               f[m].dec_med);
    }
    const int ns = robots * substeps;
    const double sim = f[M_TEAM].sign_med + ns * f[M_STATE].sign_med + f[M_PLAN].verify_med +
                       ns * f[M_CMD].verify_med;
    const double planner = f[M_TEAM].verify_med + f[M_PLAN].sign_med;
    const double fw = f[M_PLAN].verify_med + substeps * (f[M_STATE].verify_med + f[M_CMD].sign_med);
    const double total = sim + planner + robots * fw;
    printf("\nper step (%d robots, %d substeps: 1 TEAM_STATE, 1 PLAN, %d ROBOT_STATE, %d "
           "ROBOT_CMD), medians:\n",
           robots, substeps, ns, ns);
    printf("| process | authentication per step, us | share of the 1 s period |\n|---|---|---|\n");
    printf("| armchair-sim | %.1f | %.5f %% |\n", sim, sim * 1e-4);
    printf("| armchair-planner | %.1f | %.5f %% |\n", planner, planner * 1e-4);
    printf("| armchair-robot (each) | %.1f | %.5f %% |\n", fw, fw * 1e-4);
    printf("| all processes | %.1f | %.5f %% |\n", total, total * 1e-4);
    printf("\nfirmware: verify one PLAN %.2f us, one ROBOT_STATE %.2f us, sign one ROBOT_CMD "
           "%.2f us; per command period (T/%d) %.2f us\n",
           f[M_PLAN].verify_med, f[M_STATE].verify_med, f[M_CMD].sign_med, substeps,
           f[M_STATE].verify_med + f[M_CMD].sign_med);
    return 0;
}
