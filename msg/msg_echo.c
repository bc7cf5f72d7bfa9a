/* A process's own messages coming back (see msg_echo.h). */
#include "msg/msg_echo.h"

#include <string.h>

static uint64_t fnv1a64(const void *data, size_t len) {
    const uint8_t *p = data;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < len; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

void arm_msg_echo_reset(arm_msg_echo_t *e) {
    memset(e, 0, sizeof *e);
}

void arm_msg_echo_note(arm_msg_echo_t *e, const void *data, size_t len) {
    e->hash[e->next] = fnv1a64(data, len);
    e->len[e->next] = (uint32_t)len;
    e->next = (e->next + 1) % ARM_MSG_ECHO_N;
    if (e->n < ARM_MSG_ECHO_N) e->n++;
}

bool arm_msg_echo_is_own(const arm_msg_echo_t *e, const void *data, size_t len) {
    const uint64_t h = fnv1a64(data, len);
    for (int k = 0; k < e->n; k++)
        if (e->hash[k] == h && e->len[k] == (uint32_t)len) return true;
    return false;
}
