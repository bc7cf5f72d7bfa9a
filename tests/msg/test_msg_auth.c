/*
 * msg/msg_auth: the options, the three modes, the receive and send steps with a real key
 * file, the counters and their JSON.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/cli.h"
#include "msg/msg_auth.h"

static char g_key_path[64];

static int make_key(void **state) {
    (void)state;
    snprintf(g_key_path, sizeof g_key_path, "/tmp/arm_test_msg_auth_XXXXXX");
    int fd = mkstemp(g_key_path);
    if (fd < 0) return -1;
    const char *hex = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n";
    ssize_t n = write(fd, hex, strlen(hex));
    close(fd);
    return n == (ssize_t)strlen(hex) && chmod(g_key_path, 0600) == 0 ? 0 : -1;
}

static int drop_key(void **state) {
    (void)state;
    unlink(g_key_path);
    return 0;
}

static void signed_endpoint(arm_msg_auth_t *a, int sender, bool replay) {
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    s.key_path = g_key_path;
    s.replay = replay;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_msg_auth_init(a, &s, sender, err, sizeof err), ARM_OK);
}

static void test_neither_key_nor_insecure_is_a_usage_error(void **state) {
    (void)state;
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_msg_auth_validate_settings(&s, err, sizeof err), ARM_ERR_INVALID);
    assert_non_null(strstr(err, "--key FILE is required"));
    s.insecure = true;
    assert_int_equal(arm_msg_auth_validate_settings(&s, err, sizeof err), ARM_OK);
    s.key_path = "k";
    assert_int_equal(arm_msg_auth_validate_settings(&s, err, sizeof err), ARM_ERR_INVALID);
    assert_non_null(strstr(err, "exclude"));
    s.insecure = false;
    s.key_path = NULL;
    s.replay = true;
    assert_int_equal(arm_msg_auth_validate_settings(&s, err, sizeof err), ARM_ERR_INVALID);
}

static void test_cli_options_take_key_insecure_and_replay_only(void **state) {
    (void)state;
    /* through the shared parser, as every program reads them */
    static const struct option opts[] = { ARM_MSG_AUTH_CLI_OPTIONS,
                                          ARM_MSG_AUTH_CLI_REPLAY,
                                          { "other", no_argument, NULL, 300 },
                                          { NULL, 0, NULL, 0 } };
    char *argv[] = { "prog", "--key", "k.key", "--insecure", "--replay", "--other", NULL };
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    arm_cli_t c;
    arm_cli_init(&c, "prog", 6, argv, opts, "", false);
    int taken = 0, others = 0, id;
    while ((id = arm_cli_next(&c)) != ARM_CLI_END) {
        assert_true(id > 0);
        if (arm_msg_auth_cli_option(&s, id, c.arg))
            taken++;
        else
            others++;
    }
    assert_int_equal(taken, 3);
    assert_int_equal(others, 1);
    assert_string_equal(s.key_path, "k.key");
    assert_true(s.insecure);
    assert_true(s.replay);
    char *tail[] = { "prog", "--key", NULL }; /* no value: a usage error, nothing taken */
    arm_msg_auth_default_settings(&s);
    arm_cli_init(&c, "prog", 2, tail, opts, "", false);
    assert_int_equal(arm_cli_next(&c), ARM_CLI_ERROR);
    assert_null(s.key_path);
}

static void test_a_key_file_others_can_read_stops_init(void **state) {
    (void)state;
    assert_int_equal(chmod(g_key_path, 0644), 0);
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    s.key_path = g_key_path;
    arm_msg_auth_t a;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_msg_auth_init(&a, &s, ARM_AUTH_SENDER_SIM, err, sizeof err),
                     ARM_ERR_INVALID);
    assert_non_null(strstr(err, "chmod 600"));
    assert_int_equal(chmod(g_key_path, 0600), 0);
}

static void test_signed_planner_to_signed_firmware_is_accepted_once(void **state) {
    (void)state;
    static arm_msg_auth_t planner, firmware;
    signed_endpoint(&planner, ARM_AUTH_SENDER_PLANNER, false);
    signed_endpoint(&firmware, ARM_AUTH_SENDER_ROBOT(1), false);
    uint8_t buf[256] = "a plan";
    int n = arm_msg_auth_seal(&planner, "PLAN", buf, 6, sizeof buf);
    assert_int_equal(n, 6 + ARM_AUTH_TRAILER_BYTES);
    size_t plen = 0;
    assert_int_equal(arm_msg_auth_recv(&firmware, "PLAN", buf, (size_t)n, &plen, NULL),
                     ARM_AUTH_OK);
    assert_int_equal(plen, 6);
    assert_int_equal(arm_msg_auth_recv(&firmware, "PLAN", buf, (size_t)n, &plen, NULL),
                     ARM_AUTH_REPLAYED);
    /* a repeat is sealed again: a new counter, accepted */
    n = arm_msg_auth_seal(&planner, "PLAN", buf, 6, sizeof buf);
    assert_int_equal(arm_msg_auth_recv(&firmware, "PLAN", buf, (size_t)n, &plen, NULL),
                     ARM_AUTH_OK);
    /* the firmware's own id on PLAN: not the channel's sender */
    n = arm_msg_auth_seal(&firmware, "PLAN", buf, 6, sizeof buf);
    assert_int_equal(arm_msg_auth_recv(&planner, "PLAN", buf, (size_t)n, &plen, NULL),
                     ARM_AUTH_UNKNOWN_SENDER);
    assert_int_equal(arm_msg_auth_rejected(&firmware), 1);
    assert_int_equal(firmware.verifier.counts[ARM_AUTH_OK], 2);
}

static void test_unsigned_messages_are_missing_when_signed(void **state) {
    (void)state;
    static arm_msg_auth_t sim;
    signed_endpoint(&sim, ARM_AUTH_SENDER_SIM, false);
    uint8_t buf[100] = { 0 };
    assert_int_equal(arm_msg_auth_recv(&sim, "ROBOT_CMD_1", buf, sizeof buf, NULL, NULL),
                     ARM_AUTH_MISSING);
    assert_int_equal(sim.verifier.counts[ARM_AUTH_MISSING], 1);
}

static void test_replay_mode_verifies_but_signs_nothing(void **state) {
    (void)state;
    static arm_msg_auth_t sim, replayer, firmware;
    signed_endpoint(&sim, ARM_AUTH_SENDER_SIM, false);
    signed_endpoint(&replayer, ARM_AUTH_SENDER_PLANNER, true);
    signed_endpoint(&firmware, ARM_AUTH_SENDER_ROBOT(1), false);
    assert_string_equal(arm_msg_auth_mode_name(&replayer), "replay");
    uint8_t ts[128] = "state";
    int n = arm_msg_auth_seal(&sim, "TEAM_STATE", ts, 5, sizeof ts);
    size_t plen = 0;
    assert_int_equal(arm_msg_auth_recv(&replayer, "TEAM_STATE", ts, (size_t)n, &plen, NULL),
                     ARM_AUTH_OK);
    uint8_t plan[128] = "plan";
    n = arm_msg_auth_seal(&replayer, "PLAN", plan, 4, sizeof plan);
    assert_int_equal(n, 4); /* unsigned */
    assert_int_equal(arm_msg_auth_recv(&firmware, "PLAN", plan, (size_t)n, NULL, NULL),
                     ARM_AUTH_MISSING); /* so no robot acts on it */
}

static void test_insecure_takes_everything_unchecked_and_says_so(void **state) {
    (void)state;
    arm_msg_auth_settings_t s;
    arm_msg_auth_default_settings(&s);
    s.insecure = true;
    static arm_msg_auth_t a;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_msg_auth_init(&a, &s, ARM_AUTH_SENDER_SIM, err, sizeof err), ARM_OK);
    uint8_t buf[10] = { 1, 2, 3 };
    size_t plen = 0;
    assert_int_equal(arm_msg_auth_recv(&a, "PLAN", buf, sizeof buf, &plen, NULL), ARM_AUTH_OK);
    assert_int_equal(plen, sizeof buf);
    assert_int_equal(arm_msg_auth_seal(&a, "TEAM_STATE", buf, 3, sizeof buf), 3);
    char json[ARM_ERRMSG_LEN];
    arm_msg_auth_json(&a, json, sizeof json);
    assert_non_null(strstr(json, "\"mode\": \"insecure\""));
    assert_non_null(strstr(json, "\"unchecked\": 1"));
    char line[ARM_ERRMSG_LEN];
    arm_msg_auth_format(&a, line, sizeof line);
    assert_non_null(strstr(line, "insecure"));
}

static void test_json_and_line_count_each_reason(void **state) {
    (void)state;
    static arm_msg_auth_t sim;
    signed_endpoint(&sim, ARM_AUTH_SENDER_SIM, false);
    uint8_t buf[64] = { 0 };
    arm_msg_auth_recv(&sim, "PLAN", buf, sizeof buf, NULL, NULL);
    arm_msg_auth_recv(&sim, "PLAN", buf, 3, NULL, NULL);
    char json[ARM_ERRMSG_LEN], line[ARM_ERRMSG_LEN];
    arm_msg_auth_json(&sim, json, sizeof json);
    assert_non_null(strstr(json, "\"mode\": \"signed\""));
    assert_non_null(strstr(json, "\"missing\": 2"));
    assert_non_null(strstr(json, "\"bad_mac\": 0"));
    arm_msg_auth_format(&sim, line, sizeof line);
    assert_non_null(strstr(line, "auth signed: accepted 0, refused missing 2"));
}

static void test_seal_needs_room_for_the_trailer(void **state) {
    (void)state;
    static arm_msg_auth_t sim;
    signed_endpoint(&sim, ARM_AUTH_SENDER_SIM, false);
    uint8_t buf[20];
    assert_int_equal(arm_msg_auth_seal(&sim, "TEAM_STATE", buf, 10, sizeof buf), ARM_ERR_CAPACITY);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_neither_key_nor_insecure_is_a_usage_error),
        cmocka_unit_test(test_cli_options_take_key_insecure_and_replay_only),
        cmocka_unit_test(test_a_key_file_others_can_read_stops_init),
        cmocka_unit_test(test_signed_planner_to_signed_firmware_is_accepted_once),
        cmocka_unit_test(test_unsigned_messages_are_missing_when_signed),
        cmocka_unit_test(test_replay_mode_verifies_but_signs_nothing),
        cmocka_unit_test(test_insecure_takes_everything_unchecked_and_says_so),
        cmocka_unit_test(test_json_and_line_count_each_reason),
        cmocka_unit_test(test_seal_needs_room_for_the_trailer),
    };
    return cmocka_run_group_tests(tests, make_key, drop_key);
}
