/*
 * ARMCHAIR robot firmware: LCM side of one robot (see robot_node.h).
 */
#include "firmware/robot_node.h"

#include <stdarg.h>
#include <string.h>
#include <time.h>

#include "firmware/plan_msg.h"
#include "sim/fault_check.h"

static int64_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* Rate-limited rejection log: at most one line per ARM_NODE_LOG_INTERVAL_MS. */
__attribute__((format(printf, 2, 3)))
static void node_log(arm_node_t *n, const char *fmt, ...)
{
    if (!n->log)
        return;
    const int64_t t = now_ms();
    if (n->log_last_ms != 0 && t - n->log_last_ms < ARM_NODE_LOG_INTERVAL_MS) {
        n->log_suppressed++;
        return;
    }
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof(line), fmt, ap);
    va_end(ap);
    if (n->log_suppressed > 0)
        fprintf(n->log, "armchair-robot %d: %s (%lld similar lines suppressed)\n",
                n->robot_id, line, (long long)n->log_suppressed);
    else
        fprintf(n->log, "armchair-robot %d: %s\n", n->robot_id, line);
    fflush(n->log);
    n->log_last_ms = t;
    n->log_suppressed = 0;
}

static void plan_rejected(arm_node_t *n, int err, const arm_plan_t *p, const char *what)
{
    n->stats.plans_rejected++;
    node_log(n, "rejected %s plan (mission %lld, step %d, utime %lld): %s", what,
             (long long)p->mission_id, p->step, (long long)p->utime, arm_strerror(err));
}

static int publish_cmd(arm_node_t *n, int64_t utime, int64_t mission_id);

/* A plan the controller took: counted, by what it promises between the instants. */
static void applied(arm_node_t *n, const arm_plan_t *p)
{
    n->stats.plans_applied++;
    if (p->guarantee == ARM_GUARANTEE_SAMPLES)
        n->stats.plans_samples_only++;
    else if (p->guarantee == ARM_GUARANTEE_NONE && p->status != ARM_PLAN_DONE)
        n->stats.plans_unguaranteed++;
}

static void on_plan_lcm(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    arm_node_on_plan_bytes((arm_node_t *)user, rbuf->data, rbuf->data_size);
}

static void on_state_lcm(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    arm_node_on_state_bytes((arm_node_t *)user, rbuf->data, rbuf->data_size);
}

void arm_node_cleanup(arm_node_t *n)
{
    if (!n)
        return;
    if (n->lcm && n->sub_plan)
        lcm_unsubscribe(n->lcm, n->sub_plan);
    if (n->lcm && n->sub_state)
        lcm_unsubscribe(n->lcm, n->sub_state);
    n->sub_plan = NULL;
    n->sub_state = NULL;
}

int arm_node_init(arm_node_t *n, lcm_t *lcm, int robot_id, const arm_ctrl_settings_t *s)
{
    if (!n)
        return ARM_ERR_INVALID;
    memset(n, 0, sizeof(*n));
    int rc = arm_ctrl_init(&n->ctrl, robot_id, s);
    if (rc != ARM_OK)
        return rc;
    n->lcm = lcm;
    n->robot_id = robot_id;
    n->log = stderr;
    arm_chan_robot_state(n->chan_state, robot_id);
    arm_chan_robot_cmd(n->chan_cmd, robot_id);
    if (armchair_robot_cmd_t_encoded_size(&n->cmd_msg) > ARM_NODE_CMD_BUF_LEN)
        return ARM_ERR_CAPACITY;
    if (lcm) {
        n->sub_plan = lcm_subscribe(lcm, ARM_CHAN_PLAN, on_plan_lcm, n);
        n->sub_state = lcm_subscribe(lcm, n->chan_state, on_state_lcm, n);
        if (!n->sub_plan || !n->sub_state) {
            arm_node_cleanup(n);
            return ARM_ERR_IO;
        }
        /* deep queues: a flood on PLAN cannot push the sim's states out (LCM keeps 30) */
        lcm_subscription_set_queue_capacity(n->sub_plan, ARM_NODE_QUEUE);
        lcm_subscription_set_queue_capacity(n->sub_state, ARM_NODE_QUEUE);
    }
    return ARM_OK;
}

int arm_node_on_plan_bytes(arm_node_t *n, const void *data, size_t len)
{
    if (!n || (!data && len > 0))
        return ARM_ERR_INVALID;
    n->stats.plans++;
    if (len > INT32_MAX ||
        armchair_plan_t_decode(data, 0, (int)len, &n->plan_msg) < 0) {
        n->stats.garbage++;
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_FORMAT);
        node_log(n, "undecodable %s message (%zu bytes)", ARM_CHAN_PLAN, len);
        return ARM_ERR_FORMAT;
    }
    int rc = arm_ctrl_plan_from_lcm(&n->plan_msg, &n->plan);
    armchair_plan_t_decode_cleanup(&n->plan_msg); /* fixed arrays: nothing to free */
    if (rc != ARM_OK) {
        n->stats.plans_rejected++;
        arm_ctrl_count_rejection(&n->ctrl, rc);
        node_log(n, "rejected %s message (mission %lld, step %d): %s", ARM_CHAN_PLAN,
                 (long long)n->plan_msg.mission_id, n->plan_msg.step, arm_strerror(rc));
        return rc;
    }
    if (!n->ctrl.has_mission || n->plan.mission_id != n->ctrl.mission_id) {
        /* Possibly the first plan of the next mission: keep it until a state says so. */
        if (n->has_pending) {
            arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_MISMATCH);
            plan_rejected(n, ARM_ERR_MISMATCH, &n->pending, "superseded pending");
        }
        n->pending = n->plan;
        n->has_pending = true;
        return ARM_OK;
    }
    rc = arm_ctrl_set_plan(&n->ctrl, &n->plan);
    if (rc != ARM_OK) {
        plan_rejected(n, rc, &n->plan, "an invalid");
        return rc;
    }
    applied(n, &n->plan);
    /* Act at once: a plan for the step of the latest state answered (it came late). */
    if (n->has_last && n->last_mission == n->plan.mission_id && n->last_step == n->plan.step &&
        n->last_utime >= n->plan.utime) {
        arm_ctrl_step(&n->ctrl, n->last_utime, n->last_x, &n->cmd);
        rc = publish_cmd(n, n->last_utime, n->last_mission);
        if (rc == ARM_OK)
            n->stats.plan_cmds++;
        return rc;
    }
    return ARM_OK;
}

static void start_mission(arm_node_t *n, int64_t mission_id)
{
    arm_ctrl_new_mission(&n->ctrl, mission_id);
    n->stats.missions++;
    if (!n->has_pending)
        return;
    n->has_pending = false;
    if (n->pending.mission_id != mission_id) {
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_MISMATCH);
        plan_rejected(n, ARM_ERR_MISMATCH, &n->pending, "another mission's");
        return;
    }
    int rc = arm_ctrl_set_plan(&n->ctrl, &n->pending);
    if (rc != ARM_OK)
        plan_rejected(n, rc, &n->pending, "an invalid pending");
    else
        applied(n, &n->pending);
}

int arm_node_on_state_bytes(arm_node_t *n, const void *data, size_t len)
{
    if (!n || (!data && len > 0))
        return ARM_ERR_INVALID;
    n->stats.states++;
    if (len > 0 && len == n->last_state_len && n->cmd_len > 0 &&
        memcmp(data, n->last_state, len) == 0) {
        n->stats.repeats++;
        if (n->lcm && lcm_publish(n->lcm, n->chan_cmd, n->cmd_buf, (unsigned int)n->cmd_len) != 0) {
            n->stats.publish_errors++;
            return ARM_ERR_IO;
        }
        n->stats.cmds++;
        return ARM_OK;
    }
    armchair_robot_state_t *m = &n->state_msg;
    if (len > INT32_MAX || armchair_robot_state_t_decode(data, 0, (int)len, m) < 0) {
        n->stats.garbage++;
        arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_FORMAT);
        node_log(n, "undecodable %s message (%zu bytes)", n->chan_state, len);
        return ARM_ERR_FORMAT;
    }
    armchair_robot_state_t_decode_cleanup(m);
    int chk = arm_ctrl_check_state_msg(m, n->robot_id);
    if (chk == ARM_ERR_MISMATCH) {
        n->stats.states_rejected++;
        arm_ctrl_count_rejection(&n->ctrl, chk);
        node_log(n, "rejected %s message for robot %d", n->chan_state, (int)m->robot_id);
        return chk;
    }
    char why[160];
    const bool valid = arm_check_robot_state_msg(m, n->robot_id, why, sizeof why) == ARM_OK;
    if (valid) {
        /* Context: only a mission's first state (utime 0) switches missions; within a
         * mission times increase and fall in the step they name. Such a state is not
         * answered (it answers nothing the sim waits for). */
        const int64_t T = n->ctrl.period_us;
        const char *bad = NULL;
        if (n->ctrl.has_mission && m->mission_id != n->ctrl.mission_id &&
            (m->utime != 0 || m->step != 0 || m->substep != 0))
            bad = "a state of another mission that is not its first (utime 0)";
        else if (n->ctrl.has_mission && m->mission_id == n->ctrl.mission_id && n->ctrl.has_time &&
                 m->utime <= n->ctrl.last_utime)
            bad = "utime not after the previous state's";
        else if (m->utime < (int64_t)m->step * T || m->utime >= ((int64_t)m->step + 1) * T)
            bad = "utime outside the step it names";
        if (bad) {
            n->stats.states_rejected++;
            arm_ctrl_count_rejection(&n->ctrl, ARM_ERR_STATE);
            node_log(n, "rejected %s message (mission %lld, step %d, utime %lld): %s; not answered",
                     n->chan_state, (long long)m->mission_id, (int)m->step, (long long)m->utime, bad);
            return ARM_ERR_STATE;
        }
        if (!n->ctrl.has_mission || m->mission_id != n->ctrl.mission_id)
            start_mission(n, m->mission_id);
    }

    int rc;
    if (valid) {
        rc = arm_ctrl_step(&n->ctrl, m->utime, m->x, &n->cmd);
    } else {
        /* Invalid values (non-finite, absurd, times or steps out of range): the controller
         * answers as for a non-finite state, zero acceleration and MODE_BRAKING, counted;
         * nothing of the state is used and the mission does not change. */
        static const double k_nan_state[4] = { NAN, NAN, NAN, NAN };
        rc = arm_ctrl_step(&n->ctrl, m->utime, k_nan_state, &n->cmd);
    }
    if (rc != ARM_OK) {
        n->stats.states_rejected++;
        node_log(n, "invalid %s message (utime %lld, step %d): %s; braking", n->chan_state,
                 (long long)m->utime, (int)m->step, valid ? arm_strerror(rc) : why);
    }
    /* Answer it, whatever it held: lockstep waits for exactly one command per state. */
    n->has_last = valid && rc == ARM_OK;
    if (n->has_last) {
        n->last_utime = m->utime;
        n->last_mission = m->mission_id;
        n->last_step = m->step;
        memcpy(n->last_x, m->x, sizeof n->last_x);
    }
    int prc = publish_cmd(n, m->utime, m->mission_id);
    if (prc != ARM_OK)
        return prc;
    n->last_state_len = 0;
    if (len <= sizeof n->last_state) {
        memcpy(n->last_state, data, len);
        n->last_state_len = len;
    }
    return rc;
}

/* n->cmd as ROBOT_CMD_<id> for the state at utime of mission mission_id. */
static int publish_cmd(arm_node_t *n, int64_t utime, int64_t mission_id)
{
    armchair_robot_cmd_t *c = &n->cmd_msg;
    c->utime = utime;
    c->mission_id = mission_id;
    c->robot_id = n->robot_id;
    c->plan_utime = n->cmd.plan_utime;
    c->plan_step = n->cmd.plan_step;
    c->mode = (int32_t)n->cmd.mode;
    c->accel_mps2[0] = n->cmd.accel_mps2[0];
    c->accel_mps2[1] = n->cmd.accel_mps2[1];
    c->rejected_msgs = n->cmd.rejected_msgs;
    n->cmd_len = armchair_robot_cmd_t_encode(n->cmd_buf, 0, ARM_NODE_CMD_BUF_LEN, c);
    if (n->cmd_len < 0) {
        n->stats.publish_errors++;
        node_log(n, "cannot encode %s", n->chan_cmd);
        return ARM_ERR_IO;
    }
    if (n->lcm && lcm_publish(n->lcm, n->chan_cmd, n->cmd_buf, (unsigned int)n->cmd_len) != 0) {
        n->stats.publish_errors++;
        node_log(n, "lcm_publish on %s failed", n->chan_cmd);
        return ARM_ERR_IO;
    }
    n->stats.cmds++;
    return ARM_OK;
}

void arm_node_print_stats(const arm_node_t *n, FILE *f)
{
    if (!n || !f)
        return;
    fprintf(f,
            "armchair-robot %d: %lld states, %lld commands, %lld plans (%lld applied, "
            "%lld rejected), %lld states rejected, %lld undecodable, %lld publish errors, "
            "%lld repeats answered again, %lld missions, mode %s; plans applied safe at the "
            "instants only %lld, with no collision promise %lld\n",
            n->robot_id, (long long)n->stats.states, (long long)n->stats.cmds,
            (long long)n->stats.plans, (long long)n->stats.plans_applied,
            (long long)n->stats.plans_rejected, (long long)n->stats.states_rejected,
            (long long)n->stats.garbage, (long long)n->stats.publish_errors,
            (long long)n->stats.repeats, (long long)n->stats.missions, arm_ctrl_mode_name(n->ctrl.mode),
            (long long)n->stats.plans_samples_only, (long long)n->stats.plans_unguaranteed);
}
