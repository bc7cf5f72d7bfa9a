"""Table 5 and the headline campaign rows over training seeds (armchair_offline.seeds,
make train-seeds; issue 20): the aggregation on small synthetic artifacts (exact figures),
the quick pipeline for two seeds through the make target, and make train-check's
statistical path against a faked foreign host record."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

from conftest import REPO, run_module

from armchair_offline import seeds as S


# ---- synthetic artifacts -------------------------------------------------------------------

METRICS = ("ret", "length", "n_a", "n_b", "collisions", "terminal")


def fake_eval(seed, base, n_envs=1000):
    """An offline_eval.json of training seed `seed` whose means are base + a per-row,
    per-metric offset (CIs mean -+ 0.1); argmax means base + 10."""
    pol = {row: {m: [base + 0.01 * i + j, base + 0.01 * i + j - 0.1, base + 0.01 * i + j + 0.1]
                 for i, m in enumerate(METRICS)}
           for j, row in enumerate(("pi_star", "pi_hat", "pi_bc"))}
    opt = {m: [base + 5 + 0.01 * i, base + 4.9 + 0.01 * i, base + 5.1 + 0.01 * i]
           for i, m in enumerate(METRICS)}
    arg = {row: {m: base + 10 + 0.01 * i + j for i, m in enumerate(METRICS)}
           for j, row in enumerate(("pi_star", "pi_hat", "pi_bc"))}
    return dict(env_seed=S.EVAL_SEED_BASE + seed, n_envs=n_envs, policies=pol, optimum=opt,
                argmax=arg)


def write_run(d, seed, base):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "offline_eval.json"), "w") as f:
        json.dump(fake_eval(seed, base), f)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def table(out, ref, *seeds):
    return run_module("armchair_offline.seeds", "table", "--out", str(out), "--ref", str(ref),
                      "--seeds", *map(str, seeds))


def test_spread_is_the_sample_statistics():
    s = S.spread([1.0, 2.0, 3.0, 4.0])
    assert s["n"] == 4 and s["mean"] == pytest.approx(2.5)
    assert s["sd"] == pytest.approx(math.sqrt(5.0 / 3.0))  # n - 1, not n
    assert (s["min"], s["max"]) == (1.0, 4.0)
    one = S.spread([0.7])
    assert one["mean"] == 0.7 and math.isnan(one["sd"])
    with pytest.raises(S.SeedsError):
        S.spread([])


def test_table5_over_seeds_on_synthetic_runs(tmp_path):
    out, ref = tmp_path / "seeds", tmp_path / "ref"
    bases = {1: 0.1, 2: 0.4, 3: -0.2}  # mean 0.1, sd 0.3
    for k, b in bases.items():
        write_run(out / f"seed-{k}", k, b)
    write_run(ref, 0, 2.0)
    r = table(out, ref, 1, 2, 3, 4)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = {(x["view"], x["row"], x["metric"]): x for x in read_csv(out / "seeds.csv")}
    # every row and metric of both views (no argmax view of the optimum)
    assert len(rows) == 4 * 6 + 3 * 6
    for j, row in enumerate(("pi_star", "pi_hat", "pi_bc")):
        for i, m in enumerate(METRICS):
            x = rows[("sampled", row, m)]
            off = 0.01 * i + j
            assert int(x["n_seeds"]) == 3
            assert float(x["mean"]) == pytest.approx(0.1 + off, abs=1e-6)
            assert float(x["sd"]) == pytest.approx(0.3, abs=1e-6)
            assert float(x["min"]) == pytest.approx(-0.2 + off, abs=1e-6)
            assert float(x["max"]) == pytest.approx(0.4 + off, abs=1e-6)
            assert float(x["committed_mean"]) == pytest.approx(2.0 + off, abs=1e-6)
            assert float(x["committed_ci_lo"]) == pytest.approx(1.9 + off, abs=1e-6)
            assert float(x["committed_ci_hi"]) == pytest.approx(2.1 + off, abs=1e-6)
            a = rows[("argmax", row, m)]
            assert float(a["mean"]) == pytest.approx(10.1 + off, abs=1e-6)
            assert float(a["committed_mean"]) == pytest.approx(12.0 + off, abs=1e-6)
            assert a["committed_ci_lo"] == ""
    x = rows[("sampled", "optimum", "ret")]
    assert float(x["mean"]) == pytest.approx(5.1, abs=1e-6)
    assert float(x["committed_mean"]) == pytest.approx(7.0, abs=1e-6)
    md = (out / "seeds.md").read_text()
    assert "3 finished run(s), seeds 1, 2, 3" in md and "not finished: 4" in md
    assert "training seed 0" in md and "not among" in md
    assert "| Synthetic human agent (pi*) | Return | 3 | 0.100 | 0.300 | -0.200 | 0.400 | 2.000 |" \
        in md
    # the committed seed among the seeds is said so
    write_run(out / "seed-0", 0, 1.0)
    r = table(out, ref, 0, 1)
    assert r.returncode == 0 and "is among the seeds" in (out / "seeds.md").read_text()


def test_committed_run_pooled_only_when_it_is_one_more_run_of_the_same_config(tmp_path):
    runs = {k: fake_eval(k, b) for k, b in {1: 0.1, 2: 0.4, 3: -0.2}.items()}
    ref = fake_eval(0, 0.5)
    md, stats = S.write_table5(str(tmp_path), runs, ref, str(tmp_path),
                               diffs={1: {}, 2: {}, 3: {}})
    x = next(s for s in stats if (s["view"], s["row"], s["metric"]) == ("sampled", "pi_star",
                                                                          "ret"))
    # 0.1, 0.4, -0.2 and the committed 0.5: mean 0.2, sd sqrt(0.30 / 3)
    assert x["pooled_n"] == 4 and x["pooled_mean"] == pytest.approx(0.2)
    assert x["pooled_sd"] == pytest.approx(math.sqrt(0.1))
    assert x["n"] == 3 and x["mean"] == pytest.approx(0.1)  # the seeds alone unchanged
    assert "all 4 runs" in md and "the committed run's training configuration" in md
    row = next(r for r in read_csv(tmp_path / "seeds.csv")
               if (r["view"], r["row"], r["metric"]) == ("sampled", "pi_star", "ret"))
    assert float(row["pooled_mean"]) == pytest.approx(0.2, abs=1e-6)
    # another configuration (or the committed seed among the seeds): not pooled
    diff = {"pi_star.pt": {"ent_coef": (0.05, 0.0)}}
    md, stats = S.write_table5(str(tmp_path), runs, ref, str(tmp_path),
                               diffs={1: diff, 2: diff, 3: {}})
    assert all(s["pooled_n"] is None for s in stats) and "all runs" not in md
    assert "Seeds 1, 2: **training configuration differs" in md and "ent_coef 0.05 " \
        "(committed 0.0)" in md
    md, stats = S.write_table5(str(tmp_path), {**runs, 0: fake_eval(0, 0.5)}, ref,
                               str(tmp_path), diffs={0: {}, 1: {}, 2: {}, 3: {}})
    assert all(s["pooled_n"] is None for s in stats)


def test_table_refuses_a_run_of_another_seed_and_no_runs(tmp_path):
    out, ref = tmp_path / "seeds", tmp_path / "ref"
    write_run(ref, 0, 0.0)
    write_run(out / "seed-2", 5, 0.0)  # the folder says 2, the Table 5 says 5
    r = table(out, ref, 2)
    assert r.returncode == 2 and "seed-2/offline_eval.json" in r.stderr \
        and "training seed 5" in r.stderr, r.stderr
    r = table(tmp_path / "empty", ref, 1, 2)
    assert r.returncode == 1 and "no finished seed" in r.stderr
    (out / "seed-3").mkdir()
    (out / "seed-3" / "offline_eval.json").write_text("{\"x\": 1}")
    r = table(out, ref, 3)
    assert r.returncode == 2 and "no 'policies'" in r.stderr


def _campaign_csv(path, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["scenario", "method", "metric", "n", "mean", "ci_lo", "ci_hi"])
        for r in rows:
            w.writerow(r)


def _tables(d, tag):
    os.makedirs(os.path.join(d, "tables"), exist_ok=True)
    for scn in S.CAMPAIGN_SCENARIOS:
        for kind in ("human", "airl"):
            with open(os.path.join(d, "tables", f"{scn}.{kind}.tbl"), "w") as f:
                f.write(f"{tag} {scn} {kind}\n")


def test_campaign_rows_over_seeds_on_synthetic_tables(tmp_path):
    out, ref = tmp_path / "seeds", tmp_path / "ref"
    write_run(ref, 0, 0.0)
    _tables(ref, "committed")
    strict = {1: 0.2, 2: 0.5, 3: 0.8}  # mean 0.5, sd 0.3
    for k, v in strict.items():
        d = out / f"seed-{k}"
        write_run(d, k, 0.0)
        _tables(d, f"seed {k}")
        _campaign_csv(os.path.join(S.campaign_dir(str(d)), "table.csv"), [
            ("env1_sparse", "armchair", "collisions_strict", 200, v, v - 0.05, v + 0.05),
            ("env1_sparse", "no-support", "collisions_strict", 200, "NA", "NA", "NA"),
            ("env1_sparse", "no-support", "targets_total", 200, 2.0 + k, 1.9, 2.1),
            ("env2_grouped", "open-loop", "disconnections", 200, 0.1 * k, 0.0, 1.0)])
    # rows of other tables (a retrained seed) are in another folder and are not read
    _campaign_csv(str(out / "seed-1" / "campaign-000000000000" / "table.csv"), [
        ("env1_sparse", "armchair", "collisions_strict", 200, 99.0, 98.0, 100.0)])
    _campaign_csv(os.path.join(S.campaign_dir(str(ref), str(out / "committed")), "table.csv"), [
        ("env1_sparse", "armchair", "collisions_strict", 200, 0.045, 0.015, 0.085)])
    r = table(out, ref, 1, 2, 3)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = {(x["scenario"], x["method"], x["metric"]): x
            for x in read_csv(out / "campaign-seeds.csv")}
    assert set(rows) == {("env1_sparse", "armchair", "collisions_strict"),
                         ("env1_sparse", "no-support", "targets_total"),
                         ("env2_grouped", "open-loop", "disconnections")}
    x = rows[("env1_sparse", "armchair", "collisions_strict")]
    assert int(x["n_seeds"]) == 3 and x["missions"] == "200"
    assert float(x["mean"]) == pytest.approx(0.5, abs=1e-6)
    assert float(x["sd"]) == pytest.approx(0.3, abs=1e-6)
    assert (float(x["min"]), float(x["max"])) == (pytest.approx(0.2), pytest.approx(0.8))
    assert float(x["committed_mean"]) == pytest.approx(0.045)
    assert float(x["committed_ci_hi"]) == pytest.approx(0.085)
    y = rows[("env1_sparse", "no-support", "targets_total")]
    assert float(y["mean"]) == pytest.approx(4.0) and float(y["sd"]) == pytest.approx(1.0)
    assert y["committed_mean"] == ""  # no committed row for it
    z = rows[("env2_grouped", "open-loop", "disconnections")]
    assert float(z["mean"]) == pytest.approx(0.2) and float(z["sd"]) == pytest.approx(0.1)
    md = (out / "campaign-seeds.md").read_text()
    assert "| ARMCHAIR | Collisions (strict) | 3 | 0.500 | 0.300 | 0.200 | 0.800 | " \
           "0.045 (0.015, 0.085) |" in md
    # a metric missing from one seed's table is an error, not a mean over fewer seeds
    _campaign_csv(os.path.join(S.campaign_dir(str(out / "seed-3")), "table.csv"), [
        ("env1_sparse", "armchair", "collisions_strict", 200, 0.8, 0.7, 0.9)])
    r = table(out, ref, 1, 2, 3)
    assert r.returncode == 2 and "in 2 of 3 seeds" in r.stderr, r.stderr


def test_bad_arguments():
    r = run_module("armchair_offline.seeds", "train", "--seeds", "1", "1")
    assert r.returncode == 2 and "distinct" in r.stderr
    r = run_module("armchair_offline.seeds", "train", "--", "--seed", "4")
    assert r.returncode == 2 and "--seed" in r.stderr
    r = run_module("armchair_offline.seeds", "train", "--shard", "2/2", "--seeds", "1",
                   "--tablegen", sys.executable)
    assert r.returncode == 2 and "--shard" in r.stderr
    assert S._shard([1, 2, 3, 4, 5], "1/2") == [2, 4]
    assert S._shard([1, 2, 3], None) == [1, 2, 3]


# ---- the quick pipeline through make, and train-check's statistical path -------------------

@pytest.fixture(scope="module")
def quick_seeds(tmp_path_factory):
    pytest.importorskip("torch", reason="PyTorch is for training only (make setup-train "
                                        "installs it)")
    if shutil.which("make") is None:
        pytest.skip("no make")
    out = tmp_path_factory.mktemp("train_seeds")
    cmd = ["make", "--no-print-directory", "-C", REPO, "train-seeds", "TRAIN_SEEDS=1 2",
           "TRAIN_SEEDS_JOBS=2", f"TRAIN_SEEDS_OUT={out}", "TRAIN_SEEDS_ARGS=--quick",
           f"PY={sys.executable}"]
    return out, cmd, _run_make(cmd, 600)


def _run_make(cmd, timeout_s):
    """make in its own process group, stopped whole (make, seeds, train) on a timeout."""
    import signal
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        so, se = p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)
        p.communicate()
        pytest.fail(f"{' '.join(cmd)}: not done in {timeout_s} s (load {os.getloadavg()})")
    return subprocess.CompletedProcess(cmd, p.returncode, so, se)


def test_make_train_seeds_quick_two_seeds(quick_seeds):
    out, cmd, r = quick_seeds
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "train-seeds: seeds 1 2" in r.stdout and "2/2 done" in r.stdout
    evs = {}
    for k in (1, 2):
        d = out / f"seed-{k}"
        assert (d / ".done").exists()
        for scn in S.CAMPAIGN_SCENARIOS:
            for kind in ("human", "airl"):
                assert (d / "tables" / f"{scn}.{kind}.tbl").stat().st_size > 0
        assert "--seed %d" % k in (d / "train.log").read_text()
        evs[k] = json.loads((d / "offline_eval.json").read_text())
        assert S.eval_seed(evs[k]) == k
    # two seeds train two different pi*
    assert evs[1]["policies"]["pi_star"] != evs[2]["policies"]["pi_star"]
    rows = {(x["view"], x["row"], x["metric"]): x for x in read_csv(out / "seeds.csv")}
    x = rows[("sampled", "pi_star", "ret")]
    v = [evs[k]["policies"]["pi_star"]["ret"][0] for k in (1, 2)]
    assert int(x["n_seeds"]) == 2
    assert float(x["mean"]) == pytest.approx(sum(v) / 2, abs=1e-6)
    assert float(x["sd"]) == pytest.approx(abs(v[0] - v[1]) / math.sqrt(2), abs=1e-6)
    md = (out / "seeds.md").read_text()
    assert "seeds 1, 2" in md and "training configuration differs" in md  # quick sizes
    # resumable: a second run trains nothing
    r2 = _run_make(cmd, 300)
    assert r2.returncode == 0 and "2 done already (1 2), 0 to run" in r2.stdout, r2.stdout


def _set_host(path, **fields):
    import torch
    x = torch.load(path, map_location="cpu", weights_only=False)
    if fields.get("drop"):
        x["meta"].pop("host", None)
    else:
        x["meta"]["host"] = dict(x["meta"]["host"], **fields)
    torch.save(x, path)


def test_train_check_statistical_path_with_a_foreign_host_record(quick_seeds, tmp_path):
    """What make train-check does on another host: compare picks the statistical comparison
    from the host record and says so; equivalence and its failure give exit 0 and 1."""
    out, _, r = quick_seeds
    assert r.returncode == 0
    ref, other = tmp_path / "ref", tmp_path / "other"
    shutil.copytree(out / "seed-1", ref)
    shutil.copytree(out / "seed-1", other)
    # the same artifacts, another processor in the record: statistical, equivalent
    _set_host(str(other / "models" / "pi_star.pt"), cpu_model="Some Other CPU 9000",
              cpu_flags_sha256="0" * 16)
    c = run_module("armchair_offline.compare", str(other), "--ref", str(ref))
    assert c.returncode == 0, c.stdout + c.stderr
    assert "other host (cpu_model, cpu_flags_sha256): statistical comparison" in c.stdout
    assert "compare (statistical):" in c.stdout and " 0 fail" in c.stdout
    # the foreign run's Table 5 far off the committed CI: not equivalent, exit 1
    ev = json.loads((other / "offline_eval.json").read_text())
    m, lo, hi = ev["policies"]["pi_hat"]["length"]
    ev["policies"]["pi_hat"]["length"] = [hi + 2.0, hi + 1.9, hi + 2.1]
    (other / "offline_eval.json").write_text(json.dumps(ev))
    c = run_module("armchair_offline.compare", str(other), "--ref", str(ref))
    assert c.returncode == 1 and "DIFFER Table 5 pi_hat length" in c.stdout, c.stdout
    assert "NOT equivalent" in c.stdout
    # another seed's tables (a different pi*) disagree with the reference's argmax, or pass
    # the stated rate: either way compare prints the agreement it measured
    assert "argmax agrees on" in c.stdout
    # artifacts older than the host record: statistical, and it says why
    shutil.copy(ref / "offline_eval.json", other / "offline_eval.json")
    _set_host(str(other / "models" / "pi_star.pt"), drop=True)
    c = run_module("armchair_offline.compare", str(other), "--ref", str(ref))
    assert c.returncode == 0 and "other host (host record missing)" in c.stdout, c.stdout
