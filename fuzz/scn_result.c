/*
 * Helper of fuzz/diff_scenario.py (not a libFuzzer target): the C parser's verdict on each
 * scenario file named on the command line, one line per file:
 *   PATH<TAB>RC<TAB>HEX(message)                                  on a rejection
 *   PATH<TAB>0<TAB>name<TAB>hash<TAB>H<TAB>F<TAB>targets<TAB>robots<TAB>params   accepted
 * (targets "T:c:r,...", robots "c:r,...", params the 18 numbers in %.17g / %d).
 */
#include <stdio.h>

#include "core/cli.h"
#include "core/scenario.h"

int main(int argc, char **argv) {
    arm_cli_t c; /* core/cli.h: --help, the files are the operands */
    int first = argc;
    arm_cli_init(&c, "scn_result", argc, argv, NULL, "", true);
    for (int id; (id = arm_cli_next(&c)) != ARM_CLI_END;) {
        if (id == ARM_CLI_HELP) {
            printf("usage: scn_result FILE...\n  the C scenario parser's verdict on each file, "
                   "one line per file (fuzz/diff_scenario.py)\n");
            return 0;
        }
        return 2; /* a usage error, printed */
    }
    arm_cli_operands(&c, &first);
    for (int i = first; i < argc; i++) {
        arm_scenario_t s;
        char err[ARM_ERRMSG_LEN];
        int rc = arm_scenario_load(&s, argv[i], err, sizeof err);
        printf("%s\t%d\t", argv[i], rc);
        if (rc != ARM_OK) {
            for (const unsigned char *p = (const unsigned char *)err; *p; p++) printf("%02x", *p);
            printf("\n");
            continue;
        }
        printf("%s\t%016llx\t%d:%d\t%d:%d\t", s.name,
               (unsigned long long)arm_scenario_layout_hash(&s), s.human_start.c, s.human_start.r,
               s.terminal.c, s.terminal.r);
        for (int e = 0; e < s.n_targets; e++)
            printf("%s%d:%d:%d", e ? "," : "", (int)s.targets[e].type, s.targets[e].cell.c,
                   s.targets[e].cell.r);
        printf("\t");
        for (int k = 0; k < s.n_robots; k++)
            printf("%s%d:%d", k ? "," : "", s.robot_start[k].c, s.robot_start[k].r);
        const arm_params_t *p = &s.params;
        printf("\t%.17g %d %d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g "
               "%.17g %.17g %.17g %.17g\n",
               p->sample_period_s, p->substeps, p->max_steps, p->horizon_max, p->reward_a,
               p->reward_b, p->reward_collision, p->reward_move, p->reward_fail, p->gamma,
               p->robot_size_m, p->human_size_x_m, p->human_size_y_m, p->v_max_mps, p->a_max_mps2,
               p->comm_radius_m, p->gamma_u, p->gamma_t);
    }
    return 0;
}
