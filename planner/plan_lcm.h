/*
 * Conversions between the planner's C values (core/team.h) and their LCM messages
 * (lcm_types/team_state_t.lcm, plan_t.lcm): the one place where a TEAM_STATE becomes an
 * arm_team_state_t and an arm_plan_t becomes a PLAN, for armchair-planner and for the
 * tests that stand in for it. No allocation, no validation (the receiver checks the
 * message first: sim/fault_check.h arm_check_team_state_msg).
 */
#ifndef ARM_PLAN_LCM_H
#define ARM_PLAN_LCM_H

#include "armchair_plan_t.h"
#include "armchair_team_state_t.h"
#include "core/team.h"

/* TEAM_STATE -> team state: utime, mission, step, human cell, remaining set (bit e = target
 * e not captured, e < n_targets), robot states and robot_alive (robots < n_robots). The
 * counts are clamped to the capacities (ARM_MAX_TARGETS, ARM_MAX_ROBOTS). */
void arm_team_state_from_lcm(const armchair_team_state_t *m, arm_team_state_t *t);

/* Plan -> PLAN: every field of plan_t except rejected_msgs (0 here; the process adds its
 * count). Targets beyond n_targets are -1. */
void arm_plan_to_lcm(const arm_plan_t *p, armchair_plan_t *m);

#endif /* ARM_PLAN_LCM_H */
