/*
 * Scenario files (docs/FORMATS.md "Scenario files"): a line pass that stops at the first line
 * wrong by itself, then the whole-file checks in the documented order. Same accept/reject set
 * and messages as armchair_offline/scenario.py. No allocation: files are streamed line by line.
 */
#include "core/scenario.h"
#include "core/hash.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SCN_MAX_LINE 1024                  /* bytes per line, without '\n' and '\r' */
#define SCN_NAME_MAX 63                    /* characters of a scenario name */
#define SCN_TGT_KEEP (ARM_MAX_TARGETS + 1) /* targets kept per source: enough to find the 9th */
#define SCN_N_DIGITS 10                    /* robot digits 1..9, index 0 unused */

enum scn_kind { K_REAL, K_INT, K_NAME, K_TARGET, K_OBSTACLE };
enum scn_range { R_NONE, R_OPEN_CLOSED, R_CLOSED };

typedef struct scn_key {
    const char *name;
    enum scn_kind kind;
    size_t offset;         /* into arm_params_t (K_REAL, K_INT) */
    enum scn_range range;  /* K_REAL */
    double lo, hi;         /* K_REAL and K_INT bounds */
    const char *range_txt; /* as printed in messages */
} scn_key_t;

#define REAL(k, rg, a, b, txt) \
    { #k, K_REAL, offsetof(arm_params_t, k), rg, a, b, txt }
#define INT(k, a, b, txt) \
    { #k, K_INT, offsetof(arm_params_t, k), R_CLOSED, a, b, txt }

static const scn_key_t scn_keys[] = {
    { "name", K_NAME, 0, R_NONE, 0, 0, "" },
    REAL(sample_period_s, R_OPEN_CLOSED, 0, 10, "(0, 10]"),
    INT(substeps, 1, 100, "1..100"),
    INT(max_steps, 1, 1000, "1..1000"),
    INT(horizon_max, 1, ARM_MAX_HORIZON, "1..40"),
    REAL(reward_a, R_NONE, 0, 0, ""),
    REAL(reward_b, R_NONE, 0, 0, ""),
    REAL(reward_collision, R_NONE, 0, 0, ""),
    REAL(reward_move, R_NONE, 0, 0, ""),
    REAL(reward_fail, R_NONE, 0, 0, ""),
    REAL(gamma, R_OPEN_CLOSED, 0, 1, "(0, 1]"),
    REAL(robot_size_m, R_OPEN_CLOSED, 0, 1, "(0, 1]"),
    REAL(human_size_x_m, R_OPEN_CLOSED, 0, 1, "(0, 1]"),
    REAL(human_size_y_m, R_OPEN_CLOSED, 0, 1, "(0, 1]"),
    REAL(v_max_mps, R_OPEN_CLOSED, 0, 10, "(0, 10]"),
    REAL(a_max_mps2, R_OPEN_CLOSED, 0, 50, "(0, 50]"),
    REAL(comm_radius_m, R_OPEN_CLOSED, 0, 20, "(0, 20]"),
    REAL(gamma_u, R_CLOSED, 0, 100, "[0, 100]"),
    REAL(gamma_t, R_CLOSED, 0, 1000, "[0, 1000]"),
    { "target", K_TARGET, 0, R_NONE, 0, 0, "" },
    { "obstacle", K_OBSTACLE, 0, R_NONE, 0, 0, "" },
};
#define SCN_N_KEYS (sizeof scn_keys / sizeof scn_keys[0])

_Static_assert(ARM_MAX_HORIZON == 40, "update the horizon_max range text");
_Static_assert(ARM_MAX_TARGETS == 8, "update the 'more than 8 targets' message");

typedef struct scn_src_target {
    arm_target_t t;
    int line;
} scn_src_target_t;

/* Everything the line pass learns; the whole-file checks run on it at the end. */
typedef struct scn_ctx {
    const char *path;
    char *err;
    size_t errlen;
    int line_no;              /* lines fed so far = number of the current line */
    int key_line[SCN_N_KEYS]; /* line a key was first set on, 0 = never */
    arm_params_t params;
    char name[SCN_NAME_MAX + 1];
    int map_line;  /* 0 = no map: yet */
    int rows_read; /* map rows read after map: (0..7) */
    uint8_t map_obstacle[ARM_GRID][ARM_GRID];
    int obstacle_line[ARM_GRID][ARM_GRID]; /* first obstacle= line on a cell, 0 = none */
    int h_count, f_count;
    arm_cell_t human, terminal;
    int robot_count[SCN_N_DIGITS];
    arm_cell_t robot_cell[SCN_N_DIGITS];
    int robot_line[SCN_N_DIGITS];
    int n_map_targets, n_line_targets; /* counts, may exceed what is kept */
    scn_src_target_t map_targets[SCN_TGT_KEEP];
    scn_src_target_t line_targets[SCN_TGT_KEEP];
} scn_ctx_t;

__attribute__((format(printf, 4, 5))) static int scn_fail(const scn_ctx_t *x, int rc, int line,
                                                          const char *fmt, ...) {
    va_list ap;
    int n;

    if (x->err == NULL || x->errlen == 0) return rc;
    if (line > 0)
        n = snprintf(x->err, x->errlen, "%s:%d: ", x->path, line);
    else
        n = snprintf(x->err, x->errlen, "%s: ", x->path);
    if (n < 0 || (size_t)n >= x->errlen) return rc;
    va_start(ap, fmt);
    vsnprintf(x->err + n, x->errlen - (size_t)n, fmt, ap);
    va_end(ap);
    return rc;
}

static bool is_blank(char ch) {
    return ch == ' ' || ch == '\t';
}
static bool is_digit(char ch) {
    return ch >= '0' && ch <= '9';
}

/* Strip spaces/tabs from both ends of [*p, *p + *n). */
static void strip(const char **p, size_t *n) {
    while (*n > 0 && is_blank((*p)[0])) {
        (*p)++;
        (*n)--;
    }
    while (*n > 0 && is_blank((*p)[*n - 1])) (*n)--;
}

static bool span_eq(const char *p, size_t n, const char *lit) {
    return strlen(lit) == n && memcmp(p, lit, n) == 0;
}

static size_t count_digits(const char *p, size_t n, size_t i) {
    size_t k = 0;

    while (i + k < n && is_digit(p[i + k])) k++;
    return k;
}

/* ^[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?$ */
static bool match_real(const char *p, size_t n) {
    size_t i = 0, d1, d2 = 0, de;

    if (i < n && (p[i] == '+' || p[i] == '-')) i++;
    d1 = count_digits(p, n, i);
    i += d1;
    if (i < n && p[i] == '.') {
        i++;
        d2 = count_digits(p, n, i);
        i += d2;
    }
    if (d1 == 0 && d2 == 0) return false;
    if (i < n && (p[i] == 'e' || p[i] == 'E')) {
        i++;
        if (i < n && (p[i] == '+' || p[i] == '-')) i++;
        de = count_digits(p, n, i);
        if (de == 0) return false;
        i += de;
    }
    return i == n;
}

/* ^[+-]?[0-9]+$ */
static bool match_int(const char *p, size_t n) {
    size_t i = 0;

    if (i < n && (p[i] == '+' || p[i] == '-')) i++;
    return i < n && count_digits(p, n, i) == n - i;
}

/* Integer text (already matched) to a 32-bit value; false when it does not fit. */
static bool int_value(const char *p, size_t n, int32_t *out) {
    char buf[SCN_MAX_LINE + 1];
    long long v;
    char *end;

    if (n > SCN_MAX_LINE) return false;
    memcpy(buf, p, n);
    buf[n] = '\0';
    errno = 0;
    v = strtoll(buf, &end, 10);
    if (errno == ERANGE || v < INT32_MIN || v > INT32_MAX) return false;
    *out = (int32_t)v;
    return true;
}

static bool is_name_char(char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || is_digit(ch) || ch == '_' ||
           ch == '.' || ch == '-';
}

static bool valid_name(const char *p, size_t n) {
    size_t i;

    if (n < 1 || n > SCN_NAME_MAX) return false;
    for (i = 0; i < n; i++)
        if (!is_name_char(p[i])) return false;
    return true;
}

/* [a-z_][a-z0-9_]* */
static bool valid_key(const char *p, size_t n) {
    size_t i;

    if (n == 0 || !((p[0] >= 'a' && p[0] <= 'z') || p[0] == '_')) return false;
    for (i = 1; i < n; i++)
        if (!((p[i] >= 'a' && p[i] <= 'z') || is_digit(p[i]) || p[i] == '_')) return false;
    return true;
}

/* Split value into at most max words at runs of spaces/tabs; returns the word count
 * (max + 1 when there are more). value is already stripped. */
static int split_words(const char *p, size_t n, const char **w, size_t *wn, int max) {
    size_t i = 0;
    int k = 0;

    while (i < n) {
        size_t s = i;

        while (i < n && !is_blank(p[i])) i++;
        if (k == max) return max + 1;
        w[k] = p + s;
        wn[k] = i - s;
        k++;
        while (i < n && is_blank(p[i])) i++;
    }
    return k;
}

static bool grid_coord(const char *p, size_t n, int *out) {
    int32_t v;

    if (!match_int(p, n) || !int_value(p, n, &v) || v < 0 || v >= ARM_GRID) return false;
    *out = (int)v;
    return true;
}

static void add_target(scn_src_target_t *list, int *count, arm_target_type_t type, arm_cell_t cell,
                       int line) {
    if (*count < SCN_TGT_KEEP) {
        list[*count].t.type = type;
        list[*count].t.cell = cell;
        list[*count].line = line;
    }
    if (*count < INT32_MAX) (*count)++;
}

static int parse_value(scn_ctx_t *x, const scn_key_t *k, const char *v, size_t vn) {
    int line = x->line_no;

    switch (k->kind) {
    case K_NAME:
        if (!valid_name(v, vn))
            return scn_fail(x, ARM_ERR_PARSE, line,
                            "name: bad name '%.*s' (expected [A-Za-z0-9_.-]{1,63})", (int)vn, v);
        memcpy(x->name, v, vn);
        x->name[vn] = '\0';
        return ARM_OK;
    case K_TARGET: {
        const char *w[3];
        size_t wn[3];
        arm_cell_t cell;

        if (split_words(v, vn, w, wn, 3) != 3 || wn[0] != 1 || (w[0][0] != 'A' && w[0][0] != 'B') ||
            !grid_coord(w[1], wn[1], &cell.c) || !grid_coord(w[2], wn[2], &cell.r))
            return scn_fail(x, ARM_ERR_PARSE, line,
                            "target: bad value '%.*s' (expected 'A|B c r' with 0 <= c,r <= 6)",
                            (int)vn, v);
        add_target(x->line_targets, &x->n_line_targets,
                   w[0][0] == 'A' ? ARM_TARGET_A : ARM_TARGET_B, cell, line);
        return ARM_OK;
    }
    case K_OBSTACLE: {
        const char *w[2];
        size_t wn[2];
        arm_cell_t cell;

        if (split_words(v, vn, w, wn, 2) != 2 || !grid_coord(w[0], wn[0], &cell.c) ||
            !grid_coord(w[1], wn[1], &cell.r))
            return scn_fail(x, ARM_ERR_PARSE, line,
                            "obstacle: bad value '%.*s' (expected 'c r' with 0 <= c,r <= 6)",
                            (int)vn, v);
        if (x->obstacle_line[cell.r][cell.c] == 0) x->obstacle_line[cell.r][cell.c] = line;
        return ARM_OK;
    }
    case K_INT: {
        int32_t iv;

        if (!match_int(v, vn))
            return scn_fail(x, ARM_ERR_PARSE, line, "%s: bad number '%.*s' (expected an integer)",
                            k->name, (int)vn, v);
        if (!int_value(v, vn, &iv))
            return scn_fail(x, ARM_ERR_RANGE, line, "%s: integer '%.*s' does not fit in 32 bits",
                            k->name, (int)vn, v);
        if (iv < k->lo || iv > k->hi)
            return scn_fail(x, ARM_ERR_RANGE, line, "%s: '%.*s' out of range %s", k->name, (int)vn,
                            v, k->range_txt);
        *(int *)((char *)&x->params + k->offset) = (int)iv;
        return ARM_OK;
    }
    case K_REAL: {
        char buf[SCN_MAX_LINE + 1];
        double d;

        if (!match_real(v, vn))
            return scn_fail(x, ARM_ERR_PARSE, line, "%s: bad number '%.*s' (expected a real)",
                            k->name, (int)vn, v);
        memcpy(buf, v, vn); /* vn <= SCN_MAX_LINE: the line was checked */
        buf[vn] = '\0';
        d = strtod(buf, NULL);
        if (!isfinite(d))
            return scn_fail(x, ARM_ERR_RANGE, line, "%s: number '%.*s' is not finite", k->name,
                            (int)vn, v);
        if ((k->range == R_OPEN_CLOSED && !(d > k->lo && d <= k->hi)) ||
            (k->range == R_CLOSED && !(d >= k->lo && d <= k->hi)))
            return scn_fail(x, ARM_ERR_RANGE, line, "%s: '%.*s' out of range %s", k->name, (int)vn,
                            v, k->range_txt);
        *(double *)((char *)&x->params + k->offset) = d;
        return ARM_OK;
    }
    }
    return ARM_ERR_INVALID;
}

static int parse_map_row(scn_ctx_t *x, const char *p, size_t n) {
    char cells[ARM_GRID];
    size_t i;
    int k = 0, c, row_n = x->rows_read + 1, r = ARM_GRID - 1 - x->rows_read;

    for (i = 0; i < n; i++) {
        if (is_blank(p[i])) continue;
        if (k < ARM_GRID) cells[k] = p[i];
        if (k < INT32_MAX) k++;
    }
    if (k != ARM_GRID)
        return scn_fail(x, ARM_ERR_PARSE, x->line_no, "map row %d: expected 7 cells, got %d", row_n,
                        k);
    for (c = 0; c < ARM_GRID; c++) {
        char ch = cells[c];
        arm_cell_t cell = { c, r };

        if (ch == '.') {
            continue;
        } else if (ch == 'O') {
            x->map_obstacle[r][c] = 1;
        } else if (ch == 'A' || ch == 'B') {
            add_target(x->map_targets, &x->n_map_targets, ch == 'A' ? ARM_TARGET_A : ARM_TARGET_B,
                       cell, x->line_no);
        } else if (ch == 'F') {
            if (x->f_count++ == 0) x->terminal = cell;
        } else if (ch == 'H') {
            if (x->h_count++ == 0) x->human = cell;
        } else if (ch >= '1' && ch <= '9') {
            int d = ch - '0';

            if (x->robot_count[d]++ == 0) {
                x->robot_cell[d] = cell;
                x->robot_line[d] = x->line_no;
            }
        } else if ((unsigned char)ch >= 0x21 && (unsigned char)ch <= 0x7e) {
            return scn_fail(x, ARM_ERR_PARSE, x->line_no, "map row %d: unknown map character '%c'",
                            row_n, ch);
        } else {
            return scn_fail(x, ARM_ERR_PARSE, x->line_no,
                            "map row %d: unknown map character 0x%02x", row_n,
                            (unsigned)(unsigned char)ch);
        }
    }
    x->rows_read++;
    return ARM_OK;
}

static int parse_kv_line(scn_ctx_t *x, const char *p, size_t n) {
    const char *hash = memchr(p, '#', n), *eq, *key, *val;
    size_t kn, vn, i;

    if (hash != NULL) n = (size_t)(hash - p);
    strip(&p, &n);
    if (n == 0) return ARM_OK;
    if (span_eq(p, n, "map:")) {
        if (x->map_line != 0)
            return scn_fail(x, ARM_ERR_PARSE, x->line_no, "second 'map:' (first on line %d)",
                            x->map_line);
        x->map_line = x->line_no;
        x->rows_read = 0;
        return ARM_OK;
    }
    eq = memchr(p, '=', n);
    if (eq == NULL)
        return scn_fail(x, ARM_ERR_PARSE, x->line_no, "expected 'key = value' or 'map:'");
    key = p;
    kn = (size_t)(eq - p);
    val = eq + 1;
    vn = n - kn - 1;
    strip(&key, &kn);
    strip(&val, &vn);
    if (!valid_key(key, kn))
        return scn_fail(x, ARM_ERR_PARSE, x->line_no, "bad key '%.*s'", (int)kn, key);
    for (i = 0; i < SCN_N_KEYS; i++)
        if (span_eq(key, kn, scn_keys[i].name)) break;
    if (i == SCN_N_KEYS)
        return scn_fail(x, ARM_ERR_PARSE, x->line_no, "unknown key '%.*s'", (int)kn, key);
    if (scn_keys[i].kind != K_TARGET && scn_keys[i].kind != K_OBSTACLE) {
        if (x->key_line[i] != 0)
            return scn_fail(x, ARM_ERR_PARSE, x->line_no, "duplicate key '%s' (first on line %d)",
                            scn_keys[i].name, x->key_line[i]);
    }
    if (x->key_line[i] == 0) x->key_line[i] = x->line_no;
    return parse_value(x, &scn_keys[i], val, vn);
}

/* One line without its '\n' (a trailing '\r' still on it); n may be SCN_MAX_LINE + 2 to
 * signal "longer than fits". */
static int scn_feed_line(scn_ctx_t *x, const char *p, size_t n) {
    x->line_no++;
    if (n > 0 && p[n - 1] == '\r') n--;
    if (n > SCN_MAX_LINE)
        return scn_fail(x, ARM_ERR_PARSE, x->line_no, "line too long (more than 1024 characters)");
    if (x->map_line != 0 && x->rows_read < ARM_GRID) return parse_map_row(x, p, n);
    return parse_kv_line(x, p, n);
}

static void scn_ctx_init(scn_ctx_t *x, const char *path, char *err, size_t errlen) {
    memset(x, 0, sizeof *x);
    x->path = path != NULL ? path : "<text>";
    x->err = err;
    x->errlen = errlen;
    arm_params_default(&x->params);
    if (err != NULL && errlen > 0) err[0] = '\0';
}

static const char *cell_holder(const scn_ctx_t *x, arm_cell_t cell, char *buf, size_t len) {
    int d, i, nt = x->n_map_targets + x->n_line_targets;

    if (arm_cell_eq(cell, x->human)) return "the human start H";
    if (arm_cell_eq(cell, x->terminal)) return "the terminal F";
    for (d = 1; d < SCN_N_DIGITS; d++) {
        if (x->robot_count[d] > 0 && arm_cell_eq(cell, x->robot_cell[d])) {
            snprintf(buf, len, "robot %d's start", d);
            return buf;
        }
    }
    for (i = 0; i < nt; i++) {
        const scn_src_target_t *t =
            i < x->n_map_targets ? &x->map_targets[i] : &x->line_targets[i - x->n_map_targets];
        if (arm_cell_eq(cell, t->t.cell)) return "a target";
    }
    return NULL;
}

/* Whole-file checks (FORMATS.md order); on success writes *s. */
static int scn_finish(scn_ctx_t *x, arm_scenario_t *s) {
    int last = x->line_no > 0 ? x->line_no : 1;
    int d, i, j, n_robots = 0, nt, best_line = 0;
    arm_cell_t best_cell = { 0, 0 };
    char holder[32];
    arm_scenario_t out;

    if (x->map_line != 0 && x->rows_read < ARM_GRID)
        return scn_fail(x, ARM_ERR_PARSE, x->map_line, "map: only %d of 7 rows before end of file",
                        x->rows_read);
    if (x->map_line == 0) return scn_fail(x, ARM_ERR_INVALID, last, "no 'map:' line");
    if (x->h_count == 0)
        return scn_fail(x, ARM_ERR_INVALID, x->map_line, "map has no H (human start)");
    if (x->h_count > 1)
        return scn_fail(x, ARM_ERR_INVALID, x->map_line, "map has %d H, expected one", x->h_count);
    if (x->f_count == 0)
        return scn_fail(x, ARM_ERR_INVALID, x->map_line, "map has no F (terminal)");
    if (x->f_count > 1)
        return scn_fail(x, ARM_ERR_INVALID, x->map_line, "map has %d F, expected one", x->f_count);
    for (d = 1; d < SCN_N_DIGITS; d++) {
        if (x->robot_count[d] > 1)
            return scn_fail(x, ARM_ERR_INVALID, x->map_line, "robot %d appears twice in the map",
                            d);
        if (x->robot_count[d] > 0) n_robots = d;
    }
    for (d = 1; d <= n_robots; d++)
        if (x->robot_count[d] == 0)
            return scn_fail(x, ARM_ERR_INVALID, x->map_line,
                            "robot digits must be 1..n: robot %d is missing", d);

    nt = x->n_map_targets + x->n_line_targets;
    if (nt > ARM_MAX_TARGETS) {
        int line = x->n_map_targets > ARM_MAX_TARGETS
                       ? x->map_targets[ARM_MAX_TARGETS].line
                       : x->line_targets[ARM_MAX_TARGETS - x->n_map_targets].line;
        return scn_fail(x, ARM_ERR_CAPACITY, line, "more than 8 targets");
    }
    memset(&out, 0, sizeof out);
    for (i = 0; i < nt; i++) {
        const scn_src_target_t *t =
            i < x->n_map_targets ? &x->map_targets[i] : &x->line_targets[i - x->n_map_targets];
        arm_cell_t cell = t->t.cell;

        if (x->map_obstacle[cell.r][cell.c])
            return scn_fail(x, ARM_ERR_INVALID, t->line, "target at (%d, %d) lies on an obstacle",
                            cell.c, cell.r);
        if (arm_cell_eq(cell, x->terminal))
            return scn_fail(x, ARM_ERR_INVALID, t->line,
                            "target at (%d, %d) lies on the terminal F", cell.c, cell.r);
        for (j = 0; j < i; j++)
            if (arm_cell_eq(cell, out.targets[j].cell))
                return scn_fail(x, ARM_ERR_INVALID, t->line, "two targets at (%d, %d)", cell.c,
                                cell.r);
        out.targets[i] = t->t;
    }
    out.n_targets = nt;

    /* The first obstacle= line, in file order, on a cell that holds something. */
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t cell = arm_cell_from_index(i);
        int line = x->obstacle_line[cell.r][cell.c];

        if (line == 0 || (best_line != 0 && line >= best_line)) continue;
        if (cell_holder(x, cell, holder, sizeof holder) != NULL) {
            best_line = line;
            best_cell = cell;
        }
    }
    if (best_line != 0)
        return scn_fail(x, ARM_ERR_INVALID, best_line, "obstacle at (%d, %d) lies on %s",
                        best_cell.c, best_cell.r, cell_holder(x, best_cell, holder, sizeof holder));

    for (d = 1; d <= n_robots; d++) {
        double lim_x = (x->params.robot_size_m + x->params.human_size_x_m) / 2 + 1;
        double lim_y = (x->params.robot_size_m + x->params.human_size_y_m) / 2 + 1;
        double dx = fabs((double)(x->robot_cell[d].c - x->human.c));
        double dy = fabs((double)(x->robot_cell[d].r - x->human.r));

        if (dx < lim_x && dy < lim_y)
            return scn_fail(x, ARM_ERR_INVALID, x->robot_line[d],
                            "robot %d at (%d, %d) starts inside the human's safety region", d,
                            x->robot_cell[d].c, x->robot_cell[d].r);
    }

    if (x->name[0] == '\0') {
        const char *base = strrchr(x->path, '/');
        const char *dot;
        size_t bn;

        base = base != NULL ? base + 1 : x->path;
        dot = strrchr(base, '.');
        bn = dot != NULL ? (size_t)(dot - base) : strlen(base);
        if (!valid_name(base, bn))
            return scn_fail(x, ARM_ERR_INVALID, last,
                            "default name '%.*s' (from the file name) is not valid; set 'name ='",
                            (int)bn, base);
        memcpy(x->name, base, bn);
        x->name[bn] = '\0';
    }

    memcpy(out.name, x->name, sizeof out.name);
    out.params = x->params;
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t cell = arm_cell_from_index(i);

        out.obstacle[cell.r][cell.c] =
            (x->map_obstacle[cell.r][cell.c] || x->obstacle_line[cell.r][cell.c] != 0) ? 1 : 0;
    }
    out.terminal = x->terminal;
    out.human_start = x->human;
    out.n_robots = n_robots;
    for (d = 1; d <= n_robots; d++) out.robot_start[d - 1] = x->robot_cell[d];
    *s = out;
    return ARM_OK;
}

void arm_params_default(arm_params_t *p) {
    p->sample_period_s = 1.0;
    p->substeps = 10;
    p->max_steps = 30;
    p->horizon_max = 30;
    p->reward_a = 0.5;
    p->reward_b = 1.0;
    p->reward_collision = -1.0;
    p->reward_move = -0.1;
    p->reward_fail = -20.0;
    p->gamma = 0.999;
    p->robot_size_m = 0.5;
    p->human_size_x_m = 0.41;
    p->human_size_y_m = 0.29;
    p->v_max_mps = 2.5;
    p->a_max_mps2 = 5.0;
    p->comm_radius_m = 4.0;
    p->gamma_u = 0.01;
    p->gamma_t = 5.0;
}

int arm_params_validate(const arm_params_t *p, char *err, size_t errlen) {
    size_t i;

    if (err != NULL && errlen > 0) err[0] = '\0';
    for (i = 0; i < SCN_N_KEYS; i++) {
        const scn_key_t *k = &scn_keys[i];

        if (k->kind == K_INT) {
            int v = *(const int *)((const char *)p + k->offset);

            if (v < k->lo || v > k->hi) {
                if (err != NULL && errlen > 0)
                    snprintf(err, errlen, "%s: %d out of range %s", k->name, v, k->range_txt);
                return ARM_ERR_RANGE;
            }
        } else if (k->kind == K_REAL) {
            double v = *(const double *)((const char *)p + k->offset);
            bool ok = isfinite(v) && (k->range == R_NONE ||
                                      (k->range == R_OPEN_CLOSED && v > k->lo && v <= k->hi) ||
                                      (k->range == R_CLOSED && v >= k->lo && v <= k->hi));

            if (!ok) {
                if (err != NULL && errlen > 0)
                    snprintf(err, errlen, "%s: %g out of range %s", k->name, v,
                             k->range == R_NONE ? "(finite)" : k->range_txt);
                return ARM_ERR_RANGE;
            }
        }
    }
    return ARM_OK;
}

int arm_scenario_parse(arm_scenario_t *s, const char *text, size_t len, const char *path, char *err,
                       size_t errlen) {
    scn_ctx_t x;
    size_t pos = 0;
    int rc;

    scn_ctx_init(&x, path, err, errlen);
    if (text == NULL && len > 0) return scn_fail(&x, ARM_ERR_INVALID, 0, "no text");
    while (pos < len) {
        const char *nl = memchr(text + pos, '\n', len - pos);
        size_t end = nl != NULL ? (size_t)(nl - text) : len;

        rc = scn_feed_line(&x, text + pos, end - pos);
        if (rc != ARM_OK) return rc;
        pos = end + 1;
    }
    return scn_finish(&x, s);
}

int arm_scenario_load(arm_scenario_t *s, const char *path, char *err, size_t errlen) {
    /* One line plus its '\r' and one byte more, so that an over-long line is seen. */
    char line[SCN_MAX_LINE + 2];
    size_t n = 0;
    bool pending = false;
    scn_ctx_t x;
    FILE *f;
    int ch, rc = ARM_OK;

    scn_ctx_init(&x, path, err, errlen);
    if (path == NULL) return scn_fail(&x, ARM_ERR_INVALID, 0, "no path");
    f = fopen(path, "rb");
    if (f == NULL) return scn_fail(&x, ARM_ERR_IO, 0, "cannot open: %s", strerror(errno));
    while ((ch = getc(f)) != EOF) {
        if (ch == '\n') {
            rc = scn_feed_line(&x, line, n);
            n = 0;
            pending = false;
            if (rc != ARM_OK) break;
            continue;
        }
        pending = true;
        if (n < sizeof line) line[n++] = (char)ch;
    }
    if (rc == ARM_OK && ferror(f))
        rc = scn_fail(&x, ARM_ERR_IO, 0, "cannot open: %s", strerror(errno));
    if (rc == ARM_OK && pending) rc = scn_feed_line(&x, line, n);
    fclose(f);
    if (rc != ARM_OK) return rc;
    return scn_finish(&x, s);
}

uint64_t arm_scenario_layout_hash(const arm_scenario_t *s) {
    uint8_t buf[2 + ARM_N_CELLS + 2 + 1 + 3 * ARM_MAX_TARGETS];
    size_t n = 0;
    int i, nt = s->n_targets;

    if (nt < 0) nt = 0;
    if (nt > ARM_MAX_TARGETS) nt = ARM_MAX_TARGETS;
    buf[n++] = ARM_GRID;
    buf[n++] = ARM_GRID;
    for (i = 0; i < ARM_N_CELLS; i++) {
        arm_cell_t a = arm_cell_from_index(i);

        buf[n++] = s->obstacle[a.r][a.c] ? 1 : 0;
    }
    buf[n++] = (uint8_t)s->terminal.c;
    buf[n++] = (uint8_t)s->terminal.r;
    buf[n++] = (uint8_t)nt;
    for (i = 0; i < nt; i++) {
        buf[n++] = (uint8_t)s->targets[i].type;
        buf[n++] = (uint8_t)s->targets[i].cell.c;
        buf[n++] = (uint8_t)s->targets[i].cell.r;
    }
    return arm_fnv1a64(buf, n);
}

int arm_scenario_target_at(const arm_scenario_t *s, arm_cell_t a) {
    int i;

    for (i = 0; i < s->n_targets && i < ARM_MAX_TARGETS; i++)
        if (arm_cell_eq(s->targets[i].cell, a)) return i;
    return -1;
}
