/* msg/msg_echo: own messages recognised, others not, the ring forgets the oldest. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "msg/msg_echo.h"

static void test_own_and_foreign(void **state) {
    (void)state;
    static arm_msg_echo_t e;
    arm_msg_echo_reset(&e);
    const char a[] = "PLAN step 3 counter 17", b[] = "PLAN step 3 counter 18";
    assert_false(arm_msg_echo_is_own(&e, a, sizeof a));
    arm_msg_echo_note(&e, a, sizeof a);
    assert_true(arm_msg_echo_is_own(&e, a, sizeof a));
    assert_false(arm_msg_echo_is_own(&e, b, sizeof b));     /* one byte differs */
    assert_false(arm_msg_echo_is_own(&e, a, sizeof a - 1)); /* a prefix */
}

static void test_ring_forgets_the_oldest(void **state) {
    (void)state;
    static arm_msg_echo_t e;
    arm_msg_echo_reset(&e);
    uint32_t k;
    for (k = 0; k < ARM_MSG_ECHO_N + 10; k++) arm_msg_echo_note(&e, &k, sizeof k);
    for (k = 0; k < 10; k++) assert_false(arm_msg_echo_is_own(&e, &k, sizeof k));
    for (k = 10; k < ARM_MSG_ECHO_N + 10; k++) assert_true(arm_msg_echo_is_own(&e, &k, sizeof k));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_own_and_foreign),
        cmocka_unit_test(test_ring_forgets_the_oldest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
