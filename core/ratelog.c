/* Rate-limited log (see ratelog.h). */
#include "core/ratelog.h"

#include <stdarg.h>
#include <time.h>

int64_t arm_ratelog_now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

void arm_ratelog(arm_ratelog_t *r, const char *fmt, ...) {
    if (!r || !r->f) return;
    const int64_t t = arm_ratelog_now_ms();
    if (r->last_ms != 0 && t - r->last_ms < ARM_RATELOG_INTERVAL_MS) {
        r->suppressed++;
        return;
    }
    char line[ARM_RATELOG_LINE_LEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    if (r->suppressed > 0)
        fprintf(r->f, "%s: %s (%lld similar lines suppressed)\n", r->who, line,
                (long long)r->suppressed);
    else
        fprintf(r->f, "%s: %s\n", r->who, line);
    fflush(r->f);
    r->last_ms = t;
    r->suppressed = 0;
}
