/*
 * armchair-planner: TEAM_STATE -> Algorithm 1 on pi_hat -> MILP (GLPK) -> PLAN, over LCM;
 * or one offline solve (--solve SCENARIO --state FILE) that prints the plan.
 * Options and the state file format: --help, and docs/PLANNER.md.
 */
#include <dlfcn.h>
#include <errno.h>
#include <glpk.h>
#include <inttypes.h>
#include <lcm/lcm.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "armchair_plan_t.h"
#include "armchair_team_state_t.h"
#include "core/cli.h"
#include "core/policy_table.h"
#include "core/scenario.h"
#include "lcm_types/channels.h"
#include "core/ratelog.h"
#include "msg/msg_auth.h"
#include "msg/msg_echo.h"
#include "msg/msg_check.h"
#include "msg/msg_convert.h"
#include "planner/planner.h"

#define PLAN_BUF_BYTES (64 * 1024) /* armchair_plan_t is about 18 kB encoded */
#define TS_BUF_BYTES   1024        /* armchair_team_state_t is about 450 bytes encoded */

static volatile sig_atomic_t g_stop = 0; /* set by SIGINT / SIGTERM only */

/* ---- fault injection: solver time-outs (docs/RELIABILITY.md) ----------------------------
 * With --fault-solver-timeout A-B (or --fault-search-timeout A-B), while the planner plans a
 * TEAM_STATE whose step is in A..B, every GLPK solve (glp_simplex and glp_intopt: the root
 * LP, the repair LP of the warm start, the rollout and braking MILPs; or only glp_intopt,
 * the branch and bound) returns GLP_ETMLIM at once, as when its time limit is hit before
 * anything is found. The planner library is unchanged: these two definitions take the
 * place of libglpk's for the whole process (the executable's symbols come first) and call
 * the real ones through dlsym(RTLD_NEXT) when no fault is active. */
enum { FAULT_NONE = 0, FAULT_ALL = 1, FAULT_SEARCH = 2 };
static int g_fault_now = FAULT_NONE; /* the kind active for the step being planned */
static long g_fault_calls = 0;       /* GLPK calls answered with GLP_ETMLIM */

int glp_simplex(glp_prob *P, const glp_smcp *parm) {
    typedef int (*fn_t)(glp_prob *, const glp_smcp *);
    static fn_t real = NULL;
    if (g_fault_now == FAULT_ALL) {
        g_fault_calls++;
        return GLP_ETMLIM;
    }
    if (!real) *(void **)&real = dlsym(RTLD_NEXT, "glp_simplex");
    return real(P, parm);
}

int glp_intopt(glp_prob *P, const glp_iocp *parm) {
    typedef int (*fn_t)(glp_prob *, const glp_iocp *);
    static fn_t real = NULL;
    if (g_fault_now == FAULT_ALL || g_fault_now == FAULT_SEARCH) {
        g_fault_calls++;
        return GLP_ETMLIM;
    }
    if (!real) *(void **)&real = dlsym(RTLD_NEXT, "glp_intopt");
    return real(P, parm);
}

/* "A-B" (or "A"): 0 <= A <= B <= ARM_CHECK_MAX_STEP. */
static int parse_steps(const char *s, int *a, int *b) {
    char *end = NULL;
    errno = 0;
    long x = strtol(s, &end, 10), y;
    if (errno || end == s || x < 0 || x > ARM_CHECK_MAX_STEP) return -1;
    if (*end == '\0') {
        y = x;
    } else {
        if (*end != '-') return -1;
        const char *t = end + 1;
        y = strtol(t, &end, 10);
        if (errno || end == t || *end != '\0' || y < x || y > ARM_CHECK_MAX_STEP) return -1;
    }
    *a = (int)x;
    *b = (int)y;
    return 0;
}

/* A solve ends at its next callback after a signal (settings.stop); the backstop exits
 * if the process still runs 1 s later (an LP that no callback interrupts). */
static void on_alarm(int sig) {
    (void)sig;
    static const char msg[] = "armchair-planner: still running 1 s after the signal: exit\n";
    if (write(2, msg, sizeof msg - 1) < 0) { /* nothing to do */
    }
    _exit(1);
}

static void on_signal(int sig) {
    (void)sig;
    if (!g_stop) alarm(1);
    g_stop = 1;
}

static void usage(FILE *f) {
    fprintf(
        f,
        "usage: armchair-planner --scenario PATH [options]          (LCM process)\n"
        "       armchair-planner --solve PATH --state FILE [options] (one offline solve)\n"
        "\n"
        "Subscribes to TEAM_STATE, publishes PLAN for every valid message (channels of\n"
        "lcm_types/channels.h). Every TEAM_STATE is checked first (msg/msg_check.h: robot\n"
        "and target counts, the scenario's target list, ids and enumerations, finite numbers,\n"
        "utime = step * T, steps not going back within a mission, another mission only from\n"
        "its step 0): a message that fails is counted (plan.rejected_msgs), logged at most\n"
        "once a second, and not answered. A TEAM_STATE equal byte for byte to the last one\n"
        "answered (the sim asking again after a lost PLAN) gets the same PLAN again. The planner "
        "then rejects states it cannot plan\n"
        "(a robot outside the arena, a bad human cell) with a braking plan. A TEAM_STATE\n"
        "whose status is done is answered with a DONE plan. SIGINT / SIGTERM stop the\n"
        "process cleanly; it prints its counters on the way out.\n"
        "\n"
        "options:\n"
        "  --scenario PATH      scenario file (scenarios/*.scn)\n"
        "  --table PATH         AIRL policy table (default data/tables/<scenario name>.airl.tbl);\n"
        "                       a missing table or one for another layout stops start-up\n"
        "  --robots N           number of robots, 1..9 (default: the scenario's robot starts)\n"
        "  --open-loop          open-loop MIP baseline: solve once at the first step of a\n"
        "                       mission, then follow that plan shifted to each step\n"
        "  --deterministic      limit the search by nodes and simplex iterations, not wall\n"
        "                       time: the same input gives the same plan whatever the load\n"
        "  --time-limit-ms T    wall budget of one step, 1..60000 (default 300)\n"
        "  --horizon-max N      cap on the horizon, 1..40 (default 30)\n"
        "  --no-continuous      constraints at the sampling instants only (the paper's model):\n"
        "                       by default the paths between them are kept clear of\n"
        "                       obstacles, other robots and the walls too\n"
        "  --model M            ours (default) | paper: the paper's model as printed\n"
        "                       (docs/PLANNER_MODEL.md \"The paper configuration\")\n"
        "  --without SWITCH     turn one model switch off (after --model; repeatable):\n"
        "                       continuous, sampled-retry, shifted-fallback,\n"
        "                       cut-connectivity, self-loop-guard, human-link-prev,\n"
        "                       sampled-check\n"
        "  --lcm-url URL        LCM provider (default: LCM's default, udpm)\n"
        "  --key FILE           the mission's key (64 hex digits, mode 0600; docs/SECURITY.md):\n"
        "                       every TEAM_STATE must carry the sim's valid MAC and a fresh\n"
        "                       counter (else refused, counted per reason, not answered), every\n"
        "                       PLAN is signed. One of --key and --insecure is required.\n"
        "  --insecure           no signing, no verification (anyone on the network is obeyed)\n"
        "  --replay             with --key, for a recorded log (scripts/replay_planner.sh):\n"
        "                       TEAM_STATEs verified at any age, PLANs published unsigned\n"
        "  --solve PATH         offline: scenario PATH, solve the state of --state, print the\n"
        "                       plan, exit (0 when a MILP plan was found, 3 otherwise)\n"
        "  --state FILE         offline: the team state, text (format below)\n"
        "  --verbose            log each plan on stderr (GLPK messages with -vv)\n"
        "  --quiet              no rejection lines on stderr\n"
        "  --fault-solver-timeout A-B   fault injection: for the TEAM_STATEs of steps A..B\n"
        "                       every GLPK solve returns its time limit at once (no\n"
        "                       solution: warm start as it is, or the fallbacks)\n"
        "  --fault-search-timeout A-B   the same for the branch and bound only\n"
        "  -h, --help           this text\n"
        "exit status: 0 (a MILP plan with --solve), 1 LCM or run-time failure, 2 bad usage or\n"
        "input (options, scenario, table, state file), 3 --solve found no MILP plan\n"
        "\n"
        "state file (one item a line, '#' starts a comment; only 'human' is required; each\n"
        "key once, robot and dead once per robot; every value whole and in range; utime =\n"
        "step * T; a robot inside the arena, not in an obstacle cell; any line length):\n"
        "  step K                 sampling instant k (default 0)\n"
        "  utime US               simulated time, us (default k * 1e6)\n"
        "  mission ID             mission id (default 0)\n"
        "  human C R              human cell\n"
        "  remaining all|none|M   remaining targets: all, none, or a bit mask (decimal or 0x..)\n"
        "  robot ID RX VX RY VY   robot ID (1-based) state, m and m/s; robots not listed start\n"
        "                         at rest at their scenario start cell\n"
        "  dead ID                robot ID is not alive (TEAM_STATE robot_alive = 0): it\n"
        "                         brakes, takes no target, relays nothing; the others plan\n"
        "                         around it\n");
}

/* ---- state file -------------------------------------------------------------------- */

/* Split rest into at most max blank-separated words (in place); the number found, or
 * max + 1 when there are more. */
static int split_words(char *rest, char **w, int max) {
    int n = 0;
    for (char *t = strtok(rest, " \t\r\n"); t; t = strtok(NULL, " \t\r\n")) {
        if (n == max) return max + 1;
        w[n++] = t;
    }
    return n;
}

/* Strict (issue 14): any line length, every value the whole word and in range, no trailing
 * words, each key once (robot and dead once per robot), utime = step * T, a robot inside
 * the arena and not inside an obstacle cell; the error names the file, the line, the key. */
static int read_state_file(const char *path, const arm_scenario_t *scn, int n_robots,
                           arm_team_state_t *t, char *err, size_t errlen) {
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return ARM_ERR_IO;
    }
    memset(t, 0, sizeof *t);
    t->n_robots = n_robots;
    const uint32_t all = scn->n_targets ? (1u << scn->n_targets) - 1u : 0u;
    t->remaining = all;
    enum { K_STEP, K_UTIME, K_MISSION, K_HUMAN, K_REMAINING, K_N };
    static const char *const keys[K_N] = { "step", "utime", "mission", "human", "remaining" };
    int first_line[K_N] = { 0 }, robot_line[ARM_MAX_ROBOTS] = { 0 },
        dead_line[ARM_MAX_ROBOTS] = { 0 };
    const int64_t period_us = (int64_t)llround(scn->params.sample_period_s * 1e6);
    char *line = NULL;
    size_t cap = 0;
    char msg[ARM_ERRMSG_LEN];
    int ln = 0, rc = ARM_OK;
    msg[0] = '\0';
    ssize_t len;
    while ((len = getline(&line, &cap, f)) >= 0) {
        ln++;
        if ((size_t)len != strlen(line)) {
            snprintf(msg, sizeof msg, "a NUL byte in the line");
            goto bad;
        }
        char *h = strchr(line, '#');
        if (h) *h = '\0';
        char *w[8];
        int nw = split_words(line, w, 7);
        if (nw == 0) continue;
        const char *key = w[0];
        int k = -1;
        for (int q = 0; q < K_N; q++)
            if (!strcmp(key, keys[q])) k = q;
        if (k >= 0) {
            if (first_line[k]) {
                snprintf(msg, sizeof msg, "duplicate '%s' (first on line %d)", key, first_line[k]);
                goto bad;
            }
            first_line[k] = ln;
        }
        long long v;
        if (k == K_STEP || k == K_UTIME || k == K_MISSION) {
            if (nw != 2) {
                snprintf(msg, sizeof msg, "'%s' takes one value", key);
                goto bad;
            }
            long long hi = k == K_STEP    ? ARM_CHECK_MAX_STEP
                           : k == K_UTIME ? ARM_CHECK_MAX_UTIME
                                          : INT64_MAX;
            if (arm_cli_int_msg(key, w[1], 0, hi, &v, msg, sizeof msg) != 0) goto bad;
            if (k == K_STEP)
                t->step = (int)v;
            else if (k == K_UTIME)
                t->utime = v;
            else
                t->mission_id = v;
        } else if (k == K_HUMAN) {
            long long c, r;
            if (nw != 3) {
                snprintf(msg, sizeof msg, "'human' takes two values, C R");
                goto bad;
            }
            if (arm_cli_int_msg("human C", w[1], 0, ARM_GRID - 1, &c, msg, sizeof msg) != 0 ||
                arm_cli_int_msg("human R", w[2], 0, ARM_GRID - 1, &r, msg, sizeof msg) != 0)
                goto bad;
            t->human_cell.c = (int)c;
            t->human_cell.r = (int)r;
        } else if (k == K_REMAINING) {
            if (nw != 2) {
                snprintf(msg, sizeof msg, "'remaining' takes one value");
                goto bad;
            }
            if (!strcmp(w[1], "all")) {
                t->remaining = all;
            } else if (!strcmp(w[1], "none")) {
                t->remaining = 0;
            } else {
                char *end = NULL;
                errno = 0;
                unsigned long long m = strtoull(w[1], &end, 0);
                if (w[1][0] == '-' || errno || end == w[1] || *end != '\0' || m > all) {
                    snprintf(msg, sizeof msg,
                             "remaining: expected all, none or a mask in 0..0x%x "
                             "(%d targets), got '%s'",
                             (unsigned)all, scn->n_targets, w[1]);
                    goto bad;
                }
                t->remaining = (uint32_t)m;
            }
        } else if (!strcmp(key, "robot") || !strcmp(key, "dead")) {
            const bool is_robot = key[0] == 'r';
            if (nw != (is_robot ? 6 : 2)) {
                snprintf(msg, sizeof msg,
                         is_robot ? "'robot' takes five values, ID RX VX RY VY"
                                  : "'dead' takes one value, ID");
                goto bad;
            }
            if (arm_cli_int_msg(key, w[1], 1, n_robots, &v, msg, sizeof msg) != 0) goto bad;
            const int i = (int)v - 1;
            int *seen = is_robot ? &robot_line[i] : &dead_line[i];
            if (*seen) {
                snprintf(msg, sizeof msg, "duplicate '%s %d' (first on line %d)", key, i + 1,
                         *seen);
                goto bad;
            }
            *seen = ln;
            if (!is_robot) continue;
            static const char *const comp[4] = { "RX", "VX", "RY", "VY" };
            for (int q = 0; q < 4; q++) {
                char what[32];
                snprintf(what, sizeof what, "robot %d %s", i + 1, comp[q]);
                const double lim = q % 2 ? 2 * scn->params.v_max_mps : ARM_GRID;
                if (arm_cli_real_msg(what, w[2 + q], q % 2 ? -lim : 0.0, lim, &t->robot_x[i][q],
                                     msg, sizeof msg) != 0)
                    goto bad;
            }
            arm_cell_t cell = { (int)floor(t->robot_x[i][0]), (int)floor(t->robot_x[i][2]) };
            if (cell.c == ARM_GRID) cell.c--; /* on the far wall */
            if (cell.r == ARM_GRID) cell.r--;
            if (arm_scenario_is_obstacle(scn, cell)) {
                snprintf(msg, sizeof msg,
                         "robot %d at (%g, %g) is inside the obstacle cell (%d, %d)", i + 1,
                         t->robot_x[i][0], t->robot_x[i][2], cell.c, cell.r);
                goto bad;
            }
        } else {
            snprintf(err, errlen, "%s:%d: unknown key '%s'", path, ln, key);
            rc = ARM_ERR_PARSE;
            goto out;
        }
        continue;
    bad:
        snprintf(err, errlen, "%s:%d: %s", path, ln, msg);
        rc = ARM_ERR_PARSE;
        goto out;
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read failed", path);
        rc = ARM_ERR_IO;
        goto out;
    }
    if (!first_line[K_HUMAN]) {
        snprintf(err, errlen, "%s: no 'human C R' line", path);
        rc = ARM_ERR_PARSE;
        goto out;
    }
    if (scn->obstacle[t->human_cell.r][t->human_cell.c]) {
        snprintf(err, errlen, "%s:%d: human cell (%d, %d) is an obstacle", path,
                 first_line[K_HUMAN], t->human_cell.c, t->human_cell.r);
        rc = ARM_ERR_PARSE;
        goto out;
    }
    if (first_line[K_UTIME] && t->utime != (int64_t)t->step * period_us) {
        snprintf(err, errlen, "%s:%d: utime %lld is not step %d's (%lld = step * %lld us)", path,
                 first_line[K_UTIME], (long long)t->utime, t->step,
                 (long long)((int64_t)t->step * period_us), (long long)period_us);
        rc = ARM_ERR_PARSE;
        goto out;
    }
    for (int i = 0; i < n_robots; i++) {
        if (robot_line[i]) continue;
        if (i >= scn->n_robots) {
            snprintf(err, errlen, "%s: robot %d not given and the scenario has no start for it",
                     path, i + 1);
            rc = ARM_ERR_PARSE;
            goto out;
        }
        t->robot_x[i][0] = arm_cell_x_m(scn->robot_start[i]);
        t->robot_x[i][2] = arm_cell_y_m(scn->robot_start[i]);
    }
    for (int i = 0; i < n_robots; i++) t->robot_alive[i] = !dead_line[i];
    if (!first_line[K_UTIME]) t->utime = (int64_t)t->step * period_us;
out:
    free(line);
    fclose(f);
    return rc;
}

static void print_plan(FILE *f, const arm_scenario_t *scn, const arm_plan_t *p, int rows, int cols,
                       int bins) {
    fprintf(f, "status %s\nobjective %.9g\nbest_bound %.9g\ngap %.6g\nnodes %d\n",
            arm_plan_status_name(p->status), p->objective, p->best_bound, p->gap, p->nodes);
    static const char *const k_guarantee[] = { "none", "samples", "first-step", "paths",
                                               "continuous" };
    fprintf(f, "guarantee %s\n",
            p->guarantee >= 0 && p->guarantee <= 4 ? k_guarantee[p->guarantee] : "?");
    fprintf(f, "time_ms predict %.3f build %.3f solve %.3f\n", p->predict_ms, p->build_ms,
            p->solve_ms);
    fprintf(f, "model rows %d cols %d binaries %d\n", rows, cols, bins);
    fprintf(f, "step %d horizon %d\nprediction%s", p->step, p->horizon,
            p->pred_truncated ? " (truncated)" : "");
    for (int l = 0; l < p->n_pred; l++)
        fprintf(f, " %d,%d", p->human_pred_cell[l].c, p->human_pred_cell[l].r);
    fprintf(f, "\n");
    for (int e = 0; e < scn->n_targets; e++) {
        const char *who = "nobody";
        char buf[32];
        if (p->target_agent[e] == p->n_robots)
            who = "human";
        else if (p->target_agent[e] >= 0) {
            snprintf(buf, sizeof buf, "robot %d", p->target_agent[e] + 1);
            who = buf;
        }
        fprintf(f, "target %d %c (%d,%d): %s at step %d\n", e + 1,
                scn->targets[e].type == ARM_TARGET_A ? 'A' : 'B', scn->targets[e].cell.c,
                scn->targets[e].cell.r, who, p->target_step[e]);
    }
    for (int i = 0; i < p->n_robots; i++) {
        fprintf(f, "robot %d\n#  l        rx        vx        ry        vy        ax        ay\n",
                i + 1);
        for (int l = 0; l <= p->horizon; l++) {
            fprintf(f, "%4d %9.4f %9.4f %9.4f %9.4f", l, p->x[i][l][0], p->x[i][l][1],
                    p->x[i][l][2], p->x[i][l][3]);
            if (l < p->horizon) fprintf(f, " %9.4f %9.4f", p->u[i][l][0], p->u[i][l][1]);
            fprintf(f, "\n");
        }
    }
}

/* ---- LCM --------------------------------------------------------------------------- */

typedef struct app {
    lcm_t *lcm;
    arm_planner_t *planner;
    const arm_scenario_t *scn;
    int n_robots;
    int rejected_here;    /* messages refused before the planner (auth, undecodable, checks) */
    arm_msg_auth_t *auth; /* verifies every TEAM_STATE, signs every PLAN (msg/msg_auth.h) */
    int verbose;
    int64_t period_us; /* T of the scenario, us: TEAM_STATE(k).utime = k T */
    /* the mission being planned: steps may not go back; another mission from its step 0 */
    bool have_mission;
    int64_t mission_id;
    int last_step;
    /* counters */
    int64_t received, planned, garbage, rejected, missions;
    int fault_kind, fault_a, fault_b;
    int64_t fault_steps;
    /* the last TEAM_STATE answered, as received, and the length of its PLAN in buf: a repeat
     * of the same bytes (the sim asking again after a lost PLAN) gets the same PLAN again */
    uint8_t last_ts[TS_BUF_BYTES];
    unsigned last_ts_len;
    int plan_len;
    int64_t repeats;
    /* another planner on the URL: PLANs on ARM_CHAN_PLAN that this process did not publish
     * (msg/msg_echo.h), verified by a second endpoint (signed mode) so that a forger does
     * not count; off with --replay (a recorded log holds the original planner's PLANs) */
    arm_msg_echo_t own_plans;
    arm_msg_auth_t *watch_auth;
    int64_t foreign_plans;
    arm_ratelog_t log;
    armchair_team_state_t ts_msg;
    arm_team_state_t team;
    arm_plan_t plan;
    armchair_plan_t msg;
    uint8_t buf[PLAN_BUF_BYTES];
} app_t;

static void publish_plan(app_t *a) {
    armchair_plan_t *m = &a->msg;
    arm_plan_to_lcm(&a->plan, m);
    m->rejected_msgs = a->rejected_here + arm_planner_rejected_count(a->planner);
    int len = armchair_plan_t_encoded_size(m);
    if (len > PLAN_BUF_BYTES || armchair_plan_t_encode(a->buf, 0, PLAN_BUF_BYTES, m) < 0) {
        fprintf(stderr, "armchair-planner: cannot encode PLAN\n");
        return;
    }
    a->plan_len = 0;
    int n = arm_msg_auth_seal(a->auth, ARM_CHAN_PLAN, a->buf, (size_t)len, PLAN_BUF_BYTES);
    if (n < 0 || lcm_publish(a->lcm, ARM_CHAN_PLAN, a->buf, (unsigned)n) < 0)
        fprintf(stderr, "armchair-planner: cannot publish PLAN\n");
    else
        a->plan_len = len; /* the encoded plan; a repeat is sealed again */
    if (n > 0) arm_msg_echo_note(&a->own_plans, a->buf, (size_t)n);
}

/* A PLAN on the URL: this process's own (multicast loops it back) or another planner's. */
static void on_plan_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    app_t *a = user;
    if (arm_msg_echo_is_own(&a->own_plans, rbuf->data, rbuf->data_size)) return;
    size_t plen = 0;
    if (arm_msg_auth_recv(a->watch_auth, channel, rbuf->data, rbuf->data_size, &plen, NULL) !=
        ARM_AUTH_OK)
        return; /* not a planner of this mission (a forger, a replay): not counted here */
    a->foreign_plans++;
    arm_ratelog(&a->log,
                "a PLAN this process did not publish (%u bytes): another "
                "armchair-planner on this LCM URL? (two setups on one URL)",
                (unsigned)rbuf->data_size);
}

/* A horizon-0 hold answering a TEAM_STATE whose status is done. */
static void hold_plan(app_t *a, const armchair_team_state_t *ts, int status) {
    arm_plan_t *p = &a->plan;
    memset(p, 0, sizeof *p);
    p->utime = ts->utime;
    p->mission_id = ts->mission_id;
    p->step = ts->step;
    p->n_robots = a->n_robots;
    p->n_targets = a->scn->n_targets;
    p->status = status;
    p->best_bound = p->gap = NAN;
    for (int e = 0; e < ARM_MAX_TARGETS; e++) {
        p->target_agent[e] = ARM_AGENT_NONE;
        p->target_step[e] = -1;
    }
    if (ts->n_robots == a->n_robots)
        for (int i = 0; i < a->n_robots; i++)
            for (int k = 0; k < 4; k++)
                p->x[i][0][k] = isfinite(ts->robot_x[i][k]) ? ts->robot_x[i][k] : 0.0;
}

/* The checks of a decoded TEAM_STATE before the planner sees it (why: the reason). */
static int check_team_state(app_t *a, const armchair_team_state_t *ts, char *why, size_t n) {
    const arm_scenario_t *s = a->scn;
    int rc = arm_check_team_state_msg(ts, a->n_robots, s->n_targets, why, n);
    if (rc != ARM_OK) return rc;
    for (int e = 0; e < s->n_targets; e++)
        if (ts->target_c[e] != s->targets[e].cell.c || ts->target_r[e] != s->targets[e].cell.r ||
            ts->target_type[e] != (int8_t)s->targets[e].type) {
            snprintf(why, n, "target %d at (%d,%d) type %d, the scenario has (%d,%d) type %d",
                     e + 1, ts->target_c[e], ts->target_r[e], ts->target_type[e],
                     s->targets[e].cell.c, s->targets[e].cell.r, (int)s->targets[e].type);
            return ARM_ERR_MISMATCH;
        }
    if (ts->utime != (int64_t)ts->step * a->period_us) {
        snprintf(why, n, "utime %lld is not step %d's (%lld)", (long long)ts->utime, ts->step,
                 (long long)((int64_t)ts->step * a->period_us));
        return ARM_ERR_RANGE;
    }
    if (a->have_mission && ts->mission_id == a->mission_id && ts->step < a->last_step) {
        snprintf(why, n, "step %d after step %d of the same mission", ts->step, a->last_step);
        return ARM_ERR_STATE;
    }
    if (a->have_mission && ts->mission_id != a->mission_id && ts->step != 0) {
        snprintf(why, n,
                 "step %d of mission %lld while mission %lld runs (a new mission starts "
                 "at step 0)",
                 ts->step, (long long)ts->mission_id, (long long)a->mission_id);
        return ARM_ERR_MISMATCH;
    }
    return ARM_OK;
}

static void on_team_state_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    app_t *a = user;
    a->received++;
    /* authentication first: a refused message is counted and nothing of it is used */
    size_t plen = 0;
    int sender = -1;
    arm_auth_verdict_t av =
        arm_msg_auth_recv(a->auth, channel, rbuf->data, rbuf->data_size, &plen, &sender);
    if (av != ARM_AUTH_OK) {
        a->rejected_here++;
        arm_ratelog(&a->log, "TEAM_STATE refused (%s, sender %d, %u bytes), not answered",
                    arm_auth_verdict_name(av), sender, (unsigned)rbuf->data_size);
        return;
    }
    if (a->plan_len > 0 && plen == a->last_ts_len && memcmp(rbuf->data, a->last_ts, plen) == 0) {
        a->repeats++; /* the same state again: its plan again, not a new solve */
        int n =
            arm_msg_auth_seal(a->auth, ARM_CHAN_PLAN, a->buf, (size_t)a->plan_len, PLAN_BUF_BYTES);
        if (n < 0 || lcm_publish(a->lcm, ARM_CHAN_PLAN, a->buf, (unsigned)n) < 0)
            fprintf(stderr, "armchair-planner: cannot publish PLAN\n");
        else
            arm_msg_echo_note(&a->own_plans, a->buf, (size_t)n);
        return;
    }
    armchair_team_state_t *ts = &a->ts_msg;
    if (armchair_team_state_t_decode(rbuf->data, 0, (int)plen, ts) < 0) {
        a->garbage++;
        a->rejected_here++;
        arm_ratelog(&a->log, "undecodable TEAM_STATE (%u bytes) ignored", (unsigned)plen);
        return;
    }
    char why[200] = "";
    if (check_team_state(a, ts, why, sizeof why) != ARM_OK) {
        a->rejected++;
        a->rejected_here++;
        arm_ratelog(&a->log, "TEAM_STATE rejected (mission %lld, step %d), not answered: %s",
                    (long long)ts->mission_id, ts->step, why);
        armchair_team_state_t_decode_cleanup(ts);
        return;
    }
    /* answered below: the bytes to recognise a repeat (publish_plan sets plan_len) */
    a->plan_len = 0;
    a->last_ts_len = 0;
    if (plen <= TS_BUF_BYTES) {
        memcpy(a->last_ts, rbuf->data, plen);
        a->last_ts_len = (unsigned)plen;
    }
    if (!a->have_mission || ts->mission_id != a->mission_id) {
        a->have_mission = true;
        a->mission_id = ts->mission_id;
        a->missions++;
    }
    a->last_step = ts->step;
    if (ts->status != ARMCHAIR_TEAM_STATE_T_STATUS_RUNNING) {
        hold_plan(a, ts, ARM_PLAN_DONE);
        publish_plan(a);
        armchair_team_state_t_decode_cleanup(ts);
        return;
    }
    arm_team_state_t *t = &a->team;
    arm_team_state_from_lcm(ts, t); /* counts = the planner's (check_team_state) */
    int before = arm_planner_rejected_count(a->planner);
    bool fault = a->fault_kind != FAULT_NONE && ts->step >= a->fault_a && ts->step <= a->fault_b;
    if (fault) a->fault_steps++;
    g_fault_now = fault ? a->fault_kind : FAULT_NONE;
    arm_planner_step(a->planner, t, &a->plan);
    g_fault_now = FAULT_NONE;
    a->planned++;
    if (arm_planner_rejected_count(a->planner) != before)
        arm_ratelog(&a->log, "TEAM_STATE step %d rejected by the planner (braking plan): %s",
                    ts->step, arm_planner_last_reject(a->planner));
    if (a->verbose)
        fprintf(stderr, "armchair-planner: step %d %s N=%d obj %.4f gap %.2e %.1f ms\n", ts->step,
                arm_plan_status_name(a->plan.status), a->plan.horizon, a->plan.objective,
                a->plan.gap, a->plan.predict_ms + a->plan.build_ms + a->plan.solve_ms);
    if (fault && a->verbose)
        fprintf(stderr, "armchair-planner: step %d: solver time-out injected, plan %s\n", ts->step,
                arm_plan_status_name(a->plan.status));
    publish_plan(a);
    armchair_team_state_t_decode_cleanup(ts);
}

/* ---- main -------------------------------------------------------------------------- */

int main(int argc, char **argv) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = on_alarm;
    sigaction(SIGALRM, &sa, NULL);
    const char *scn_path = NULL, *table_path = NULL, *lcm_url = NULL, *state_path = NULL;
    bool solve = false;
    int n_robots = 0, verbose = 0;
    bool quiet = false;
    arm_msg_auth_settings_t auth_set;
    arm_msg_auth_default_settings(&auth_set);
    int fault_kind = FAULT_NONE, fault_a = 0, fault_b = -1;
    arm_planner_settings_t set;
    arm_planner_default_settings(&set);
    arm_planner_model_t model = ARM_PLANNER_MODEL_OURS;
    bool no_continuous = false;
    const char *without[16];
    int n_without = 0;
    enum {
        O_SCENARIO = 256,
        O_SOLVE,
        O_STATE,
        O_TABLE,
        O_ROBOTS,
        O_OPEN_LOOP,
        O_DETERMINISTIC,
        O_TIME_LIMIT_MS,
        O_HORIZON_MAX,
        O_NO_CONTINUOUS,
        O_MODEL,
        O_WITHOUT,
        O_LCM_URL,
        O_VERBOSE,
        O_QUIET,
        O_FAULT_SOLVER,
        O_FAULT_SEARCH
    };
    static const struct option options[] = {
        { "scenario", required_argument, NULL, O_SCENARIO },
        { "solve", required_argument, NULL, O_SOLVE },
        { "state", required_argument, NULL, O_STATE },
        { "table", required_argument, NULL, O_TABLE },
        { "robots", required_argument, NULL, O_ROBOTS },
        { "open-loop", no_argument, NULL, O_OPEN_LOOP },
        { "deterministic", no_argument, NULL, O_DETERMINISTIC },
        { "time-limit-ms", required_argument, NULL, O_TIME_LIMIT_MS },
        { "horizon-max", required_argument, NULL, O_HORIZON_MAX },
        { "no-continuous", no_argument, NULL, O_NO_CONTINUOUS },
        { "model", required_argument, NULL, O_MODEL },
        { "without", required_argument, NULL, O_WITHOUT },
        { "lcm-url", required_argument, NULL, O_LCM_URL },
        { "verbose", no_argument, NULL, O_VERBOSE },
        { "quiet", no_argument, NULL, O_QUIET },
        { "fault-solver-timeout", required_argument, NULL, O_FAULT_SOLVER },
        { "fault-search-timeout", required_argument, NULL, O_FAULT_SEARCH },
        ARM_MSG_AUTH_CLI_OPTIONS,
        ARM_MSG_AUTH_CLI_REPLAY,
        { NULL, 0, NULL, 0 },
    };
    arm_cli_t cli; /* core/cli.h: usage errors exit 2 with one line */
    arm_cli_init(&cli, "armchair-planner", argc, argv, options, "v", false);
    for (int id; (id = arm_cli_next(&cli)) != ARM_CLI_END;) {
        const char *val = cli.arg;
        if (arm_msg_auth_cli_option(&auth_set, id, val)) continue;
        switch (id) {
        case ARM_CLI_HELP: usage(stdout); return 0;
        case ARM_CLI_ERROR: return 2;
        case O_SCENARIO: scn_path = val; break;
        case O_SOLVE:
            scn_path = val;
            solve = true;
            break;
        case O_STATE: state_path = val; break;
        case O_TABLE: table_path = val; break;
        case O_ROBOTS:
            if (arm_cli_intv_arg(&cli, 1, ARM_MAX_ROBOTS, &n_robots) != 0) return 2;
            break;
        case O_OPEN_LOOP: set.open_loop = true; break;
        case O_DETERMINISTIC: set.deterministic = true; break;
        case O_TIME_LIMIT_MS:
            if (arm_cli_intv_arg(&cli, 1, 60000, &set.time_limit_ms) != 0) return 2;
            break;
        case O_HORIZON_MAX:
            if (arm_cli_intv_arg(&cli, 1, ARM_MAX_HORIZON, &set.horizon_max) != 0) return 2;
            break;
        case O_NO_CONTINUOUS: no_continuous = true; break;
        case O_MODEL:
            if (arm_planner_model_parse(val, &model) != ARM_OK) {
                arm_cli_fail(&cli, "expected ours or paper, got '%s'", val);
                return 2;
            }
            break;
        case O_WITHOUT: {
            arm_planner_settings_t probe = set;
            if (arm_planner_switch_set(&probe, val, false) != ARM_OK || n_without >= 16) {
                arm_cli_fail(&cli,
                             "unknown switch '%s' (continuous, sampled-retry, "
                             "shifted-fallback, cut-connectivity, self-loop-guard, "
                             "human-link-prev, sampled-check)",
                             val);
                return 2;
            }
            without[n_without++] = val;
            break;
        }
        case O_LCM_URL: lcm_url = val; break;
        case O_VERBOSE:
        case 'v': verbose++; break; /* -v, -vv */
        case O_QUIET: quiet = true; break;
        case O_FAULT_SOLVER:
        case O_FAULT_SEARCH:
            fault_kind = id == O_FAULT_SOLVER ? FAULT_ALL : FAULT_SEARCH;
            if (parse_steps(val, &fault_a, &fault_b) != 0) {
                arm_cli_fail(&cli, "expected steps A-B with 0 <= A <= B <= %d, got '%s'",
                             ARM_CHECK_MAX_STEP, val);
                return 2;
            }
            break;
        default: arm_cli_fail(&cli, "not handled (a bug)"); return 2;
        }
    }
    if (verbose >= 2) set.verbosity = 2;
    arm_planner_apply_model(&set, model);
    if (no_continuous) arm_planner_switch_set(&set, "continuous", false);
    for (int w = 0; w < n_without; w++) arm_planner_switch_set(&set, without[w], false);
    if (scn_path == NULL) {
        fprintf(stderr,
                "armchair-planner: --scenario PATH (or --solve PATH) is required (try --help)\n");
        return 2;
    }
    if (solve && state_path == NULL) {
        fprintf(stderr, "armchair-planner: --solve needs --state FILE\n");
        return 2;
    }
    char err[ARM_ERRMSG_LEN];
    if (arm_planner_validate_settings(&set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-planner: %s\n", err);
        return 2;
    }
    static arm_msg_auth_t auth;       /* the LCM process only (--solve reads no message) */
    static arm_msg_auth_t watch_auth; /* PLANs of another planner (on_plan_raw) */
    if (!solve) {
        int arc = arm_msg_auth_init(&auth, &auth_set, ARM_AUTH_SENDER_PLANNER, err, sizeof err);
        if (arc == ARM_OK)
            arc =
                arm_msg_auth_init(&watch_auth, &auth_set, ARM_AUTH_SENDER_PLANNER, err, sizeof err);
        if (arc != ARM_OK) {
            fprintf(stderr, "armchair-planner: %s\n", err);
            return 2;
        }
        if (auth.mode == ARM_MSG_AUTH_INSECURE)
            fprintf(stderr, "armchair-planner: --insecure: TEAM_STATEs are not verified and PLANs "
                            "not signed; anyone on the LCM network can steer the robots\n");
        else if (auth.mode == ARM_MSG_AUTH_REPLAY)
            fprintf(stderr, "armchair-planner: --replay: TEAM_STATEs verified at any age, PLANs "
                            "not signed (no robot acts on them)\n");
    }
    static arm_scenario_t scn;
    if (arm_scenario_load(&scn, scn_path, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-planner: %s\n", err);
        return 2; /* bad input, as the sim, the campaign and the firmware */
    }
    if (n_robots == 0) n_robots = scn.n_robots;
    if (n_robots < 1 || n_robots > ARM_MAX_ROBOTS) {
        fprintf(stderr, "armchair-planner: --robots %d: must be in 1..%d\n", n_robots,
                ARM_MAX_ROBOTS);
        return 2;
    }
    char tpath[512];
    /* no fallback to the test fixture: a missing table stops start-up */
    const char *given_table = table_path;
    table_path = arm_policy_table_default_path(table_path, scn.name, ARM_POLICY_AIRL, false, tpath,
                                               sizeof tpath);
    arm_policy_table_t table;
    memset(&table, 0, sizeof table);
    int trc = arm_policy_table_load(&table, table_path, &scn, ARM_POLICY_AIRL, err, sizeof err);
    if (trc != ARM_OK) {
        arm_policy_table_missing_hint(trc, given_table, scn.name, ARM_POLICY_AIRL, scn_path, err,
                                      sizeof err);
        fprintf(stderr, "armchair-planner: cannot use the AIRL table: %s\n", err);
        return 2;
    }
    arm_planner_t *planner = NULL;
    set.stop = &g_stop;
    if (arm_planner_create(&planner, &scn, n_robots, &table, &set, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-planner: %s\n", err);
        arm_policy_table_destroy(&table);
        return 1;
    }
    int status = 0;
    if (solve) {
        static arm_team_state_t team;
        static arm_plan_t plan;
        if (read_state_file(state_path, &scn, n_robots, &team, err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-planner: %s\n", err);
            status = 2;
        } else {
            arm_planner_step(planner, &team, &plan);
            int rows, cols, bins;
            arm_planner_last_model_size(planner, &rows, &cols, &bins);
            if (plan.status == ARM_PLAN_REJECTED_INPUT)
                fprintf(stderr, "armchair-planner: state rejected: %s\n",
                        arm_planner_last_reject(planner));
            print_plan(stdout, &scn, &plan, rows, cols, bins);
            status = plan.status == ARM_PLAN_OPTIMAL || plan.status == ARM_PLAN_FEASIBLE ||
                             plan.status == ARM_PLAN_DONE
                         ? 0
                         : 3;
        }
    } else {
        static app_t app;
        app.planner = planner;
        app.scn = &scn;
        app.n_robots = n_robots;
        app.verbose = verbose;
        app.period_us = llround(scn.params.sample_period_s * 1e6);
        app.fault_kind = fault_kind;
        app.fault_a = fault_a;
        app.fault_b = fault_b;
        app.log.f = quiet ? NULL : stderr;
        app.log.who = "armchair-planner";
        app.auth = &auth;
        app.watch_auth = &watch_auth;
        arm_msg_echo_reset(&app.own_plans);
        app.lcm = lcm_create(lcm_url);
        if (app.lcm == NULL) {
            fprintf(stderr, "armchair-planner: cannot create LCM (url %s)\n",
                    lcm_url ? lcm_url : "default");
            status = 1;
        } else {
            /* raw subscription: undecodable messages are counted here, not printed by the
             * generated handler; a deep queue, so that a flood of other messages cannot push
             * the sim's TEAM_STATE out (LCM's default keeps 30) */
            lcm_subscription_t *sub =
                lcm_subscribe(app.lcm, ARM_CHAN_TEAM_STATE, on_team_state_raw, &app);
            if (sub) lcm_subscription_set_queue_capacity(sub, 1000);
            lcm_subscription_t *sub_plan = NULL;
            if (auth.mode != ARM_MSG_AUTH_REPLAY) {
                sub_plan = lcm_subscribe(app.lcm, ARM_CHAN_PLAN, on_plan_raw, &app);
                if (sub_plan) lcm_subscription_set_queue_capacity(sub_plan, 1000);
            }
            if (verbose)
                fprintf(stderr, "armchair-planner: %s, %d robots, table %s, listening on %s\n",
                        scn.name, n_robots, table_path, ARM_CHAN_TEAM_STATE);
            while (!g_stop) {
                int r = lcm_handle_timeout(app.lcm, 100);
                if (r < 0 && g_stop) break; /* select() interrupted by the signal */
                if (r < 0) {
                    fprintf(stderr, "armchair-planner: LCM error\n");
                    status = 1;
                    break;
                }
            }
            if (sub) lcm_unsubscribe(app.lcm, sub);
            if (sub_plan) lcm_unsubscribe(app.lcm, sub_plan);
            lcm_destroy(app.lcm);
            fprintf(stderr,
                    "armchair-planner: %" PRId64 " TEAM_STATE received, %" PRId64
                    " planned, %" PRId64 " repeats answered again, %" PRId64 " rejected, %" PRId64
                    " undecodable, %d rejected by the planner, %" PRId64 " missions, %" PRId64
                    " steps with an injected solver time-out (%ld GLPK calls)\n",
                    app.received, app.planned, app.repeats, app.rejected, app.garbage,
                    arm_planner_rejected_count(planner), app.missions, app.fault_steps,
                    g_fault_calls);
            char line[ARM_ERRMSG_LEN];
            arm_msg_auth_format(&auth, line, sizeof line);
            fprintf(stderr, "armchair-planner: %s\n", line);
            if (app.foreign_plans > 0)
                fprintf(stderr,
                        "armchair-planner: DUPLICATE: %" PRId64 " PLANs of another "
                        "planner on this LCM URL (two setups on one URL?)\n",
                        app.foreign_plans);
        }
    }
    arm_planner_destroy(planner);
    arm_policy_table_destroy(&table);
    arm_msg_auth_destroy(&auth);
    arm_msg_auth_destroy(&watch_auth);
    return status;
}
