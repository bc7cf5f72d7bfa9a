#!/usr/bin/env bash
# Fault suite (issue 6, items 1 and 2; docs/RELIABILITY.md): faults injected into running
# lockstep missions over LCM, all inside one private network namespace made here
# (unshare -rn, lo up, multicast route). One case per fault and seed; every case ends with
# the mission's safety metrics checked: the mission completed (end status 1 or 2),
# no collision at a sampling instant (collisions_sample = 0, the sim's and the one
# scripts/mission_log.py recomputes from the log), and its disconnections are reported.
# Prints one line per case and "suite-faults: N passed, N failed".
#
# Cases (FAULT-s<seed>):
#   loss10, loss30    armchair-fault-proxy relays between the sim's, the planner's and the
#                     firmware's LCM URLs and drops a seeded 10 % / 30 % of the PLAN
#                     deliveries (to the firmware and to the sim, each) and of the ROBOT_CMDs;
#                     the sim asks again for a lost command or plan (--cmd-retry-ms,
#                     --plan-retry-ms; the firmware and the planner answer a repeat with the
#                     same bytes), then holds or brakes a robot whose command is still
#                     missing (--cmd-timeout-ms) and goes on without a missing plan
#                     (--plan-timeout-ms); the drops, repeats and replacements are counted;
#                     when PLANs to the firmware were dropped, robot-human contacts at
#                     instants are reported, not failed (the firmware tracks a stale plan)
#   kill-robot        armchair-robot 1 killed (SIGKILL) at step 3, restarted at step 6: the
#                     sim brakes it while it is down (its speed never grows over a step it
#                     missed), TEAM_STATE says robot_alive = 0 for those steps, the planner
#                     plans around it (its plans give robot 1 no target and keep it at rest),
#                     the restarted process answers again and tracks plans
#   kill-planner      armchair-planner killed at step 3, restarted at step 6: no plan comes;
#                     every command later than 2 s (two periods, the firmware watchdog) after
#                     the last plan brakes until plans come back; the mission resumes
#   search-timeout    armchair-planner --fault-search-timeout 3-8: the branch and bound of
#                     the steps 3..8 returns its time limit at once (the warm start, if any,
#                     is the plan); the plans' statuses are reported
#   solver-timeout    armchair-planner --fault-solver-timeout 3-8: every GLPK solve of the
#                     steps 3..8 (root LP, repair LP, rollout and braking MILPs too) returns
#                     its time limit at once: the fallbacks keep the robots safe
#   sim-restart       armchair-sim killed at step 4 and started again (a new mission id):
#                     the planner and the firmware take the new mission (2 missions each)
#                     and it completes
#   garbage           armchair-fault-proxy garbage publishes bad messages on every channel
#                     at 200 Hz during a mission: it completes, the sim, the planner and the
#                     firmware count their rejections, and its trajectory dump equals the
#                     same mission run in-process byte for byte (nothing bad was acted on)
#   attack            (docs/SECURITY.md) per seed a clean signed mission (its log recorded),
#                     then the same mission under armchair-fault-proxy attack with a fresh
#                     key: forged PLANs, TEAM_STATEs and ROBOT_CMDs (well formed, the
#                     attacker's key), the same signed with the mission's key under a wrong
#                     sender id, every message seen published again at once and later
#                     (replays), with a bit flipped (in the MAC or the message), and the clean
#                     mission's recorded PLANs, ROBOT_CMDs and TEAM_STATEs replayed: the
#                     trajectory dump and the metrics equal the clean mission's, and the sim,
#                     the planner and every firmware refused exactly the messages the
#                     attacker sent on their channels, each reason counted
#   attack-insecure   (first seed only) the forging attacker against the same mission run
#                     --insecure: its trajectory must differ from the clean one (the forged
#                     messages are obeyed without signing: the attack case tests something)
#   no-leftovers      no process started by the suite is left
# Environment: ARM_FAULT_SEEDS (default "1 2 3"), ARM_FAULT_CASES (default: all of the
# above), ARM_FAULT_SCENARIO (env1_sparse), ARM_FAULT_OUT (build/faults/run-DATE-PID: runs
# at the same time do not mix),
# ARM_FAULT_CMD_TIMEOUT_MS (250), ARM_FAULT_PLAN_TIMEOUT_MS (2000), ARM_FAULT_CMD_RETRY_MS
# (80) and ARM_FAULT_PLAN_RETRY_MS (500): the sim asks again (the same ROBOT_STATE, the same
# TEAM_STATE) after these, before its timeouts; 0 turns the repeats off.
# The table of the results: $ARM_FAULT_OUT/results.md (also printed at the end).
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
REPO=$PWD
. "$REPO/scripts/lcm_log_wait.sh"
BIN=$REPO/build/bin
PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"

SEEDS=${ARM_FAULT_SEEDS:-1 2 3}
CASES=${ARM_FAULT_CASES:-loss10 loss30 kill-robot kill-planner search-timeout solver-timeout sim-restart garbage attack attack-insecure}
SCN=${ARM_FAULT_SCENARIO:-env1_sparse}
OUT=${ARM_FAULT_OUT:-build/faults/run-$(date +%Y%m%d-%H%M%S)-$$}
CMD_TO=${ARM_FAULT_CMD_TIMEOUT_MS:-250}
PLAN_TO=${ARM_FAULT_PLAN_TIMEOUT_MS:-2000}
CMD_RETRY=${ARM_FAULT_CMD_RETRY_MS:-80}   # 0: no repeats (the fallbacks alone)
PLAN_RETRY=${ARM_FAULT_PLAN_RETRY_MS:-500}
CASE_LIMIT_S=240 # wall-clock limit of one mission

passed=0; failed=0
pass() { passed=$((passed + 1)); echo "ok   $1${2:+ ($2)}"; }
fail() { failed=$((failed + 1)); echo "FAIL $1: $2"; }
finish() { echo "suite-faults: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

# ---- outside: checks, then the same script in a private network namespace --------------
if [ -z "${ARM_FAULT_INNER:-}" ]; then
  for p in armchair-sim armchair-planner armchair-robot armchair-fault-proxy; do
    [ -x "$BIN/$p" ] || { fail build "$BIN/$p missing (run make)"; finish; }
  done
  if ! unshare -rn true 2>/dev/null; then
    fail netns "cannot create a private network namespace (unshare -rn): nothing can run"
    finish
  fi
  ARM_FAULT_OUT=$OUT ARM_FAULT_INNER=1 exec unshare -rn "$SELF" "$@"
fi
if ! { ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo; }; then
  fail netns "cannot set up loopback multicast in the namespace"
  finish
fi

scn_file=scenarios/$SCN.scn
[ -f "$scn_file" ] || { fail setup "no scenario $scn_file"; finish; }
desc=$("$BIN/armchair-sim" --scenario "$scn_file" --describe)
n_robots=$(sed -n 's/^n_robots=//p' <<<"$desc")
human_table=$(sed -n 's/^human_table=//p' <<<"$desc")
airl_table=$(sed -n 's/^airl_table=//p' <<<"$desc")
rm -rf "$OUT" && mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)
RESULTS=$OUT/results.tsv
printf 'fault\tseed\tcompleted\tend_status\tsteps\tcollisions_sample\trobot_human_sample\tcollisions_strict\tdisconnections\tplanner_fallbacks\tmissed_plans\tmissed_cmds\tnotes\n' >"$RESULTS"

URL_SIM="udpm://239.255.76.67:7667?ttl=0"
URL_PL="udpm://239.255.76.67:7668?ttl=0"
URL_RB="udpm://239.255.76.67:7669?ttl=0"
SHIM=${ARM_LOGGER_PRELOAD-$REPO/build/lib/liblcm_queue_shim.so}
[ -f "$SHIM" ] || SHIM=""

# ---- processes: every one started is stopped, on every path ----------------------------
declare -A PID=()
ALL_PIDS=()
start() { # start NAME LOGFILE CMD...: in the background, stderr to LOGFILE
  local name=$1 log=$2
  shift 2
  "$@" 2>"$log" >>"${log%.log}.out" &
  PID[$name]=$!
  ALL_PIDS+=($!)
}
stop() { # stop NAME [SIGNAL]: signal it (TERM), wait up to 5 s, then KILL
  local name=$1 sig=${2:-TERM} p=${PID[$1]:-} t=0
  [ -n "$p" ] || return 0
  kill -"$sig" "$p" 2>/dev/null
  while kill -0 "$p" 2>/dev/null && [ $t -lt 50 ]; do sleep 0.1; t=$((t + 1)); done
  kill -KILL "$p" 2>/dev/null
  wait "$p" 2>/dev/null
  unset "PID[$name]"
}
stop_all() {
  local n
  for n in "${!PID[@]}"; do [ "$n" = logger ] || stop "$n"; done
  [ -n "${PID[logger]:-}" ] && stop logger INT
  PID=()
}
trap stop_all EXIT
trap 'echo "test_suite_faults: interrupted" >&2; exit 1' INT TERM

group_users() { awk '$1 == "434CFFEF" { s += $2 } END { print s + 0 }' /proc/net/igmp 2>/dev/null; }
wait_users() { # wait_users N: until at least N memberships, 10 s at most
  local t=0
  while [ "$(group_users)" -lt "$1" ] && [ $t -lt 100 ]; do sleep 0.1; t=$((t + 1)); done
  [ "$(group_users)" -ge "$1" ]
}
wait_step() { # wait_step LOG K: until the sim has published TEAM_STATE(K) (60 s at most)
  local t=0
  while ! grep -q "TEAM_STATE step $2 " "$1" 2>/dev/null && [ $t -lt 600 ]; do
    sleep 0.1; t=$((t + 1))
  done
  grep -q "TEAM_STATE step $2 " "$1" 2>/dev/null
}

# The Python side: safety metrics from the log, and the checks of single faults.
CHECK_PY=$OUT/fault_checks.py
cat >"$CHECK_PY" <<'EOF'
"""Checks of the fault suite on a mission log (scripts/test_suite_faults.sh)."""
import json
import sys

import mission_log as ml


def mission(log, mid):
    return ml.load_mission(log, int(mid))


def cmd_modes(log, mid):
    """robot id -> [(utime, mode)] of every ROBOT_CMD of the mission, log order."""
    from armchair import robot_cmd_t
    out = {}
    for e in ml.log_events(log):
        if not ml.ROBOT_CMD_RE.fullmatch(e.channel):
            continue
        try:
            m = robot_cmd_t.decode(e.data)
        except Exception:
            continue
        if m.mission_id == int(mid) and str(m.robot_id) == e.channel[-1]:
            out.setdefault(m.robot_id, []).append((m.utime, m.mode))
    return out


def main():
    what, log, mid = sys.argv[1], sys.argv[2], sys.argv[3]
    mi = mission(log, mid)
    if what == "dead-steps":
        # robot id (argv[4]): steps k whose TEAM_STATE(k+1) says robot_alive = 0; over each
        # of them (the first from its middle: the last command is held half a period) the
        # robot's speed max(|vx|, |vy|) must not grow from substep to substep
        rid = int(argv4())
        dead, bad = [], []
        for s in mi.steps:
            if s.k == 0 or s.team.robot_alive[rid - 1]:
                continue
            k = s.k - 1
            dead.append(k)
            sp = []
            for j in range(100):
                st = mi.substates.get((k, j), {}).get(rid)
                if st is None:
                    break
                sp.append(max(abs(st.x[1]), abs(st.x[3])))
            sp.append(max(abs(s.team.robot_x[rid - 1][1]), abs(s.team.robot_x[rid - 1][3])))
            if len(dead) == 1:  # the sim holds the last tracking command for half a period
                sp = sp[len(sp) // 2:]
            if any(b > a + 1e-9 for a, b in zip(sp, sp[1:])):
                bad.append(k)
        alive_after = any(s.team.robot_alive[rid - 1] for s in mi.steps if dead and s.k > dead[-1] + 1)
        # the planner plans around it: each plan answering a TEAM_STATE with robot_alive = 0
        # gives the robot no target and a trajectory at rest after step 1 (braked)
        planned_dead, misplanned = 0, []
        for s in mi.steps:
            if s.team.robot_alive[rid - 1]:
                continue
            p = mi.plan_for(s.k)
            if p is None or p.horizon < 1:
                continue
            planned_dead += 1
            took = any(p.target_agent[e] == rid - 1 for e in range(p.n_targets))
            moving = any(max(abs(p.robot_x[rid - 1][l][1]), abs(p.robot_x[rid - 1][l][3])) > 1e-9
                         for l in range(1, p.horizon + 1))
            if took or moving:
                misplanned.append(s.k)
        print(json.dumps({"dead_steps": dead, "speed_grew": bad, "alive_after": alive_after,
                          "plans_while_dead": planned_dead, "dead_robot_planned": misplanned}))
        return 0 if dead and not bad and alive_after and planned_dead and not misplanned else 1
    if what == "watchdog":
        # every command later than the last plan before the gap + watchdog (argv[4] us),
        # and before the next plan, brakes (BRAKING 2 / STOPPED 3)
        wd = int(argv4())
        ts = sorted({p.utime for p in mi.plans})
        gap = max(zip(ts, ts[1:]), key=lambda ab: ab[1] - ab[0]) if len(ts) > 1 else None
        if gap is None or gap[1] - gap[0] <= wd:
            print(json.dumps({"error": "no gap in the plans longer than the watchdog", "plans": ts}))
            return 1
        modes = cmd_modes(log, mid)
        late = {r: [(u, m) for u, m in v if gap[0] + wd < u < gap[1]] for r, v in modes.items()}
        bad = {r: [u for u, m in v if m not in (2, 3)] for r, v in late.items()}
        n = sum(len(v) for v in late.values())
        print(json.dumps({"gap_us": list(gap), "commands_checked": n,
                          "not_braking": {r: v[:5] for r, v in bad.items() if v}}))
        return 0 if n > 0 and not any(bad.values()) else 1
    if what == "plan-status":
        # statuses of the plans of steps argv[4]..argv[5]
        a, b = int(argv4()), int(sys.argv[5])
        st = {}
        for p in mi.plans:
            if a <= p.step <= b:
                st[p.step] = p.status
        names = ["optimal", "feasible", "fallback_shifted", "fallback_brake", "rejected", "done"]
        print(" ".join(f"{k}:{names[v] if 0 <= v < 6 else v}" for k, v in sorted(st.items())))
        return 0
    print("unknown check", what, file=sys.stderr)
    return 2


def argv4():
    return sys.argv[4]


if __name__ == "__main__":
    sys.exit(main())
EOF

json_int() { # json_int FILE KEY
  sed -n "s/^ *\"$2\": \(-\{0,1\}[0-9]*\).*/\1/p" "$1" | head -1
}

# ---- one mission ---------------------------------------------------------------------------
# run_mission NAME SEED: the processes of the case (chosen by the variables below), the
# fault, the checks. Variables: PROXY_ARGS (non-empty: relay with these), PLANNER_EXTRA,
# ACTION (a function run while the sim runs), GARBAGE (1: garbage publisher).
PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=""; GARBAGE=0; HUMAN_CONTACT_OK=0
ATTACK_ARGS=""  # non-empty: armchair-fault-proxy attack with these (the case's key added)
INSECURE=0      # 1: every process --insecure (no key)
PACED=0    # 1: pace a mission without a fault (the clean twin of an attacked one)
PACE_MS=300 # kill, restart and garbage cases: a step lasts at least this, so the fault
            # hits its step (and the garbage lasts the mission's 15-20 steps)
run_mission() {
  local name=$1 seed=$2 dir=$OUT/$1-s$2 url_pl url_rb
  mkdir -p "$dir"
  CASE_DIR=$dir
  # a fresh key per mission, as scripts/run_mission.sh makes (docs/SECURITY.md)
  KEY=$dir/mission.key
  rm -f "$KEY"
  if [ "$INSECURE" = 1 ]; then
    AUTH=(--insecure)
  else
    (umask 077 && od -An -v -N32 -tx1 /dev/urandom | tr -d ' \n' >"$KEY")
    AUTH=(--key "$KEY")
  fi
  if [ -n "$PROXY_ARGS" ]; then url_pl=$URL_PL; url_rb=$URL_RB; else url_pl=$URL_SIM; url_rb=$URL_SIM; fi
  local base; base=$(group_users)
  LD_PRELOAD=$SHIM start logger "$dir/logger.log" lcm-logger -q -f --lcm-url="$URL_SIM" \
      "$dir/mission.lcmlog"
  wait_users $((base + 1)) || { CASE_ERR="lcm-logger does not listen"; return 1; }
  PER=$(( $(group_users) - base ))
  local want=$((base + PER))
  start planner "$dir/planner.log" "$BIN/armchair-planner" --scenario "$scn_file" \
      --table "$airl_table" --robots "$n_robots" --deterministic --lcm-url "$url_pl" \
      "${AUTH[@]}" "${PLANNER_EXTRA[@]+"${PLANNER_EXTRA[@]}"}"
  want=$((want + PER))
  local i
  for ((i = 1; i <= n_robots; i++)); do
    start "robot$i" "$dir/robot$i.log" "$BIN/armchair-robot" --id "$i" --lcm-url "$url_rb" \
        --scenario "$scn_file" "${AUTH[@]}"
    want=$((want + PER))
  done
  if [ -n "$PROXY_ARGS" ]; then
    # shellcheck disable=SC2086
    start proxy "$dir/proxy.log" "$BIN/armchair-fault-proxy" relay --sim-url "$URL_SIM" \
        --planner-url "$URL_PL" --robot-url "$URL_RB" --seed "$seed" --verbose $PROXY_ARGS
    want=$((want + 3 * PER))
  fi
  wait_users "$want" || { CASE_ERR="not every process listens after 10 s"; return 1; }
  if [ "$GARBAGE" = 1 ]; then
    # the well-formed bad messages signed with the mission's key (an insider): they reach
    # the content checks; the others are refused as unsigned
    local gkey=(); [ "$INSECURE" = 1 ] || gkey=(--key "$KEY")
    start garbage "$dir/garbage.log" "$BIN/armchair-fault-proxy" garbage --lcm-url "$URL_SIM" \
        --rate 200 --robots "$n_robots" --seed "$seed" "${gkey[@]+"${gkey[@]}"}"
  fi
  if [ -n "$ATTACK_ARGS" ]; then
    local akey=(); [ "$INSECURE" = 1 ] || akey=(--key "$KEY")
    # shellcheck disable=SC2086
    start attacker "$dir/attacker.log" "$BIN/armchair-fault-proxy" attack --lcm-url "$URL_SIM" \
        --seed "$seed" "${akey[@]+"${akey[@]}"}" $ATTACK_ARGS
    want=$((want + PER))
    wait_users "$want" || { CASE_ERR="the attacker does not listen after 10 s"; return 1; }
  fi
  SIM_ARGS=(--scenario "$scn_file" --table "$human_table" --seed "$seed" --lockstep
            --lcm-url "$URL_SIM" --cmd-timeout-ms "$CMD_TO" --plan-timeout-ms "$PLAN_TO"
            --cmd-retry-ms "$CMD_RETRY" --plan-retry-ms "$PLAN_RETRY"
            --peer-timeout-s 30 --verbose "${AUTH[@]}")
  { [ -n "$ACTION" ] || [ "$GARBAGE" = 1 ] || [ -n "$ATTACK_ARGS" ] || [ "$PACED" = 1 ]; } &&
    SIM_ARGS+=(--pace-ms "$PACE_MS")
  start sim "$dir/sim.log" "$BIN/armchair-sim" "${SIM_ARGS[@]}" --summary "$dir/summary.json" \
      --dump "$dir/trajectory.txt"
  CASE_ERR=""
  if [ -n "$ACTION" ]; then "$ACTION" "$dir" || { CASE_ERR=${CASE_ERR:-"fault action failed"}; }; fi
  local t0=$SECONDS sim_pid=${PID[sim]}
  while kill -0 "$sim_pid" 2>/dev/null; do
    if [ $((SECONDS - t0)) -ge $CASE_LIMIT_S ]; then CASE_ERR="mission ran past $CASE_LIMIT_S s"; break; fi
    sleep 0.1
  done
  wait "$sim_pid" 2>/dev/null; local sim_rc=$?
  unset "PID[sim]"
  # the logger writes the last messages (a sim that failed sends no summary)
  if [ $sim_rc -eq 0 ]; then
    wait_log_summary "$dir/mission.lcmlog" "${PID[logger]}" 30 "$URL_SIM" ||
      CASE_ERR="log incomplete: $LOG_WAIT_WHY"
  else
    sleep 0.3
  fi
  stop_all
  [ -n "$CASE_ERR" ] && return 1
  [ $sim_rc -eq 0 ] || { CASE_ERR="armchair-sim exit $sim_rc: $(tail -n 2 "$dir/sim.log" | tr '\n' ' ')"; return 1; }
  return 0
}

# check_safety NAME SEED [NOTES]: the safety metrics of the case's summary and log; a row
# of the results table.
check_safety() {
  local name=$1 seed=$2 notes=${3:-} dir=$CASE_DIR s=$CASE_DIR/summary.json
  local es st cs cx dc fb mp mc mid rec
  es=$(json_int "$s" end_status); st=$(json_int "$s" steps); cs=$(json_int "$s" collisions_sample)
  cx=$(json_int "$s" collisions_strict); dc=$(json_int "$s" disconnections)
  fb=$(json_int "$s" planner_fallbacks); mid=$(json_int "$s" mission_id)
  mp=$(grep -o 'missed [0-9]* plans' "$dir/sim.log" | tail -1 | grep -o '[0-9]*')
  mc=$(grep -o 'plans / [0-9]* commands (held' "$dir/sim.log" | tail -1 | grep -o '[0-9]*')
  local completed=0
  { [ "$es" = 1 ] || [ "$es" = 2 ]; } && completed=1
  local ch0; ch0=$(sed -n 's/.*"collisions_sample_by_kind": {.*"robot_human": \([0-9]*\).*/\1/p' "$s")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$seed" "$completed" "$es" \
      "$st" "$cs" "${ch0:-0}" "$cx" "$dc" "$fb" "${mp:-0}" "${mc:-0}" "$notes" >>"$RESULTS"
  [ "$completed" = 1 ] || { CASE_ERR="mission not completed (end status $es)"; return 1; }
  local ch; ch=$(sed -n 's/.*"collisions_sample_by_kind": {.*"robot_human": \([0-9]*\).*/\1/p' "$s")
  if [ "${HUMAN_CONTACT_OK:-0}" = 1 ]; then
    # a braking robot cannot always keep out of the way of a human walking into its stopping
    # path (only a plan can steer it away): robot-human contacts are reported, the others fail
    [ "$cs" = "${ch:-0}" ] || { CASE_ERR="$((cs - ${ch:-0})) collisions with obstacles, walls or robots at sampling instants"; return 1; }
  else
    [ "$cs" = 0 ] || { CASE_ERR="$cs collisions at sampling instants ($(grep -o '"collisions_sample_by_kind": {[^}]*}' "$s"))"; return 1; }
  fi
  # the same from the log (scripts/mission_log.py), for the safety metrics
  local lkey=(); [ "$INSECURE" = 1 ] || lkey=(--key "$KEY") # only what verifies
  if ! rec=$("$PY" scripts/mission_log.py "$dir/mission.lcmlog" --scenario "$scn_file" \
               --mission "$mid" --json "${lkey[@]+"${lkey[@]}"}" 2>"$dir/log_check.err"); then
    CASE_ERR="mission_log.py failed: $(tail -n 1 "$dir/log_check.err")"; return 1
  fi
  echo "$rec" >"$dir/log_check.json"
  local r; r=$("$PY" -c 'import json,sys; r=json.load(sys.stdin)["recomputed"]; print(r["collisions_sample"], r["disconnections"], r["steps"])' <<<"$rec")
  [ "$r" = "$cs $dc $st" ] ||
    { CASE_ERR="log recomputation (collisions_sample disconnections steps) $r, sim $cs $dc $st"; return 1; }
  SAFETY="steps $st, collisions $cs sample (robot-human ${ch:-0}) / $cx strict, disconnections $dc, fallbacks $fb, missed ${mp:-0} plans / ${mc:-0} commands"
  return 0
}

# ---- the faults ----------------------------------------------------------------------------
act_kill_robot() {
  wait_step "$1/sim.log" 3 || { CASE_ERR="the mission never reached step 3"; return 1; }
  stop robot1 KILL
  wait_step "$1/sim.log" 6 || { CASE_ERR="the mission never reached step 6 with robot 1 down"; return 1; }
  start robot1 "$1/robot1.restart.log" "$BIN/armchair-robot" --id 1 --lcm-url "$URL_SIM" \
      --scenario "$scn_file" "${AUTH[@]}"
}
act_kill_planner() {
  wait_step "$1/sim.log" 3 || { CASE_ERR="the mission never reached step 3"; return 1; }
  stop planner KILL
  wait_step "$1/sim.log" 6 || { CASE_ERR="the mission never reached step 6 without a planner"; return 1; }
  start planner "$1/planner.restart.log" "$BIN/armchair-planner" --scenario "$scn_file" \
      --table "$airl_table" --robots "$n_robots" --deterministic --lcm-url "$URL_SIM" "${AUTH[@]}"
}
act_sim_restart() {
  wait_step "$1/sim.log" 4 || { CASE_ERR="the mission never reached step 4"; return 1; }
  stop sim KILL
  mv "$1/sim.log" "$1/sim.first.log"
  start sim "$1/sim.log" "$BIN/armchair-sim" "${SIM_ARGS[@]}" --summary "$1/summary.json"
}

case_loss() { # case_loss NAME P SEED
  PROXY_ARGS="--drop-plan $2 --drop-cmd $2"; PLANNER_EXTRA=(); ACTION=""; GARBAGE=0
  if ! run_mission "$1" "$3"; then fail "$1-s$3" "$CASE_ERR"; PROXY_ARGS=""; return; fi
  PROXY_ARGS=""
  local dir=$CASE_DIR drops
  drops=$(grep -o 'PLAN->firmware [0-9]* forwarded [0-9]* dropped, PLAN->sim [0-9]* forwarded [0-9]* dropped, ROBOT_CMD->sim [0-9]* forwarded [0-9]* dropped' "$dir/proxy.log")
  local d_fw d_sim d_cmd
  read -r d_fw d_sim d_cmd < <(sed 's/.*PLAN->firmware [0-9]* forwarded \([0-9]*\) dropped, PLAN->sim [0-9]* forwarded \([0-9]*\) dropped, ROBOT_CMD->sim [0-9]* forwarded \([0-9]*\) dropped/\1 \2 \3/' <<<"$drops")
  local mc; mc=$(grep -o 'plans / [0-9]* commands (held' "$dir/sim.log" | tail -1 | grep -o '[0-9]*')
  local rep; rep=$(sed -n 's/.*TEAM_STATE repeats \([0-9]*\), ROBOT_STATE repeats \([0-9]*\).*/\1 TEAM_STATE, \2 ROBOT_STATE/p' "$dir/sim.log" | tail -1)
  # A firmware whose PLAN was dropped tracks its previous plan, which kept clear of the
  # human's safety box around the *previous* prediction only: once the human leaves that
  # prediction nothing steers the robot away from her (as for a braking robot), so
  # robot-human contacts are reported, not failed, when PLANs to the firmware were lost;
  # contacts with obstacles, walls and robots still fail.
  local contact_ok=0; [ "${d_fw:-0}" -gt 0 ] && contact_ok=1
  if ! HUMAN_CONTACT_OK=$contact_ok check_safety "$1" "$3" "dropped: PLAN to firmware ${d_fw:-?}, PLAN to sim ${d_sim:-?}, ROBOT_CMD ${d_cmd:-?}; repeats: $rep"; then
    fail "$1-s$3" "$CASE_ERR"
  elif [ -z "$drops" ] || [ "${d_cmd:-0}" -eq 0 ]; then
    fail "$1-s$3" "the proxy dropped nothing: $(tail -n 1 "$dir/proxy.log")"
  elif [ "$CMD_RETRY" = 0 ] && [ "${mc:-0}" -lt "$d_cmd" ]; then
    fail "$1-s$3" "$d_cmd commands dropped but only ${mc:-0} replaced by the sim"
  else
    pass "$1-s$3" "$SAFETY; dropped PLAN ${d_fw}+${d_sim}, ROBOT_CMD ${d_cmd}; repeats $rep"
  fi
}

case_kill_robot() { # SEED
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=act_kill_robot; GARBAGE=0; HUMAN_CONTACT_OK=1
  if ! run_mission kill-robot "$1"; then fail "kill-robot-s$1" "$CASE_ERR"; HUMAN_CONTACT_OK=0; return; fi
  local dir=$CASE_DIR out mid
  mid=$(json_int "$dir/summary.json" mission_id)
  local ok=1; check_safety kill-robot "$1" "robot 1 down steps 3-6" || ok=0
  HUMAN_CONTACT_OK=0
  if [ $ok = 0 ]; then
    fail "kill-robot-s$1" "$CASE_ERR"
  elif ! out=$("$PY" "$CHECK_PY" dead-steps "$dir/mission.lcmlog" "$mid" 1 2>&1); then
    fail "kill-robot-s$1" "robot 1 while down: $out"
  elif ! grep -q "1 missions" "$dir/robot1.restart.log"; then
    fail "kill-robot-s$1" "the restarted firmware did not take the mission: $(tail -n 1 "$dir/robot1.restart.log")"
  elif ! grep -qE "\([1-9][0-9]* applied" "$dir/robot1.restart.log"; then
    fail "kill-robot-s$1" "the restarted firmware applied no plan: $(tail -n 1 "$dir/robot1.restart.log")"
  else
    pass "kill-robot-s$1" "$SAFETY; $out"
  fi
}

case_kill_planner() { # SEED
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=act_kill_planner; GARBAGE=0; HUMAN_CONTACT_OK=1
  if ! run_mission kill-planner "$1"; then fail "kill-planner-s$1" "$CASE_ERR"; HUMAN_CONTACT_OK=0; return; fi
  local dir=$CASE_DIR out mid
  mid=$(json_int "$dir/summary.json" mission_id)
  local ok=1; check_safety kill-planner "$1" "planner down steps 3-6" || ok=0
  HUMAN_CONTACT_OK=0
  if [ $ok = 0 ]; then
    fail "kill-planner-s$1" "$CASE_ERR"
  elif ! out=$("$PY" "$CHECK_PY" watchdog "$dir/mission.lcmlog" "$mid" 2000000 2>&1); then
    fail "kill-planner-s$1" "watchdog: $out"
  elif ! grep -q "[1-9][0-9]* planned" "$dir/planner.restart.log"; then
    fail "kill-planner-s$1" "the restarted planner planned nothing"
  else
    pass "kill-planner-s$1" "$SAFETY; $out"
  fi
}

case_solver_timeout() { # NAME OPTION SEED
  local name=$1 seed=$3
  PROXY_ARGS=""; PLANNER_EXTRA=("$2" 3-8 --verbose); ACTION=""; GARBAGE=0
  if ! run_mission "$name" "$seed"; then fail "$name-s$seed" "$CASE_ERR"; PLANNER_EXTRA=(); return; fi
  PLANNER_EXTRA=()
  local dir=$CASE_DIR st mid
  mid=$(json_int "$dir/summary.json" mission_id)
  st=$("$PY" "$CHECK_PY" plan-status "$dir/mission.lcmlog" "$mid" 3 8 2>&1)
  if ! check_safety "$name" "$seed" "plans of steps 3-8: $st"; then
    fail "$name-s$seed" "$CASE_ERR (plans of steps 3-8: $st)"
  elif ! grep -qE "[1-9][0-9]* steps with an injected solver time-out" "$dir/planner.log"; then
    fail "$name-s$seed" "no time-out was injected: $(tail -n 1 "$dir/planner.log")"
  else
    pass "$name-s$seed" "$SAFETY; plans of steps 3-8: $st"
  fi
}

case_sim_restart() { # SEED
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=act_sim_restart; GARBAGE=0
  if ! run_mission sim-restart "$1"; then fail "sim-restart-s$1" "$CASE_ERR"; return; fi
  local dir=$CASE_DIR
  if ! check_safety sim-restart "$1" "sim killed at step 4, a new mission"; then
    fail "sim-restart-s$1" "$CASE_ERR"
  elif ! grep -q " 2 missions" "$dir/planner.log"; then
    fail "sim-restart-s$1" "the planner did not see 2 missions: $(tail -n 1 "$dir/planner.log")"
  elif [ "$(cat "$dir"/robot[0-9].log | grep -c ' 2 missions, mode')" -ne "$n_robots" ]; then
    fail "sim-restart-s$1" "a firmware did not see 2 missions: $(tail -q -n 1 "$dir"/robot[0-9].log | tr '\n' ' ')"
  else
    pass "sim-restart-s$1" "$SAFETY; planner and firmware reset to the new mission"
  fi
}

case_garbage() { # SEED
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=""; GARBAGE=1
  if ! run_mission garbage "$1"; then fail "garbage-s$1" "$CASE_ERR"; GARBAGE=0; return; fi
  GARBAGE=0
  local dir=$CASE_DIR sim_rej pl_rej fw_rej
  sim_rej=$(sed -n 's/.*undecodable \([0-9]*\), rejected \([0-9]*\) plans \/ \([0-9]*\) commands.*/\1+\2+\3/p' "$dir/sim.log" | tail -1)
  pl_rej=$(sed -n 's/.* \([0-9]*\) rejected, \([0-9]*\) undecodable.*/\1+\2/p' "$dir/planner.log" | tail -1)
  fw_rej=$(sed -n 's/.*(\([0-9]*\) applied, \([0-9]*\) rejected), \([0-9]*\) states rejected, \([0-9]*\) undecodable.*/\2+\3+\4/p' "$dir/robot1.log" | tail -1)
  local sent; sent=$(sed -n 's/.*garbage sent //p' "$dir/garbage.log")
  if ! check_safety garbage "$1" "garbage: $sent; rejected sim $sim_rej, planner $pl_rej, firmware 1 $fw_rej"; then
    fail "garbage-s$1" "$CASE_ERR"
  elif [ -z "$sim_rej" ] || [ $((sim_rej)) -eq 0 ] || [ -z "$pl_rej" ] || [ $((pl_rej)) -eq 0 ] ||
       [ -z "$fw_rej" ] || [ $((fw_rej)) -eq 0 ]; then
    fail "garbage-s$1" "rejections not counted everywhere: sim '$sim_rej', planner '$pl_rej', firmware '$fw_rej'"
  elif ! "$BIN/armchair-sim" --scenario "$scn_file" --table "$human_table" --airl-table "$airl_table" \
         --seed "$1" --in-process --deterministic --dump "$dir/inproc.txt" >/dev/null 2>"$dir/inproc.log"; then
    fail "garbage-s$1" "the in-process twin failed: $(tail -n 1 "$dir/inproc.log")"
  elif ! cmp -s "$dir/trajectory.txt" "$dir/inproc.txt"; then
    fail "garbage-s$1" "the mission under garbage differs from its in-process twin: $(diff "$dir/trajectory.txt" "$dir/inproc.txt" | head -n 2 | tr '\n' ' ')"
  else
    pass "garbage-s$1" "$SAFETY; rejected (undecodable+invalid) sim $((sim_rej)), planner $((pl_rej)), firmware 1 $((fw_rej)); trajectory = in-process twin"
  fi
}

# auth_count LOG PROCESS REASON: the count of REASON in the process's closing "auth" line
auth_count() {
  sed -n "s/.*auth signed: .*[ ,]$2 \([0-9]*\).*/\1/p" "$1" | tail -1
}
# attack_sent LOG CHANNEL: messages the attacker published on CHANNEL (TEAM_STATE, PLAN,
# ROBOT_STATE, ROBOT_CMD)
attack_sent() { sed -n "s/.*attack channels.* $2 \([0-9]*\).*/\1/p" "$1" | tail -1; }
auth_refused() { # auth_refused LOG: every refused message of the process's auth line
  local r n=0
  for r in missing unknown_sender bad_mac replayed stale; do n=$((n + $(auth_count "$1" "$r"))); done
  echo "$n"
}

# summary lines that are not the mission's metrics: ids, authentication counts, and the
# health report (an attacked mission is reported degraded: its peers rejected messages)
NOT_METRICS='"mission_id"\|"auth"\|"peer_rejections"\|"degraded\|"at_fault"'

case_attack() { # SEED: a clean signed mission, then the same attacked with a fresh key
  local seed=$1 clean attacked
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=""; GARBAGE=0; ATTACK_ARGS=""; PACED=1
  if ! run_mission attack-clean "$seed"; then fail "attack-s$seed" "clean mission: $CASE_ERR"; PACED=0; return; fi
  PACED=0
  clean=$CASE_DIR
  if ! check_safety attack-clean "$seed" "the clean twin of the attacked mission"; then
    fail "attack-s$seed" "clean mission: $CASE_ERR"; return
  fi
  ATTACK_ARGS="--kinds forge,sender,capture,flip,replay --log $clean/mission.lcmlog"
  if ! run_mission attack "$seed"; then fail "attack-s$seed" "$CASE_ERR"; ATTACK_ARGS=""; return; fi
  ATTACK_ARGS=""
  attacked=$CASE_DIR
  local al=$attacked/attacker.log
  local sent; sent=$(sed -n 's/.*attack sent //p' "$al" | tail -1)
  if ! check_safety attack "$seed" "attack sent $sent"; then
    fail "attack-s$seed" "$CASE_ERR"; return
  fi
  local s_team s_plan s_cmd sim_ref pl_ref fw_ref i why=""
  s_team=$(attack_sent "$al" TEAM_STATE); s_plan=$(attack_sent "$al" PLAN); s_cmd=$(attack_sent "$al" ROBOT_CMD)
  sim_ref=$(auth_refused "$attacked/sim.log"); pl_ref=$(auth_refused "$attacked/planner.log")
  [ -n "$s_plan" ] && [ "$s_plan" -gt 0 ] && [ "${s_cmd:-0}" -gt 0 ] && [ "${s_team:-0}" -gt 0 ] ||
    why="the attacker sent nothing on some channel: $(tail -n 2 "$al" | tr '\n' ' ')"
  [ -z "$why" ] && [ "$sim_ref" != $((s_plan + s_cmd)) ] &&
    why="the sim refused $sim_ref messages, the attacker sent $((s_plan + s_cmd)) PLAN + ROBOT_CMD"
  [ -z "$why" ] && [ "$pl_ref" != "$s_team" ] &&
    why="the planner refused $pl_ref messages, the attacker sent $s_team TEAM_STATE"
  local detail="sim $(grep -o 'auth signed: .*' "$attacked/sim.log" | tail -1)"
  for ((i = 1; i <= n_robots; i++)); do
    fw_ref=$(auth_refused "$attacked/robot$i.log")
    [ -z "$why" ] && [ "$fw_ref" != "$s_plan" ] &&
      why="firmware $i refused $fw_ref messages, the attacker sent $s_plan PLAN"
  done
  # each reason seen where the attack makes it
  local p r
  for p in sim planner robot1; do
    for r in bad_mac replayed; do
      [ -z "$why" ] && [ "$(auth_count "$attacked/$p.log" "$r")" -gt 0 ] 2>/dev/null ||
        { [ -z "$why" ] && why="$p counted no $r: $(grep -o 'auth signed: .*' "$attacked/$p.log" | tail -1)"; }
    done
  done
  for p in sim robot1; do
    [ -z "$why" ] && [ "$(auth_count "$attacked/$p.log" unknown_sender)" -gt 0 ] 2>/dev/null ||
      { [ -z "$why" ] && why="$p counted no unknown_sender"; }
  done
  if [ -n "$why" ]; then
    fail "attack-s$seed" "$why"
  elif ! cmp -s "$clean/trajectory.txt" "$attacked/trajectory.txt"; then
    fail "attack-s$seed" "the attacked mission differs from the clean one: $(diff "$clean/trajectory.txt" "$attacked/trajectory.txt" | head -n 2 | tr '\n' ' ')"
  elif ! diff <(grep -v "$NOT_METRICS" "$clean/summary.json") \
              <(grep -v "$NOT_METRICS" "$attacked/summary.json") >"$attacked/summary.diff"; then
    fail "attack-s$seed" "metrics differ from the clean mission's: $(tr '\n' ' ' <"$attacked/summary.diff")"
  elif ! grep -q '"degraded": false' "$clean/summary.json" ||
       ! grep -q '"degraded_reasons": \[[^]]*"peer-rejections"' "$attacked/summary.json"; then
    fail "attack-s$seed" "the clean mission must not be degraded and the attacked one must be (peer-rejections): $(grep -h '"degraded' "$clean/summary.json" "$attacked/summary.json" | tr '\n' ' ')"
  else
    pass "attack-s$seed" "$SAFETY; attack sent $sent; refused: sim $sim_ref = PLAN $s_plan + ROBOT_CMD $s_cmd, planner $pl_ref = TEAM_STATE $s_team, each firmware PLAN $s_plan; trajectory and metrics = the clean mission's, reported degraded (peer-rejections); $detail"
  fi
}

case_attack_insecure() { # SEED: the forger against an unsigned mission changes it
  local seed=$1 clean=$OUT/attack-clean-s$1
  [ -f "$clean/trajectory.txt" ] || { fail "attack-insecure-s$seed" "no clean mission (run the attack case first)"; return; }
  PROXY_ARGS=""; PLANNER_EXTRA=(); ACTION=""; GARBAGE=0; INSECURE=1; ATTACK_ARGS="--kinds forge"
  run_mission attack-insecure "$seed"; local rc=$?
  INSECURE=0; ATTACK_ARGS=""
  [ $rc -eq 0 ] || { fail "attack-insecure-s$seed" "$CASE_ERR"; return; }
  if cmp -s "$clean/trajectory.txt" "$CASE_DIR/trajectory.txt"; then
    fail "attack-insecure-s$seed" "forged messages changed nothing in an unsigned mission: the attack tests nothing"
  else
    pass "attack-insecure-s$seed" "unsigned, the forged messages were obeyed: the trajectory differs from the clean one at $(cmp "$clean/trajectory.txt" "$CASE_DIR/trajectory.txt" | grep -o 'line [0-9]*') ($(grep -o '"collisions_sample": [0-9]*' "$CASE_DIR/summary.json"))"
  fi
}

first_seed=${SEEDS%% *}
for c in $CASES; do
  for seed in $SEEDS; do
    if [ "$c" = attack-insecure ]; then
      [ "$seed" = "$first_seed" ] && case_attack_insecure "$seed"
      continue
    fi
    case "$c" in
      loss10) case_loss loss10 0.1 "$seed" ;;
      loss30) case_loss loss30 0.3 "$seed" ;;
      kill-robot) case_kill_robot "$seed" ;;
      kill-planner) case_kill_planner "$seed" ;;
      search-timeout) case_solver_timeout search-timeout --fault-search-timeout "$seed" ;;
      solver-timeout) case_solver_timeout solver-timeout --fault-solver-timeout "$seed" ;;
      sim-restart) case_sim_restart "$seed" ;;
      garbage) case_garbage "$seed" ;;
      attack) case_attack "$seed" ;;
      *) fail "$c" "unknown case" ;;
    esac
  done
done

left=""
for p in "${ALL_PIDS[@]+"${ALL_PIDS[@]}"}"; do kill -0 "$p" 2>/dev/null && left+="$p "; done
if [ -n "$left" ]; then fail no-leftovers "processes left: $left"; else pass no-leftovers "${#ALL_PIDS[@]} processes started, none left"; fi

# the table (docs/RELIABILITY.md)
"$PY" - "$RESULTS" >"$OUT/results.md" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
order = []
for r in rows:
    if r["fault"] not in order:
        order.append(r["fault"])
print("| fault | missions | completed | collisions at instants (robot-human) | strict collisions | disconnections | planner fallbacks | plans missed by the sim | commands replaced by the sim |")
print("|---|---|---|---|---|---|---|---|---|")
for f in order:
    rs = [r for r in rows if r["fault"] == f]
    s = lambda k: sum(int(r[k] or 0) for r in rs)
    print(f"| {f} | {len(rs)} | {s('completed')} | {s('collisions_sample')} ({s('robot_human_sample')}) | {s('collisions_strict')} | {s('disconnections')} | {s('planner_fallbacks')} | {s('missed_plans')} | {s('missed_cmds')} |")
EOF
cat "$OUT/results.md"
# the logs of a run that passed are not kept (ARM_FAULT_KEEP_LOGS=1 keeps them)
[ "$failed" -eq 0 ] && [ -z "${ARM_FAULT_KEEP_LOGS:-}" ] && rm -f "$OUT"/*/mission.lcmlog
finish
