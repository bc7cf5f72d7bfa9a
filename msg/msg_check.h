/*
 * Checks of received LCM messages (docs/RELIABILITY.md "Message validation"): the one
 * place every receiver and every fuzz target validates a decoded message. The sim checks
 * PLAN and ROBOT_CMD_<i>, armchair-planner TEAM_STATE, the firmware PLAN (through
 * msg/msg_convert.h arm_plan_from_lcm) and ROBOT_STATE_<i>.
 *
 * Each check looks at one decoded message alone: ids in range, counts within the fixed
 * capacities, enumerations known, every number the receiver uses finite and within
 * ARM_CHECK_MAX_ABS, times and steps non-negative and bounded. What needs the receiver's
 * state (the right mission, times increasing, the step awaited) is checked by the
 * receiver. A check returns ARM_OK or a negative arm_err_t:
 *   ARM_ERR_INVALID   NULL message, a number not finite or beyond ARM_CHECK_MAX_ABS
 *                     (robot_state: also a time or step out of range)
 *   ARM_ERR_CAPACITY  a count outside its capacity or not the receiver's team size
 *   ARM_ERR_RANGE     an id, enumeration, time, step or allocation entry out of range
 *   ARM_ERR_MISMATCH  robot_state only: the state of another robot
 * and writes why into why[0..n) (may be NULL; always terminated when n > 0).
 * No allocation, no LCM calls; the part sits below sim/, planner/ and firmware/ and needs
 * only the generated types' headers and core/.
 */
#ifndef ARM_MSG_CHECK_H
#define ARM_MSG_CHECK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "armchair_plan_t.h"
#include "armchair_robot_cmd_t.h"
#include "armchair_robot_state_t.h"
#include "armchair_team_state_t.h"
#include "core/arm_common.h"

#define ARM_CHECK_MAX_ABS      1e3              /* |m|, |m/s|, |m/s^2| beyond this: absurd */
#define ARM_CHECK_MAX_STEP     1000             /* the sim's --max-steps cap */
#define ARM_CHECK_MAX_SUBSTEPS 100              /* ARM_WORLD_MAX_SUBSTEPS */
#define ARM_CHECK_MAX_UTIME    10000000000000LL /* 1e13 us (115 days) */

/* v finite and |v| <= ARM_CHECK_MAX_ABS. */
bool arm_check_real(double v);

/* 0 <= u <= ARM_CHECK_MAX_UTIME. */
bool arm_check_utime(int64_t u);

/* ROBOT_CMD_<id> as the sim receives it; n_robots = the team size (1..9). */
int arm_check_robot_cmd_msg(const armchair_robot_cmd_t *m, int n_robots, char *why, size_t n);

/* PLAN: counts, enumerations, this team's size (n_robots > 0: must match; 0: any 1..9),
 * finite rows of every robot, predictions, allocation. Diagnostics (objective, bound, gap,
 * timings) may be NaN and are not read. */
int arm_check_plan_msg(const armchair_plan_t *m, int n_robots, char *why, size_t n);

/* TEAM_STATE as armchair-planner receives it: n_robots and n_targets are the planner's
 * (the scenario's target cells and types are compared by the planner). */
int arm_check_team_state_msg(const armchair_team_state_t *m, int n_robots, int n_targets, char *why,
                             size_t n);

/* ROBOT_STATE_<id> as firmware robot_id receives it. ARM_ERR_MISMATCH (another robot's) is
 * checked first, so a receiver can tell "not mine" from "mine but bad". */
int arm_check_robot_state_msg(const armchair_robot_state_t *m, int robot_id, char *why, size_t n);

/* MISSION_SUMMARY on the wire, BEFORE armchair_mission_summary_t_decode runs: LCM 1.3.1's
 * string decoder mallocs the announced length before checking it against the buffer and
 * never checks the terminating NUL (fuzz/FINDINGS.md F1-F3). True when both strings have a
 * length >= 1 within the buffer, their only NUL last, and the ARM_SUMMARY_WIRE_INTS int32
 * fields follow.
 * Every C receiver of a type with strings runs this first. */
#define ARM_SUMMARY_WIRE_INTS 19 /* int32 fields after the strings (mission_summary_t.lcm) */
bool arm_check_summary_wire(const uint8_t *data, size_t size);

#endif /* ARM_MSG_CHECK_H */
