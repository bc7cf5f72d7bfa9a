/*
 * Policy tables (core/policy_table.c) against docs/FORMATS.md "Policy tables". The tests
 * write their own tables (build_table) for the shipped scenarios, then break them one way
 * at a time. Run from the repository root.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/policy_table.h"
#include "core/rng.h"
#include "core/scenario.h"

#define HDR        ARM_TABLE_HEADER_BYTES
#define ROW_BYTES  (ARM_N_ACTIONS * 4)
#define MASK_BYTES (ARM_N_CELLS * ROW_BYTES)

typedef struct fixture {
    arm_scenario_t env1, env2;
    uint8_t *buf; /* a valid env1 table, kind airl */
    size_t len;
    char dir[64]; /* temporary folder for file tests */
} fixture_t;

static void put_u32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void put_f32(uint8_t *p, float f) {
    uint32_t u;

    memcpy(&u, &f, sizeof u);
    put_u32(p, u);
}

static size_t table_size(int n_targets) {
    return HDR + ((size_t)1 << n_targets) * MASK_BYTES + 4;
}

static void fix_crc(uint8_t *buf, size_t len) {
    put_u32(buf + len - 4, arm_crc32(buf, len - 4));
}

/* Probability of action a in (mask, cell): a row that depends on both, with the most
 * likely action (mask + cell) % 5 at 0.6 and the others at 0.1. */
static float row_prob(uint32_t mask, int cell, int a) {
    return a == (int)((mask + (uint32_t)cell) % ARM_N_ACTIONS) ? 0.6f : 0.1f;
}

/* A valid table for s, of the given kind, in a malloc'd buffer of table_size(n_t) bytes. */
static uint8_t *build_table(const arm_scenario_t *s, int kind, size_t *len) {
    size_t n = table_size(s->n_targets);
    uint8_t *b = calloc(1, n);
    uint64_t h = arm_scenario_layout_hash(s);
    uint32_t m;
    int i, a;

    assert_non_null(b);
    memcpy(b, "ARMTBL\0\0", 8);
    put_u32(b + 8, ARM_TABLE_VERSION);
    put_u32(b + 12, (uint32_t)kind);
    put_u32(b + 16, ARM_GRID);
    put_u32(b + 20, ARM_GRID);
    put_u32(b + 24, ARM_N_ACTIONS);
    put_u32(b + 28, (uint32_t)s->n_targets);
    put_u32(b + 32, (uint32_t)h);
    put_u32(b + 36, (uint32_t)(h >> 32));
    for (i = 0; i < ARM_N_CELLS; i++) b[40 + i] = s->obstacle[i / ARM_GRID][i % ARM_GRID];
    b[89] = (uint8_t)s->terminal.c;
    b[90] = (uint8_t)s->terminal.r;
    memset(b + 91, 0xFF, 3 * ARM_MAX_TARGETS);
    for (i = 0; i < s->n_targets; i++) {
        b[91 + 3 * i] = (uint8_t)s->targets[i].type;
        b[92 + 3 * i] = (uint8_t)s->targets[i].cell.c;
        b[93 + 3 * i] = (uint8_t)s->targets[i].cell.r;
    }
    snprintf((char *)b + 115, 64, "%s", s->name);
    snprintf((char *)b + 179, 64, "test_policy_table.c");
    for (m = 0; m < (1u << s->n_targets); m++)
        for (i = 0; i < ARM_N_CELLS; i++)
            for (a = 0; a < ARM_N_ACTIONS; a++)
                put_f32(b + HDR + m * MASK_BYTES + (size_t)i * ROW_BYTES + 4u * (size_t)a,
                        row_prob(m, i, a));
    fix_crc(b, n);
    *len = n;
    return b;
}

static uint8_t *prob_at(uint8_t *buf, uint32_t mask, int cell, int a) {
    return buf + HDR + mask * MASK_BYTES + (size_t)cell * ROW_BYTES + 4u * (size_t)a;
}

static int setup(void **state) {
    fixture_t *f = calloc(1, sizeof *f);
    char err[ARM_ERRMSG_LEN];

    assert_non_null(f);
    assert_int_equal(arm_scenario_load(&f->env1, "scenarios/env1_sparse.scn", err, sizeof err),
                     ARM_OK);
    assert_int_equal(arm_scenario_load(&f->env2, "scenarios/env2_grouped.scn", err, sizeof err),
                     ARM_OK);
    f->buf = build_table(&f->env1, ARM_POLICY_AIRL, &f->len);
    snprintf(f->dir, sizeof f->dir, "/tmp/arm_tbl_XXXXXX");
    assert_non_null(mkdtemp(f->dir));
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture_t *f = *state;
    char path[128];

    snprintf(path, sizeof path, "%s/t.tbl", f->dir);
    unlink(path);
    rmdir(f->dir);
    free(f->buf);
    free(f);
    return 0;
}

static const char *write_file(fixture_t *f, const uint8_t *buf, size_t len) {
    static char path[128];
    FILE *fp;

    snprintf(path, sizeof path, "%s/t.tbl", f->dir);
    fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(buf, 1, len, fp), len);
    fclose(fp);
    return path;
}

/* Parse buf as "t.tbl" expecting rc and a message "t.tbl: ...sub..."; frees nothing. */
static void expect_reject(const fixture_t *f, const uint8_t *buf, size_t len, int kind, int rc,
                          const char *sub) {
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];

    assert_int_equal(arm_policy_table_parse(&t, buf, len, "t.tbl", &f->env1, kind, err, sizeof err),
                     rc);
    assert_null(t.probs);
    if (strncmp(err, "t.tbl: ", 7) != 0 || strstr(err, sub) == NULL)
        fail_msg("got \"%s\", expected \"t.tbl: ...%s...\"", err, sub);
    arm_policy_table_destroy(&t);
}

static void test_valid_table_loads_from_file_with_its_header(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    const char *path = write_file(f, f->buf, f->len);

    assert_int_equal(arm_policy_table_load(&t, path, &f->env1, ARM_POLICY_AIRL, err, sizeof err),
                     ARM_OK);
    assert_int_equal(t.version, 1);
    assert_int_equal(t.kind, ARM_POLICY_AIRL);
    assert_int_equal(t.n_targets, 4);
    assert_true(t.layout_hash == arm_scenario_layout_hash(&f->env1));
    assert_string_equal(t.scenario_name, "env1_sparse");
    assert_string_equal(t.source, "test_policy_table.c");
    arm_policy_table_destroy(&t);
    assert_null(t.probs);
}

static void test_lookup_returns_the_row_of_mask_and_cell(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    const float *p;
    int a;

    assert_int_equal(
        arm_policy_table_parse(&t, f->buf, f->len, "t.tbl", &f->env1, -1, err, sizeof err), ARM_OK);
    p = arm_policy_table_lookup(&t, (arm_cell_t){ 3, 2 }, 0xB); /* cell 17, mask 11 */
    assert_non_null(p);
    for (a = 0; a < ARM_N_ACTIONS; a++) assert_true(p[a] == row_prob(0xB, 17, a));
    assert_int_equal(arm_policy_table_argmax(&t, (arm_cell_t){ 3, 2 }, 0xB), (0xB + 17) % 5);
    arm_policy_table_destroy(&t);
}

static void test_argmax_breaks_ties_to_the_lowest_action(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    uint8_t *b = malloc(f->len);
    int a;

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    for (a = 0; a < ARM_N_ACTIONS; a++)
        put_f32(prob_at(b, 0, 0, a), a == 1 || a == 3 ? 0.4f : 0.0666667f);
    fix_crc(b, f->len);
    assert_int_equal(arm_policy_table_parse(&t, b, f->len, "t.tbl", NULL, -1, err, sizeof err),
                     ARM_OK);
    assert_int_equal(arm_policy_table_argmax(&t, (arm_cell_t){ 0, 0 }, 0), 1);
    arm_policy_table_destroy(&t);
    free(b);
}

static void test_lookup_out_of_range_is_null(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];

    assert_int_equal(arm_policy_table_parse(&t, f->buf, f->len, "t.tbl", NULL, -1, err, sizeof err),
                     ARM_OK);
    assert_null(arm_policy_table_lookup(&t, (arm_cell_t){ 0, 0 }, 16));
    assert_null(arm_policy_table_lookup(&t, (arm_cell_t){ 7, 0 }, 0));
    assert_null(arm_policy_table_lookup(&t, (arm_cell_t){ 0, -1 }, 0));
    assert_int_equal(arm_policy_table_argmax(&t, (arm_cell_t){ 0, 0 }, 16), -1);
    assert_null(arm_policy_table_lookup(NULL, (arm_cell_t){ 0, 0 }, 0));
    arm_policy_table_destroy(&t);
    arm_policy_table_destroy(NULL);
}

static void test_table_without_targets_has_one_mask(void **state) {
    fixture_t *f = *state;
    arm_scenario_t s = f->env1;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    size_t len;
    uint8_t *b;

    s.n_targets = 0;
    b = build_table(&s, ARM_POLICY_HUMAN, &len);
    assert_int_equal(len, 244 + 980 + 4);
    assert_int_equal(
        arm_policy_table_parse(&t, b, len, "t.tbl", &s, ARM_POLICY_HUMAN, err, sizeof err), ARM_OK);
    assert_non_null(arm_policy_table_lookup(&t, (arm_cell_t){ 6, 6 }, 0));
    assert_null(arm_policy_table_lookup(&t, (arm_cell_t){ 6, 6 }, 1));
    arm_policy_table_destroy(&t);
    free(b);
}

static void test_missing_file_cannot_open(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN], path[128];

    snprintf(path, sizeof path, "%s/none.tbl", f->dir);
    assert_int_equal(arm_policy_table_load(&t, path, NULL, -1, err, sizeof err), ARM_ERR_IO);
    assert_null(t.probs);
    assert_non_null(strstr(err, path));
    assert_non_null(strstr(err, ": cannot open: No such file or directory"));
}

static void test_truncated_file_is_rejected(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN], want[256];
    const char *path = write_file(f, f->buf, f->len - 1);

    assert_int_equal(arm_policy_table_load(&t, path, &f->env1, -1, err, sizeof err),
                     ARM_ERR_FORMAT);
    snprintf(want, sizeof want, "%s: truncated: %zu bytes, expected %zu", path, f->len - 1, f->len);
    assert_string_equal(err, want);
    expect_reject(f, f->buf, 100, -1, ARM_ERR_FORMAT, "truncated: 100 bytes");
    expect_reject(f, f->buf, 0, -1, ARM_ERR_FORMAT, "truncated: 0 bytes");
}

static void test_file_with_extra_bytes_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = calloc(1, f->len + 1);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    expect_reject(f, b, f->len + 1, -1, ARM_ERR_FORMAT, "wrong size");
    free(b);
}

static void test_huge_file_is_rejected_by_size(void **state) {
    fixture_t *f = *state;
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN], want[128];
    size_t big = 300000;
    uint8_t *b = calloc(1, big);
    const char *path;

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    path = write_file(f, b, big);
    free(b);
    assert_int_equal(arm_policy_table_load(&t, path, NULL, -1, err, sizeof err), ARM_ERR_FORMAT);
    snprintf(want, sizeof want, "wrong size: 300000 bytes, expected %zu", f->len);
    assert_non_null(strstr(err, want));
}

static void test_flipped_byte_fails_the_checksum(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    b[HDR + 1000] ^= 0x01;
    expect_reject(f, b, f->len, -1, ARM_ERR_CHECKSUM, "checksum mismatch");
    memcpy(b, f->buf, f->len);
    b[f->len - 1] ^= 0x80; /* the stored CRC itself */
    expect_reject(f, b, f->len, -1, ARM_ERR_CHECKSUM, "checksum mismatch");
    free(b);
}

static void test_wrong_magic_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    b[0] = 'X';
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "bad magic");
    free(b);
}

static void test_wrong_version_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_u32(b + 8, 2);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_VERSION, "unsupported version 2 (expected 1)");
    free(b);
}

static void test_too_many_targets_in_header_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_u32(b + 28, 40); /* would overflow 1 << n without the check */
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "bad n_targets 40");
    free(b);
}

static void test_wrong_grid_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_u32(b + 24, 4);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "grid 7 x 7 with 4 actions");
    free(b);
}

static void test_wrong_kind_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    expect_reject(f, f->buf, f->len, ARM_POLICY_HUMAN, ARM_ERR_MISMATCH,
                  "wrong kind: table holds the airl policy, expected human");
    memcpy(b, f->buf, f->len);
    put_u32(b + 12, 7);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "bad kind 7");
    free(b);
}

static void test_table_of_another_scenario_is_a_layout_mismatch(void **state) {
    fixture_t *f = *state;
    size_t len;
    uint8_t *b = build_table(&f->env2, ARM_POLICY_AIRL, &len);
    char want[256];

    snprintf(want, sizeof want,
             "table is for scenario env2_grouped (hash 0x%016llx), not env1_sparse "
             "(hash 0x%016llx)",
             (unsigned long long)arm_scenario_layout_hash(&f->env2),
             (unsigned long long)arm_scenario_layout_hash(&f->env1));
    expect_reject(f, b, len, ARM_POLICY_AIRL, ARM_ERR_MISMATCH, want);
    free(b);
}

static void test_stored_hash_must_match_the_stored_layout(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    b[40 + 10] = 1; /* an obstacle more, hash unchanged */
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "corrupt layout");
    memcpy(b, f->buf, f->len);
    b[91 + 3 * 5] = 0; /* an unused target entry that is not 0xFF */
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "corrupt layout");
    free(b);
}

static void test_nan_probability_is_rejected_with_its_place(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_f32(prob_at(b, 3, 10, 2), NAN);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT,
                  "bad probability nan at (mask 3, cell 10, action 2)");
    free(b);
}

static void test_probability_outside_0_1_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_f32(prob_at(b, 0, 0, 0), -0.1f);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "at (mask 0, cell 0, action 0)");
    memcpy(b, f->buf, f->len);
    put_f32(prob_at(b, 15, 48, 4), INFINITY);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "at (mask 15, cell 48, action 4)");
    free(b);
}

static void test_row_not_summing_to_1_is_rejected(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);

    assert_non_null(b);
    memcpy(b, f->buf, f->len);
    put_f32(prob_at(b, 2, 20, 0), 0.5f); /* row (2, 20) had 0.1 there */
    put_f32(prob_at(b, 2, 20, 1), 0.1f);
    put_f32(prob_at(b, 2, 20, 2), 0.1f);
    put_f32(prob_at(b, 2, 20, 3), 0.1f);
    put_f32(prob_at(b, 2, 20, 4), 0.1f);
    fix_crc(b, f->len);
    expect_reject(f, b, f->len, -1, ARM_ERR_FORMAT, "row (mask 2, cell 20) sums to 0.9");
    free(b);
}

/* Random corruptions with a fixed CRC: accepted or rejected with a message, never a
 * sanitizer report, never a leak (the sanitizer checks at exit). */
static void test_corrupted_tables_never_crash(void **state) {
    fixture_t *f = *state;
    uint8_t *b = malloc(f->len);
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    arm_rng_t g;
    int i, rc;

    assert_non_null(b);
    arm_rng_init(&g, 77);
    for (i = 0; i < 300; i++) {
        uint32_t pos = arm_rng_uniform_int(&g, HDR + 2 * ROW_BYTES);

        memcpy(b, f->buf, f->len);
        b[pos] = (uint8_t)arm_rng_next(&g);
        fix_crc(b, f->len);
        rc = arm_policy_table_parse(&t, b, f->len, "t.tbl", NULL, -1, err, sizeof err);
        if (rc != ARM_OK) assert_memory_equal(err, "t.tbl: ", 7);
        arm_policy_table_destroy(&t);
    }
    free(b);
}

static void test_default_path_prefers_given_then_data_then_fixture(void **state) {
    (void)state;
    char buf[256];
    assert_string_equal(arm_policy_table_default_path("x.tbl", "env1_sparse", ARM_POLICY_AIRL, true,
                                                      buf, sizeof buf),
                        "x.tbl");
    /* no such trained table: the fixture with the fallback, the data path without */
    assert_string_equal(
        arm_policy_table_default_path(NULL, "no_such_scn", ARM_POLICY_HUMAN, true, buf, sizeof buf),
        "tests/data/tables/no_such_scn.heur.human.tbl");
    assert_string_equal(
        arm_policy_table_default_path(NULL, "no_such_scn", ARM_POLICY_AIRL, false, buf, sizeof buf),
        "data/tables/no_such_scn.airl.tbl");
    /* the committed trained table exists (tests run from the repository root) */
    if (access("data/tables/env1_sparse.airl.tbl", R_OK) == 0)
        assert_string_equal(arm_policy_table_default_path(NULL, "env1_sparse", ARM_POLICY_AIRL,
                                                          true, buf, sizeof buf),
                            "data/tables/env1_sparse.airl.tbl");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_valid_table_loads_from_file_with_its_header, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_lookup_returns_the_row_of_mask_and_cell, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_argmax_breaks_ties_to_the_lowest_action, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_lookup_out_of_range_is_null, setup, teardown),
        cmocka_unit_test_setup_teardown(test_table_without_targets_has_one_mask, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_file_cannot_open, setup, teardown),
        cmocka_unit_test_setup_teardown(test_truncated_file_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_file_with_extra_bytes_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_huge_file_is_rejected_by_size, setup, teardown),
        cmocka_unit_test_setup_teardown(test_flipped_byte_fails_the_checksum, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_magic_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_version_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_too_many_targets_in_header_is_rejected, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_wrong_grid_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_wrong_kind_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_table_of_another_scenario_is_a_layout_mismatch, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_stored_hash_must_match_the_stored_layout, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_nan_probability_is_rejected_with_its_place, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_probability_outside_0_1_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_row_not_summing_to_1_is_rejected, setup, teardown),
        cmocka_unit_test_setup_teardown(test_corrupted_tables_never_crash, setup, teardown),
        cmocka_unit_test(test_default_path_prefers_given_then_data_then_fixture),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
