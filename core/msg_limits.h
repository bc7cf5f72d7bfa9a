/*
 * Bounds of the values a received message may carry (docs/RELIABILITY.md "Message
 * validation"): the rules of sim/fault_check.h's checks, here alone so that a receiver
 * without stdio (the Cortex-M4 firmware, firmware/fw_node.c) applies the same numbers.
 */
#ifndef ARM_MSG_LIMITS_H
#define ARM_MSG_LIMITS_H

#define ARM_CHECK_MAX_ABS 1e3         /* |m|, |m/s|, |m/s^2| beyond this: absurd */
#define ARM_CHECK_MAX_STEP 1000       /* the sim's --max-steps cap */
#define ARM_CHECK_MAX_SUBSTEPS 100    /* ARM_WORLD_MAX_SUBSTEPS */
#define ARM_CHECK_MAX_UTIME 10000000000000LL /* 1e13 us (115 days) */

#endif /* ARM_MSG_LIMITS_H */
