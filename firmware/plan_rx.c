/*
 * ARMCHAIR robot firmware: streaming PLAN row decoder (see plan_rx.h).
 */
#include "firmware/plan_rx.h"

#include <math.h>
#include <string.h>

#include <lcm/lcm_coretypes.h>

#include "armchair_plan_t.h"
#include "msg/msg_check.h" /* ARM_CHECK_* (its functions format text: not called here) */

enum { K_I8, K_I32, K_I64, K_F64 };

/* The fields of plan_t in wire order (lcm_types/plan_t.lcm). */
enum {
    F_HASH,
    F_UTIME,
    F_MISSION,
    F_STEP,
    F_NROBOTS,
    F_HORIZON,
    F_X,
    F_U,
    F_NPRED,
    F_PRED,
    F_TRUNC,
    F_NTARGETS,
    F_AGENT,
    F_TSTEP,
    F_STATUS,
    F_OBJ,
    F_BOUND,
    F_GAP,
    F_NODES,
    F_PREDICT_MS,
    F_BUILD_MS,
    F_SOLVE_MS,
    F_REJECTED,
    F_GUARANTEE,
    F_END
};

static const struct {
    uint8_t kind;
    uint16_t count;
} k_fields[F_END] = {
    [F_HASH] = { K_I64, 1 },
    [F_UTIME] = { K_I64, 1 },
    [F_MISSION] = { K_I64, 1 },
    [F_STEP] = { K_I32, 1 },
    [F_NROBOTS] = { K_I32, 1 },
    [F_HORIZON] = { K_I32, 1 },
    [F_X] = { K_F64, ARM_MAX_ROBOTS *(ARM_MAX_HORIZON + 1) * 4 },
    [F_U] = { K_F64, ARM_MAX_ROBOTS *ARM_MAX_HORIZON * 2 },
    [F_NPRED] = { K_I32, 1 },
    [F_PRED] = { K_F64, (ARM_MAX_HORIZON + 1) * 2 },
    [F_TRUNC] = { K_I8, 1 },
    [F_NTARGETS] = { K_I32, 1 },
    [F_AGENT] = { K_I8, ARM_MAX_TARGETS },
    [F_TSTEP] = { K_I8, ARM_MAX_TARGETS },
    [F_STATUS] = { K_I32, 1 },
    [F_OBJ] = { K_F64, 1 },
    [F_BOUND] = { K_F64, 1 },
    [F_GAP] = { K_F64, 1 },
    [F_NODES] = { K_I32, 1 },
    [F_PREDICT_MS] = { K_F64, 1 },
    [F_BUILD_MS] = { K_F64, 1 },
    [F_SOLVE_MS] = { K_F64, 1 },
    [F_REJECTED] = { K_I32, 1 },
    [F_GUARANTEE] = { K_I8, 1 },
};

static const uint8_t k_size[] = { [K_I8] = 1, [K_I32] = 4, [K_I64] = 8, [K_F64] = 8 };

/* arm_check_real's rule */
static bool real_ok(double v) {
    return isfinite(v) && fabs(v) <= ARM_CHECK_MAX_ABS;
}

static void enter(arm_plan_rx_t *d, int field) {
    d->field = field;
    d->index = 0;
    d->elem_have = 0;
    d->elem_len = field < F_END ? k_size[k_fields[field].kind] : 0;
}

int arm_plan_rx_begin(arm_plan_rx_t *d, int robot_id) {
    if (!d) return ARM_ERR_INVALID;
    if (robot_id < 1 || robot_id > ARM_MAX_ROBOTS) return ARM_ERR_RANGE;
    memset(d, 0, sizeof *d);
    d->robot_id = robot_id;
    enter(d, F_HASH);
    return ARM_OK;
}

/* One element of the current field, decoded. */
static void take(arm_plan_rx_t *d) {
    const int f = d->field, e = d->index, me = d->robot_id - 1;
    int64_t i64 = 0;
    int32_t i32 = 0;
    int8_t i8 = 0;
    double f64 = 0.0;
    switch (k_fields[f].kind) {
    case K_I8: __int8_t_decode_array(d->elem, 0, 1, &i8, 1); break;
    case K_I32: __int32_t_decode_array(d->elem, 0, 4, &i32, 1); break;
    case K_I64: __int64_t_decode_array(d->elem, 0, 8, &i64, 1); break;
    default:
        /* not __double_decode_array: LCM 1.3.1's reads the double through an int64_t
         * pointer (a strict-aliasing violation); on a local, gcc -O2 then keeps f64 at 0.0
         * and every decoded row was zero over LCM. The bits go through an int64 instead. */
        __int64_t_decode_array(d->elem, 0, 8, &i64, 1);
        memcpy(&f64, &i64, sizeof f64);
        break;
    }
    arm_ctrl_traj_t *t = &d->row.traj;
    switch (f) {
    case F_HASH: d->bad_hash = i64 != __armchair_plan_t_get_hash(); break;
    case F_UTIME: d->utime = t->t0_us = i64; break;
    case F_MISSION: t->mission_id = i64; break;
    case F_STEP: d->step = t->step = i32; break;
    case F_NROBOTS: d->n_robots = d->row.n_robots = i32; break;
    case F_HORIZON: d->horizon = t->horizon = i32; break;
    case F_X: {
        const int i = e / ((ARM_MAX_HORIZON + 1) * 4), l = e / 4 % (ARM_MAX_HORIZON + 1);
        if (i == me) t->x[l][e % 4] = f64;
        if (i < d->n_robots && l <= d->horizon && !real_ok(f64)) d->bad_value = true;
        break;
    }
    case F_U: {
        const int i = e / (ARM_MAX_HORIZON * 2), l = e / 2 % ARM_MAX_HORIZON;
        if (i == me) t->u[l][e % 2] = f64;
        if (i < d->n_robots && l < d->horizon && !real_ok(f64)) d->bad_value = true;
        break;
    }
    case F_NPRED: d->n_pred = i32; break;
    case F_PRED:
        if (e / 2 < d->n_pred && !real_ok(f64)) d->bad_value = true;
        break;
    case F_TRUNC: d->truncated = i8; break;
    case F_NTARGETS: d->n_targets = i32; break;
    case F_AGENT:
        if (e < d->n_targets && (i8 < ARM_AGENT_NONE || i8 > d->n_robots)) d->bad_target = true;
        break;
    case F_TSTEP:
        if (e < d->n_targets && (i8 < -1 || i8 > ARM_MAX_HORIZON + 1)) d->bad_target = true;
        break;
    case F_STATUS: d->status = t->status = i32; break;
    case F_REJECTED: d->rejected = i32; break;
    case F_GUARANTEE:
        d->guarantee = i8;
        d->row.guarantee = i8;
        break;
    default: break; /* diagnostics: not used by the firmware */
    }
}

void arm_plan_rx_feed(arm_plan_rx_t *d, const uint8_t *data, size_t len) {
    if (!d || !data) return;
    d->fed += (uint32_t)len;
    for (size_t k = 0; k < len; k++) {
        if (d->field >= F_END) return; /* trailing bytes: ignored */
        d->pos++;
        d->elem[d->elem_have++] = data[k];
        if (d->elem_have < d->elem_len) continue;
        take(d);
        d->elem_have = 0;
        if (++d->index >= k_fields[d->field].count) enter(d, d->field + 1);
    }
}

int arm_plan_rx_end(arm_plan_rx_t *d) {
    if (!d) return ARM_ERR_INVALID;
    if (d->field < F_END || d->bad_hash) return ARM_ERR_FORMAT;
    if (d->n_robots < 1 || d->n_robots > ARM_MAX_ROBOTS || d->horizon < 0 ||
        d->horizon > ARM_MAX_HORIZON || d->n_pred < 0 || d->n_pred > ARM_MAX_HORIZON + 1 ||
        d->n_targets < 0 || d->n_targets > ARM_MAX_TARGETS)
        return ARM_ERR_CAPACITY;
    if (d->step < 0 || d->step > ARM_CHECK_MAX_STEP || d->utime < 0 ||
        d->utime > ARM_CHECK_MAX_UTIME || d->status < ARM_PLAN_OPTIMAL ||
        d->status > ARM_PLAN_DONE || d->guarantee < ARM_GUARANTEE_NONE ||
        d->guarantee > ARM_GUARANTEE_CONTINUOUS || (d->truncated != 0 && d->truncated != 1))
        return ARM_ERR_RANGE;
    if (d->bad_value) return ARM_ERR_INVALID;
    if (d->bad_target || d->rejected < 0) return ARM_ERR_RANGE;
    return ARM_OK;
}
