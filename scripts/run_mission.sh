#!/usr/bin/env bash
# Run one ARMCHAIR mission as separate processes over LCM and record it.
#
# usage: scripts/run_mission.sh [options]
#   --scenario S       scenario file or name (env1, env1_sparse, scenarios/env2_grouped.scn);
#                      default env1
#   --method M         armchair | open-loop | no-support (default armchair)
#   --seed N           mission seed (default 1)
#   --lockstep         the sim waits for every plan and command (default; reproducible)
#   --realtime         wall-clock time; late messages are late
#   --out DIR          output folder (default out/<scenario>-<method>-s<seed>)
#   --host-lcm         run on the host's LCM (a random port) instead of a private network
#                      namespace
#   --max-steps N      episode limit (default: the scenario's)
#   --timeout S        stop everything after S s of wall time (default 900)
#   --no-build         do not run make first
#   --no-figures       do not draw the figures
#   --keep-dump        keep the sim's trajectory dump (trajectory.txt) in the output folder
#   --model M          the planner's model: ours (default) | paper (armchair-planner --model)
#   --without SWITCH   the model minus one switch (armchair-planner --without; repeatable)
#   --human-epsilon E  the human's epsilon-random actions (armchair-sim --human-epsilon)
#   --capture-rule R   allocated (default) | any-pass (armchair-sim and the log check)
#   -h, --help         this text
#
# Starts lcm-logger, armchair-planner (not for no-support), one armchair-robot per robot,
# waits until they listen, then armchair-sim; waits for the sim's end; stops every process it
# started (also on failure or Ctrl-C); prints the metrics and checks them against the ones
# scripts/mission_log.py recomputes from the log; draws the figures. The output folder holds
# mission.lcmlog, summary.json, log_check.json, *.log (each process's stderr), figures/.
# Exit status: 0 mission complete (and the log check agrees), 1 failure, 2 bad usage.
set -uo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
. "$REPO/scripts/lcm_log_wait.sh"

usage() { sed -n '2,/^# Exit status/p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "run_mission: $*" >&2; exit 2; }

scenario=env1; method=armchair; seed=1; mode=lockstep; out=""; host_lcm=0; max_steps=""
timeout_s=900; build=1; figures=1; keep_dump=0
model=ours; without=(); human_eps=""; capture_rule=allocated
orig_args=("$@")
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=${2:?}; shift 2 ;;
    --method) method=${2:?}; shift 2 ;;
    --seed) seed=${2:?}; shift 2 ;;
    --lockstep) mode=lockstep; shift ;;
    --realtime) mode=realtime; shift ;;
    --out) out=${2:?}; shift 2 ;;
    --host-lcm) host_lcm=1; shift ;;
    --max-steps) max_steps=${2:?}; shift 2 ;;
    --timeout) timeout_s=${2:?}; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-figures) figures=0; shift ;;
    --keep-dump) keep_dump=1; shift ;;
    --model) model=${2:?}; shift 2 ;;
    --without) without+=("${2:?}"); shift 2 ;;
    --human-epsilon) human_eps=${2:?}; shift 2 ;;
    --capture-rule) capture_rule=${2:?}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run_mission: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
case "$method" in armchair|open-loop|no-support) ;; *) die "--method: armchair, open-loop or no-support, not '$method'" ;; esac
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed: not a non-negative integer: '$seed'"
[[ "$timeout_s" =~ ^[0-9]+$ ]] || die "--timeout: not an integer: '$timeout_s'"
[ -z "$max_steps" ] || [[ "$max_steps" =~ ^[0-9]+$ ]] || die "--max-steps: not an integer"

# Scenario: a file, or a name under scenarios/ (a prefix is enough: env1 -> env1_sparse.scn).
scn_file=""
if [ -f "$scenario" ]; then scn_file=$scenario
elif [ -f "scenarios/$scenario.scn" ]; then scn_file=scenarios/$scenario.scn
else
  matches=(scenarios/"$scenario"*.scn)
  [ -f "${matches[0]}" ] && [ ${#matches[@]} -eq 1 ] && scn_file=${matches[0]}
fi
[ -n "$scn_file" ] || die "no scenario '$scenario' (a file, or a name in scenarios/)"

BIN=$REPO/build/bin
# ---- outside the namespace: build, then re-enter this script in a private one ----------
if [ -z "${ARM_RUN_MISSION_INNER:-}" ]; then
  if [ "$build" -eq 1 ]; then
    echo "run_mission: building (make -j2 all)"
    make -s -j2 all >&2 || { echo "run_mission: build failed" >&2; exit 1; }
  fi
  progs=(armchair-sim)
  [ "$method" != no-support ] && progs+=(armchair-planner armchair-robot)
  for p in "${progs[@]}"; do
    [ -x "$BIN/$p" ] || { echo "run_mission: $BIN/$p missing (run make)" >&2; exit 1; }
  done
  if [ "$host_lcm" -eq 0 ]; then
    if ! unshare -rn true 2>/dev/null; then
      echo "run_mission: cannot create a private network namespace (unshare -rn);" \
           "use --host-lcm to run on the host's LCM" >&2
      exit 1
    fi
    ARM_RUN_MISSION_INNER=netns exec unshare -rn "$0" "${orig_args[@]}" --no-build
  fi
  ARM_RUN_MISSION_INNER=host
fi

if [ "$ARM_RUN_MISSION_INNER" = netns ]; then
  ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo ||
    { echo "run_mission: cannot set up loopback multicast in the namespace" >&2; exit 1; }
  LCM_URL="udpm://239.255.76.67:7667?ttl=0"
else
  LCM_URL="udpm://239.255.76.67:$((20000 + RANDOM % 10000))?ttl=0"
fi
export LCM_DEFAULT_URL=$LCM_URL

# What the scenario says (the C parser's view) and which tables go with it.
desc=$("$BIN/armchair-sim" --scenario "$scn_file" --describe) || exit 2
name=$(sed -n 's/^name=//p' <<<"$desc")
n_robots=$(sed -n 's/^n_robots=//p' <<<"$desc")
human_table=$(sed -n 's/^human_table=//p' <<<"$desc")
airl_table=$(sed -n 's/^airl_table=//p' <<<"$desc")
[ -f "$human_table" ] || { echo "run_mission: no pi* table $human_table" >&2; exit 1; }
if [ "$method" != no-support ]; then
  [ -f "$airl_table" ] || { echo "run_mission: no pi_hat table $airl_table" >&2; exit 1; }
else
  n_robots=0
fi
[ -n "$out" ] || out=out/$name-$method-s$seed
mkdir -p "$out" || exit 1
rm -f "$out"/mission.lcmlog "$out"/summary.json "$out"/log_check.json "$out"/*.log \
      "$out"/trajectory.txt

# ---- processes: every one started is stopped on the way out ---------------------------
pids=()
logger_pid=""
cleanup() {
  local p
  for p in "${pids[@]+"${pids[@]}"}"; do kill -TERM "$p" 2>/dev/null; done
  [ -n "$logger_pid" ] && kill -INT "$logger_pid" 2>/dev/null
  local t=0
  while [ $t -lt 50 ]; do
    local alive=0
    for p in "${pids[@]+"${pids[@]}"}" $logger_pid; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1; t=$((t + 1))
  done
  for p in "${pids[@]+"${pids[@]}"}" $logger_pid; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
  pids=(); logger_pid=""
}
trap cleanup EXIT
trap 'echo "run_mission: interrupted" >&2; exit 1' INT TERM

# Memberships of the LCM group on lo: how many sockets listen (private namespace only).
group_users() {
  awk '$1 == "434CFFEF" { s += $2 } END { print s + 0 }' /proc/net/igmp 2>/dev/null
}
wait_users() { # wait_users N: until at least N memberships, 10 s at most
  local t=0
  while [ "$(group_users)" -lt "$1" ] && [ $t -lt 100 ]; do sleep 0.1; t=$((t + 1)); done
  [ "$(group_users)" -ge "$1" ]
}

# lcm-logger lets LCM queue at most 30 received messages for its main loop and drops the
# rest; a lockstep mission sends ~45 messages per step within milliseconds. So the logger
# runs with a preloaded shim that makes its subscription queue unbounded
# (sim/logshim/lcm_queue_shim.c, built by `make logshim`). ARM_LOGGER_PRELOAD= disables it.
SHIM=${ARM_LOGGER_PRELOAD-$REPO/build/lib/liblcm_queue_shim.so}
if [ -n "$SHIM" ] && [ ! -f "$SHIM" ]; then
  echo "run_mission: $SHIM missing (make logshim): the log may lose messages" >&2
  SHIM=""
fi
NICE=${ARM_MISSION_NICE:-}
LOGGER=$(command -v lcm-logger) || { echo "run_mission: lcm-logger not found" >&2; exit 1; }
LD_PRELOAD=$SHIM "$LOGGER" -q -f -v -c LCM_SELF_TEST --lcm-url="$LCM_URL" "$out/mission.lcmlog" 2>"$out/logger.log" &
logger_pid=$!
per=0
if [ "$ARM_RUN_MISSION_INNER" = netns ]; then
  wait_users 1 || { echo "run_mission: lcm-logger does not listen" >&2; exit 1; }
  per=$(group_users) # memberships of one LCM instance
fi

planner_args=()
if [ "$method" != no-support ]; then
  planner_args=(--scenario "$scn_file" --table "$airl_table" --robots "$n_robots"
                --lcm-url "$LCM_URL")
  [ "$method" = open-loop ] && planner_args+=(--open-loop)
  [ "$mode" = lockstep ] && planner_args+=(--deterministic)
  planner_args+=(--model "$model")
  for w in "${without[@]+"${without[@]}"}"; do planner_args+=(--without "$w"); done
  $NICE "$BIN/armchair-planner" "${planner_args[@]}" 2>"$out/planner.log" &
  pids+=($!)
  for ((i = 1; i <= n_robots; i++)); do
    $NICE "$BIN/armchair-robot" --id "$i" --lcm-url "$LCM_URL" --scenario "$scn_file" \
        2>"$out/robot$i.log" &
    pids+=($!)
  done
fi
n_listen=$((1 + ${#pids[@]}))
if [ "$ARM_RUN_MISSION_INNER" = netns ]; then
  wait_users $((per * n_listen)) ||
    { echo "run_mission: not every process listens on LCM after 10 s (see $out/*.log)" >&2; exit 1; }
else
  sleep 1.5 # on the host other programs may share the group: no membership count
fi
for p in "${pids[@]+"${pids[@]}"}"; do
  kill -0 "$p" 2>/dev/null || { echo "run_mission: a peer exited at start (see $out/*.log)" >&2; exit 1; }
done

sim_args=(--scenario "$scn_file" --table "$human_table" --seed "$seed" --method "$method"
          "--$mode" --lcm-url "$LCM_URL" --summary "$out/summary.json")
[ -n "$max_steps" ] && sim_args+=(--max-steps "$max_steps")
[ -n "$human_eps" ] && sim_args+=(--human-epsilon "$human_eps")
sim_args+=(--capture-rule "$capture_rule")
[ "$keep_dump" -eq 1 ] && sim_args+=(--dump "$out/trajectory.txt")
echo "run_mission: $name, method $method, seed $seed, $mode, $n_robots robots," \
     "LCM $LCM_URL ($ARM_RUN_MISSION_INNER), output $out"
$NICE "$BIN/armchair-sim" "${sim_args[@]}" 2>"$out/sim.log" >"$out/sim.out" &
sim_pid=$!
pids+=($sim_pid)
t0=$SECONDS
while kill -0 "$sim_pid" 2>/dev/null; do
  if [ $((SECONDS - t0)) -ge "$timeout_s" ]; then
    echo "run_mission: the mission ran past --timeout $timeout_s s; stopping it" >&2
    exit 1
  fi
  sleep 0.1
done
wait "$sim_pid"; sim_rc=$?
cat "$out/sim.out"
if [ $sim_rc -ne 0 ]; then
  echo "run_mission: armchair-sim failed (exit $sim_rc):" >&2
  tail -n 5 "$out/sim.log" >&2
  exit 1
fi
# let the logger write the last messages, then stop everything
wait_log_summary "$out/mission.lcmlog"
cleanup

PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"
check_rc=0
if "$PY" scripts/mission_log.py "$out/mission.lcmlog" --scenario "$scn_file" --json --check \
     --capture-rule "$capture_rule" \
     >"$out/log_check.json" 2>"$out/log_check.err"; then
  echo "run_mission: metrics recomputed from the log agree with the sim's"
else
  check_rc=1
  echo "run_mission: the log check FAILED (see $out/log_check.json, $out/log_check.err)" >&2
fi
if [ "$figures" -eq 1 ]; then
  if MPLBACKEND=Agg "$PY" scripts/plot_mission.py "$out/mission.lcmlog" --scenario "$scn_file" \
       --out "$out/figures" --animate "$out/figures/mission.gif" >"$out/figures.log" 2>&1; then
    echo "run_mission: figures in $out/figures"
  else
    echo "run_mission: drawing the figures failed (see $out/figures.log)" >&2
  fi
fi
echo "run_mission: log $out/mission.lcmlog, summary $out/summary.json"
exit $check_rc
