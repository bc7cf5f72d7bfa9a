"""Shared pytest set-up for tests/offline: import path and repository paths."""

import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OFFLINE = os.path.join(REPO, "offline")
if OFFLINE not in sys.path:
    sys.path.insert(0, OFFLINE)

SCENARIO_DIR = os.path.join(REPO, "scenarios")
FIXTURE_SCENARIOS = os.path.join(REPO, "tests", "data", "scenarios")
FIXTURE_TABLES = os.path.join(REPO, "tests", "data", "tables")


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="session")
def env1():
    from armchair_offline import scenario
    return scenario.load(os.path.join(SCENARIO_DIR, "env1_sparse.scn"))


@pytest.fixture(scope="session")
def env2():
    from armchair_offline import scenario
    return scenario.load(os.path.join(SCENARIO_DIR, "env2_grouped.scn"))


def run_module(module, *args):
    """Run `python -m module args` with the offline package importable; returns the
    CompletedProcess (text)."""
    import subprocess
    env = dict(os.environ)
    env["PYTHONPATH"] = OFFLINE + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return subprocess.run([sys.executable, "-m", module, *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=120)


# ---- a small C program on core/, to compare the two parsers on the same inputs -------------

_HARNESS_C = r"""
#include "core/scenario.h"
#include "core/policy_table.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <inttypes.h>
static void pesc(const char *s) {
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c < 0x20 || c >= 0x7f || c == '\\') printf("\\x%02x", c); else putchar(c);
    }
}
int main(int argc, char **argv) {
    char err[ARM_ERRMSG_LEN];
    int i;
    if (argc > 4 && !strcmp(argv[1], "tbl")) { /* tbl SCN|- KIND FILE... */
        arm_scenario_t s; const arm_scenario_t *sp = NULL;
        if (strcmp(argv[2], "-")) {
            if (arm_scenario_load(&s, argv[2], err, sizeof err)) { puts(err); return 2; }
            sp = &s;
        }
        for (i = 4; i < argc; i++) {
            arm_policy_table_t t;
            if (arm_policy_table_load(&t, argv[i], sp, atoi(argv[3]), err, sizeof err)) {
                printf("ERR "); pesc(err); printf("\n");
            } else {
                printf("OK %d %016" PRIx64 " ", t.n_targets, t.layout_hash);
                pesc(t.scenario_name); printf("|"); pesc(t.source); printf("\n");
            }
            arm_policy_table_destroy(&t);
        }
        return 0;
    }
    for (i = 2; i < argc; i++) { /* scn FILE... */
        arm_scenario_t s; const arm_params_t *p = &s.params; int e;
        if (arm_scenario_load(&s, argv[i], err, sizeof err)) {
            printf("ERR "); pesc(err); printf("\n"); continue;
        }
        printf("OK %s %d %d %016" PRIx64, s.name, s.n_targets, s.n_robots,
               arm_scenario_layout_hash(&s));
        for (e = 0; e < s.n_targets; e++)
            printf(" %d,%d,%d", s.targets[e].type, s.targets[e].cell.c, s.targets[e].cell.r);
        for (e = 0; e < s.n_robots; e++)
            printf(" R%d,%d", s.robot_start[e].c, s.robot_start[e].r);
        printf(" H%d,%d F%d,%d P%.17g,%d,%d,%d", s.human_start.c, s.human_start.r,
               s.terminal.c, s.terminal.r, p->sample_period_s, p->substeps, p->max_steps,
               p->horizon_max);
        printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", p->reward_a, p->reward_b,
               p->reward_collision, p->reward_move, p->reward_fail, p->gamma);
        printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p->robot_size_m,
               p->human_size_x_m, p->human_size_y_m, p->v_max_mps, p->a_max_mps2,
               p->comm_radius_m, p->gamma_u, p->gamma_t);
    }
    return 0;
}
"""


def esc(text: str) -> str:
    """The harness's escaping of a message (latin-1 characters stand for file bytes)."""
    return "".join(ch if 0x20 <= ord(ch) < 0x7F and ch != "\\" else "\\x%02x" % (ord(ch) & 0xFF)
                   for ch in text)


@pytest.fixture(scope="session")
def c_core(tmp_path_factory):
    """Path of a program built from core/scenario.c, policy_table.c and hash.c; skips when no
    C compiler is installed."""
    import shutil
    import subprocess
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    d = tmp_path_factory.mktemp("c_core")
    src = d / "harness.c"
    src.write_text(_HARNESS_C)
    exe = str(d / "harness")
    srcs = [os.path.join(REPO, "core", f)
            for f in ("scenario.c", "policy_table.c", "hash.c", "arm_common.c")]
    r = subprocess.run([cc, "-std=c11", "-D_DEFAULT_SOURCE", "-D_GNU_SOURCE", "-O0", "-I", REPO,
                        str(src), *srcs, "-o", exe, "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, "cannot build core/ for the comparison:\n" + r.stderr
    return exe
