/*
 * Recognising a process's own messages when they come back: over LCM's UDP multicast a
 * process that subscribes to a channel it publishes on receives its own messages too. A
 * process notes each message it publishes (the bytes as sent, after signing) and asks, for
 * each one received on that channel, whether it is one of its last ARM_MSG_ECHO_N. One that
 * is not was published by someone else: armchair-planner uses it to see a second planner on
 * its LCM URL (two setups on one URL; issue 14). FNV-1a 64 of the bytes: no allocation, the
 * struct is the caller's.
 */
#ifndef ARM_MSG_ECHO_H
#define ARM_MSG_ECHO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define ARM_MSG_ECHO_N 1024 /* a whole mission of PLANs (1000 steps at most) */

typedef struct arm_msg_echo {
    uint64_t hash[ARM_MSG_ECHO_N];
    uint32_t len[ARM_MSG_ECHO_N];
    int next, n;
} arm_msg_echo_t;

/* Forget everything. */
void arm_msg_echo_reset(arm_msg_echo_t *e);

/* data[0..len) was published by this process. */
void arm_msg_echo_note(arm_msg_echo_t *e, const void *data, size_t len);

/* Whether data[0..len) is one of the last ARM_MSG_ECHO_N messages noted. */
bool arm_msg_echo_is_own(const arm_msg_echo_t *e, const void *data, size_t len);

#endif /* ARM_MSG_ECHO_H */
