/*
 * LD_PRELOAD shim for lcm-logger: every subscription gets an unbounded message queue.
 *
 * Why: LCM queues at most 30 received messages per subscription for the thread that calls
 * lcm_handle and silently drops the rest (lcm_subscription_set_queue_capacity, default 30);
 * lcm-logger has no option to change that. A lockstep mission sends ~45 messages per
 * step within a few milliseconds, so a logger that is not scheduled for a moment on a
 * loaded machine loses messages. scripts/run_mission.sh starts lcm-logger with
 * LD_PRELOAD=build/lib/liblcm_queue_shim.so (built by mk/system.mk) so the log is complete.
 *
 * The shim wraps lcm_subscribe: it calls the real one (dlsym RTLD_NEXT) and sets the new
 * subscription's capacity to 0 (no limit). Nothing else changes.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stddef.h>
#include <lcm/lcm.h>

typedef lcm_subscription_t *(*arm_subscribe_fn)(lcm_t *, const char *, lcm_msg_handler_t, void *);

lcm_subscription_t *lcm_subscribe(lcm_t *lcm, const char *channel, lcm_msg_handler_t handler,
                                  void *userdata) {
    arm_subscribe_fn real = (arm_subscribe_fn)dlsym(RTLD_NEXT, "lcm_subscribe");
    if (!real) return NULL;
    lcm_subscription_t *s = real(lcm, channel, handler, userdata);
    if (s) lcm_subscription_set_queue_capacity(s, 0);
    return s;
}
