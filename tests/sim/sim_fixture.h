/* Shared fixtures of the sim tests (tests/sim/test_mission.c, test_fault_io.c): env1 with
 * the value-iteration fixture tables, and a planner peer that answers every TEAM_STATE on
 * an lcm_t with a PLAN, converting the messages as armchair-planner does. Include after
 * <cmocka.h>. */
#ifndef SIM_FIXTURE_H
#define SIM_FIXTURE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>

#include "msg/msg_convert.h"
#include "planner/planner.h"
#include "sim/lcm_io.h"
#include "sim/mission.h"

#define SIM_FX_SCN_PATH "scenarios/env1_sparse.scn"
#define SIM_FX_PI_PATH  "tests/data/tables/env1_sparse.heur.human.tbl"
#define SIM_FX_HAT_PATH "tests/data/tables/env1_sparse.heur.airl.tbl"

typedef struct fixture {
    arm_scenario_t scn;
    arm_policy_table_t pi, hat;
} fixture_t;

/* cmocka group set-up and tear-down: *state is a fixture_t. */
static inline int sim_fx_setup(void **state) {
    fixture_t *f = calloc(1, sizeof *f);
    char err[ARM_ERRMSG_LEN];
    assert_non_null(f);
    assert_int_equal(arm_scenario_load(&f->scn, SIM_FX_SCN_PATH, err, sizeof err), ARM_OK);
    assert_int_equal(
        arm_policy_table_load(&f->pi, SIM_FX_PI_PATH, &f->scn, ARM_POLICY_HUMAN, err, sizeof err),
        ARM_OK);
    assert_int_equal(
        arm_policy_table_load(&f->hat, SIM_FX_HAT_PATH, &f->scn, ARM_POLICY_AIRL, err, sizeof err),
        ARM_OK);
    *state = f;
    return 0;
}

static inline int sim_fx_teardown(void **state) {
    fixture_t *f = *state;
    arm_policy_table_destroy(&f->pi);
    arm_policy_table_destroy(&f->hat);
    free(f);
    return 0;
}

/* The planner peer: TEAM_STATE -> arm_planner_step -> PLAN on the same lcm_t (plain copies
 * of the messages). A silent peer only counts. */
typedef struct planner_peer {
    lcm_t *lcm;
    arm_planner_t *p;
    bool silent;
    armchair_team_state_t ts_msg;
    armchair_plan_t plan_msg;
    arm_plan_t plan;
    uint8_t buf[1 << 16];
    int answered;
    int alive_zero[ARM_MAX_ROBOTS]; /* TEAM_STATEs (step >= 1) with robot_alive = 0 */
} planner_peer_t;

static inline void sim_fx_peer_on_team_state(const lcm_recv_buf_t *rbuf, const char *chan,
                                             void *user) {
    (void)chan;
    planner_peer_t *pp = user;
    armchair_team_state_t *m = &pp->ts_msg;
    assert_true(armchair_team_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, m) >= 0);
    for (int i = 0; i < m->n_robots; i++)
        if (m->step >= 1 && !m->robot_alive[i]) pp->alive_zero[i]++;
    if (m->status != ARMCHAIR_TEAM_STATE_T_STATUS_RUNNING || pp->silent) return;
    arm_team_state_t ts;
    arm_team_state_from_lcm(m, &ts);
    assert_int_equal(arm_planner_step(pp->p, &ts, &pp->plan), ARM_OK);
    armchair_plan_t *o = &pp->plan_msg;
    arm_plan_to_lcm(&pp->plan, o);
    int len = armchair_plan_t_encode(pp->buf, 0, (int)sizeof pp->buf, o);
    assert_true(len > 0);
    assert_int_equal(lcm_publish(pp->lcm, ARM_CHAN_PLAN, pp->buf, (unsigned)len), 0);
    pp->answered++;
}

#endif /* SIM_FIXTURE_H */
