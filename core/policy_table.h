/*
 * Compiled policy tables (docs/FORMATS.md "Policy tables"): the action distribution of one
 * policy (pi* or pi_hat) for every (human cell, remaining-target set) of one layout.
 *
 * arm_policy_table_load allocates the probability array once (at most 2^8*49*5 floats);
 * lookups never allocate. arm_policy_table_destroy is NULL-safe and frees a partial load.
 */
#ifndef ARM_POLICY_TABLE_H
#define ARM_POLICY_TABLE_H

#include "core/arm_common.h"
#include "core/hash.h" /* arm_crc32, arm_fnv1a64: the table's checksums */
#include "core/scenario.h"

#define ARM_TABLE_VERSION      1
#define ARM_TABLE_HEADER_BYTES 244

typedef enum arm_policy_kind { ARM_POLICY_HUMAN = 0, ARM_POLICY_AIRL = 1 } arm_policy_kind_t;

typedef struct arm_policy_table {
    uint32_t version;
    arm_policy_kind_t kind;
    int n_targets;
    uint64_t layout_hash;
    char scenario_name[64];
    char source[64];
    float *probs; /* [2^n_targets][ARM_N_CELLS][ARM_N_ACTIONS] */
} arm_policy_table_t;

/* Load and verify path. When expect is not NULL the table must match its layout hash and
 * target count; when expect_kind >= 0 it must be of that kind. Errors name the file. */
int arm_policy_table_load(arm_policy_table_t *t, const char *path, const arm_scenario_t *expect,
                          int expect_kind, char *err, size_t errlen);

/* Same, from a buffer (used by the fuzzers and tests); name is used in messages. */
int arm_policy_table_parse(arm_policy_table_t *t, const uint8_t *buf, size_t len, const char *name,
                           const arm_scenario_t *expect, int expect_kind, char *err, size_t errlen);

/* Distribution row for (cell, remaining), or NULL when out of range. */
const float *arm_policy_table_lookup(const arm_policy_table_t *t, arm_cell_t cell,
                                     uint32_t remaining);

/* Most likely action; ties go to the lowest action index. -1 when out of range. */
int arm_policy_table_argmax(const arm_policy_table_t *t, arm_cell_t cell, uint32_t remaining);

void arm_policy_table_destroy(arm_policy_table_t *t);

/* Bytes of a table file with n_targets targets: 244 + 2^n * 49 * 5 * 4 + 4. */
size_t arm_policy_table_file_bytes(int n_targets);

/* Encode the table file of scenario s (FORMATS.md): header, probs [2^n][49][5] as given,
 * CRC-32; the name and the source note are cut to 63 bytes. len must be at least
 * arm_policy_table_file_bytes(s->n_targets). The encoded bytes are then parsed back with
 * arm_policy_table_parse (same checks as every reader), so a bad row is an error here. */
int arm_policy_table_encode(const arm_scenario_t *s, arm_policy_kind_t kind, const float *probs,
                            const char *source, uint8_t *buf, size_t len, char *err, size_t errlen);

/* Path of the table to use for scenario `name`, relative to the repository root: `given`
 * when not NULL (returned as is), else data/tables/<name>.<human|airl>.tbl, and when that is
 * not a regular file and with_fixture is set, the heuristic test fixture
 * tests/data/tables/<name>.heur.<human|airl>.tbl (which may not exist either: the loader
 * names what is missing). buf (len bytes) holds a built path. */
const char *arm_policy_table_default_path(const char *given, const char *name,
                                          arm_policy_kind_t kind, bool with_fixture, char *buf,
                                          size_t len);

/* For a table that could not be opened at its default path (rc ARM_ERR_IO and given NULL):
 * replaces err with "no <kind> table for scenario NAME: data/tables/NAME.<kind>.tbl is
 * missing; make it with: build/bin/armchair-tablegen SCENARIO_PATH" (the command that
 * compiles it, docs/FORMATS.md "Policy networks"). Otherwise leaves err as it is. */
void arm_policy_table_missing_hint(int rc, const char *given, const char *name,
                                   arm_policy_kind_t kind, const char *scenario_path, char *err,
                                   size_t errlen);

#endif /* ARM_POLICY_TABLE_H */
