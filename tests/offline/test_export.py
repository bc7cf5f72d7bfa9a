"""Policy tables equal the networks, in Python and through the C loader (core/policy_table.c).

For every state (remaining mask, cell) of env1 and env2: the table row equals the network's
softmax (float tolerance) and has the same argmax, read back by tables.read_table and by a
tiny C program linked with libarmcore that calls arm_policy_table_load / _lookup /
_argmax. The C loader also rejects a truncated file, a flipped byte, a wrong version and
another scenario's table, each with its message.
"""
import os
import shutil
import struct
import subprocess

import numpy as np
import pytest

torch = pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train installs it)")

from armchair_offline import export, scenario, tables  # noqa: E402
from armchair_offline.nets import PolicyNet, load as load_nets, save as save_nets  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCN = {n: os.path.join(ROOT, "scenarios", f"{n}.scn") for n in ("env1_sparse", "env2_grouped")}

C_PROG = r"""
#include <stdio.h>
#include <stdlib.h>
#include "core/policy_table.h"
#include "core/scenario.h"
int main(int argc, char **argv) {
    /* usage: prog SCENARIO TABLE KIND(-1 any) [dump] */
    char err[ARM_ERRMSG_LEN];
    arm_scenario_t s;
    if (arm_scenario_load(&s, argv[1], err, sizeof err) != ARM_OK) {
        printf("SCENARIO-ERROR %s\n", err); return 2;
    }
    arm_policy_table_t t = {0};
    int rc = arm_policy_table_load(&t, argv[2], &s, atoi(argv[3]), err, sizeof err);
    if (rc != ARM_OK) { printf("LOAD-ERROR %d %s\n", rc, err); return 3; }
    printf("OK %d\n", t.n_targets);
    if (argc > 4) {
        for (uint32_t m = 0; m < (1u << t.n_targets); m++)
            for (int i = 0; i < ARM_N_CELLS; i++) {
                arm_cell_t c = arm_cell_from_index(i);
                const float *p = arm_policy_table_lookup(&t, c, m);
                printf("%u %d %.9g %.9g %.9g %.9g %.9g %d\n", m, i, p[0], p[1], p[2], p[3],
                       p[4], arm_policy_table_argmax(&t, c, m));
            }
    }
    arm_policy_table_destroy(&t);
    return 0;
}
"""


def _c_loader_available():
    return os.path.exists(os.path.join(ROOT, "core", "policy_table.c"))


@pytest.fixture(scope="module")
def cprog(tmp_path_factory):
    if not _c_loader_available():
        pytest.skip("core/policy_table.c not implemented yet: C-side check skipped")
    if shutil.which("gcc") is None or shutil.which("make") is None:
        pytest.skip("no gcc/make on this machine")
    r = subprocess.run(["make", "-s", "-C", ROOT, "build/rel/lib/libarmcore.a"],
                       capture_output=True, text=True)
    assert r.returncode == 0, "building libarmcore failed:\n" + r.stdout + r.stderr
    d = tmp_path_factory.mktemp("cprog")
    src = d / "lookup.c"
    src.write_text(C_PROG)
    exe = d / "lookup"
    r = subprocess.run(["gcc", "-std=c11", "-O1", "-I", ROOT, str(src), "-o", str(exe),
                        "-L", os.path.join(ROOT, "build", "rel", "lib"), "-larmcore", "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return str(exe)


def c_dump(cprog, scn_path, tbl_path, kind):
    r = subprocess.run([cprog, scn_path, tbl_path, str(kind), "dump"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    n_t = int(lines[0].split()[1])
    probs = np.zeros((1 << n_t, 49, 5), dtype=np.float64)
    am = np.zeros((1 << n_t, 49), dtype=np.int64)
    for ln in lines[1:]:
        f = ln.split()
        m, i = int(f[0]), int(f[1])
        probs[m, i] = [float(x) for x in f[2:7]]
        am[m, i] = int(f[7])
    return probs, am


def c_load_error(cprog, scn_path, tbl_path, kind=-1):
    r = subprocess.run([cprog, scn_path, tbl_path, str(kind)], capture_output=True, text=True)
    return r.returncode, r.stdout.strip()


def net_probs(policy, scn):
    with torch.no_grad():
        return policy.probs(export.scenario_obs(scn)).double().numpy().reshape(-1, 49, 5)


# Float tolerance: the table holds float32 softmax outputs; recomputing them with another
# thread count or batch size changes the last bits (observed up to 2e-6).
def check_tables_equal_network(policy, kind, tbl_dir, cprog=None):
    for name, sp in SCN.items():
        scn = scenario.load(sp)
        path = tables.table_path(scn.name, kind, root=tbl_dir)
        _, probs = tables.read_table(path, scn=scn, kind=kind)
        ref = net_probs(policy, scn)
        assert probs.shape == ref.shape == (1 << len(scn.targets), 49, 5)
        np.testing.assert_allclose(probs, ref, atol=1e-5, rtol=0)
        # argmax: the same, except where the network's top two are within float noise
        gap = np.sort(ref, axis=2)[..., -1] - np.sort(ref, axis=2)[..., -2]
        sure = gap > 1e-5
        assert np.array_equal(probs.argmax(2)[sure], ref.argmax(2)[sure])
        if cprog is not None:
            cp, cam = c_dump(cprog, sp, path, tables.kind_code(kind))
            np.testing.assert_allclose(cp, ref, atol=1e-5, rtol=0)
            # %.9g round-trips a float32: the C values are the stored float32 bits
            np.testing.assert_array_equal(cp.astype(np.float32), probs.astype(np.float32))
            assert np.array_equal(cam[sure], ref.argmax(2)[sure])
            assert np.array_equal(cam, probs.argmax(2))  # ties: lowest index, as numpy


@pytest.fixture(scope="module")
def random_models(tmp_path_factory):
    d = tmp_path_factory.mktemp("models")
    torch.manual_seed(3)
    pols = {}
    for kind, fname in export.KIND_FILES:
        p = PolicyNet(hidden=(32, 32))
        with torch.no_grad():  # make the outputs far from uniform
            p.head.weight.normal_(0, 1.0)
        save_nets(d / fname, policy=p)
        pols[kind] = load_nets(d / fname)["policy"]
    out = tmp_path_factory.mktemp("tables")
    export.export_all(str(d), os.path.join(ROOT, "scenarios"), str(out), log=lambda s: None)
    return pols, str(out)


def test_export_equals_network_python(random_models):
    pols, out = random_models
    for kind, pol in pols.items():
        check_tables_equal_network(pol, kind, out)


def test_export_equals_network_c_loader(random_models, cprog):
    pols, out = random_models
    for kind, pol in pols.items():
        check_tables_equal_network(pol, kind, out, cprog)


def test_c_loader_rejects_bad_tables(random_models, cprog, tmp_path):
    _, out = random_models
    env1 = scenario.load(SCN["env1_sparse"])
    good = tables.table_path(env1.name, "human", root=out)
    data = open(good, "rb").read()
    assert c_load_error(cprog, SCN["env1_sparse"], good, 0)[0] == 0
    cases = {
        "truncated": data[:-10],
        "flipped": data[:300] + bytes([data[300] ^ 0x01]) + data[301:],
        "version": data[:8] + struct.pack("<I", 2) + data[12:],
    }
    want = {"truncated": "truncated", "flipped": "checksum", "version": "version"}
    for k, blob in cases.items():
        p = tmp_path / f"{k}.tbl"
        p.write_bytes(blob)
        rc, msg = c_load_error(cprog, SCN["env1_sparse"], str(p), 0)
        assert rc == 3 and want[k] in msg and str(p) in msg, (k, msg)
    other = tables.table_path("env2_grouped", "human", root=out)
    rc, msg = c_load_error(cprog, SCN["env1_sparse"], other, 0)
    assert rc == 3 and "table is for scenario env2_grouped" in msg, msg
    rc, msg = c_load_error(cprog, SCN["env1_sparse"], good, 1)  # wrong kind
    assert rc == 3 and "kind" in msg, msg


COMMITTED = os.path.join(ROOT, "data", "models")


@pytest.mark.skipif(not all(os.path.exists(os.path.join(COMMITTED, f))
                            for _, f in export.KIND_FILES),
                    reason="trained weights not in data/models yet (run make train)")
def test_committed_tables_equal_committed_weights(cprog):
    for kind, fname in export.KIND_FILES:
        pol = load_nets(os.path.join(COMMITTED, fname))["policy"]
        check_tables_equal_network(pol, kind, os.path.join(ROOT, "data", "tables"), cprog)


def test_weights_hash_follows_the_tensors_not_the_file(tmp_path):
    import torch
    from armchair_offline.nets import PolicyNet, load, save, weights_sha256
    torch.manual_seed(3)
    p = PolicyNet(hidden=(8,))
    save(tmp_path / "a.pt", policy=p)
    save(tmp_path / "b.pt", policy=p)
    h = weights_sha256(p)
    assert weights_sha256(load(tmp_path / "a.pt")["policy"]) == h
    assert weights_sha256(load(tmp_path / "b.pt")["policy"]) == h
    with torch.no_grad():
        p.head.bias[0] += 1e-6
    assert weights_sha256(p) != h


def test_demo_npz_is_byte_reproducible(tmp_path):
    import numpy as np
    from armchair_offline.demos import save_npz
    arrays = dict(x=np.arange(10, dtype=np.int16), y=np.float32([1.5, 2.5]), s=np.str_("abc"))
    save_npz(tmp_path / "a.npz", arrays)
    import time
    time.sleep(2.1)  # zip timestamps have 2 s resolution
    save_npz(tmp_path / "b.npz", arrays)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
    with np.load(tmp_path / "a.npz", allow_pickle=False) as z:
        assert np.array_equal(z["x"], arrays["x"]) and str(z["s"]) == "abc"
