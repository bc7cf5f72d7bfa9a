/*
 * Strict parsing of command-line values, shared by every C program (armchair-sim,
 * armchair-planner, armchair-robot, armchair-campaign, armchair-fault-proxy, ...) and by the
 * planner's --solve state file: the whole string must be the number (no sign where the
 * range has none, no trailing junk, no empty string), within [lo, hi], and for reals
 * finite. On failure a line "PROG: OPT: expected an integer in LO..HI, got 'S'" (or "a
 * real in [LO, HI]") goes to stderr and -1 is returned; the callers exit 2 (usage).
 * The _msg variants write that message (without PROG) into err instead of printing it.
 */
#ifndef ARM_CORE_CLI_H
#define ARM_CORE_CLI_H

#include <getopt.h>
#include <stdbool.h>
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
int arm_cli_real_msg(const char *opt, const char *s, double lo, double hi, double *out, char *err,
                     size_t errlen);

/*
 * The shared option parser (getopt_long underneath), used by every C program:
 *
 *     static const struct option opts[] = { { "seed", required_argument, NULL, OPT_SEED },
 *                                           ..., { NULL, 0, NULL, 0 } };
 *     arm_cli_t c;
 *     arm_cli_init(&c, "armchair-sim", argc, argv, opts, "", false);
 *     for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) switch (id) {
 *         case ARM_CLI_HELP: usage(stdout); return 0;
 *         case ARM_CLI_ERROR: return 2;                 (the message is printed)
 *         case OPT_SEED: if (arm_cli_int_arg(&c, 0, LLONG_MAX, &v)) return 2; ...
 *     }
 *
 * --help and -h are added to every table (ARM_CLI_HELP). Usage errors, each one line
 * "PROG: ... (try --help)" on stderr and ARM_CLI_ERROR: an unknown option, an abbreviated
 * long option (getopt_long would take "--sce" for "--scenario"; here every option is
 * written in full), an option without its value (also at the end of the line), a value
 * given to a flag ("--quiet=1"), and, when operands is false, any argument that is not an
 * option (a stray word, anything after "--"). Values may follow as the next word or after
 * '='; a value may begin with '-' ("--x -1"). The ids of the table must be > 0 and not
 * '?' or ':'. The parser keeps getopt's global state: one parse at a time.
 */
#define ARM_CLI_END         (-1)
#define ARM_CLI_HELP        (-2)
#define ARM_CLI_ERROR       (-3)
#define ARM_CLI_MAX_OPTIONS 64

typedef struct {
    const char *prog;
    int argc;
    char **argv;
    bool operands;      /* words that are not options allowed (arm_cli_operands) */
    char shortopts[64]; /* ":+h..." */
    struct option table[ARM_CLI_MAX_OPTIONS + 2];
    int n_table;
    /* the option just returned by arm_cli_next */
    char name[64];     /* as written: "--seed" or "-v" */
    const char *arg;   /* its value, NULL for a flag */
    int first_operand; /* after ARM_CLI_END: the index of the first operand */
} arm_cli_t;

/* Start parsing argv[1..argc) with the table longopts (ended by a zero entry; at most
 * ARM_CLI_MAX_OPTIONS) and the short options shortopts ("" or e.g. "v", "o:"). */
void arm_cli_init(arm_cli_t *c, const char *prog, int argc, char **argv,
                  const struct option *longopts, const char *shortopts, bool operands);

/* The next option's id, ARM_CLI_HELP, ARM_CLI_ERROR (message printed) or ARM_CLI_END. */
int arm_cli_next(arm_cli_t *c);

/* The current option's value as an integer in lo..hi / a finite real in [lo, hi]: 0, or
 * -1 with "PROG: --opt: expected ..." on stderr. */
int arm_cli_int_arg(const arm_cli_t *c, long long lo, long long hi, long long *out);
int arm_cli_real_arg(const arm_cli_t *c, double lo, double hi, double *out);
/* The same into an int (lo, hi within int's range). */
int arm_cli_intv_arg(const arm_cli_t *c, int lo, int hi, int *out);

/* A usage error about the current option: "PROG: NAME: <fmt ...>" on stderr; returns -1. */
int arm_cli_fail(const arm_cli_t *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* After ARM_CLI_END: the operands are argv[*first..argc); returns their count. */
int arm_cli_operands(const arm_cli_t *c, int *first);

#endif /* ARM_CORE_CLI_H */
