/*
 * ARMCHAIR shared core: capacities, error codes, small helpers.
 *
 * Every action function in the C code returns an int: ARM_OK (0) on success or a negative
 * arm_err_t. Predicates return bool. Solve outcomes (planner) are a separate status enum.
 */
#ifndef ARM_COMMON_H
#define ARM_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>

#define ARM_GRID        7   /* cells per side of the arena (1 m cells) */
#define ARM_N_CELLS     49  /* ARM_GRID * ARM_GRID, flat index r * 7 + c */
#define ARM_N_ACTIONS   5   /* 0 north, 1 south, 2 west, 3 east, 4 collect */
#define ARM_N_CHANNELS  5   /* feature maps: pos, A, B, obs, ter */
#define ARM_MAX_TARGETS 8   /* targets per scenario (tables hold 2^n rows) */
#define ARM_MAX_ROBOTS  9   /* robot digits 1..9 */
#define ARM_MAX_HORIZON 40  /* steps of prediction / MILP horizon */
#define ARM_ERRMSG_LEN  512 /* size of caller-provided error message buffers */

enum arm_action { ARM_NORTH = 0, ARM_SOUTH = 1, ARM_WEST = 2, ARM_EAST = 3, ARM_COLLECT = 4 };

typedef enum arm_err {
    ARM_OK = 0,
    ARM_ERR_IO = -1,       /* file cannot be opened / read / written */
    ARM_ERR_PARSE = -2,    /* malformed text input */
    ARM_ERR_INVALID = -3,  /* semantically invalid input or argument */
    ARM_ERR_RANGE = -4,    /* value out of its valid range */
    ARM_ERR_CAPACITY = -5, /* exceeds a fixed capacity */
    ARM_ERR_FORMAT = -6,   /* binary file: truncated, bad magic, bad size */
    ARM_ERR_VERSION = -7,  /* unsupported file version */
    ARM_ERR_CHECKSUM = -8, /* checksum mismatch */
    ARM_ERR_MISMATCH = -9, /* file belongs to another scenario / kind */
    ARM_ERR_NOMEM = -10,   /* allocation failed */
    ARM_ERR_STATE = -11,   /* call not valid in the current state */
    ARM_ERR_LAST = -12     /* sentinel */
} arm_err_t;

/* Static message for an arm_err_t ("unknown error" outside the enum). */
const char *arm_strerror(int err);

/* The one error formatter of the loaders: "NAME: <fmt ...>" into err[0..errlen) (nothing
 * when err is NULL or errlen 0; cut to fit); returns rc, so that a loader can
 * `return arm_errf(err, errlen, ARM_ERR_FORMAT, path, "bad magic");`. */
int arm_errf(char *err, size_t errlen, int rc, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

/* A grid cell: column c along x, row r along y, both 0..6 when valid. */
typedef struct arm_cell {
    int c;
    int r;
} arm_cell_t;

static inline bool arm_cell_in_grid(arm_cell_t a) {
    return a.c >= 0 && a.c < ARM_GRID && a.r >= 0 && a.r < ARM_GRID;
}
static inline bool arm_cell_eq(arm_cell_t a, arm_cell_t b) {
    return a.c == b.c && a.r == b.r;
}
static inline int arm_cell_index(arm_cell_t a) {
    return a.r * ARM_GRID + a.c;
}
static inline arm_cell_t arm_cell_from_index(int i) {
    arm_cell_t a = { i % ARM_GRID, i / ARM_GRID };
    return a;
}
/* Centre of a cell in metres. */
static inline double arm_cell_x_m(arm_cell_t a) {
    return a.c + 0.5;
}
static inline double arm_cell_y_m(arm_cell_t a) {
    return a.r + 0.5;
}

#endif /* ARM_COMMON_H */
