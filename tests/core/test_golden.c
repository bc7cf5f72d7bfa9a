/*
 * Golden vectors (docs/FORMATS.md "Golden vectors"): every record of
 * data/golden/mdp_golden.txt, written by the Python twin (python -m armchair_offline.golden),
 * is recomputed with the C core and must agree exactly. ARM_GOLDEN=path overrides the file.
 * Run from the repository root. The test is skipped while the file does not exist.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/mdp.h"
#include "core/policy_table.h"
#include "core/rng.h"
#include "core/scenario.h"

#define GOLDEN_PATH        "data/golden/mdp_golden.txt"
#define GOLDEN_MAX_LINE    1024
#define GOLDEN_MAX_TOKENS  40
#define GOLDEN_MAX_ENVS    256
#define GOLDEN_MAX_REPORTS 20
#define BASE_SCENARIO      "scenarios/env1_sparse.scn"

enum cov_kind {
    COV_RNG,
    COV_STREAM,
    COV_UINT,
    COV_SAMPLE,
    COV_LAYOUT,
    COV_ENV,
    COV_STEP,
    COV_WALL,
    COV_OBSTACLE,
    COV_COLLECT_A,
    COV_COLLECT_B,
    COV_COLLECT_EMPTY,
    COV_REACH_F,
    COV_TIME_LIMIT,
    COV_N
};
static const char *const cov_names[COV_N] = {
    "rng",  "stream",   "uint",      "sample",    "layout",        "env",     "step",
    "wall", "obstacle", "collect_a", "collect_b", "collect_empty", "reach_f", "time_limit",
};

typedef struct golden {
    const char *path;
    int line;
    int failures;
    int cov[COV_N];
    arm_mdp_env_t base;
    bool have_env[GOLDEN_MAX_ENVS];
    arm_mdp_env_t env[GOLDEN_MAX_ENVS];
    arm_mdp_state_t episode[GOLDEN_MAX_ENVS]; /* the state the next step record starts from */
} golden_t;

__attribute__((format(printf, 2, 3))) static void gfail(golden_t *g, const char *fmt, ...) {
    char msg[ARM_ERRMSG_LEN];
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (g->failures < GOLDEN_MAX_REPORTS) print_error("%s:%d: %s\n", g->path, g->line, msg);
    g->failures++;
}

static bool to_u64(const char *s, int base, uint64_t *out) {
    char *end;

    if (s[0] == '-' || s[0] == '+' || s[0] == '\0') return false;
    errno = 0;
    *out = strtoull(s, &end, base);
    return errno == 0 && *end == '\0';
}

static bool to_int(const char *s, int *out) {
    char *end;
    long v;

    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || *end != '\0' || end == s || v < -1000000 || v > 1000000) return false;
    *out = (int)v;
    return true;
}

static bool to_double(const char *s, double *out) {
    char *end;

    *out = strtod(s, &end);
    return end != s && *end == '\0';
}

static bool to_cell(const char *c, const char *r, arm_cell_t *out) {
    return to_int(c, &out->c) && to_int(r, &out->r) && arm_cell_in_grid(*out);
}

static void check_rng(golden_t *g, char **tok, int n) {
    arm_rng_t r;
    uint64_t seed, v;
    double f, got_f;
    int i;

    if (n != 9 || !to_u64(tok[1], 10, &seed)) {
        gfail(g, "rng: malformed record");
        return;
    }
    arm_rng_init(&r, seed);
    for (i = 0; i < 5; i++) {
        uint64_t got = arm_rng_next(&r);

        if (!to_u64(tok[2 + i], 10, &v) || v != got)
            gfail(g, "rng %s: v%d expected %s, C gives %llu", tok[1], i, tok[2 + i],
                  (unsigned long long)got);
    }
    if (!to_u64(tok[7], 10, &v) || v != arm_rng_uniform_int(&r, 7))
        gfail(g, "rng %s: uniform_int(7) differs", tok[1]);
    got_f = arm_rng_uniform01(&r);
    if (!to_double(tok[8], &f) || f != got_f)
        gfail(g, "rng %s: uniform01 expected %s, C gives %.17g", tok[1], tok[8], got_f);
}

static void check_stream(golden_t *g, char **tok, int n) {
    arm_rng_t r;
    uint64_t seed, sid, v;
    int i;

    if (n != 5 || !to_u64(tok[1], 10, &seed) || !to_u64(tok[2], 10, &sid)) {
        gfail(g, "stream: malformed record");
        return;
    }
    arm_rng_init_stream(&r, seed, sid);
    for (i = 0; i < 2; i++) {
        uint64_t got = arm_rng_next(&r);

        if (!to_u64(tok[3 + i], 10, &v) || v != got)
            gfail(g, "stream %s %s: value %d expected %s, C gives %llu", tok[1], tok[2], i,
                  tok[3 + i], (unsigned long long)got);
    }
}

static void check_uint(golden_t *g, char **tok, int n) {
    arm_rng_t r;
    uint64_t seed, nn, v;
    int i;

    if (n != 6 || !to_u64(tok[1], 10, &seed) || !to_u64(tok[2], 10, &nn) || nn < 1 ||
        nn > UINT32_MAX) {
        gfail(g, "uint: malformed record");
        return;
    }
    arm_rng_init(&r, seed);
    for (i = 0; i < 3; i++) {
        uint32_t got = arm_rng_uniform_int(&r, (uint32_t)nn);

        if (!to_u64(tok[3 + i], 10, &v) || v != got)
            gfail(g, "uint %s %s: draw %d expected %s, C gives %u", tok[1], tok[2], i, tok[3 + i],
                  got);
    }
}

static void check_sample(golden_t *g, char **tok, int n) {
    arm_rng_t r;
    uint64_t seed;
    float p[ARM_N_ACTIONS];
    int a, want, got;

    if (n != 8 || !to_u64(tok[1], 10, &seed) || !to_int(tok[7], &want)) {
        gfail(g, "sample: malformed record");
        return;
    }
    for (a = 0; a < ARM_N_ACTIONS; a++) {
        char *end;

        p[a] = strtof(tok[2 + a], &end);
        if (end == tok[2 + a] || *end != '\0') {
            gfail(g, "sample: bad probability '%s'", tok[2 + a]);
            return;
        }
    }
    arm_rng_init(&r, seed);
    got = arm_rng_sample(&r, p, ARM_N_ACTIONS);
    if (got != want) gfail(g, "sample %s: expected %d, C gives %d", tok[1], want, got);
}

static void check_layout(golden_t *g, char **tok, int n) {
    arm_scenario_t s;
    char err[ARM_ERRMSG_LEN];
    uint64_t want, got;

    if (n != 3 || !to_u64(tok[2], 16, &want)) {
        gfail(g, "layout: malformed record");
        return;
    }
    if (arm_scenario_load(&s, tok[1], err, sizeof err) != ARM_OK) {
        gfail(g, "layout: %s", err);
        return;
    }
    got = arm_scenario_layout_hash(&s);
    if (got != want)
        gfail(g, "layout %s: expected %s, C gives 0x%016llx", tok[1], tok[2],
              (unsigned long long)got);
}

static void check_env(golden_t *g, char **tok, int n) {
    arm_mdp_env_t e;
    arm_cell_t start, want_start;
    int id, n_t, i;

    if (n < 5 || !to_int(tok[1], &id) || id < 0 || id >= GOLDEN_MAX_ENVS || !to_int(tok[4], &n_t) ||
        n_t < 0 || n_t > ARM_MAX_TARGETS || n != 7 + 3 * n_t) {
        gfail(g, "env: malformed record (ids must be 0..%d)", GOLDEN_MAX_ENVS - 1);
        return;
    }
    if (strcmp(tok[2], "seed") == 0) {
        arm_rng_t r;
        uint64_t seed;

        if (!to_u64(tok[3], 10, &seed)) {
            gfail(g, "env: bad seed '%s'", tok[3]);
            return;
        }
        e = g->base;
        arm_rng_init_stream(&r, seed, ARM_STREAM_ENV);
        arm_mdp_random_env(&e, &start, &r);
    } else if (strcmp(tok[2], "scenario") == 0) {
        arm_scenario_t s;
        char err[ARM_ERRMSG_LEN];

        if (arm_scenario_load(&s, tok[3], err, sizeof err) != ARM_OK) {
            gfail(g, "env: %s", err);
            return;
        }
        arm_mdp_env_from_scenario(&e, &s);
        start = s.human_start;
    } else {
        gfail(g, "env: unknown source '%s' (seed or scenario)", tok[2]);
        return;
    }
    if (e.n_targets != n_t) {
        gfail(g, "env %d: expected %d targets, C gives %d", id, n_t, e.n_targets);
        return;
    }
    for (i = 0; i < n_t; i++) {
        const char *t = tok[5 + 3 * i];
        arm_cell_t c;
        arm_target_type_t type = strcmp(t, "A") == 0 ? ARM_TARGET_A : ARM_TARGET_B;

        if ((strcmp(t, "A") != 0 && strcmp(t, "B") != 0) ||
            !to_cell(tok[6 + 3 * i], tok[7 + 3 * i], &c)) {
            gfail(g, "env %d: malformed target %d", id, i);
            return;
        }
        if (e.targets[i].type != type || !arm_cell_eq(e.targets[i].cell, c))
            gfail(g, "env %d: target %d expected %s (%d, %d), C gives %c (%d, %d)", id, i, t, c.c,
                  c.r, e.targets[i].type == ARM_TARGET_A ? 'A' : 'B', e.targets[i].cell.c,
                  e.targets[i].cell.r);
    }
    if (!to_cell(tok[5 + 3 * n_t], tok[6 + 3 * n_t], &want_start)) {
        gfail(g, "env %d: malformed start", id);
        return;
    }
    if (!arm_cell_eq(start, want_start))
        gfail(g, "env %d: start expected (%d, %d), C gives (%d, %d)", id, want_start.c,
              want_start.r, start.c, start.r);
    if (g->have_env[id]) gfail(g, "env %d: second env record with this id", id);
    g->env[id] = e;
    g->have_env[id] = true;
    arm_mdp_reset(&e, want_start, &g->episode[id]);
}

static uint64_t feature_bits(const float f[ARM_GRID][ARM_GRID]) {
    uint64_t bits = 0;
    int i;

    for (i = 0; i < ARM_N_CELLS; i++)
        if (f[i / ARM_GRID][i % ARM_GRID] == 1.0f) bits |= 1ULL << i;
    return bits;
}

static void step_coverage(golden_t *g, const arm_mdp_env_t *e, const arm_mdp_state_t *st, int a,
                          const arm_mdp_state_t *nx) {
    if (a < ARM_COLLECT && arm_cell_eq(nx->pos, st->pos)) {
        static const int dc[4] = { 0, 0, -1, 1 }, dr[4] = { 1, -1, 0, 0 };
        arm_cell_t cand = { st->pos.c + dc[a], st->pos.r + dr[a] };

        g->cov[arm_cell_in_grid(cand) ? COV_OBSTACLE : COV_WALL]++;
    }
    if (a == ARM_COLLECT) {
        int k = arm_mdp_target_here(e, st->pos, st->remaining);

        g->cov[k < 0                                ? COV_COLLECT_EMPTY
               : e->targets[k].type == ARM_TARGET_A ? COV_COLLECT_A
                                                    : COV_COLLECT_B]++;
    }
    if (nx->done) g->cov[arm_cell_eq(nx->pos, e->terminal) ? COV_REACH_F : COV_TIME_LIMIT]++;
}

static void check_step(golden_t *g, char **tok, int n) {
    arm_mdp_state_t st, nx, want;
    float feat[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];
    uint64_t rem, rem2, bits;
    char rtext[64];
    double reward, want_reward;
    int id, a, done, ch;
    const arm_mdp_env_t *e;

    if (n != 18 || !to_int(tok[1], &id) || id < 0 || id >= GOLDEN_MAX_ENVS ||
        !to_cell(tok[2], tok[3], &st.pos) || !to_u64(tok[4], 10, &rem) || rem > UINT32_MAX ||
        !to_int(tok[5], &st.t) || !to_int(tok[6], &a) || !to_cell(tok[7], tok[8], &want.pos) ||
        !to_u64(tok[9], 10, &rem2) || rem2 > UINT32_MAX || !to_int(tok[10], &want.t) ||
        !to_double(tok[11], &want_reward) || !to_int(tok[12], &done) || (done != 0 && done != 1)) {
        gfail(g, "step: malformed record");
        return;
    }
    if (!g->have_env[id]) {
        gfail(g, "step: no env record %d before it", id);
        return;
    }
    e = &g->env[id];
    st.remaining = (uint32_t)rem;
    st.done = false;
    {
        const arm_mdp_state_t *ep = &g->episode[id];

        if (ep->done || !arm_cell_eq(ep->pos, st.pos) || ep->remaining != st.remaining ||
            ep->t != st.t)
            gfail(g,
                  "step %d: recorded state (%d, %d) rem %u t %d is not the episode's "
                  "(%d, %d) rem %u t %d%s",
                  id, st.pos.c, st.pos.r, st.remaining, st.t, ep->pos.c, ep->pos.r, ep->remaining,
                  ep->t, ep->done ? " (done)" : "");
    }
    want.remaining = (uint32_t)rem2;
    want.done = done == 1;
    if (arm_mdp_step(e, &st, a, &nx, &reward) != ARM_OK) {
        gfail(g, "step %d: C rejects action %d", id, a);
        return;
    }
    if (!arm_cell_eq(nx.pos, want.pos) || nx.remaining != want.remaining || nx.t != want.t ||
        nx.done != want.done)
        gfail(g,
              "step %d: expected (%d, %d) rem %u t %d done %d, C gives (%d, %d) rem %u t %d "
              "done %d",
              id, want.pos.c, want.pos.r, want.remaining, want.t, want.done, nx.pos.c, nx.pos.r,
              nx.remaining, nx.t, nx.done);
    snprintf(rtext, sizeof rtext, "%.17g", reward);
    if (reward != want_reward || strcmp(rtext, tok[11]) != 0)
        gfail(g, "step %d: reward expected %s, C gives %s", id, tok[11], rtext);
    arm_mdp_features(e, &nx, feat);
    for (ch = 0; ch < ARM_N_CHANNELS; ch++) {
        uint64_t got = feature_bits((const float(*)[ARM_GRID])feat[ch]);

        if (!to_u64(tok[13 + ch], 16, &bits) || bits != got)
            gfail(g, "step %d: feature channel %d expected %s, C gives %llx", id, ch, tok[13 + ch],
                  (unsigned long long)got);
    }
    step_coverage(g, e, &st, a, &nx);
    g->episode[id] = nx;
}

static int tokenize(char *line, char **tok) {
    int n = 0;
    char *save = NULL, *t;

    for (t = strtok_r(line, " \t\r\n", &save); t != NULL && n < GOLDEN_MAX_TOKENS;
         t = strtok_r(NULL, " \t\r\n", &save))
        tok[n++] = t;
    return t != NULL ? GOLDEN_MAX_TOKENS + 1 : n;
}

static void check_record(golden_t *g, char *line) {
    char *tok[GOLDEN_MAX_TOKENS];
    static const struct {
        const char *name;
        void (*fn)(golden_t *, char **, int);
        enum cov_kind cov;
    } recs[] = {
        { "rng", check_rng, COV_RNG },          { "stream", check_stream, COV_STREAM },
        { "uint", check_uint, COV_UINT },       { "sample", check_sample, COV_SAMPLE },
        { "layout", check_layout, COV_LAYOUT }, { "env", check_env, COV_ENV },
        { "step", check_step, COV_STEP },
    };
    size_t i;
    int n = tokenize(line, tok);

    if (n == 0 || tok[0][0] == '#') return;
    if (n > GOLDEN_MAX_TOKENS) {
        gfail(g, "too many fields");
        return;
    }
    for (i = 0; i < sizeof recs / sizeof recs[0]; i++) {
        if (strcmp(tok[0], recs[i].name) == 0) {
            recs[i].fn(g, tok, n);
            g->cov[recs[i].cov]++;
            return;
        }
    }
    gfail(g, "unknown record '%s' (update tests/core/test_golden.c and FORMATS.md)", tok[0]);
}

static void test_every_golden_record_agrees_with_the_c_core(void **state) {
    static golden_t g;
    char line[GOLDEN_MAX_LINE + 2], err[ARM_ERRMSG_LEN];
    const char *path = getenv("ARM_GOLDEN");
    arm_scenario_t base;
    FILE *f;
    int i;

    (void)state;
    memset(&g, 0, sizeof g);
    g.path = path != NULL && path[0] != '\0' ? path : GOLDEN_PATH;
    f = fopen(g.path, "r");
    if (f == NULL) {
        print_message("%s: cannot open: %s (make golden writes it)\n", g.path, strerror(errno));
        skip();
    }
    assert_int_equal(arm_scenario_load(&base, BASE_SCENARIO, err, sizeof err), ARM_OK);
    arm_mdp_env_from_scenario(&g.base, &base);
    while (fgets(line, sizeof line, f) != NULL) {
        g.line++;
        if (strlen(line) > GOLDEN_MAX_LINE) {
            gfail(&g, "line too long");
            break;
        }
        check_record(&g, line);
    }
    fclose(f);
    for (i = 0; i < GOLDEN_MAX_ENVS; i++) {
        if (g.have_env[i] && !g.episode[i].done) {
            print_error("%s: the episode of env %d does not end in a done state\n", g.path, i);
            g.failures++;
        }
    }
    for (i = 0; i < COV_N; i++) {
        if (g.cov[i] == 0) {
            print_error("%s: no %s case covered\n", g.path, cov_names[i]);
            g.failures++;
        }
    }
    if (g.failures > 0)
        print_error("%s: %d disagreement(s) between the golden file and the C core\n", g.path,
                    g.failures);
    assert_int_equal(g.failures, 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_golden_record_agrees_with_the_c_core),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
