/*
 * Policy tables (docs/FORMATS.md "Policy tables"): a checked little-endian loader (its
 * checksums: core/hash.c). Checks run in the documented order; every message is
 * "PATH: problem".
 */
#include "core/policy_table.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define TBL_OFF_MAGIC    0
#define TBL_OFF_VERSION  8
#define TBL_OFF_KIND     12
#define TBL_OFF_COLS     16
#define TBL_OFF_ROWS     20
#define TBL_OFF_ACTIONS  24
#define TBL_OFF_NTARGETS 28
#define TBL_OFF_HASH     32
#define TBL_OFF_OBSTACLE 40
#define TBL_OFF_TERMINAL 89
#define TBL_OFF_TARGETS  91
#define TBL_OFF_NAME     115
#define TBL_OFF_SOURCE   179
#define TBL_TEXT_LEN     64
#define TBL_CRC_BYTES    4
#define TBL_MIN_BYTES    (ARM_TABLE_HEADER_BYTES + TBL_CRC_BYTES)
#define TBL_ROW_FLOATS   ARM_N_ACTIONS
#define TBL_MASK_FLOATS  (ARM_N_CELLS * ARM_N_ACTIONS)
/* Largest valid file: 2^8 masks: 248 + 256 * 980 = 251128 bytes. */
#define TBL_MAX_BYTES   (TBL_MIN_BYTES + (1u << ARM_MAX_TARGETS) * TBL_MASK_FLOATS * 4u)
#define TBL_ROW_SUM_TOL 1e-4
#define TBL_UNUSED      0xFF

static const uint8_t tbl_magic[8] = { 'A', 'R', 'M', 'T', 'B', 'L', 0, 0 };

static uint32_t rd_u32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint64_t rd_u64(const uint8_t *p) {
    return (uint64_t)rd_u32(p) | (uint64_t)rd_u32(p + 4) << 32;
}

static float rd_f32(const uint8_t *p) {
    uint32_t u = rd_u32(p);
    float f;

    memcpy(&f, &u, sizeof f);
    return f;
}

static const char *kind_name(uint32_t k) {
    return k == ARM_POLICY_HUMAN ? "human" : k == ARM_POLICY_AIRL ? "airl" : "unknown";
}

/* Hash of the layout stored in the header, or false when the bytes are not a layout. */
static bool stored_layout_hash(const uint8_t *buf, uint32_t nt, uint64_t *hash) {
    uint8_t lay[2 + ARM_N_CELLS + 2 + 1 + 3 * ARM_MAX_TARGETS];
    size_t n = 0;
    uint32_t i;

    lay[n++] = ARM_GRID;
    lay[n++] = ARM_GRID;
    for (i = 0; i < ARM_N_CELLS; i++) {
        uint8_t o = buf[TBL_OFF_OBSTACLE + i];

        if (o > 1) return false;
        lay[n++] = o;
    }
    if (buf[TBL_OFF_TERMINAL] >= ARM_GRID || buf[TBL_OFF_TERMINAL + 1] >= ARM_GRID) return false;
    lay[n++] = buf[TBL_OFF_TERMINAL];
    lay[n++] = buf[TBL_OFF_TERMINAL + 1];
    lay[n++] = (uint8_t)nt;
    for (i = 0; i < ARM_MAX_TARGETS; i++) {
        const uint8_t *e = buf + TBL_OFF_TARGETS + 3 * i;

        if (i < nt) {
            if (e[0] > 1 || e[1] >= ARM_GRID || e[2] >= ARM_GRID) return false;
            lay[n++] = e[0];
            lay[n++] = e[1];
            lay[n++] = e[2];
        } else if (e[0] != TBL_UNUSED || e[1] != TBL_UNUSED || e[2] != TBL_UNUSED) {
            return false;
        }
    }
    *hash = arm_fnv1a64(lay, n);
    return true;
}

static void copy_text(char *dst, const uint8_t *src) {
    memcpy(dst, src, TBL_TEXT_LEN);
    dst[TBL_TEXT_LEN - 1] = '\0';
}

/* avail bytes of buf are present; total is the real size (avail < total only when the file
 * is larger than any valid table). */
static int tbl_check(arm_policy_table_t *t, const uint8_t *buf, size_t avail, size_t total,
                     const char *name, const arm_scenario_t *expect, int expect_kind, char *err,
                     size_t errlen) {
    uint32_t version, kind, nt, n_masks, m, crc_stored, crc;
    uint64_t hash, own_hash;
    size_t expect_len, n_floats, i;
    char tname[TBL_TEXT_LEN];
    float *probs;

    if (total < TBL_MIN_BYTES || avail < TBL_MIN_BYTES)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                        "truncated: %zu bytes (a table has at least %u)", total,
                        (unsigned)TBL_MIN_BYTES);
    if (memcmp(buf + TBL_OFF_MAGIC, tbl_magic, sizeof tbl_magic) != 0)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "bad magic (not a policy table)");
    version = rd_u32(buf + TBL_OFF_VERSION);
    if (version != ARM_TABLE_VERSION)
        return arm_errf(err, errlen, ARM_ERR_VERSION, name, "unsupported version %u (expected %d)",
                        version, ARM_TABLE_VERSION);
    nt = rd_u32(buf + TBL_OFF_NTARGETS);
    if (nt > ARM_MAX_TARGETS)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "bad n_targets %u (at most %d)", nt,
                        ARM_MAX_TARGETS);
    n_masks = 1u << nt;
    n_floats = (size_t)n_masks * TBL_MASK_FLOATS;
    expect_len = TBL_MIN_BYTES + n_floats * 4u;
    if (total < expect_len)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "truncated: %zu bytes, expected %zu",
                        total, expect_len);
    if (total != expect_len || avail != total)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "wrong size: %zu bytes, expected %zu",
                        total, expect_len);
    crc_stored = rd_u32(buf + total - TBL_CRC_BYTES);
    crc = arm_crc32(buf, total - TBL_CRC_BYTES);
    if (crc != crc_stored)
        return arm_errf(err, errlen, ARM_ERR_CHECKSUM, name,
                        "checksum mismatch (stored 0x%08x, computed 0x%08x)", crc_stored, crc);
    if (rd_u32(buf + TBL_OFF_COLS) != ARM_GRID || rd_u32(buf + TBL_OFF_ROWS) != ARM_GRID ||
        rd_u32(buf + TBL_OFF_ACTIONS) != ARM_N_ACTIONS)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                        "grid %u x %u with %u actions, expected 7 x 7 with 5",
                        rd_u32(buf + TBL_OFF_COLS), rd_u32(buf + TBL_OFF_ROWS),
                        rd_u32(buf + TBL_OFF_ACTIONS));
    kind = rd_u32(buf + TBL_OFF_KIND);
    if (kind != ARM_POLICY_HUMAN && kind != ARM_POLICY_AIRL)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "bad kind %u (0 human, 1 airl)", kind);
    if (expect_kind >= 0 && kind != (uint32_t)expect_kind)
        return arm_errf(err, errlen, ARM_ERR_MISMATCH, name,
                        "wrong kind: table holds the %s policy, expected %s", kind_name(kind),
                        kind_name((uint32_t)expect_kind));
    hash = rd_u64(buf + TBL_OFF_HASH);
    copy_text(tname, buf + TBL_OFF_NAME);
    if (!stored_layout_hash(buf, nt, &own_hash) || own_hash != hash)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                        "corrupt layout: the stored layout does not give the stored hash "
                        "0x%016llx",
                        (unsigned long long)hash);
    if (expect != NULL) {
        uint64_t want = arm_scenario_layout_hash(expect);

        if (want != hash || (uint32_t)expect->n_targets != nt)
            return arm_errf(err, errlen, ARM_ERR_MISMATCH, name,
                            "table is for scenario %s (hash 0x%016llx), not %s (hash 0x%016llx)",
                            tname, (unsigned long long)hash, expect->name,
                            (unsigned long long)want);
    }
    for (m = 0; m < n_masks; m++) {
        for (i = 0; i < ARM_N_CELLS; i++) {
            const uint8_t *row = buf + ARM_TABLE_HEADER_BYTES +
                                 ((size_t)m * TBL_MASK_FLOATS + i * TBL_ROW_FLOATS) * 4u;
            double sum = 0.0;
            int a;

            for (a = 0; a < ARM_N_ACTIONS; a++) {
                float p = rd_f32(row + 4u * (size_t)a);

                if (!isfinite(p) || p < 0.0f || p > 1.0f)
                    return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                                    "bad probability %g at (mask %u, cell %zu, action %d)",
                                    (double)p, m, i, a);
                sum += (double)p;
            }
            if (fabs(sum - 1.0) > TBL_ROW_SUM_TOL)
                return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                                "row (mask %u, cell %zu) sums to %.9g, not 1 within 1e-4", m, i,
                                sum);
        }
    }

    probs = malloc(n_floats * sizeof *probs);
    if (probs == NULL)
        return arm_errf(err, errlen, ARM_ERR_NOMEM, name, "out of memory (%zu floats)", n_floats);
    for (i = 0; i < n_floats; i++) probs[i] = rd_f32(buf + ARM_TABLE_HEADER_BYTES + 4u * i);
    t->version = version;
    t->kind = (arm_policy_kind_t)kind;
    t->n_targets = (int)nt;
    t->layout_hash = hash;
    memcpy(t->scenario_name, tname, sizeof t->scenario_name);
    copy_text(t->source, buf + TBL_OFF_SOURCE);
    t->probs = probs;
    return ARM_OK;
}

int arm_policy_table_parse(arm_policy_table_t *t, const uint8_t *buf, size_t len, const char *name,
                           const arm_scenario_t *expect, int expect_kind, char *err,
                           size_t errlen) {
    memset(t, 0, sizeof *t);
    if (err != NULL && errlen > 0) err[0] = '\0';
    if (name == NULL) name = "<buffer>";
    if (buf == NULL && len > 0) return arm_errf(err, errlen, ARM_ERR_INVALID, name, "no buffer");
    return tbl_check(t, buf, len, len, name, expect, expect_kind, err, errlen);
}

int arm_policy_table_load(arm_policy_table_t *t, const char *path, const arm_scenario_t *expect,
                          int expect_kind, char *err, size_t errlen) {
    uint8_t *buf;
    size_t total = 0, avail;
    FILE *f;
    int rc;

    memset(t, 0, sizeof *t);
    if (err != NULL && errlen > 0) err[0] = '\0';
    if (path == NULL) return arm_errf(err, errlen, ARM_ERR_INVALID, "<null>", "no path");
    f = fopen(path, "rb");
    if (f == NULL)
        return arm_errf(err, errlen, ARM_ERR_IO, path, "cannot open: %s", strerror(errno));
    buf = malloc(TBL_MAX_BYTES + 1);
    if (buf == NULL) {
        fclose(f);
        return arm_errf(err, errlen, ARM_ERR_NOMEM, path, "out of memory");
    }
    /* Read up to one byte past the largest valid table, then count the rest. */
    avail = fread(buf, 1, TBL_MAX_BYTES + 1, f);
    total = avail;
    if (avail == TBL_MAX_BYTES + 1) {
        uint8_t skip[4096];
        size_t k;

        while ((k = fread(skip, 1, sizeof skip, f)) > 0) total += k;
    }
    if (ferror(f)) {
        rc = arm_errf(err, errlen, ARM_ERR_IO, path, "cannot read: %s", strerror(errno));
        fclose(f);
        free(buf);
        return rc;
    }
    fclose(f);
    rc = tbl_check(t, buf, avail, total, path, expect, expect_kind, err, errlen);
    free(buf);
    return rc;
}

const float *arm_policy_table_lookup(const arm_policy_table_t *t, arm_cell_t cell,
                                     uint32_t remaining) {
    if (t == NULL || t->probs == NULL || !arm_cell_in_grid(cell) || t->n_targets < 0 ||
        t->n_targets > ARM_MAX_TARGETS || remaining >= (1u << t->n_targets))
        return NULL;
    return t->probs +
           ((size_t)remaining * TBL_MASK_FLOATS + (size_t)arm_cell_index(cell) * TBL_ROW_FLOATS);
}

int arm_policy_table_argmax(const arm_policy_table_t *t, arm_cell_t cell, uint32_t remaining) {
    const float *p = arm_policy_table_lookup(t, cell, remaining);
    int a, best = 0;

    if (p == NULL) return -1;
    for (a = 1; a < ARM_N_ACTIONS; a++)
        if (p[a] > p[best]) best = a;
    return best;
}

void arm_policy_table_destroy(arm_policy_table_t *t) {
    if (t == NULL) return;
    free(t->probs);
    t->probs = NULL;
}

const char *arm_policy_table_default_path(const char *given, const char *name,
                                          arm_policy_kind_t kind, bool with_fixture, char *buf,
                                          size_t len) {
    if (given) return given;
    const char *k = kind == ARM_POLICY_HUMAN ? "human" : "airl";
    snprintf(buf, len, "data/tables/%s.%s.tbl", name, k);
    struct stat st;
    if (!with_fixture || (stat(buf, &st) == 0 && S_ISREG(st.st_mode))) return buf;
    snprintf(buf, len, "tests/data/tables/%s.heur.%s.tbl", name, k);
    return buf;
}

size_t arm_policy_table_file_bytes(int n_targets) {
    if (n_targets < 0 || n_targets > ARM_MAX_TARGETS) return 0;
    return TBL_MIN_BYTES + ((size_t)1 << n_targets) * TBL_MASK_FLOATS * 4u;
}

static void wr_u32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void wr_text(uint8_t *dst, const char *s) {
    size_t n = s != NULL ? strlen(s) : 0;

    memset(dst, 0, TBL_TEXT_LEN);
    memcpy(dst, s, n < TBL_TEXT_LEN - 1 ? n : TBL_TEXT_LEN - 1);
}

int arm_policy_table_encode(const arm_scenario_t *s, arm_policy_kind_t kind, const float *probs,
                            const char *source, uint8_t *buf, size_t len, char *err,
                            size_t errlen) {
    size_t total = arm_policy_table_file_bytes(s->n_targets), k, n_floats;
    uint64_t h;
    arm_policy_table_t check = { 0 };
    int i, rc;

    if (total == 0)
        return arm_errf(err, errlen, ARM_ERR_CAPACITY, s->name, "bad n_targets %d (at most %d)",
                        s->n_targets, ARM_MAX_TARGETS);
    if (len < total)
        return arm_errf(err, errlen, ARM_ERR_CAPACITY, s->name,
                        "buffer of %zu bytes, the table needs %zu", len, total);
    memset(buf, 0, ARM_TABLE_HEADER_BYTES);
    memcpy(buf + TBL_OFF_MAGIC, tbl_magic, sizeof tbl_magic);
    wr_u32(buf + TBL_OFF_VERSION, ARM_TABLE_VERSION);
    wr_u32(buf + TBL_OFF_KIND, (uint32_t)kind);
    wr_u32(buf + TBL_OFF_COLS, ARM_GRID);
    wr_u32(buf + TBL_OFF_ROWS, ARM_GRID);
    wr_u32(buf + TBL_OFF_ACTIONS, ARM_N_ACTIONS);
    wr_u32(buf + TBL_OFF_NTARGETS, (uint32_t)s->n_targets);
    h = arm_scenario_layout_hash(s);
    wr_u32(buf + TBL_OFF_HASH, (uint32_t)h);
    wr_u32(buf + TBL_OFF_HASH + 4, (uint32_t)(h >> 32));
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index(i);

        buf[TBL_OFF_OBSTACLE + i] = s->obstacle[a.r][a.c] ? 1 : 0;
    }
    buf[TBL_OFF_TERMINAL] = (uint8_t)s->terminal.c;
    buf[TBL_OFF_TERMINAL + 1] = (uint8_t)s->terminal.r;
    memset(buf + TBL_OFF_TARGETS, TBL_UNUSED, 3 * ARM_MAX_TARGETS);
    for (i = 0; i < s->n_targets; i++) {
        buf[TBL_OFF_TARGETS + 3 * i] = (uint8_t)s->targets[i].type;
        buf[TBL_OFF_TARGETS + 3 * i + 1] = (uint8_t)s->targets[i].cell.c;
        buf[TBL_OFF_TARGETS + 3 * i + 2] = (uint8_t)s->targets[i].cell.r;
    }
    wr_text(buf + TBL_OFF_NAME, s->name);
    wr_text(buf + TBL_OFF_SOURCE, source);
    n_floats = ((size_t)1 << s->n_targets) * TBL_MASK_FLOATS;
    for (k = 0; k < n_floats; k++) {
        uint32_t u;

        memcpy(&u, &probs[k], sizeof u);
        wr_u32(buf + ARM_TABLE_HEADER_BYTES + 4u * k, u);
    }
    wr_u32(buf + total - TBL_CRC_BYTES, arm_crc32(buf, total - TBL_CRC_BYTES));
    rc = arm_policy_table_parse(&check, buf, total, s->name, s, (int)kind, err, errlen);
    arm_policy_table_destroy(&check);
    return rc;
}

void arm_policy_table_missing_hint(int rc, const char *given, const char *name,
                                   arm_policy_kind_t kind, const char *scenario_path, char *err,
                                   size_t errlen) {
    const char *k = kind == ARM_POLICY_HUMAN ? "human" : "airl";

    if (rc != ARM_ERR_IO || given != NULL || err == NULL || errlen == 0) return;
    snprintf(err, errlen,
             "no %s table for scenario %s: data/tables/%s.%s.tbl is missing; make it with: "
             "build/bin/armchair-tablegen %s",
             k, name, name, k, scenario_path != NULL ? scenario_path : "SCENARIO.scn");
}
