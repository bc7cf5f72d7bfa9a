/*
 * armchair-tablegen: the policy tables of any scenario from the trained networks, without
 * PyTorch (docs/FORMATS.md "Policy networks", core/policy_net.h). Same networks and same
 * scenario give the same bytes on every machine.
 */
#include <errno.h>
#include <fenv.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/atomic_file.h"
#include "core/cli.h"
#include "core/policy_net.h"
#include "core/policy_table.h"
#include "core/scenario.h"

#define TG_PATH_LEN         4096
#define TG_MAX_TABLE_FLOATS ((size_t)(1u << ARM_MAX_TARGETS) * ARM_N_CELLS * ARM_N_ACTIONS)
#define TG_EXIT_FAIL        1
#define TG_EXIT_USAGE       2

static const char *const kind_name[2] = { "human", "airl" };
static const char *const net_file[2] = { "pi_star.net", "pi_hat.net" };

typedef struct tg_settings {
    const char *models_dir;
    const char *net_path[2];
    const char *out_dir;
    bool want[2];
    bool check;
    bool quiet;
} tg_settings_t;

static void usage(FILE *f) {
    fprintf(f, "usage: armchair-tablegen [options] SCENARIO.scn...\n"
               "Compile the policy tables of each scenario from the trained networks, without\n"
               "PyTorch: OUT/<name>.human.tbl from pi* and OUT/<name>.airl.tbl from pi_hat\n"
               "(<name> is the scenario's name; docs/FORMATS.md \"Policy networks\"). The same\n"
               "networks and scenario give the same bytes on every machine.\n"
               "  --models DIR  folder of pi_star.net and pi_hat.net (default data/models)\n"
               "  --human FILE  the pi* network (default DIR/pi_star.net)\n"
               "  --airl FILE   the pi_hat network (default DIR/pi_hat.net)\n"
               "  --kind K      human, airl or both (default both)\n"
               "  --out DIR     where the tables go (default data/tables; created if missing)\n"
               "  --check       write nothing; compare with the tables in --out byte for byte\n"
               "                (exit 1 when one differs or is missing)\n"
               "  --quiet       no line per table\n"
               "  --help        this text\n"
               "Exit status: 0 done, 1 a network, scenario or table failed, 2 usage error.\n"
               "Example: armchair-tablegen --out /tmp/tables my_layout.scn\n");
}

static int mkdir_p(const char *dir) {
    char buf[TG_PATH_LEN];
    size_t n = strlen(dir), i;

    if (n == 0 || n >= sizeof buf) return -1;
    memcpy(buf, dir, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == '\0') {
            char saved = buf[i];

            buf[i] = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
            buf[i] = saved;
        }
    }
    return 0;
}

/* Whole file into *buf (malloc'd); -1 when it cannot be read. */
static long read_all(const char *path, uint8_t **buf) {
    FILE *f = fopen(path, "rb");
    long size;

    *buf = NULL;
    if (f == NULL) return -1;
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0 ||
        (*buf = malloc((size_t)size + 1u)) == NULL ||
        fread(*buf, 1, (size_t)size, f) != (size_t)size) {
        fclose(f);
        free(*buf);
        *buf = NULL;
        return -1;
    }
    fclose(f);
    return size;
}

/* The table file written to PATH.tmp.<pid>, synced and renamed (core/atomic_file.h): a full
 * disk or a signal leaves the old table or none, never a partial one. */
static int write_atomic(const char *path, const uint8_t *buf, size_t len) {
    arm_afile_t af;
    char err[ARM_ERRMSG_LEN + TG_PATH_LEN];

    if (arm_afile_open(&af, path, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-tablegen: %s (no table written)\n", err);
        return -1;
    }
    if (fwrite(buf, 1, len, af.f) != len) {
        fprintf(stderr, "armchair-tablegen: %s: write failed: %s (no table written)\n", path,
                strerror(errno));
        arm_afile_abort(&af);
        return -1;
    }
    if (arm_afile_commit(&af, err, sizeof err) != ARM_OK) {
        fprintf(stderr, "armchair-tablegen: %s (no table written)\n", err);
        return -1;
    }
    return 0;
}

/* One table: compile, encode (checked), then write or compare. */
static int one_table(const tg_settings_t *cfg, const arm_policy_net_t *net, const arm_scenario_t *s,
                     int kind, arm_net_scratch_t *scratch, float *probs, uint8_t *file) {
    char err[ARM_ERRMSG_LEN], path[TG_PATH_LEN];
    size_t bytes = arm_policy_table_file_bytes(s->n_targets);
    uint8_t *old = NULL;
    long old_len;
    int rc;

    if (snprintf(path, sizeof path, "%s/%s.%s.tbl", cfg->out_dir, s->name, kind_name[kind]) >=
        (int)sizeof path) {
        fprintf(stderr, "armchair-tablegen: output path too long\n");
        return -1;
    }
    rc = arm_policy_net_compile(net, s, scratch, probs, TG_MAX_TABLE_FLOATS, err, sizeof err);
    if (rc == ARM_OK)
        rc = arm_policy_table_encode(s, (arm_policy_kind_t)kind, probs, net->source, file, bytes,
                                     err, sizeof err);
    if (rc != ARM_OK) {
        fprintf(stderr, "armchair-tablegen: %s table of %s: %s\n", kind_name[kind], s->name, err);
        return -1;
    }
    old_len = read_all(path, &old);
    if (cfg->check) {
        bool same = old_len == (long)bytes && memcmp(old, file, bytes) == 0;

        if (!same)
            fprintf(stderr, "armchair-tablegen: %s %s the compiled table (%zu bytes)\n", path,
                    old_len < 0 ? "is missing; expected" : "differs from", bytes);
        else if (!cfg->quiet)
            printf("same %s\n", path);
        free(old);
        return same ? 0 : -1;
    }
    if (old_len == (long)bytes && memcmp(old, file, bytes) == 0) {
        free(old);
        if (!cfg->quiet)
            printf("unchanged %s (%d targets, from %s)\n", path, s->n_targets, net->source);
        return 0;
    }
    free(old);
    if (write_atomic(path, file, bytes) != 0) return -1;
    if (!cfg->quiet)
        printf("wrote %s (%d targets, %zu bytes, from %s)\n", path, s->n_targets, bytes,
               net->source);
    return 0;
}

int main(int argc, char **argv) {
    static const struct option opts[] = {
        { "models", required_argument, NULL, 'm' }, { "human", required_argument, NULL, 'H' },
        { "airl", required_argument, NULL, 'A' },   { "kind", required_argument, NULL, 'k' },
        { "out", required_argument, NULL, 'o' },    { "check", no_argument, NULL, 'c' },
        { "quiet", no_argument, NULL, 'q' },        { NULL, 0, NULL, 0 },
    };
    tg_settings_t cfg = {
        "data/models", { NULL, NULL }, "data/tables", { true, true }, false, false
    };
    char paths[2][TG_PATH_LEN], err[ARM_ERRMSG_LEN];
    arm_policy_net_t nets[2];
    arm_net_scratch_t *scratch = NULL;
    float *probs = NULL;
    uint8_t *file = NULL;
    int c, k, i, failures = 0, first = 0;
    arm_cli_t cli; /* core/cli.h; the scenario files are the operands */
    const char *optval;

    arm_cli_init(&cli, "armchair-tablegen", argc, argv, opts, "", true);
    while ((c = arm_cli_next(&cli)) != ARM_CLI_END) {
        optval = cli.arg;
        switch (c) {
        case 'm': cfg.models_dir = optval; break;
        case 'H': cfg.net_path[0] = optval; break;
        case 'A': cfg.net_path[1] = optval; break;
        case 'o': cfg.out_dir = optval; break;
        case 'c': cfg.check = true; break;
        case 'q': cfg.quiet = true; break;
        case 'k':
            cfg.want[0] = strcmp(optval, "human") == 0 || strcmp(optval, "both") == 0;
            cfg.want[1] = strcmp(optval, "airl") == 0 || strcmp(optval, "both") == 0;
            if (!cfg.want[0] && !cfg.want[1]) {
                fprintf(stderr, "armchair-tablegen: --kind %s: expected human, airl or both\n",
                        optval);
                return TG_EXIT_USAGE;
            }
            break;
        case ARM_CLI_HELP: usage(stdout); return 0;
        default: return TG_EXIT_USAGE; /* ARM_CLI_ERROR: the line is printed */
        }
    }
    if (arm_cli_operands(&cli, &first) == 0) {
        fprintf(stderr, "armchair-tablegen: no scenario file given (try --help)\n");
        return TG_EXIT_USAGE;
    }
    fesetround(FE_TONEAREST); /* the one rounding rule (binary64 -> binary32) */
    memset(nets, 0, sizeof nets);
    for (k = 0; k < 2; k++) {
        if (!cfg.want[k]) continue;
        if (cfg.net_path[k] == NULL) {
            snprintf(paths[k], sizeof paths[k], "%s/%s", cfg.models_dir, net_file[k]);
            cfg.net_path[k] = paths[k];
        }
        if (arm_policy_net_load(&nets[k], cfg.net_path[k], err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-tablegen: %s network: %s\n", kind_name[k], err);
            failures++;
        } else if ((int)nets[k].kind != k) {
            fprintf(stderr, "armchair-tablegen: %s: holds the %s policy, given as --%s\n",
                    cfg.net_path[k], kind_name[nets[k].kind], kind_name[k]);
            failures++;
        }
    }
    if (failures > 0) goto done;
    if (!cfg.check && mkdir_p(cfg.out_dir) != 0) {
        fprintf(stderr, "armchair-tablegen: --out %s: cannot create: %s\n", cfg.out_dir,
                strerror(errno));
        failures++;
        goto done;
    }
    scratch = malloc(sizeof *scratch);
    probs = malloc(TG_MAX_TABLE_FLOATS * sizeof *probs);
    file = malloc(arm_policy_table_file_bytes(ARM_MAX_TARGETS));
    if (scratch == NULL || probs == NULL || file == NULL) {
        fprintf(stderr, "armchair-tablegen: out of memory\n");
        failures++;
        goto done;
    }
    for (i = first; i < argc; i++) {
        arm_scenario_t s;

        if (arm_scenario_load(&s, argv[i], err, sizeof err) != ARM_OK) {
            fprintf(stderr, "armchair-tablegen: %s\n", err);
            failures++;
            continue;
        }
        for (k = 0; k < 2; k++)
            if (cfg.want[k] && one_table(&cfg, &nets[k], &s, k, scratch, probs, file) != 0)
                failures++;
    }
done:
    free(scratch);
    free(probs);
    free(file);
    arm_policy_net_destroy(&nets[0]);
    arm_policy_net_destroy(&nets[1]);
    return failures > 0 ? TG_EXIT_FAIL : 0;
}
