"""scripts/campaign_causes.py: the strict_causes tokens of constructed rows tabulated by
cause x kind and plan x kind, and checked against the count columns."""

import os
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import campaign_causes as cc  # noqa: E402

COLS = ["index", "seed", "collisions_strict", "coll_strict_robot_robot",
        "coll_strict_robot_human", "coll_strict_robot_obstacle", "coll_strict_robot_wall",
        "planner_fallbacks", "disconnections", "targets_by_robots", "strict_causes"]


def write_rows(path, rows):
    with open(path, "w") as f:
        f.write("# armchair-campaign 2\n# config scenario=env1_sparse method=armchair "
                "base_seed=1 shard=0/1\n" + ",".join(COLS) + "\n")
        for r in rows:
            f.write(",".join(str(r[c]) for c in COLS) + "\n")


def row(i, causes, human=0, obstacle=0, wall=0, robot=0):
    return {"index": i, "seed": i + 1, "collisions_strict": human + obstacle + wall + robot,
            "coll_strict_robot_robot": robot, "coll_strict_robot_human": human,
            "coll_strict_robot_obstacle": obstacle, "coll_strict_robot_wall": wall,
            "planner_fallbacks": 1, "disconnections": 0, "targets_by_robots": 2,
            "strict_causes": causes}


def test_tokens_are_tabulated_by_cause_kind_and_plan(tmp_path, capsys):
    write_rows(tmp_path / "env1_sparse.armchair.shard-0-of-1.csv", [
        row(0, "-"),
        row(1, "12:2:human:deviation:milp-paths:inside 18:1:obstacle:plan:brake-analytic",
            human=1, obstacle=1),
        row(2, "3:1:human:plan:milp-paths", human=1),
    ])
    assert cc.main([str(tmp_path), "--list"]) == 0
    out = capsys.readouterr().out
    assert "3 missions, 3 strict collisions" in out
    assert "2 missions with one" in out
    assert "| deviation (robot inside at the start: 1) | 1 | 0 | 0 | 0 | 1 |" in out
    assert "| plan | 1 | 1 | 0 | 0 | 2 |" in out
    assert "| brake-analytic | 0 | 1 | 0 | 0 | 1 |" in out
    assert "| milp-paths | 2 | 0 | 0 | 0 | 2 |" in out
    assert "- seed 2: 12:2:human:deviation" in out


def test_tokens_that_disagree_with_the_counts_fail(tmp_path, capsys):
    write_rows(tmp_path / "env1_sparse.armchair.shard-0-of-1.csv",
               [row(0, "3:1:wall:plan:shifted", human=1)])
    assert cc.main([str(tmp_path)]) == 1
    assert "MISMATCH seed 1: 0 human tokens, column says 1" in capsys.readouterr().out


def test_a_malformed_token_is_an_error():
    with pytest.raises(ValueError):
        cc.parse_cell("3:1:floor:plan:shifted")
    with pytest.raises(ValueError):
        cc.parse_cell("3:1:wall:plan:shifted +2")
    assert cc.parse_cell("-") == []
    assert cc.parse_token("4:2:human:tracking:shifted:inside")["inside"] is True


def test_pool_adds_the_scenarios_of_a_method(tmp_path, capsys):
    for name, causes in (("rnd_a", "1:1:human:plan:milp-paths"),
                         ("rnd_b", "2:2:human:plan:shifted")):
        d = tmp_path / name
        d.mkdir()
        with open(d / f"{name}.armchair.shard-0-of-1.csv", "w") as f:
            f.write(f"# armchair-campaign 2\n# config scenario={name} method=armchair "
                    "base_seed=1 shard=0/1\n" + ",".join(COLS) + "\n")
            r = row(0, causes, human=1)
            f.write(",".join(str(r[c]) for c in COLS) + "\n")
    assert cc.main([str(tmp_path / "rnd_a"), str(tmp_path / "rnd_b"), "--pool"]) == 0
    out = capsys.readouterr().out
    assert "### 2 scenarios / armchair: 2 missions, 2 strict collisions" in out
    assert "| plan | 2 | 0 | 0 | 0 | 2 |" in out
