/* core/cli: strict command-line values, the whole string and the range. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "core/cli.h"

static void test_int_whole_string_in_range(void **state) {
    (void)state;
    char err[128];
    long long v = -7;
    assert_int_equal(arm_cli_int_msg("--robots", "2", 1, 9, &v, err, sizeof err), 0);
    assert_int_equal(v, 2);
    const char *bad[] = { "", "abc", "2x", " 2", "0", "10", "-1", "+", "99999999999999999999",
                          "1e3", "0x2" };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        v = -7;
        assert_int_equal(arm_cli_int_msg("--robots", bad[k], 1, 9, &v, err, sizeof err), -1);
        assert_int_equal(v, -7); /* untouched */
        assert_non_null(strstr(err, "--robots: expected an integer in 1..9, got '"));
    }
    assert_int_equal(arm_cli_int_msg("--seed", "9223372036854775807", 0, INT64_MAX, &v, err,
                                     sizeof err), 0);
    assert_true(v == INT64_MAX);
    assert_int_equal(arm_cli_int_msg("--x", NULL, 0, 1, &v, err, sizeof err), -1);
}

static void test_real_finite_in_range(void **state) {
    (void)state;
    char err[128];
    double v = -7;
    assert_int_equal(arm_cli_real_msg("--p", "0.25", 0, 1, &v, err, sizeof err), 0);
    assert_true(v == 0.25);
    const char *bad[] = { "", "nan", "inf", "1e400", "0.5x", "1.01", "-0.1", " 0.5" };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        v = -7;
        assert_int_equal(arm_cli_real_msg("--p", bad[k], 0, 1, &v, err, sizeof err), -1);
        assert_true(v == -7);
        assert_non_null(strstr(err, "--p: expected a real in [0, 1], got '"));
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_int_whole_string_in_range),
        cmocka_unit_test(test_real_finite_in_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
