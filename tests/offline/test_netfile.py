"""Tables without PyTorch: ARMNET files (armchair_offline.netfile) and the C compiler
armchair-tablegen (core/policy_net.c) against the torch networks and the Python writer.

Without torch: the committed tables are exactly what the Python table writer makes of their
probabilities (same header, same CRC), and armchair-tablegen reproduces them byte for byte.
With torch: armchair-tablegen's tables of random networks (several shapes: another width,
a convolution, no egocentric view) equal the networks' softmax within float tolerance, and
the committed .net files are the export of the committed .pt weights, byte for byte.
"""
import glob
import os
import shutil
import subprocess

import numpy as np
import pytest

from armchair_offline import scenario, tables

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCNS = sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.scn")))
MODELS = os.path.join(ROOT, "data", "models")


@pytest.fixture(scope="module")
def tablegen():
    if shutil.which("gcc") is None or shutil.which("make") is None:
        pytest.skip("no gcc/make on this machine")
    r = subprocess.run(["make", "-s", "-C", ROOT, "build/bin/armchair-tablegen"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return os.path.join(ROOT, "build", "bin", "armchair-tablegen")


def test_committed_tables_are_what_the_python_writer_writes():
    for sp in SCNS:
        scn = scenario.load(sp)
        for kind in tables.KINDS:
            path = tables.table_path(scn.name, kind)
            header, probs = tables.read_table(path, scn=scn, kind=kind)
            again = tables.encode_table(scn, kind, probs, source=header["source"])
            assert again == open(path, "rb").read(), path


def test_tablegen_reproduces_the_committed_tables(tablegen, tmp_path):
    r = subprocess.run([tablegen, "--quiet", "--out", str(tmp_path)] + SCNS,
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    for sp in SCNS:
        name = scenario.load(sp).name
        for kind in tables.KINDS:
            mine = (tmp_path / f"{name}.{kind}.tbl").read_bytes()
            assert mine == open(tables.table_path(name, kind), "rb").read(), (name, kind)
    r = subprocess.run([tablegen, "--check", "--out", os.path.join(ROOT, "data", "tables")]
                       + SCNS, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr


def test_tablegen_check_fails_on_a_changed_table(tablegen, tmp_path):
    sp = SCNS[0]
    name = scenario.load(sp).name
    for kind in tables.KINDS:
        shutil.copy(tables.table_path(name, kind), tmp_path / f"{name}.{kind}.tbl")
    data = bytearray((tmp_path / f"{name}.airl.tbl").read_bytes())
    data[400] ^= 1
    (tmp_path / f"{name}.airl.tbl").write_bytes(bytes(data))
    r = subprocess.run([tablegen, "--check", "--out", str(tmp_path), sp], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 1
    assert f"{name}.airl.tbl differs" in r.stderr and "human" not in r.stderr, r.stderr


def test_tablegen_names_a_bad_network_and_a_bad_scenario(tablegen, tmp_path):
    bad = tmp_path / "pi_star.net"
    data = bytearray(open(os.path.join(MODELS, "pi_star.net"), "rb").read())
    data[-1] ^= 0xFF
    bad.write_bytes(bytes(data))
    r = subprocess.run([tablegen, "--human", str(bad), "--kind", "human", "--out",
                        str(tmp_path), SCNS[0]], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 1 and f"{bad}: checksum mismatch" in r.stderr, r.stderr
    scn = tmp_path / "broken.scn"
    scn.write_text("map:\n.......\n")
    r = subprocess.run([tablegen, "--out", str(tmp_path), str(scn)], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 1 and str(scn) in r.stderr, r.stderr
    r = subprocess.run([tablegen], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "no scenario file" in r.stderr


# ---- with torch ------------------------------------------------------------------------

def _torch():
    return pytest.importorskip(
        "torch", reason="PyTorch is for training only (make setup-train installs it)")


def _net_probs(policy, scn):
    torch = _torch()
    from armchair_offline import export
    with torch.no_grad():
        return policy.probs(export.scenario_obs(scn)).double().numpy().reshape(-1, 49, 5)


@pytest.mark.parametrize("arch", [dict(hidden=(32, 32)), dict(hidden=(48,), conv=(4,)),
                                  dict(hidden=(16, 24, 8), ego=False)],
                         ids=["mlp32x32", "conv4-mlp48", "no-ego-3-layers"])
def test_tablegen_equals_torch_for_any_network_size(tablegen, tmp_path, arch):
    torch = _torch()
    from armchair_offline import netfile
    from armchair_offline.nets import PolicyNet, weights_sha256
    torch.manual_seed(11)
    pols = {}
    for kind, _, net in netfile.NET_FILES:
        p = PolicyNet(**arch)
        with torch.no_grad():  # outputs far from uniform
            p.head.weight.normal_(0, 1.0)
        p.eval()
        sha = weights_sha256(p)
        (tmp_path / net).write_bytes(netfile.encode_policy(p, "test", kind, "random", sha))
        pols[kind] = p
    out = tmp_path / "tables"
    r = subprocess.run([tablegen, "--quiet", "--models", str(tmp_path), "--out", str(out)]
                       + SCNS, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    for sp in SCNS:
        scn = scenario.load(sp)
        for kind, pol in pols.items():
            _, probs = tables.read_table(str(out / f"{scn.name}.{kind}.tbl"), scn=scn, kind=kind)
            ref = _net_probs(pol, scn)
            np.testing.assert_allclose(probs, ref, atol=1e-5, rtol=0)
            gap = np.sort(ref, axis=2)[..., -1] - np.sort(ref, axis=2)[..., -2]
            sure = gap > 1e-5
            assert np.array_equal(probs.argmax(2)[sure], ref.argmax(2)[sure])


def test_committed_net_files_are_the_export_of_the_committed_weights():
    _torch()
    from armchair_offline import netfile
    from armchair_offline.nets import load as load_nets, weights_sha256
    for kind, pt, net in netfile.NET_FILES:
        pol = load_nets(os.path.join(MODELS, pt))["policy"]
        sha = weights_sha256(pol)
        want = netfile.encode_policy(pol, os.path.splitext(pt)[0], kind,
                                     f"{pt} weights sha256 {sha[:12]}", sha)
        assert open(os.path.join(MODELS, net), "rb").read() == want, net
