/* Faults and bad messages at the sim's LCM host and the firmware node (docs/RELIABILITY.md),
 * over memq:// with a planner peer and real firmware nodes, as tests/sim/test_mission.c:
 *   - lost commands: with a command timeout the mission completes, every lost command is
 *     counted and replaced (held within the period, else braked); with repeats each lost
 *     command is recovered by asking again;
 *   - a silent robot: braked by the sim from the start, robot_alive = 0 in TEAM_STATE;
 *   - no planner: with a plan timeout the mission completes without plans;
 *   - bad commands and plans from a spoiler on the same channels: rejected and counted, and
 *     the mission is the in-process one byte for byte;
 *   - the firmware node: a repeated state gets the same command, a state of another mission
 *     switches only at its start, times must increase, absurd states are answered with a
 *     zero brake and change nothing. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "firmware/robot_node.h"
#include "tests/sim/sim_fixture.h"

#define TEST_MAX_STEPS 5

/* ---- a small LCM system over memq: the planner peer (sim_fixture.h), these peers ------ */

/* A firmware node of robot 2 behind a lossy link: states reach it, its commands are
 * dropped every `drop_every`-th time (0: never; -1: all, a silent robot). */
typedef struct lossy_node {
    lcm_t *lcm;
    arm_node_t node; /* without LCM: the test publishes its commands */
    int drop_every;
    int n, dropped;
} lossy_node_t;

static void lossy_on_state(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    (void)chan;
    lossy_node_t *l = user;
    if (arm_node_on_state_bytes(&l->node, rbuf->data, rbuf->data_size) != ARM_OK) return;
    l->n++;
    if (l->drop_every < 0 || (l->drop_every > 0 && l->n % l->drop_every == 0)) {
        l->dropped++;
        return;
    }
    assert_int_equal(
        lcm_publish(l->lcm, "ROBOT_CMD_2", l->node.core.cmd_buf, (unsigned)l->node.core.cmd_len),
        0);
}

/* A spoiler: for every ROBOT_STATE_1 it publishes, before the firmware answers, a bad
 * ROBOT_CMD_1 for the same mission and utime (NaN acceleration) and a bad PLAN (NaN). */
typedef struct spoiler {
    lcm_t *lcm;
    int sent;
    uint8_t buf[1 << 16];
    armchair_plan_t plan;
} spoiler_t;

static void spoiler_on_state(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    (void)chan;
    spoiler_t *sp = user;
    armchair_robot_state_t s;
    assert_true(armchair_robot_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &s) >= 0);
    armchair_robot_cmd_t c;
    memset(&c, 0, sizeof c);
    c.utime = s.utime;
    c.mission_id = s.mission_id;
    c.robot_id = 1;
    c.plan_utime = -1;
    c.plan_step = -1;
    c.accel_mps2[0] = NAN;
    int len = armchair_robot_cmd_t_encode(sp->buf, 0, (int)sizeof sp->buf, &c);
    assert_int_equal(lcm_publish(sp->lcm, "ROBOT_CMD_1", sp->buf, (unsigned)len), 0);
    /* another robot's command on robot 1's channel */
    c.robot_id = 2;
    c.accel_mps2[0] = 1.0;
    len = armchair_robot_cmd_t_encode(sp->buf, 0, (int)sizeof sp->buf, &c);
    assert_int_equal(lcm_publish(sp->lcm, "ROBOT_CMD_1", sp->buf, (unsigned)len), 0);
    if (s.substep == 0) {
        memset(&sp->plan, 0, sizeof sp->plan);
        sp->plan.mission_id = s.mission_id;
        sp->plan.step = s.step;
        sp->plan.utime = (int64_t)s.step * 1000000;
        sp->plan.n_robots = 2;
        sp->plan.horizon = 1;
        sp->plan.robot_x[0][1][0] = NAN;
        len = armchair_plan_t_encode(sp->buf, 0, (int)sizeof sp->buf, &sp->plan);
        assert_int_equal(lcm_publish(sp->lcm, ARM_CHAN_PLAN, sp->buf, (unsigned)len), 0);
    }
    sp->sent++;
}

typedef struct sys {
    lcm_t *lcm;
    planner_peer_t pp;
    arm_node_t node1;
    lossy_node_t l2;
    spoiler_t sp;
    arm_world_t w;
    arm_lcm_io_t lio;
    lcm_subscription_t *subs[4];
} sys_t;

/* Robot 2's node takes the plans through its own handler (it has no LCM). */
static void plan_to_node2(const lcm_recv_buf_t *rbuf, const char *chan, void *user) {
    (void)chan;
    arm_node_on_plan_bytes((arm_node_t *)user, rbuf->data, rbuf->data_size);
}

static sys_t g_sys;

/* Run one lockstep mission: robot 1 a plain node, robot 2 behind the lossy link. */
static int run_sys(fixture_t *f, int drop_every, bool planner, bool spoil,
                   const arm_lcm_io_settings_t *ls, arm_mission_result_t *res, char **dump_text) {
    sys_t *s = &g_sys;
    char err[ARM_ERRMSG_LEN];
    memset(s, 0, sizeof *s);
    s->lcm = lcm_create("memq://");
    assert_non_null(s->lcm);
    arm_mission_settings_t ms;
    arm_mission_default_settings(&ms);
    ms.world.max_steps = TEST_MAX_STEPS;
    ms.planner.deterministic = true;
    s->pp.lcm = s->lcm;
    s->pp.silent = !planner;
    assert_int_equal(arm_planner_create(&s->pp.p, &f->scn, f->scn.n_robots, &f->hat, &ms.planner,
                                        err, sizeof err),
                     ARM_OK);
    if (spoil) { /* before the firmware: its messages come first */
        s->sp.lcm = s->lcm;
        s->subs[2] = lcm_subscribe(s->lcm, "ROBOT_STATE_1", spoiler_on_state, &s->sp);
    }
    s->subs[0] = lcm_subscribe(s->lcm, ARM_CHAN_TEAM_STATE, sim_fx_peer_on_team_state, &s->pp);
    arm_ctrl_settings_t cs;
    arm_ctrl_default_settings(&cs);
    assert_int_equal(arm_node_init(&s->node1, s->lcm, 1, &cs), ARM_OK);
    s->node1.log = NULL;
    assert_int_equal(arm_node_init(&s->l2.node, NULL, 2, &cs), ARM_OK);
    s->l2.node.log = NULL;
    s->l2.lcm = s->lcm;
    s->l2.drop_every = drop_every;
    s->subs[1] = lcm_subscribe(s->lcm, "ROBOT_STATE_2", lossy_on_state, &s->l2);
    s->subs[3] = lcm_subscribe(s->lcm, ARM_CHAN_PLAN, plan_to_node2, &s->l2.node);

    arm_world_settings_t ws = ms.world;
    ws.seed = 9;
    ws.mission_id = 77;
    assert_int_equal(arm_world_init(&s->w, &f->scn, &f->pi, &ws, err, sizeof err), ARM_OK);
    assert_int_equal(arm_lcm_io_init(&s->lio, s->lcm, &s->w, ls, err, sizeof err), ARM_OK);
    arm_mission_io_t io;
    arm_lcm_io_bind(&s->lio, &io);
    size_t len = 0;
    FILE *dump = dump_text ? open_memstream(dump_text, &len) : NULL;
    int rc = arm_mission_drive(&s->w, &io, dump, res);
    if (dump) fclose(dump);
    arm_lcm_io_cleanup(&s->lio);
    arm_node_cleanup(&s->node1);
    arm_node_cleanup(&s->l2.node);
    for (int i = 0; i < 4; i++)
        if (s->subs[i]) lcm_unsubscribe(s->lcm, s->subs[i]);
    arm_planner_destroy(s->pp.p);
    lcm_destroy(s->lcm);
    return rc;
}

static void settings(arm_lcm_io_settings_t *ls) {
    arm_lcm_io_default_settings(ls);
    ls->peer_timeout_us = 5000000;
    ls->quiet = true;
}

static void test_lost_commands(void **state) {
    fixture_t *f = *state;
    arm_lcm_io_settings_t ls;
    settings(&ls);
    ls.cmd_timeout_us = 20000;
    arm_mission_result_t r;
    /* every 3rd command of robot 2 lost */
    assert_int_equal(run_sys(f, 3, true, false, &ls, &r, NULL), ARM_OK);
    assert_true(r.end_status == ARM_WORLD_DONE_TERMINAL ||
                r.end_status == ARM_WORLD_DONE_MAX_STEPS);
    assert_true(g_sys.l2.dropped > 0);
    assert_int_equal(g_sys.lio.stats.missed_cmds, g_sys.l2.dropped);
    assert_int_equal(g_sys.lio.stats.missed_by_robot[1], g_sys.l2.dropped);
    assert_int_equal(g_sys.lio.stats.held_cmds + g_sys.lio.stats.braked_cmds, g_sys.l2.dropped);
    assert_int_equal(g_sys.lio.stats.missed_plans, 0);
    assert_int_equal(g_sys.lio.stats.dead_steps, 0); /* robot 2 answered in every step */
}

static void test_lost_commands_asked_again(void **state) {
    fixture_t *f = *state;
    arm_lcm_io_settings_t ls;
    settings(&ls);
    /* the timeout far beyond the retry: a loaded host that stalls this process past the
     * timeout before the first repeat made a lost command a missed one (200 ms did, at a
     * load of 10 on 2 cores) */
    ls.cmd_timeout_us = ls.peer_timeout_us;
    ls.cmd_retry_us = 5000;
    arm_mission_result_t r;
    assert_int_equal(run_sys(f, 3, true, false, &ls, &r, NULL), ARM_OK);
    assert_true(g_sys.l2.dropped > 0);
    /* every lost command is recovered by one repeat of the state; nothing replaced */
    assert_int_equal(g_sys.lio.stats.state_repeats, g_sys.l2.dropped);
    assert_int_equal(g_sys.lio.stats.missed_cmds, 0);
    assert_true(g_sys.l2.node.core.stats.repeats == g_sys.l2.dropped);
}

static void test_silent_robot_braked(void **state) {
    fixture_t *f = *state;
    arm_lcm_io_settings_t ls;
    settings(&ls);
    ls.cmd_timeout_us = 10000;
    arm_mission_result_t r;
    char *d = NULL;
    assert_int_equal(run_sys(f, -1, true, false, &ls, &r, &d), ARM_OK);
    assert_int_equal(g_sys.lio.stats.held_cmds, 0); /* it never sent one to hold */
    assert_int_equal(g_sys.lio.stats.braked_cmds, g_sys.l2.dropped);
    /* robot 2 never alive after instant 0 (the final TEAM_STATE is not handled here: the
     * sim publishes it last, and memq delivers only within lcm_handle) */
    assert_int_equal(g_sys.pp.alive_zero[1], r.steps - 1);
    assert_int_equal(g_sys.pp.alive_zero[0], 0);
    /* robot 2 never moves: every state of it is its start, at rest */
    const double x0 = arm_cell_x_m(f->scn.robot_start[1]), y0 = arm_cell_y_m(f->scn.robot_start[1]);
    int n = 0;
    for (char *line = strtok(d, "\n"); line; line = strtok(NULL, "\n")) {
        int k, j, id;
        long long u;
        double x[4];
        if (sscanf(line, "state %d %d %lld %d %lf %lf %lf %lf", &k, &j, &u, &id, &x[0], &x[1],
                   &x[2], &x[3]) == 8 &&
            id == 2) {
            assert_true(x[0] == x0 && x[2] == y0 && x[1] == 0.0 && x[3] == 0.0);
            n++;
        }
    }
    assert_true(n > 0);
    free(d);
}

static void test_no_planner_goes_on(void **state) {
    fixture_t *f = *state;
    arm_lcm_io_settings_t ls;
    settings(&ls);
    ls.plan_timeout_us = 10000;
    arm_mission_result_t r;
    assert_int_equal(run_sys(f, 0, false, false, &ls, &r, NULL), ARM_OK);
    assert_int_equal(g_sys.lio.stats.missed_plans, r.steps);
    assert_int_equal(r.plans, 0);
    /* without the timeout the sim stops, naming the missing plan */
    ls.plan_timeout_us = 0;
    ls.peer_timeout_us = 100000;
    assert_int_equal(run_sys(f, 0, false, false, &ls, &r, NULL), ARM_ERR_STATE);
    assert_non_null(strstr(g_sys.lio.err, "no PLAN for step 0"));
}

static void test_spoiled_mission_is_unchanged(void **state) {
    fixture_t *f = *state;
    arm_lcm_io_settings_t ls;
    settings(&ls);
    arm_mission_result_t r_clean, r_spoiled;
    char *d_clean = NULL, *d_spoiled = NULL;
    assert_int_equal(run_sys(f, 0, true, false, &ls, &r_clean, &d_clean), ARM_OK);
    assert_int_equal(run_sys(f, 0, true, true, &ls, &r_spoiled, &d_spoiled), ARM_OK);
    assert_true(g_sys.sp.sent > 0);
    /* every bad command and every bad plan rejected, none used */
    assert_int_equal(g_sys.lio.stats.rejected_cmds, 2 * g_sys.sp.sent);
    assert_int_equal(g_sys.lio.stats.rejected_plans, r_spoiled.steps);
    assert_string_equal(d_clean, d_spoiled);
    assert_memory_equal(&r_clean.counts, &r_spoiled.counts, sizeof r_clean.counts);
    /* the firmware rejected the bad plans too */
    assert_true(g_sys.node1.core.stats.plans_rejected >= r_spoiled.steps);
    free(d_clean);
    free(d_spoiled);
}

/* ---- the firmware node's context rules ------------------------------------------------- */

static arm_node_t g_node;
static uint8_t g_buf[1 << 16];

static int state_bytes(int64_t mission, int64_t utime, double x0) {
    armchair_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.mission_id = mission;
    m.robot_id = 1;
    m.step = (int32_t)(utime / 1000000);
    m.substep = (int32_t)((utime % 1000000) / 100000);
    m.x[0] = x0;
    m.x[2] = 1.5;
    return armchair_robot_state_t_encode(g_buf, 0, sizeof g_buf, &m);
}

static void test_node_context_rules(void **state) {
    (void)state;
    assert_int_equal(arm_node_init(&g_node, NULL, 1, NULL), ARM_OK);
    g_node.log = NULL;
    /* no mission yet: a mid-mission state starts one (a restarted firmware) */
    int n = state_bytes(5, 3200000, 1.5);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.ctrl.mission_id == 5);
    /* the same state again (the sim asking again): the same command bytes again */
    uint8_t first[ARM_FW_CMD_BUF_LEN];
    memcpy(first, g_node.core.cmd_buf, sizeof first);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_memory_equal(first, g_node.core.cmd_buf, (size_t)g_node.core.cmd_len);
    assert_true(g_node.core.stats.repeats == 1);
    /* times must increase: an older state is not answered */
    int64_t cmds = g_node.core.stats.cmds;
    n = state_bytes(5, 3100000, 1.5);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_STATE);
    assert_true(g_node.core.stats.cmds == cmds);
    /* another mission mid-way (a spoofed or stale state) does not switch */
    n = state_bytes(6, 3300000, 1.5);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_STATE);
    assert_true(g_node.core.ctrl.mission_id == 5 && g_node.core.stats.missions == 1);
    /* an absurd state: answered with a zero brake, the mission unchanged */
    n = state_bytes(6, 0, -1e308);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_INVALID);
    assert_true(g_node.core.ctrl.mission_id == 5);
    assert_int_equal(g_node.core.cmd.mode, ARM_CTRL_MODE_BRAKING);
    assert_true(g_node.core.cmd.accel_mps2[0] == 0.0 && g_node.core.cmd.accel_mps2[1] == 0.0);
    /* a state outside the step it names */
    armchair_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = 4500000;
    m.mission_id = 5;
    m.robot_id = 1;
    m.step = 3;
    n = armchair_robot_state_t_encode(g_buf, 0, sizeof g_buf, &m);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_ERR_STATE);
    /* the next mission's first state switches */
    n = state_bytes(6, 0, 1.5);
    assert_int_equal(arm_node_on_state_bytes(&g_node, g_buf, (size_t)n), ARM_OK);
    assert_true(g_node.core.ctrl.mission_id == 6 && g_node.core.stats.missions == 2);
    assert_true(g_node.core.cmd.rejected_msgs == 4);
    arm_node_cleanup(&g_node);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lost_commands),
        cmocka_unit_test(test_lost_commands_asked_again),
        cmocka_unit_test(test_silent_robot_braked),
        cmocka_unit_test(test_no_planner_goes_on),
        cmocka_unit_test(test_spoiled_mission_is_unchanged),
        cmocka_unit_test(test_node_context_rules),
    };
    return cmocka_run_group_tests(tests, sim_fx_setup, sim_fx_teardown);
}
