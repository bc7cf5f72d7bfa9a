/*
 * The LCM host of the step loop: see sim/lcm_io.h and docs/SYSTEM.md.
 */
#include "sim/lcm_io.h"

#include <errno.h>
#include <math.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static int fail(char *err, size_t errlen, int code, const char *msg) {
    if (err && errlen > 0) snprintf(err, errlen, "%s", msg);
    return code;
}

int64_t arm_lcm_io_now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

void arm_lcm_io_default_settings(arm_lcm_io_settings_t *s) {
    memset(s, 0, sizeof(*s));
    s->realtime = false;
    s->expect_plans = true;
    s->peer_timeout_us = ARM_LCM_IO_DEFAULT_PEER_TIMEOUT_US;
    s->retry_us = ARM_LCM_IO_DEFAULT_RETRY_US;
    s->verbose = false;
}

int arm_lcm_io_validate_settings(const arm_lcm_io_settings_t *s, char *err, size_t errlen) {
    if (!s) return fail(err, errlen, ARM_ERR_INVALID, "lcm io settings: NULL");
    if (s->peer_timeout_us <= 0 || s->peer_timeout_us > 3600LL * 1000000)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "lcm io settings: peer_timeout_us must be in (0, 1 h]");
    if (s->retry_us < 0 || s->retry_us > s->peer_timeout_us)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "lcm io settings: retry_us must be in [0, peer_timeout_us]");
    if (s->cmd_timeout_us < 0 || s->cmd_timeout_us > s->peer_timeout_us)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "lcm io settings: cmd_timeout_us must be in [0, peer_timeout_us]");
    if (s->plan_timeout_us < 0 || s->plan_timeout_us > s->peer_timeout_us)
        return fail(err, errlen, ARM_ERR_RANGE,
                    "lcm io settings: plan_timeout_us must be in [0, peer_timeout_us]");
    return ARM_OK;
}

/* ---- receiving --------------------------------------------------------------------------- */

/* Authentication first (msg/msg_auth.h): false when refused (counted, logged, not used);
 * *len becomes the encoded message's length. */
static bool io_auth(arm_lcm_io_t *io, const char *channel, const lcm_recv_buf_t *rbuf,
                    size_t *len) {
    *len = rbuf->data_size;
    if (!io->set.auth) return true;
    int sender = -1;
    arm_auth_verdict_t v =
        arm_msg_auth_recv(io->set.auth, channel, rbuf->data, rbuf->data_size, len, &sender);
    if (v == ARM_AUTH_OK) return true;
    io->stats.auth_refused++;
    arm_ratelog(&io->log, "%s refused (%s, sender %d, %u bytes)", channel, arm_auth_verdict_name(v),
                sender, (unsigned)rbuf->data_size);
    return false;
}

/* Seal (sign) io->buf[0..len) for channel and publish it. */
static int io_publish(arm_lcm_io_t *io, const char *channel, int len) {
    if (io->set.auth)
        len = arm_msg_auth_seal(io->set.auth, channel, io->buf, (size_t)len, ARM_LCM_IO_BUF_LEN);
    if (len < 0) return ARM_ERR_CAPACITY;
    return lcm_publish(io->lcm, channel, io->buf, (unsigned)len) < 0 ? ARM_ERR_IO : ARM_OK;
}

static void on_plan(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    arm_lcm_io_t *io = user;
    size_t len;
    if (!io_auth(io, channel, rbuf, &len)) return;
    if (armchair_plan_t_decode(rbuf->data, 0, (int)len, &io->plan_msg) < 0) {
        io->stats.garbage++;
        arm_ratelog(&io->log, "undecodable PLAN (%u bytes) ignored", (unsigned)len);
        return;
    }
    const armchair_plan_t *m = &io->plan_msg;
    char why[160];
    int chk = arm_check_plan_msg(m, io->n_robots, why, sizeof why);
    if (chk == ARM_OK && m->mission_id == io->mission_id) {
        /* times: a plan answers a TEAM_STATE already sent, and starts at its utime */
        if (m->step > io->world->step)
            chk = ARM_ERR_STATE, snprintf(why, sizeof why, "step %d: the mission is at step %d",
                                          (int)m->step, io->world->step);
        else if (m->utime != arm_world_utime(io->world, m->step, 0))
            chk = ARM_ERR_RANGE, snprintf(why, sizeof why, "utime %lld is not step %d's",
                                          (long long)m->utime, (int)m->step);
    }
    if (chk != ARM_OK) {
        io->stats.rejected_plans++;
        arm_ratelog(&io->log, "PLAN rejected (mission %lld, step %d): %s", (long long)m->mission_id,
                    (int)m->step, why);
        armchair_plan_t_decode_cleanup(&io->plan_msg);
        return;
    }
    if (m->mission_id == io->mission_id) {
        if (!io->planner_rej_seen) io->planner_rej_first = m->rejected_msgs;
        io->planner_rej_seen = true;
        io->planner_rej_last = m->rejected_msgs;
        /* late: its step's successor is over (real time: it is still used; lockstep: its
         * wait timed out); a repeat of a plan already taken is not late */
        if (m->step > io->last_plan_step && m->step + 1 < io->world->step) io->stats.late_plans++;
        /* more PLANs for a step than TEAM_STATEs sent for it (a planner answers each state
         * once, a repeat with the same bytes): a second planner on this URL */
        for (int j = 0; j < 2; j++)
            if (m->step == io->team_step[j] && ++io->plan_answers[j] > io->team_sent[j]) {
                if (io->stats.duplicate_plans++ == 0)
                    arm_ratelog(&io->log,
                                "more PLANs for step %d than TEAM_STATEs sent for it: "
                                "two armchair-planners on this LCM URL?",
                                (int)m->step);
                break;
            }
    }
    bool take;
    if (io->set.realtime)
        take = m->mission_id == io->mission_id && m->step > io->last_plan_step;
    else
        take = m->mission_id == io->mission_id && io->want_plan_step >= 0 &&
               m->step == io->want_plan_step && !io->got_plan;
    if (take) {
        /* checked above: the conversion cannot fail; the allocation judges the visits */
        if (arm_plan_from_lcm(m, io->n_robots, &io->plan, NULL, 0) != ARM_OK) {
            io->stats.rejected_plans++;
            armchair_plan_t_decode_cleanup(&io->plan_msg);
            return;
        }
        io->got_plan = true;
        io->plan_fresh = true;
        io->last_plan_step = m->step;
        io->stats.plans++;
    } else {
        io->stats.ignored++;
    }
    armchair_plan_t_decode_cleanup(&io->plan_msg);
}

static void on_cmd(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    arm_lcm_io_t *io = user;
    size_t len;
    if (!io_auth(io, channel, rbuf, &len)) return;
    if (armchair_robot_cmd_t_decode(rbuf->data, 0, (int)len, &io->cmd_msg) < 0) {
        io->stats.garbage++;
        arm_ratelog(&io->log, "undecodable %s (%u bytes) ignored", channel, (unsigned)len);
        return;
    }
    const armchair_robot_cmd_t *m = &io->cmd_msg;
    char why[160];
    int chk = arm_check_robot_cmd_msg(m, io->n_robots, why, sizeof why);
    char chan[ARM_CHAN_LEN];
    if (chk == ARM_OK && strcmp(channel, arm_chan_robot_cmd(chan, m->robot_id)) != 0)
        chk = ARM_ERR_MISMATCH,
        snprintf(why, sizeof why, "robot %d's command on %s", (int)m->robot_id, channel);
    if (chk == ARM_OK && m->mission_id == io->mission_id && m->utime > io->sent_utime)
        chk = ARM_ERR_STATE,
        snprintf(why, sizeof why, "utime %lld answers no state sent", (long long)m->utime);
    if (chk != ARM_OK) {
        io->stats.rejected_cmds++;
        arm_ratelog(&io->log, "%s rejected (mission %lld, utime %lld): %s", channel,
                    (long long)m->mission_id, (long long)m->utime, why);
        armchair_robot_cmd_t_decode_cleanup(&io->cmd_msg);
        return;
    }
    int i = m->robot_id - 1;
    if (m->mission_id == io->mission_id) {
        if (!io->robot_rej_seen[i]) io->robot_rej_first[i] = m->rejected_msgs;
        io->robot_rej_seen[i] = true;
        io->robot_rej_last[i] = m->rejected_msgs;
        /* more answers to a state than it was sent: two processes with this robot's id */
        if (m->utime == io->count_utime[i] && ++io->answer_count[i] > io->sent_count[i]) {
            if (io->stats.duplicate_answers[i]++ == 0)
                arm_ratelog(&io->log,
                            "robot %d: more answers to ROBOT_STATE_%d (utime %lld) "
                            "than it was sent: two 'armchair-robot --id %d' on this LCM URL?",
                            i + 1, i + 1, (long long)m->utime, i + 1);
        }
    }
    bool ok = m->mission_id == io->mission_id;
    if (ok && !io->set.realtime)
        ok = io->want_cmd_utime >= 0 && m->utime == io->want_cmd_utime && !io->got_cmd[i];
    if (ok && io->set.realtime) /* times increasing, or the same state on a newer plan */
        ok = !io->has_cmd[i] || m->utime > io->cmd[i].utime ||
             (m->utime == io->cmd[i].utime && m->plan_utime > io->cmd[i].plan_utime);
    if (ok) {
        arm_ctrl_cmd_t *c = &io->cmd[i];
        memset(c, 0, sizeof(*c));
        c->utime = m->utime;
        c->mission_id = m->mission_id;
        c->robot_id = m->robot_id;
        c->plan_utime = m->plan_utime;
        c->plan_step = m->plan_step;
        c->mode = (arm_ctrl_mode_t)m->mode;
        c->accel_mps2[0] = m->accel_mps2[0];
        c->accel_mps2[1] = m->accel_mps2[1];
        c->rejected_msgs = m->rejected_msgs;
        io->got_cmd[i] = true;
        io->has_cmd[i] = true;
        if (m->utime >= io->step_utime)
            io->fresh_cmd[i] = true; /* answered a state of the current step */
        io->stats.cmds++;
    } else {
        io->stats.ignored++;
    }
    armchair_robot_cmd_t_decode_cleanup(&io->cmd_msg);
}

/* The sim's own brake for a robot without a usable command: the firmware's law
 * (firmware/controller.c): u = -s v with s = min(1/dt, a_max / max(|vx|, |vy|)), a
 * straight-line stop at most a_max per axis that never reverses within one substep. */
static void brake_cmd(const arm_lcm_io_t *io, int i, int64_t utime, const double x[4],
                      arm_ctrl_cmd_t *c) {
    const double a_max = io->world->scn.params.a_max_mps2, dt = io->world->dt_s;
    memset(c, 0, sizeof(*c));
    c->utime = utime;
    c->mission_id = io->mission_id;
    c->robot_id = i + 1;
    c->plan_utime = -1;
    c->plan_step = -1;
    const double m = fmax(fabs(x[1]), fabs(x[3]));
    double s = dt > 0 ? 1.0 / dt : 0.0;
    if (m > 0.0 && a_max / m < s) s = a_max / m;
    c->accel_mps2[0] = fmin(fmax(-s * x[1], -a_max), a_max);
    c->accel_mps2[1] = fmin(fmax(-s * x[3], -a_max), a_max);
    c->mode = m <= 1e-3 ? ARM_CTRL_MODE_STOPPED : ARM_CTRL_MODE_BRAKING;
}

/* Handle messages until the wall clock reaches deadline_us (monotonic) or done() holds. */
typedef bool (*arm_done_fn)(const arm_lcm_io_t *io);

static int pump_until(arm_lcm_io_t *io, int64_t deadline_us, arm_done_fn done) {
    for (;;) {
        if (done && done(io)) return ARM_OK;
        if (io->stop && *io->stop) return ARM_ERR_STATE;
        int64_t now = arm_lcm_io_now_us();
        if (now >= deadline_us) {
            if (!done) return ARM_OK;
            /* what is already queued still counts */
            while (!done(io) && lcm_handle_timeout(io->lcm, 0) > 0)
                ;
            return done(io) ? ARM_OK : ARM_ERR_STATE;
        }
        int64_t left_ms = (deadline_us - now + 999) / 1000;
        if (left_ms > 200) left_ms = 200; /* look at the stop flag now and then */
        int r = lcm_handle_timeout(io->lcm, (int)left_ms);
        if (r < 0) {
            if (errno == EINTR) continue;
            return ARM_ERR_IO;
        }
    }
}

int arm_lcm_io_drain(arm_lcm_io_t *io, int64_t us) {
    io->want_plan_step = -1;
    io->want_cmd_utime = -1;
    io->mission_id = -1; /* nothing is awaited or taken: every message is ignored or refused */
    return pump_until(io, arm_lcm_io_now_us() + us, NULL);
}

static bool plan_done(const arm_lcm_io_t *io) {
    return io->got_plan;
}

static bool cmds_done(const arm_lcm_io_t *io) {
    for (int i = 0; i < io->n_robots; i++)
        if (!io->got_cmd[i]) return false;
    return true;
}

/* ---- sending ----------------------------------------------------------------------------- */

static int publish_team_state(arm_lcm_io_t *io) {
    int len = armchair_team_state_t_encoded_size(&io->ts_msg);
    if (len > ARM_LCM_IO_BUF_LEN ||
        armchair_team_state_t_encode(io->buf, 0, ARM_LCM_IO_BUF_LEN, &io->ts_msg) < 0)
        return ARM_ERR_CAPACITY;
    int rc = io_publish(io, ARM_CHAN_TEAM_STATE, len);
    if (rc != ARM_OK) return rc;
    if (io->ts_msg.step != io->team_step[0]) {
        io->team_step[1] = io->team_step[0];
        io->team_sent[1] = io->team_sent[0];
        io->plan_answers[1] = io->plan_answers[0];
        io->team_step[0] = io->ts_msg.step;
        io->team_sent[0] = io->plan_answers[0] = 0;
    }
    io->team_sent[0]++;
    io->stats.team_states++;
    return ARM_OK;
}

static void fill_team_state(arm_lcm_io_t *io, const arm_team_state_t *ts,
                            arm_world_status_t status) {
    const arm_world_t *w = io->world;
    armchair_team_state_t *m = &io->ts_msg;
    memset(m, 0, sizeof(*m));
    m->utime = ts->utime;
    m->mission_id = ts->mission_id;
    m->step = ts->step;
    m->status = (int32_t)status;
    m->human_c = ts->human_cell.c;
    m->human_r = ts->human_cell.r;
    m->human_x_m = arm_cell_x_m(ts->human_cell);
    m->human_y_m = arm_cell_y_m(ts->human_cell);
    m->n_targets = w->scn.n_targets;
    for (int e = 0; e < w->scn.n_targets; e++) {
        m->target_type[e] = (int8_t)w->scn.targets[e].type;
        m->target_c[e] = (int8_t)w->scn.targets[e].cell.c;
        m->target_r[e] = (int8_t)w->scn.targets[e].cell.r;
        m->target_remaining[e] = (ts->remaining >> e) & 1u ? 1 : 0;
        m->target_captured_by[e] = (int8_t)arm_world_captured_by(w, e);
    }
    m->n_robots = ts->n_robots;
    for (int i = 0; i < ts->n_robots; i++) {
        memcpy(m->robot_x[i], ts->robot_x[i], sizeof(m->robot_x[i]));
        m->robot_alive[i] = io->alive[i] && ts->robot_alive[i] ? 1 : 0;
    }
}

static int io_team_state(void *ctx, const arm_team_state_t *ts, arm_world_status_t status,
                         bool final, arm_plan_t *plan, bool *have_plan) {
    arm_lcm_io_t *io = ctx;
    *have_plan = false;
    if (io->set.realtime && ts->step == 0 && io->wall_start_us == 0)
        io->wall_start_us = arm_lcm_io_now_us();
    /* lockstep pacing: a step lasts at least pace_us of wall time (fault tests) */
    if (!io->set.realtime && io->set.pace_us > 0 && io->last_team_wall_us > 0) {
        int rc0 = pump_until(io, io->last_team_wall_us + io->set.pace_us, NULL);
        if (rc0 != ARM_OK)
            return fail(io->err, sizeof io->err, rc0,
                        rc0 == ARM_ERR_IO ? "lcm_handle failed" : "interrupted");
    }
    io->last_team_wall_us = arm_lcm_io_now_us();
    /* alive: a command answered a state of the step that just ended */
    for (int i = 0; i < io->n_robots; i++) {
        io->alive[i] = ts->step == 0 ? true : io->fresh_cmd[i];
        io->fresh_cmd[i] = false;
        if (!io->alive[i]) {
            io->stats.dead_steps++;
            io->stats.dead_by_robot[i]++;
        }
    }
    io->step_utime = ts->utime;
    fill_team_state(io, ts, status);
    int rc = publish_team_state(io);
    if (rc != ARM_OK) return fail(io->err, sizeof io->err, rc, "cannot publish TEAM_STATE");
    if (io->set.verbose)
        fprintf(stderr, "armchair-sim: TEAM_STATE step %d utime %" PRId64 " status %d\n", ts->step,
                ts->utime, (int)status);
    bool want = io->set.expect_plans && io->n_robots > 0 && !final;
    if (!want) return ARM_OK;
    if (io->set.realtime) {
        if (io->plan_fresh) {
            *plan = io->plan;
            *have_plan = true;
            io->plan_fresh = false;
        } else if (ts->step > 0) {
            io->stats.missed_plans++; /* the robots go on with an older plan, or brake */
        }
        return ARM_OK;
    }
    io->want_plan_step = ts->step;
    io->got_plan = false;
    const bool soft = io->set.plan_timeout_us > 0;
    const int64_t wait_us = soft ? io->set.plan_timeout_us : io->set.peer_timeout_us;
    int64_t t0 = arm_lcm_io_now_us(), deadline = t0 + wait_us;
    /* TEAM_STATE(k) is said again every retry_us (step 0) or plan_retry_us (any step) */
    const int64_t retry_us =
        ts->step == 0 && io->set.retry_us > 0 ? io->set.retry_us : io->set.plan_retry_us;
    for (;;) {
        int64_t until = deadline;
        if (retry_us > 0 && t0 + retry_us < deadline) until = t0 + retry_us;
        rc = pump_until(io, until, plan_done);
        if (rc == ARM_OK) break;
        if (rc == ARM_ERR_IO || (io->stop && *io->stop) || arm_lcm_io_now_us() >= deadline) {
            io->want_plan_step = -1;
            if (io->stop && *io->stop)
                return fail(io->err, sizeof io->err, ARM_ERR_STATE, "interrupted");
            if (soft && rc != ARM_ERR_IO) {
                /* the firmware keeps its last plan; its watchdog brakes a stale one */
                io->stats.missed_plans++;
                arm_ratelog(&io->log,
                            "no PLAN for step %d within %.3f s: the step goes on "
                            "without one",
                            ts->step, wait_us * 1e-6);
                return ARM_OK;
            }
            snprintf(io->err, sizeof io->err,
                     "no PLAN for step %d within %.1f s: is armchair-planner running on the "
                     "same LCM URL (and for mission %" PRId64 ")?",
                     ts->step, wait_us * 1e-6, io->mission_id);
            return rc == ARM_ERR_IO ? ARM_ERR_IO : ARM_ERR_STATE;
        }
        /* the planner may still be starting, or its PLAN was lost; say it again (it
         * answers a repeated state with the same plan) */
        t0 = arm_lcm_io_now_us();
        io->stats.retries++;
        rc = publish_team_state(io);
        if (rc != ARM_OK) return fail(io->err, sizeof io->err, rc, "cannot publish TEAM_STATE");
    }
    io->want_plan_step = -1;
    *plan = io->plan;
    *have_plan = true;
    return ARM_OK;
}

static int publish_robot_state(arm_lcm_io_t *io, int step, int substep, int64_t utime, int id,
                               const double x[4]) {
    armchair_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.mission_id = io->mission_id;
    m.robot_id = id;
    m.step = step;
    m.substep = substep;
    memcpy(m.x, x, sizeof m.x);
    int len = armchair_robot_state_t_encoded_size(&m);
    if (len > ARM_LCM_IO_BUF_LEN ||
        armchair_robot_state_t_encode(io->buf, 0, ARM_LCM_IO_BUF_LEN, &m) < 0)
        return ARM_ERR_CAPACITY;
    char chan[ARM_CHAN_LEN];
    int rc = io_publish(io, arm_chan_robot_state(chan, id), len);
    if (rc != ARM_OK) return rc;
    io->sent_utime = utime;
    const int i = id - 1;
    if (io->count_utime[i] != utime) {
        io->count_utime[i] = utime;
        io->sent_count[i] = 0;
        io->answer_count[i] = 0;
    }
    io->sent_count[i]++;
    io->stats.robot_states++;
    return ARM_OK;
}

/* Robot i has no command answering the state at utime: the last safe command. A tracking
 * command of the firmware at most hold_us old (default half a period) and of the same
 * sampling period is held (a zero-order hold, as a drive keeps its last set point until its
 * own watchdog; within a period the firmware's command is the plan's constant input of
 * that step plus a small feedback, so holding it keeps the robot on its plan, where braking
 * would leave it; across a sampling instant the plan's input changes, and a held command
 * could drive the robot where the plan turns away: measured, a robot held past the instant
 * left the arena); otherwise, or when that command was a brake (holding a brake that
 * stops the robot within one substep would reverse it), the sim brakes the robot itself. */
static void fallback_cmd(arm_lcm_io_t *io, int i, int64_t utime, const double x[4],
                         arm_ctrl_cmd_t *c, const char *why) {
    const int64_t dt_us = io->world->period_us / io->world->substeps;
    const int64_t hold_us =
        io->set.cmd_hold_us > 0 ? io->set.cmd_hold_us : (int64_t)io->world->substeps / 2 * dt_us;
    io->stats.missed_cmds++;
    io->stats.missed_by_robot[i]++;
    const int64_t T = io->world->period_us;
    if (io->has_cmd[i] && io->cmd[i].mode == ARM_CTRL_MODE_TRACKING &&
        utime - io->cmd[i].utime <= hold_us && utime / T == io->cmd[i].utime / T) {
        *c = io->cmd[i];
        c->utime = utime;
        io->stats.held_cmds++;
        arm_ratelog(&io->log,
                    "robot %d: %s for utime %" PRId64 ": its last command (utime %" PRId64
                    ") is held",
                    i + 1, why, utime, io->cmd[i].utime);
        return;
    }
    brake_cmd(io, i, utime, x, c);
    io->stats.braked_cmds++;
    arm_ratelog(&io->log, "robot %d: %s for utime %" PRId64 ": the sim brakes it", i + 1, why,
                utime);
}

static int io_robot_states(void *ctx, int step, int substep, int64_t utime, int n,
                           const double x[][4], arm_ctrl_cmd_t cmd[]) {
    arm_lcm_io_t *io = ctx;
    int rc;
    if (io->set.realtime) {
        /* publish at the substep's wall time, then collect until its slot ends */
        int64_t slot_start = io->wall_start_us + utime;
        rc = pump_until(io, slot_start, NULL);
        if (rc != ARM_OK)
            return fail(io->err, sizeof io->err, rc,
                        rc == ARM_ERR_IO ? "lcm_handle failed" : "interrupted");
        for (int i = 0; i < n; i++) {
            io->got_cmd[i] = false;
            rc = publish_robot_state(io, step, substep, utime, i + 1, x[i]);
            if (rc != ARM_OK)
                return fail(io->err, sizeof io->err, rc, "cannot publish ROBOT_STATE");
        }
        io->want_cmd_utime = utime;
        int64_t dt_us = arm_world_utime(io->world, step, substep + 1) - utime;
        rc = pump_until(io, slot_start + dt_us, NULL);
        if (rc != ARM_OK)
            return fail(io->err, sizeof io->err, rc,
                        rc == ARM_ERR_IO ? "lcm_handle failed" : "interrupted");
        /* the command answering this substep's state, else the last safe command */
        for (int i = 0; i < n; i++) {
            if (io->got_cmd[i]) {
                cmd[i] = io->cmd[i];
            } else {
                io->stats.late_cmds++;
                io->stats.late_by_robot[i]++;
                if (io->has_cmd[i]) {
                    fallback_cmd(io, i, utime, x[i], &cmd[i], "no ROBOT_CMD in its slot");
                } else { /* before the first command */
                    brake_cmd(io, i, utime, x[i], &cmd[i]);
                    cmd[i].mode = ARM_CTRL_MODE_HOLDING;
                }
            }
            cmd[i].utime = utime; /* applied over this substep */
        }
        return ARM_OK;
    }
    if (n == 0) return ARM_OK;
    for (int i = 0; i < n; i++) io->got_cmd[i] = false;
    for (int i = 0; i < n; i++) {
        rc = publish_robot_state(io, step, substep, utime, i + 1, x[i]);
        if (rc != ARM_OK) return fail(io->err, sizeof io->err, rc, "cannot publish ROBOT_STATE");
    }
    io->want_cmd_utime = utime;
    const bool soft = io->set.cmd_timeout_us > 0;
    const int64_t wait_us = soft ? io->set.cmd_timeout_us : io->set.peer_timeout_us;
    const int64_t deadline = arm_lcm_io_now_us() + wait_us;
    for (;;) {
        int64_t until = deadline, now = arm_lcm_io_now_us();
        if (io->set.cmd_retry_us > 0 && now + io->set.cmd_retry_us < deadline)
            until = now + io->set.cmd_retry_us;
        rc = pump_until(io, until, cmds_done);
        if (rc == ARM_OK || rc == ARM_ERR_IO || (io->stop && *io->stop) ||
            arm_lcm_io_now_us() >= deadline)
            break;
        /* ask again: the same state to every robot that has not answered (the firmware
         * answers a repeated state with the same command) */
        for (int i = 0; i < n; i++)
            if (!io->got_cmd[i]) {
                rc = publish_robot_state(io, step, substep, utime, i + 1, x[i]);
                if (rc != ARM_OK)
                    return fail(io->err, sizeof io->err, rc, "cannot publish ROBOT_STATE");
                io->stats.state_repeats++;
            }
    }
    io->want_cmd_utime = -1;
    if (rc != ARM_OK) {
        if (io->stop && *io->stop)
            return fail(io->err, sizeof io->err, ARM_ERR_STATE, "interrupted");
        if (!(soft && rc != ARM_ERR_IO)) {
            int missing = 0;
            for (int i = 0; i < n; i++)
                if (!io->got_cmd[i]) {
                    missing = i + 1;
                    break;
                }
            snprintf(io->err, sizeof io->err,
                     "robot %d never answered ROBOT_STATE_%d (step %d substep %d utime %" PRId64
                     ") within %.1f s: is 'armchair-robot --id %d' running on the same LCM URL?",
                     missing, missing, step, substep, utime, wait_us * 1e-6, missing);
            return rc == ARM_ERR_IO ? ARM_ERR_IO : ARM_ERR_STATE;
        }
    }
    for (int i = 0; i < n; i++) {
        if (io->got_cmd[i])
            cmd[i] = io->cmd[i];
        else
            fallback_cmd(io, i, utime, x[i], &cmd[i], "no ROBOT_CMD within the command timeout");
    }
    return ARM_OK;
}

static void io_event(void *ctx, int64_t utime, const arm_event_t *e) {
    arm_lcm_io_t *io = ctx;
    armchair_mission_event_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.mission_id = io->mission_id;
    m.step = e->step;
    m.type = (int32_t)e->type;
    m.agent_a = e->agent_a;
    m.agent_b = e->agent_b;
    m.target = e->target;
    m.at_sample = e->at_sample ? 1 : 0;
    int len = armchair_mission_event_t_encoded_size(&m);
    if (len > ARM_LCM_IO_BUF_LEN ||
        armchair_mission_event_t_encode(io->buf, 0, ARM_LCM_IO_BUF_LEN, &m) < 0)
        return;
    if (io_publish(io, ARM_CHAN_MISSION_EVENT, len) == ARM_OK) io->stats.events++;
}

int arm_lcm_io_publish_summary(arm_lcm_io_t *io, const arm_mission_result_t *r,
                               const char *scenario, arm_method_t method, uint64_t seed) {
    char scn[64], meth[32];
    snprintf(scn, sizeof scn, "%s", scenario);
    snprintf(meth, sizeof meth, "%s", arm_method_name(method));
    armchair_mission_summary_t m;
    memset(&m, 0, sizeof m);
    m.utime = arm_world_utime(io->world, r->steps, 0);
    m.mission_id = io->mission_id;
    m.seed = (int64_t)seed;
    m.scenario = scn;
    m.method = meth;
    m.steps = r->steps;
    m.end_status = (int32_t)r->end_status;
    m.targets_total = r->targets_total;
    m.targets_by_human = r->counts.targets_by_human;
    m.targets_by_robots = r->counts.targets_by_robots;
    m.collisions_sample = r->counts.collisions_sample;
    m.collisions_strict = r->counts.collisions_strict;
    m.disconnections = r->counts.disconnections;
    m.redundant_visits = r->counts.redundant_visits;
    m.planner_fallbacks = r->planner_fallbacks;
    const arm_mission_health_t *h = &r->health;
    m.plans_missing = h->plans_missing;
    m.plans_late = h->plans_late;
    m.plans_rejected = h->plans_rejected;
    m.cmds_substituted = h->cmds_substituted;
    m.cmds_rejected = h->cmds_rejected;
    m.peer_rejections = h->peer_rejections;
    m.peers_lost = h->peers_lost;
    m.duplicate_ids = h->duplicate_ids;
    m.degraded_reasons = (int32_t)h->reasons;
    m.plans_samples_only = r->plans_samples_only;
    m.plans_unguaranteed = r->plans_unguaranteed;
    int len = armchair_mission_summary_t_encoded_size(&m);
    if (len > ARM_LCM_IO_BUF_LEN ||
        armchair_mission_summary_t_encode(io->buf, 0, ARM_LCM_IO_BUF_LEN, &m) < 0)
        return ARM_ERR_CAPACITY;
    return io_publish(io, ARM_CHAN_MISSION_SUMMARY, len);
}

static int clamp_int(int64_t v) {
    return v < 0 ? 0 : v > INT32_MAX ? INT32_MAX : (int)v;
}

void arm_lcm_io_health(const arm_lcm_io_t *io, arm_mission_health_t *h) {
    const arm_lcm_io_stats_t *st = &io->stats;
    memset(h, 0, sizeof *h);
    h->plans_missing = clamp_int(st->missed_plans);
    h->plans_late = clamp_int(st->late_plans);
    h->plans_rejected = clamp_int(st->rejected_plans);
    h->cmds_substituted = clamp_int(io->set.realtime ? st->late_cmds : st->missed_cmds);
    h->cmds_rejected = clamp_int(st->rejected_cmds);
    h->duplicate_plans = clamp_int(st->duplicate_plans);
    if (io->planner_rej_seen)
        h->planner_rejections = clamp_int((int64_t)io->planner_rej_last - io->planner_rej_first);
    h->peer_rejections = h->planner_rejections;
    for (int i = 0; i < io->n_robots && i < ARM_MAX_ROBOTS; i++) {
        h->cmds_substituted_by_robot[i] =
            clamp_int(io->set.realtime ? st->late_by_robot[i] : st->missed_by_robot[i]);
        if (io->robot_rej_seen[i])
            h->rejections_by_robot[i] =
                clamp_int((int64_t)io->robot_rej_last[i] - io->robot_rej_first[i]);
        h->peer_rejections = clamp_int((int64_t)h->peer_rejections + h->rejections_by_robot[i]);
        h->robot_lost[i] = st->dead_by_robot[i] > 0;
        h->robot_duplicate[i] = st->duplicate_answers[i] > 0;
        h->peers_lost += h->robot_lost[i];
        h->duplicate_ids += h->robot_duplicate[i];
    }
    arm_mission_health_finish(h);
}

/* Per-mission state (the subscriptions and the settings stay). */
static void reset_mission(arm_lcm_io_t *io, const arm_world_t *w) {
    io->world = w;
    io->mission_id = w->set.mission_id;
    io->n_robots = w->n_robots;
    io->want_plan_step = -1;
    io->got_plan = false;
    io->want_cmd_utime = -1;
    io->sent_utime = -1;
    io->last_plan_step = -1;
    io->step_utime = 0;
    io->plan_fresh = false;
    memset(&io->plan, 0, sizeof io->plan);
    memset(io->got_cmd, 0, sizeof io->got_cmd);
    memset(io->cmd, 0, sizeof io->cmd);
    memset(io->has_cmd, 0, sizeof io->has_cmd);
    memset(io->fresh_cmd, 0, sizeof io->fresh_cmd);
    for (int i = 0; i < ARM_MAX_ROBOTS; i++) {
        io->alive[i] = true;
        io->count_utime[i] = -1;
        io->sent_count[i] = io->answer_count[i] = 0;
        io->robot_rej_seen[i] = false;
    }
    for (int j = 0; j < 2; j++) io->team_step[j] = -1, io->team_sent[j] = io->plan_answers[j] = 0;
    io->planner_rej_seen = false;
    io->wall_start_us = 0;
    io->last_team_wall_us = 0;
    memset(&io->stats, 0, sizeof io->stats);
    io->err[0] = '\0';
}

int arm_lcm_io_init(arm_lcm_io_t *io, lcm_t *lcm, const arm_world_t *w,
                    const arm_lcm_io_settings_t *set, char *err, size_t errlen) {
    if (!io || !lcm || !w || !set)
        return fail(err, errlen, ARM_ERR_INVALID, "lcm io: NULL argument");
    int rc = arm_lcm_io_validate_settings(set, err, errlen);
    if (rc != ARM_OK) return rc;
    memset(io, 0, sizeof(*io));
    io->lcm = lcm;
    io->set = *set;
    io->log.f = set->quiet ? NULL : stderr;
    io->log.who = "armchair-sim";
    reset_mission(io, w);
    io->sub_plan = lcm_subscribe(lcm, ARM_CHAN_PLAN, on_plan, io);
    io->sub_cmd = lcm_subscribe(lcm, ARM_CHAN_ROBOT_CMD_RE, on_cmd, io);
    if (!io->sub_plan || !io->sub_cmd) {
        arm_lcm_io_cleanup(io);
        return fail(err, errlen, ARM_ERR_IO, "lcm io: cannot subscribe PLAN / ROBOT_CMD_*");
    }
    lcm_subscription_set_queue_capacity(io->sub_plan, ARM_LCM_IO_QUEUE);
    lcm_subscription_set_queue_capacity(io->sub_cmd, ARM_LCM_IO_QUEUE);
    return ARM_OK;
}

void arm_lcm_io_new_mission(arm_lcm_io_t *io, const arm_world_t *w) {
    if (io && w) reset_mission(io, w);
}

void arm_lcm_io_bind(arm_lcm_io_t *io, arm_mission_io_t *out) {
    out->ctx = io;
    out->team_state = io_team_state;
    out->robot_states = io_robot_states;
    out->event = io_event;
}

void arm_lcm_io_cleanup(arm_lcm_io_t *io) {
    if (!io || !io->lcm) return;
    if (io->sub_plan) lcm_unsubscribe(io->lcm, io->sub_plan);
    if (io->sub_cmd) lcm_unsubscribe(io->lcm, io->sub_cmd);
    io->sub_plan = NULL;
    io->sub_cmd = NULL;
}
