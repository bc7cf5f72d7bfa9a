/*
 * libFuzzer target: the firmware's receive path, stateful (firmware/robot_node.c).
 *
 * Input: a sequence of frames, each [kind u8][length u16 big-endian][length bytes]; an even
 * kind is a PLAN message, an odd kind a ROBOT_STATE_1 message (a length past the end takes
 * what is left). They go, in order, to one robot node of robot 1 without LCM
 * (arm_node_on_plan_bytes / arm_node_on_state_bytes), so the fuzzer explores missions,
 * pending plans, stale and future plans, replacements and bad messages in any order. Seeds:
 * the PLAN / ROBOT_STATE_1 sequence of a real mission's log (fuzz/make_corpus.py).
 * Properties, per message: the documented return codes only; every state that decodes and
 * names robot 1 is answered by exactly one command (cmd_len > 0, the counter moves) that
 * decodes as a ROBOT_CMD of robot 1 with the state's utime and mission id, a known mode, a
 * finite acceleration within +-a_max whatever the state (F4), rejected_msgs never
 * decreasing; a state for another robot or undecodable
 * bytes get no command, nor does a state out of context (ARM_ERR_STATE: another mission not
 * at its start, a time not after the previous one); the counters add up; an invalid state does not switch the mission (F5).
 */
#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "firmware/robot_node.h"
#include "fuzz/fuzz_common.h"

static void on_state(arm_node_t *n, const uint8_t *p, size_t len, int32_t *last_rejected) {
    armchair_robot_state_t st;
    memset(&st, 0, sizeof st);
    bool decodes = armchair_robot_state_t_decode(p, 0, (int)len, &st) >= 0;
    int64_t cmds = n->core.stats.cmds;
    const bool had_mission = n->core.ctrl.has_mission;
    const int64_t mission = n->core.ctrl.mission_id;
    n->core.cmd_len = -7;
    int rc = arm_node_on_state_bytes(n, p, len);
    if (!decodes) {
        FUZZ_CHECK(rc == ARM_ERR_FORMAT, "undecodable state gave %d", rc);
        FUZZ_CHECK(n->core.stats.cmds == cmds && n->core.cmd_len == -7,
                   "undecodable state answered");
        return;
    }
    if (st.robot_id != 1) {
        FUZZ_CHECK(rc == ARM_ERR_MISMATCH, "state of robot %d gave %d", st.robot_id, rc);
        FUZZ_CHECK(n->core.stats.cmds == cmds && n->core.cmd_len == -7,
                   "other robot's state answered");
        return;
    }
    if (rc == ARM_ERR_STATE) {
        /* out of context (another mission not at its start, time not increasing, utime
         * outside its step): not answered */
        FUZZ_CHECK(n->core.stats.cmds == cmds && n->core.cmd_len == -7,
                   "out-of-context state answered");
        return;
    }
    FUZZ_CHECK(rc == ARM_OK || rc == ARM_ERR_INVALID, "state gave %d", rc);
    FUZZ_CHECK(n->core.stats.cmds == cmds + 1 && n->core.cmd_len > 0, "state not answered once");
    armchair_robot_cmd_t c;
    memset(&c, 0, sizeof c);
    FUZZ_CHECK(armchair_robot_cmd_t_decode(n->core.cmd_buf, 0, n->core.cmd_len, &c) ==
                   n->core.cmd_len,
               "command does not decode");
    FUZZ_CHECK(c.robot_id == 1 && c.utime == st.utime && c.mission_id == st.mission_id,
               "command answers another state");
    FUZZ_CHECK(c.mode >= ARMCHAIR_ROBOT_CMD_T_MODE_TRACKING &&
                   c.mode <= ARMCHAIR_ROBOT_CMD_T_MODE_STOPPED,
               "mode %d", c.mode);
    FUZZ_CHECK(c.rejected_msgs >= *last_rejected, "rejected_msgs went down");
    *last_rejected = c.rejected_msgs;
    if (rc == ARM_ERR_INVALID) {
        FUZZ_CHECK(c.accel_mps2[0] == 0.0 && c.accel_mps2[1] == 0.0,
                   "invalid state not answered with zero acceleration");
        /* F5 (fixed in b6ff95a): a rejected state is never acted on, so it cannot switch
         * the mission (the controller's plan would be dropped). */
        if (had_mission)
            FUZZ_CHECK(n->core.ctrl.mission_id == mission,
                       "an invalid state switched the mission "
                       "from %lld to %lld",
                       (long long)mission, (long long)n->core.ctrl.mission_id);
    }
    /* F4 (fixed in the node by b6ff95a: absurd states are rejected before the controller) */
    for (int j = 0; j < 2; j++)
        FUZZ_CHECK(isfinite(c.accel_mps2[j]) &&
                       fabs(c.accel_mps2[j]) <= n->core.ctrl.set.a_max_mps2,
                   "acceleration %g", c.accel_mps2[j]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static arm_node_t n; /* ~60 KiB: static, as the header asks */
    FUZZ_CHECK(arm_node_init(&n, NULL, 1, NULL) == ARM_OK, "node init");
    n.log = NULL;
    int32_t last_rejected = 0;
    size_t pos = 0;
    int frames = 0;
    while (pos + 3 <= size && frames < 256) {
        uint8_t kind = data[pos];
        size_t len = (size_t)data[pos + 1] << 8 | data[pos + 2];
        pos += 3;
        if (len > size - pos) len = size - pos;
        /* exact-size heap copy: ASan sees any read past the message */
        uint8_t *msg = malloc(len ? len : 1);
        FUZZ_CHECK(msg != NULL, "malloc");
        memcpy(msg, data + pos, len);
        pos += len;
        frames++;
        if (kind % 2 == 0) {
            int64_t plans = n.core.stats.plans;
            int rc = arm_node_on_plan_bytes(&n, msg, len);
            FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "plan gave %d", rc);
            FUZZ_CHECK(n.core.stats.plans == plans + 1, "plan not counted");
        } else {
            on_state(&n, msg, len, &last_rejected);
        }
        free(msg);
        const arm_node_stats_t *s = &n.core.stats;
        FUZZ_CHECK(s->plans_applied + s->plans_rejected <= s->plans + 1 && s->cmds <= s->states &&
                       s->garbage <= s->plans + s->states,
                   "counters do not add up");
    }
    arm_node_cleanup(&n);
    return 0;
}
