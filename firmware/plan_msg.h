/*
 * ARMCHAIR robot firmware: conversion of decoded LCM messages into the core's values.
 *
 * The firmware never trusts a message: a decoded armchair_plan_t is checked (counts within
 * the capacities of core/team.h, finite trajectories and predictions, allocation entries in
 * range, a known status) before it becomes an arm_plan_t. Nothing is allocated; the planner
 * library is not needed.
 */
#ifndef ARM_FIRMWARE_PLAN_MSG_H
#define ARM_FIRMWARE_PLAN_MSG_H

#include "core/team.h"
#include "armchair_plan_t.h"
#include "armchair_robot_state_t.h"

/* Validate msg and convert it into *out (fully overwritten on success; left in an
 * unspecified state on failure). Returns ARM_OK, or
 *   ARM_ERR_INVALID  NULL argument, or a non-finite robot state/input or human prediction
 *   ARM_ERR_CAPACITY n_robots, horizon, n_pred or n_targets outside the fixed capacities
 *   ARM_ERR_RANGE    utime < 0, a target_agent / target_step / status out of its range
 * Only the rows i < n_robots, states l <= horizon, inputs l < horizon and predictions
 * l < n_pred are checked and copied (the rest of *out is zero). Diagnostics (objective, gap,
 * timings) are copied as they are. */
int arm_ctrl_plan_from_lcm(const armchair_plan_t *msg, arm_plan_t *out);

/* Check a decoded robot state for robot robot_id: ARM_OK, ARM_ERR_MISMATCH (another robot),
 * ARM_ERR_INVALID (non-finite state, utime < 0). */
int arm_ctrl_check_state_msg(const armchair_robot_state_t *msg, int robot_id);

#endif /* ARM_FIRMWARE_PLAN_MSG_H */
