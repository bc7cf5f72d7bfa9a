/*
 * Policy networks (docs/FORMATS.md "Policy networks"): the ARMNET reader, a forward pass in
 * one fixed binary64 order, and the table compiler. Built with -ffp-contract=off
 * (mk/tables.mk); the pragma says the same to clang (gcc ignores it, with a warning).
 */
#include "core/policy_net.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/hash.h"
#include "core/mdp.h"

#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "policy_net.c needs FLT_EVAL_METHOD 0 (binary64 evaluated as binary64)"
#endif

#define NET_MAGIC_LINE  "ARMNET"
#define NET_LINE_MAX    256
#define NET_CRC_BYTES   4
#define NET_MAX_BYTES   ((size_t)ARM_NET_MAX_FLOATS * 4u + 65536u)
#define NET_KERNEL      3
#define NET_LEAKY_SLOPE 0.01

/* ---- exp ------------------------------------------------------------------------------ */

double arm_net_exp(double x) {
    /* x = k ln2 + r, |r| <= ln2/2; ln2 split so that k * LN2_HI is exact (fdlibm). */
    static const double LN2_HI = 6.93147180369123816490e-01;
    static const double LN2_LO = 1.90821492927058770002e-10;
    static const double INV_LN2 = 1.44269504088896338700e+00;
    double k, r, p;
    int i;

    if (!(x <= 0.0)) return x != x ? x : 1.0; /* NaN stays NaN; callers pass x <= 0 only */
    if (x < -700.0) return 0.0;
    k = floor(x * INV_LN2 + 0.5);
    r = (x - k * LN2_HI) - k * LN2_LO;
    /* Taylor series to degree 14 by Horner (|error| < 1e-17 on |r| <= 0.35). */
    p = 1.0;
    for (i = 14; i >= 1; i--) p = 1.0 + p * r / (double)i;
    return ldexp(p, (int)k);
}

/* ---- reading ---------------------------------------------------------------------------- */

typedef struct net_reader {
    const uint8_t *buf;
    size_t len, pos;
    int line_no;
    char line[NET_LINE_MAX];
} net_reader_t;

/* Next header line into r->line (without the newline); false at the end of the buffer or
 * on an over-long or non-text line. */
static bool next_line(net_reader_t *r) {
    size_t n = 0;

    r->line_no++;
    while (r->pos < r->len) {
        uint8_t ch = r->buf[r->pos++];

        if (ch == '\n') {
            r->line[n] = '\0';
            return true;
        }
        if (ch < 0x20 || ch > 0x7e || n + 1 >= sizeof r->line) return false;
        r->line[n++] = (char)ch;
    }
    return false;
}

static arm_net_act_t parse_act(const char *s, bool *ok) {
    *ok = true;
    if (strcmp(s, "relu") == 0) return ARM_NET_ACT_RELU;
    if (strcmp(s, "leaky_relu_0.01") == 0) return ARM_NET_ACT_LEAKY_RELU;
    if (strcmp(s, "none") == 0) return ARM_NET_ACT_NONE;
    *ok = false;
    return ARM_NET_ACT_NONE;
}

/* Copy the text after "KEY " into dst (at most len-1 characters). */
static bool take_text(const char *line, const char *key, char *dst, size_t len) {
    size_t k = strlen(key);

    if (strncmp(line, key, k) != 0 || line[k] != ' ' || line[k + 1] == '\0' ||
        strlen(line + k + 1) >= len)
        return false;
    strcpy(dst, line + k + 1);
    return true;
}

#define HDR_FAIL(...)                                                  \
    do {                                                               \
        rc = arm_errf(err, errlen, ARM_ERR_FORMAT, name, __VA_ARGS__); \
        goto fail;                                                     \
    } while (0)

int arm_policy_net_parse(arm_policy_net_t *n, const uint8_t *buf, size_t len, const char *name,
                         char *err, size_t errlen) {
    net_reader_t r = { buf, len, 0, 0, { 0 } };
    char word[32], act[32], tail[8];
    unsigned u1, u2, u3, u4;
    unsigned long n_floats;
    size_t need, off;
    uint32_t crc_file, crc;
    int rc, i, width, in_width;

    memset(n, 0, sizeof *n);
    if (buf == NULL || len < NET_CRC_BYTES)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name, "truncated: %zu bytes", len);
    if (!next_line(&r) || sscanf(r.line, "ARMNET %u%7s", &u1, tail) != 1 ||
        strncmp(r.line, NET_MAGIC_LINE " ", 7) != 0)
        return arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                        "bad magic (not an ARMNET policy network; line 1 must be \"ARMNET 1\")");
    if (u1 != ARM_NET_VERSION)
        return arm_errf(err, errlen, ARM_ERR_VERSION, name, "unsupported version %u (expected %d)",
                        u1, ARM_NET_VERSION);
    n->version = u1;
    if (!next_line(&r) || !take_text(r.line, "name", n->name, sizeof n->name))
        HDR_FAIL("line %d: expected \"name NAME\" (at most %d characters)", r.line_no,
                 ARM_NET_TEXT_LEN - 1);
    if (!next_line(&r) || sscanf(r.line, "kind %31s%7s", word, tail) != 1)
        HDR_FAIL("line %d: expected \"kind human|airl\"", r.line_no);
    if (strcmp(word, "human") == 0)
        n->kind = ARM_POLICY_HUMAN;
    else if (strcmp(word, "airl") == 0)
        n->kind = ARM_POLICY_AIRL;
    else
        HDR_FAIL("line %d: bad kind \"%s\" (human or airl)", r.line_no, word);
    if (!next_line(&r) || !take_text(r.line, "source", n->source, sizeof n->source))
        HDR_FAIL("line %d: expected \"source NOTE\" (at most %d characters)", r.line_no,
                 ARM_NET_TEXT_LEN - 1);
    if (!next_line(&r) ||
        !take_text(r.line, "weights_sha256", n->weights_sha256, sizeof n->weights_sha256) ||
        strlen(n->weights_sha256) != 64 || strspn(n->weights_sha256, "0123456789abcdef") != 64)
        HDR_FAIL("line %d: expected \"weights_sha256\" and 64 lower-case hex digits", r.line_no);
    if (!next_line(&r) || strcmp(r.line, "input maps 5 7 7") != 0)
        HDR_FAIL("line %d: expected \"input maps 5 7 7\" (the five feature maps)", r.line_no);
    if (!next_line(&r) || sscanf(r.line, "conv %u%7s", &u1, tail) != 1)
        HDR_FAIL("line %d: expected \"conv N\"", r.line_no);
    if (u1 > ARM_NET_MAX_CONV) {
        rc = arm_errf(err, errlen, ARM_ERR_CAPACITY, name, "line %d: %u conv layers (at most %d)",
                      r.line_no, u1, ARM_NET_MAX_CONV);
        goto fail;
    }
    n->n_conv = (int)u1;
    width = ARM_N_CHANNELS;
    for (i = 0; i < n->n_conv; i++) {
        bool ok;

        if (!next_line(&r) ||
            sscanf(r.line, "conv2d %u %u %u %u %31s%7s", &u1, &u2, &u3, &u4, act, tail) != 5)
            HDR_FAIL("line %d: expected \"conv2d IN OUT 3 1 ACT\"", r.line_no);
        n->conv[i].act = parse_act(act, &ok);
        if (!ok || u3 != NET_KERNEL || u4 != 1)
            HDR_FAIL("line %d: conv2d must be kernel 3, padding 1, activation relu, "
                     "leaky_relu_0.01 or none",
                     r.line_no);
        if ((int)u1 != width || u2 < 1 || u2 * ARM_N_CELLS > ARM_NET_MAX_WIDTH) {
            rc = arm_errf(err, errlen, ARM_ERR_INVALID, name,
                          "line %d: conv2d %u -> %u channels (input has %d; at most %d "
                          "channels)",
                          r.line_no, u1, u2, width, ARM_NET_MAX_WIDTH / ARM_N_CELLS);
            goto fail;
        }
        n->conv[i].n_in = (int)u1;
        n->conv[i].n_out = (int)u2;
        width = (int)u2;
    }
    if (!next_line(&r) || sscanf(r.line, "ego %u%7s", &u1, tail) != 1 || u1 > 1)
        HDR_FAIL("line %d: expected \"ego 0\" or \"ego 1\"", r.line_no);
    n->ego = u1 == 1;
    in_width =
        width * ARM_N_CELLS + (n->ego ? ARM_NET_EGO_CHANNELS * ARM_NET_EGO * ARM_NET_EGO : 0);
    n->max_width = in_width;
    if (!next_line(&r) || sscanf(r.line, "linear %u%7s", &u1, tail) != 1 || u1 < 1)
        HDR_FAIL("line %d: expected \"linear N\" (N >= 1)", r.line_no);
    if (u1 > ARM_NET_MAX_LINEAR) {
        rc = arm_errf(err, errlen, ARM_ERR_CAPACITY, name, "line %d: %u linear layers (at most %d)",
                      r.line_no, u1, ARM_NET_MAX_LINEAR);
        goto fail;
    }
    n->n_linear = (int)u1;
    width = in_width;
    for (i = 0; i < n->n_linear; i++) {
        bool ok;

        if (!next_line(&r) || sscanf(r.line, "layer %u %u %31s%7s", &u1, &u2, act, tail) != 3)
            HDR_FAIL("line %d: expected \"layer IN OUT ACT\"", r.line_no);
        n->linear[i].act = parse_act(act, &ok);
        if (!ok)
            HDR_FAIL("line %d: bad activation \"%s\" (relu, leaky_relu_0.01 or none)", r.line_no,
                     act);
        if ((int)u1 != width || u2 < 1 || u2 > ARM_NET_MAX_WIDTH) {
            rc = arm_errf(err, errlen, ARM_ERR_INVALID, name,
                          "line %d: layer %u -> %u (its input is %d wide; at most %d units)",
                          r.line_no, u1, u2, width, ARM_NET_MAX_WIDTH);
            goto fail;
        }
        n->linear[i].n_in = (int)u1;
        n->linear[i].n_out = (int)u2;
        width = (int)u2;
        if (width > n->max_width) n->max_width = width;
    }
    if (n->max_width > ARM_NET_MAX_WIDTH) {
        rc = arm_errf(err, errlen, ARM_ERR_CAPACITY, name, "input %d wide (at most %d)",
                      n->max_width, ARM_NET_MAX_WIDTH);
        goto fail;
    }
    if (width != ARM_N_ACTIONS || n->linear[n->n_linear - 1].act != ARM_NET_ACT_NONE) {
        rc = arm_errf(err, errlen, ARM_ERR_INVALID, name,
                      "the last layer must give %d logits with activation none", ARM_N_ACTIONS);
        goto fail;
    }
    if (!next_line(&r) || strcmp(r.line, "output softmax 5") != 0)
        HDR_FAIL("line %d: expected \"output softmax 5\"", r.line_no);
    if (!next_line(&r) || sscanf(r.line, "data float32le %lu%7s", &n_floats, tail) != 1)
        HDR_FAIL("line %d: expected \"data float32le COUNT\"", r.line_no);
    need = 0;
    for (i = 0; i < n->n_conv; i++)
        need += (size_t)n->conv[i].n_out * ((size_t)n->conv[i].n_in * 9u + 1u);
    for (i = 0; i < n->n_linear; i++)
        need += (size_t)n->linear[i].n_out * ((size_t)n->linear[i].n_in + 1u);
    if (n_floats != need) {
        rc = arm_errf(err, errlen, ARM_ERR_INVALID, name,
                      "line %d: data holds %lu floats, the layers need %zu", r.line_no, n_floats,
                      need);
        goto fail;
    }
    if (need > ARM_NET_MAX_FLOATS) {
        rc = arm_errf(err, errlen, ARM_ERR_CAPACITY, name, "%zu parameters (at most %u)", need,
                      ARM_NET_MAX_FLOATS);
        goto fail;
    }
    if (!next_line(&r) || strcmp(r.line, "end") != 0)
        HDR_FAIL("line %d: expected \"end\"", r.line_no);
    off = r.pos;
    if (len != off + need * 4u + NET_CRC_BYTES) {
        rc = arm_errf(err, errlen, ARM_ERR_FORMAT, name,
                      "%s: %zu bytes, expected %zu (header %zu + %zu floats + CRC)",
                      len < off + need * 4u + NET_CRC_BYTES ? "truncated" : "wrong size", len,
                      off + need * 4u + NET_CRC_BYTES, off, need);
        goto fail;
    }
    crc_file = (uint32_t)buf[len - 4] | (uint32_t)buf[len - 3] << 8 | (uint32_t)buf[len - 2] << 16 |
               (uint32_t)buf[len - 1] << 24;
    crc = arm_crc32(buf, len - NET_CRC_BYTES);
    if (crc != crc_file) {
        rc = arm_errf(err, errlen, ARM_ERR_CHECKSUM, name,
                      "checksum mismatch (stored 0x%08x, computed 0x%08x)", crc_file, crc);
        goto fail;
    }
    n->params = malloc(need * sizeof(float));
    if (n->params == NULL && need > 0) {
        rc = arm_errf(err, errlen, ARM_ERR_NOMEM, name, "out of memory (%zu floats)", need);
        goto fail;
    }
    n->n_params = need;
    for (size_t k = 0; k < need; k++) {
        const uint8_t *p = buf + off + 4u * k;
        uint32_t w =
            (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
        float f;

        memcpy(&f, &w, sizeof f);
        if (!isfinite(f)) {
            rc = arm_errf(err, errlen, ARM_ERR_INVALID, name, "parameter %zu is not finite", k);
            goto fail;
        }
        n->params[k] = f;
    }
    off = 0;
    for (i = 0; i < n->n_conv; i++) {
        n->conv[i].weight = n->params + off;
        off += (size_t)n->conv[i].n_out * (size_t)n->conv[i].n_in * 9u;
        n->conv[i].bias = n->params + off;
        off += (size_t)n->conv[i].n_out;
    }
    for (i = 0; i < n->n_linear; i++) {
        n->linear[i].weight = n->params + off;
        off += (size_t)n->linear[i].n_out * (size_t)n->linear[i].n_in;
        n->linear[i].bias = n->params + off;
        off += (size_t)n->linear[i].n_out;
    }
    return ARM_OK;
fail:
    arm_policy_net_destroy(n);
    return rc;
}

int arm_policy_net_load(arm_policy_net_t *n, const char *path, char *err, size_t errlen) {
    FILE *f;
    uint8_t *buf;
    long size;
    int rc;

    memset(n, 0, sizeof *n);
    f = fopen(path, "rb");
    if (f == NULL)
        return arm_errf(err, errlen, ARM_ERR_IO, path, "cannot open: %s", strerror(errno));
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return arm_errf(err, errlen, ARM_ERR_IO, path, "cannot read: %s", strerror(errno));
    }
    if ((size_t)size > NET_MAX_BYTES) {
        fclose(f);
        return arm_errf(err, errlen, ARM_ERR_CAPACITY, path, "%ld bytes (at most %zu)", size,
                        NET_MAX_BYTES);
    }
    buf = malloc((size_t)size + 1u);
    if (buf == NULL) {
        fclose(f);
        return arm_errf(err, errlen, ARM_ERR_NOMEM, path, "out of memory");
    }
    if (fread(buf, 1, (size_t)size, f) != (size_t)size) {
        rc = arm_errf(err, errlen, ARM_ERR_IO, path, "cannot read: short read");
        fclose(f);
        free(buf);
        return rc;
    }
    fclose(f);
    rc = arm_policy_net_parse(n, buf, (size_t)size, path, err, errlen);
    free(buf);
    return rc;
}

void arm_policy_net_destroy(arm_policy_net_t *n) {
    if (n == NULL) return;
    free(n->params);
    n->params = NULL;
    n->n_params = 0;
}

/* ---- forward pass ----------------------------------------------------------------------- */

static double activate(arm_net_act_t act, double x) {
    switch (act) {
    case ARM_NET_ACT_RELU: return x > 0.0 ? x : 0.0;
    case ARM_NET_ACT_LEAKY_RELU: return x >= 0.0 ? x : x * NET_LEAKY_SLOPE;
    default: return x;
    }
}

/* out[o][r][c] = act(b[o] + sum_i sum_kr sum_kc w[o][i][kr][kc] * in[i][r+kr-1][c+kc-1]). */
static void conv3x3(const arm_net_layer_t *l, const double *in, double *out) {
    int o, i, r, c, kr, kc;

    for (o = 0; o < l->n_out; o++)
        for (r = 0; r < ARM_GRID; r++)
            for (c = 0; c < ARM_GRID; c++) {
                double acc = l->bias[o];

                for (i = 0; i < l->n_in; i++)
                    for (kr = 0; kr < NET_KERNEL; kr++)
                        for (kc = 0; kc < NET_KERNEL; kc++) {
                            int rr = r + kr - 1, cc = c + kc - 1;

                            if (rr < 0 || rr >= ARM_GRID || cc < 0 || cc >= ARM_GRID) continue;
                            acc +=
                                (double)
                                    l->weight[((o * l->n_in + i) * NET_KERNEL + kr) * NET_KERNEL +
                                              kc] *
                                in[(i * ARM_GRID + rr) * ARM_GRID + cc];
                        }
                out[(o * ARM_GRID + r) * ARM_GRID + c] = activate(l->act, acc);
            }
}

static void linear(const arm_net_layer_t *l, const double *in, double *out) {
    int o, i;

    for (o = 0; o < l->n_out; o++) {
        const float *w = l->weight + (size_t)o * (size_t)l->n_in;
        double acc = l->bias[o];

        for (i = 0; i < l->n_in; i++) acc += (double)w[i] * in[i];
        out[o] = activate(l->act, acc);
    }
}

void arm_policy_net_probs(const arm_policy_net_t *n,
                          const float maps[ARM_N_CHANNELS][ARM_GRID][ARM_GRID],
                          arm_net_scratch_t *s, double probs[ARM_N_ACTIONS]) {
    double *x = s->a, *y = s->b, *t;
    double e[ARM_N_ACTIONS], zmax, sum;
    int i, ch, width, pos = -1;

    for (ch = 0; ch < ARM_N_CHANNELS; ch++)
        for (i = 0; i < ARM_N_CELLS; i++)
            x[ch * ARM_N_CELLS + i] = maps[ch][i / ARM_GRID][i % ARM_GRID];
    width = ARM_N_CHANNELS;
    for (i = 0; i < n->n_conv; i++) {
        conv3x3(&n->conv[i], x, y);
        t = x, x = y, y = t;
        width = n->conv[i].n_out;
    }
    width *= ARM_N_CELLS;
    if (n->ego) {
        int er, ec;

        for (i = 0; i < ARM_N_CELLS && pos < 0; i++)
            if (maps[0][i / ARM_GRID][i % ARM_GRID] != 0.0f) pos = i;
        for (ch = 0; ch < ARM_NET_EGO_CHANNELS; ch++)
            for (er = 0; er < ARM_NET_EGO; er++)
                for (ec = 0; ec < ARM_NET_EGO; ec++) {
                    int r = pos / ARM_GRID + er - (ARM_GRID - 1);
                    int c = pos % ARM_GRID + ec - (ARM_GRID - 1);
                    bool in = pos >= 0 && r >= 0 && r < ARM_GRID && c >= 0 && c < ARM_GRID;

                    x[width++] = in ? maps[ch + 1][r][c] : (ch == 2 ? 1.0 : 0.0);
                }
    }
    for (i = 0; i < n->n_linear; i++) {
        linear(&n->linear[i], x, y);
        t = x, x = y, y = t;
    }
    zmax = x[0];
    for (i = 1; i < ARM_N_ACTIONS; i++)
        if (x[i] > zmax) zmax = x[i];
    sum = 0.0;
    for (i = 0; i < ARM_N_ACTIONS; i++) {
        e[i] = arm_net_exp(x[i] - zmax);
        sum += e[i];
    }
    for (i = 0; i < ARM_N_ACTIONS; i++) probs[i] = e[i] / sum;
}

int arm_policy_net_compile(const arm_policy_net_t *n, const arm_scenario_t *s,
                           arm_net_scratch_t *scratch, float *out, size_t out_len, char *err,
                           size_t errlen) {
    arm_mdp_env_t env;
    arm_mdp_state_t st;
    float maps[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];
    double p[ARM_N_ACTIONS];
    uint32_t m, n_masks;
    size_t need;
    int i, a;

    if (s->n_targets < 0 || s->n_targets > ARM_MAX_TARGETS)
        return arm_errf(err, errlen, ARM_ERR_CAPACITY, s->name, "%d targets (at most %d)",
                        s->n_targets, ARM_MAX_TARGETS);
    n_masks = 1u << s->n_targets;
    need = (size_t)n_masks * ARM_N_CELLS * ARM_N_ACTIONS;
    if (out_len < need)
        return arm_errf(err, errlen, ARM_ERR_CAPACITY, s->name,
                        "output holds %zu floats, the table needs %zu", out_len, need);
    arm_mdp_env_from_scenario(&env, s);
    memset(&st, 0, sizeof st);
    for (m = 0; m < n_masks; m++)
        for (i = 0; i < ARM_N_CELLS; i++) {
            st.pos = arm_cell_from_index(i);
            st.remaining = m;
            arm_mdp_features(&env, &st, maps);
            arm_policy_net_probs(n, maps, scratch, p);
            for (a = 0; a < ARM_N_ACTIONS; a++)
                if (!isfinite(p[a]))
                    return arm_errf(err, errlen, ARM_ERR_INVALID, n->name,
                                    "the network's output is not finite at (mask %u, cell %d) "
                                    "of %s (weights too large?)",
                                    m, i, s->name);
            for (a = 0; a < ARM_N_ACTIONS; a++)
                out[((size_t)m * ARM_N_CELLS + (size_t)i) * ARM_N_ACTIONS + (size_t)a] =
                    (float)p[a];
        }
    return ARM_OK;
}
