/*
 * The step loop shared by the sim's hosts: see sim/step_loop.h and docs/SYSTEM.md.
 */
#include "sim/step_loop.h"

#include <inttypes.h>
#include <string.h>

static const char *const k_method_names[] = { "armchair", "open-loop", "no-support" };

const char *arm_method_name(arm_method_t m) {
    if ((int)m < 0 || (int)m > ARM_METHOD_NO_SUPPORT) return "?";
    return k_method_names[m];
}

int arm_method_parse(const char *name, arm_method_t *m) {
    if (!name || !m) return ARM_ERR_INVALID;
    for (int i = 0; i <= ARM_METHOD_NO_SUPPORT; i++)
        if (strcmp(name, k_method_names[i]) == 0) {
            *m = (arm_method_t)i;
            return ARM_OK;
        }
    return ARM_ERR_INVALID;
}

void arm_mission_result_from_world(const arm_world_t *w, arm_mission_result_t *res) {
    int plans = res->plans, fallbacks = res->planner_fallbacks, lost = res->events_lost;
    int samples_only = res->plans_samples_only, unguaranteed = res->plans_unguaranteed;
    memset(res, 0, sizeof(*res));
    res->counts = w->metrics.counts;
    res->steps = w->step;
    res->end_status = w->status;
    res->targets_total = w->metrics.counts.targets_by_human + w->metrics.counts.targets_by_robots;
    res->n_targets = w->scn.n_targets;
    res->human_return = w->human_return;
    res->plans = plans;
    res->planner_fallbacks = fallbacks;
    res->plans_samples_only = samples_only;
    res->plans_unguaranteed = unguaranteed;
    res->events_lost = lost + w->events_lost;
    res->human_deviations = w->human_deviations;
}

/* ---- trajectory dump (docs/SYSTEM.md "Trajectory dump") -------------------------------- */

static void dump_team(FILE *f, const arm_team_state_t *ts, arm_world_status_t status) {
    fprintf(f, "team %d %" PRId64 " %d %d %d %u %d", ts->step, ts->utime, (int)status,
            ts->human_cell.c, ts->human_cell.r, (unsigned)ts->remaining, ts->n_robots);
    for (int i = 0; i < ts->n_robots; i++)
        for (int q = 0; q < 4; q++) fprintf(f, " %.17g", ts->robot_x[i][q]);
    fputc('\n', f);
}

static void dump_plan(FILE *f, const arm_plan_t *p) {
    fprintf(f, "plan %d %d %d %d %.17g\n", p->step, (int)p->status, p->horizon, p->n_pred,
            p->objective);
}

static void dump_state(FILE *f, int step, int substep, int64_t utime, int id, const double x[4]) {
    fprintf(f, "state %d %d %" PRId64 " %d %.17g %.17g %.17g %.17g\n", step, substep, utime, id,
            x[0], x[1], x[2], x[3]);
}

static void dump_cmd(FILE *f, const arm_ctrl_cmd_t *c) {
    fprintf(f, "cmd %" PRId64 " %d %d %d %.17g %.17g\n", c->utime, c->robot_id, (int)c->mode,
            c->plan_step, c->accel_mps2[0], c->accel_mps2[1]);
}

static void dump_event(FILE *f, int64_t utime, const arm_event_t *e) {
    fprintf(f, "event %" PRId64 " %d %d %d %d %d %d\n", utime, e->step, (int)e->type, e->agent_a,
            e->agent_b, e->target, e->at_sample ? 1 : 0);
}

static void report_events(arm_world_t *w, const arm_mission_io_t *io, FILE *dump) {
    const arm_event_t *ev;
    int n = arm_world_events(w, &ev);
    for (int i = 0; i < n; i++) {
        int64_t t = arm_world_utime(w, ev[i].step, 0);
        if (dump) dump_event(dump, t, &ev[i]);
        if (io->event) io->event(io->ctx, t, &ev[i]);
    }
}

static void report_one(arm_world_t *w, const arm_mission_io_t *io, FILE *dump,
                       arm_event_type_t type, int step, int a) {
    arm_event_t e = { type, step, a, -1, -1, true };
    int64_t t = arm_world_utime(w, step, 0);
    if (dump) dump_event(dump, t, &e);
    if (io->event) io->event(io->ctx, t, &e);
}

static bool is_fallback(arm_plan_status_t s) {
    return s == ARM_PLAN_FALLBACK_SHIFTED || s == ARM_PLAN_FALLBACK_BRAKE ||
           s == ARM_PLAN_REJECTED_INPUT;
}

int arm_mission_drive(arm_world_t *w, const arm_mission_io_t *io, FILE *dump,
                      arm_mission_result_t *res) {
    static const arm_plan_t k_zero_plan; /* read-only, zero */
    arm_plan_t plan;
    arm_team_state_t ts;
    double x[ARM_MAX_ROBOTS][4];
    arm_ctrl_cmd_t cmd[ARM_MAX_ROBOTS];
    double acc[ARM_MAX_ROBOTS][2];
    int rc = ARM_OK;

    memset(res, 0, sizeof(*res));
    if (dump) fprintf(dump, "# armchair-trajectory 1\n");
    report_events(w, io, dump); /* instant 0 */
    for (;;) {
        bool final = arm_world_done(w);
        bool have_plan = false;
        arm_world_team_state(w, &ts);
        if (dump) dump_team(dump, &ts, w->status);
        plan = k_zero_plan;
        rc = io->team_state(io->ctx, &ts, w->status, final, &plan, &have_plan);
        if (rc != ARM_OK || final) break;
        if (have_plan) {
            res->plans++;
            /* the robots track this plan over step k: its allocation judges the visits
             * scored at instant k+1 (redundant visits, core/metrics.h) */
            arm_world_set_plan(w, &plan);
            if (dump) dump_plan(dump, &plan);
            if (plan.guarantee == ARM_GUARANTEE_SAMPLES)
                res->plans_samples_only++;
            else if (plan.guarantee == ARM_GUARANTEE_NONE && plan.status != ARM_PLAN_DONE)
                res->plans_unguaranteed++;
            if (is_fallback(plan.status)) {
                res->planner_fallbacks++;
                report_one(w, io, dump, ARM_EVENT_PLANNER_FALLBACK, w->step, -1);
            }
        }
        const int k = w->step;
        rc = arm_world_begin_step(w);
        if (rc != ARM_OK) break;
        for (int j = 0; j < w->substeps; j++) {
            int64_t t = arm_world_utime(w, k, j);
            for (int i = 0; i < w->n_robots; i++) {
                arm_world_robot_state(w, i, x[i]);
                if (dump) dump_state(dump, k, j, t, i + 1, x[i]);
            }
            memset(cmd, 0, sizeof(cmd));
            rc = io->robot_states(io->ctx, k, j, t, w->n_robots, (const double(*)[4])x, cmd);
            if (rc != ARM_OK) break;
            for (int i = 0; i < w->n_robots; i++) {
                if (dump) dump_cmd(dump, &cmd[i]);
                acc[i][0] = cmd[i].accel_mps2[0];
                acc[i][1] = cmd[i].accel_mps2[1];
            }
            int r = arm_world_substep(w, (const double(*)[2])acc);
            if (r < 0) {
                rc = r;
                break;
            }
        }
        if (rc != ARM_OK) break;
        report_events(w, io, dump);
    }
    if (rc == ARM_OK) report_one(w, io, dump, ARM_EVENT_END, w->step, -1);
    arm_mission_result_from_world(w, res);
    if (dump) fflush(dump);
    return rc;
}

const char *arm_degraded_reason_name(int k) {
    static const char *const names[ARM_DEGRADED_N_REASONS] = {
        "plans-missing",        "plans-late",          "plans-rejected",
        "commands-substituted", "commands-rejected",   "peer-rejections",
        "peers-lost",           "duplicate-robot-ids", "duplicate-planners"
    };
    return k >= 0 && k < ARM_DEGRADED_N_REASONS ? names[k] : "?";
}

void arm_mission_health_finish(arm_mission_health_t *h) {
    const int counts[ARM_DEGRADED_N_REASONS] = {
        h->plans_missing,   h->plans_late, h->plans_rejected, h->cmds_substituted, h->cmds_rejected,
        h->peer_rejections, h->peers_lost, h->duplicate_ids,  h->duplicate_plans
    };
    h->reasons = 0;
    for (int k = 0; k < ARM_DEGRADED_N_REASONS; k++)
        if (counts[k] > 0) h->reasons |= 1u << k;
}

int arm_mission_health_faults(const arm_mission_health_t *h, char out[][ARM_FAULT_LINE_LEN],
                              int max) {
    int n = 0;
    if (n < max && (h->plans_missing || h->plans_late || h->plans_rejected ||
                    h->planner_rejections || h->duplicate_plans))
        snprintf(out[n++], ARM_FAULT_LINE_LEN,
                 "armchair-planner: %d steps without a plan, %d late, %d rejected by the sim, "
                 "%d states it rejected%s",
                 h->plans_missing, h->plans_late, h->plans_rejected, h->planner_rejections,
                 h->duplicate_plans ? ", answered by two planners (two setups on one LCM URL?)"
                                    : "");
    for (int i = 0; i < ARM_MAX_ROBOTS && n < max; i++)
        if (h->cmds_substituted_by_robot[i] > 0 || h->rejections_by_robot[i] > 0 ||
            h->robot_lost[i] || h->robot_duplicate[i])
            snprintf(out[n++], ARM_FAULT_LINE_LEN,
                     "armchair-robot --id %d: %d commands substituted, %d messages it "
                     "rejected%s%s",
                     i + 1, h->cmds_substituted_by_robot[i], h->rejections_by_robot[i],
                     h->robot_lost[i] ? ", lost" : "",
                     h->robot_duplicate[i] ? ", answered by two processes" : "");
    if (n < max && h->cmds_rejected > 0)
        snprintf(out[n++], ARM_FAULT_LINE_LEN,
                 "an unknown publisher: %d ROBOT_CMD messages rejected by the sim",
                 h->cmds_rejected);
    return n;
}

int arm_mission_write_summary(FILE *f, const arm_mission_result_t *r, const char *scenario,
                              arm_method_t method, uint64_t seed, int64_t mission_id,
                              const char *mode) {
    return arm_mission_write_summary_auth(f, r, scenario, method, seed, mission_id, mode, NULL);
}

int arm_mission_write_summary_auth(FILE *f, const arm_mission_result_t *r, const char *scenario,
                                   arm_method_t method, uint64_t seed, int64_t mission_id,
                                   const char *mode, const char *auth_json) {
    const arm_metrics_counts_t *c = &r->counts;
    static const char *const kinds[ARM_COLL_N_KINDS] = { "robot_robot", "robot_human",
                                                         "robot_obstacle", "robot_wall" };
    fprintf(f, "{\n");
    fprintf(f, "  \"scenario\": \"%s\",\n", scenario);
    fprintf(f, "  \"method\": \"%s\",\n", arm_method_name(method));
    fprintf(f, "  \"seed\": %" PRIu64 ",\n", seed);
    fprintf(f, "  \"mission_id\": %" PRId64 ",\n", mission_id);
    fprintf(f, "  \"mode\": \"%s\",\n", mode);
    if (auth_json) fprintf(f, "  \"auth\": %s,\n", auth_json);
    fprintf(f, "  \"steps\": %d,\n", r->steps);
    fprintf(f, "  \"end_status\": %d,\n", (int)r->end_status);
    fprintf(f, "  \"n_targets\": %d,\n", r->n_targets);
    fprintf(f, "  \"targets_total\": %d,\n", r->targets_total);
    fprintf(f, "  \"targets_by_human\": %d,\n", c->targets_by_human);
    fprintf(f, "  \"targets_by_robots\": %d,\n", c->targets_by_robots);
    fprintf(f, "  \"collisions_sample\": %d,\n", c->collisions_sample);
    fprintf(f, "  \"collisions_strict\": %d,\n", c->collisions_strict);
    for (int pass = 0; pass < 2; pass++) {
        const int *v = pass ? c->collisions_strict_by_kind : c->collisions_sample_by_kind;
        fprintf(f, "  \"%s\": {", pass ? "collisions_strict_by_kind" : "collisions_sample_by_kind");
        for (int k = 0; k < ARM_COLL_N_KINDS; k++)
            fprintf(f, "%s\"%s\": %d", k ? ", " : "", kinds[k], v[k]);
        fprintf(f, "},\n");
    }
    fprintf(f, "  \"disconnections\": %d,\n", c->disconnections);
    fprintf(f, "  \"redundant_visits\": %d,\n", c->redundant_visits);
    fprintf(f, "  \"planner_fallbacks\": %d,\n", r->planner_fallbacks);
    fprintf(f, "  \"plans\": %d,\n", r->plans);
    fprintf(f, "  \"plans_samples_only\": %d,\n", r->plans_samples_only);
    fprintf(f, "  \"plans_unguaranteed\": %d,\n", r->plans_unguaranteed);
    fprintf(f, "  \"human_return\": %.17g,\n", r->human_return);
    fprintf(f, "  \"events_lost\": %d,\n", r->events_lost);
    const arm_mission_health_t *h = &r->health;
    fprintf(f, "  \"plans_missing\": %d,\n", h->plans_missing);
    fprintf(f, "  \"plans_late\": %d,\n", h->plans_late);
    fprintf(f, "  \"plans_rejected\": %d,\n", h->plans_rejected);
    fprintf(f, "  \"cmds_substituted\": %d,\n", h->cmds_substituted);
    fprintf(f, "  \"cmds_rejected\": %d,\n", h->cmds_rejected);
    fprintf(f, "  \"peer_rejections\": %d,\n", h->peer_rejections);
    fprintf(f, "  \"peers_lost\": %d,\n", h->peers_lost);
    fprintf(f, "  \"duplicate_ids\": %d,\n", h->duplicate_ids);
    fprintf(f, "  \"duplicate_plans\": %d,\n", h->duplicate_plans);
    fprintf(f, "  \"degraded\": %s,\n", h->reasons ? "true" : "false");
    fprintf(f, "  \"degraded_reasons\": [");
    for (int k = 0, first = 1; k < ARM_DEGRADED_N_REASONS; k++)
        if (h->reasons & (1u << k)) {
            fprintf(f, "%s\"%s\"", first ? "" : ", ", arm_degraded_reason_name(k));
            first = 0;
        }
    fprintf(f, "],\n");
    /* who is at fault, one line per process */
    static char lines[ARM_MAX_FAULT_LINES][ARM_FAULT_LINE_LEN];
    const int n_lines = arm_mission_health_faults(h, lines, ARM_MAX_FAULT_LINES);
    fprintf(f, "  \"at_fault\": [");
    for (int k = 0; k < n_lines; k++) fprintf(f, "%s\"%s\"", k ? ", " : "", lines[k]);
    fprintf(f, "]\n");
    fprintf(f, "}\n");
    return ferror(f) ? ARM_ERR_IO : ARM_OK;
}
