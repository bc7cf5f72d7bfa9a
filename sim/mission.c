/*
 * The in-process mission runner: see sim/mission.h.
 */
#include "sim/mission.h"

#include <string.h>

static int fail(char *err, size_t errlen, int code, const char *msg) {
    if (err && errlen > 0) snprintf(err, errlen, "%s", msg);
    return code;
}

void arm_mission_default_settings(arm_mission_settings_t *s) {
    memset(s, 0, sizeof(*s));
    s->method = ARM_METHOD_ARMCHAIR;
    arm_world_default_settings(&s->world);
    arm_planner_default_settings(&s->planner);
    arm_ctrl_default_settings(&s->ctrl);
}

int arm_mission_validate_settings(const arm_mission_settings_t *s, char *err, size_t errlen) {
    if (!s) return fail(err, errlen, ARM_ERR_INVALID, "mission settings: NULL");
    if ((int)s->method < 0 || (int)s->method > ARM_METHOD_NO_SUPPORT)
        return fail(err, errlen, ARM_ERR_RANGE, "mission settings: unknown method");
    int rc = arm_world_validate_settings(&s->world, err, errlen);
    if (rc == ARM_OK && s->method != ARM_METHOD_NO_SUPPORT)
        rc = arm_planner_validate_settings(&s->planner, err, errlen);
    if (rc == ARM_OK && s->method != ARM_METHOD_NO_SUPPORT)
        rc = arm_ctrl_validate_settings(&s->ctrl, err, errlen);
    return rc;
}

/* Controller settings as armchair-robot derives them: the scenario's bounds and period,
 * a command period of T / 10 until measured (firmware/main.c --period-s). */
static void ctrl_settings_for(const arm_scenario_t *scn, const arm_ctrl_settings_t *base,
                              arm_ctrl_settings_t *out) {
    *out = *base;
    out->a_max_mps2 = scn->params.a_max_mps2;
    out->v_max_mps = scn->params.v_max_mps;
    out->sample_period_s = scn->params.sample_period_s;
    out->cmd_period_s = scn->params.sample_period_s / 10.0;
}

int arm_mission_init(arm_mission_t *m, const arm_scenario_t *scn, const arm_policy_table_t *pi_star,
                     const arm_policy_table_t *pi_hat, const arm_mission_settings_t *set, char *err,
                     size_t errlen) {
    if (!m || !scn || !pi_star || !set)
        return fail(err, errlen, ARM_ERR_INVALID, "mission: NULL argument");
    memset(m, 0, sizeof(*m));
    m->set = *set;
    m->set.world.no_robots = set->method == ARM_METHOD_NO_SUPPORT;
    m->set.planner.open_loop = set->method == ARM_METHOD_OPEN_LOOP;
    if (set->stop && !m->set.planner.stop) m->set.planner.stop = set->stop;
    ctrl_settings_for(scn, &set->ctrl, &m->set.ctrl);
    int rc = arm_mission_validate_settings(&m->set, err, errlen);
    if (rc != ARM_OK) return rc;
    m->scn = *scn;
    m->pi_star = pi_star;
    m->pi_hat = pi_hat;
    m->n_robots = m->set.world.no_robots ? 0 : scn->n_robots;
    if (m->n_robots > 0) {
        if (!pi_hat)
            return fail(err, errlen, ARM_ERR_INVALID, "mission: the planner needs a pi_hat table");
        rc = arm_planner_create(&m->planner, &m->scn, m->n_robots, pi_hat, &m->set.planner, err,
                                errlen);
        if (rc != ARM_OK) return rc;
        for (int i = 0; i < m->n_robots; i++) {
            rc = arm_ctrl_init(&m->ctrl[i], i + 1, &m->set.ctrl);
            if (rc != ARM_OK) {
                arm_mission_destroy(m);
                return fail(err, errlen, rc, "mission: controller settings rejected");
            }
        }
    }
    return ARM_OK;
}

/* ---- the in-process side of the step loop ----------------------------------------------- */

static int inproc_team_state(void *ctx, const arm_team_state_t *ts, arm_world_status_t status,
                             bool final, arm_plan_t *plan, bool *have_plan) {
    (void)status;
    arm_mission_t *m = ctx;
    *have_plan = false;
    if (m->set.stop && *m->set.stop) return ARM_ERR_STATE; /* interrupted */
    if (final || m->n_robots == 0) return ARM_OK;
    int rc = arm_planner_step(m->planner, ts, &m->plan);
    if (rc != ARM_OK) return rc;
    for (int i = 0; i < m->n_robots; i++)
        (void)arm_ctrl_set_plan(&m->ctrl[i], &m->plan); /* a rejection is counted inside */
    *plan = m->plan;
    *have_plan = true;
    return ARM_OK;
}

static int inproc_robot_states(void *ctx, int step, int substep, int64_t utime, int n,
                               const double x[][4], arm_ctrl_cmd_t cmd[]) {
    (void)step;
    (void)substep;
    arm_mission_t *m = ctx;
    for (int i = 0; i < n; i++)
        (void)arm_ctrl_step(&m->ctrl[i], utime, x[i], &cmd[i]); /* always fills cmd */
    return ARM_OK;
}

int arm_mission_run(arm_mission_t *m, uint64_t seed, int64_t mission_id, FILE *dump,
                    arm_mission_result_t *res, char *err, size_t errlen) {
    if (!m || !res) return fail(err, errlen, ARM_ERR_INVALID, "mission: NULL argument");
    arm_world_settings_t ws = m->set.world;
    ws.seed = seed;
    ws.mission_id = mission_id;
    int rc = arm_world_init(&m->world, &m->scn, m->pi_star, &ws, err, errlen);
    if (rc != ARM_OK) return rc;
    if (m->planner) arm_planner_reset(m->planner);
    for (int i = 0; i < m->n_robots; i++) arm_ctrl_new_mission(&m->ctrl[i], mission_id);
    arm_mission_io_t io = { m, inproc_team_state, inproc_robot_states, NULL };
    rc = arm_mission_drive(&m->world, &io, dump, res);
    if (rc != ARM_OK && m->set.stop && *m->set.stop)
        return fail(err, errlen, rc, "mission: interrupted (a signal)");
    if (rc != ARM_OK) return fail(err, errlen, rc, "mission: stopped by an error in the step loop");
    return ARM_OK;
}

void arm_mission_destroy(arm_mission_t *m) {
    if (!m) return;
    arm_planner_destroy(m->planner);
    m->planner = NULL;
}
