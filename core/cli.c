/* Strict command-line values (see cli.h). */
#include "core/cli.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int arm_cli_int_msg(const char *opt, const char *s, long long lo, long long hi, long long *out,
                    char *err, size_t errlen) {
    char *end = NULL;
    errno = 0;
    long long v = s && *s && !isspace((unsigned char)*s) ? strtoll(s, &end, 10) : 0;
    if (!s || !*s || isspace((unsigned char)*s) || errno != 0 || end == s || *end != '\0' ||
        v < lo || v > hi) {
        if (err && errlen > 0)
            snprintf(err, errlen, "%s: expected an integer in %lld..%lld, got '%s'", opt, lo, hi,
                     s ? s : "");
        return -1;
    }
    *out = v;
    return 0;
}

int arm_cli_real_msg(const char *opt, const char *s, double lo, double hi, double *out, char *err,
                     size_t errlen) {
    char *end = NULL;
    errno = 0;
    double v = s && *s && !isspace((unsigned char)*s) ? strtod(s, &end) : 0.0;
    if (!s || !*s || isspace((unsigned char)*s) || errno != 0 || end == s || *end != '\0' ||
        !isfinite(v) || v < lo || v > hi) {
        if (err && errlen > 0)
            snprintf(err, errlen, "%s: expected a real in [%g, %g], got '%s'", opt, lo, hi,
                     s ? s : "");
        return -1;
    }
    *out = v;
    return 0;
}

int arm_cli_int(const char *prog, const char *opt, const char *s, long long lo, long long hi,
                long long *out) {
    char err[256];
    if (arm_cli_int_msg(opt, s, lo, hi, out, err, sizeof err) == 0) return 0;
    fprintf(stderr, "%s: %s\n", prog, err);
    return -1;
}

int arm_cli_real(const char *prog, const char *opt, const char *s, double lo, double hi,
                 double *out) {
    char err[256];
    if (arm_cli_real_msg(opt, s, lo, hi, out, err, sizeof err) == 0) return 0;
    fprintf(stderr, "%s: %s\n", prog, err);
    return -1;
}

/* ---- the option parser ------------------------------------------------------------- */

void arm_cli_init(arm_cli_t *c, const char *prog, int argc, char **argv,
                  const struct option *longopts, const char *shortopts, bool operands) {
    memset(c, 0, sizeof *c);
    c->prog = prog;
    c->argc = argc;
    c->argv = argv;
    c->operands = operands;
    int n = 0;
    for (; longopts && longopts[n].name && n < ARM_CLI_MAX_OPTIONS; n++) c->table[n] = longopts[n];
    c->table[n++] = (struct option){ "help", no_argument, NULL, ARM_CLI_HELP };
    c->table[n] = (struct option){ NULL, 0, NULL, 0 };
    c->n_table = n;
    /* '+': stop at the first operand (none allowed, or they follow the options); without
     * operands the stop is the error. With operands, GNU order (options anywhere). ':':
     * a missing value is reported as ':' and nothing is printed by getopt. */
    snprintf(c->shortopts, sizeof c->shortopts, "%s:h%s", operands ? "" : "+",
             shortopts ? shortopts : "");
    c->first_operand = argc;
    optind = 0; /* a full re-initialisation of glibc's getopt */
    opterr = 0;
}

static void usage_error(const arm_cli_t *c, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void usage_error(const arm_cli_t *c, const char *fmt, ...) {
    va_list ap;
    fprintf(stderr, "%s: ", c->prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, " (try --help)\n");
}

/* The word as written up to any '=' into out (at most 48 characters shown). */
static void option_word(const char *w, char *out, size_t cap) {
    size_t n = strcspn(w, "=");
    if (n > 48) n = 48;
    snprintf(out, cap, "%.*s", (int)n, w);
}

static bool has_long_val(const arm_cli_t *c, int val) {
    for (int k = 0; k < c->n_table; k++)
        if (c->table[k].val == val && c->table[k].flag == NULL) return true;
    return false;
}

int arm_cli_next(arm_cli_t *c) {
    int li = -1;
    c->arg = NULL;
    c->name[0] = '\0';
    if (optind >= 1 && optind > c->argc) return ARM_CLI_END;
    int r = getopt_long(c->argc, c->argv, c->shortopts, c->table, &li);
    if (r == -1) {
        if (optind < c->argc && !c->operands) {
            usage_error(c, "unexpected argument '%s'", c->argv[optind]);
            return ARM_CLI_ERROR;
        }
        c->first_operand = optind;
        return ARM_CLI_END;
    }
    const char *prev = optind >= 1 && optind - 1 < c->argc ? c->argv[optind - 1] : "";
    if (r == '?') {
        if (optopt == 0) {
            option_word(prev, c->name, sizeof c->name);
            usage_error(c, "unknown option '%s'", c->name);
        } else if (!strncmp(prev, "--", 2) && has_long_val(c, optopt)) {
            option_word(prev, c->name, sizeof c->name);
            usage_error(c, "%s: takes no value, got '%s'", c->name,
                        strchr(prev, '=') ? strchr(prev, '=') + 1 : "");
        } else {
            snprintf(c->name, sizeof c->name, "-%c", optopt);
            usage_error(c, "unknown option '%s'", c->name);
        }
        return ARM_CLI_ERROR;
    }
    if (r == ':') {
        if (!strncmp(prev, "--", 2))
            option_word(prev, c->name, sizeof c->name);
        else
            snprintf(c->name, sizeof c->name, "-%c", optopt);
        usage_error(c, "%s: missing value", c->name);
        return ARM_CLI_ERROR;
    }
    if (li >= 0) {
        const struct option *o = &c->table[li];
        /* the word of the option: the one before a separate value, else the last */
        const char *w = prev;
        if (o->has_arg != no_argument && optarg && optarg == prev && optind >= 2)
            w = c->argv[optind - 2];
        option_word(w, c->name, sizeof c->name);
        if (strncmp(w, "--", 2) || strcmp(c->name + 2, o->name)) {
            usage_error(c, "unknown option '%s': options are written in full (--%s)", c->name,
                        o->name);
            return ARM_CLI_ERROR;
        }
    } else {
        snprintf(c->name, sizeof c->name, "-%c", r);
    }
    c->arg = optarg;
    if (r == 'h' && li < 0) return ARM_CLI_HELP;
    return r;
}

int arm_cli_int_arg(const arm_cli_t *c, long long lo, long long hi, long long *out) {
    return arm_cli_int(c->prog, c->name, c->arg, lo, hi, out);
}

int arm_cli_real_arg(const arm_cli_t *c, double lo, double hi, double *out) {
    return arm_cli_real(c->prog, c->name, c->arg, lo, hi, out);
}

int arm_cli_intv_arg(const arm_cli_t *c, int lo, int hi, int *out) {
    long long v = 0;
    if (arm_cli_int(c->prog, c->name, c->arg, lo, hi, &v) != 0) return -1;
    *out = (int)v;
    return 0;
}

int arm_cli_fail(const arm_cli_t *c, const char *fmt, ...) {
    va_list ap;
    fprintf(stderr, "%s: %s: ", c->prog, c->name);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return -1;
}

int arm_cli_operands(const arm_cli_t *c, int *first) {
    if (first) *first = c->first_operand;
    return c->argc - c->first_operand;
}
