/*
 * Scenario parser (core/scenario.c) against docs/FORMATS.md "Scenario files": the shipped
 * scenarios, the shared fixtures of tests/data/scenarios/ (also run by the Python suite),
 * parameters, layout hash and robustness on mangled input. Run from the repository root.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/hash.h"
#include "core/rng.h"
#include "core/scenario.h"

#define FIXTURE_DIR       "tests/data/scenarios"
#define MIN_BAD_FIXTURES  60
#define MIN_GOOD_FIXTURES 7
#define MAX_FILE_BYTES    8192

static const char env_rows[] = "map:\n"
                               ". . . . B . F\n"
                               ". . . . O . .\n"
                               ". B . . O . .\n"
                               ". . . . . . .\n"
                               "2 . O A . . .\n"
                               ". . O . . . A\n"
                               "H . 1 . . . .\n";

static size_t read_file(const char *path, char *buf, size_t cap) {
    FILE *f = fopen(path, "rb");
    size_t n;

    assert_non_null(f);
    n = fread(buf, 1, cap, f);
    fclose(f);
    assert_true(n < cap);
    return n;
}

static int parse_str(arm_scenario_t *s, const char *text, char *err) {
    return arm_scenario_parse(s, text, strlen(text), "mem.scn", err, ARM_ERRMSG_LEN);
}

static void assert_cell(arm_cell_t a, int c, int r) {
    assert_int_equal(a.c, c);
    assert_int_equal(a.r, r);
}

static void assert_fixed_layout(const arm_scenario_t *s) {
    int i, n = 0;

    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index(i);

        n += s->obstacle[a.r][a.c];
    }
    assert_int_equal(n, 4);
    assert_int_equal(s->obstacle[1][2], 1);
    assert_int_equal(s->obstacle[2][2], 1);
    assert_int_equal(s->obstacle[4][4], 1);
    assert_int_equal(s->obstacle[5][4], 1);
    assert_cell(s->terminal, 6, 6);
    assert_cell(s->human_start, 0, 0);
    assert_int_equal(s->n_robots, 2);
    assert_cell(s->robot_start[0], 2, 0);
    assert_cell(s->robot_start[1], 0, 2);
}

static void assert_params_equal(const arm_params_t *a, const arm_params_t *b) {
    /* Field by field: struct padding is unspecified. */
    assert_true(a->sample_period_s == b->sample_period_s);
    assert_int_equal(a->substeps, b->substeps);
    assert_int_equal(a->max_steps, b->max_steps);
    assert_int_equal(a->horizon_max, b->horizon_max);
    assert_true(a->reward_a == b->reward_a && a->reward_b == b->reward_b);
    assert_true(a->reward_collision == b->reward_collision);
    assert_true(a->reward_move == b->reward_move && a->reward_fail == b->reward_fail);
    assert_true(a->gamma == b->gamma && a->robot_size_m == b->robot_size_m);
    assert_true(a->human_size_x_m == b->human_size_x_m);
    assert_true(a->human_size_y_m == b->human_size_y_m);
    assert_true(a->v_max_mps == b->v_max_mps && a->a_max_mps2 == b->a_max_mps2);
    assert_true(a->comm_radius_m == b->comm_radius_m);
    assert_true(a->gamma_u == b->gamma_u && a->gamma_t == b->gamma_t);
}

static void assert_scenario_equal(const arm_scenario_t *a, const arm_scenario_t *b) {
    int i;

    assert_string_equal(a->name, b->name);
    assert_params_equal(&a->params, &b->params);
    assert_memory_equal(a->obstacle, b->obstacle, sizeof a->obstacle);
    assert_true(arm_cell_eq(a->terminal, b->terminal));
    assert_true(arm_cell_eq(a->human_start, b->human_start));
    assert_int_equal(a->n_targets, b->n_targets);
    for (i = 0; i < a->n_targets; i++) {
        assert_int_equal(a->targets[i].type, b->targets[i].type);
        assert_true(arm_cell_eq(a->targets[i].cell, b->targets[i].cell));
    }
    assert_int_equal(a->n_robots, b->n_robots);
    for (i = 0; i < a->n_robots; i++)
        assert_true(arm_cell_eq(a->robot_start[i], b->robot_start[i]));
}

static void test_env1_sparse_parses_to_expected_content(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(arm_scenario_load(&s, "scenarios/env1_sparse.scn", err, sizeof err), ARM_OK);
    assert_string_equal(s.name, "env1_sparse");
    assert_fixed_layout(&s);
    assert_int_equal(s.n_targets, 4);
    /* File order: top row first, left to right. */
    assert_int_equal(s.targets[0].type, ARM_TARGET_B);
    assert_cell(s.targets[0].cell, 4, 6);
    assert_int_equal(s.targets[1].type, ARM_TARGET_B);
    assert_cell(s.targets[1].cell, 1, 4);
    assert_int_equal(s.targets[2].type, ARM_TARGET_A);
    assert_cell(s.targets[2].cell, 3, 2);
    assert_int_equal(s.targets[3].type, ARM_TARGET_A);
    assert_cell(s.targets[3].cell, 6, 1);
}

static void test_env2_grouped_parses_to_expected_content(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(arm_scenario_load(&s, "scenarios/env2_grouped.scn", err, sizeof err), ARM_OK);
    assert_string_equal(s.name, "env2_grouped");
    assert_fixed_layout(&s);
    assert_int_equal(s.n_targets, 4);
    assert_int_equal(s.targets[0].type, ARM_TARGET_B);
    assert_cell(s.targets[0].cell, 2, 4);
    assert_int_equal(s.targets[1].type, ARM_TARGET_B);
    assert_cell(s.targets[1].cell, 3, 4);
    assert_int_equal(s.targets[2].type, ARM_TARGET_A);
    assert_cell(s.targets[2].cell, 2, 3);
    assert_int_equal(s.targets[3].type, ARM_TARGET_A);
    assert_cell(s.targets[3].cell, 3, 3);
}

static void test_shipped_scenarios_have_default_params(void **state) {
    arm_scenario_t s;
    arm_params_t d;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    arm_params_default(&d);
    assert_int_equal(arm_scenario_load(&s, "scenarios/env1_sparse.scn", err, sizeof err), ARM_OK);
    assert_params_equal(&s.params, &d);
}

/* "# expect: LINE: SUBSTRING" on the first line -> line text ("-" or digits) and substring. */
static void read_expectation(const char *text, size_t n, char *line, size_t line_cap, char *sub,
                             size_t sub_cap) {
    const char *prefix = "# expect: ";
    const char *p, *colon, *nl;
    size_t pl = strlen(prefix), ln, sn;

    assert_true(n > pl);
    assert_memory_equal(text, prefix, pl);
    p = text + pl;
    nl = memchr(p, '\n', n - pl);
    assert_non_null(nl);
    if (nl > p && nl[-1] == '\r') nl--;
    colon = memchr(p, ':', (size_t)(nl - p));
    assert_non_null(colon);
    ln = (size_t)(colon - p);
    assert_true(ln > 0 && ln < line_cap);
    memcpy(line, p, ln);
    line[ln] = '\0';
    p = colon + 1;
    while (*p == ' ') p++;
    sn = (size_t)(nl - p);
    assert_true(sn > 0 && sn < sub_cap);
    memcpy(sub, p, sn);
    sub[sn] = '\0';
}

static int check_bad_fixture(const char *path) {
    static char text[MAX_FILE_BYTES];
    char line[16], sub[ARM_ERRMSG_LEN], want_prefix[600], err[ARM_ERRMSG_LEN];
    arm_scenario_t s, s2;
    size_t n = read_file(path, text, sizeof text);
    int rc, rc2;

    read_expectation(text, n, line, sizeof line, sub, sizeof sub);
    rc = arm_scenario_load(&s, path, err, sizeof err);
    if (rc == ARM_OK) {
        print_error("%s: accepted, expected \"%s:%s: ...%s...\"\n", path, path, line, sub);
        return 1;
    }
    if (strcmp(line, "-") == 0)
        snprintf(want_prefix, sizeof want_prefix, "%s: ", path);
    else
        snprintf(want_prefix, sizeof want_prefix, "%s:%s: ", path, line);
    if (strncmp(err, want_prefix, strlen(want_prefix)) != 0 || strstr(err, sub) == NULL) {
        print_error("%s: got \"%s\", expected \"%s...%s...\"\n", path, err, want_prefix, sub);
        return 1;
    }
    /* The buffer parser gives the very same message. */
    {
        char err2[ARM_ERRMSG_LEN];

        rc2 = arm_scenario_parse(&s2, text, n, path, err2, sizeof err2);
        if (rc2 != rc || strcmp(err, err2) != 0) {
            print_error("%s: parse gives \"%s\" (%d), load \"%s\" (%d)\n", path, err2, rc2, err,
                        rc);
            return 1;
        }
    }
    return 0;
}

static int has_prefix_suffix(const char *name, const char *prefix, const char *suffix) {
    size_t n = strlen(name), p = strlen(prefix), s = strlen(suffix);

    return n >= p + s && strncmp(name, prefix, p) == 0 && strcmp(name + n - s, suffix) == 0;
}

static void test_every_bad_fixture_is_rejected_with_its_line_and_message(void **state) {
    DIR *d = opendir(FIXTURE_DIR);
    struct dirent *de;
    int count = 0, failures = 0;

    (void)state;
    assert_non_null(d);
    while ((de = readdir(d)) != NULL) {
        char path[512];

        if (!has_prefix_suffix(de->d_name, "bad_", ".scn")) continue;
        snprintf(path, sizeof path, "%s/%s", FIXTURE_DIR, de->d_name);
        failures += check_bad_fixture(path);
        count++;
    }
    closedir(d);
    assert_int_equal(failures, 0);
    assert_true(count >= MIN_BAD_FIXTURES);
}

static void test_every_good_fixture_is_accepted(void **state) {
    DIR *d = opendir(FIXTURE_DIR);
    struct dirent *de;
    int count = 0, failures = 0;

    (void)state;
    assert_non_null(d);
    while ((de = readdir(d)) != NULL) {
        char path[512], err[ARM_ERRMSG_LEN];
        arm_scenario_t s;

        if (!has_prefix_suffix(de->d_name, "good_", ".scn")) continue;
        snprintf(path, sizeof path, "%s/%s", FIXTURE_DIR, de->d_name);
        if (arm_scenario_load(&s, path, err, sizeof err) != ARM_OK) {
            print_error("%s: rejected: %s\n", path, err);
            failures++;
        }
        count++;
    }
    closedir(d);
    assert_int_equal(failures, 0);
    assert_true(count >= MIN_GOOD_FIXTURES);
}

static void test_good_all_keys_sets_every_parameter(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    const arm_params_t *p = &s.params;

    (void)state;
    assert_int_equal(arm_scenario_load(&s, FIXTURE_DIR "/good_all_keys.scn", err, sizeof err),
                     ARM_OK);
    assert_string_equal(s.name, "all-keys_1.0");
    assert_true(p->sample_period_s == 0.5);
    assert_int_equal(p->substeps, 20);
    assert_int_equal(p->max_steps, 40);
    assert_int_equal(p->horizon_max, 40);
    assert_true(p->reward_a == 0.25);
    assert_true(p->reward_b == 2.0);
    assert_true(p->reward_collision == -2.5);
    assert_true(p->reward_move == -0.05);
    assert_true(p->reward_fail == -10.0);
    assert_true(p->gamma == 1.0);
    assert_true(p->robot_size_m == 0.4);
    assert_true(p->human_size_x_m == 0.5);
    assert_true(p->human_size_y_m == 0.3);
    assert_true(p->v_max_mps == 2.0);
    assert_true(p->a_max_mps2 == 4.5);
    assert_true(p->comm_radius_m == 3.5);
    assert_true(p->gamma_u == 0.0);
    assert_true(p->gamma_t == 1000.0);
}

static void test_good_extra_lines_keep_target_order_and_add_obstacles(void **state) {
    static const struct {
        arm_target_type_t type;
        int c, r;
    } want[8] = {
        { ARM_TARGET_B, 4, 6 }, { ARM_TARGET_B, 1, 4 }, { ARM_TARGET_A, 3, 2 },
        { ARM_TARGET_A, 6, 1 }, { ARM_TARGET_B, 5, 5 }, { ARM_TARGET_A, 0, 6 },
        { ARM_TARGET_B, 1, 1 }, { ARM_TARGET_A, 3, 0 },
    };
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    int i, n = 0;

    (void)state;
    assert_int_equal(
        arm_scenario_load(&s, FIXTURE_DIR "/good_extra_targets_obstacles.scn", err, sizeof err),
        ARM_OK);
    assert_int_equal(s.n_targets, 8);
    for (i = 0; i < 8; i++) {
        assert_int_equal(s.targets[i].type, want[i].type);
        assert_cell(s.targets[i].cell, want[i].c, want[i].r);
    }
    for (i = 0; i < ARM_N_CELLS; i++) n += s.obstacle[i / ARM_GRID][i % ARM_GRID];
    assert_int_equal(n, 6); /* 4 of the map, (3, 4) and (6, 3); (2, 2) was one already */
    assert_int_equal(s.obstacle[4][3], 1);
    assert_int_equal(s.obstacle[3][6], 1);
}

static void test_good_comments_tabs_reads_keys_and_map(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(arm_scenario_load(&s, FIXTURE_DIR "/good_comments_tabs.scn", err, sizeof err),
                     ARM_OK);
    assert_string_equal(s.name, "tabs_and_comments");
    assert_true(s.params.gamma == 0.99);
    assert_int_equal(s.params.max_steps, 25);
    assert_int_equal(s.n_targets, 4);
    assert_cell(s.targets[1].cell, 1, 4);
    assert_fixed_layout(&s);
}

static void test_crlf_file_equals_lf_file(void **state) {
    arm_scenario_t a, b;
    char err[ARM_ERRMSG_LEN];
    char text[1024];

    (void)state;
    assert_int_equal(arm_scenario_load(&a, FIXTURE_DIR "/good_crlf.scn", err, sizeof err), ARM_OK);
    snprintf(text, sizeof text, "name = crlf\n%sreward_b = 2.0\n", env_rows);
    assert_int_equal(parse_str(&b, text, err), ARM_OK);
    assert_scenario_equal(&a, &b);
}

static void test_default_name_is_base_name_without_extension(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(
        arm_scenario_parse(&s, env_rows, strlen(env_rows), "some/dir/my.env.scn", err, sizeof err),
        ARM_OK);
    assert_string_equal(s.name, "my.env");
    assert_int_equal(arm_scenario_parse(&s, env_rows, strlen(env_rows), "plain", err, sizeof err),
                     ARM_OK);
    assert_string_equal(s.name, "plain");
    assert_int_not_equal(
        arm_scenario_parse(&s, env_rows, strlen(env_rows), "dir/.scn", err, sizeof err), ARM_OK);
    assert_non_null(strstr(err, "default name '' (from the file name) is not valid"));
}

static void test_missing_file_reports_cannot_open_without_line(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(
        arm_scenario_load(&s, "tests/data/scenarios/no_such_file.scn", err, sizeof err),
        ARM_ERR_IO);
    assert_string_equal(err, "tests/data/scenarios/no_such_file.scn: cannot open: "
                             "No such file or directory");
}

static void test_directory_reports_cannot_open(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(arm_scenario_load(&s, FIXTURE_DIR, err, sizeof err), ARM_ERR_IO);
    assert_string_equal(err, FIXTURE_DIR ": cannot open: Is a directory");
}

static void test_error_leaves_output_untouched(void **state) {
    arm_scenario_t s, before;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    memset(&s, 0x5a, sizeof s);
    before = s;
    assert_int_not_equal(parse_str(&s, "gamma = 2\n", err), ARM_OK);
    assert_memory_equal(&s, &before, sizeof s);
}

static void test_embedded_nul_byte_is_an_unknown_map_character(void **state) {
    char text[256];
    size_t n;
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    n = (size_t)snprintf(text, sizeof text, "%s", env_rows);
    text[5 + 2] = '\0'; /* second cell of the first row */
    assert_int_equal(arm_scenario_parse(&s, text, n, "nul.scn", err, sizeof err), ARM_ERR_PARSE);
    assert_string_equal(err, "nul.scn:2: map row 1: unknown map character 0x00");
}

static void test_line_of_1024_bytes_is_accepted_and_1025_rejected(void **state) {
    static char text[4096];
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    size_t n;

    (void)state;
    memset(text, 'x', 1024);
    text[0] = '#';
    n = 1024;
    text[n++] = '\r'; /* a trailing \r does not count */
    text[n++] = '\n';
    memcpy(text + n, env_rows, strlen(env_rows));
    assert_int_equal(
        arm_scenario_parse(&s, text, n + strlen(env_rows), "long.scn", err, sizeof err), ARM_OK);
    memset(text, 'x', 1025);
    text[0] = '#';
    n = 1025;
    text[n++] = '\n';
    memcpy(text + n, env_rows, strlen(env_rows));
    assert_int_equal(
        arm_scenario_parse(&s, text, n + strlen(env_rows), "long.scn", err, sizeof err),
        ARM_ERR_PARSE);
    assert_string_equal(err, "long.scn:1: line too long (more than 1024 characters)");
}

static void test_empty_text_is_no_map_at_line_1(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_not_equal(arm_scenario_parse(&s, "", 0, "empty.scn", err, sizeof err), ARM_OK);
    assert_string_equal(err, "empty.scn:1: no 'map:' line");
}

static void test_small_error_buffer_is_truncated_not_overrun(void **state) {
    arm_scenario_t s;
    char err[12];

    (void)state;
    memset(err, '#', sizeof err);
    assert_int_not_equal(
        arm_scenario_parse(&s, "gamma = 2\n", 10, "a_long_path_name.scn", err, sizeof err), ARM_OK);
    assert_int_equal(strlen(err), sizeof err - 1);
    assert_int_not_equal(arm_scenario_parse(&s, "x", 1, "p", NULL, 0), ARM_OK);
}

static void test_params_default_are_the_papers(void **state) {
    arm_params_t p;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    arm_params_default(&p);
    assert_true(p.sample_period_s == 1.0);
    assert_int_equal(p.substeps, 10);
    assert_int_equal(p.max_steps, 30);
    assert_int_equal(p.horizon_max, 30);
    assert_true(p.reward_a == 0.5 && p.reward_b == 1.0);
    assert_true(p.reward_collision == -1.0 && p.reward_move == -0.1 && p.reward_fail == -20.0);
    assert_true(p.gamma == 0.999);
    assert_true(p.robot_size_m == 0.5 && p.human_size_x_m == 0.41 && p.human_size_y_m == 0.29);
    assert_true(p.v_max_mps == 2.5 && p.a_max_mps2 == 5.0 && p.comm_radius_m == 4.0);
    assert_true(p.gamma_u == 0.01 && p.gamma_t == 5.0);
    assert_int_equal(arm_params_validate(&p, err, sizeof err), ARM_OK);
}

static void test_params_validate_names_the_bad_field(void **state) {
    arm_params_t p;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    arm_params_default(&p);
    p.horizon_max = ARM_MAX_HORIZON + 1;
    assert_int_equal(arm_params_validate(&p, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "horizon_max"));

    arm_params_default(&p);
    p.gamma = 0.0;
    assert_int_equal(arm_params_validate(&p, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "gamma"));

    arm_params_default(&p);
    p.reward_fail = NAN;
    assert_int_equal(arm_params_validate(&p, err, sizeof err), ARM_ERR_RANGE);
    assert_non_null(strstr(err, "reward_fail"));
}

static void test_layout_hash_ignores_starts_and_params(void **state) {
    arm_scenario_t a, b;
    char err[ARM_ERRMSG_LEN];
    const char *moved = "gamma = 0.5\nmap:\n"
                        ". . . . B . F\n"
                        ". . . . O . .\n"
                        ". B . . O . .\n"
                        ". . . . . . .\n"
                        ". . O A . . .\n"
                        ". . O . . . A\n"
                        ". . . H . . .\n";

    (void)state;
    assert_int_equal(parse_str(&a, env_rows, err), ARM_OK);
    assert_int_equal(parse_str(&b, moved, err), ARM_OK);
    assert_true(arm_scenario_layout_hash(&a) == arm_scenario_layout_hash(&b));
}

static void test_layout_hash_changes_with_a_target_type(void **state) {
    arm_scenario_t a, b;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(parse_str(&a, env_rows, err), ARM_OK);
    b = a;
    b.targets[0].type = ARM_TARGET_A;
    assert_true(arm_scenario_layout_hash(&a) != arm_scenario_layout_hash(&b));
}

static void test_layout_hash_is_fnv1a_of_the_documented_bytes(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    uint8_t bytes[2 + 49 + 2 + 1 + 12];
    size_t n = 0;
    int i;

    (void)state;
    assert_int_equal(arm_scenario_load(&s, "scenarios/env1_sparse.scn", err, sizeof err), ARM_OK);
    bytes[n++] = 7;
    bytes[n++] = 7;
    for (i = 0; i < 49; i++)
        bytes[n++] = (i == 1 * 7 + 2 || i == 2 * 7 + 2 || i == 4 * 7 + 4 || i == 5 * 7 + 4);
    bytes[n++] = 6;
    bytes[n++] = 6;
    bytes[n++] = 4;
    {
        const uint8_t t[12] = { 1, 4, 6, 1, 1, 4, 0, 3, 2, 0, 6, 1 };

        memcpy(bytes + n, t, sizeof t);
        n += sizeof t;
    }
    assert_true(arm_scenario_layout_hash(&s) == arm_fnv1a64(bytes, n));
}

static void test_target_at_finds_index_or_minus_one(void **state) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    arm_cell_t on = { 3, 2 }, off = { 3, 3 };

    (void)state;
    assert_int_equal(parse_str(&s, env_rows, err), ARM_OK);
    assert_int_equal(arm_scenario_target_at(&s, on), 2);
    assert_int_equal(arm_scenario_target_at(&s, off), -1);
}

/* Every prefix and many random byte mutations of a valid file: accepted or a message that
 * starts with the path, never a sanitizer report. */
static void test_mangled_input_never_crashes(void **state) {
    static char text[MAX_FILE_BYTES], buf[MAX_FILE_BYTES];
    static const char alphabet[] = ".OABFH19 \t\n\r#=:-+e0x\x01\xff";
    arm_scenario_t s;
    arm_rng_t g;
    char err[ARM_ERRMSG_LEN];
    size_t n = read_file(FIXTURE_DIR "/good_extra_targets_obstacles.scn", text, sizeof text), k;
    int i, j;

    (void)state;
    for (k = 0; k <= n; k++) {
        memcpy(buf, text, k);
        if (arm_scenario_parse(&s, buf, k, "p.scn", err, sizeof err) != ARM_OK)
            assert_memory_equal(err, "p.scn:", 6);
    }
    arm_rng_init(&g, 12345);
    for (i = 0; i < 3000; i++) {
        memcpy(buf, text, n);
        for (j = 0; j < 1 + (int)arm_rng_uniform_int(&g, 4); j++)
            buf[arm_rng_uniform_int(&g, (uint32_t)n)] =
                alphabet[arm_rng_uniform_int(&g, sizeof alphabet - 1)];
        if (arm_scenario_parse(&s, buf, n, "p.scn", err, sizeof err) != ARM_OK)
            assert_memory_equal(err, "p.scn:", 6);
        else
            assert_true(s.n_targets >= 0 && s.n_targets <= ARM_MAX_TARGETS);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_env1_sparse_parses_to_expected_content),
        cmocka_unit_test(test_env2_grouped_parses_to_expected_content),
        cmocka_unit_test(test_shipped_scenarios_have_default_params),
        cmocka_unit_test(test_every_bad_fixture_is_rejected_with_its_line_and_message),
        cmocka_unit_test(test_every_good_fixture_is_accepted),
        cmocka_unit_test(test_good_all_keys_sets_every_parameter),
        cmocka_unit_test(test_good_extra_lines_keep_target_order_and_add_obstacles),
        cmocka_unit_test(test_good_comments_tabs_reads_keys_and_map),
        cmocka_unit_test(test_crlf_file_equals_lf_file),
        cmocka_unit_test(test_default_name_is_base_name_without_extension),
        cmocka_unit_test(test_missing_file_reports_cannot_open_without_line),
        cmocka_unit_test(test_directory_reports_cannot_open),
        cmocka_unit_test(test_error_leaves_output_untouched),
        cmocka_unit_test(test_embedded_nul_byte_is_an_unknown_map_character),
        cmocka_unit_test(test_line_of_1024_bytes_is_accepted_and_1025_rejected),
        cmocka_unit_test(test_empty_text_is_no_map_at_line_1),
        cmocka_unit_test(test_small_error_buffer_is_truncated_not_overrun),
        cmocka_unit_test(test_params_default_are_the_papers),
        cmocka_unit_test(test_params_validate_names_the_bad_field),
        cmocka_unit_test(test_layout_hash_ignores_starts_and_params),
        cmocka_unit_test(test_layout_hash_changes_with_a_target_type),
        cmocka_unit_test(test_layout_hash_is_fnv1a_of_the_documented_bytes),
        cmocka_unit_test(test_target_at_finds_index_or_minus_one),
        cmocka_unit_test(test_mangled_input_never_crashes),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
