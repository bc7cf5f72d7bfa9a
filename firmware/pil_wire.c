/*
 * ARMCHAIR processor-in-the-loop: CONFIG and STATS payloads (see pil_wire.h).
 */
#include "firmware/pil_wire.h"

#include <string.h>

#include <lcm/lcm_coretypes.h>

/* doubles through their bits (lcm_coretypes' double arrays alias int64 arrays) */
static int put_f64(uint8_t *buf, int pos, int cap, double d) {
    int64_t bits;
    memcpy(&bits, &d, sizeof bits);
    return __int64_t_encode_array(buf, pos, cap - pos, &bits, 1);
}

static double get_f64(const uint8_t *buf, int *pos, int len) {
    int64_t bits = 0;
    double d;
    *pos += __int64_t_decode_array(buf, *pos, len - *pos, &bits, 1);
    memcpy(&d, &bits, sizeof d);
    return d;
}

int arm_pil_config_encode(uint8_t *buf, size_t cap, int robot_id, const arm_ctrl_settings_t *s) {
    if (!buf || !s || cap < ARM_PIL_CONFIG_BYTES) return -1;
    const int32_t id = robot_id;
    const int64_t wd = s->watchdog_us;
    const int m = (int)cap;
    int p = __int32_t_encode_array(buf, 0, m, &id, 1);
    p += put_f64(buf, p, m, s->kp_per_s2);
    p += put_f64(buf, p, m, s->kd_per_s);
    p += put_f64(buf, p, m, s->a_max_mps2);
    p += put_f64(buf, p, m, s->v_max_mps);
    p += __int64_t_encode_array(buf, p, m - p, &wd, 1);
    p += put_f64(buf, p, m, s->sample_period_s);
    p += put_f64(buf, p, m, s->cmd_period_s);
    p += put_f64(buf, p, m, s->stop_speed_mps);
    p += put_f64(buf, p, m, s->max_abs_value);
    return p;
}

int arm_pil_config_decode(const uint8_t *buf, size_t len, int *robot_id, arm_ctrl_settings_t *s) {
    if (!buf || !robot_id || !s || len != ARM_PIL_CONFIG_BYTES) return -1;
    int32_t id = 0;
    int64_t wd = 0;
    const int m = (int)len;
    int p = __int32_t_decode_array(buf, 0, m, &id, 1);
    *robot_id = id;
    arm_ctrl_default_settings(s);
    s->kp_per_s2 = get_f64(buf, &p, m);
    s->kd_per_s = get_f64(buf, &p, m);
    s->a_max_mps2 = get_f64(buf, &p, m);
    s->v_max_mps = get_f64(buf, &p, m);
    p += __int64_t_decode_array(buf, p, m - p, &wd, 1);
    s->watchdog_us = wd;
    s->sample_period_s = get_f64(buf, &p, m);
    s->cmd_period_s = get_f64(buf, &p, m);
    s->stop_speed_mps = get_f64(buf, &p, m);
    s->max_abs_value = get_f64(buf, &p, m);
    return p;
}

int arm_pil_stats_encode(uint8_t *buf, size_t cap, const int64_t v[ARM_PIL_STATS_N]) {
    if (!buf || !v || cap < ARM_PIL_STATS_BYTES) return -1;
    return __int64_t_encode_array(buf, 0, (int)cap, v, ARM_PIL_STATS_N);
}

int arm_pil_stats_decode(const uint8_t *buf, size_t len, int64_t v[ARM_PIL_STATS_N]) {
    if (!buf || !v || len != ARM_PIL_STATS_BYTES) return -1;
    return __int64_t_decode_array(buf, 0, (int)len, v, ARM_PIL_STATS_N);
}

const char *arm_pil_stat_name(int i) {
    static const char *const names[ARM_PIL_STATS_N] = {
        "version",        "robot_id",        "frames_ok",      "crc_errors",     "format_errors",
        "plans",          "plans_applied",   "plans_rejected", "states",         "cmds",
        "garbage",        "states_rejected", "repeats",        "rejected_total", "node_bytes",
        "stack_used",     "calib_ticks",     "calib_insns",    "step_count",     "step_ticks",
        "step_ticks_max", "plan_count",      "plan_ticks",     "plan_ticks_max", "timer_ticks",
        "configs",
    };
    if (i < 0 || i >= ARM_PIL_STATS_N) return NULL;
    return names[i];
}
