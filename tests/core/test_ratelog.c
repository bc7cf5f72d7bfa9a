/* core/ratelog: one line per interval, the rest counted and said with the next line. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "core/ratelog.h"

static void test_one_line_then_the_rest_counted(void **state) {
    (void)state;
    char *text = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&text, &len);
    assert_non_null(mem);
    arm_ratelog_t log = { mem, "t", 0, 0 };
    for (int i = 0; i < 5; i++) arm_ratelog(&log, "line %d", i);
    fflush(mem);
    assert_string_equal(text, "t: line 0\n");
    assert_int_equal(log.suppressed, 4);
    /* the interval over: the next line says how many were kept back */
    log.last_ms -= ARM_RATELOG_INTERVAL_MS;
    arm_ratelog(&log, "line %d", 5);
    fflush(mem);
    assert_string_equal(text, "t: line 0\nt: line 5 (4 similar lines suppressed)\n");
    assert_int_equal(log.suppressed, 0);
    fclose(mem);
    free(text);
}

static void test_silent_without_a_file(void **state) {
    (void)state;
    arm_ratelog_t log = { NULL, "t", 0, 0 };
    arm_ratelog(&log, "x");
    arm_ratelog(NULL, "x");
    assert_int_equal(log.last_ms, 0);
    assert_int_equal(log.suppressed, 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_line_then_the_rest_counted),
        cmocka_unit_test(test_silent_without_a_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
