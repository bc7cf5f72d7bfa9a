/*
 * libFuzzer target: the scenario parser (core/scenario.c, docs/FORMATS.md "Scenario files").
 *
 * Input: the bytes of a scenario file. Properties checked on every input:
 *   - arm_scenario_parse never crashes, reads only text[0..len), returns ARM_OK or a
 *     negative arm_err_t and leaves a NUL-terminated "PATH:..." message on failure, also
 *     with a tiny error buffer and with none;
 *   - arm_scenario_load on the same bytes written to a file gives the same result, the same
 *     message and the same scenario (the buffer and the streaming line splitters agree);
 *   - an accepted scenario obeys the documented invariants (every cell in the grid, targets
 *     off obstacles, F and each other, one robot per start, parameters in range, a valid
 *     name), and the core code that consumes it (layout hash, MDP episode, feature maps,
 *     obstacle rectangles, metrics at instant 0) runs without a sanitizer report.
 */
#include <unistd.h>

#include "core/geometry.h"
#include "core/mdp.h"
#include "core/metrics.h"
#include "core/rng.h"
#include "core/scenario.h"
#include "fuzz/fuzz_common.h"

#define FUZZ_SCN_NAME "fuzz.scn"

static char g_path[256];

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc;
    (void)argv;
    const char *dir = getenv("TMPDIR");
    snprintf(g_path, sizeof g_path, "%s/armchair-fuzz-%d-" FUZZ_SCN_NAME,
             dir && *dir ? dir : "/tmp", (int)getpid());
    return 0;
}

static void check_cell(arm_cell_t a, const char *what) {
    FUZZ_CHECK(arm_cell_in_grid(a), "%s (%d, %d) outside the grid", what, a.c, a.r);
}

static void check_name(const char *name) {
    size_t n = strnlen(name, 64);
    FUZZ_CHECK(n >= 1 && n <= 63, "name length %zu", n);
    for (size_t i = 0; i < n; i++) {
        char ch = name[i];
        bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '-';
        FUZZ_CHECK(ok, "name has character 0x%02x", (unsigned char)ch);
    }
}

static void check_scenario(const arm_scenario_t *s) {
    char err[ARM_ERRMSG_LEN];
    check_name(s->name);
    FUZZ_CHECK(arm_params_validate(&s->params, err, sizeof err) == ARM_OK,
               "accepted parameters fail arm_params_validate: %s", err);
    check_cell(s->terminal, "terminal");
    check_cell(s->human_start, "human start");
    FUZZ_CHECK(!arm_scenario_is_obstacle(s, s->terminal), "terminal on an obstacle");
    FUZZ_CHECK(!arm_scenario_is_obstacle(s, s->human_start), "human start on an obstacle");
    FUZZ_CHECK(s->n_targets >= 0 && s->n_targets <= ARM_MAX_TARGETS, "n_targets %d", s->n_targets);
    FUZZ_CHECK(s->n_robots >= 0 && s->n_robots <= ARM_MAX_ROBOTS, "n_robots %d", s->n_robots);
    for (int e = 0; e < s->n_targets; e++) {
        const arm_target_t *t = &s->targets[e];
        check_cell(t->cell, "target");
        FUZZ_CHECK(t->type == ARM_TARGET_A || t->type == ARM_TARGET_B, "target type %d",
                   (int)t->type);
        FUZZ_CHECK(!arm_scenario_is_obstacle(s, t->cell), "target %d on an obstacle", e);
        FUZZ_CHECK(!arm_cell_eq(t->cell, s->terminal), "target %d on F", e);
        for (int f = 0; f < e; f++)
            FUZZ_CHECK(!arm_cell_eq(t->cell, s->targets[f].cell), "targets %d and %d share a cell",
                       f, e);
        FUZZ_CHECK(arm_scenario_target_at(s, t->cell) == e, "target_at disagrees for %d", e);
    }
    for (int k = 0; k < s->n_robots; k++) {
        check_cell(s->robot_start[k], "robot start");
        FUZZ_CHECK(!arm_scenario_is_obstacle(s, s->robot_start[k]), "robot %d on an obstacle",
                   k + 1);
        for (int j = 0; j < k; j++)
            FUZZ_CHECK(!arm_cell_eq(s->robot_start[k], s->robot_start[j]),
                       "robots %d and %d share a start", j + 1, k + 1);
    }
    for (int r = 0; r < ARM_GRID; r++)
        for (int c = 0; c < ARM_GRID; c++)
            FUZZ_CHECK(s->obstacle[r][c] <= 1, "obstacle byte %d", s->obstacle[r][c]);
}

/* Run the core code that consumes a scenario: each of these is reached by every process. */
static void exercise(const arm_scenario_t *s) {
    (void)arm_scenario_layout_hash(s);

    arm_mdp_env_t env;
    arm_mdp_env_from_scenario(&env, s);
    arm_mdp_state_t st, next;
    arm_mdp_reset(&env, s->human_start, &st);
    arm_rng_t g;
    arm_rng_init(&g, arm_scenario_layout_hash(s));
    float feat[ARM_N_CHANNELS][ARM_GRID][ARM_GRID];
    for (int i = 0; i <= s->params.max_steps && !st.done; i++) {
        double reward = 0.0;
        int a = (int)arm_rng_uniform_int(&g, ARM_N_ACTIONS);
        FUZZ_CHECK(arm_mdp_step(&env, &st, a, &next, &reward) == ARM_OK, "mdp step %d", i);
        FUZZ_CHECK(arm_cell_in_grid(next.pos), "mdp left the grid");
        FUZZ_CHECK(next.t == st.t + 1, "mdp step counter");
        st = next;
    }
    FUZZ_CHECK(st.done, "episode did not end within max_steps = %d", s->params.max_steps);
    arm_mdp_features(&env, &st, feat);

    arm_box_t rects[ARM_MAX_OBST_RECTS];
    int nr = arm_geom_obstacle_rects(s, rects);
    FUZZ_CHECK(nr >= 0 && nr <= ARM_MAX_OBST_RECTS, "obstacle rects %d", nr);

    arm_metrics_t m;
    arm_metrics_settings_t ms;
    char err[ARM_ERRMSG_LEN];
    arm_metrics_default_settings(&ms);
    if (arm_metrics_init(&m, s, s->n_robots, &ms, err, sizeof err) == ARM_OK) {
        double robot_xy[ARM_MAX_ROBOTS][2];
        for (int k = 0; k < s->n_robots; k++) {
            robot_xy[k][0] = arm_cell_x_m(s->robot_start[k]);
            robot_xy[k][1] = arm_cell_y_m(s->robot_start[k]);
        }
        double human_xy[2] = { arm_cell_x_m(s->human_start), arm_cell_y_m(s->human_start) };
        arm_event_t ev[64];
        int n_ev = 0;
        arm_metrics_substep(&m, robot_xy, human_xy);
        int rc = arm_metrics_sample(&m, robot_xy, human_xy, s->human_start, false, ev, 64, &n_ev);
        FUZZ_CHECK(rc == ARM_OK || rc == ARM_ERR_CAPACITY, "metrics sample %d", rc);
    }
}

/* Field by field (padding bytes are not compared). */
static void check_same(const arm_scenario_t *a, const arm_scenario_t *b) {
    FUZZ_CHECK(strcmp(a->name, b->name) == 0, "load: name '%s' vs '%s'", a->name, b->name);
    const arm_params_t *p = &a->params, *q = &b->params;
    FUZZ_CHECK(p->substeps == q->substeps && p->max_steps == q->max_steps &&
                   p->horizon_max == q->horizon_max,
               "load: integer parameters differ");
    const double pa[] = { p->sample_period_s, p->reward_a,       p->reward_b,  p->reward_collision,
                          p->reward_move,     p->reward_fail,    p->gamma,     p->robot_size_m,
                          p->human_size_x_m,  p->human_size_y_m, p->v_max_mps, p->a_max_mps2,
                          p->comm_radius_m,   p->gamma_u,        p->gamma_t };
    const double qa[] = { q->sample_period_s, q->reward_a,       q->reward_b,  q->reward_collision,
                          q->reward_move,     q->reward_fail,    q->gamma,     q->robot_size_m,
                          q->human_size_x_m,  q->human_size_y_m, q->v_max_mps, q->a_max_mps2,
                          q->comm_radius_m,   q->gamma_u,        q->gamma_t };
    FUZZ_CHECK(memcmp(pa, qa, sizeof pa) == 0, "load: real parameters differ");
    FUZZ_CHECK(memcmp(a->obstacle, b->obstacle, sizeof a->obstacle) == 0, "load: obstacles");
    FUZZ_CHECK(arm_cell_eq(a->terminal, b->terminal) && arm_cell_eq(a->human_start, b->human_start),
               "load: terminal or human start differ");
    FUZZ_CHECK(a->n_targets == b->n_targets && a->n_robots == b->n_robots, "load: counts differ");
    for (int e = 0; e < a->n_targets && e < ARM_MAX_TARGETS; e++)
        FUZZ_CHECK(a->targets[e].type == b->targets[e].type &&
                       arm_cell_eq(a->targets[e].cell, b->targets[e].cell),
                   "load: target %d", e);
    for (int k = 0; k < a->n_robots && k < ARM_MAX_ROBOTS; k++)
        FUZZ_CHECK(arm_cell_eq(a->robot_start[k], b->robot_start[k]), "load: robot %d", k + 1);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static arm_scenario_t s1, s2;
    char err1[ARM_ERRMSG_LEN], err2[ARM_ERRMSG_LEN], tiny[8];

    /* Copy into an exact-size heap buffer so ASan sees any read past the end. */
    char *text = malloc(size ? size : 1);
    FUZZ_CHECK(text != NULL, "malloc");
    if (size) memcpy(text, data, size);

    memset(&s1, 0xA5, sizeof s1);
    int rc = arm_scenario_parse(&s1, text, size, g_path, err1, sizeof err1);
    FUZZ_CHECK(rc == ARM_OK || (rc < 0 && rc > ARM_ERR_LAST), "return code %d", rc);
    fuzz_check_errmsg(err1, sizeof err1);
    if (rc != ARM_OK)
        FUZZ_CHECK(strncmp(err1, g_path, strlen(g_path)) == 0 && err1[strlen(g_path)] == ':',
                   "message does not start with the path: '%s'", err1);

    /* Same result with a tiny buffer and with none. */
    memset(&s2, 0, sizeof s2);
    FUZZ_CHECK(arm_scenario_parse(&s2, text, size, g_path, tiny, sizeof tiny) == rc,
               "tiny error buffer changed the result");
    fuzz_check_errmsg(tiny, sizeof tiny);
    FUZZ_CHECK(arm_scenario_parse(&s2, text, size, g_path, NULL, 0) == rc,
               "no error buffer changed the result");

    /* The file loader agrees with the buffer parser. */
    FILE *f = fopen(g_path, "wb");
    if (f != NULL) {
        size_t w = size ? fwrite(text, 1, size, f) : 0;
        fclose(f);
        if (w == size) {
            memset(&s2, 0xA5, sizeof s2);
            int rc2 = arm_scenario_load(&s2, g_path, err2, sizeof err2);
            fuzz_check_errmsg(err2, sizeof err2);
            FUZZ_CHECK(rc2 == rc, "load gave %d, parse %d ('%s' / '%s')", rc2, rc, err2, err1);
            if (rc != ARM_OK)
                FUZZ_CHECK(strcmp(err1, err2) == 0, "messages differ: parse '%s', load '%s'", err1,
                           err2);
            else
                check_same(&s1, &s2);
        }
        unlink(g_path);
    }

    if (rc == ARM_OK) {
        check_scenario(&s1);
        exercise(&s1);
    }
    free(text);
    return 0;
}
