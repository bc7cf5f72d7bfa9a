/* firmware/pil_wire: CONFIG and STATS payloads round-trip; wrong sizes are refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "firmware/pil_wire.h"

static void test_config_round_trip(void **st) {
    (void)st;
    arm_ctrl_settings_t s, t;
    arm_ctrl_default_settings(&s);
    s.a_max_mps2 = 3.25;
    s.watchdog_us = 1234567;
    s.cmd_period_s = 0.05;
    uint8_t b[ARM_PIL_CONFIG_BYTES];
    assert_int_equal(arm_pil_config_encode(b, sizeof b, 4, &s), ARM_PIL_CONFIG_BYTES);
    int id = 0;
    assert_int_equal(arm_pil_config_decode(b, sizeof b, &id, &t), ARM_PIL_CONFIG_BYTES);
    assert_int_equal(id, 4);
    assert_memory_equal(&s, &t, sizeof s);
    assert_int_equal(arm_pil_config_decode(b, sizeof b - 1, &id, &t), -1);
    assert_int_equal(arm_pil_config_encode(b, sizeof b - 1, 4, &s), -1);
}

static void test_stats_round_trip_and_names(void **st) {
    (void)st;
    int64_t v[ARM_PIL_STATS_N], w[ARM_PIL_STATS_N];
    for (int i = 0; i < ARM_PIL_STATS_N; i++) v[i] = (int64_t)i * 1000003 - 7;
    uint8_t b[ARM_PIL_STATS_BYTES];
    assert_int_equal(arm_pil_stats_encode(b, sizeof b, v), ARM_PIL_STATS_BYTES);
    assert_int_equal(arm_pil_stats_decode(b, sizeof b, w), ARM_PIL_STATS_BYTES);
    assert_memory_equal(v, w, sizeof v);
    for (int i = 0; i < ARM_PIL_STATS_N; i++) assert_non_null(arm_pil_stat_name(i));
    assert_null(arm_pil_stat_name(ARM_PIL_STATS_N));
    assert_string_equal(arm_pil_stat_name(ARM_PIL_ST_CONFIGS), "configs");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_round_trip),
        cmocka_unit_test(test_stats_round_trip_and_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
