/*
 * Policy networks in plain C (docs/FORMATS.md "Policy networks"): the trained pi* and
 * pi_hat read from their ARMNET files (data/models/<name>.net, written once by the offline
 * export stage from the torch weights), and compiled into the policy tables of any layout
 * without PyTorch (armchair-tablegen).
 *
 * The file describes the network: the input encoding (the five feature maps, optional 3x3
 * convolutions, optional egocentric 13x13 view), every fully connected layer with its sizes
 * and activation, and a softmax output over the 5 actions. A retrained net of another size
 * loads without code changes, within the capacities below.
 *
 * Byte-identical output on any machine: every value is computed in IEEE binary64 in one
 * fixed order (a dot product starts from the bias and adds the products in ascending input
 * index; a convolution adds in (input channel, kernel row, kernel column) order and skips
 * the padded zeros), exp is evaluated by a fixed polynomial with + - * / and an exact
 * ldexp only (arm_net_exp, not libm), the row is normalized by its sum in action order and
 * each probability is rounded once, binary64 to binary32 round-to-nearest-even. This code
 * is compiled with -ffp-contract=off (no fused multiply-add) and needs FLT_EVAL_METHOD 0.
 *
 * arm_policy_net_load allocates the weights once; forward passes use a caller-owned
 * scratch struct and never allocate. arm_policy_net_destroy is NULL-safe.
 */
#ifndef ARM_POLICY_NET_H
#define ARM_POLICY_NET_H

#include "core/arm_common.h"
#include "core/policy_table.h"
#include "core/scenario.h"

#define ARM_NET_VERSION      1
#define ARM_NET_MAX_CONV     4          /* convolution layers */
#define ARM_NET_MAX_LINEAR   8          /* fully connected layers, output layer included */
#define ARM_NET_MAX_WIDTH    4096       /* units of any layer (and channels*49 of a conv) */
#define ARM_NET_MAX_FLOATS   (1u << 26) /* parameters in one file (256 MiB of float32) */
#define ARM_NET_EGO          13         /* egocentric window side (2 * grid - 1) */
#define ARM_NET_EGO_CHANNELS 4          /* A, B, obstacles, terminal; outside reads 0,0,1,0 */
#define ARM_NET_TEXT_LEN     64         /* name and source note, NUL included */

typedef enum arm_net_act {
    ARM_NET_ACT_NONE = 0,
    ARM_NET_ACT_RELU = 1,
    ARM_NET_ACT_LEAKY_RELU = 2 /* slope 0.01 for x < 0 */
} arm_net_act_t;

typedef struct arm_net_layer {
    int n_in, n_out; /* linear: units; conv: channels */
    arm_net_act_t act;
    const float *weight; /* linear [n_out][n_in]; conv [n_out][n_in][3][3] */
    const float *bias;   /* [n_out] */
} arm_net_layer_t;

typedef struct arm_policy_net {
    uint32_t version;
    arm_policy_kind_t kind;        /* the table kind it compiles to */
    char name[ARM_NET_TEXT_LEN];   /* pi_star, pi_hat */
    char source[ARM_NET_TEXT_LEN]; /* copied into every table's source note */
    char weights_sha256[65];       /* hex, of the torch weights (nets.weights_sha256) */
    int n_conv;
    arm_net_layer_t conv[ARM_NET_MAX_CONV];
    bool ego; /* egocentric view appended after the maps */
    int n_linear;
    arm_net_layer_t linear[ARM_NET_MAX_LINEAR];
    int max_width; /* widest vector of a forward pass */
    float *params; /* every weight and bias (one allocation) */
    size_t n_params;
} arm_policy_net_t;

/* Scratch of one forward pass (caller-owned, ~100 KiB: put it on the heap or in static
 * storage, not in a small stack). */
typedef struct arm_net_scratch {
    double a[ARM_NET_MAX_WIDTH];
    double b[ARM_NET_MAX_WIDTH];
} arm_net_scratch_t;

/* Load and verify an ARMNET file. Errors: ARM_ERR_IO (cannot open), ARM_ERR_FORMAT
 * (header line or size wrong), ARM_ERR_VERSION, ARM_ERR_CHECKSUM, ARM_ERR_CAPACITY,
 * ARM_ERR_INVALID (inconsistent sizes, last layer not 5 wide); err gets "PATH: problem"
 * (header problems also name the line). */
int arm_policy_net_load(arm_policy_net_t *n, const char *path, char *err, size_t errlen);

/* Same, from a buffer; name is used in messages. */
int arm_policy_net_parse(arm_policy_net_t *n, const uint8_t *buf, size_t len, const char *name,
                         char *err, size_t errlen);

/* Action probabilities (binary64, before the final rounding) for the five feature maps,
 * index [ch][r][c] as arm_mdp_features writes them. The human's cell for the egocentric
 * view is the first 1 of the pos map in flat order (none: every cell reads as outside). */
void arm_policy_net_probs(const arm_policy_net_t *n,
                          const float maps[ARM_N_CHANNELS][ARM_GRID][ARM_GRID],
                          arm_net_scratch_t *s, double probs[ARM_N_ACTIONS]);

/* The whole table of scenario s, [2^n_targets][49][5] float32 in table order (mask major,
 * flat cell minor; every cell, obstacles and F included), into out (caller-owned, at least
 * 2^n_targets * 245 floats). */
int arm_policy_net_compile(const arm_policy_net_t *n, const arm_scenario_t *s,
                           arm_net_scratch_t *scratch, float *out, size_t out_len, char *err,
                           size_t errlen);

void arm_policy_net_destroy(arm_policy_net_t *n);

/* exp(x) for x <= 0 by + - * / and ldexp only (0 for x < -700): the same bits everywhere. */
double arm_net_exp(double x);

#endif /* ARM_POLICY_NET_H */
