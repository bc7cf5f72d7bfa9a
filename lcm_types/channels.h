/*
 * LCM channel names: the one place they are built. Robot ids are 1..9.
 */
#ifndef ARM_CHANNELS_H
#define ARM_CHANNELS_H

#include <stdio.h>

#define ARM_CHAN_TEAM_STATE      "TEAM_STATE"
#define ARM_CHAN_PLAN            "PLAN"
#define ARM_CHAN_MISSION_EVENT   "MISSION_EVENT"
#define ARM_CHAN_MISSION_SUMMARY "MISSION_SUMMARY"
#define ARM_CHAN_ROBOT_STATE_RE  "ROBOT_STATE_[1-9]"
#define ARM_CHAN_ROBOT_CMD_RE    "ROBOT_CMD_[1-9]"
#define ARM_CHAN_LEN             32

static inline const char *arm_chan_robot_state(char buf[ARM_CHAN_LEN], int robot_id) {
    snprintf(buf, ARM_CHAN_LEN, "ROBOT_STATE_%d", robot_id);
    return buf;
}
static inline const char *arm_chan_robot_cmd(char buf[ARM_CHAN_LEN], int robot_id) {
    snprintf(buf, ARM_CHAN_LEN, "ROBOT_CMD_%d", robot_id);
    return buf;
}

#endif /* ARM_CHANNELS_H */
