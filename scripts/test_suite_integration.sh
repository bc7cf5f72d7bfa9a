#!/usr/bin/env bash
# Integration suite: real processes over LCM, each run in its own private network namespace.
# Prints one line per case and a final "suite-integration: N passed, N failed".
#
# Cases (docs/SYSTEM.md "Tests"):
#   mission-<method>      one multi-process mission (scripts/run_mission.sh) per method; the
#                         sim's metrics equal those scripts/mission_log.py recomputes from
#                         the log (--check), and no process of the run is left behind
#   inproc-eq-<method>    the same mission and seed run in-process (armchair-sim --in-process)
#                         gives the logged trajectories, commands, plans and events bit for
#                         bit (tests/sim/log_vs_dump.py) and the same metrics
#   replay-<method>       a fresh planner fed the log's TEAM_STATEs by lcm-logplayer publishes
#                         the recorded plans (tests/sim/compare_plans.py)
#   mission-env2          an armchair mission of env2_grouped, checked as above, and
#   inproc-eq-env2        equal to its in-process twin
#   mission-realtime      a real-time mission (wall clock, planner with its time budget):
#                         runs to its end and its log check agrees (--allow-degraded: a
#                         late plan under load is reported, not failed)
#   interrupt-cleanup     SIGTERM to run_mission.sh in the middle of a mission (a script
#                         started in the background ignores SIGINT; Ctrl-C at a terminal
#                         takes the same trap): it exits non-zero, leaves no process behind
#   replay-figure         lcm-logplayer plays the armchair log; plot_mission.py --live records
#                         every event from LCM and draws the figure
#   silent-peer           with no firmware running, a lockstep sim stops with a clear error
#                         naming the robot, and the test stops everything it started
# Environment: ARM_IT_SCENARIO (default env1_sparse), ARM_IT_SEED (default 3),
# ARM_IT_OUT (default build/it), ARM_IT_MAX_STEPS (default: the scenario's).
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
REPO=$PWD
BIN=$REPO/build/bin
PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg

SCN=${ARM_IT_SCENARIO:-env1_sparse}
SEED=${ARM_IT_SEED:-3}
OUT=${ARM_IT_OUT:-build/it}
MAXS=${ARM_IT_MAX_STEPS:-}
passed=0; failed=0
pass() { passed=$((passed + 1)); echo "ok   $1${2:+ ($2)}"; }
fail() { failed=$((failed + 1)); echo "FAIL $1: $2"; }
finish() { echo "suite-integration: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

for p in armchair-sim armchair-planner armchair-robot; do
  [ -x "$BIN/$p" ] || { fail build "$BIN/$p missing (run make)"; finish; }
done
if ! unshare -rn true 2>/dev/null; then
  fail netns "cannot create a private network namespace (unshare -rn): nothing can run"
  finish
fi
scn_file=scenarios/$SCN.scn
[ -f "$scn_file" ] || { fail setup "no scenario $scn_file"; finish; }
airl_table=$("$BIN/armchair-sim" --scenario "$scn_file" --describe | sed -n 's/^airl_table=//p')
rm -rf "$OUT" && mkdir -p "$OUT"
max_args=(); [ -n "$MAXS" ] && max_args=(--max-steps "$MAXS")

# One mission through run_mission.sh in its own session: afterwards no process of that
# session may be left.
run_one() { # run_one METHOD DIR [SCENARIO [MORE ARGS]]
  local method=$1 dir=$2 scn=${3:-$scn_file} sidfile=$2.sid
  shift 3 2>/dev/null || shift $#
  setsid -w bash -c 'echo $$ >"$0"; exec "$@"' "$sidfile" \
    scripts/run_mission.sh --scenario "$scn" --method "$method" --seed "$SEED" \
      --out "$dir" --no-build --no-figures --keep-dump --timeout 600 "${max_args[@]}" "$@" \
      >"$dir.out" 2>&1
  local rc=$?
  local sid; sid=$(cat "$sidfile" 2>/dev/null)
  sleep 0.2
  if [ -n "$sid" ] && pgrep -s "$sid" >/dev/null 2>&1; then
    echo "processes left behind: $(pgrep -s "$sid" | tr '\n' ' ')"
    return 3
  fi
  return $rc
}

# check_mission NAME METHOD SCENARIO: mission-NAME, inproc-eq-NAME, replay-NAME
check_mission() {
  local name=$1 method=$2 scn=$3 dir left rc cmp_out
  dir=$OUT/$name
  mkdir -p "$dir"
  left=$(run_one "$method" "$dir" "$scn"); rc=$?
  if [ $rc -eq 0 ]; then
    pass "mission-$name" "$(grep -o 'targets [0-9/]*.*' "$dir.out" | head -1)"
  elif [ $rc -eq 3 ]; then
    fail "mission-$name" "$left"
    return
  else
    fail "mission-$name" "run_mission.sh exit $rc: $(tail -n 3 "$dir.out" | tr '\n' ' ')"
    return
  fi

  # the same mission in-process, compared with the log
  "$BIN/armchair-sim" --scenario "$scn" --seed "$SEED" --method "$method" --in-process \
      --deterministic --dump "$dir/inproc.txt" --summary "$dir/inproc.json" "${max_args[@]}" \
      >"$dir/inproc.out" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    fail "inproc-eq-$name" "in-process run failed (exit $rc): $(tail -n 2 "$dir/inproc.out")"
  elif ! cmp_out=$("$PY" tests/sim/log_vs_dump.py "$dir/mission.lcmlog" "$dir/inproc.txt"); then
    fail "inproc-eq-$name" "$cmp_out"
  elif ! diff <(grep -v '"mission_id"\|"mode"\|"auth"' "$dir/summary.json") \
              <(grep -v '"mission_id"\|"mode"\|"auth"' "$dir/inproc.json") >"$dir/summary.diff"; then
    fail "inproc-eq-$name" "metrics differ: $(tr '\n' ' ' <"$dir/summary.diff")"
  else
    pass "inproc-eq-$name" "${cmp_out#log_vs_dump: }"
  fi

  # replay the TEAM_STATEs to a fresh planner
  [ "$method" = no-support ] && return
  [ "${4:-}" = noreplay ] && return
  if ! scripts/replay_planner.sh --log "$dir/mission.lcmlog" --out "$dir/replay.lcmlog" \
       --scenario "$scn" --method "$method" >"$dir/replay.out" 2>&1; then
    fail "replay-$name" "replay_planner.sh failed: $(tail -n 2 "$dir/replay.out" | tr '\n' ' ')"
  elif ! cmp_out=$("$PY" tests/sim/compare_plans.py "$dir/mission.lcmlog" "$dir/replay.lcmlog"); then
    fail "replay-$name" "$cmp_out"
  else
    pass "replay-$name" "${cmp_out#compare_plans: }"
  fi
}

for method in armchair open-loop no-support; do
  check_mission "$method" "$method" "$scn_file"
done
[ -f scenarios/env2_grouped.scn ] && [ "$SCN" != env2_grouped ] &&
  check_mission env2 armchair scenarios/env2_grouped.scn noreplay

# real time: runs, log agrees (no equality: wall-clock timing decides)
dir=$OUT/realtime
mkdir -p "$dir"
left=$(run_one armchair "$dir" "$scn_file" --realtime --allow-degraded); rc=$?
if [ $rc -eq 0 ]; then
  pass mission-realtime "$(grep -o 'targets [0-9/]*.*' "$dir.out" | head -1)$(grep -q 'DEGRADED' "$dir.out" && echo ', degraded (timing)')"
else
  fail mission-realtime "exit $rc: $left $(tail -n 3 "$dir.out" | tr '\n' ' ')"
fi

# SIGTERM in the middle of a (real-time, so long enough) mission: nothing left behind
dir=$OUT/interrupt
mkdir -p "$dir"
setsid bash -c 'echo $$ >"$0"; exec "$@"' "$dir.sid" scripts/run_mission.sh \
  --scenario "$scn_file" --seed "$SEED" --realtime --out "$dir" --no-build --no-figures \
  >"$dir.out" 2>&1 &
runner=$!
t=0
while ! grep -q "^run_mission: .*output" "$dir.out" 2>/dev/null && [ $t -lt 100 ]; do
  sleep 0.1; t=$((t + 1))
done
sleep 3
sid=$(cat "$dir.sid" 2>/dev/null)
kill -TERM "$runner" 2>/dev/null
wait "$runner"; rc=$?
sleep 0.3
if [ -n "$sid" ] && pgrep -s "$sid" >/dev/null 2>&1; then
  fail interrupt-cleanup "processes left behind: $(pgrep -s "$sid" | tr '\n' ' ')"
  pkill -KILL -s "$sid" 2>/dev/null
elif [ $rc -eq 0 ]; then
  fail interrupt-cleanup "run_mission.sh exit 0 after SIGTERM (mission too short?)"
elif ! grep -q "interrupted" "$dir.out"; then
  fail interrupt-cleanup "no 'interrupted' message: $(tail -n 2 "$dir.out" | tr '\n' ' ')"
else
  pass interrupt-cleanup "exit $rc, no process left"
fi

# A lockstep sim with a planner but no firmware: a clear error, everything stopped.
silent_dir=$OUT/silent-peer
mkdir -p "$silent_dir"
unshare -rn bash -c '
  set -u
  ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
  "$0"/armchair-planner --scenario "$1" --table "$3" --deterministic --insecure 2>"$2/planner.log" &
  planner=$!
  trap "kill -TERM $planner 2>/dev/null; wait" EXIT
  sleep 1
  "$0"/armchair-sim --scenario "$1" --seed 1 --peer-timeout-s 2 --insecure 2>"$2/sim.log" >/dev/null
  echo "sim exit $?"
' "$BIN" "$scn_file" "$silent_dir" "$airl_table" >"$silent_dir/out.txt" 2>&1
if grep -q "sim exit 1" "$silent_dir/out.txt" &&
   grep -q "robot 1 never answered ROBOT_STATE_1" "$silent_dir/sim.log"; then
  pass silent-peer "$(grep -o 'robot 1 never answered[^:]*' "$silent_dir/sim.log" | head -1)"
else
  fail silent-peer "expected exit 1 and 'robot 1 never answered': $(cat "$silent_dir/out.txt") $(tail -n 2 "$silent_dir/sim.log")"
fi
# lcm-logplayer drives the figure tool: plot_mission.py --live records the played mission
# from LCM and draws it; every logged event must arrive and the figure must be written.
fig_dir=$OUT/replay-figure
log=$OUT/armchair/mission.lcmlog
mkdir -p "$fig_dir"
if [ ! -f "$log" ]; then
  fail replay-figure "no armchair mission log ($log)"
else
  unshare -rn bash -c '
    set -u
    ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
    "$0" scripts/plot_mission.py --live --out "$1" --live-timeout 90 >"$1/plot.out" 2>&1 &
    plot=$!
    trap "kill -TERM $plot 2>/dev/null" EXIT
    for _ in $(seq 300); do grep -q "live: listening" "$1/plot.out" 2>/dev/null && break; sleep 0.1; done
    sleep 0.5
    lcm-logplayer -s 1 "$2" >/dev/null 2>&1
    wait $plot; echo "plot exit $?"
    trap - EXIT
  ' "$PY" "$fig_dir" "$log" >"$fig_dir/out.txt" 2>&1
  want=$("$PY" -c 'import sys, mission_log as ml; print(sum(1 for _ in ml.log_events(sys.argv[1])))' "$log")
  got=$(grep -oP 'recorded \K[0-9]+' "$fig_dir/plot.out" 2>/dev/null)
  if ! grep -q "plot exit 0" "$fig_dir/out.txt"; then
    fail replay-figure "plot_mission.py --live failed: $(tail -n 2 "$fig_dir/plot.out" | tr '\n' ' ')"
  elif [ "${got:-0}" != "$want" ]; then
    fail replay-figure "recorded ${got:-0} of the log's $want events"
  elif [ ! -s "$fig_dir/mission_steps.png" ]; then
    fail replay-figure "no figure written"
  else
    pass replay-figure "$got events played by lcm-logplayer, figure drawn"
  fi
fi
finish
