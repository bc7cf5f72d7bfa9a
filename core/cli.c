/* Strict command-line values (see cli.h). */
#include "core/cli.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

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

int arm_cli_real_msg(const char *opt, const char *s, double lo, double hi, double *out,
                     char *err, size_t errlen) {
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
    if (arm_cli_int_msg(opt, s, lo, hi, out, err, sizeof err) == 0)
        return 0;
    fprintf(stderr, "%s: %s\n", prog, err);
    return -1;
}

int arm_cli_real(const char *prog, const char *opt, const char *s, double lo, double hi,
                 double *out) {
    char err[256];
    if (arm_cli_real_msg(opt, s, lo, hi, out, err, sizeof err) == 0)
        return 0;
    fprintf(stderr, "%s: %s\n", prog, err);
    return -1;
}
