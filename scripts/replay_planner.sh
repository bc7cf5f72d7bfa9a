#!/usr/bin/env bash
# Replay a recorded mission's TEAM_STATEs to a fresh armchair-planner and record its PLANs.
#
# usage: scripts/replay_planner.sh --log LOG --out OUT_LOG [options]
#   --log LOG          recorded mission (mission.lcmlog of scripts/run_mission.sh)
#   --out OUT_LOG      where to write the replay's log (TEAM_STATE and PLAN)
#   --scenario FILE    the mission's scenario (default: from the log's summary, scenarios/)
#   --method M         armchair | open-loop (default: from the log's summary)
#   --table FILE       pi_hat table (default: the one armchair-sim --describe picks)
#   --speed X          lcm-logplayer speed (default 1: the recorded pacing)
#   --realtime         run the planner with wall-clock limits (default: --deterministic, as
#                      run_mission.sh does in lockstep)
#   --key FILE         the recorded mission's key (default: mission.key beside the log): the
#                      planner verifies every replayed TEAM_STATE with it (armchair-planner
#                      --key FILE --replay: any age, and it signs nothing, so no robot obeys
#                      its plans; docs/SECURITY.md)
#   --insecure         no key: the planner takes the TEAM_STATEs unverified (an unsigned log,
#                      or a log whose key is gone); its plans are unsigned too
#   -h, --help         this text
#
# In a private network namespace: lcm-logger, armchair-planner, then
# `lcm-logplayer -e TEAM_STATE -s X LOG`; when the player is done and the planner has gone
# quiet, everything is stopped. Compare with tests/sim/compare_plans.py LOG OUT_LOG.
# Relative paths are the caller's; arguments are checked before anything starts; every
# process it starts dies with it, also after kill -9 of the script (scripts/lib_cli.sh).
# Exit status: 0 done, 1 failure, 2 bad usage.
set -uo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=replay_planner
. "$(dirname "$SELF")/lib_cli.sh"
export ARM_CALLER_PWD # the inner run (in its namespace) resolves nothing again: paths are absolute
cd "$(dirname "$SELF")/.."
REPO=$PWD
BIN=$REPO/build/bin

usage() { sed -n '2,/^# Exit status/p' "$SELF" | sed 's/^# \{0,1\}//'; }
die() { arm_usage "$*"; }

log=""; out=""; scn_file=""; method=""; table=""; speed=1; det=1; key=""; insecure=0
orig_args=("$@")
while [ $# -gt 0 ]; do
  case "$1" in
    --log) arm_need "$@"; log=$(arm_abspath "$2"); shift 2 ;;
    --out) arm_need "$@"; out=$(arm_abspath "$2"); shift 2 ;;
    --scenario) arm_need "$@"; scn_file=$(arm_abspath "$2"); shift 2 ;;
    --method) arm_need "$@"; method=$2; shift 2 ;;
    --table) arm_need "$@"; table=$(arm_abspath "$2"); shift 2 ;;
    --speed) arm_need "$@"; speed=$2; shift 2 ;;
    --realtime) det=0; shift ;;
    --key) arm_need "$@"; key=$(arm_abspath "$2"); shift 2 ;;
    --insecure) insecure=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1'" ;;
  esac
done
[[ "$speed" =~ ^[0-9]+(\.[0-9]+)?$ ]] && awk -v s="$speed" 'BEGIN { exit !(s > 0 && s <= 1000) }' ||
  die "--speed: expected a number in (0, 1000], got '$speed'"
[ -z "$method" ] || case "$method" in armchair|open-loop) ;; *) die "--method: armchair or open-loop, not '$method'" ;; esac
[ -z "$table" ] || [ -f "$table" ] || die "--table: no file '$table'"
[ -z "$scn_file" ] || [ -f "$scn_file" ] || die "--scenario: no file '$scn_file'"
[ -f "$log" ] || die "--log: no file '$log'"
[ -n "$out" ] || die "--out is required"
if [ "$insecure" -eq 0 ] && [ -z "$key" ]; then
  key=$(dirname "$log")/mission.key
  [ -f "$key" ] || die "no key: $key does not exist (give --key FILE, or --insecure for an unsigned log)"
fi
[ "$insecure" -eq 1 ] && [ -n "$key" ] && die "--key and --insecure exclude each other"

PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"

if [ -z "${ARM_REPLAY_INNER:-}" ]; then
  unshare -rn true 2>/dev/null || { echo "replay_planner: cannot create a network namespace" >&2; exit 1; }
  ARM_REPLAY_INNER=1 exec unshare -rn "$SELF" "${orig_args[@]}"
fi
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo ||
  { echo "replay_planner: cannot set up loopback multicast" >&2; exit 1; }
URL="udpm://239.255.76.67:7667?ttl=0"

# scenario and method from the recorded summary unless given
if [ -z "$scn_file" ] || [ -z "$method" ]; then
  info=$("${ARM_BOUND[@]}" "$PY" - "$log" <<'EOF'
import sys, mission_log as ml
from armchair import mission_summary_t
name = method = ""
for ev in ml.log_events(sys.argv[1]):
    if ev.channel == "MISSION_SUMMARY":
        m = mission_summary_t.decode(ev.data)
        name, method = m.scenario, m.method
print(name, method)
EOF
) || exit 1
  read -r lname lmethod <<<"$info"
  [ -n "$method" ] || method=$lmethod
  if [ -z "$scn_file" ]; then
    for f in scenarios/*.scn; do
      [ "$("$BIN/armchair-sim" --scenario "$f" --describe | sed -n 's/^name=//p')" = "$lname" ] &&
        scn_file=$f
    done
  fi
fi
[ -f "$scn_file" ] || die "no scenario (give --scenario)"
case "$method" in armchair|open-loop) ;; *) die "--method: armchair or open-loop, not '$method'" ;; esac
desc=$("$BIN/armchair-sim" --scenario "$scn_file" --describe) || exit 2
n_robots=$(sed -n 's/^n_robots=//p' <<<"$desc")
[ -n "$table" ] || table=$(sed -n 's/^airl_table=//p' <<<"$desc")

pids=()
cleanup() {
  local p t=0
  for p in "${pids[@]+"${pids[@]}"}"; do kill -INT "$p" 2>/dev/null; done
  while [ $t -lt 50 ]; do
    local alive=0
    for p in "${pids[@]+"${pids[@]}"}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1; t=$((t + 1))
  done
  for p in "${pids[@]+"${pids[@]}"}"; do kill -KILL "$p" 2>/dev/null; done
  wait 2>/dev/null
  pids=()
}
trap cleanup EXIT
trap 'exit 1' INT TERM
group_users() { awk '$1 == "434CFFEF" { s += $2 } END { print s + 0 }' /proc/net/igmp; }
wait_users() {
  local t=0
  while [ "$(group_users)" -lt "$1" ] && [ $t -lt 100 ]; do sleep 0.1; t=$((t + 1)); done
  [ "$(group_users)" -ge "$1" ]
}

rm -f "$out"
# lcm-logger with an unbounded subscription queue (see scripts/run_mission.sh)
SHIM=${ARM_LOGGER_PRELOAD-$REPO/build/lib/liblcm_queue_shim.so}
[ -f "$SHIM" ] || SHIM=""
LD_PRELOAD=$SHIM "${ARM_BOUND[@]}" lcm-logger -q -f -v -c LCM_SELF_TEST --lcm-url="$URL" "$out" 2>"$out.logger.log" &
pids+=($!)
wait_users 1 || { echo "replay_planner: lcm-logger does not listen" >&2; exit 1; }
per=$(group_users)
pargs=(--scenario "$scn_file" --table "$table" --robots "$n_robots" --lcm-url "$URL")
if [ "$insecure" -eq 1 ]; then pargs+=(--insecure); else pargs+=(--key "$key" --replay); fi
[ "$method" = open-loop ] && pargs+=(--open-loop)
[ "$det" -eq 1 ] && pargs+=(--deterministic)
"${ARM_BOUND[@]}" "$BIN/armchair-planner" "${pargs[@]}" 2>"$out.planner.log" &
pids+=($!)
wait_users $((2 * per)) || { echo "replay_planner: the planner does not listen" >&2; exit 1; }
"${ARM_BOUND[@]}" lcm-logplayer -e TEAM_STATE -s "$speed" --lcm-url="$URL" "$log" ||
  { echo "replay_planner: lcm-logplayer failed" >&2; exit 1; }
# wait until the planner has gone quiet (no new bytes in the log for 1.5 s; 60 s at most)
last=-1; quiet=0; t=0
while [ $quiet -lt 15 ] && [ $t -lt 600 ]; do
  size=$(stat -c %s "$out" 2>/dev/null || echo 0)
  if [ "$size" = "$last" ]; then quiet=$((quiet + 1)); else quiet=0; last=$size; fi
  sleep 0.1; t=$((t + 1))
done
cleanup
echo "replay_planner: replayed $log to a fresh planner; its plans are in $out"
