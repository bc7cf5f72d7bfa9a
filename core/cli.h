/*
 * Strict parsing of command-line values, shared by every C program (armchair-sim,
 * armchair-planner, armchair-robot, armchair-campaign, armchair-fault-proxy) and by the
 * planner's --solve state file: the whole string must be the number (no sign where the
 * range has none, no trailing junk, no empty string), within [lo, hi], and for reals
 * finite. On failure a line "PROG: OPT: expected an integer in LO..HI, got 'S'" (or "a
 * real in [LO, HI]") goes to stderr and -1 is returned; the callers exit 2 (usage).
 * The _msg variants write that message (without PROG) into err instead of printing it.
 */
#ifndef ARM_CORE_CLI_H
#define ARM_CORE_CLI_H

#include <stddef.h>

/* s as a decimal integer in lo..hi into *out: 0, or -1 with the message on stderr. */
int arm_cli_int(const char *prog, const char *opt, const char *s, long long lo, long long hi,
                long long *out);

/* s as a finite real in [lo, hi] into *out: 0, or -1 with the message on stderr. */
int arm_cli_real(const char *prog, const char *opt, const char *s, double lo, double hi,
                 double *out);

/* The same checks, the message "OPT: expected ..." into err[0..errlen). */
int arm_cli_int_msg(const char *opt, const char *s, long long lo, long long hi, long long *out,
                    char *err, size_t errlen);
int arm_cli_real_msg(const char *opt, const char *s, double lo, double hi, double *out,
                     char *err, size_t errlen);

#endif /* ARM_CORE_CLI_H */
