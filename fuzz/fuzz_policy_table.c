/*
 * libFuzzer target: the policy-table loader (core/policy_table.c, docs/FORMATS.md "Policy
 * tables").
 *
 * Input: the bytes of a .tbl file. Each input is parsed twice:
 *   1. as it is (most mutations stop at the size, magic or CRC check);
 *   2. with its CRC-32 recomputed over the mutated bytes (when it is long enough to have
 *      one), so that the fuzzer also reaches the checks after the checksum: grid, kind,
 *      layout hash, the expected scenario and every probability row;
 *   3. as 2, with the stored layout hash first recomputed from the stored layout (so that
 *      mutated obstacles, terminal and targets get past the hash check too).
 * Pass 2 is run without an expected scenario and against scenarios/env1_sparse.scn and
 * env2_grouped.scn (read once at start), with the kind from the header.
 * Properties: never a sanitizer report or a leak (arm_policy_table_destroy after every
 * call, success or not); ARM_OK or a negative arm_err_t; a NUL-terminated message naming
 * the buffer on failure; an accepted table has n_targets in 0..8, NUL-terminated names,
 * every row finite in [0, 1] summing to 1 within 1e-4, lookups and argmax in range for
 * every (mask, cell) and NULL / -1 outside.
 */
#include "core/policy_table.h"
#include "core/scenario.h"
#include "fuzz/fuzz_common.h"

#ifndef FUZZ_REPO_ROOT
#define FUZZ_REPO_ROOT "."
#endif

#define FUZZ_TBL_NAME "fuzz.tbl"

static arm_scenario_t g_scn[2];
static int g_n_scn;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc;
    (void)argv;
    static const char *files[] = { "scenarios/env1_sparse.scn", "scenarios/env2_grouped.scn" };
    for (int i = 0; i < 2; i++) {
        char path[1024], err[ARM_ERRMSG_LEN];
        snprintf(path, sizeof path, "%s/%s", FUZZ_REPO_ROOT, files[i]);
        if (arm_scenario_load(&g_scn[g_n_scn], path, err, sizeof err) == ARM_OK)
            g_n_scn++;
        else
            fprintf(stderr, "fuzz_policy_table: %s (continuing without it)\n", err);
    }
    return 0;
}

static void check_table(const arm_policy_table_t *t, const arm_scenario_t *expect,
                        int expect_kind) {
    FUZZ_CHECK(t->n_targets >= 0 && t->n_targets <= ARM_MAX_TARGETS, "n_targets %d", t->n_targets);
    FUZZ_CHECK(t->probs != NULL, "accepted table without probabilities");
    FUZZ_CHECK(t->kind == ARM_POLICY_HUMAN || t->kind == ARM_POLICY_AIRL, "kind %d", (int)t->kind);
    if (expect_kind >= 0)
        FUZZ_CHECK((int)t->kind == expect_kind, "kind %d, expected %d", (int)t->kind, expect_kind);
    if (expect != NULL) {
        FUZZ_CHECK(t->layout_hash == arm_scenario_layout_hash(expect), "layout hash");
        FUZZ_CHECK(t->n_targets == expect->n_targets, "target count");
    }
    FUZZ_CHECK(memchr(t->scenario_name, '\0', sizeof t->scenario_name) != NULL,
               "scenario name not terminated");
    FUZZ_CHECK(memchr(t->source, '\0', sizeof t->source) != NULL, "source not terminated");
    uint32_t n_masks = 1u << t->n_targets;
    for (uint32_t m = 0; m < n_masks; m++) {
        for (int i = 0; i < ARM_N_CELLS; i++) {
            arm_cell_t a = arm_cell_from_index(i);
            const float *p = arm_policy_table_lookup(t, a, m);
            FUZZ_CHECK(p != NULL, "no row for (mask %u, cell %d)", m, i);
            double sum = 0.0;
            for (int k = 0; k < ARM_N_ACTIONS; k++) {
                FUZZ_CHECK(isfinite(p[k]) && p[k] >= 0.0f && p[k] <= 1.0f,
                           "probability %g at (mask %u, cell %d, action %d)", p[k], m, i, k);
                sum += p[k];
            }
            FUZZ_CHECK(fabs(sum - 1.0) <= 1e-4, "row (mask %u, cell %d) sums to %.9g", m, i, sum);
            int am = arm_policy_table_argmax(t, a, m);
            FUZZ_CHECK(am >= 0 && am < ARM_N_ACTIONS, "argmax %d", am);
            for (int k = 0; k < am; k++)
                FUZZ_CHECK(p[k] < p[am], "argmax is not the first maximum");
        }
    }
    const arm_cell_t outside[] = { { -1, 0 }, { 0, -1 }, { 7, 0 }, { 0, 7 }, { 1000000, 3 } };
    for (size_t j = 0; j < sizeof outside / sizeof outside[0]; j++) {
        FUZZ_CHECK(arm_policy_table_lookup(t, outside[j], 0) == NULL, "lookup outside the grid");
        FUZZ_CHECK(arm_policy_table_argmax(t, outside[j], 0) == -1, "argmax outside the grid");
    }
    FUZZ_CHECK(arm_policy_table_lookup(t, (arm_cell_t){ 0, 0 }, n_masks) == NULL,
               "lookup with a mask beyond the targets");
    FUZZ_CHECK(arm_policy_table_lookup(t, (arm_cell_t){ 0, 0 }, 0xFFFFFFFFu) == NULL,
               "lookup with mask 0xffffffff");
}

static void put_le32(uint8_t *p, uint32_t v) {
    for (int i = 0; i < 4; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static void fix_crc(uint8_t *buf, size_t size) {
    put_le32(buf + size - 4, arm_crc32(buf, size - 4));
}

/* The FNV-1a 64 layout hash of FORMATS.md over the header's own layout fields. */
static void fix_hash(uint8_t *buf) {
    uint8_t lay[2 + ARM_N_CELLS + 2 + 1 + 3 * ARM_MAX_TARGETS];
    size_t k = 0;
    uint32_t n_t = (uint32_t)buf[28] | (uint32_t)buf[29] << 8 | (uint32_t)buf[30] << 16 |
                   (uint32_t)buf[31] << 24;
    if (n_t > ARM_MAX_TARGETS) return;
    lay[k++] = ARM_GRID;
    lay[k++] = ARM_GRID;
    memcpy(lay + k, buf + 40, ARM_N_CELLS);
    k += ARM_N_CELLS;
    lay[k++] = buf[89];
    lay[k++] = buf[90];
    lay[k++] = (uint8_t)n_t;
    memcpy(lay + k, buf + 91, 3 * n_t);
    k += 3 * n_t;
    uint64_t h = arm_fnv1a64(lay, k);
    put_le32(buf + 32, (uint32_t)h);
    put_le32(buf + 36, (uint32_t)(h >> 32));
}

static int parse_once(const uint8_t *buf, size_t len, const arm_scenario_t *expect,
                      int expect_kind) {
    arm_policy_table_t t;
    char err[ARM_ERRMSG_LEN];
    memset(&t, 0x5A, sizeof t);
    int rc =
        arm_policy_table_parse(&t, buf, len, FUZZ_TBL_NAME, expect, expect_kind, err, sizeof err);
    FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "return code %d", rc);
    fuzz_check_errmsg(err, sizeof err);
    if (rc == ARM_OK)
        check_table(&t, expect, expect_kind);
    else
        FUZZ_CHECK(strncmp(err, FUZZ_TBL_NAME ": ", strlen(FUZZ_TBL_NAME) + 2) == 0,
                   "message does not name the table: '%s'", err);
    arm_policy_table_destroy(&t);
    arm_policy_table_destroy(&t); /* idempotent after destroy */

    /* Same result with a tiny message buffer and with none. */
    char tiny[5];
    FUZZ_CHECK(arm_policy_table_parse(&t, buf, len, FUZZ_TBL_NAME, expect, expect_kind, tiny,
                                      sizeof tiny) == rc,
               "tiny buffer changed the result");
    fuzz_check_errmsg(tiny, sizeof tiny);
    arm_policy_table_destroy(&t);
    FUZZ_CHECK(arm_policy_table_parse(&t, buf, len, FUZZ_TBL_NAME, expect, expect_kind, NULL, 0) ==
                   rc,
               "no buffer changed the result");
    arm_policy_table_destroy(&t);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    /* Exact-size heap copy: ASan sees any read past the end. */
    uint8_t *buf = malloc(size ? size : 1);
    FUZZ_CHECK(buf != NULL, "malloc");
    if (size) memcpy(buf, data, size);

    parse_once(buf, size, NULL, -1);

    if (size >= ARM_TABLE_HEADER_BYTES + 4) {
        for (int pass = 2; pass <= 3; pass++) {
            if (pass == 3) fix_hash(buf);
            fix_crc(buf, size);
            int kind = buf[12] & 1;
            int rc = parse_once(buf, size, NULL, -1);
            if (rc == ARM_OK || rc == ARM_ERR_MISMATCH || rc == ARM_ERR_RANGE ||
                rc == ARM_ERR_INVALID) {
                parse_once(buf, size, NULL, kind);
                for (int i = 0; i < g_n_scn; i++) parse_once(buf, size, &g_scn[i], kind);
            }
        }
    }
    free(buf);
    return 0;
}
