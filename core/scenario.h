/*
 * Scenario files: parse, validate, hash (format in docs/FORMATS.md "Scenario files").
 *
 * A scenario is the map (obstacles, terminal, targets, human and robot starts) plus the
 * numeric parameters of the world, the human MDP and the MILP. The parser accepts and
 * rejects exactly the files that armchair_offline/scenario.py does.
 *
 * Errors: every function returning int gives ARM_OK or a negative arm_err_t and, when err
 * is not NULL, writes "PATH:LINE: what is wrong" (NUL-terminated, truncated to errlen).
 * Nothing is allocated: arm_scenario_t is a plain value the caller owns.
 */
#ifndef ARM_SCENARIO_H
#define ARM_SCENARIO_H

#include "core/arm_common.h"

typedef enum arm_target_type { ARM_TARGET_A = 0, ARM_TARGET_B = 1 } arm_target_type_t;

typedef struct arm_target {
    arm_target_type_t type;
    arm_cell_t cell;
} arm_target_t;

/* Numeric parameters, names and defaults as the scenario keys of FORMATS.md. */
typedef struct arm_params {
    double sample_period_s;  /* T, s */
    int substeps;            /* physics substeps per step */
    int max_steps;           /* human episode limit, steps */
    int horizon_max;         /* N_max, steps (<= ARM_MAX_HORIZON) */
    double reward_a;         /* R_A */
    double reward_b;         /* R_B */
    double reward_collision; /* R_C */
    double reward_move;      /* R_M */
    double reward_fail;      /* R_F */
    double gamma;            /* MDP discount */
    double robot_size_m;     /* robot body side, m */
    double human_size_x_m;   /* human body along x, m */
    double human_size_y_m;   /* human body along y, m */
    double v_max_mps;        /* robot speed bound, m/s */
    double a_max_mps2;       /* robot acceleration bound per axis, m/s^2 */
    double comm_radius_m;    /* radius of the circle the link octagon is inscribed in, m */
    double gamma_u;          /* MILP input weight */
    double gamma_t;          /* MILP target weight */
} arm_params_t;

typedef struct arm_scenario {
    char name[64];
    arm_params_t params;
    uint8_t obstacle[ARM_GRID][ARM_GRID]; /* [r][c], 1 = obstacle */
    arm_cell_t terminal;
    arm_cell_t human_start;
    int n_targets;
    arm_target_t targets[ARM_MAX_TARGETS]; /* file order (FORMATS.md) */
    int n_robots;
    arm_cell_t robot_start[ARM_MAX_ROBOTS]; /* index 0 = robot 1 */
} arm_scenario_t;

/* Fill p with the defaults of FORMATS.md (the paper's values). */
void arm_params_default(arm_params_t *p);

/* Check every parameter against its range; message names the field. */
int arm_params_validate(const arm_params_t *p, char *err, size_t errlen);

/* Parse the scenario in text[0..len) (need not be NUL-terminated); path names it in errors
 * and gives the default name. */
int arm_scenario_parse(arm_scenario_t *s, const char *text, size_t len, const char *path, char *err,
                       size_t errlen);

/* Read and parse the file at path. */
int arm_scenario_load(arm_scenario_t *s, const char *path, char *err, size_t errlen);

/* FNV-1a 64 layout hash of FORMATS.md "Policy tables" (obstacles, terminal, targets). */
uint64_t arm_scenario_layout_hash(const arm_scenario_t *s);

/* Index of the target on cell a, or -1. */
int arm_scenario_target_at(const arm_scenario_t *s, arm_cell_t a);

static inline bool arm_scenario_is_obstacle(const arm_scenario_t *s, arm_cell_t a) {
    return !arm_cell_in_grid(a) || s->obstacle[a.r][a.c] != 0;
}

#endif /* ARM_SCENARIO_H */
