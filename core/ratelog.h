/*
 * A rate-limited log: at most one line per ARM_RATELOG_INTERVAL_MS, the next line saying
 * how many were kept back. Used for the rejection and fault lines of every receiver (sim,
 * planner, firmware), so that a flood of bad messages cannot flood stderr.
 *
 * The caller owns the struct: fill f (NULL: silent) and who (the line prefix, e.g.
 * "armchair-sim"), zero the rest. Not thread-safe.
 */
#ifndef ARM_CORE_RATELOG_H
#define ARM_CORE_RATELOG_H

#include <stdint.h>
#include <stdio.h>

#define ARM_RATELOG_INTERVAL_MS 1000
#define ARM_RATELOG_LINE_LEN    320 /* longer lines are cut */

typedef struct arm_ratelog {
    FILE *f;            /* NULL: silent */
    const char *who;    /* line prefix, e.g. "armchair-sim" */
    int64_t last_ms;    /* monotonic ms of the last line written; 0: never */
    int64_t suppressed; /* lines kept back since */
} arm_ratelog_t;

/* Monotonic clock, ms. */
int64_t arm_ratelog_now_ms(void);

/* "who: line" (with " (N similar lines suppressed)" when some were), flushed; or nothing
 * within ARM_RATELOG_INTERVAL_MS of the previous line (counted). r NULL: nothing. */
__attribute__((format(printf, 2, 3))) void arm_ratelog(arm_ratelog_t *r, const char *fmt, ...);

#endif /* ARM_CORE_RATELOG_H */
