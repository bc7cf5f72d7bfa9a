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
#   silent-peer           with no firmware running, a lockstep sim stops with a clear error
#                         naming the robot, and the test stops everything it started
# Environment: ARM_IT_SCENARIO (default env1_sparse), ARM_IT_SEED (default 3),
# ARM_IT_OUT (default build/it), ARM_IT_MAX_STEPS (default: the scenario's).
set -uo pipefail
cd "$(dirname "$0")/.."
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
run_one() { # run_one METHOD DIR
  local method=$1 dir=$2 sidfile=$2.sid
  setsid -w bash -c 'echo $$ >"$0"; exec "$@"' "$sidfile" \
    scripts/run_mission.sh --scenario "$scn_file" --method "$method" --seed "$SEED" \
      --out "$dir" --no-build --no-figures --keep-dump --timeout 600 "${max_args[@]}" \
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

for method in armchair open-loop no-support; do
  dir=$OUT/$SCN-$method-s$SEED
  mkdir -p "$dir"
  left=$(run_one "$method" "$dir"); rc=$?
  if [ $rc -eq 0 ]; then
    pass "mission-$method" "$(grep -o 'targets [0-9/]*.*' "$dir.out" | head -1)"
  elif [ $rc -eq 3 ]; then
    fail "mission-$method" "$left"
    continue
  else
    fail "mission-$method" "run_mission.sh exit $rc: $(tail -n 3 "$dir.out" | tr '\n' ' ')"
    continue
  fi

  # the same mission in-process, compared with the log
  "$BIN/armchair-sim" --scenario "$scn_file" --seed "$SEED" --method "$method" --in-process \
      --deterministic --dump "$dir/inproc.txt" --summary "$dir/inproc.json" "${max_args[@]}" \
      >"$dir/inproc.out" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    fail "inproc-eq-$method" "in-process run failed (exit $rc): $(tail -n 2 "$dir/inproc.out")"
  elif ! cmp_out=$("$PY" tests/sim/log_vs_dump.py "$dir/mission.lcmlog" "$dir/inproc.txt"); then
    fail "inproc-eq-$method" "$cmp_out"
  elif ! diff <(grep -v '"mission_id"\|"mode"' "$dir/summary.json") \
              <(grep -v '"mission_id"\|"mode"' "$dir/inproc.json") >"$dir/summary.diff"; then
    fail "inproc-eq-$method" "metrics differ: $(tr '\n' ' ' <"$dir/summary.diff")"
  else
    pass "inproc-eq-$method" "${cmp_out#log_vs_dump: }"
  fi

  # replay the TEAM_STATEs to a fresh planner
  if [ "$method" != no-support ]; then
    if ! scripts/replay_planner.sh --log "$dir/mission.lcmlog" --out "$dir/replay.lcmlog" \
         --scenario "$scn_file" --method "$method" >"$dir/replay.out" 2>&1; then
      fail "replay-$method" "replay_planner.sh failed: $(tail -n 2 "$dir/replay.out" | tr '\n' ' ')"
    elif ! cmp_out=$("$PY" tests/sim/compare_plans.py "$dir/mission.lcmlog" "$dir/replay.lcmlog"); then
      fail "replay-$method" "$cmp_out"
    else
      pass "replay-$method" "${cmp_out#compare_plans: }"
    fi
  fi
done

# A lockstep sim with a planner but no firmware: a clear error, everything stopped.
silent_dir=$OUT/silent-peer
mkdir -p "$silent_dir"
unshare -rn bash -c '
  set -u
  ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
  "$0"/armchair-planner --scenario "$1" --table "$3" --deterministic 2>"$2/planner.log" &
  planner=$!
  trap "kill -TERM $planner 2>/dev/null; wait" EXIT
  sleep 1
  "$0"/armchair-sim --scenario "$1" --seed 1 --peer-timeout-s 2 2>"$2/sim.log" >/dev/null
  echo "sim exit $?"
' "$BIN" "$scn_file" "$silent_dir" "$airl_table" >"$silent_dir/out.txt" 2>&1
if grep -q "sim exit 1" "$silent_dir/out.txt" &&
   grep -q "robot 1 never answered ROBOT_STATE_1" "$silent_dir/sim.log"; then
  pass silent-peer "$(grep -o 'robot 1 never answered[^:]*' "$silent_dir/sim.log" | head -1)"
else
  fail silent-peer "expected exit 1 and 'robot 1 never answered': $(cat "$silent_dir/out.txt") $(tail -n 2 "$silent_dir/sim.log")"
fi
finish
