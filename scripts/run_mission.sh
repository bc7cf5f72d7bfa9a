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
#   --allow-degraded   exit 0 for a degraded mission (still reported)
#   --key FILE         sign with this key (64 hex digits, mode 0600) instead of a fresh one
#   --insecure         no message signing (docs/SECURITY.md); the summary records it
#   --pil N            robot N's firmware runs on an emulated Cortex-M4 (QEMU mps2-an386,
#                      build/m4/armchair-robot-m4.elf) behind armchair-pil-bridge; its
#                      counters and timings go to pil_stats.json (docs/FIRMWARE.md);
#                      extra bridge options from $ARM_PIL_BRIDGE_ARGS (e.g. faults), the
#                      bridge command from $ARM_PIL_BRIDGE; extra sim options: $ARM_SIM_ARGS
#   -h, --help         this text
#
# Starts lcm-logger, armchair-planner (not for no-support), one armchair-robot per robot,
# waits until they listen, then armchair-sim, and supervises them (docs/RELIABILITY.md
# "The run script"): every process it starts dies with it (PR_SET_PDEATHSIG through
# `setpriv --pdeathsig KILL`, so also after kill -9 of the script); when one of them dies
# before the sim's end, the run stops within 2 s naming it, with the last meaningful lines
# of its stderr. After the sim's end it waits for MISSION_SUMMARY in the log (no fixed
# cut-off: it gives up only when the logger died or the log stopped growing for
# ARM_LOG_STALL_S s, default 30, and then fails), stops every process, prints the metrics
# and checks them against the ones scripts/mission_log.py recomputes from the log; draws
# the figures. Arguments are checked before anything starts; paths are relative to the
# caller's working directory (a scenario name is looked up in the repository's scenarios/).
# The output folder holds mission.lcmlog, summary.json, log_check.json, each process's
# stderr (*.log), figures/, and .run_mission_files, the list of what the previous run wrote
# there: only those files are deleted or overwritten, anything else in the folder is left
# alone (a file of the same name that the script did not write stops it, exit 2).
# Every message of the mission is signed (docs/SECURITY.md) with a fresh key made here per
# mission, mission.key in the output folder (mode 0600), which the log tools and
# scripts/replay_planner.sh read; --key FILE uses another, --insecure none.
# A degraded mission (summary.json "degraded": plans missing, late or rejected, commands
# substituted, peers lost, duplicate robot ids) is reported with the processes at fault.
# Exit status: 0 mission complete (and the log check agrees), 1 failure, 2 bad usage,
# 3 the mission completed degraded (0 with --allow-degraded).
set -uo pipefail
SELF=$(readlink -f "$0")
REPO=$(cd "$(dirname "$SELF")/.." && pwd)
. "$REPO/scripts/lcm_log_wait.sh"

usage() { sed -n '2,/^# Exit status/p' "$SELF" | sed 's/^# \{0,1\}//'; sed -n '/^# Exit status/{n;p}' "$SELF" | sed 's/^# \{0,1\}//'; }
die() { echo "run_mission: $* (try --help)" >&2; exit 2; }
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
# in_range NAME VALUE LO HI: a decimal integer LO..HI (no sign, no leading junk)
in_range() {
  [[ "$2" =~ ^[0-9]+$ ]] && [ ${#2} -le 19 ] || die "$1: expected an integer in $3..$4, got '$2'"
  local v=$((10#$2)) # 19 digits may still overflow int64: compare as strings first
  if [ ${#2} -eq 19 ] && [[ "$2" > "9223372036854775807" ]]; then
    die "$1: expected an integer in $3..$4, got '$2'"
  fi
  [ "$v" -ge "$3" ] && [ "$v" -le "$4" ] || die "$1: expected an integer in $3..$4, got '$2'"
}

scenario=env1; method=armchair; seed=1; mode=lockstep; out=""; host_lcm=0; max_steps=""
timeout_s=900; build=1; figures=1; keep_dump=0; allow_degraded=0; key_file=""; insecure=0; pil=0
model=ours; without=(); human_eps=""; capture_rule=allocated
orig_args=("$@")
need() { [ $# -ge 2 ] && [ -n "$2" ] || die "$1: needs a value"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) need "$@"; scenario=$2; shift 2 ;;
    --method) need "$@"; method=$2; shift 2 ;;
    --seed) need "$@"; seed=$2; shift 2 ;;
    --lockstep) mode=lockstep; shift ;;
    --realtime) mode=realtime; shift ;;
    --out) need "$@"; out=$2; shift 2 ;;
    --host-lcm) host_lcm=1; shift ;;
    --max-steps) need "$@"; max_steps=$2; shift 2 ;;
    --timeout) need "$@"; timeout_s=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-figures) figures=0; shift ;;
    --keep-dump) keep_dump=1; shift ;;
    --model) need "$@"; model=$2; shift 2 ;;
    --without) need "$@"; without+=("$2"); shift 2 ;;
    --human-epsilon) need "$@"; human_eps=$2; shift 2 ;;
    --capture-rule) need "$@"; capture_rule=$2; shift 2 ;;
    --allow-degraded) allow_degraded=1; shift ;;
    --key) need "$@"; key_file=$2; shift 2 ;;
    --insecure) insecure=1; shift ;;
    --pil) need "$@"; pil=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1'" ;;
  esac
done
case "$method" in armchair|open-loop|no-support) ;; *) die "--method: armchair, open-loop or no-support, not '$method'" ;; esac
in_range --seed "$seed" 0 9223372036854775807          # the sim's range
in_range --timeout "$timeout_s" 1 604800
[ -z "$max_steps" ] || in_range --max-steps "$max_steps" 1 1000
in_range --pil "$pil" 0 9

# Scenario: a file (relative to the caller's directory), or a name under the repository's
# scenarios/ (a prefix is enough: env1 -> env1_sparse.scn).
scn_file=""
if [ -f "$scenario" ]; then scn_file=$(abspath "$scenario")
elif [ -f "$REPO/scenarios/$scenario.scn" ]; then scn_file=$REPO/scenarios/$scenario.scn
else
  matches=("$REPO"/scenarios/"$scenario"*.scn)
  [ -f "${matches[0]}" ] && [ ${#matches[@]} -eq 1 ] && scn_file=${matches[0]}
fi
[ -n "$scn_file" ] || die "no scenario '$scenario' (a file, or a name in scenarios/)"
[ -z "$out" ] || out=$(abspath "$out")
if [ -n "$key_file" ]; then
  [ "$insecure" -eq 0 ] || die "--key and --insecure exclude each other"
  [ -f "$key_file" ] || die "--key: no file '$key_file'"
  key_file=$(abspath "$key_file")
fi

BIN=$REPO/build/bin
command -v setpriv >/dev/null || { echo "run_mission: setpriv (util-linux) not found" >&2; exit 1; }
# ---- outside the namespace: build, then re-enter this script in a private one ----------
if [ -z "${ARM_RUN_MISSION_INNER:-}" ]; then
  if [ "$build" -eq 1 ]; then
    echo "run_mission: building (make -j2 all)"
    make -s -C "$REPO" -j2 all >&2 || { echo "run_mission: build failed" >&2; exit 1; }
    if [ "$pil" -gt 0 ]; then
      make -s -C "$REPO" firmware-m4 >/dev/null || { echo "run_mission: make firmware-m4 failed" >&2; exit 1; }
    fi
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
    # (unshare without --fork execs: the script keeps its pid, so the children's parent
    # death signal still follows it)
    ARM_RUN_MISSION_INNER=netns exec unshare -rn "$SELF" "${orig_args[@]}" --no-build
  fi
  ARM_RUN_MISSION_INNER=host
fi
cd "$REPO" || exit 1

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
no_table() {  # no_table KIND: the path it should have and the command that makes it
  echo "run_mission: no $1 table for scenario $name: data/tables/$name.$1.tbl is" \
       "missing; make it with: build/bin/armchair-tablegen $scn_file" >&2
  exit 1
}
[ -f "$human_table" ] || no_table human
if [ "$method" != no-support ]; then
  [ -f "$airl_table" ] || no_table airl
else
  n_robots=0
fi
[ -n "$out" ] || out=$REPO/out/$name-$method-s$seed

# ---- the output folder: only what this script writes is removed or overwritten ---------
MANIFEST=.run_mission_files
files=(mission.lcmlog summary.json log_check.json log_check.err sim.log sim.out logger.log
       planner.log figures.log trajectory.txt mission.key pil_stats.json)
for ((i = 1; i <= 9; i++)); do files+=("robot$i.log"); done
files+=(figures)
mkdir -p "$out" || exit 1
[ -w "$out" ] || { echo "run_mission: $out: not writable" >&2; exit 1; }
declare -A ours=()
if [ -f "$out/$MANIFEST" ]; then
  while IFS= read -r f; do [ -n "$f" ] && ours[$f]=1; done <"$out/$MANIFEST"
fi
foreign=()
for f in "${files[@]}"; do
  if [ -e "$out/$f" ] || [ -L "$out/$f" ]; then
    [ -n "${ours[$f]+x}" ] || foreign+=("$f")
  fi
done
if [ ${#foreign[@]} -gt 0 ]; then
  echo "run_mission: --out $out holds ${foreign[*]}, not written by run_mission.sh" \
       "(no $MANIFEST lists it): choose another folder or remove them" >&2
  exit 2
fi
for f in "${!ours[@]}"; do
  case "$f" in */*|..|.|"") continue ;; esac # only plain names of this folder
  rm -rf -- "${out:?}/$f"
done
printf '%s\n' "${files[@]}" >"$out/$MANIFEST.tmp" && mv -f "$out/$MANIFEST.tmp" "$out/$MANIFEST" ||
  { echo "run_mission: cannot write $out/$MANIFEST" >&2; exit 1; }

# ---- the mission's key: fresh for every mission (32 random bytes as hex, mode 0600) -----
auth_args=(--insecure)
bridge_auth=(--insecure) # armchair-pil-bridge verifies and signs for the MCU (docs/SECURITY.md)
if [ "$insecure" -eq 0 ]; then
  if [ -z "$key_file" ]; then
    key_file=$out/mission.key
    (umask 077 && od -An -v -N32 -tx1 /dev/urandom | tr -d ' \n' >"$key_file" && echo >>"$key_file") ||
      { echo "run_mission: cannot write the key $key_file" >&2; exit 1; }
  fi
  auth_args=(--key "$key_file")
  bridge_auth=(--key "$key_file")
fi

# ---- processes: each dies with this script (parent death signal); on the way out every
# one is stopped (TERM, then KILL after 1.5 s) --------------------------------------------
names=(); pids=(); logs=()
logger_pid=""
cleanup() {
  local p
  for p in "${pids[@]+"${pids[@]}"}"; do [ "$p" != "$logger_pid" ] && kill -TERM "$p" 2>/dev/null; done
  [ -n "$logger_pid" ] && kill -INT "$logger_pid" 2>/dev/null
  local t=0
  while [ $t -lt 15 ]; do
    local alive=0
    for p in "${pids[@]+"${pids[@]}"}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1; t=$((t + 1))
  done
  for p in "${pids[@]+"${pids[@]}"}"; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
  pids=(); names=(); logs=(); logger_pid=""
}
trap cleanup EXIT
trap 'echo "run_mission: interrupted" >&2; exit 1' INT TERM HUP

# spawn NAME LOG CMD...: start CMD in the background, stderr to LOG, bound to this script's
# life (setpriv --pdeathsig KILL: the kernel kills it when the script dies, even by kill -9)
spawn() {
  local nm=$1 lg=$2; shift 2
  setpriv --pdeathsig KILL "$@" 2>"$lg" &
  names+=("$nm"); pids+=($!); logs+=("$lg")
}
# The last meaningful lines of a stderr log: the program's own lines (and errors), not a
# usage text that follows them.
meaningful() { # meaningful LOG [N]
  local n=${2:-5} sel
  sel=$(grep -aE '^(armchair-[a-z-]+|lcm-logger|run_mission)( [0-9]+)?:|[Ee]rror|ERROR|[Ff]ailed|Abort|Sanitizer|Segmentation' "$1" 2>/dev/null | tail -n "$n")
  [ -n "$sel" ] || sel=$(tail -n "$n" "$1" 2>/dev/null)
  [ -n "$sel" ] && sed 's/^/    /' <<<"$sel"
}
# dead_peer: the first started process (other than the sim) that is no longer running
dead_peer() {
  local k
  for k in "${!pids[@]}"; do
    [ "${names[$k]}" = armchair-sim ] && continue
    kill -0 "${pids[$k]}" 2>/dev/null || { echo "$k"; return 0; }
  done
  return 1
}
report_dead() { # report_dead INDEX WHEN
  local k=$1 rc=0
  wait "${pids[$k]}" 2>/dev/null; rc=$?
  echo "run_mission: ${names[$k]} (pid ${pids[$k]}) died $2 (exit $rc); the last lines of ${logs[$k]}:" >&2
  meaningful "${logs[$k]}" >&2
}

# Memberships of the LCM group on lo: how many sockets listen (private namespace only).
group_users() {
  awk '$1 == "434CFFEF" { s += $2 } END { print s + 0 }' /proc/net/igmp 2>/dev/null
}
wait_users() { # wait_users N: until at least N memberships, 10 s at most
  local t=0
  while [ "$(group_users)" -lt "$1" ] && [ $t -lt 100 ]; do
    dead_peer >/dev/null && return 1
    sleep 0.1; t=$((t + 1))
  done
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
spawn lcm-logger "$out/logger.log" env LD_PRELOAD="$SHIM" "$LOGGER" -q -f --lcm-url="$LCM_URL" \
    "$out/mission.lcmlog"
logger_pid=${pids[0]}
per=0
if [ "$ARM_RUN_MISSION_INNER" = netns ]; then
  wait_users 1 || { echo "run_mission: lcm-logger does not listen" >&2; k=$(dead_peer) && report_dead "$k" "at start"; exit 1; }
  per=$(group_users) # memberships of one LCM instance
fi

if [ "$method" != no-support ]; then
  planner_args=(--scenario "$scn_file" --table "$airl_table" --robots "$n_robots"
                --lcm-url "$LCM_URL" "${auth_args[@]}")
  [ "$method" = open-loop ] && planner_args+=(--open-loop)
  [ "$mode" = lockstep ] && planner_args+=(--deterministic)
  planner_args+=(--model "$model")
  for w in "${without[@]+"${without[@]}"}"; do planner_args+=(--without "$w"); done
  spawn armchair-planner "$out/planner.log" $NICE "$BIN/armchair-planner" "${planner_args[@]}"
  for ((i = 1; i <= n_robots; i++)); do
    if [ "$i" -eq "$pil" ]; then  # processor-in-the-loop: this robot on the emulated MCU
      # shellcheck disable=SC2086
      spawn "armchair-pil-bridge --id $i" "$out/robot$i.log" $NICE \
          ${ARM_PIL_BRIDGE:-$BIN/armchair-pil-bridge} --id "$i" --qemu "$REPO/build/m4/armchair-robot-m4.elf" \
          --lcm-url "$LCM_URL" --scenario "$scn_file" --stats-out "$out/pil_stats.json" \
          "${bridge_auth[@]}" ${ARM_PIL_BRIDGE_ARGS:-}
    else
      spawn "armchair-robot --id $i" "$out/robot$i.log" $NICE "$BIN/armchair-robot" --id "$i" \
          --lcm-url "$LCM_URL" --scenario "$scn_file" "${auth_args[@]}"
    fi
  done
fi
n_listen=${#pids[@]}
if [ "$ARM_RUN_MISSION_INNER" = netns ]; then
  if ! wait_users $((per * n_listen)); then
    if k=$(dead_peer); then report_dead "$k" "at start"
    else echo "run_mission: not every process listens on LCM after 10 s (see $out/*.log)" >&2; fi
    exit 1
  fi
else
  sleep 1.5 # on the host other programs may share the group: no membership count
fi
if k=$(dead_peer); then report_dead "$k" "at start"; exit 1; fi

sim_args=(--scenario "$scn_file" --table "$human_table" --seed "$seed" --method "$method"
          "--$mode" --lcm-url "$LCM_URL" --summary "$out/summary.json" "${auth_args[@]}")
[ -n "$max_steps" ] && sim_args+=(--max-steps "$max_steps")
[ -n "$human_eps" ] && sim_args+=(--human-epsilon "$human_eps")
sim_args+=(--capture-rule "$capture_rule")
# shellcheck disable=SC2206
[ -n "${ARM_SIM_ARGS:-}" ] && sim_args+=($ARM_SIM_ARGS) # extra sim options (the PIL fault tests)
[ "$keep_dump" -eq 1 ] && sim_args+=(--dump "$out/trajectory.txt")
echo "run_mission: $name, method $method, seed $seed, $mode, $n_robots robots," \
     "LCM $LCM_URL ($ARM_RUN_MISSION_INNER), output $out"
setpriv --pdeathsig KILL $NICE "$BIN/armchair-sim" "${sim_args[@]}" 2>"$out/sim.log" >"$out/sim.out" &
sim_pid=$!
names+=(armchair-sim); pids+=($sim_pid); logs+=("$out/sim.log")
t0=$SECONDS
while kill -0 "$sim_pid" 2>/dev/null; do
  if [ $((SECONDS - t0)) -ge "$timeout_s" ]; then
    echo "run_mission: the mission ran past --timeout $timeout_s s; stopping it" >&2
    exit 1
  fi
  if k=$(dead_peer); then
    report_dead "$k" "during the mission"
    echo "run_mission: stopping the mission (armchair-sim's last lines:)" >&2
    meaningful "$out/sim.log" 3 >&2
    exit 1
  fi
  sleep 0.1
done
wait "$sim_pid"; sim_rc=$?
cat "$out/sim.out"
if [ $sim_rc -ne 0 ]; then
  echo "run_mission: armchair-sim failed (exit $sim_rc); the last lines of $out/sim.log:" >&2
  meaningful "$out/sim.log" >&2
  for k in "${!pids[@]}"; do # what the peers said (a planner rejecting every state ...)
    [ "${names[$k]}" = armchair-sim ] && continue
    if grep -aqE 'rejected|[Ee]rror|failed' "${logs[$k]}" 2>/dev/null; then
      echo "run_mission: ${names[$k]} reported (${logs[$k]}):" >&2
      meaningful "${logs[$k]}" 3 >&2
    fi
  done
  exit 1
fi
# the log is complete only with MISSION_SUMMARY in it: wait for it (no fixed cut-off)
if ! wait_log_summary "$out/mission.lcmlog" "$logger_pid" "${ARM_LOG_STALL_S:-30}" "$LCM_URL"; then
  echo "run_mission: the log is INCOMPLETE: $LOG_WAIT_WHY" >&2
  [ -s "$out/logger.log" ] && meaningful "$out/logger.log" >&2
  exit 1
fi
cleanup

PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"
check_rc=0
log_key=() # the log check verifies every event with the mission's key (docs/SECURITY.md)
[ "$insecure" -eq 0 ] && log_key=(--key "$key_file")
if setpriv --pdeathsig KILL "$PY" scripts/mission_log.py "$out/mission.lcmlog" --scenario "$scn_file" \
     --json --check --capture-rule "$capture_rule" "${log_key[@]+"${log_key[@]}"}" >"$out/log_check.json" 2>"$out/log_check.err"; then
  echo "run_mission: metrics recomputed from the log agree with the sim's"
else
  check_rc=1
  echo "run_mission: the log check FAILED (see $out/log_check.json, $out/log_check.err)" >&2
fi
if [ "$figures" -eq 1 ]; then
  if MPLBACKEND=Agg setpriv --pdeathsig KILL "$PY" scripts/plot_mission.py "$out/mission.lcmlog" \
       --scenario "$scn_file" --out "$out/figures" --animate "$out/figures/mission.gif" \
       >"$out/figures.log" 2>&1; then
    echo "run_mission: figures in $out/figures"
  else
    echo "run_mission: drawing the figures failed (see $out/figures.log)" >&2
  fi
fi
echo "run_mission: log $out/mission.lcmlog, summary $out/summary.json"
[ $check_rc -ne 0 ] && exit 1
if grep -q '"degraded": true' "$out/summary.json"; then
  echo "run_mission: the mission is DEGRADED:" \
       "$(sed -n 's/^  "degraded_reasons": \[\(.*\)\],$/\1/p' "$out/summary.json" | tr -d '"')" >&2
  grep -a '^armchair-sim: at fault:' "$out/sim.log" | sed 's/^armchair-sim: /    /' >&2
  if [ "$allow_degraded" -eq 1 ]; then
    echo "run_mission: --allow-degraded: exit 0" >&2
    exit 0
  fi
  exit 3
fi
exit 0
