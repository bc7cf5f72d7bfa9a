"""scripts/campaign_mechanisms.py: Algorithm 1 recomputed, the facts of a constructed
mission, the row statistics of constructed rows, and the whole script on a tiny real
campaign (skipped when armchair-campaign is not built)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "scripts"))
import campaign_mechanisms as cm  # noqa: E402

from armchair_offline import mdp  # noqa: E402

BIN = os.path.join(REPO, "build", "bin", "armchair-campaign")
NORTH, SOUTH, WEST, EAST, COLLECT = range(5)


def open_env(targets=((0, 2, 0),)):
    return mdp.Env(obstacle=np.zeros((7, 7), dtype=np.uint8), terminal=(6, 6),
                   targets=list(targets))


def table(env, default, overrides=()):
    """probs[rem][cell][a]: action `default` everywhere (0.6), the rest 0.1 each, except
    (cell, rem) -> (action, second-best action)."""
    p = np.full((1 << env.n_targets, 49, 5), 0.1, dtype=np.float32)
    p[:, :, default] = 0.6
    for (c, r), rem, a, b in overrides:
        p[rem, r * 7 + c, :] = 0.05
        p[rem, r * 7 + c, a] = 0.6
        p[rem, r * 7 + c, b] = 0.2
    return p


def test_predict_follows_argmax_and_collects():
    env = open_env()
    # east along row 0, collect at (2, 0), on east, then north up column 6 to F
    p = table(env, EAST, [((2, 0), 1, COLLECT, NORTH)])
    for r in range(7):
        p[0, r * 7 + 6, :] = 0.1
        p[0, r * 7 + 6, NORTH] = 0.6
    pr = cm.predict(env, p, (0, 0), 1, 30, cm.LOOP_STOP)
    assert pr["cells"][:4] == [(0, 0), (1, 0), (2, 0), (2, 0)]
    assert pr["taken"] == 1 and pr["take_step"] == {0: 3}
    assert pr["cells"][-1] == (6, 6) and pr["terminal"] and pr["n"] == 3 + 4 + 6


def test_predict_self_loop_stop_or_skip():
    env = open_env(())
    # pi_hat: collect (a stay on an empty cell) at the start, else east, then north at c=6
    p = table(env, EAST, [((0, 0), 0, COLLECT, NORTH)])
    for r in range(7):
        p[0, r * 7 + 6, :] = 0.1
        p[0, r * 7 + 6, NORTH] = 0.6
    stop = cm.predict(env, p, (0, 0), 0, 30, cm.LOOP_STOP)
    assert stop["n"] == 0 and not stop["terminal"]  # the printed Algorithm 1 stops at once
    skip = cm.predict(env, p, (0, 0), 0, 30, cm.LOOP_SKIP_STAYS)
    assert skip["cells"][1] == (0, 1)  # the most likely state-changing action: north
    assert skip["terminal"] and skip["n"] == 1 + 6 + 5
    capped = cm.predict(env, p, (0, 0), 0, 4, cm.LOOP_SKIP_STAYS)
    assert capped["n"] == 4 and not capped["terminal"]


def dump_text(cells, remaining, plans, events, n_robots=2):
    lines = ["# armchair-trajectory 1"]
    for k, ((c, r), rem) in enumerate(zip(cells, remaining)):
        lines.append(f"team {k} {k * 1000000} 0 {c} {r} {rem} {n_robots}"
                     + " 0.5 0 0.5 0" * n_robots)
        for p in plans:
            if p[0] == k:
                lines.append(f"plan {p[0]} {p[1]} {p[2]} {p[3]} -1")
    for e in events:
        lines.append(f"event {e[0] * 1000000} " + " ".join(str(x) for x in e))
    return "\n".join(lines) + "\n"


def straight_env_and_table():
    """Targets none; pi_hat: north up column 0, then east along row 6 (12 steps to F)."""
    env = open_env(())
    p = table(env, NORTH)
    for c in range(7):
        p[0, 6 * 7 + c, :] = 0.1
        p[0, 6 * 7 + c, EAST] = 0.6
    return env, p


def test_mission_facts_of_a_constructed_mission():
    env, p = straight_env_and_table()
    pred = cm.predict(env, p, (0, 0), 0, 30, cm.LOOP_SKIP_STAYS)["cells"]
    assert len(pred) == 13
    # the human: a detour east and back first, then the predicted route, two steps late
    actual = [(0, 0), (1, 0), (1, 1), (0, 1)] + [(0, r) for r in range(2, 7)] + \
             [(c, 6) for c in range(1, 7)]
    assert actual[-1] == (6, 6) and len(actual) == 15
    n = len(actual)
    plans = [(0, 0, 12, 13)]  # the plan at k = 0: 12 predicted steps (n_pred = 13)
    plans += [(k, 3 if k in (5, 6) else 0, 1, 1) for k in range(1, n - 1)]  # 5, 6: brake
    events = [(3, cm.EV_DISCONNECTION, -1, -1, -1, 1), (7, cm.EV_DISCONNECTION, -1, -1, -1, 1),
              (13, cm.EV_DISCONNECTION, -1, -1, -1, 1),
              (5, cm.EV_FALLBACK, -1, -1, -1, 1), (6, cm.EV_FALLBACK, -1, -1, -1, 1),
              (2, cm.EV_COLLISION, 1, -1, -1, 0), (4, cm.EV_COLLISION, 0, 2, -1, 1),
              (4, cm.EV_COLLISION, 0, 1, -1, 0), (9, cm.EV_COLLISION, 1, -2, -1, 0)]
    d = cm.parse_dump(dump_text(actual, [0] * n, plans, events))
    f = cm.mission_facts(d, env, p, 30, cm.LOOP_SKIP_STAYS, "open-loop")
    assert f["steps"] == 14 and f["pred_n"] == 12 and f["arrival_offset"] == 2
    assert f["depart_step"] == 1
    assert f["off_steps"] == list(range(1, 14))  # two steps behind until F
    assert f["max_distance"] == 2
    assert f["disc_steps"] == [3, 7, 13]
    assert f["disc_after_pred_end"] == [13]
    assert f["disc_tracking_fallback"] == [7]  # plan(6) is a brake; plan(2) is not
    assert f["pred_checked"] == 1 and f["pred_mismatch"] == 0
    kinds = sorted((s, k, at) for s, k, at in f["collisions"])
    assert kinds == [(2, "robot_obstacle", 0), (4, "robot_human", 1), (4, "robot_robot", 0),
                     (9, "robot_wall", 0)]
    assert f["counts"]["collisions_sample"] == 1 and f["counts"]["collisions_strict"] == 4
    assert f["counts"]["disconnections"] == 3 and f["counts"]["planner_fallbacks"] == 2
    row = dict(f["counts"], seed="1")
    assert cm.row_mismatch(f, row) == []
    row["disconnections"] = "2"
    assert cm.row_mismatch(f, row) == ["disconnections: replay 3, row 2"]
    # a wrong n_pred in the dump is counted
    d2 = cm.parse_dump(dump_text(actual, [0] * n, [(0, 0, 12, 9)], []))
    assert cm.mission_facts(d2, env, p, 30, cm.LOOP_SKIP_STAYS, "open-loop")["pred_mismatch"] == 1


def test_mission_facts_on_the_predicted_path():
    env, p = straight_env_and_table()
    pred = cm.predict(env, p, (0, 0), 0, 30, cm.LOOP_SKIP_STAYS)["cells"]
    plans = [(k, 0, 12 - k, 13 - k) for k in range(12)]
    f = cm.mission_facts(cm.parse_dump(dump_text(pred, [0] * 13, plans, [])), env, p, 30,
                         cm.LOOP_SKIP_STAYS, "armchair")
    assert f["depart_step"] is None and f["off_steps"] == [] and f["arrival_offset"] == 0
    assert f["max_distance"] == 0
    assert f["pred_checked"] == 12 and f["pred_mismatch"] == 0  # every ARMCHAIR plan
    assert f["pred_short"] == 0 and f["robots_took_predicted_human"] == []
    assert f["one_step_n"] == 12 and f["one_step_miss"] == 0


def rows(values):
    """Constructed campaign rows: (seed, disconnections, fallbacks, targets_by_robots)."""
    out = []
    for i, (seed, dc, fb, tr) in enumerate(values):
        r = {c: "0" for c in ("steps", "targets_by_human", "targets_total", "collisions_sample",
                              "collisions_strict", "redundant_visits", "redundant_any_pass",
                              "plans_fallback_shifted", "plans_fallback_brake",
                              "plans_rejected_input")}
        r.update({"index": str(i), "seed": str(seed), "disconnections": str(dc),
                  "planner_fallbacks": str(fb), "targets_by_robots": str(tr),
                  "coll_strict_robot_wall": "1", "plans_guaranteed": str(2 * i)})
        out.append(r)
    return out


def test_row_stats_of_constructed_rows():
    g = {("env1_sparse", "armchair"): {"rows": rows([(1, 0, 0, 2), (2, 3, 1, 1), (3, 1, 0, 2),
                                                     (4, 0, 2, 1)])}}
    st = cm.row_stats(g, "ours", 200, 1, ["plans_guaranteed"])[("env1_sparse", "armchair")]
    assert st["n"] == 4
    assert st["disconnections"]["mean"] == pytest.approx(1.0)
    assert st["missions_disconnected"]["mean"] == pytest.approx(0.5)
    assert st["missions_disconnected_no_fallback"]["mean"] == pytest.approx(0.25)  # seed 3
    assert st["coll_strict_robot_wall"]["mean"] == 1.0
    assert st["plans_guaranteed"]["mean"] == pytest.approx(3.0)
    assert cm.is_guarantee("plans_samples_only") and cm.is_guarantee("plans_unguaranteed")
    assert not cm.is_guarantee("plans_optimal")
    lo, hi = st["disconnections"]["lo"], st["disconnections"]["hi"]
    assert 0.0 <= lo <= 1.0 <= hi <= 3.0


def test_paired_diff_uses_the_common_seeds():
    a = {1: 3.0, 2: 1.0, 3: 2.0, 9: 100.0}
    b = {1: 1.0, 2: 1.0, 3: 0.0, 5: -50.0}
    d = cm.paired_diff(a, b, 500, cm.label_seed(1, "s", "x"))
    assert d["n"] == 3 and d["mean"] == pytest.approx(4.0 / 3)
    assert 0.0 <= d["lo"] <= d["mean"] <= d["hi"] <= 2.0


def test_histogram_and_formats():
    assert cm.histogram([]) == "-"
    assert cm.histogram([9, 8, 8, 9, 9]) == "8: 2, 9: 3"
    assert cm.histogram([1, 1, 2, 3], top=1) == "1: 2, other: 2"
    assert cm.fmt_share({"mean": 0.25, "lo": 0.1, "hi": 0.4, "n": 4}) == "25.0 % (10.0, 40.0)"


def test_config_sim_args_reproduce_the_fingerprint():
    base = {"capture_rule": "allocated", "human_epsilon": "0", "method": "armchair"}
    assert cm.config_sim_args(dict(base, model="paper")) == ["--capture-rule", "allocated",
                                                              "--model", "paper"]
    custom = dict(base, model="custom", human_epsilon="0.2",
                  switches="continuous:0,sampled-retry:1,self-loop-guard:0")
    assert cm.config_sim_args(custom) == ["--capture-rule", "allocated", "--human-epsilon",
                                          "0.2", "--model", "ours", "--without", "continuous",
                                          "--without", "self-loop-guard"]
    assert cm.loop_mode_of(custom) == cm.LOOP_STOP
    assert cm.loop_mode_of(dict(base, model="ours", switches="self-loop-guard:1")) == \
        cm.LOOP_SKIP_STAYS


@pytest.mark.skipif(not os.access(BIN, os.X_OK), reason="build/bin/armchair-campaign not built")
def test_the_script_on_a_tiny_campaign(tmp_path):
    scn = os.path.join(REPO, "scenarios", "env1_sparse.scn")
    for cfg, model in (("paper", "paper"), ("ours", "ours")):
        for meth in ("armchair", "open-loop", "no-support"):
            subprocess.run([BIN, "--scenario", scn, "--method", meth, "--missions", "3",
                            "--out", str(tmp_path / "c" / cfg), "--quiet", "--model", model],
                           check=True, cwd=REPO)
    before = sorted(os.listdir(tmp_path / "c" / "ours"))
    r = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "campaign_mechanisms.py"),
                        str(tmp_path / "c"), "--out", str(tmp_path / "m"), "--replay", "2",
                        "--jobs", "2", "--resamples", "200", "--quiet"], cwd=REPO,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sorted(os.listdir(tmp_path / "c" / "ours")) == before  # OUT is only read
    res = json.load(open(tmp_path / "m" / "mechanisms.json"))
    assert res["replay_mismatches"] == []
    assert set(res["replays"]) == {f"{c}|env1_sparse|{m}" for c in ("paper", "ours")
                                   for m in ("armchair", "open-loop", "no-support")}
    rep = res["replays"]["ours|env1_sparse|armchair"]
    assert rep["n"] == 2 and rep["pred_checked"] >= 2 and rep["pred_mismatch"] == 0
    row = res["rows"]["paper|env1_sparse|open-loop"]
    assert row["n"] == 3
    assert "paper-ours|env1_sparse|armchair" in res["diffs"]
    md = open(tmp_path / "m" / "mechanisms.md").read()
    assert "12 of 12 agree" in md and "Paired differences" in md
    # a second run from the replay cache gives the same figures without running the sim
    args = [sys.executable, os.path.join(REPO, "scripts", "campaign_mechanisms.py"),
            str(tmp_path / "c"), "--replay", "2", "--jobs", "2", "--resamples", "200",
            "--quiet", "--cache", str(tmp_path / "cache")]
    subprocess.run(args + ["--out", str(tmp_path / "m1")], check=True, cwd=REPO)
    # 2 configurations x 3 methods x 2 missions, the no-support ones shared (no planner, the
    # same command in both configurations)
    assert len(os.listdir(tmp_path / "cache")) == 10
    subprocess.run(args + ["--out", str(tmp_path / "m2")], check=True, cwd=REPO)
    j1 = json.load(open(tmp_path / "m1" / "mechanisms.json"))
    j2 = json.load(open(tmp_path / "m2" / "mechanisms.json"))
    assert j1["replays"] == j2["replays"] == res["replays"]
    bad = subprocess.run([sys.executable, os.path.join(REPO, "scripts",
                                                       "campaign_mechanisms.py"),
                          str(tmp_path / "nothing")], cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 2 and "nothing" in bad.stderr


def test_robot_capture_of_a_target_predicted_for_the_human_and_short_predictions():
    env = open_env(((1, 0, 3),))  # a B target on the predicted route, at (0, 3)
    p = table(env, NORTH, [((0, 3), 1, COLLECT, NORTH)])
    for rem in (0, 1):
        for c in range(7):
            p[rem, 6 * 7 + c, :] = 0.1
            p[rem, 6 * 7 + c, EAST] = 0.6
    pr = cm.predict(env, p, (0, 0), 1, 30, cm.LOOP_SKIP_STAYS)
    assert pr["taken"] == 1 and pr["take_step"] == {0: 4}
    # the human walks the route; a robot (0) takes the target at step 3, so she walks on
    actual = [(0, r) for r in range(7)] + [(c, 6) for c in range(1, 7)]
    rem = [1, 1, 1, 0] + [0] * (len(actual) - 4)
    plans = [(k, 0, 1, 1) for k in range(len(actual) - 1)]
    plans[0] = (0, 0, 13, 14)
    ev = [(3, cm.EV_CAPTURE, 0, -1, 0, 1)]
    f = cm.mission_facts(cm.parse_dump(dump_text(actual, rem, plans, ev)), env, p, 30,
                         cm.LOOP_SKIP_STAYS, "armchair")
    assert f["robots_took_predicted_human"] == [0]
    assert f["counts"]["targets_by_robots"] == 1 and f["counts"]["targets_by_human"] == 0
    assert not f["human_took_predicted"] and f["arrival_offset"] == -1
    # with a cap of 5 steps every prediction of this route stops short of F until (2, 6)
    f5 = cm.mission_facts(cm.parse_dump(dump_text(actual, rem, [(0, 0, 5, 6)], [])), env, p,
                          5, cm.LOOP_SKIP_STAYS, "armchair")
    assert f5["pred_checked"] == 1 and f5["pred_short"] == 1 and f5["pred_mismatch"] == 0
