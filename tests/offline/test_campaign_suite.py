"""The campaign suite's aggregation (scripts/campaign_aggregate.py --suite) and the deviation
plots (scripts/campaign_deviation.py) on rows of the real armchair-campaign (a few missions)."""

import csv
import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(REPO, "build", "bin", "armchair-campaign")
PY = sys.executable

pytestmark = pytest.mark.skipif(not os.access(BIN, os.X_OK),
                                reason="build/bin/armchair-campaign not built")


def campaign(out, method, *args, missions=3, scenario="env1_sparse"):
    subprocess.run([BIN, "--scenario", os.path.join(REPO, "scenarios", scenario + ".scn"),
                    "--method", method, "--missions", str(missions), "--out", str(out),
                    "--quiet", *args], check=True, cwd=REPO)


def rows(folder):
    out = []
    for f in sorted(os.listdir(folder)):
        if f.endswith(".csv") and ".shard-" in f:
            with open(os.path.join(folder, f)) as fh:
                out += list(csv.DictReader(l for l in fh if not l.startswith("#")))
    return out


@pytest.fixture(scope="module")
def suite_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("suite")
    campaign(d / "paper", "armchair", "--model", "paper", missions=2)
    campaign(d / "paper", "no-support", "--model", "paper")
    campaign(d / "ours", "armchair", missions=2)
    campaign(d / "ours", "no-support")
    campaign(d / "ours-without-continuous", "armchair", "--without", "continuous", missions=2)
    campaign(d / "deviation" / "eps-0.4" / "ours", "no-support", "--human-epsilon", "0.4")
    return d


def test_fingerprint_names_the_model_and_switches(suite_dir):
    def config(folder):
        f = [x for x in os.listdir(folder) if x.startswith("env1_sparse.armchair")][0]
        with open(os.path.join(folder, f)) as fh:
            return [l for l in fh if l.startswith("# config ")][0]
    assert "model=paper" in config(suite_dir / "paper")
    assert "switches=continuous:0,sampled-retry:0" in config(suite_dir / "paper")
    assert "model=ours" in config(suite_dir / "ours")
    assert "model=custom" in config(suite_dir / "ours-without-continuous")
    assert "continuous:0" in config(suite_dir / "ours-without-continuous")


def test_a_resume_with_another_model_is_refused(suite_dir):
    r = subprocess.run([BIN, "--scenario", os.path.join(REPO, "scenarios", "env1_sparse.scn"),
                        "--method", "armchair", "--missions", "2", "--out",
                        str(suite_dir / "ours"), "--quiet", "--model", "paper"], cwd=REPO,
                       capture_output=True, text=True)
    assert r.returncode == 2 and "another configuration" in r.stderr


def test_bad_options_are_named(tmp_path):
    for args, word in ((["--model", "both"], "--model"), (["--without", "x"], "--without"),
                       (["--human-epsilon", "1.5"], "--human-epsilon"),
                       (["--capture-rule", "all"], "--capture-rule"),
                       (["--robots", "12"], "--robots"), (["--det-max-work", "-1"], "--det-max-work")):
        r = subprocess.run([BIN, "--scenario", os.path.join(REPO, "scenarios", "env1_sparse.scn"),
                            "--method", "armchair", "--out", str(tmp_path), *args], cwd=REPO,
                           capture_output=True, text=True)
        assert r.returncode == 2 and word in r.stderr


def test_robots_and_work_bound_are_in_the_config(tmp_path):
    campaign(tmp_path, "armchair", "--robots", "1", "--no-work-bound", "--no-human-step-check",
             missions=1)
    f = [x for x in os.listdir(tmp_path) if x.endswith(".csv")][0]
    with open(tmp_path / f) as fh:
        config = [l for l in fh if l.startswith("# config ")][0]
    assert " work_bound=0 " in config and " robots=1 " in config
    assert config.rstrip().endswith(" human_step_check=0")
    assert len(rows(tmp_path)) == 1


def test_suite_tables(suite_dir):
    subprocess.run([PY, os.path.join(REPO, "scripts", "campaign_aggregate.py"), "--suite",
                    str(suite_dir), "--resamples", "200", "--quiet"], check=True, cwd=REPO)
    md = open(suite_dir / "suite.md").read()
    assert "Paper configuration (`--model paper`)" in md
    assert "Our configuration (default)" in md
    assert "ours minus rows between the sampling instants" in md
    assert "*4 (4, 4)*" in md  # the paper's Table 2 beside ours
    for cfg in ("paper", "ours", "ours-without-continuous"):
        assert os.path.getsize(suite_dir / cfg / "table.csv") > 0


def test_deviation_rows_and_plots(suite_dir):
    dev = rows(suite_dir / "deviation" / "eps-0.4" / "ours")
    base = rows(suite_dir / "ours")
    assert sum(int(r["human_deviations"]) for r in dev) > 0
    assert all(int(r["human_deviations"]) == 0 for r in base)
    subprocess.run([PY, os.path.join(REPO, "scripts", "campaign_deviation.py"), str(suite_dir),
                    "--missions", "3", "--resamples", "200"], check=True, cwd=REPO,
                   capture_output=True)
    with open(suite_dir / "deviation" / "deviation.csv") as fh:
        st = list(csv.DictReader(fh))
    eps = {(r["series"], r["epsilon"]) for r in st if r["metric"] == "targets_total"}
    assert ("ours/no-support", "0") in eps and ("ours/no-support", "0.4") in eps
    assert os.path.getsize(suite_dir / "deviation" / "targets_total.png") > 0
