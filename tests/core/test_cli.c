/* core/cli: strict command-line values, the whole string and the range. */
#include <math.h>
#include <stdio.h>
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
    const char *bad[] = { "",    "abc", "2x", " 2", "0", "10", "-1", "+", "99999999999999999999",
                          "1e3", "0x2" };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        v = -7;
        assert_int_equal(arm_cli_int_msg("--robots", bad[k], 1, 9, &v, err, sizeof err), -1);
        assert_int_equal(v, -7); /* untouched */
        assert_non_null(strstr(err, "--robots: expected an integer in 1..9, got '"));
    }
    assert_int_equal(
        arm_cli_int_msg("--seed", "9223372036854775807", 0, INT64_MAX, &v, err, sizeof err), 0);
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

/* ---- the option parser ---- */

enum { O_SEED = 256, O_QUIET, O_SCN, O_RATE, O_V = 'v' };
static const struct option opts[] = {
    { "seed", required_argument, NULL, O_SEED },
    { "quiet", no_argument, NULL, O_QUIET },
    { "scenario", required_argument, NULL, O_SCN },
    { "rate", required_argument, NULL, O_RATE },
    { NULL, 0, NULL, 0 },
};

typedef struct {
    long long seed;
    double rate;
    int quiet, verbose, helps, errors;
    const char *scn;
    int first_operand, n_operands;
} parsed_t;

/* Parse the NULL-terminated words (argv[0] added) as a program would; stops at the first
 * error. Returns the last code (ARM_CLI_END or ARM_CLI_ERROR or ARM_CLI_HELP). */
static int parse(parsed_t *p, bool operands, const char *const *words) {
    static char *argv[32];
    static char buf[32][128];
    int argc = 0;
    argv[argc++] = (char *)"prog";
    for (; words[argc - 1]; argc++) {
        snprintf(buf[argc], sizeof buf[argc], "%s", words[argc - 1]);
        argv[argc] = buf[argc];
    }
    argv[argc] = NULL;
    memset(p, 0, sizeof *p);
    arm_cli_t c;
    arm_cli_init(&c, "prog", argc, argv, opts, "v", operands);
    for (;;) {
        int id = arm_cli_next(&c);
        switch (id) {
        case ARM_CLI_END: p->n_operands = arm_cli_operands(&c, &p->first_operand); return id;
        case ARM_CLI_HELP: p->helps++; return id;
        case ARM_CLI_ERROR: p->errors++; return id;
        case O_SEED:
            if (arm_cli_int_arg(&c, 0, 100, &p->seed)) {
                p->errors++;
                return ARM_CLI_ERROR;
            }
            break;
        case O_RATE:
            if (arm_cli_real_arg(&c, -5, 5, &p->rate)) {
                p->errors++;
                return ARM_CLI_ERROR;
            }
            break;
        case O_QUIET: p->quiet++; break;
        case O_SCN: p->scn = c.arg; break;
        case O_V: p->verbose++; break;
        default: fail_msg("unexpected id %d", id);
        }
    }
}

#define W(...) ((const char *const[]){ __VA_ARGS__, NULL })

static void test_parser_accepts_the_table(void **state) {
    (void)state;
    parsed_t p;
    assert_int_equal(
        parse(&p, false,
              W("--seed", "7", "--quiet", "--scenario=a.scn", "--rate", "-2.5", "-vv", "-v")),
        ARM_CLI_END);
    assert_int_equal(p.seed, 7);
    assert_int_equal(p.quiet, 1);
    assert_string_equal(p.scn, "a.scn");
    assert_true(p.rate == -2.5); /* a value may start with '-' */
    assert_int_equal(p.verbose, 3);
    assert_int_equal(p.n_operands, 0);
    /* a second parse starts afresh (getopt's state re-initialised) */
    assert_int_equal(parse(&p, false, W("--seed=9")), ARM_CLI_END);
    assert_int_equal(p.seed, 9);
    assert_int_equal(p.quiet, 0);
}

static void test_parser_help(void **state) {
    (void)state;
    parsed_t p;
    assert_int_equal(parse(&p, false, W("--quiet", "--help")), ARM_CLI_HELP);
    assert_int_equal(parse(&p, false, W("-h")), ARM_CLI_HELP);
}

static void test_parser_usage_errors(void **state) {
    (void)state;
    parsed_t p;
    const char *const *bad[] = {
        W("--seed"),                /* missing value at the end */
        W("--quiet", "--scenario"), /* the same after a flag */
        W("--seeds", "1"),          /* unknown */
        W("--sce", "a.scn"),        /* an abbreviation getopt_long alone would take */
        W("--quiet=1"),             /* a flag with a value */
        W("stray"),                 /* an operand where none is allowed */
        W("--seed", "1", "x"),      /* the same after options */
        W("--", "--seed"),          /* after -- everything is an operand */
        W("-x"),                    /* unknown short option */
        W("--seed", "2x"),          /* a value not in full */
        W("--seed", "101"),         /* out of range */
        W("--rate", "nan"),
        W("-"),
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(parse(&p, false, bad[k]), ARM_CLI_ERROR);
        assert_int_equal(p.errors, 1);
    }
}

static void test_parser_operands(void **state) {
    (void)state;
    parsed_t p;
    /* with operands: GNU order, options anywhere, operands at the end of argv */
    assert_int_equal(parse(&p, true, W("a.scn", "--quiet", "b.scn")), ARM_CLI_END);
    assert_int_equal(p.quiet, 1);
    assert_int_equal(p.n_operands, 2);
    assert_int_equal(p.first_operand, 2);
    assert_int_equal(parse(&p, true, W("--seed", "3")), ARM_CLI_END);
    assert_int_equal(p.n_operands, 0);
    assert_int_equal(parse(&p, true, W("a", "--bogus")), ARM_CLI_ERROR);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_int_whole_string_in_range),
        cmocka_unit_test(test_real_finite_in_range),
        cmocka_unit_test(test_parser_accepts_the_table),
        cmocka_unit_test(test_parser_help),
        cmocka_unit_test(test_parser_usage_errors),
        cmocka_unit_test(test_parser_operands),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
