/*
 * Conversions between the core's values (core/team.h) and their LCM messages
 * (lcm_types/plan_t.lcm, team_state_t.lcm): the one place where a PLAN becomes an
 * arm_plan_t (the sim and the firmware), an arm_plan_t becomes a PLAN (armchair-planner
 * and the tests that stand in for it) and a TEAM_STATE becomes an arm_team_state_t.
 * No allocation; the planner library is not needed.
 */
#ifndef ARM_MSG_CONVERT_H
#define ARM_MSG_CONVERT_H

#include <stddef.h>

#include "armchair_plan_t.h"
#include "armchair_team_state_t.h"
#include "core/team.h"

/* Validate msg with arm_check_plan_msg (msg/msg_check.h; n_robots > 0: the receiver's team
 * size, 0: any) and convert it into *out (fully overwritten on success; left unspecified on
 * failure). Returns ARM_OK or the check's error (ARM_ERR_INVALID for a NULL argument), why
 * as the check writes it (may be NULL). Only the rows i < n_robots, states l <= horizon,
 * inputs l < horizon and predictions l < n_pred are copied (the rest of *out is zero,
 * allocation entries beyond n_targets are none / -1); prediction cells are the floor of the
 * predicted positions clamped to the grid. Diagnostics (objective, gap, timings) are copied
 * as they are. */
int arm_plan_from_lcm(const armchair_plan_t *msg, int n_robots, arm_plan_t *out, char *why,
                      size_t n);

/* Plan -> PLAN: every field of plan_t except rejected_msgs (0 here; the process adds its
 * count). Targets beyond n_targets are -1. No validation (the plan is the process's own). */
void arm_plan_to_lcm(const arm_plan_t *p, armchair_plan_t *m);

/* TEAM_STATE -> team state: utime, mission, step, human cell, remaining set (bit e = target
 * e not captured, e < n_targets), robot states and robot_alive (robots < n_robots). The
 * counts are clamped to the capacities (ARM_MAX_TARGETS, ARM_MAX_ROBOTS). No validation:
 * the receiver checks the message first (arm_check_team_state_msg). */
void arm_team_state_from_lcm(const armchair_team_state_t *m, arm_team_state_t *t);

#endif /* ARM_MSG_CONVERT_H */
