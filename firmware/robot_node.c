/*
 * ARMCHAIR robot firmware: LCM side of one robot (see robot_node.h).
 */
#include "firmware/robot_node.h"

#include <stdarg.h>
#include <string.h>
#include <time.h>

#include "msg/msg_check.h"

static int64_t now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* Rate-limited rejection log: at most one line per ARM_NODE_LOG_INTERVAL_MS. */
__attribute__((format(printf, 2, 3))) static void node_log(arm_node_t *n, const char *fmt, ...) {
    if (!n->log) return;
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
        fprintf(n->log, "armchair-robot %d: %s (%lld similar lines suppressed)\n", n->robot_id,
                line, (long long)n->log_suppressed);
    else
        fprintf(n->log, "armchair-robot %d: %s\n", n->robot_id, line);
    fflush(n->log);
    n->log_last_ms = t;
    n->log_suppressed = 0;
}

static const char *context_text(arm_fw_context_t c) {
    switch (c) {
    case ARM_FW_CTX_NOT_FIRST: return "a state of another mission that is not its first (utime 0)";
    case ARM_FW_CTX_NOT_AFTER: return "utime not after the previous state's";
    case ARM_FW_CTX_OUTSIDE_STEP: return "utime outside the step it names";
    }
    return "out of context";
}

/* The core's events as the log lines armchair-robot has always printed. */
static void on_event(void *user, const arm_fw_event_t *ev) {
    arm_node_t *n = user;
    const char *what = NULL;
    switch (ev->kind) {
    case ARM_FW_EV_PLAN_UNDECODABLE:
        node_log(n, "undecodable %s message (%zu bytes)", ARM_CHAN_PLAN, ev->len);
        return;
    case ARM_FW_EV_PLAN_INVALID:
        node_log(n, "rejected %s message (mission %lld, step %d): %s", ARM_CHAN_PLAN,
                 (long long)ev->mission_id, ev->step, arm_strerror(ev->err));
        return;
    case ARM_FW_EV_PLAN_SUPERSEDED: what = "superseded pending"; break;
    case ARM_FW_EV_PLAN_OTHER_MISSION: what = "another mission's"; break;
    case ARM_FW_EV_PLAN_REJECTED: what = "an invalid"; break;
    case ARM_FW_EV_PLAN_PENDING_REJECTED: what = "an invalid pending"; break;
    case ARM_FW_EV_STATE_UNDECODABLE:
        node_log(n, "undecodable %s message (%zu bytes)", n->chan_state, ev->len);
        return;
    case ARM_FW_EV_STATE_OTHER_ROBOT:
        node_log(n, "rejected %s message for robot %d", n->chan_state, ev->robot_id);
        return;
    case ARM_FW_EV_STATE_OUT_OF_CONTEXT:
        node_log(n, "rejected %s message (mission %lld, step %d, utime %lld): %s; not answered",
                 n->chan_state, (long long)ev->mission_id, ev->step, (long long)ev->utime,
                 context_text(ev->context));
        return;
    case ARM_FW_EV_STATE_INVALID: {
        char why[160] = "";
        if (ev->state_valid)
            snprintf(why, sizeof why, "%s", arm_strerror(ev->err));
        else
            (void)arm_check_robot_state_msg(&n->core.state_msg, n->robot_id, why, sizeof why);
        node_log(n, "invalid %s message (utime %lld, step %d): %s; braking", n->chan_state,
                 (long long)ev->utime, ev->step, why);
        return;
    }
    case ARM_FW_EV_CMD_ENCODE: node_log(n, "cannot encode %s", n->chan_cmd); return;
    }
    if (what)
        node_log(n, "rejected %s plan (mission %lld, step %d, utime %lld): %s", what,
                 (long long)ev->mission_id, ev->step, (long long)ev->utime, arm_strerror(ev->err));
}

static void on_plan_lcm(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    (void)channel;
    arm_node_on_plan_bytes((arm_node_t *)user, rbuf->data, rbuf->data_size);
}

static void on_state_lcm(const lcm_recv_buf_t *rbuf, const char *channel, void *user) {
    (void)channel;
    arm_node_on_state_bytes((arm_node_t *)user, rbuf->data, rbuf->data_size);
}

void arm_node_cleanup(arm_node_t *n) {
    if (!n) return;
    if (n->lcm && n->sub_plan) lcm_unsubscribe(n->lcm, n->sub_plan);
    if (n->lcm && n->sub_state) lcm_unsubscribe(n->lcm, n->sub_state);
    n->sub_plan = NULL;
    n->sub_state = NULL;
}

int arm_node_init(arm_node_t *n, lcm_t *lcm, int robot_id, const arm_ctrl_settings_t *s) {
    if (!n) return ARM_ERR_INVALID;
    memset(n, 0, sizeof(*n));
    int rc = arm_fw_init(&n->core, robot_id, s);
    if (rc != ARM_OK) return rc;
    n->core.on_event = on_event;
    n->core.event_user = n;
    n->lcm = lcm;
    n->robot_id = robot_id;
    n->log = stderr;
    arm_chan_robot_state(n->chan_state, robot_id);
    arm_chan_robot_cmd(n->chan_cmd, robot_id);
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

/* Authentication first (msg/msg_auth.h): false when the message is refused (counted, logged,
 * nothing of it used); *len becomes the encoded message's length. */
static bool node_auth(arm_node_t *n, const char *channel, const void *data, size_t *len) {
    if (!n->auth) return true;
    size_t plen = 0;
    int sender = -1;
    arm_auth_verdict_t v = arm_msg_auth_recv(n->auth, channel, data, *len, &plen, &sender);
    if (v != ARM_AUTH_OK) {
        n->auth_refused++;
        arm_ctrl_count_rejection(&n->core.ctrl, ARM_ERR_CHECKSUM);
        node_log(n, "refused %s message (%s, sender %d, %zu bytes)", channel,
                 arm_auth_verdict_name(v), sender, *len);
        return false;
    }
    *len = plen;
    return true;
}

/* The core's latest command (n->core.cmd_buf), signed in the wrapper's buffer and published
 * on ROBOT_CMD_<id>: ARM_OK or ARM_ERR_IO (counted in publish_errors, logged). */
static int publish_cmd(arm_node_t *n) {
    int out = n->core.cmd_len;
    if (out >= 0 && (size_t)out <= sizeof n->out_buf)
        memcpy(n->out_buf, n->core.cmd_buf, (size_t)out);
    else
        out = ARM_ERR_CAPACITY;
    if (out >= 0 && n->auth)
        out = arm_msg_auth_seal(n->auth, n->chan_cmd, n->out_buf, (size_t)out, sizeof n->out_buf);
    if (out < 0 ||
        (n->lcm && lcm_publish(n->lcm, n->chan_cmd, n->out_buf, (unsigned int)out) != 0)) {
        n->core.stats.publish_errors++;
        node_log(n, "lcm_publish on %s failed", n->chan_cmd);
        return ARM_ERR_IO;
    }
    n->core.stats.cmds++;
    return ARM_OK;
}

int arm_node_on_plan_bytes(arm_node_t *n, const void *data, size_t len) {
    if (!n) return ARM_ERR_INVALID;
    if (data && !node_auth(n, ARM_CHAN_PLAN, data, &len)) {
        n->core.stats.plans++;
        return ARM_ERR_CHECKSUM;
    }
    int rc = arm_fw_on_plan_bytes(&n->core, data, len);
    if (rc != ARM_OK || !n->core.plan_cmd) return rc;
    /* act at once: the latest state answered again on the new plan (fw_node.h) */
    rc = publish_cmd(n);
    if (rc == ARM_OK) n->core.stats.plan_cmds++;
    return rc;
}

int arm_node_on_state_bytes(arm_node_t *n, const void *data, size_t len) {
    if (!n) return ARM_ERR_INVALID;
    if (data && !node_auth(n, n->chan_state, data, &len)) {
        n->core.stats.states++;
        return ARM_ERR_CHECKSUM;
    }
    int rc = arm_fw_on_state_bytes(&n->core, data, len);
    if (rc != ARM_OK && rc != ARM_ERR_INVALID)
        return rc; /* no answer (undecodable, another robot, out of context, encode) */
    int prc = publish_cmd(n);
    return prc != ARM_OK ? prc : rc;
}

void arm_node_print_stats(const arm_node_t *n, FILE *f) {
    if (!n || !f) return;
    const arm_fw_stats_t *s = &n->core.stats;
    fprintf(f,
            "armchair-robot %d: %lld states, %lld commands, %lld plans (%lld applied, "
            "%lld rejected), %lld states rejected, %lld undecodable, %lld publish errors, "
            "%lld refused by auth, %lld repeats answered again, %lld missions, mode %s; "
            "plans applied safe at the instants only %lld, with no collision promise %lld; "
            "%lld commands on a plan's arrival\n",
            n->robot_id, (long long)s->states, (long long)s->cmds, (long long)s->plans,
            (long long)s->plans_applied, (long long)s->plans_rejected,
            (long long)s->states_rejected, (long long)s->garbage, (long long)s->publish_errors,
            (long long)n->auth_refused, (long long)s->repeats, (long long)s->missions,
            arm_ctrl_mode_name(n->core.ctrl.mode), (long long)s->plans_samples_only,
            (long long)s->plans_unguaranteed, (long long)s->plan_cmds);
    if (n->auth) {
        char line[ARM_ERRMSG_LEN];
        arm_msg_auth_format(n->auth, line, sizeof line);
        fprintf(f, "armchair-robot %d: %s\n", n->robot_id, line);
    }
}
