/*
 * Policy networks (core/policy_net.c) against docs/FORMATS.md "Policy networks": the
 * deterministic exp, the forward pass on hand-built nets whose output is known (bias only,
 * an egocentric feature, a shifted convolution), the reader's rejections, and the committed
 * tables compiled again from data/models/{pi_star,pi_hat}.net byte for byte. Run from the repository root.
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

#include "core/mdp.h"
#include "core/policy_net.h"
#include "core/policy_table.h"
#include "core/scenario.h"

#define EGO_IN      (ARM_NET_EGO_CHANNELS * ARM_NET_EGO * ARM_NET_EGO)
#define MAPS_IN     (ARM_N_CHANNELS * ARM_N_CELLS)
#define NET_BUF_MAX (1u << 20)

typedef struct net_buf {
    uint8_t *b;
    size_t n;
} net_buf_t;

static void put_text(net_buf_t *nb, const char *s) {
    size_t k = strlen(s);

    memcpy(nb->b + nb->n, s, k);
    nb->n += k;
}

static void put_f32s(net_buf_t *nb, const float *f, size_t count) {
    for (size_t i = 0; i < count; i++) {
        uint32_t u;

        memcpy(&u, &f[i], sizeof u);
        for (int k = 0; k < 4; k++) nb->b[nb->n++] = (uint8_t)(u >> (8 * k));
    }
}

static void put_crc(net_buf_t *nb) {
    uint32_t c = arm_crc32(nb->b, nb->n);

    for (int k = 0; k < 4; k++) nb->b[nb->n++] = (uint8_t)(c >> (8 * k));
}

/* Header of a net with the given conv/ego/linear lines (each "\n"-terminated). */
static void put_header(net_buf_t *nb, const char *conv_lines, int ego, const char *linear_lines,
                       size_t n_floats) {
    char line[256];

    put_text(nb, "ARMNET 1\nname test\nkind human\nsource hand-built\nweights_sha256 ");
    for (int i = 0; i < 64; i++) put_text(nb, "0");
    put_text(nb, "\ninput maps 5 7 7\n");
    put_text(nb, conv_lines);
    snprintf(line, sizeof line, "ego %d\n", ego);
    put_text(nb, line);
    put_text(nb, linear_lines);
    snprintf(line, sizeof line, "output softmax 5\ndata float32le %zu\nend\n", n_floats);
    put_text(nb, line);
}

/* One linear layer IN -> 5 from weights w (5 x in) and biases b. */
static net_buf_t one_layer_net(int ego, int in, const float *w, const float *b) {
    net_buf_t nb = { malloc(NET_BUF_MAX), 0 };
    char lines[128];

    assert_non_null(nb.b);
    snprintf(lines, sizeof lines, "linear 1\nlayer %d 5 none\n", in);
    put_header(&nb, "conv 0\n", ego, lines, (size_t)5 * (size_t)in + 5u);
    put_f32s(&nb, w, (size_t)5 * (size_t)in);
    put_f32s(&nb, b, 5);
    put_crc(&nb);
    return nb;
}

static void probs_at(const arm_policy_net_t *n, const arm_scenario_t *s, int c, int r,
                     double p[ARM_N_ACTIONS]) {
    static arm_net_scratch_t scratch;
    arm_mdp_env_t env;
    arm_mdp_state_t st = { { c, r }, 0u, 0, false };
    float maps[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];

    arm_mdp_env_from_scenario(&env, s);
    st.remaining = (1u << s->n_targets) - 1u;
    arm_mdp_features(&env, &st, maps);
    arm_policy_net_probs(n, maps, &scratch, p);
}

static arm_scenario_t env1(void) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];

    assert_int_equal(arm_scenario_load(&s, "scenarios/env1_sparse.scn", err, sizeof err), ARM_OK);
    return s;
}

static void test_exp_is_exp_within_two_ulp(void **state) {
    (void)state;
    assert_true(arm_net_exp(0.0) == 1.0);
    assert_true(arm_net_exp(-701.0) == 0.0);
    for (int i = 0; i <= 70000; i++) {
        double x = -i * 0.01, want = exp(x), got = arm_net_exp(x);

        if (fabs(got - want) > 2.0 * (nextafter(want, INFINITY) - want)) {
            fail_msg("exp(%.17g): %.17g, libm %.17g", x, got, want);
        }
    }
}

static void test_bias_only_net_gives_the_softmax_of_its_biases(void **state) {
    static float w[5 * (MAPS_IN + EGO_IN)];
    const float b[5] = { 1.0f, -2.0f, 0.5f, 0.0f, 3.0f };
    net_buf_t nb = one_layer_net(1, MAPS_IN + EGO_IN, w, b);
    arm_policy_net_t n;
    arm_scenario_t s = env1();
    char err[ARM_ERRMSG_LEN];
    double p[ARM_N_ACTIONS], z = 0.0;

    (void)state;
    assert_int_equal(arm_policy_net_parse(&n, nb.b, nb.n, "bias", err, sizeof err), ARM_OK);
    probs_at(&n, &s, 3, 3, p);
    for (int a = 0; a < 5; a++) z += exp(b[a]);
    for (int a = 0; a < 5; a++) assert_true(fabs(p[a] - exp(b[a]) / z) < 1e-15);
    arm_policy_net_destroy(&n);
    free(nb.b);
}

static void test_ego_view_sees_the_cell_north_of_the_human_and_the_outside(void **state) {
    /* logit 0 = 10 * (egocentric obstacle channel at the cell north of the human, r + 1);
     * env1 has obstacles at (c 2, r 1) and (2, 2); outside the grid reads as obstacle. */
    static float w[5 * (MAPS_IN + EGO_IN)];
    const float b[5] = { 0 };
    int north = MAPS_IN + 2 * ARM_NET_EGO * ARM_NET_EGO + 7 * ARM_NET_EGO + 6;
    arm_policy_net_t n;
    arm_scenario_t s = env1();
    char err[ARM_ERRMSG_LEN];
    double p[ARM_N_ACTIONS], high = exp(10.0) / (exp(10.0) + 4.0);
    net_buf_t nb;

    (void)state;
    w[north] = 10.0f;
    nb = one_layer_net(1, MAPS_IN + EGO_IN, w, b);
    assert_int_equal(arm_policy_net_parse(&n, nb.b, nb.n, "ego", err, sizeof err), ARM_OK);
    probs_at(&n, &s, 2, 0, p); /* north (2, 1) is an obstacle */
    assert_true(fabs(p[0] - high) < 1e-12);
    probs_at(&n, &s, 0, 0, p); /* north (0, 1) is free */
    assert_true(fabs(p[0] - 0.2) < 1e-12);
    probs_at(&n, &s, 0, 6, p); /* north of the top row is outside */
    assert_true(fabs(p[0] - high) < 1e-12);
    arm_policy_net_destroy(&n);
    free(nb.b);
}

static void test_conv_kernel_row_2_reads_the_row_above(void **state) {
    /* One conv 5 -> 1: weight 1 at (input channel 3 obstacles, kernel row 2, column 1), so
     * out[r][c] = obstacle[r + 1][c]; then logit 0 = out at (c 2, r 0) = obstacle (2, 1). */
    net_buf_t nb = { malloc(NET_BUF_MAX), 0 };
    static float lin[5 * ARM_N_CELLS];
    float conv[5 * 9] = { 0 }, cb = 0.0f, lb[5] = { 0 };
    arm_policy_net_t n;
    arm_scenario_t s = env1();
    char err[ARM_ERRMSG_LEN];
    double p[ARM_N_ACTIONS], e1 = exp(1.0) / (exp(1.0) + 4.0);

    (void)state;
    assert_non_null(nb.b);
    conv[3 * 9 + 2 * 3 + 1] = 1.0f;
    lin[0 * ARM_N_CELLS + 0 * ARM_GRID + 2] = 1.0f;
    put_header(&nb, "conv 1\nconv2d 5 1 3 1 relu\n", 0, "linear 1\nlayer 49 5 none\n",
               45 + 1 + 245 + 5);
    put_f32s(&nb, conv, 45);
    put_f32s(&nb, &cb, 1);
    put_f32s(&nb, lin, 245);
    put_f32s(&nb, lb, 5);
    put_crc(&nb);
    assert_int_equal(arm_policy_net_parse(&n, nb.b, nb.n, "conv", err, sizeof err), ARM_OK);
    probs_at(&n, &s, 0, 0, p);
    assert_true(fabs(p[0] - e1) < 1e-12);
    arm_policy_net_destroy(&n);
    free(nb.b);
}

static void expect_reject(const uint8_t *buf, size_t len, int rc_want, const char *needle) {
    arm_policy_net_t n;
    char err[ARM_ERRMSG_LEN];
    int rc = arm_policy_net_parse(&n, buf, len, "bad.net", err, sizeof err);

    if (rc != rc_want || strstr(err, needle) == NULL || strncmp(err, "bad.net: ", 9) != 0)
        fail_msg("rc %d (want %d), message \"%s\" (want \"%s\")", rc, rc_want, err, needle);
    assert_null(n.params);
}

static void test_reader_rejects_each_broken_file_with_its_problem(void **state) {
    static float w[5 * (MAPS_IN + EGO_IN)];
    const float b[5] = { 0 };
    net_buf_t nb = one_layer_net(1, MAPS_IN + EGO_IN, w, b);
    uint8_t *c = malloc(nb.n);
    net_buf_t wide = { malloc(NET_BUF_MAX), 0 };

    (void)state;
    assert_non_null(c);
    memcpy(c, nb.b, nb.n);
    c[0] = 'X';
    expect_reject(c, nb.n, ARM_ERR_FORMAT, "bad magic");
    memcpy(c, nb.b, nb.n);
    c[7] = '2';
    expect_reject(c, nb.n, ARM_ERR_VERSION, "unsupported version 2");
    expect_reject(nb.b, nb.n - 10, ARM_ERR_FORMAT, "truncated");
    memcpy(c, nb.b, nb.n);
    c[nb.n - 100] ^= 0x01;
    expect_reject(c, nb.n, ARM_ERR_CHECKSUM, "checksum mismatch");
    /* the first layer must take the maps and the egocentric view: 921 inputs */
    put_header(&wide, "conv 0\n", 1, "linear 1\nlayer 920 5 none\n", 920 * 5 + 5);
    expect_reject(wide.b, wide.n, ARM_ERR_INVALID, "input is 921 wide");
    wide.n = 0;
    put_header(&wide, "conv 0\n", 1, "linear 1\nlayer 921 4 none\n", 921 * 4 + 4);
    expect_reject(wide.b, wide.n, ARM_ERR_INVALID, "5 logits");
    wide.n = 0;
    put_header(&wide, "conv 0\n", 1, "linear 1\nlayer 921 5 none\n", 7);
    expect_reject(wide.b, wide.n, ARM_ERR_INVALID, "data holds 7 floats, the layers need 4610");
    wide.n = 0;
    put_header(&wide, "conv 0\n", 1, "linear 1\nlayer 921 5 tanh\n", 4610);
    expect_reject(wide.b, wide.n, ARM_ERR_FORMAT, "bad activation \"tanh\"");
    free(wide.b);
    free(c);
    free(nb.b);
}

static void test_missing_file_is_named(void **state) {
    arm_policy_net_t n;
    char err[ARM_ERRMSG_LEN];

    (void)state;
    assert_int_equal(arm_policy_net_load(&n, "data/models/no_such.net", err, sizeof err),
                     ARM_ERR_IO);
    assert_non_null(strstr(err, "data/models/no_such.net: cannot open"));
}

/* The committed tables are armchair-tablegen's output: compiling again (here under the
 * sanitizer build's other optimization level) gives the same bytes. */
static void test_committed_tables_compile_again_byte_for_byte(void **state) {
    static const char *const scns[2] = { "env1_sparse", "env2_grouped" };
    static const char *const nets[2] = { "data/models/pi_star.net", "data/models/pi_hat.net" };
    static const char *const kinds[2] = { "human", "airl" };
    static arm_net_scratch_t scratch;
    static float probs[(1u << ARM_MAX_TARGETS) * ARM_N_CELLS * ARM_N_ACTIONS];
    char err[ARM_ERRMSG_LEN], path[256];

    (void)state;
    for (int k = 0; k < 2; k++) {
        arm_policy_net_t n;

        assert_int_equal(arm_policy_net_load(&n, nets[k], err, sizeof err), ARM_OK);
        assert_int_equal((int)n.kind, k);
        for (int i = 0; i < 2; i++) {
            arm_scenario_t s;
            size_t bytes;
            uint8_t *mine, *theirs;
            FILE *f;

            snprintf(path, sizeof path, "scenarios/%s.scn", scns[i]);
            assert_int_equal(arm_scenario_load(&s, path, err, sizeof err), ARM_OK);
            bytes = arm_policy_table_file_bytes(s.n_targets);
            mine = malloc(bytes);
            theirs = malloc(bytes + 1);
            assert_non_null(mine);
            assert_non_null(theirs);
            assert_int_equal(arm_policy_net_compile(&n, &s, &scratch, probs,
                                                    sizeof probs / sizeof probs[0], err,
                                                    sizeof err),
                             ARM_OK);
            assert_int_equal(arm_policy_table_encode(&s, (arm_policy_kind_t)k, probs, n.source,
                                                     mine, bytes, err, sizeof err),
                             ARM_OK);
            snprintf(path, sizeof path, "data/tables/%s.%s.tbl", scns[i], kinds[k]);
            f = fopen(path, "rb");
            assert_non_null(f);
            assert_int_equal(fread(theirs, 1, bytes + 1, f), bytes);
            fclose(f);
            if (memcmp(mine, theirs, bytes) != 0)
                fail_msg("%s differs from its compilation from %s", path, nets[k]);
            free(mine);
            free(theirs);
        }
        arm_policy_net_destroy(&n);
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exp_is_exp_within_two_ulp),
        cmocka_unit_test(test_bias_only_net_gives_the_softmax_of_its_biases),
        cmocka_unit_test(test_ego_view_sees_the_cell_north_of_the_human_and_the_outside),
        cmocka_unit_test(test_conv_kernel_row_2_reads_the_row_above),
        cmocka_unit_test(test_reader_rejects_each_broken_file_with_its_problem),
        cmocka_unit_test(test_missing_file_is_named),
        cmocka_unit_test(test_committed_tables_compile_again_byte_for_byte),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
