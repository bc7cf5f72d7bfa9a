/*
 * libFuzzer target: the ARMNET reader and the forward pass (core/policy_net.c,
 * docs/FORMATS.md "Policy networks").
 *
 * Input: the bytes of a .net file. Parsed as it is, then with its CRC-32 recomputed over the
 * mutated bytes (so mutations reach the checks after the checksum and the forward pass).
 * Properties: never a sanitizer report or a leak; ARM_OK or a negative arm_err_t; a
 * NUL-terminated message naming the buffer on failure; an accepted net has consistent
 * sizes (every layer's input is the previous output, the first takes the maps and the ego
 * view, the last gives 5 logits, its parameters are the file's); its action distribution
 * at three cells of scenarios/env1_sparse.scn is, when finite, in [0, 1] and sums to 1
 * within 1e-9 (a non-finite one is what arm_policy_net_compile rejects).
 */
#include "core/mdp.h"
#include "core/policy_net.h"
#include "core/scenario.h"
#include "fuzz/fuzz_common.h"

#ifndef FUZZ_REPO_ROOT
#define FUZZ_REPO_ROOT "."
#endif

#define FUZZ_NET_NAME "fuzz.net"

static arm_scenario_t g_scn;
static bool g_have_scn;
static arm_net_scratch_t g_scratch;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc;
    (void)argv;
    char path[1024], err[ARM_ERRMSG_LEN];
    snprintf(path, sizeof path, "%s/scenarios/env1_sparse.scn", FUZZ_REPO_ROOT);
    g_have_scn = arm_scenario_load(&g_scn, path, err, sizeof err) == ARM_OK;
    if (!g_have_scn)
        fprintf(stderr, "fuzz_policy_net: %s (continuing without the forward pass)\n", err);
    return 0;
}

static void check_net(const arm_policy_net_t *n) {
    size_t params = 0;
    int width = ARM_N_CHANNELS;
    FUZZ_CHECK(n->n_conv >= 0 && n->n_conv <= ARM_NET_MAX_CONV, "n_conv %d", n->n_conv);
    FUZZ_CHECK(n->n_linear >= 1 && n->n_linear <= ARM_NET_MAX_LINEAR, "n_linear %d", n->n_linear);
    for (int i = 0; i < n->n_conv; i++) {
        FUZZ_CHECK(n->conv[i].n_in == width, "conv %d input %d, expected %d", i, n->conv[i].n_in,
                   width);
        width = n->conv[i].n_out;
        params += (size_t)n->conv[i].n_out * ((size_t)n->conv[i].n_in * 9u + 1u);
    }
    width = width * ARM_N_CELLS + (n->ego ? ARM_NET_EGO_CHANNELS * ARM_NET_EGO * ARM_NET_EGO : 0);
    for (int i = 0; i < n->n_linear; i++) {
        FUZZ_CHECK(n->linear[i].n_in == width, "layer %d input %d, expected %d", i,
                   n->linear[i].n_in, width);
        FUZZ_CHECK(n->linear[i].n_out >= 1 && n->linear[i].n_out <= ARM_NET_MAX_WIDTH,
                   "layer %d output %d", i, n->linear[i].n_out);
        width = n->linear[i].n_out;
        params += (size_t)n->linear[i].n_out * ((size_t)n->linear[i].n_in + 1u);
    }
    FUZZ_CHECK(width == ARM_N_ACTIONS, "last layer gives %d", width);
    FUZZ_CHECK(params == n->n_params, "parameters %zu, the layers need %zu", n->n_params, params);
    FUZZ_CHECK(memchr(n->name, '\0', sizeof n->name) && memchr(n->source, '\0', sizeof n->source),
               "text not terminated");
}

static void parse_once(const uint8_t *buf, size_t len) {
    arm_policy_net_t n;
    char err[ARM_ERRMSG_LEN];
    memset(&n, 0x5A, sizeof n);
    int rc = arm_policy_net_parse(&n, buf, len, FUZZ_NET_NAME, err, sizeof err);
    FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "return code %d", rc);
    if (rc != ARM_OK) {
        fuzz_check_errmsg(err, sizeof err);
        FUZZ_CHECK(strncmp(err, FUZZ_NET_NAME ": ", strlen(FUZZ_NET_NAME) + 2) == 0,
                   "message does not name the file: '%s'", err);
        FUZZ_CHECK(n.params == NULL, "params kept after a failure");
        return;
    }
    check_net(&n);
    if (g_have_scn) {
        /* a few states (the whole table is the compiler's job, tested in tests/core) */
        static const int cells[] = { 0, 24, 48 };
        arm_mdp_env_t env;
        arm_mdp_env_from_scenario(&env, &g_scn);
        for (size_t k = 0; k < sizeof cells / sizeof cells[0]; k++) {
            arm_mdp_state_t st = { arm_cell_from_index(cells[k]), (1u << g_scn.n_targets) - 1u, 0,
                                   false };
            float maps[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];
            double p[ARM_N_ACTIONS], sum = 0.0;
            bool finite = true;
            arm_mdp_features(&env, &st, maps);
            arm_policy_net_probs(&n, maps, &g_scratch, p);
            for (int a = 0; a < ARM_N_ACTIONS; a++) {
                finite = finite && isfinite(p[a]);
                sum += p[a];
            }
            if (!finite) continue; /* the compiler reports it (ARM_ERR_INVALID) */
            for (int a = 0; a < ARM_N_ACTIONS; a++)
                FUZZ_CHECK(p[a] >= 0.0 && p[a] <= 1.0, "probability %g", p[a]);
            FUZZ_CHECK(fabs(sum - 1.0) <= 1e-9, "cell %d sums to %.17g", cells[k], sum);
        }
    }
    arm_policy_net_destroy(&n);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    parse_once(data, size);
    if (size >= 4) {
        uint8_t *copy = malloc(size);
        if (copy == NULL) return 0;
        memcpy(copy, data, size);
        uint32_t c = arm_crc32(copy, size - 4);
        for (int i = 0; i < 4; i++) copy[size - 4 + (size_t)i] = (uint8_t)(c >> (8 * i));
        parse_once(copy, size);
        free(copy);
    }
    return 0;
}
