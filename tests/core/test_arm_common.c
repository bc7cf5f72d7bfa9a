/*
 * Shared core helpers (core/arm_common.c, core/arm_common.h): error messages and cells.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "core/arm_common.h"

static void test_strerror_has_a_distinct_message_per_code(void **state) {
    int a, b;

    (void)state;
    assert_string_equal(arm_strerror(ARM_OK), "ok");
    assert_string_equal(arm_strerror(ARM_ERR_CHECKSUM), "checksum mismatch");
    for (a = ARM_OK; a > ARM_ERR_LAST; a--) {
        assert_string_not_equal(arm_strerror(a), "unknown error");
        for (b = a - 1; b > ARM_ERR_LAST; b--)
            assert_string_not_equal(arm_strerror(a), arm_strerror(b));
    }
}

static void test_strerror_outside_the_enum_is_unknown(void **state) {
    (void)state;
    assert_string_equal(arm_strerror(ARM_ERR_LAST), "unknown error");
    assert_string_equal(arm_strerror(1), "unknown error");
    assert_string_equal(arm_strerror(-1000), "unknown error");
}

static void test_errf_names_the_input_and_returns_rc(void **state) {
    (void)state;
    char err[32];
    assert_int_equal(arm_errf(err, sizeof err, ARM_ERR_FORMAT, "a.tbl", "bad magic %d", 7),
                     ARM_ERR_FORMAT);
    assert_string_equal(err, "a.tbl: bad magic 7");
    /* cut to fit, always terminated */
    assert_int_equal(arm_errf(err, 8, ARM_ERR_IO, "long-name.net", "x"), ARM_ERR_IO);
    assert_string_equal(err, "long-na");
    assert_int_equal(arm_errf(err, 12, ARM_ERR_IO, "a.net", "%s", "0123456789"), ARM_ERR_IO);
    assert_string_equal(err, "a.net: 0123");
    /* no buffer: only the code */
    assert_int_equal(arm_errf(NULL, 0, ARM_ERR_RANGE, "x", "y"), ARM_ERR_RANGE);
}

static void test_cell_index_round_trips(void **state) {
    int i;

    (void)state;
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index(i);

        assert_true(arm_cell_in_grid(a));
        assert_int_equal(arm_cell_index(a), i);
    }
    assert_int_equal(arm_cell_index((arm_cell_t){ 3, 2 }), 17);
    assert_false(arm_cell_in_grid((arm_cell_t){ 7, 0 }));
    assert_false(arm_cell_in_grid((arm_cell_t){ 0, -1 }));
    assert_true(arm_cell_x_m((arm_cell_t){ 3, 2 }) == 3.5);
    assert_true(arm_cell_y_m((arm_cell_t){ 3, 2 }) == 2.5);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror_has_a_distinct_message_per_code),
        cmocka_unit_test(test_strerror_outside_the_enum_is_unknown),
        cmocka_unit_test(test_errf_names_the_input_and_returns_rc),
        cmocka_unit_test(test_cell_index_round_trips),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
