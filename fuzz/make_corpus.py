#!/usr/bin/env python3
"""Write the seed corpora of the fuzz targets into fuzz/corpus/<target>/ (`make fuzz-corpus`).

    .venv/bin/python fuzz/make_corpus.py [--log FILE]... [--out DIR]

Sources, per target:
  fuzz_scenario       scenarios/*.scn and tests/data/scenarios/*.scn (good and bad fixtures)
  fuzz_policy_table   tests/data/tables/*.tbl, data/tables/*.tbl (when present and small),
                      and small valid tables (0..2 targets) written with the offline writer
                      (armchair_offline.tables.encode_table) for the good_*.scn fixtures
  fuzz_robot_node     frame sequences [kind u8][len u16 BE][message] of PLAN (even kind) and
                      ROBOT_STATE_1 (odd kind) messages: the order of a real mission's log,
                      and a synthetic sequence (a plan before its mission's first state)
  fuzz_auth_verify    [channel u8][message + trailer]: synthetic PLAN, ROBOT_CMD_1, TEAM_STATE
                      and ROBOT_STATE_2 signed with the target's key (bytes 0..31,
                      HMAC-SHA-512-256 = HMAC-SHA-512 truncated to 32 bytes, core/auth.h),
                      by the right sender, a wrong sender, unsigned, and with a flipped bit
  fuzz_lcm_<type>     messages taken from LCM logs of real missions (--log, every channel
                      mapped to its type; fuzz/record_logs.sh records such logs) and
                      synthetic valid messages of every type from the generated Python types
                      (build/lcmgen/python): edge counts (0, capacity), every status and mode,
                      a plan that obeys the double-integrator dynamics.
File names are the SHA-1 of the contents (as libFuzzer names its own), so rerunning the
script adds nothing twice. Needs numpy and the generated types: run with the .venv python
and PYTHONPATH as the Makefile exports it.
"""

from __future__ import annotations

import argparse
import glob
import hashlib
import os
import re
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [os.path.join(ROOT, "offline"), os.path.join(ROOT, "build", "lcmgen", "python")]

from armchair import (mission_event_t, mission_summary_t, plan_t, robot_cmd_t,  # noqa: E402
                      robot_state_t, team_state_t)

MAX_TABLE_BYTES = 300_000   # larger tables are slow seeds: skip them
MAX_FROM_LOG = 40           # messages per type taken from the logs

CHANNEL_TYPES = [
    (re.compile(r"^TEAM_STATE$"), "team_state_t", team_state_t),
    (re.compile(r"^PLAN$"), "plan_t", plan_t),
    (re.compile(r"^ROBOT_STATE_[1-9]$"), "robot_state_t", robot_state_t),
    (re.compile(r"^ROBOT_CMD_[1-9]$"), "robot_cmd_t", robot_cmd_t),
    (re.compile(r"^MISSION_EVENT$"), "mission_event_t", mission_event_t),
    (re.compile(r"^MISSION_SUMMARY$"), "mission_summary_t", mission_summary_t),
]


class Writer:
    def __init__(self, out: str):
        self.out = out
        self.counts: dict[str, int] = {}

    def put(self, target: str, data: bytes) -> None:
        d = os.path.join(self.out, target)
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, hashlib.sha1(data).hexdigest())
        if not os.path.exists(path):
            with open(path, "wb") as f:
                f.write(data)
            self.counts[target] = self.counts.get(target, 0) + 1


def read(path: str) -> bytes:
    with open(path, "rb") as f:
        return f.read()


# ---- files -------------------------------------------------------------------------------

def scenarios(w: Writer) -> None:
    for p in sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.scn")) +
                    glob.glob(os.path.join(ROOT, "tests", "data", "scenarios", "*.scn"))):
        w.put("fuzz_scenario", read(p))


def tables(w: Writer) -> None:
    for p in sorted(glob.glob(os.path.join(ROOT, "tests", "data", "tables", "*.tbl")) +
                    glob.glob(os.path.join(ROOT, "data", "tables", "*.tbl"))):
        if os.path.getsize(p) <= MAX_TABLE_BYTES:
            w.put("fuzz_policy_table", read(p))
    try:
        from armchair_offline import scenario as scn_mod
        from armchair_offline import tables as tbl_mod
    except Exception as e:  # the offline package is another part: do without it
        print(f"make_corpus: no small tables ({e})", file=sys.stderr)
        return
    rng = np.random.default_rng(6)
    for p in sorted(glob.glob(os.path.join(ROOT, "tests", "data", "scenarios", "good_*.scn"))):
        scn = scn_mod.load(p)
        n_t = len(scn.targets)
        if n_t > 2:
            continue
        shape = (1 << n_t, 49, 5)
        uniform = np.full(shape, 0.2, dtype=np.float32)
        peaked = rng.dirichlet(np.full(5, 0.3), size=shape[:2]).astype(np.float32)
        peaked /= peaked.sum(axis=2, keepdims=True, dtype=np.float64).astype(np.float32)
        for kind, probs in (("human", uniform), ("airl", peaked)):
            try:
                w.put("fuzz_policy_table", tbl_mod.encode_table(scn, kind, probs, "fuzz seed"))
            except ValueError as e:
                print(f"make_corpus: {p}: {e}", file=sys.stderr)


# ---- LCM messages ------------------------------------------------------------------------

def from_logs(w: Writer, logs: list[str]) -> None:
    import lcm
    taken: dict[str, int] = {}
    for path in logs:
        log = lcm.EventLog(path, "r")
        for ev in log:
            for rx, name, typ in CHANNEL_TYPES:
                if rx.match(ev.channel) and taken.get(name, 0) < MAX_FROM_LOG:
                    try:
                        typ.decode(ev.data)
                    except Exception:
                        continue
                    w.put("fuzz_lcm_" + name, bytes(ev.data))
                    taken[name] = taken.get(name, 0) + 1
        log.close()


def frame(kind: int, msg: bytes) -> bytes:
    return bytes([kind]) + len(msg).to_bytes(2, "big") + msg


def robot_node_seeds(w: Writer, logs: list[str]) -> None:
    import lcm
    for path in logs:
        seq, n_plans, n_states = [], 0, 0
        log = lcm.EventLog(path, "r")
        for ev in log:
            if ev.channel == "PLAN" and n_plans < 2:
                seq.append(frame(0, bytes(ev.data)))
                n_plans += 1
                n_states = 0
            elif ev.channel == "ROBOT_STATE_1" and n_states < 12 and (n_plans or not seq):
                seq.append(frame(1, bytes(ev.data)))
                n_states += 1
        log.close()
        if any(f[0] == 0 for f in seq):
            w.put("fuzz_robot_node", b"".join(seq))
    # synthetic: the first plan of mission 77 arrives before the mission's first state
    p = plan_t()
    p.utime, p.mission_id, p.step, p.n_robots, p.horizon, p.status = 0, 77, 0, 1, 3, 0
    for l in range(4):
        p.robot_x[0][l] = [1.5 + 0.5 * l * l, 1.0 * l, 0.5, 0.0]
    for l in range(3):
        p.robot_u[0][l] = [1.0, 0.0]
    p.target_agent, p.target_step = [-1] * 8, [-1] * 8
    seq = [frame(0, p.encode())]
    for k in range(12):
        st = robot_state_t()
        st.utime, st.mission_id, st.robot_id = k * 250_000, 77, 1
        st.step, st.substep = k // 4, k % 4
        t = k * 0.25
        st.x = [1.5 + 0.5 * t * t, t, 0.5, 0.0]
        seq.append(frame(1, st.encode()))
    w.put("fuzz_robot_node", b"".join(seq))


ENV1_TARGETS = [(1, 1, 5), (0, 5, 2), (1, 3, 0), (0, 0, 3)]  # type, c, r


def team_states(w: Writer) -> None:
    for n_robots, n_targets, status in ((0, 0, 0), (2, 4, 0), (3, 4, 1), (9, 8, 2), (1, 1, 0)):
        m = team_state_t()
        m.utime = 3_000_000
        m.mission_id = 77
        m.step = 3
        m.status = status
        m.human_c, m.human_r = 2, 4
        m.human_x_m, m.human_y_m = 2.5, 4.5
        m.n_targets = n_targets
        for e in range(n_targets):
            t, c, r = ENV1_TARGETS[e % 4]
            m.target_type[e], m.target_c[e], m.target_r[e] = t, (c + e // 4) % 7, r
            m.target_remaining[e] = e % 2
            m.target_captured_by[e] = -1 if e % 2 else n_robots
        m.n_robots = n_robots
        for i in range(n_robots):
            m.robot_x[i] = [0.5 + (i % 7), 0.1 * i, 0.5 + (i // 7), -0.2]
            m.robot_alive[i] = 1 if i != 1 else 0
        w.put("fuzz_lcm_team_state_t", m.encode())


def plans(w: Writer) -> None:
    T = 1.0
    cases = [
        # n_robots, horizon, n_pred, n_targets, status
        (2, 6, 7, 4, plan_t.STATUS_OPTIMAL),
        (3, 12, 13, 4, plan_t.STATUS_FEASIBLE),
        (2, 5, 6, 4, plan_t.STATUS_FALLBACK_SHIFTED),
        (2, 3, 1, 4, plan_t.STATUS_FALLBACK_BRAKE),
        (1, 0, 0, 0, plan_t.STATUS_REJECTED_INPUT),
        (2, 0, 1, 4, plan_t.STATUS_DONE),
        (9, 40, 41, 8, plan_t.STATUS_OPTIMAL),
        (0, 0, 0, 0, plan_t.STATUS_DONE),
    ]
    for n_robots, horizon, n_pred, n_targets, status in cases:
        m = plan_t()
        m.utime = 4_000_000
        m.mission_id = 77
        m.step = 4
        m.n_robots, m.horizon = n_robots, horizon
        for i in range(n_robots):
            x = [0.5 + (i % 7), 0.0, 0.5 + (i // 7), 0.0]
            for l in range(horizon + 1):
                m.robot_x[i][l] = list(x)
                if l == horizon:
                    break
                u = [2.0 if (l + i) % 3 == 0 else -1.0, 0.5 if l % 2 else -0.5]
                if status == plan_t.STATUS_FALLBACK_BRAKE:
                    u = [-x[1] / T, -x[3] / T]
                m.robot_u[i][l] = u
                x = [x[0] + T * x[1] + 0.5 * T * T * u[0], x[1] + T * u[0],
                     x[2] + T * x[3] + 0.5 * T * T * u[1], x[3] + T * u[1]]
        m.n_pred = n_pred
        for l in range(n_pred):
            m.human_pred_xy[l] = [0.5 + min(l, 6), 4.5]
        m.pred_truncated = 1 if n_pred == 41 else 0
        m.n_targets = n_targets
        for e in range(n_targets):
            m.target_agent[e] = (e % (n_robots + 2)) - 1 if n_robots else -1
            m.target_step[e] = -1 if m.target_agent[e] < 0 else min(e + 1, max(horizon, 1))
        for e in range(n_targets, 8):
            m.target_agent[e], m.target_step[e] = -1, -1
        m.status = status
        m.objective, m.best_bound = 12.5, 12.25
        m.gap = abs(m.objective - m.best_bound) / (1e-9 + abs(m.objective))
        m.nodes = 17
        m.predict_ms, m.build_ms, m.solve_ms = 0.2, 1.5, 40.0
        m.rejected_msgs = 0 if status != plan_t.STATUS_REJECTED_INPUT else 1
        w.put("fuzz_lcm_plan_t", m.encode())


def robot_states(w: Writer) -> None:
    for rid, step, sub, x in ((1, 0, 0, [1.5, 0.0, 0.5, 0.0]), (2, 3, 7, [4.25, 1.2, 2.5, -2.4]),
                              (9, 29, 9, [6.75, -2.5, 6.75, 2.5])):
        m = robot_state_t()
        m.utime = step * 1_000_000 + sub * 100_000
        m.mission_id = 77
        m.robot_id, m.step, m.substep = rid, step, sub
        m.x = x
        w.put("fuzz_lcm_robot_state_t", m.encode())


def robot_cmds(w: Writer) -> None:
    for mode in range(4):
        m = robot_cmd_t()
        m.utime = 2_300_000
        m.mission_id = 77
        m.robot_id = 1 + mode
        m.plan_utime = 2_000_000 if mode == 0 else -1
        m.plan_step = 0 if mode == 0 else -1
        m.mode = mode
        m.accel_mps2 = [[1.0, -0.5], [0.0, 0.0], [-5.0, 5.0], [0.0, 0.0]][mode]
        m.rejected_msgs = mode
        w.put("fuzz_lcm_robot_cmd_t", m.encode())


def events(w: Writer) -> None:
    for typ, a, b, tgt, at in ((0, 2, -1, 1, 1), (1, 0, -1, 2, 1), (2, 0, 1, -1, 0),
                               (2, 1, 2, -1, 1), (3, -1, -1, -1, 1), (4, -1, -1, -1, 1),
                               (5, -1, -1, -1, 1)):
        m = mission_event_t()
        m.utime = 5_000_000
        m.mission_id = 77
        m.step = 5
        m.type, m.agent_a, m.agent_b, m.target, m.at_sample = typ, a, b, tgt, at
        w.put("fuzz_lcm_mission_event_t", m.encode())


def summaries(w: Writer) -> None:
    for scn, method in (("env1_sparse", "armchair"), ("env2_grouped", "open-loop"),
                        ("x", "no-support"), ("", "")):
        m = mission_summary_t()
        m.utime = 14_000_000
        m.mission_id = 77
        m.seed = 3
        m.scenario, m.method = scn, method
        m.steps, m.end_status = 14, 1
        m.targets_total, m.targets_by_human, m.targets_by_robots = 4, 2, 1
        m.collisions_sample, m.collisions_strict, m.disconnections = 0, 1, 2
        m.redundant_visits, m.planner_fallbacks = 0, 3
        w.put("fuzz_lcm_mission_summary_t", m.encode())


AUTH_KEY = bytes(range(32))
AUTH_NOW_US = 1_800_000_000_000_000   # the fuzz target's clock


def auth_sign(channel: str, msg: bytes, sender: int, counter: int) -> bytes:
    """The trailer of core/auth.h appended to msg."""
    import hmac
    import struct
    header = b"ARMS" + bytes([1, sender, 0, 0]) + struct.pack(">Q", counter)
    tag = hmac.new(AUTH_KEY, channel.encode() + b"\0" + msg + header, "sha512").digest()[:32]
    return msg + header + tag


def auth_seeds(w: Writer) -> None:
    ps = plan_t()
    ps.n_robots, ps.horizon = 2, 1
    c = robot_cmd_t()
    c.robot_id = 1
    t = team_state_t()
    t.n_robots = 2
    r = robot_state_t()
    r.robot_id = 2
    msgs = [(0, "PLAN", ps.encode(), 2), (1, "ROBOT_CMD_1", c.encode(), 17),
            (2, "TEAM_STATE", t.encode(), 1), (3, "ROBOT_STATE_2", r.encode(), 1)]
    for k, chan, msg, sender in msgs:
        good = auth_sign(chan, msg, sender, AUTH_NOW_US - 1_000_000)
        w.put("fuzz_auth_verify", bytes([k]) + good)
        w.put("fuzz_auth_verify", bytes([k]) + msg)                                   # unsigned
        w.put("fuzz_auth_verify", bytes([k]) + auth_sign(chan, msg, 31, AUTH_NOW_US))  # sender
        w.put("fuzz_auth_verify", bytes([k]) + auth_sign(chan, msg, sender, 1))        # stale
        flipped = bytearray(good)
        flipped[-1] ^= 1
        w.put("fuzz_auth_verify", bytes([k]) + bytes(flipped))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--log", action="append", default=[], help="LCM log of a mission")
    ap.add_argument("--out", default=os.path.join(ROOT, "fuzz", "corpus"))
    a = ap.parse_args(argv)
    w = Writer(a.out)
    scenarios(w)
    tables(w)
    from_logs(w, a.log)
    robot_node_seeds(w, a.log)
    team_states(w)
    plans(w)
    robot_states(w)
    robot_cmds(w)
    events(w)
    summaries(w)
    auth_seeds(w)
    for t in sorted(w.counts):
        print(f"make_corpus: {t}: {w.counts[t]} new")
    return 0


if __name__ == "__main__":
    sys.exit(main())
