#!/usr/bin/env python3
"""Read an ARMCHAIR mission log (LCM event log) and recompute its metrics independently.

Library:
    contents = read_log(path)            # every mission in the log, skipped-event counts
    mission = load_mission(path)         # one mission (default: the last one with a summary)
    world = World.for_mission(mission)   # obstacles and sizes from the scenario file
    metrics = recompute_metrics(mission, world)
    rows = compare(metrics, mission.summary)

CLI:
    python scripts/mission_log.py LOG [--scenario FILE] [--mission ID] [--json] [--check]
                                      [--redundant-rule allocated|any-pass] [--key FILE]
                                      [--capture-rule allocated|any-pass]
prints the recomputed metrics beside the sim's MISSION_SUMMARY. Exit status: 0; with --check
1 when they differ on a complete log, 3 when they differ on a log that lost messages (a
TEAM_STATE, PLAN or ROBOT_STATE missing: reported); 2 on a bad log or usage.

The metrics are recomputed from the logged states only, following the rules of
docs/SYSTEM.md "Metrics" and DESIGN.md "Metrics" (not the sim's code):
  - collisions (robot-robot, robot-human, robot-obstacle, robot-wall), once per pair per
    step interval: at the sampling instants from TEAM_STATE (collisions_sample) and at any
    instant, the ROBOT_STATE substeps included (collisions_strict);
  - disconnections: sampling instants at which the graph of all agents under the octagon
    links (radius comm_radius_m) is not connected;
  - targets captured by the human (a collect: the human stays on the target's cell and the
    target leaves the world) and by robots (a robot centre in the target's closed cell at
    a sampling instant), and redundant visits: the human collecting on a target a robot
    captured; a robot on a target that another agent captured while the plan it tracks
    allocates that target to it (rule "allocated", the default; "any-pass" counts any
    robot centre in the cell). A robot captures only a target that the plan it tracks
    allocates to it (capture rule "allocated", the sim's default; "any-pass": any robot
    centre in the cell, as armchair-sim --capture-rule any-pass). The tracked plan over
    step k (captures and visits scored at instant k+1)
    is, from the log's order, the first PLAN(k) logged before the ROBOT_STATEs of step k
    (lockstep: the sim waits for it), else the latest PLAN logged before TEAM_STATE(k)
    (real time: the sim takes the latest plan it has when it publishes TEAM_STATE(k)).
    The human's actions are not logged: a stay on a cell from which no move can
    be blocked is a collect; where a blocked move was possible (next to a wall or an
    obstacle) a stay on a captured target is ambiguous and settled by the sim's
    REDUNDANT_VISIT event, which is reported among the checks.
With --key FILE (the mission's key, docs/SECURITY.md; run_mission.sh passes mission.key) every
event is verified as the receivers verify it: the trailer's HMAC-SHA-512-256 (Python's hmac,
HMAC-SHA-512 truncated to 32 bytes), the channel's one sender, and a counter not seen before
from that sender; an event that fails is skipped and counted (skipped "auth_<reason>"), so
forged or replayed messages recorded in the log do not enter the metrics. Without a key the
trailer is ignored (LCM decoders stop at the end of their type): signed logs read as before.
Needs numpy, lcm and the generated Python types (build/lcmgen/python, `make lcmgen`); the
map comes from armchair_offline.scenario (torch-free). No PyTorch.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from collections import Counter, OrderedDict
from dataclasses import asdict, dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _p in (os.path.join(REPO, "build", "lcmgen", "python"), os.path.join(REPO, "offline")):
    if os.path.isdir(_p) and _p not in sys.path:
        sys.path.append(_p)

import lcm  # noqa: E402

try:  # noqa: E402
    from armchair import (mission_event_t, mission_summary_t, plan_t, robot_cmd_t,
                          robot_state_t, team_state_t)
except ImportError as _e:  # pragma: no cover - a build problem, said clearly
    raise SystemExit(f"mission_log: generated LCM types not found ({_e}); run `make lcmgen`")

GRID = 7
ARENA_M = 7.0
TOL = 1e-6  # m, docs/SYSTEM.md "Metrics"

CHAN_TEAM_STATE = "TEAM_STATE"
CHAN_PLAN = "PLAN"
CHAN_EVENT = "MISSION_EVENT"
CHAN_SUMMARY = "MISSION_SUMMARY"
CHAN_SELF_TEST = "LCM_SELF_TEST"
ROBOT_STATE_RE = re.compile(r"ROBOT_STATE_([1-9])")
ROBOT_CMD_RE = re.compile(r"ROBOT_CMD_([1-9])")

# mission_event_t.type
EV_TARGET_CAPTURED, EV_REDUNDANT_VISIT, EV_COLLISION, EV_DISCONNECTION, EV_END, \
    EV_PLANNER_FALLBACK = range(6)
EVENT_NAMES = ("target_captured", "redundant_visit", "collision", "disconnection", "end",
               "planner_fallback")
# plan_t.status values that count as planner fallbacks
FALLBACK_STATUSES = (2, 3, 4)
# collision partner codes (docs/SYSTEM.md "Agents and indices")
PARTNER_OBSTACLE = -1
PARTNER_WALL = -2
KINDS = ("robot-robot", "robot-human", "robot-obstacle", "robot-wall")

# Redundant-visit rules for robots (core/metrics.h arm_redundant_rule_t).
REDUNDANT_RULES = ("allocated", "any-pass")
AGENT_NONE = -1

# The fields of mission_summary_t that the reader recomputes, in print order.
SUMMARY_FIELDS = ("steps", "end_status", "targets_total", "targets_by_human",
                  "targets_by_robots", "collisions_sample", "collisions_strict",
                  "disconnections", "redundant_visits", "planner_fallbacks",
                  "plans_samples_only", "plans_unguaranteed")
# plan_t.guarantee values (core/team.h arm_plan_guarantee_t); plan_t.status DONE
GUARANTEE_NONE, GUARANTEE_SAMPLES, GUARANTEE_FIRST_STEP, GUARANTEE_PATHS, \
    GUARANTEE_CONTINUOUS = 0, 1, 2, 3, 4
STATUS_DONE = 5


# ------------------------------------------------------------------------------ reading


@dataclass
class Step:
    """Sampling instant k of a mission: its TEAM_STATE and the PLAN answering it."""

    k: int
    team: team_state_t
    plan: Optional[plan_t] = None
    seq: int = -1  # position of its TEAM_STATE in the log (event order)

    @property
    def utime(self) -> int:
        return self.team.utime

    @property
    def human_cell(self) -> Tuple[int, int]:
        return (self.team.human_c, self.team.human_r)

    @property
    def human_xy(self) -> Tuple[float, float]:
        return (self.team.human_x_m, self.team.human_y_m)

    def robot_x(self, i: int) -> Tuple[float, float, float, float]:
        """State [rx, vx, ry, vy] of robot index i (id i + 1)."""
        return tuple(self.team.robot_x[i])


@dataclass
class Mission:
    """Everything a log holds about one mission_id."""

    mission_id: int
    steps: List[Step] = field(default_factory=list)       # by k, gaps possible
    plans: List[plan_t] = field(default_factory=list)     # every PLAN, in log order
    plan_seqs: List[int] = field(default_factory=list)    # their positions in the log
    events: List[mission_event_t] = field(default_factory=list)
    summary: Optional[mission_summary_t] = None
    # (k, j) -> {robot_id: robot_state_t}: the ROBOT_STATE substeps
    substates: Dict[Tuple[int, int], Dict[int, robot_state_t]] = field(default_factory=dict)
    first_substate_seq: Dict[int, int] = field(default_factory=dict)  # k -> first ROBOT_STATE
    commands: Dict[int, int] = field(default_factory=dict)  # robot_id -> ROBOT_CMD count
    command_modes: Dict[int, Counter] = field(default_factory=dict)  # robot_id -> modes
    max_rejected: Dict[int, int] = field(default_factory=dict)  # robot_id -> rejected_msgs

    def step(self, k: int) -> Optional[Step]:
        for s in self.steps:
            if s.k == k:
                return s
        return None

    @property
    def n_robots(self) -> int:
        return self.steps[0].team.n_robots if self.steps else 0

    @property
    def n_targets(self) -> int:
        return self.steps[0].team.n_targets if self.steps else 0

    @property
    def targets(self) -> List[Tuple[int, int, int]]:
        """(type 0 A / 1 B, c, r) of every target, file order."""
        if not self.steps:
            return []
        t = self.steps[0].team
        return [(t.target_type[e], t.target_c[e], t.target_r[e]) for e in range(t.n_targets)]

    @property
    def last_step(self) -> Optional[Step]:
        return self.steps[-1] if self.steps else None

    def human_path(self) -> List[Tuple[float, float]]:
        return [s.human_xy for s in self.steps]

    def robot_path(self, i: int) -> List[Tuple[float, float]]:
        """Positions of robot index i at the sampling instants."""
        return [(s.team.robot_x[i][0], s.team.robot_x[i][2]) for s in self.steps]

    def robot_track(self, i: int) -> List[Tuple[int, float, float]]:
        """(utime, x, y) of robot index i at every logged instant (instants and substeps),
        in time order."""
        pts = {s.utime: (s.team.robot_x[i][0], s.team.robot_x[i][2]) for s in self.steps}
        for (_, _), by_id in self.substates.items():
            m = by_id.get(i + 1)
            if m is not None:
                pts.setdefault(m.utime, (m.x[0], m.x[2]))
        return [(t, x, y) for t, (x, y) in sorted(pts.items())]

    def tracked_plan(self, k: int) -> Optional[plan_t]:
        """The plan the robots track over step k, so the one whose allocation judges the
        visits scored at instant k+1 (as the sim has it, sim/step_loop.c): the first PLAN
        with step k logged before the first ROBOT_STATE of step k (before TEAM_STATE(k+1)
        when step k has none); else the latest PLAN logged before TEAM_STATE(k); None when
        neither is known (no plan yet, or TEAM_STATE(k) lost)."""
        seqs = self.plan_seqs if len(self.plan_seqs) == len(self.plans) else \
            list(range(len(self.plans)))
        bound = self.first_substate_seq.get(k)
        if bound is None:
            nxt = self.step(k + 1)
            bound = nxt.seq if nxt is not None and nxt.seq >= 0 else None
        for p, q in zip(self.plans, seqs):
            if p.step == k and (bound is None or q < bound):
                return p
        st = self.step(k)
        if st is None or st.seq < 0:
            return None
        best = None
        for p, q in zip(self.plans, seqs):
            if q < st.seq:
                best = p
        return best

    def plan_for(self, k: int) -> Optional[plan_t]:
        s = self.step(k)
        if s is not None and s.plan is not None:
            return s.plan
        for p in reversed(self.plans):
            if p.step == k:
                return p
        return None


@dataclass
class LogContents:
    missions: "OrderedDict[int, Mission]"
    skipped: Counter            # reason -> count: LCM_SELF_TEST, undecodable, unknown_channel
    undecodable_channels: Counter
    n_events: int


def _decode(cls, data):
    return cls.decode(data)


# ------------------------------------------------------------------------ authentication
# core/auth.h's trailer: "ARMS", version 1, sender, 0, 0, counter (u64 BE), tag (32 bytes)

AUTH_TRAILER_BYTES = 48
AUTH_HEADER_BYTES = 16
AUTH_SENDER_SIM, AUTH_SENDER_PLANNER, AUTH_SENDER_ROBOT0 = 1, 2, 16


def load_key(path: str) -> bytes:
    """The 32-byte key of a key file (64 hex digits, at most a newline; mode 0600 or 0400,
    as the C programs demand). ValueError naming the file and the problem."""
    st = os.stat(path)
    if st.st_mode & 0o077:
        raise ValueError(f"key file {path}: mode {st.st_mode & 0o7777:04o} lets group or "
                         f"others use it; it must be 0600 (chmod 600 {path})")
    with open(path, "rb") as f:
        text = f.read(256).decode("ascii", "replace").rstrip("\r\n")
    if len(text) != 64:
        raise ValueError(f"key file {path}: expected 64 hex digits (32 bytes) and at most a "
                         f"newline, got {len(text)} characters")
    try:
        return bytes.fromhex(text)
    except ValueError:
        raise ValueError(f"key file {path}: not hex digits") from None


def channel_sender(ch: str) -> int:
    """The one sender allowed on ch (core/auth.c arm_auth_channel_sender), -1 for none."""
    if ch in (CHAN_TEAM_STATE, CHAN_EVENT, CHAN_SUMMARY) or ROBOT_STATE_RE.fullmatch(ch):
        return AUTH_SENDER_SIM
    if ch == CHAN_PLAN:
        return AUTH_SENDER_PLANNER
    if ROBOT_CMD_RE.fullmatch(ch):
        return AUTH_SENDER_ROBOT0 + int(ch[-1])
    return -1


class LogVerifier:
    """Verifies the events of a log in order: MAC, sender, counters never seen before."""

    def __init__(self, key: bytes):
        self.key = key
        self.seen: Dict[int, set] = {}

    def verify(self, ch: str, data: bytes) -> Tuple[str, bytes]:
        """("ok", the encoded message) or (reason, b"")."""
        import hmac
        if len(data) < AUTH_TRAILER_BYTES:
            return "missing", b""
        body, tr = data[:-AUTH_TRAILER_BYTES], data[-AUTH_TRAILER_BYTES:]
        if tr[:4] != b"ARMS" or tr[4] != 1 or tr[6] or tr[7]:
            return "missing", b""
        sender = tr[5]
        if sender != channel_sender(ch):
            return "unknown_sender", b""
        tag = hmac.new(self.key, ch.encode() + b"\0" + body + tr[:AUTH_HEADER_BYTES],
                       "sha512").digest()[:32]
        if not hmac.compare_digest(tag, tr[AUTH_HEADER_BYTES:]):
            return "bad_mac", b""
        counter = int.from_bytes(tr[8:16], "big")
        seen = self.seen.setdefault(sender, set())
        if counter in seen:
            return "replayed", b""
        seen.add(counter)
        return "ok", body


def is_self_test(channel: str) -> bool:
    """LCM_SELF_TEST: LCM's untyped start-up probe (every udpm start publishes one) and the
    empty nudges of scripts/lcm_log_wait.sh; in the logs, never a message of a mission."""
    return channel == CHAN_SELF_TEST


def log_events(path: str, skipped: Optional[Counter] = None):
    """The events of the LCM log at path in log order, without the LCM_SELF_TEST ones
    (counted in skipped["LCM_SELF_TEST"] when skipped is given): every reader of a mission
    log in scripts/ and the suites goes through here (lcm-spy's LogDecode.java counts them
    apart itself)."""
    log = lcm.EventLog(path, "r")
    try:
        for ev in log:
            if is_self_test(ev.channel):
                if skipped is not None:
                    skipped[CHAN_SELF_TEST] += 1
                continue
            yield ev
    finally:
        log.close()


def read_log(path: str, key: Optional[bytes] = None) -> LogContents:
    """Decode every event of the log at path, grouped by mission_id (first appearance
    order). LCM_SELF_TEST events, events on unknown channels and events that do not decode
    are skipped and counted; with key, so are events that do not verify (auth_<reason>)."""
    verifier = LogVerifier(key) if key is not None else None
    missions: "OrderedDict[int, Mission]" = OrderedDict()
    skipped: Counter = Counter()
    bad_channels: Counter = Counter()
    n = 0

    def mission(mid: int) -> Mission:
        if mid not in missions:
            missions[mid] = Mission(mission_id=mid)
        return missions[mid]

    steps: Dict[int, Dict[int, Step]] = {}
    events = log_events(path, skipped)
    try:
        for ev in events:
            n += 1
            ch = ev.channel
            if verifier is not None and channel_sender(ch) >= 0:
                verdict, body = verifier.verify(ch, ev.data)
                if verdict != "ok":
                    skipped["auth_" + verdict] += 1
                    continue
                ev = lcm.Event(ev.eventnum, ev.timestamp, ev.channel, body)
            try:
                if ch == CHAN_TEAM_STATE:
                    m = _decode(team_state_t, ev.data)
                    by_k = steps.setdefault(m.mission_id, {})
                    old = by_k.get(m.step)
                    by_k[m.step] = Step(k=m.step, team=m, plan=old.plan if old else None,
                                        seq=n)
                    mission(m.mission_id)
                elif ch == CHAN_PLAN:
                    m = _decode(plan_t, ev.data)
                    mission(m.mission_id).plans.append(m)
                    mission(m.mission_id).plan_seqs.append(n)
                elif ch == CHAN_EVENT:
                    m = _decode(mission_event_t, ev.data)
                    mission(m.mission_id).events.append(m)
                elif ch == CHAN_SUMMARY:
                    m = _decode(mission_summary_t, ev.data)
                    mission(m.mission_id).summary = m
                elif ROBOT_STATE_RE.fullmatch(ch):
                    m = _decode(robot_state_t, ev.data)
                    if str(m.robot_id) != ch[-1]:
                        skipped["robot_state_wrong_channel"] += 1
                        continue
                    mi = mission(m.mission_id)
                    mi.substates.setdefault((m.step, m.substep), {})[m.robot_id] = m
                    mi.first_substate_seq.setdefault(m.step, n)
                elif ROBOT_CMD_RE.fullmatch(ch):
                    m = _decode(robot_cmd_t, ev.data)
                    mi = mission(m.mission_id)
                    rid = int(ch[-1])
                    mi.commands[rid] = mi.commands.get(rid, 0) + 1
                    mi.command_modes.setdefault(rid, Counter())[m.mode] += 1
                    mi.max_rejected[rid] = max(mi.max_rejected.get(rid, 0), m.rejected_msgs)
                else:
                    skipped["unknown_channel"] += 1
            except Exception:  # ValueError (fingerprint), struct.error (truncated), ...
                skipped["undecodable"] += 1
                bad_channels[ch] += 1
    finally:
        events.close()

    for mid, mi in missions.items():
        by_k = steps.get(mid, {})
        mi.steps = [by_k[k] for k in sorted(by_k)]
        for p in mi.plans:  # the last plan received for a step answers it
            if p.step in by_k:
                by_k[p.step].plan = p
    return LogContents(missions=missions, skipped=skipped, undecodable_channels=bad_channels,
                       n_events=n + skipped[CHAN_SELF_TEST])


def load_mission(path: str, mission_id: Optional[int] = None,
                 key: Optional[bytes] = None) -> Mission:
    """One mission of the log: mission_id, else the last one with a summary, else the last
    one with team states (with key: from the events that verify). ValueError when there is
    none."""
    contents = read_log(path, key)
    ms = contents.missions
    if mission_id is not None:
        if mission_id not in ms:
            raise ValueError(f"{path}: no mission {mission_id} (has {list(ms)})")
        mi = ms[mission_id]
    else:
        cands = [m for m in ms.values() if m.summary is not None and m.steps] or \
                [m for m in ms.values() if m.steps]
        if not cands:
            raise ValueError(f"{path}: no TEAM_STATE in the log")
        mi = cands[-1]
    mi.skipped = contents.skipped  # type: ignore[attr-defined]
    return mi


# ------------------------------------------------------------------------------ the world


@dataclass
class World:
    """What the metrics need beyond the log: the map and the sizes (scenario file)."""

    obstacles: List[Tuple[int, int]]
    terminal: Tuple[int, int]
    robot_size_m: float = 0.5
    human_size_x_m: float = 0.41
    human_size_y_m: float = 0.29
    comm_radius_m: float = 4.0
    substeps: int = 10
    sample_period_s: float = 1.0
    source: str = "defaults"
    scenario: object = None

    @classmethod
    def default(cls) -> "World":
        """DESIGN.md's fixed layout and the default parameters."""
        return cls(obstacles=[(2, 1), (2, 2), (4, 4), (4, 5)], terminal=(6, 6))

    @classmethod
    def from_scenario_file(cls, path: str) -> "World":
        from armchair_offline import scenario as scnmod
        scn = scnmod.load(path)
        p = scn.params
        obs = [(c, r) for r in range(GRID) for c in range(GRID) if scn.obstacle[r][c]]
        return cls(obstacles=obs, terminal=tuple(scn.terminal), robot_size_m=p.robot_size_m,
                   human_size_x_m=p.human_size_x_m, human_size_y_m=p.human_size_y_m,
                   comm_radius_m=p.comm_radius_m, substeps=p.substeps,
                   sample_period_s=p.sample_period_s, source=path, scenario=scn)

    @classmethod
    def for_mission(cls, mission: Mission, scenario_path: Optional[str] = None) -> "World":
        """The scenario given, else the one the summary names (a path, or a name looked up
        in scenarios/), else the defaults."""
        path = scenario_path or find_scenario(mission.summary.scenario if mission.summary
                                              else "")
        return cls.from_scenario_file(path) if path else cls.default()

    def is_obstacle(self, c: int, r: int) -> bool:
        return (c, r) in self.obstacles

    def move_can_be_blocked(self, c: int, r: int) -> bool:
        """True when some move from (c, r) hits the wall or an obstacle."""
        for dc, dr in ((0, 1), (0, -1), (-1, 0), (1, 0)):
            cc, rr = c + dc, r + dr
            if not (0 <= cc < GRID and 0 <= rr < GRID) or self.is_obstacle(cc, rr):
                return True
        return False


def find_scenario(name: str) -> Optional[str]:
    """Path of the scenario called name: name itself when it is a file, else
    scenarios/<name>.scn, else a scenarios/*.scn whose `name =` is name."""
    if not name:
        return None
    if os.path.isfile(name):
        return name
    sdir = os.path.join(REPO, "scenarios")
    cand = os.path.join(sdir, name + ".scn")
    if os.path.isfile(cand):
        return cand
    if os.path.isdir(sdir):
        for f in sorted(os.listdir(sdir)):
            if f.endswith(".scn"):
                try:
                    with open(os.path.join(sdir, f)) as fh:
                        for line in fh:
                            mm = re.match(r"\s*name\s*=\s*(\S+)", line)
                            if mm and mm.group(1) == name:
                                return os.path.join(sdir, f)
                except OSError:
                    pass
    return None


# ------------------------------------------------------------------------------ geometry


def boxes_overlap(ax, ay, aw, ah, bx, by, bw, bh, tol=TOL) -> bool:
    """Interiors of two axis-aligned boxes (centre, full width/height) overlap by more than
    tol along both axes."""
    wx = (aw + bw) / 2.0
    wy = (ah + bh) / 2.0
    return abs(ax - bx) < wx - tol and abs(ay - by) < wy - tol


_OCT_NORMALS = [(math.cos(math.radians(22.5 + 45 * k)), math.sin(math.radians(22.5 + 45 * k)))
                for k in range(8)]


def in_octagon(dx: float, dy: float, radius: float, tol=TOL) -> bool:
    """(dx, dy) in the regular octagon inscribed in the circle of radius `radius` with
    vertices at k*45 deg (closed, grown by tol)."""
    d = radius * math.cos(math.radians(22.5))
    return all(nx * dx + ny * dy <= d + tol for nx, ny in _OCT_NORMALS)


def connected(points: Sequence[Tuple[float, float]], radius: float) -> bool:
    n = len(points)
    if n <= 1:
        return True
    seen = {0}
    todo = [0]
    while todo:
        a = todo.pop()
        for b in range(n):
            if b not in seen and in_octagon(points[b][0] - points[a][0],
                                            points[b][1] - points[a][1], radius):
                seen.add(b)
                todo.append(b)
    return len(seen) == n


def in_cell(x: float, y: float, c: int, r: int, tol=TOL) -> bool:
    """(x, y) in the closed cell [c, c+1] x [r, r+1] grown by tol."""
    return c - tol <= x <= c + 1 + tol and r - tol <= y <= r + 1 + tol


# ------------------------------------------------------------------------------ metrics


@dataclass
class Metrics:
    steps: int = 0
    end_status: int = 0
    targets_total: int = 0
    targets_by_human: int = 0
    targets_by_robots: int = 0
    collisions_sample: int = 0
    collisions_strict: int = 0
    disconnections: int = 0
    redundant_visits: int = 0
    planner_fallbacks: int = 0
    plans_samples_only: int = 0    # steps whose plan is safe at the sampling instants only
    plans_unguaranteed: int = 0    # steps whose plan (not DONE) promises no collision freedom
    collisions_by_kind: Dict[str, Dict[str, int]] = field(default_factory=dict)
    # details
    collisions: List[dict] = field(default_factory=list)   # interval, kind, a, b, at_sample
    disconnected_instants: List[int] = field(default_factory=list)
    captures: List[dict] = field(default_factory=list)     # target, agent, instant
    redundant: List[dict] = field(default_factory=list)    # target, agent, instant
    checks: List[str] = field(default_factory=list)        # inconsistencies, gaps, notes
    # what the log lacks (lost messages): the metrics near a gap are best effort
    missing_instants: List[int] = field(default_factory=list)
    missing_plans: List[int] = field(default_factory=list)
    missing_substates: int = 0

    @property
    def complete(self) -> bool:
        return not (self.missing_instants or self.missing_plans or self.missing_substates)

    def summary_values(self) -> Dict[str, int]:
        return {f: getattr(self, f) for f in SUMMARY_FIELDS}


def _collisions_at(robots: Sequence[Tuple[float, float]], human: Tuple[float, float],
                   world: World) -> List[Tuple[str, int, int]]:
    """Colliding pairs (kind, a, b) at one instant; robots are centre positions."""
    s = world.robot_size_m
    n = len(robots)
    out = []
    for i in range(n):
        xi, yi = robots[i]
        for j in range(i + 1, n):
            if boxes_overlap(xi, yi, s, s, robots[j][0], robots[j][1], s, s):
                out.append(("robot-robot", i, j))
        if boxes_overlap(xi, yi, s, s, human[0], human[1], world.human_size_x_m,
                         world.human_size_y_m):
            out.append(("robot-human", i, n))
        if any(boxes_overlap(xi, yi, s, s, c + 0.5, r + 0.5, 1.0, 1.0)
               for c, r in world.obstacles):
            out.append(("robot-obstacle", i, PARTNER_OBSTACLE))
        lo, hi = s / 2.0, ARENA_M - s / 2.0
        if xi < lo - TOL or xi > hi + TOL or yi < lo - TOL or yi > hi + TOL:
            out.append(("robot-wall", i, PARTNER_WALL))
    return out


def _cell_centre(c: int, r: int) -> Tuple[float, float]:
    return (c + 0.5, r + 0.5)


def plan_allocation(p: Optional[plan_t]) -> List[int]:
    """target_agent of plan p for its n_targets targets ([] without a plan)."""
    if p is None:
        return []
    n = max(0, min(p.n_targets, len(p.target_agent)))
    return [int(a) for a in p.target_agent[:n]]


def recompute_metrics(mission: Mission, world: Optional[World] = None,
                      redundant_rule: str = "allocated",
                      capture_rule: str = "allocated") -> Metrics:
    """The metrics of docs/SYSTEM.md "Metrics" from the logged states (see module doc).
    redundant_rule: "allocated" (the sim's default) or "any-pass" (the old rule);
    capture_rule the same for robot captures (core/metrics.h arm_capture_rule_t)."""
    if redundant_rule not in REDUNDANT_RULES:
        raise ValueError(f"redundant_rule must be one of {REDUNDANT_RULES}")
    if capture_rule not in REDUNDANT_RULES:
        raise ValueError(f"capture_rule must be one of {REDUNDANT_RULES}")
    world = world or World.default()
    m = Metrics(collisions_by_kind={k: {"sample": 0, "strict": 0} for k in KINDS})
    steps = mission.steps
    if not steps:
        m.checks.append("no TEAM_STATE in the mission")
        return m
    ks = [s.k for s in steps]
    m.missing_instants = sorted(set(range(0, ks[-1] + 1)) - set(ks))
    if m.missing_instants:
        m.checks.append(f"TEAM_STATE missing for instants {m.missing_instants}: collisions, "
                        f"disconnections and captures there are unknown")
    n = mission.n_robots
    S = world.substeps
    human_agent = n
    last = steps[-1]
    m.steps = last.k
    m.end_status = last.team.status

    # ---- collisions, per step interval (instant 0 its own interval) ------------------
    for idx, st in enumerate(steps):
        robots_now = [(st.team.robot_x[i][0], st.team.robot_x[i][2]) for i in range(n)]
        at_sample = set(_collisions_at(robots_now, st.human_xy, world))
        strict = set(at_sample)
        if idx > 0 and n > 0 and steps[idx - 1].k == st.k - 1:
            prev = steps[idx - 1]
            k = prev.k
            c0 = _cell_centre(*prev.human_cell)
            c1 = _cell_centre(*st.human_cell)
            missing = 0
            for j in range(1, S):
                by_id = mission.substates.get((k, j), {})
                if len(by_id) < n:
                    missing += n - len(by_id)
                if not by_id:
                    continue
                f = j / S
                h = (c0[0] + f * (c1[0] - c0[0]), c0[1] + f * (c1[1] - c0[1]))
                # Robots without a logged substate are left out of this substep.
                ids = sorted(by_id)
                pts = [(by_id[r].x[0], by_id[r].x[2]) for r in ids]
                for kind, a, b in _collisions_at(pts, h, world):
                    a_i = ids[a] - 1
                    b_i = ids[b] - 1 if kind == "robot-robot" else (
                        human_agent if kind == "robot-human" else b)
                    strict.add((kind, a_i, b_i))
            if missing:
                m.missing_substates += missing
                m.checks.append(f"interval {k}->{st.k}: {missing} ROBOT_STATE substeps "
                                f"missing (strict collisions may be undercounted)")
        for kind, a, b in sorted(strict, key=lambda t: (t[1], t[2], t[0])):
            hit = (kind, a, b) in at_sample
            m.collisions.append({"interval_end": st.k, "kind": kind, "a": a, "b": b,
                                 "at_sample": hit})
            m.collisions_strict += 1
            m.collisions_by_kind[kind]["strict"] += 1
            if hit:
                m.collisions_sample += 1
                m.collisions_by_kind[kind]["sample"] += 1

    # ---- targets and redundant visits ----------------------------------------------------
    targets = mission.targets
    captured_by: Dict[int, int] = {}       # target -> agent
    redundant_seen = set()                 # (agent, target)
    ev_redundant = {(e.agent_a, e.target) for e in mission.events
                    if e.type == EV_REDUNDANT_VISIT}

    def add_redundant(agent, e, k, note=None, plan_step=None):
        if (agent, e) in redundant_seen:
            return
        redundant_seen.add((agent, e))
        r = {"target": e, "agent": agent, "instant": k}
        if plan_step is not None:
            r["plan_step"] = plan_step
        m.redundant.append(r)
        if note:
            m.checks.append(note)

    for idx, st in enumerate(steps):
        t = st.team
        # 2. the human's collect (only after a step, on a stay)
        gap = idx > 0 and steps[idx - 1].k != st.k - 1
        if gap:
            # The previous instant is lost: what left the world meanwhile did so as
            # TEAM_STATE says (noted in the checks).
            for e in range(len(targets)):
                if e not in captured_by and t.target_remaining[e] == 0:
                    captured_by[e] = t.target_captured_by[e]
                    m.captures.append({"target": e, "agent": captured_by[e], "instant": st.k})
                    m.checks.append(f"instant {st.k}: capture of target {e} by agent "
                                    f"{captured_by[e]} taken from TEAM_STATE (instant "
                                    f"{st.k - 1} missing)")
        elif idx > 0 and steps[idx - 1].human_cell == st.human_cell:
            hc, hr = st.human_cell
            for e, (_, tc, tr) in enumerate(targets):
                if (tc, tr) != (hc, hr):
                    continue
                if e not in captured_by:
                    if t.target_remaining[e] == 0:
                        captured_by[e] = human_agent
                        m.captures.append({"target": e, "agent": human_agent, "instant": st.k})
                elif captured_by[e] != human_agent:
                    if not world.move_can_be_blocked(hc, hr):
                        add_redundant(human_agent, e, st.k)
                    elif (human_agent, e) in ev_redundant and (human_agent, e) not in \
                            redundant_seen:
                        add_redundant(human_agent, e, st.k,
                                      f"instant {st.k}: human stayed on captured target {e} "
                                      f"next to a wall/obstacle (collect or blocked move): "
                                      f"taken as collect from the sim's event")
        # the plan tracked over the step that ends here (that of step k-1): it judges
        # captures (capture rule "allocated") and redundant visits
        tracked = mission.tracked_plan(st.k - 1) if st.k > 0 and n > 0 else None
        alloc = plan_allocation(tracked)
        # 3. robot captures (lowest robot index; by default only the allocated robot)
        for e, (_, tc, tr) in enumerate(targets):
            if e in captured_by:
                continue
            for i in range(n):
                if capture_rule == "allocated" and not (e < len(alloc) and alloc[e] == i):
                    continue
                if in_cell(t.robot_x[i][0], t.robot_x[i][2], tc, tr):
                    captured_by[e] = i
                    m.captures.append({"target": e, "agent": i, "instant": st.k})
                    break
        # 4. redundant visits of robots: on a target another agent captured, while the plan
        # tracked over the step that ends here (that of step k-1) allocates it to the robot
        for i in range(n):
            for e, agent in captured_by.items():
                _, tc, tr = targets[e]
                if agent == i or not in_cell(t.robot_x[i][0], t.robot_x[i][2], tc, tr):
                    continue
                if redundant_rule == "any-pass":
                    add_redundant(i, e, st.k)
                elif e < len(alloc) and alloc[e] == i:
                    add_redundant(i, e, st.k, plan_step=tracked.step)
        # consistency with the sim's own view of the targets
        for e in range(len(targets)):
            mine = e not in captured_by
            theirs = bool(t.target_remaining[e])
            if mine != theirs:
                m.checks.append(f"instant {st.k}: target {e} is "
                                f"{'remaining' if mine else 'captured'} by the log's states "
                                f"but {'remaining' if theirs else 'captured'} in TEAM_STATE")
            elif not mine and t.target_captured_by[e] != captured_by[e]:
                m.checks.append(f"instant {st.k}: target {e} captured by agent "
                                f"{captured_by[e]} by the states, by {t.target_captured_by[e]} "
                                f"in TEAM_STATE")

        # 5. disconnection
        pts = [(t.robot_x[i][0], t.robot_x[i][2]) for i in range(n)] + [st.human_xy]
        if not connected(pts, world.comm_radius_m):
            m.disconnected_instants.append(st.k)

    m.targets_by_human = sum(1 for a in captured_by.values() if a == human_agent)
    m.targets_by_robots = sum(1 for a in captured_by.values() if a != human_agent)
    m.targets_total = m.targets_by_human + m.targets_by_robots
    m.redundant_visits = len(m.redundant)
    m.disconnections = len(m.disconnected_instants)

    # ---- planner fallbacks: one per step whose (last) plan is a fallback ------------------
    m.planner_fallbacks = sum(1 for s in steps if s.plan is not None and
                              s.plan.status in FALLBACK_STATUSES)
    # ---- what the plans promise between the instants (plan_t.guarantee), same rule -------
    m.plans_samples_only = sum(1 for s in steps if s.plan is not None and
                               s.plan.guarantee == GUARANTEE_SAMPLES)
    m.plans_unguaranteed = sum(1 for s in steps if s.plan is not None and
                               s.plan.guarantee == GUARANTEE_NONE and
                               s.plan.status != STATUS_DONE)
    if n > 0:
        no_plan = [s.k for s in steps if s.plan is None and s.team.status == 0]
        if no_plan and len(no_plan) < len(steps) - 1:
            m.missing_plans = no_plan
            m.checks.append(f"no PLAN logged for steps {no_plan}")
    return m


def compare(metrics: Metrics, summary: Optional[mission_summary_t]) -> List[dict]:
    """Rows {name, recomputed, sim, match} for SUMMARY_FIELDS (sim None without summary)."""
    rows = []
    for f in SUMMARY_FIELDS:
        mine = getattr(metrics, f)
        theirs = getattr(summary, f) if summary is not None else None
        rows.append({"name": f, "recomputed": mine, "sim": theirs,
                     "match": theirs is not None and mine == theirs})
    return rows


def event_counts(mission: Mission) -> Dict[str, int]:
    c = Counter(EVENT_NAMES[e.type] if 0 <= e.type < len(EVENT_NAMES) else f"type{e.type}"
                for e in mission.events)
    return dict(c)


# ------------------------------------------------------------------------------ CLI


def report(mission: Mission, metrics: Metrics, world: World) -> dict:
    s = mission.summary
    return {
        "mission_id": mission.mission_id,
        "scenario": s.scenario if s else None,
        "method": s.method if s else None,
        "seed": s.seed if s else None,
        "world": world.source,
        "n_robots": mission.n_robots,
        "n_targets": mission.n_targets,
        "team_states": len(mission.steps),
        "plans": len(mission.plans),
        "robot_state_substeps": sum(len(v) for v in mission.substates.values()),
        "commands": {str(k): v for k, v in sorted(mission.commands.items())},
        "firmware_rejected_msgs": {str(k): v for k, v in sorted(mission.max_rejected.items())},
        "skipped": dict(getattr(mission, "skipped", {})),
        "events": event_counts(mission),
        "complete": metrics.complete,
        "comparison": compare(metrics, s),
        "recomputed": asdict(metrics),
    }


def main(argv=None) -> int:
    ap = arm_cli.ArgumentParser(
        description="Recompute an ARMCHAIR mission's metrics from its LCM log and print "
                    "them beside the sim's MISSION_SUMMARY.")
    ap.add_argument("log", help="LCM event log (lcm-logger output)")
    ap.add_argument("--scenario", help="scenario file (default: the one the summary names)")
    ap.add_argument("--mission", type=int, help="mission_id (default: the last complete one)")
    ap.add_argument("--json", action="store_true", help="print a JSON report")
    ap.add_argument("--redundant-rule", choices=REDUNDANT_RULES, default="allocated",
                    help="robot redundant visits: only on a target the tracked plan "
                         "allocates to the robot (allocated, the sim's default) or any "
                         "robot centre in the cell (any-pass, the old rule)")
    ap.add_argument("--key", help="the mission's key file (mission.key): verify every event, "
                                  "skip and count those that do not verify")
    ap.add_argument("--capture-rule", choices=REDUNDANT_RULES, default="allocated",
                    help="robot captures: only of a target the tracked plan allocates to "
                         "the robot (allocated, the sim's default) or any robot centre in "
                         "the cell (any-pass, armchair-sim --capture-rule any-pass)")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when a recomputed metric differs from the summary (or "
                         "there is no summary), 3 when it does on a log that lost messages")
    a = ap.parse_args(argv)
    try:
        key = load_key(a.key) if a.key else None
        mission = load_mission(a.log, a.mission, key)
        world = World.for_mission(mission, a.scenario)
    except (OSError, ValueError) as e:
        print(f"mission_log: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # scenario errors, bad log files
        print(f"mission_log: {a.log}: {e}", file=sys.stderr)
        return 2
    metrics = recompute_metrics(mission, world, a.redundant_rule, a.capture_rule)
    rep = report(mission, metrics, world)
    rep["redundant_rule"] = a.redundant_rule
    rep["capture_rule"] = a.capture_rule
    if a.json:
        print(json.dumps(rep, indent=1, sort_keys=False))
    else:
        s = mission.summary
        head = (f"mission {mission.mission_id}" +
                (f": {s.scenario} / {s.method} / seed {s.seed}" if s else " (no summary)"))
        print(head)
        print(f"  world: {world.source}; {len(mission.steps)} team states, "
              f"{len(mission.plans)} plans, {rep['robot_state_substeps']} robot states, "
              f"skipped {rep['skipped'] or 'nothing'}")
        if not metrics.complete:
            print(f"  LOG INCOMPLETE (messages lost): instants {metrics.missing_instants}, "
                  f"plans {metrics.missing_plans}, {metrics.missing_substates} robot states; "
                  f"recomputed values near the gaps are best effort")
        print(f"  {'metric':<20} {'recomputed':>10} {'sim':>10}")
        for r in rep["comparison"]:
            sim = "-" if r["sim"] is None else str(r["sim"])
            mark = "" if r["match"] else ("   <-- differs" if r["sim"] is not None else "")
            print(f"  {r['name']:<20} {r['recomputed']:>10} {sim:>10}{mark}")
        kinds = ", ".join(f"{k} {v['sample']}/{v['strict']}"
                          for k, v in metrics.collisions_by_kind.items() if v["strict"])
        if kinds:
            print(f"  collisions by kind (sample/strict): {kinds}")
        if metrics.disconnected_instants:
            print(f"  disconnected at instants {metrics.disconnected_instants}")
        for c in metrics.checks:
            print(f"  check: {c}")
    if a.check and not all(r["match"] for r in rep["comparison"]):
        return 1 if metrics.complete else 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
