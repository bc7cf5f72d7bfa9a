/*
 * core/auth: signing and verifying with libsodium's HMAC-SHA-512-256, the verdicts, the
 * replay window, the first-message age, the key text and the key file's mode checks.
 * The reference tag was computed independently with Python's hmac (HMAC-SHA-512 truncated
 * to 32 bytes, what crypto_auth_hmacsha512256 is):
 *   key = bytes(range(32)), message = b"PLAN\0" + b"hello" + trailer header.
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

#include "core/auth.h"

#define NOW          1800000000000000ULL /* a wall clock, us */
#define PLANNER_ONLY ARM_AUTH_BIT(ARM_AUTH_SENDER_PLANNER)

static arm_auth_key_t key_a(void) {
    arm_auth_key_t k;
    for (int i = 0; i < ARM_AUTH_KEY_BYTES; i++) k.bytes[i] = (uint8_t)i;
    return k;
}

static arm_auth_key_t key_b(void) {
    arm_auth_key_t k = key_a();
    k.bytes[0] ^= 1;
    return k;
}

/* buf <- "hello" signed on channel by a planner signer with key k at clock now. */
static int sign_hello(arm_auth_signer_t *s, const char *channel, uint8_t *buf, size_t cap,
                      uint64_t now) {
    memcpy(buf, "hello", 5);
    return arm_auth_sign(s, channel, buf, 5, cap, now);
}

/* A signer of sender and a verifier (max_age_us) on key_a. */
typedef struct pair {
    arm_auth_key_t k;
    arm_auth_signer_t s;
    arm_auth_verifier_t v;
} pair_t;

static pair_t pair_of(int sender, int64_t max_age_us) {
    pair_t p;
    p.k = key_a();
    assert_int_equal(arm_auth_signer_init(&p.s, &p.k, sender), ARM_OK);
    assert_int_equal(arm_auth_verifier_init(&p.v, &p.k, max_age_us), ARM_OK);
    return p;
}

/* The verdict on msg[0..len) received on PLAN at NOW, only the planner allowed. */
static arm_auth_verdict_t verify_plan(arm_auth_verifier_t *v, const uint8_t *msg, int len) {
    return arm_auth_verify(v, "PLAN", msg, (size_t)len, PLANNER_ONLY, NOW, NULL, NULL);
}

static void test_sign_appends_the_trailer_with_the_python_reference_tag(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_signer_t s;
    assert_int_equal(arm_auth_signer_init(&s, &k, ARM_AUTH_SENDER_PLANNER), ARM_OK);
    uint8_t buf[128];
    int n = sign_hello(&s, "PLAN", buf, sizeof buf, 0x0102030405060708ULL);
    assert_int_equal(n, 5 + ARM_AUTH_TRAILER_BYTES);
    static const uint8_t header[16] = { 'A', 'R', 'M', 'S', 1, 2, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8 };
    assert_memory_equal(buf + 5, header, sizeof header);
    static const uint8_t want[32] = { 0xb7, 0xd2, 0xb8, 0x6e, 0xd0, 0xa6, 0x3a, 0xe0,
                                      0x15, 0x64, 0xb7, 0xde, 0xf4, 0x98, 0x81, 0xe1,
                                      0xfc, 0xd5, 0x62, 0x41, 0xbf, 0x87, 0xa4, 0x1f,
                                      0x49, 0x32, 0xd0, 0xee, 0x55, 0xd3, 0x3e, 0x34 };
    assert_memory_equal(buf + 5 + 16, want, sizeof want);
}

static void test_a_signed_message_verifies_and_gives_the_payload_length(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, ARM_AUTH_DEFAULT_MAX_AGE_US);
    uint8_t buf[128];
    int n = sign_hello(&p.s, "PLAN", buf, sizeof buf, NOW);
    size_t plen = 0;
    int who = 0;
    assert_int_equal(arm_auth_verify(&p.v, "PLAN", buf, (size_t)n, PLANNER_ONLY, NOW, &plen, &who),
                     ARM_AUTH_OK);
    assert_int_equal(plen, 5);
    assert_int_equal(who, ARM_AUTH_SENDER_PLANNER);
    assert_int_equal(p.v.counts[ARM_AUTH_OK], 1);
    assert_int_equal(arm_auth_rejected(&p.v), 0);
}

static void test_an_unsigned_or_short_message_is_missing(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_verifier_t v;
    arm_auth_verifier_init(&v, &k, 0);
    uint8_t buf[100] = { 0 };
    assert_int_equal(arm_auth_verify(&v, "PLAN", buf, sizeof buf, PLANNER_ONLY, NOW, NULL, NULL),
                     ARM_AUTH_MISSING);
    assert_int_equal(arm_auth_verify(&v, "PLAN", buf, 10, PLANNER_ONLY, NOW, NULL, NULL),
                     ARM_AUTH_MISSING);
    assert_int_equal(arm_auth_verify(&v, "PLAN", NULL, 0, PLANNER_ONLY, NOW, NULL, NULL),
                     ARM_AUTH_MISSING);
    assert_int_equal(v.counts[ARM_AUTH_MISSING], 3);
}

static void test_another_key_is_a_bad_mac(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, 0);
    arm_auth_key_t kb = key_b();
    arm_auth_signer_init(&p.s, &kb, ARM_AUTH_SENDER_PLANNER); /* the verifier keeps key_a */
    uint8_t buf[128];
    int n = sign_hello(&p.s, "PLAN", buf, sizeof buf, NOW);
    assert_int_equal(verify_plan(&p.v, buf, n), ARM_AUTH_BAD_MAC);
}

static void test_every_flipped_bit_of_payload_counter_or_tag_is_refused(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, 0);
    uint8_t buf[128], bad[128];
    int n = sign_hello(&p.s, "PLAN", buf, sizeof buf, NOW);
    for (int bit = 0; bit < n * 8; bit++) {
        memcpy(bad, buf, (size_t)n);
        bad[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        arm_auth_verdict_t r = verify_plan(&p.v, bad, n);
        assert_int_not_equal(r, ARM_AUTH_OK);
    }
    /* the original still verifies: no refused message was recorded */
    assert_int_equal(verify_plan(&p.v, buf, n), ARM_AUTH_OK);
}

static void test_the_channel_is_covered(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_ROBOT(1), 0);
    uint8_t buf[128];
    int n = sign_hello(&p.s, "ROBOT_CMD_1", buf, sizeof buf, NOW);
    uint32_t any = 0xffffffffu;
    assert_int_equal(arm_auth_verify(&p.v, "ROBOT_CMD_2", buf, (size_t)n, any, NOW, NULL, NULL),
                     ARM_AUTH_BAD_MAC);
    assert_int_equal(arm_auth_verify(&p.v, "ROBOT_CMD_1", buf, (size_t)n, any, NOW, NULL, NULL),
                     ARM_AUTH_OK);
}

static void test_a_sender_not_allowed_on_the_channel_is_unknown(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_ROBOT(1), 0);
    uint8_t buf[128];
    int n = sign_hello(&p.s, "PLAN", buf, sizeof buf, NOW);
    int who = -2;
    assert_int_equal(arm_auth_verify(&p.v, "PLAN", buf, (size_t)n, PLANNER_ONLY, NOW, NULL, &who),
                     ARM_AUTH_UNKNOWN_SENDER);
    assert_int_equal(who, ARM_AUTH_SENDER_ROBOT(1));
    assert_int_equal(arm_auth_signer_init(&p.s, &p.k, ARM_AUTH_MAX_SENDERS), ARM_ERR_RANGE);
}

static void test_the_same_message_twice_is_a_replay(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, 0);
    uint8_t buf[128];
    int n = sign_hello(&p.s, "PLAN", buf, sizeof buf, NOW);
    assert_int_equal(verify_plan(&p.v, buf, n), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, buf, n), ARM_AUTH_REPLAYED);
    assert_int_equal(p.v.counts[ARM_AUTH_REPLAYED], 1);
}

static void test_the_counter_increases_even_when_the_clock_does_not(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_signer_t s;
    arm_auth_signer_init(&s, &k, ARM_AUTH_SENDER_SIM);
    uint8_t buf[128];
    sign_hello(&s, "TEAM_STATE", buf, sizeof buf, NOW);
    assert_true(s.counter == NOW);
    sign_hello(&s, "TEAM_STATE", buf, sizeof buf, NOW - 5); /* clock stepped back */
    assert_true(s.counter == NOW + 1);
    sign_hello(&s, "TEAM_STATE", buf, sizeof buf, NOW + 100);
    assert_true(s.counter == NOW + 100);
}

/* Messages c1 < c2 < ... signed in order, delivered out of order. */
static void test_reordering_within_the_window_is_accepted_beyond_it_stale(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, 0);
    enum { N = ARM_AUTH_WINDOW + 3 };
    static uint8_t msg[N][64];
    int len[N];
    for (int i = 0; i < N; i++)
        len[i] = sign_hello(&p.s, "PLAN", msg[i], sizeof msg[i], NOW + (uint64_t)i);
    /* message 1 late, after 2: accepted once */
    assert_int_equal(verify_plan(&p.v, msg[0], len[0]), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, msg[2], len[2]), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, msg[1], len[1]), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, msg[1], len[1]), ARM_AUTH_REPLAYED);
    /* fill the window with the later ones: the first three fall out of it */
    for (int i = 3; i < N; i++) assert_int_equal(verify_plan(&p.v, msg[i], len[i]), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, msg[2], len[2]), ARM_AUTH_STALE);
    assert_int_equal(verify_plan(&p.v, msg[3], len[3]), ARM_AUTH_STALE);
    assert_int_equal(verify_plan(&p.v, msg[4], len[4]), ARM_AUTH_REPLAYED);
}

static void test_a_skipped_counter_within_the_window_is_accepted_late(void **state) {
    (void)state;
    pair_t p = pair_of(ARM_AUTH_SENDER_PLANNER, 0);
    uint8_t m1[64], m2[64], m3[64];
    int l1 = sign_hello(&p.s, "PLAN", m1, sizeof m1, NOW);
    int l2 = sign_hello(&p.s, "PLAN", m2, sizeof m2, NOW + 10);
    int l3 = sign_hello(&p.s, "PLAN", m3, sizeof m3, NOW + 20);
    assert_int_equal(verify_plan(&p.v, m1, l1), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, m3, l3), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, m2, l2), ARM_AUTH_OK);
    assert_int_equal(verify_plan(&p.v, m2, l2), ARM_AUTH_REPLAYED);
}

static void test_senders_have_separate_windows(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_signer_t r1, r2;
    arm_auth_verifier_t v;
    arm_auth_signer_init(&r1, &k, ARM_AUTH_SENDER_ROBOT(1));
    arm_auth_signer_init(&r2, &k, ARM_AUTH_SENDER_ROBOT(2));
    arm_auth_verifier_init(&v, &k, 0);
    uint8_t a[64], b[64];
    int la = sign_hello(&r1, "X", a, sizeof a, NOW + 50);
    int lb = sign_hello(&r2, "X", b, sizeof b, NOW); /* lower counter, other sender */
    uint32_t both = ARM_AUTH_BIT(ARM_AUTH_SENDER_ROBOT(1)) | ARM_AUTH_BIT(ARM_AUTH_SENDER_ROBOT(2));
    assert_int_equal(arm_auth_verify(&v, "X", a, (size_t)la, both, NOW, NULL, NULL), ARM_AUTH_OK);
    assert_int_equal(arm_auth_verify(&v, "X", b, (size_t)lb, both, NOW, NULL, NULL), ARM_AUTH_OK);
}

static void test_a_first_message_older_than_max_age_is_stale_unless_offline(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_signer_t s;
    arm_auth_verifier_t live, offline;
    arm_auth_signer_init(&s, &k, ARM_AUTH_SENDER_SIM);
    arm_auth_verifier_init(&live, &k, ARM_AUTH_DEFAULT_MAX_AGE_US);
    arm_auth_verifier_init(&offline, &k, 0);
    uint8_t buf[64];
    int n = sign_hello(&s, "TEAM_STATE", buf, sizeof buf, NOW);
    const uint32_t sim = ARM_AUTH_BIT(ARM_AUTH_SENDER_SIM);
    const uint64_t later = NOW + (uint64_t)ARM_AUTH_DEFAULT_MAX_AGE_US + 1;
    assert_int_equal(arm_auth_verify(&live, "TEAM_STATE", buf, (size_t)n, sim, later, NULL, NULL),
                     ARM_AUTH_STALE);
    assert_int_equal(
        arm_auth_verify(&offline, "TEAM_STATE", buf, (size_t)n, sim, later, NULL, NULL),
        ARM_AUTH_OK);
    /* exactly max_age old: still accepted */
    assert_int_equal(
        arm_auth_verify(&live, "TEAM_STATE", buf, (size_t)n, sim, later - 1, NULL, NULL),
        ARM_AUTH_OK);
}

static void test_sign_needs_room_for_the_trailer(void **state) {
    (void)state;
    arm_auth_key_t k = key_a();
    arm_auth_signer_t s;
    arm_auth_signer_init(&s, &k, ARM_AUTH_SENDER_SIM);
    uint8_t buf[5 + ARM_AUTH_TRAILER_BYTES];
    assert_int_equal(sign_hello(&s, "X", buf, sizeof buf - 1, NOW), ARM_ERR_CAPACITY);
    assert_int_equal(sign_hello(&s, "X", buf, sizeof buf, NOW), (int)sizeof buf);
    assert_int_equal(arm_auth_sign(NULL, "X", buf, 0, sizeof buf, NOW), ARM_ERR_INVALID);
}

static void test_key_hex_accepts_64_digits_and_one_newline(void **state) {
    (void)state;
    const char *hex = "000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F";
    arm_auth_key_t k, want = key_a();
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_auth_key_from_hex(&k, hex, 64, err, sizeof err), ARM_OK);
    assert_memory_equal(k.bytes, want.bytes, ARM_AUTH_KEY_BYTES);
    char line[80];
    snprintf(line, sizeof line, "%s\n", hex);
    assert_int_equal(arm_auth_key_from_hex(&k, line, 65, err, sizeof err), ARM_OK);
    assert_int_equal(arm_auth_key_from_hex(&k, hex, 63, err, sizeof err), ARM_ERR_PARSE);
    assert_non_null(strstr(err, "64 hex digits"));
    snprintf(line, sizeof line, "%s", hex);
    line[10] = 'g';
    assert_int_equal(arm_auth_key_from_hex(&k, line, 64, err, sizeof err), ARM_ERR_PARSE);
    assert_non_null(strstr(err, "character 11"));
}

static void write_key_file(const char *path, mode_t mode) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\n", f);
    fclose(f);
    assert_int_equal(chmod(path, mode), 0);
}

static void test_key_file_mode_0600_loads_0644_is_refused_with_the_chmod(void **state) {
    (void)state;
    char path[] = "/tmp/arm_test_auth_keyXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    arm_auth_key_t k, want = key_a();
    char err[ARM_ERRMSG_LEN];
    write_key_file(path, 0600);
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_OK);
    assert_memory_equal(k.bytes, want.bytes, ARM_AUTH_KEY_BYTES);
    write_key_file(path, 0400);
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_OK);
    write_key_file(path, 0644);
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_ERR_INVALID);
    assert_non_null(strstr(err, "mode 0644"));
    assert_non_null(strstr(err, "chmod 600"));
    write_key_file(path, 0620);
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_ERR_INVALID);
    unlink(path);
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_ERR_IO);
    assert_non_null(strstr(err, "cannot open"));
    assert_int_equal(arm_auth_key_load(&k, "/tmp", err, sizeof err), ARM_ERR_INVALID);
}

static void test_key_file_with_bad_content_names_the_file(void **state) {
    (void)state;
    char path[] = "/tmp/arm_test_auth_keyXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "abc\n", 4), 4);
    close(fd);
    chmod(path, 0600);
    arm_auth_key_t k;
    char err[ARM_ERRMSG_LEN];
    assert_int_equal(arm_auth_key_load(&k, path, err, sizeof err), ARM_ERR_PARSE);
    assert_non_null(strstr(err, path));
    assert_non_null(strstr(err, "64 hex digits"));
    unlink(path);
}

static void test_each_channel_has_its_one_sender(void **state) {
    (void)state;
    assert_int_equal(arm_auth_channel_sender("TEAM_STATE"), ARM_AUTH_SENDER_SIM);
    assert_int_equal(arm_auth_channel_sender("ROBOT_STATE_3"), ARM_AUTH_SENDER_SIM);
    assert_int_equal(arm_auth_channel_sender("MISSION_SUMMARY"), ARM_AUTH_SENDER_SIM);
    assert_int_equal(arm_auth_channel_sender("PLAN"), ARM_AUTH_SENDER_PLANNER);
    assert_int_equal(arm_auth_channel_sender("ROBOT_CMD_9"), ARM_AUTH_SENDER_ROBOT(9));
    assert_int_equal(arm_auth_channel_sender("ROBOT_CMD_10"), -1);
    assert_int_equal(arm_auth_channel_sender("PLANX"), -1);
    assert_int_equal(arm_auth_channel_sender(NULL), -1);
}

static void test_verdict_names(void **state) {
    (void)state;
    assert_string_equal(arm_auth_verdict_name(ARM_AUTH_BAD_MAC), "bad_mac");
    assert_string_equal(arm_auth_verdict_name(ARM_AUTH_STALE), "stale");
    assert_string_equal(arm_auth_verdict_name(99), "?");
}

int main(void) {
    if (arm_auth_init() != ARM_OK) return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sign_appends_the_trailer_with_the_python_reference_tag),
        cmocka_unit_test(test_a_signed_message_verifies_and_gives_the_payload_length),
        cmocka_unit_test(test_an_unsigned_or_short_message_is_missing),
        cmocka_unit_test(test_another_key_is_a_bad_mac),
        cmocka_unit_test(test_every_flipped_bit_of_payload_counter_or_tag_is_refused),
        cmocka_unit_test(test_the_channel_is_covered),
        cmocka_unit_test(test_a_sender_not_allowed_on_the_channel_is_unknown),
        cmocka_unit_test(test_the_same_message_twice_is_a_replay),
        cmocka_unit_test(test_the_counter_increases_even_when_the_clock_does_not),
        cmocka_unit_test(test_reordering_within_the_window_is_accepted_beyond_it_stale),
        cmocka_unit_test(test_a_skipped_counter_within_the_window_is_accepted_late),
        cmocka_unit_test(test_senders_have_separate_windows),
        cmocka_unit_test(test_a_first_message_older_than_max_age_is_stale_unless_offline),
        cmocka_unit_test(test_sign_needs_room_for_the_trailer),
        cmocka_unit_test(test_key_hex_accepts_64_digits_and_one_newline),
        cmocka_unit_test(test_key_file_mode_0600_loads_0644_is_refused_with_the_chmod),
        cmocka_unit_test(test_key_file_with_bad_content_names_the_file),
        cmocka_unit_test(test_each_channel_has_its_one_sender),
        cmocka_unit_test(test_verdict_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
