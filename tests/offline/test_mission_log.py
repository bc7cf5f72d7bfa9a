"""scripts/mission_log.py and scripts/plot_mission.py on a synthetic mission log.

The synthetic log is env1_sparse with two robots, written with lcm.EventLog the way the sim,
the planner, the firmware and lcm-logger would write it (team states, plans, robot states
at every substep, commands, events, a summary), with known collisions, a disconnection,
captures and redundant visits planted (see SYNTH_* below). Run from the repository root.
"""

import json
import math
import os
import subprocess
import sys
from collections import Counter

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for p in (os.path.join(REPO, "scripts"), os.path.join(REPO, "build", "lcmgen", "python"),
          os.path.join(REPO, "offline")):
    if p not in sys.path:
        sys.path.insert(0, p)

lcm = pytest.importorskip("lcm")
armchair = pytest.importorskip("armchair", reason="generated LCM types: run `make lcmgen`")
from armchair import (mission_event_t, mission_summary_t, plan_t, robot_cmd_t,  # noqa: E402
                      robot_state_t, team_state_t)

import mission_log as ml  # noqa: E402

ENV1 = os.path.join(REPO, "scenarios", "env1_sparse.scn")
MISSION = 12345
T_US = 1_000_000
S = 10

# env1_sparse targets in file order: e0 B (4,6), e1 B (1,4), e2 A (3,2), e3 A (6,1).
TARGETS = [(1, 4, 6), (1, 1, 4), (0, 3, 2), (0, 6, 1)]
# Human cells at instants 0..14: e1 is captured by robot 2 at 2, so the human's stay at 6
# on e1 is a redundant visit (no move from (1,4) can be blocked: certainly a collect); the
# stay at 12 on e0 captures it; F at 14.
HUMAN = [(0, 0), (1, 0), (1, 1), (1, 2), (1, 3), (1, 4), (1, 4), (2, 4), (3, 4), (3, 5),
         (3, 6), (4, 6), (4, 6), (5, 6), (6, 6)]
# Robot positions at the instants.
R1 = [(2.5, 0.5), (3.5, 0.5), (3.5, 1.5), (3.5, 2.5),  # captures e2 at 3
      (3.1, 2.5),                                      # obstacle (2,2) at 4, and 3->4, 4->5
      (3.5, 2.5), (5.5, 2.5),                          # isolated at 6: disconnection
      (5.5, 4.5)] + [(5.5, 6.5)] * 7                   # parked on the human's way: 13, 14
R2 = [(0.5, 2.5), (1.0, 3.5), (1.5, 4.5)] + [(2.5, 5.5)] * 10 + [(3.5, 6.5), (4.5, 6.5)]
# R2 captures e1 at 2; visits e0 (captured by the human at 12) at 14: redundant, because
# the plans of steps 11..13 allocate e0 to robot 2 (index 1), so the plan it tracks over
# step 13 does (E0_ALLOC; a conflict in the allocation). Robot 1 passes through nothing
# captured by another agent.
# Robot 1 jumps onto robot 2 at substep (7, 5): a robot-robot collision between instants.
OVERRIDE = {(7, 5, 1): (2.6, 5.4)}
FALLBACK_STEP = 7
# plan.target_agent[0] (e0) by plan step; the others: e1 robot 2, e2 robot 1, e3 nobody
E0_ALLOC = {11: 1, 12: 1, 13: 1}

SYNTH_EXPECTED = {
    "steps": 14, "end_status": 1, "targets_total": 3, "targets_by_human": 1,
    "targets_by_robots": 2, "collisions_sample": 2, "collisions_strict": 5,
    "disconnections": 1, "redundant_visits": 2, "planner_fallbacks": 1,
    "plans_samples_only": 2, "plans_unguaranteed": 1,
}
# plan_t.guarantee by plan step: the plans of these steps are safe at the instants only
# (the sampled model), the braking fallback of FALLBACK_STEP promises nothing, the others
# hold between the instants too.
SAMPLES_ONLY_STEPS = (4, 5)
SYNTH_KINDS = {"robot-robot": (0, 1), "robot-human": (1, 2), "robot-obstacle": (1, 2),
               "robot-wall": (0, 0)}


def _centre(c):
    return (c[0] + 0.5, c[1] + 0.5)


def _robot_pos(track, k, j, rid):
    if (k, j, rid) in OVERRIDE:
        return OVERRIDE[(k, j, rid)]
    a, b = track[k], track[min(k + 1, len(track) - 1)]
    f = j / S
    return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))


def _vel(track, k):
    a, b = track[k], track[min(k + 1, len(track) - 1)]
    return (b[0] - a[0], b[1] - a[1])


def _remaining_and_by(k):
    """Target state after instant k's scoring (what the sim would publish)."""
    rem = [1, 1, 1, 1]
    by = [-1, -1, -1, -1]
    if k >= 2:
        rem[1], by[1] = 0, 1
    if k >= 3:
        rem[2], by[2] = 0, 0
    if k >= 12:
        rem[0], by[0] = 0, 2
    return rem, by


def _predicted_cells(start, k):
    """A deliberately different prediction: up column c first, then right, to F."""
    c, r = start
    out = [(c, r)]
    while (c, r) != (6, 6):
        if r < 6 and not (c == 4 and r + 1 in (4, 5)):
            r += 1
        else:
            c += 1
        out.append((c, r))
    return out


def team_state(k, mission=MISSION, n_robots=2, status=None):
    m = team_state_t()
    m.utime = k * T_US
    m.mission_id = mission
    m.step = k
    K = len(HUMAN) - 1
    m.status = status if status is not None else (1 if k == K else 0)
    m.human_c, m.human_r = HUMAN[k]
    m.human_x_m, m.human_y_m = _centre(HUMAN[k])
    m.n_targets = 4
    rem, by = _remaining_and_by(k)
    m.target_type = [t[0] for t in TARGETS] + [0] * 4
    m.target_c = [t[1] for t in TARGETS] + [0] * 4
    m.target_r = [t[2] for t in TARGETS] + [0] * 4
    m.target_remaining = rem + [0] * 4
    m.target_captured_by = by + [-1] * 4
    m.n_robots = n_robots
    xs = []
    for i, tr in enumerate((R1, R2)[:n_robots]):
        v = _vel(tr, k) if k < K else (0.0, 0.0)
        xs.append([tr[k][0], v[0], tr[k][1], v[1]])
    m.robot_x = xs + [[0.0] * 4 for _ in range(9 - len(xs))]
    m.robot_alive = [1] * n_robots + [0] * (9 - n_robots)
    return m


def plan(k, mission=MISSION, e0_alloc=None):
    """PLAN(k); e0_alloc: {step: agent} of target e0 (default E0_ALLOC, else the human)."""
    K = len(HUMAN) - 1
    p = plan_t()
    p.utime = k * T_US
    p.mission_id = mission
    p.step = k
    p.n_robots = 2
    n = K - k
    p.horizon = n
    xs = []
    for tr in (R1, R2):
        rows = []
        for l in range(41):
            q = tr[min(k + l, K)]
            # a visibly different plan: 0.15 m off the actual path, growing with l
            rows.append([q[0] + 0.03 * l, 0.0, q[1] - 0.03 * l, 0.0])
        xs.append(rows)
    p.robot_x = xs + [[[0.0] * 4 for _ in range(41)] for _ in range(7)]
    p.robot_u = [[[0.0, 0.0] for _ in range(40)] for _ in range(9)]
    pred = _predicted_cells(HUMAN[k], k)
    p.n_pred = min(len(pred), 41)
    p.human_pred_xy = [list(_centre(c)) for c in pred[:41]] + \
        [[0.0, 0.0] for _ in range(41 - p.n_pred)]
    p.pred_truncated = 0
    p.n_targets = 4
    e0 = (E0_ALLOC if e0_alloc is None else e0_alloc).get(k, 2)
    p.target_agent = [e0, 1, 0, -1, 0, 0, 0, 0]
    p.target_step = [3, 2, 3, -1, 0, 0, 0, 0]
    p.status = 3 if k == FALLBACK_STEP else 0
    p.guarantee = (0 if k == FALLBACK_STEP else 1 if k in SAMPLES_ONLY_STEPS else 4)
    p.objective = -10.0
    p.best_bound = -10.0
    p.gap = 0.0
    return p


def robot_state(k, j, rid, mission=MISSION):
    tr = (R1, R2)[rid - 1]
    m = robot_state_t()
    m.utime = k * T_US + j * (T_US // S)
    m.mission_id = mission
    m.robot_id = rid
    m.step = k
    m.substep = j
    x, y = _robot_pos(tr, k, j, rid)
    v = _vel(tr, k)
    m.x = [x, v[0], y, v[1]]
    return m


def robot_cmd(st):
    c = robot_cmd_t()
    c.utime = st.utime
    c.mission_id = st.mission_id
    c.robot_id = st.robot_id
    c.plan_utime = st.step * T_US
    c.plan_step = 0
    c.mode = 0
    c.accel_mps2 = [0.0, 0.0]
    c.rejected_msgs = 0
    return c


def event(k, typ, a, b=-1, target=-1, at_sample=1, mission=MISSION):
    e = mission_event_t()
    e.utime = k * T_US
    e.mission_id = mission
    e.step = k
    e.type = typ
    e.agent_a = a
    e.agent_b = b
    e.target = target
    e.at_sample = at_sample
    return e


def summary(values, mission=MISSION):
    s = mission_summary_t()
    s.utime = (len(HUMAN) - 1) * T_US
    s.mission_id = mission
    s.seed = 7
    s.scenario = "env1_sparse"
    s.method = "armchair"
    for k, v in values.items():
        setattr(s, k, v)
    return s


def write_synthetic_log(path, summary_values=None, drop_substeps=(), extra_events=True,
                        drop_instants=(), e0_alloc=None, plans_late=False,
                        redundant_events=None):
    """Write the synthetic env1 mission (plus a short earlier mission without a summary,
    an LCM_SELF_TEST event and an undecodable event) to path. e0_alloc: see plan();
    plans_late: every PLAN(k) logged after the ROBOT_STATEs of step k, as in real time;
    redundant_events: the (instant, agent, target) REDUNDANT_VISIT events the sim reports
    (default the human's at 6 and robot 2's at 14)."""
    if redundant_events is None:
        redundant_events = [(6, 2, 1), (14, 1, 0)]
    K = len(HUMAN) - 1
    log = lcm.EventLog(path, "w", overwrite=True)
    t_wall = 1_700_000_000_000_000

    def put(ch, msg, dt=1):
        nonlocal t_wall
        t_wall += dt
        log.write_event(t_wall, ch, msg if isinstance(msg, bytes) else msg.encode())

    if extra_events:
        put("LCM_SELF_TEST", b"self test")
        put("TEAM_STATE", team_state(0, mission=999))  # an aborted earlier mission
        put("TEAM_STATE", b"\x00garbage\x01")            # undecodable
        put("SOME_OTHER_CHANNEL", b"xyz")
    for k in range(K + 1):
        if k not in drop_instants:
            put("TEAM_STATE", team_state(k))
        if k == K:
            break
        if not plans_late:
            put("PLAN", plan(k, e0_alloc=e0_alloc))
        if k == FALLBACK_STEP:
            put("MISSION_EVENT", event(k, ml.EV_PLANNER_FALLBACK, -1))
        for j in range(S):
            for rid in (1, 2):
                if (k, j, rid) in drop_substeps:
                    continue
                st = robot_state(k, j, rid)
                put("ROBOT_STATE_%d" % rid, st)
                put("ROBOT_CMD_%d" % rid, robot_cmd(st))
            if plans_late and j == 3:
                put("PLAN", plan(k, e0_alloc=e0_alloc))
        # the sim's events for instant k+1
        m = k + 1
        if m == 2:
            put("MISSION_EVENT", event(m, ml.EV_TARGET_CAPTURED, 1, target=1))
        if m == 3:
            put("MISSION_EVENT", event(m, ml.EV_TARGET_CAPTURED, 0, target=2))
        if m in (4, 5):
            put("MISSION_EVENT", event(m, ml.EV_COLLISION, 0, -1, at_sample=int(m == 4)))
        for (ri, ra, rt) in redundant_events:
            if ri == m:
                put("MISSION_EVENT", event(m, ml.EV_REDUNDANT_VISIT, ra, target=rt))
        if m == 6:
            put("MISSION_EVENT", event(m, ml.EV_DISCONNECTION, -1))
        if m == 8:
            put("MISSION_EVENT", event(m, ml.EV_COLLISION, 0, 1, at_sample=0))
        if m == 12:
            put("MISSION_EVENT", event(m, ml.EV_TARGET_CAPTURED, 2, target=0))
        if m in (13, 14):
            put("MISSION_EVENT", event(m, ml.EV_COLLISION, 0, 2, at_sample=int(m == 13)))
    put("MISSION_EVENT", event(K, ml.EV_END, -1))
    put("MISSION_SUMMARY", summary(summary_values or SYNTH_EXPECTED))
    log.close()
    return path


@pytest.fixture(scope="module")
def synth_log(tmp_path_factory):
    return write_synthetic_log(str(tmp_path_factory.mktemp("log") / "synth.lcmlog"))


@pytest.fixture(scope="module")
def env1_world():
    return ml.World.from_scenario_file(ENV1)


# ------------------------------------------------------------------------------ reader


def test_reader_groups_missions_and_counts_skips(synth_log):
    c = ml.read_log(synth_log)
    assert list(c.missions) == [999, MISSION]
    assert c.skipped["LCM_SELF_TEST"] == 1
    assert c.skipped["undecodable"] == 1
    assert c.skipped["unknown_channel"] == 1
    assert c.undecodable_channels["TEAM_STATE"] == 1
    m = c.missions[MISSION]
    assert [s.k for s in m.steps] == list(range(15))
    assert all(s.plan is not None for s in m.steps[:-1]) and m.steps[-1].plan is None
    assert len(m.plans) == 14
    assert len(m.substates) == 14 * S
    assert m.commands == {1: 140, 2: 140}
    assert m.summary is not None and m.summary.scenario == "env1_sparse"
    assert m.n_robots == 2 and m.n_targets == 4
    assert m.targets == [tuple(t) for t in TARGETS]


def test_log_events_skip_and_count_lcm_self_test(synth_log):
    every = [e.channel for e in lcm.EventLog(synth_log, "r")]
    skipped = Counter()
    kept = [e.channel for e in ml.log_events(synth_log, skipped)]
    assert every.count("LCM_SELF_TEST") == 1 and "LCM_SELF_TEST" not in kept
    assert skipped["LCM_SELF_TEST"] == 1
    assert kept == [ch for ch in every if ch != "LCM_SELF_TEST"]  # the rest, in log order
    assert ml.read_log(synth_log).n_events == len(every)
    assert ml.is_self_test("LCM_SELF_TEST") and not ml.is_self_test("LCM_SELF_TEST_X")


def test_load_mission_picks_the_complete_one(synth_log):
    m = ml.load_mission(synth_log)
    assert m.mission_id == MISSION
    assert ml.load_mission(synth_log, 999).mission_id == 999
    with pytest.raises(ValueError):
        ml.load_mission(synth_log, 4242)


def test_paths_and_tracks(synth_log):
    m = ml.load_mission(synth_log)
    assert m.human_path()[5] == (1.5, 4.5)
    assert m.robot_path(1)[2] == (1.5, 4.5)
    tr = m.robot_track(0)
    assert len(tr) == 14 * S + 1  # every substep, then the final instant
    assert tr[0] == (0, 2.5, 0.5)
    assert [t for t, _, _ in tr] == sorted(t for t, _, _ in tr)
    assert m.plan_for(FALLBACK_STEP).status == 3


def test_world_from_scenario_and_lookup(synth_log, env1_world):
    assert sorted(env1_world.obstacles) == [(2, 1), (2, 2), (4, 4), (4, 5)]
    assert env1_world.terminal == (6, 6)
    assert env1_world.comm_radius_m == 4.0
    assert ml.find_scenario("env1_sparse") == ENV1
    assert ml.find_scenario("no_such_scenario") is None
    w = ml.World.for_mission(ml.load_mission(synth_log))
    assert w.source == ENV1
    assert not env1_world.move_can_be_blocked(1, 4)
    assert env1_world.move_can_be_blocked(4, 6) and env1_world.move_can_be_blocked(3, 2)


# ------------------------------------------------------------------------------ geometry


def test_geometry_rules():
    assert ml.boxes_overlap(0, 0, 0.5, 0.5, 0.49, 0, 0.5, 0.5)
    assert not ml.boxes_overlap(0, 0, 0.5, 0.5, 0.5, 0, 0.5, 0.5)          # touching
    assert not ml.boxes_overlap(0, 0, 0.5, 0.5, 0.5 - 5e-7, 0, 0.5, 0.5)   # within tol
    d = 4.0 * math.cos(math.radians(22.5))
    assert ml.in_octagon(4.0, 0.0, 4.0)                  # a vertex
    assert not ml.in_octagon(4.01, 0.0, 4.0)
    assert ml.in_octagon(d * math.cos(math.radians(22.5)), d * math.sin(math.radians(22.5)), 4.0)
    assert not ml.in_octagon(3.0, 3.0, 4.0)              # 4.24 m along a diagonal edge
    assert ml.connected([(0, 0)], 4.0) and ml.connected([], 4.0)
    assert ml.connected([(0, 0), (3, 0), (6, 0)], 4.0)   # a chain
    assert not ml.connected([(0, 0), (3, 0), (7.5, 0)], 4.0)
    assert ml.in_cell(2.0, 3.0, 1, 2) and ml.in_cell(1.0 - 1e-7, 2.5, 1, 2)
    assert not ml.in_cell(0.99, 2.5, 1, 2)


# ------------------------------------------------------------------------------ metrics


def test_recomputed_metrics_match_the_planted_events(synth_log, env1_world):
    m = ml.load_mission(synth_log)
    met = ml.recompute_metrics(m, env1_world)
    assert met.summary_values() == SYNTH_EXPECTED, met.checks
    for kind, (samp, strict) in SYNTH_KINDS.items():
        assert met.collisions_by_kind[kind] == {"sample": samp, "strict": strict}, kind
    assert met.disconnected_instants == [6]
    assert sorted((c["target"], c["agent"], c["instant"]) for c in met.captures) == \
        [(0, 2, 12), (1, 1, 2), (2, 0, 3)]
    assert sorted((r["target"], r["agent"], r["instant"]) for r in met.redundant) == \
        [(0, 1, 14), (1, 2, 6)]
    got = sorted((c["interval_end"], c["kind"], c["a"], c["b"], c["at_sample"])
                 for c in met.collisions)
    assert got == [(4, "robot-obstacle", 0, -1, True), (5, "robot-obstacle", 0, -1, False),
                   (8, "robot-robot", 0, 1, False), (13, "robot-human", 0, 2, True),
                   (14, "robot-human", 0, 2, False)]
    assert met.checks == []
    rows = ml.compare(met, m.summary)
    assert all(r["match"] for r in rows)


def test_plans_guaranteed_at_the_instants_only_are_counted(tmp_path, env1_world):
    """plan_t.guarantee read from the log: SAMPLES plans and (non-DONE) NONE plans are
    counted per step and compared with the summary's counts."""
    path = write_synthetic_log(str(tmp_path / "g.lcmlog"))
    m = ml.load_mission(path)
    met = ml.recompute_metrics(m, env1_world)
    assert (met.plans_samples_only, met.plans_unguaranteed) == (2, 1)
    wrong = dict(SYNTH_EXPECTED, plans_samples_only=0)
    path = write_synthetic_log(str(tmp_path / "g2.lcmlog"), summary_values=wrong)
    m = ml.load_mission(path)
    bad = [r["name"] for r in ml.compare(ml.recompute_metrics(m, env1_world), m.summary)
           if not r["match"]]
    assert bad == ["plans_samples_only"]


def test_metrics_do_not_trust_the_summary(tmp_path, env1_world):
    wrong = dict(SYNTH_EXPECTED, collisions_strict=0, redundant_visits=0)
    path = write_synthetic_log(str(tmp_path / "wrong.lcmlog"), summary_values=wrong)
    m = ml.load_mission(path)
    met = ml.recompute_metrics(m, env1_world)
    assert met.collisions_strict == 5 and met.redundant_visits == 2
    bad = [r["name"] for r in ml.compare(met, m.summary) if not r["match"]]
    assert bad == ["collisions_strict", "redundant_visits"]


def test_pass_through_without_allocation_is_not_redundant(tmp_path, env1_world):
    """Robot 2 on e0 at 14 (the human captured it at 12) while its plans give e0 to the
    human: it only passes through; the human's redundant collect at 6 stays."""
    only_human = dict(SYNTH_EXPECTED, redundant_visits=1)
    path = write_synthetic_log(str(tmp_path / "pass.lcmlog"), e0_alloc={},
                               summary_values=only_human, redundant_events=[(6, 2, 1)])
    m = ml.load_mission(path)
    met = ml.recompute_metrics(m, env1_world)
    assert [(r["target"], r["agent"], r["instant"]) for r in met.redundant] == [(1, 2, 6)]
    assert all(r["match"] for r in ml.compare(met, m.summary))
    assert _run("mission_log.py", path, "--check").returncode == 0
    # the old rule counts the pass
    old = ml.recompute_metrics(m, env1_world, redundant_rule="any-pass")
    assert sorted((r["target"], r["agent"], r["instant"]) for r in old.redundant) == \
        [(0, 1, 14), (1, 2, 6)]
    r = _run("mission_log.py", path, "--check", "--redundant-rule", "any-pass")
    assert r.returncode == 1 and "redundant_visits" in r.stdout
    with pytest.raises(ValueError):
        ml.recompute_metrics(m, env1_world, redundant_rule="any")


def test_the_plan_of_step_k_judges_instant_k_plus_1(tmp_path, env1_world):
    """The visit at 14 is judged by PLAN(13) (lockstep order), not PLAN(12) or PLAN(14)."""
    def redundant(e0_alloc, **kw):
        path = write_synthetic_log(str(tmp_path / "alloc.lcmlog"), e0_alloc=e0_alloc, **kw)
        m = ml.load_mission(path)
        met = ml.recompute_metrics(m, env1_world)
        return sorted((r["target"], r["agent"], r["instant"]) for r in met.redundant), m
    got, m = redundant({13: 1})
    assert got == [(0, 1, 14), (1, 2, 6)]
    assert m.tracked_plan(13) is m.plans[13] and m.tracked_plan(0) is m.plans[0]
    got, _ = redundant({12: 1})
    assert got == [(1, 2, 6)]
    # robot 1 (index 0) allocated e0: it is not there, nothing
    got, _ = redundant({13: 0})
    assert got == [(1, 2, 6)]


def test_real_time_order_uses_the_latest_plan_before_the_team_state(tmp_path, env1_world):
    """Real time: PLAN(k) comes while step k runs, after its first ROBOT_STATEs; the sim
    has, when it publishes TEAM_STATE(k), the latest plan received before: PLAN(k-1). So the
    visit at 14 is judged by PLAN(12)."""
    def redundant(e0_alloc):
        path = write_synthetic_log(str(tmp_path / "rt.lcmlog"), e0_alloc=e0_alloc,
                                   plans_late=True)
        m = ml.load_mission(path)
        met = ml.recompute_metrics(m, env1_world)
        return sorted((r["target"], r["agent"], r["instant"]) for r in met.redundant), m
    got, m = redundant({12: 1})
    assert got == [(0, 1, 14), (1, 2, 6)]
    assert m.tracked_plan(13) is m.plans[12]
    assert m.tracked_plan(0) is None  # no plan before TEAM_STATE(0)
    got, _ = redundant({13: 1})
    assert got == [(1, 2, 6)]


def test_missing_substeps_are_reported(tmp_path, env1_world):
    path = write_synthetic_log(str(tmp_path / "gap.lcmlog"), drop_substeps={(7, 5, 1)})
    met = ml.recompute_metrics(ml.load_mission(path), env1_world)
    assert met.collisions_strict == 4  # the planted robot-robot substep is gone
    assert any("missing" in c for c in met.checks)


def test_lost_team_state_makes_the_log_incomplete(tmp_path, env1_world):
    path = write_synthetic_log(str(tmp_path / "lost.lcmlog"), drop_instants={6, 12})
    met = ml.recompute_metrics(ml.load_mission(path), env1_world)
    assert not met.complete
    assert met.missing_instants == [6, 12]
    # what was at 6 is unknown (the human's redundant visit, the disconnection); the
    # human's capture at 12 is taken from TEAM_STATE(13), so robot 2's visit at 14 is
    # still redundant
    assert met.disconnections == 0 and met.redundant_visits == 1
    assert met.targets_by_human == 1 and met.targets_by_robots == 2
    assert any("missing for instants [6, 12]" in c for c in met.checks)
    r = _run("mission_log.py", path, "--check")
    assert r.returncode == 3, r.stdout
    assert "LOG INCOMPLETE" in r.stdout


def test_lost_instant_before_a_human_capture(tmp_path, env1_world):
    """Instant 11 lost: the stay 11->12 is not seen; the capture comes from TEAM_STATE."""
    path = write_synthetic_log(str(tmp_path / "lost11.lcmlog"), drop_instants={11})
    met = ml.recompute_metrics(ml.load_mission(path), env1_world)
    assert met.targets_by_human == 1
    assert any("taken from TEAM_STATE" in c for c in met.checks)
    assert met.collisions_strict == 5 - 0  # nothing collides in 10->11->12


def test_inconsistent_team_state_is_flagged(env1_world):
    m = ml.Mission(mission_id=1)
    for k in range(3):
        ts = team_state(k, mission=1)
        if k == 1:
            ts.target_remaining = [1, 1, 1, 0, 0, 0, 0, 0]  # e3 vanishes with nobody there
            ts.target_captured_by = [-1, -1, -1, 2, -1, -1, -1, -1]
        m.steps.append(ml.Step(k=k, team=ts))
    met = ml.recompute_metrics(m, env1_world)
    assert any("target 3" in c for c in met.checks)


def test_ambiguous_human_stay_settled_by_event(env1_world):
    """A stay on a robot-captured target next to an obstacle: a collect or a blocked move;
    counted only when the sim reports the redundant visit, and said in the checks."""
    def mission(with_event):
        m = ml.Mission(mission_id=5)
        cells = [(3, 3), (3, 2), (3, 2)]  # e2 at (3,2): west is obstacle (2,2)
        for k, c in enumerate(cells):
            ts = team_state(0, mission=5)
            ts.step, ts.utime = k, k * T_US
            ts.human_c, ts.human_r = c
            ts.human_x_m, ts.human_y_m = _centre(c)
            ts.target_remaining = [1, 1, 0, 1, 0, 0, 0, 0]
            ts.target_captured_by = [-1, -1, 0, -1, -1, -1, -1, -1]
            ts.robot_x = [[3.5, 0, 2.5, 0], [0.5, 0, 6.5, 0]] + [[0.0] * 4] * 7
            m.steps.append(ml.Step(k=k, team=ts))
        if with_event:
            m.events.append(event(2, ml.EV_REDUNDANT_VISIT, 2, target=2, mission=5))
        return m
    w = env1_world
    # no plan in this log: robot 1's capture at instant 0 is one of the any-pass rule
    a = ml.recompute_metrics(mission(False), w, capture_rule="any-pass")
    b = ml.recompute_metrics(mission(True), w, capture_rule="any-pass")
    # robot 1 sits on e2 from instant 0 (its own capture); the human's stay is the question
    assert a.redundant_visits == 0
    assert b.redundant_visits == 1
    assert any("taken as collect" in c for c in b.checks)


def test_capture_needs_the_tracked_allocation(env1_world):
    """Default capture rule: robot 1 sitting on e2 with no plan captures nothing (the
    recomputation then disagrees with a TEAM_STATE that says it did, in the checks); under
    any-pass it is robot 1's."""
    m = ml.Mission(mission_id=6)
    for k in range(2):
        ts = team_state(0, mission=6)
        ts.step, ts.utime = k, k * T_US
        ts.human_c, ts.human_r = (0, 0)
        ts.human_x_m, ts.human_y_m = _centre((0, 0))
        ts.target_remaining = [1, 1, 0, 1, 0, 0, 0, 0]
        ts.target_captured_by = [-1, -1, 0, -1, -1, -1, -1, -1]
        ts.robot_x = [[3.5, 0, 2.5, 0], [0.5, 0, 6.5, 0]] + [[0.0] * 4] * 7
        m.steps.append(ml.Step(k=k, team=ts))
    new = ml.recompute_metrics(m, env1_world)
    old = ml.recompute_metrics(m, env1_world, capture_rule="any-pass")
    assert new.targets_by_robots == 0 and old.targets_by_robots == 1
    assert any("target 2" in c and "captured in TEAM_STATE" in c for c in new.checks)
    with pytest.raises(ValueError):
        ml.recompute_metrics(m, env1_world, capture_rule="any")


def test_no_support_mission_has_no_robot_metrics(env1_world):
    m = ml.Mission(mission_id=2)
    for k in range(3):
        m.steps.append(ml.Step(k=k, team=team_state(k, mission=2, n_robots=0)))
    met = ml.recompute_metrics(m, env1_world)
    assert met.collisions_strict == 0 and met.disconnections == 0
    assert met.targets_by_robots == 0


# ------------------------------------------------------------------------------ CLI


def _run(script, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([os.path.join(REPO, "build", "lcmgen", "python"),
                                         os.path.join(REPO, "offline"),
                                         os.path.join(REPO, "scripts")])
    return subprocess.run([sys.executable, os.path.join(REPO, "scripts", script), *args],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=300)


def test_cli_text_and_json(synth_log):
    r = _run("mission_log.py", synth_log, "--check")
    assert r.returncode == 0, r.stderr
    assert "collisions_strict" in r.stdout and "differs" not in r.stdout
    assert "env1_sparse / armchair / seed 7" in r.stdout
    r = _run("mission_log.py", synth_log, "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert rep["mission_id"] == MISSION
    assert {x["name"]: x["recomputed"] for x in rep["comparison"]} == SYNTH_EXPECTED
    assert rep["skipped"]["LCM_SELF_TEST"] == 1
    assert rep["events"]["collision"] == 5


def test_cli_check_fails_on_a_mismatch(tmp_path):
    path = write_synthetic_log(str(tmp_path / "wrong.lcmlog"),
                               summary_values=dict(SYNTH_EXPECTED, disconnections=3))
    r = _run("mission_log.py", path, "--check")
    assert r.returncode == 1
    assert "differs" in r.stdout
    r = _run("mission_log.py", str(tmp_path / "absent.lcmlog"))
    assert r.returncode == 2



# ------------------------------------------------------------------------------ signed logs

AUTH_KEY = bytes(range(32))


def _sign(ch, body, sender, counter, key=AUTH_KEY):
    """core/auth.h's trailer (HMAC-SHA-512 truncated to 32 bytes), written independently."""
    import hmac
    import struct
    header = b"ARMS" + bytes([1, sender, 0, 0]) + struct.pack(">Q", counter)
    return body + header + hmac.new(key, ch.encode() + b"\0" + body + header,
                                    "sha512").digest()[:32]


def _signed_copy(src, dst):
    """Every event of src signed by its channel's sender, and after each TEAM_STATE the same
    signed bytes again (a replay) and a forged one (the human one column over, another
    key)."""
    out = lcm.EventLog(dst, "w", overwrite=True)
    counter = 1_700_000_000_000_000
    n_team = 0
    for ev in lcm.EventLog(src, "r"):
        sender = ml.channel_sender(ev.channel)
        if sender < 0 or ev.data == b"\x00garbage\x01":
            out.write_event(ev.timestamp, ev.channel, ev.data)
            continue
        counter += 1
        signed = _sign(ev.channel, ev.data, sender, counter)
        out.write_event(ev.timestamp, ev.channel, signed)
        if ev.channel == "TEAM_STATE":
            m = team_state_t.decode(ev.data)
            if m.mission_id == MISSION:
                n_team += 1
                m.human_c = (m.human_c + 1) % 7
                counter += 1
                out.write_event(ev.timestamp, ev.channel, signed)
                out.write_event(ev.timestamp, ev.channel,
                                _sign(ev.channel, m.encode(), sender, counter, key=b"\x07" * 32))
    out.close()
    return n_team


def test_signed_log_reads_as_before_and_verifies_with_the_key(synth_log, tmp_path, env1_world):
    path = str(tmp_path / "signed.lcmlog")
    n_team = _signed_copy(synth_log, path)
    # without the key: the trailer is ignored, and the forged states are taken (the last
    # TEAM_STATE of a step wins): the human is where the forger put it
    plain = ml.load_mission(path)
    assert len(plain.steps) == n_team
    real = ml.load_mission(synth_log)
    assert [s.team.human_c for s in plain.steps] != [s.team.human_c for s in real.steps]
    # with the key: forged and replayed events are skipped and counted; the metrics are the
    # unsigned log's
    mi = ml.load_mission(path, key=AUTH_KEY)
    assert [s.team.human_c for s in mi.steps] == [s.team.human_c for s in real.steps]
    assert mi.skipped["auth_bad_mac"] == n_team
    assert mi.skipped["auth_replayed"] == n_team
    m = ml.recompute_metrics(mi, env1_world)
    assert m.summary_values() == SYNTH_EXPECTED


def test_cli_key_file_must_be_private(synth_log, tmp_path):
    path = str(tmp_path / "signed.lcmlog")
    _signed_copy(synth_log, path)
    key = tmp_path / "mission.key"
    key.write_text(AUTH_KEY.hex() + "\n")
    key.chmod(0o644)
    r = _run("mission_log.py", path, "--key", str(key))
    assert r.returncode == 2 and "chmod 600" in r.stderr
    key.chmod(0o600)
    r = _run("mission_log.py", path, "--key", str(key), "--check", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["skipped"]["auth_bad_mac"] > 0

# ------------------------------------------------------------------------------ figures


def test_plot_panels_and_animation(synth_log, tmp_path):
    out = tmp_path / "fig"
    gif = tmp_path / "mission.gif"
    r = _run("plot_mission.py", synth_log, "--scenario", ENV1, "--out", str(out),
             "--steps", "0,6,14", "--animate", str(gif), "--frames-per-step", "2",
             "--dpi", "50", "--gif-dpi", "40")
    assert r.returncode == 0, r.stderr
    pngs = sorted(os.listdir(out))
    assert "mission_steps.png" in pngs
    assert {"step_00.png", "step_06.png", "step_14.png"} <= set(pngs)
    with open(out / "mission_steps.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    with open(gif, "rb") as f:
        assert f.read(6) in (b"GIF89a", b"GIF87a")
    from PIL import Image
    with Image.open(gif) as im:
        assert im.n_frames == 14 * 2 + 1


def test_plot_library_figure(synth_log):
    import matplotlib
    matplotlib.use("Agg")
    import plot_mission as pm
    m = ml.load_mission(synth_log)
    w = ml.World.from_scenario_file(ENV1)
    fig = pm.figure_steps(m, w, [0, 14])
    assert len([a for a in fig.axes if a.get_title()]) == 2
    import matplotlib.pyplot as plt
    plt.close(fig)
    with pytest.raises(ValueError):
        pm.parse_steps("0,x", 14)
    assert pm.parse_steps("0,5,99", 14) == [0, 5, 14]
    assert pm.parse_steps(None, 14) == [0, 5, 9, 14]
