/* Tests of sim/step_loop, sim/mission (in-process runner) and sim/lcm_io (the LCM host):
 * same seed = same mission; the LCM host over memq:// with real firmware nodes and a
 * planner peer gives the in-process mission's trajectory dump byte for byte. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "firmware/robot_node.h"
#include "tests/sim/sim_fixture.h"

#define TEST_MAX_STEPS 6

static void mission_settings(arm_mission_settings_t *ms, arm_method_t method) {
    arm_mission_default_settings(ms);
    ms->method = method;
    ms->world.max_steps = TEST_MAX_STEPS;
    ms->planner.deterministic = true;
}

/* Run one in-process mission; the dump goes to a malloc'd string (*text, caller frees). */
static void run_inproc(fixture_t *f, arm_method_t method, uint64_t seed, arm_mission_result_t *res,
                       char **text) {
    static arm_mission_t m;
    arm_mission_settings_t ms;
    char err[ARM_ERRMSG_LEN];
    size_t len = 0;
    mission_settings(&ms, method);
    assert_int_equal(arm_mission_init(&m, &f->scn, &f->pi, &f->hat, &ms, err, sizeof err), ARM_OK);
    FILE *dump = open_memstream(text, &len);
    assert_non_null(dump);
    assert_int_equal(arm_mission_run(&m, seed, 77, dump, res, err, sizeof err), ARM_OK);
    fclose(dump);
    arm_mission_destroy(&m);
}

/* The summary.json of a result, as armchair-sim writes it (env1_sparse, armchair, seed 5,
 * mission 77); a malloc'd string, the caller frees. */
static char *summary_text(const arm_mission_result_t *r, const char *mode) {
    char *js = NULL;
    size_t len = 0;
    FILE *o = open_memstream(&js, &len);
    assert_non_null(o);
    assert_int_equal(
        arm_mission_write_summary(o, r, "env1_sparse", ARM_METHOD_ARMCHAIR, 5, 77, mode), ARM_OK);
    fclose(o);
    return js;
}

/* Issue 13 item 1, env1 seed 4 with the heuristic tables (full length): a sampled-retry
 * plan at step 7 left robot 2 0.84 m below the north wall at 2.2 m/s, and the next plan,
 * its segment 0 waived, took its body 0.10 m out of the arena mid-step (a strict
 * collision). With sampled_check and exact_first_segment (ours' defaults) no plan is
 * instant-only and the mission has no strict collision. */
static void test_no_instant_only_plans_no_strict_contact(void **state) {
    fixture_t *f = *state;
    static arm_mission_t m;
    char err[ARM_ERRMSG_LEN];
    for (int pass = 0; pass < 2; pass++) {
        arm_mission_settings_t ms;
        arm_mission_default_settings(&ms);
        ms.method = ARM_METHOD_ARMCHAIR;
        ms.planner.deterministic = true;
        if (pass == 0) { /* as before */
            ms.planner.sampled_check = false;
            ms.planner.exact_first_segment = false;
        }
        arm_mission_result_t r;
        assert_int_equal(arm_mission_init(&m, &f->scn, &f->pi, &f->hat, &ms, err, sizeof err),
                         ARM_OK);
        assert_int_equal(arm_mission_run(&m, 4, 4, NULL, &r, err, sizeof err), ARM_OK);
        arm_mission_destroy(&m);
        if (pass == 0) {
            assert_true(r.plans_samples_only > 0);
            assert_true(r.counts.collisions_strict > 0);
        } else {
            assert_int_equal(r.plans_samples_only, 0);
            assert_int_equal(r.counts.collisions_strict, 0);
            assert_int_equal(r.counts.collisions_sample, 0);
        }
    }
}

/* Issue 13 item 1, env2 seed 180 with the committed trained tables (data/tables; a retrain
 * may need another seed): the plan of step 7 crosses the predicted human's path on its
 * second step, and at step 8 robot 2 can no longer brake clear: a robot-human contact
 * between the instants while she walks as predicted. With human_step_check the step-7 plan
 * is solved again with her swept box on its first two steps, and the mission has none. */
static void test_human_step_check_keeps_robots_off_her_predicted_path(void **state) {
    (void)state;
    static arm_mission_t m;
    char err[ARM_ERRMSG_LEN];
    arm_scenario_t scn;
    arm_policy_table_t pi, hat;
    assert_int_equal(arm_scenario_load(&scn, "scenarios/env2_grouped.scn", err, sizeof err),
                     ARM_OK);
    assert_int_equal(arm_policy_table_load(&pi, "data/tables/env2_grouped.human.tbl", &scn,
                                           ARM_POLICY_HUMAN, err, sizeof err),
                     ARM_OK);
    assert_int_equal(arm_policy_table_load(&hat, "data/tables/env2_grouped.airl.tbl", &scn,
                                           ARM_POLICY_AIRL, err, sizeof err),
                     ARM_OK);
    for (int pass = 0; pass < 2; pass++) {
        arm_mission_settings_t ms;
        arm_mission_default_settings(&ms);
        ms.method = ARM_METHOD_ARMCHAIR;
        ms.planner.deterministic = true;
        assert_true(ms.planner.human_step_check); /* the default */
        ms.planner.human_step_check = pass == 1;
        arm_mission_result_t r;
        assert_int_equal(arm_mission_init(&m, &scn, &pi, &hat, &ms, err, sizeof err), ARM_OK);
        assert_int_equal(arm_mission_run(&m, 180, 180, NULL, &r, err, sizeof err), ARM_OK);
        arm_mission_destroy(&m);
        if (pass == 0)
            assert_true(r.counts.collisions_strict_by_kind[ARM_COLL_ROBOT_HUMAN] > 0);
        else
            assert_int_equal(r.counts.collisions_strict, 0);
        assert_int_equal(r.counts.collisions_sample, 0);
    }
    arm_policy_table_destroy(&pi);
    arm_policy_table_destroy(&hat);
}

static void test_method_names(void **state) {
    (void)state;
    arm_method_t m;
    assert_int_equal(arm_method_parse("open-loop", &m), ARM_OK);
    assert_int_equal(m, ARM_METHOD_OPEN_LOOP);
    assert_string_equal(arm_method_name(ARM_METHOD_NO_SUPPORT), "no-support");
    assert_int_equal(arm_method_parse("closed-loop", &m), ARM_ERR_INVALID);
}

static void test_same_seed_same_mission(void **state) {
    fixture_t *f = *state;
    arm_mission_result_t r1, r2, r3;
    char *d1 = NULL, *d2 = NULL, *d3 = NULL;
    run_inproc(f, ARM_METHOD_ARMCHAIR, 5, &r1, &d1);
    run_inproc(f, ARM_METHOD_ARMCHAIR, 5, &r2, &d2);
    run_inproc(f, ARM_METHOD_ARMCHAIR, 6, &r3, &d3);
    assert_string_equal(d1, d2);
    assert_memory_equal(&r1.counts, &r2.counts, sizeof r1.counts);
    assert_true(strcmp(d1, d3) != 0);
    assert_true(r1.steps >= 1 && r1.steps <= TEST_MAX_STEPS);
    assert_int_equal(r1.plans, r1.steps); /* one plan per running step */
    assert_int_equal(r1.counts.instants, r1.steps + 1);
    assert_non_null(strstr(d1, "\nplan 0 "));
    assert_non_null(strstr(d1, "\nstate 0 0 0 1 "));
    free(d1);
    free(d2);
    free(d3);
}

static void test_no_support(void **state) {
    fixture_t *f = *state;
    arm_mission_result_t r;
    char *d = NULL;
    run_inproc(f, ARM_METHOD_NO_SUPPORT, 5, &r, &d);
    assert_int_equal(r.plans, 0);
    assert_int_equal(r.counts.collisions_strict, 0);
    assert_int_equal(r.counts.disconnections, 0);
    assert_int_equal(r.counts.targets_by_robots, 0);
    assert_null(strstr(d, "\nstate "));
    /* the human's actions do not depend on the robots until a robot captures something:
     * with the same seed its first step equals the supported mission's */
    free(d);
}

static void test_open_loop_runs(void **state) {
    fixture_t *f = *state;
    arm_mission_result_t r;
    char *d = NULL;
    run_inproc(f, ARM_METHOD_OPEN_LOOP, 5, &r, &d);
    assert_true(r.steps >= 1);
    assert_int_equal(r.plans, r.steps);
    free(d);
}

static void test_summary_json(void **state) {
    fixture_t *f = *state;
    arm_mission_result_t r;
    char *d = NULL;
    run_inproc(f, ARM_METHOD_ARMCHAIR, 5, &r, &d);
    char *js = summary_text(&r, "in-process");
    assert_non_null(strstr(js, "\"method\": \"armchair\""));
    assert_non_null(strstr(js, "\"collisions_strict_by_kind\": {\"robot_robot\": "));
    char want[64];
    snprintf(want, sizeof want, "\"steps\": %d,", r.steps);
    assert_non_null(strstr(js, want));
    free(js);
    free(d);
}

/* Issue 14: an in-process mission is never degraded; a health with counts is, with its
 * reasons and the processes at fault in the summary. */
static void test_summary_degraded(void **state) {
    fixture_t *f = *state;
    arm_mission_result_t r;
    char *d = NULL;
    run_inproc(f, ARM_METHOD_ARMCHAIR, 5, &r, &d);
    assert_int_equal(r.health.reasons, 0u);
    char *js = summary_text(&r, "in-process");
    assert_non_null(strstr(js, "\"degraded\": false,"));
    assert_non_null(strstr(js, "\"degraded_reasons\": [],"));
    free(js);
    r.health.plans_missing = 13;
    r.health.planner_rejections = 14;
    r.health.peer_rejections = 14;
    r.health.cmds_substituted = 20;
    r.health.cmds_substituted_by_robot[1] = 20;
    r.health.duplicate_ids = 1;
    r.health.robot_duplicate[0] = true;
    arm_mission_health_finish(&r.health);
    assert_int_equal(r.health.reasons, ARM_DEGRADED_PLANS_MISSING | ARM_DEGRADED_CMDS_SUBSTITUTED |
                                           ARM_DEGRADED_PEER_REJECTIONS |
                                           ARM_DEGRADED_DUPLICATE_IDS);
    js = summary_text(&r, "realtime");
    assert_non_null(strstr(js, "\"degraded\": true,"));
    assert_non_null(strstr(js,
                           "\"degraded_reasons\": [\"plans-missing\", \"commands-substituted\", "
                           "\"peer-rejections\", \"duplicate-robot-ids\"],"));
    assert_non_null(strstr(js, "\"at_fault\": [\"armchair-planner: 13 steps without a plan"));
    assert_non_null(strstr(js, "\"armchair-robot --id 1: 0 commands substituted, 0 messages it "
                               "rejected, answered by two processes\""));
    assert_non_null(strstr(js, "\"armchair-robot --id 2: 20 commands substituted"));
    assert_string_equal(arm_degraded_reason_name(ARM_DEGRADED_N_REASONS), "?");
    free(js);
    /* a second planner on the URL (issue 14: two setups on one LCM URL) */
    memset(&r.health, 0, sizeof r.health);
    r.health.duplicate_plans = 3;
    arm_mission_health_finish(&r.health);
    assert_int_equal(r.health.reasons, ARM_DEGRADED_DUPLICATE_PLANNERS);
    js = summary_text(&r, "lockstep");
    assert_non_null(strstr(js, "\"duplicate_plans\": 3,"));
    assert_non_null(strstr(js, "\"degraded_reasons\": [\"duplicate-planners\"],"));
    assert_non_null(strstr(js, "answered by two planners"));
    free(js);
    free(d);
}

/* Issue 14: a set stop flag ends an in-process mission at its next step, with an error. */
static void test_stop_flag_interrupts(void **state) {
    fixture_t *f = *state;
    static arm_mission_t m;
    static volatile sig_atomic_t stop = 1;
    arm_mission_settings_t ms;
    arm_mission_result_t r;
    char err[ARM_ERRMSG_LEN];
    mission_settings(&ms, ARM_METHOD_ARMCHAIR);
    ms.stop = &stop;
    assert_int_equal(arm_mission_init(&m, &f->scn, &f->pi, &f->hat, &ms, err, sizeof err), ARM_OK);
    assert_int_equal(arm_mission_run(&m, 5, 77, NULL, &r, err, sizeof err), ARM_ERR_STATE);
    assert_non_null(strstr(err, "interrupted"));
    assert_int_equal(r.steps, 0);
    arm_mission_destroy(&m);
}

/* ---- the LCM host over memq:// ---------------------------------------------------------- */

static void test_lcm_host_equals_in_process(void **state) {
    fixture_t *f = *state;
    static arm_world_t w;
    static arm_lcm_io_t lio;
    static arm_node_t nodes[2];
    static planner_peer_t pp;
    char err[ARM_ERRMSG_LEN];
    arm_mission_result_t r_in, r_lcm;
    char *d_in = NULL, *d_lcm = NULL;
    size_t len = 0;

    run_inproc(f, ARM_METHOD_ARMCHAIR, 9, &r_in, &d_in);

    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    /* peers: the planner (as the in-process runner configures it) and two firmware nodes */
    arm_mission_settings_t ms;
    mission_settings(&ms, ARM_METHOD_ARMCHAIR);
    memset(&pp, 0, sizeof pp);
    pp.lcm = lcm;
    assert_int_equal(
        arm_planner_create(&pp.p, &f->scn, f->scn.n_robots, &f->hat, &ms.planner, err, sizeof err),
        ARM_OK);
    lcm_subscription_t *sub =
        lcm_subscribe(lcm, ARM_CHAN_TEAM_STATE, sim_fx_peer_on_team_state, &pp);
    assert_non_null(sub);
    arm_ctrl_settings_t cs;
    arm_ctrl_default_settings(&cs);
    for (int i = 0; i < 2; i++) {
        assert_int_equal(arm_node_init(&nodes[i], lcm, i + 1, &cs), ARM_OK);
        nodes[i].log = NULL;
    }
    /* the sim's side */
    arm_world_settings_t ws = ms.world;
    ws.seed = 9;
    ws.mission_id = 77;
    assert_int_equal(arm_world_init(&w, &f->scn, &f->pi, &ws, err, sizeof err), ARM_OK);
    arm_lcm_io_settings_t ls;
    arm_lcm_io_default_settings(&ls);
    ls.peer_timeout_us = 5000000;
    assert_int_equal(arm_lcm_io_init(&lio, lcm, &w, &ls, err, sizeof err), ARM_OK);
    arm_mission_io_t io;
    arm_lcm_io_bind(&lio, &io);
    FILE *dump = open_memstream(&d_lcm, &len);
    int rc = arm_mission_drive(&w, &io, dump, &r_lcm);
    if (rc != ARM_OK) print_error("drive: %s (%s) at step %d\n", arm_strerror(rc), lio.err, w.step);
    assert_int_equal(rc, ARM_OK);
    fclose(dump);

    assert_string_equal(d_in, d_lcm);
    assert_memory_equal(&r_in.counts, &r_lcm.counts, sizeof r_in.counts);
    assert_int_equal(lio.stats.retries, 0);
    assert_int_equal(pp.answered, r_lcm.steps);
    assert_int_equal(lio.stats.cmds, lio.stats.robot_states);
    assert_int_equal(lio.stats.garbage, 0);

    /* a silent firmware: the sim stops with a message naming the robot (a new mission id:
     * the firmware does not take a mission's states twice) */
    arm_node_cleanup(&nodes[1]);
    ws.mission_id = 78;
    assert_int_equal(arm_world_init(&w, &f->scn, &f->pi, &ws, err, sizeof err), ARM_OK);
    ls.peer_timeout_us = 300000;
    arm_lcm_io_cleanup(&lio);
    assert_int_equal(arm_lcm_io_init(&lio, lcm, &w, &ls, err, sizeof err), ARM_OK);
    arm_lcm_io_bind(&lio, &io);
    assert_int_equal(arm_mission_drive(&w, &io, NULL, &r_lcm), ARM_ERR_STATE);
    assert_non_null(strstr(lio.err, "robot 2 never answered ROBOT_STATE_2"));

    arm_lcm_io_cleanup(&lio);
    arm_node_cleanup(&nodes[0]);
    lcm_unsubscribe(lcm, sub);
    arm_planner_destroy(pp.p);
    lcm_destroy(lcm);
    free(d_in);
    free(d_lcm);
}

static void test_lcm_host_no_planner(void **state) {
    fixture_t *f = *state;
    static arm_world_t w;
    static arm_lcm_io_t lio;
    char err[ARM_ERRMSG_LEN];
    arm_mission_result_t r;
    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    arm_world_settings_t ws;
    arm_world_default_settings(&ws);
    ws.mission_id = 5;
    assert_int_equal(arm_world_init(&w, &f->scn, &f->pi, &ws, err, sizeof err), ARM_OK);
    arm_lcm_io_settings_t ls;
    arm_lcm_io_default_settings(&ls);
    ls.peer_timeout_us = 3000000; /* 30 retry periods: a stalled host still repeats */
    ls.retry_us = 100000;
    assert_int_equal(arm_lcm_io_init(&lio, lcm, &w, &ls, err, sizeof err), ARM_OK);
    arm_mission_io_t io;
    arm_lcm_io_bind(&lio, &io);
    assert_int_equal(arm_mission_drive(&w, &io, NULL, &r), ARM_ERR_STATE);
    assert_non_null(strstr(lio.err, "no PLAN for step 0"));
    assert_true(lio.stats.retries >= 1); /* TEAM_STATE(0) was repeated */
    arm_lcm_io_cleanup(&lio);
    lcm_destroy(lcm);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_method_names),
        cmocka_unit_test(test_same_seed_same_mission),
        cmocka_unit_test(test_no_support),
        cmocka_unit_test(test_open_loop_runs),
        cmocka_unit_test(test_summary_json),
        cmocka_unit_test(test_summary_degraded),
        cmocka_unit_test(test_stop_flag_interrupts),
        cmocka_unit_test(test_lcm_host_equals_in_process),
        cmocka_unit_test(test_lcm_host_no_planner),
        cmocka_unit_test(test_no_instant_only_plans_no_strict_contact),
        cmocka_unit_test(test_human_step_check_keeps_robots_off_her_predicted_path),
    };
    return cmocka_run_group_tests(tests, sim_fx_setup, sim_fx_teardown);
}
