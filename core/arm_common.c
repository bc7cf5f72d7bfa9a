/*
 * ARMCHAIR shared core: error messages (table in arm_err_t order).
 */
#include "core/arm_common.h"

#include <stdarg.h>
#include <stdio.h>

/* Index = -code; one entry per arm_err_t from ARM_OK to the one before ARM_ERR_LAST. */
static const char *const arm_err_messages[] = {
    "ok",                                       /* ARM_OK */
    "input/output error",                       /* ARM_ERR_IO */
    "malformed text input",                     /* ARM_ERR_PARSE */
    "invalid input or argument",                /* ARM_ERR_INVALID */
    "value out of range",                       /* ARM_ERR_RANGE */
    "fixed capacity exceeded",                  /* ARM_ERR_CAPACITY */
    "bad binary file format",                   /* ARM_ERR_FORMAT */
    "unsupported file version",                 /* ARM_ERR_VERSION */
    "checksum mismatch",                        /* ARM_ERR_CHECKSUM */
    "file belongs to another scenario or kind", /* ARM_ERR_MISMATCH */
    "out of memory",                            /* ARM_ERR_NOMEM */
    "call not valid in this state",             /* ARM_ERR_STATE */
};

_Static_assert(sizeof arm_err_messages / sizeof arm_err_messages[0] == (size_t)-ARM_ERR_LAST,
               "arm_err_messages must have one entry per arm_err_t");

const char *arm_strerror(int err) {
    if (err > 0 || err <= ARM_ERR_LAST) return "unknown error";
    return arm_err_messages[-err];
}

int arm_errf(char *err, size_t errlen, int rc, const char *name, const char *fmt, ...) {
    va_list ap;
    int n;

    if (err == NULL || errlen == 0) return rc;
    n = snprintf(err, errlen, "%s: ", name ? name : "?");
    if (n < 0 || (size_t)n >= errlen) return rc;
    va_start(ap, fmt);
    vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
    va_end(ap);
    return rc;
}
