#!/usr/bin/env bash
# Soak test (issue 6, item 4; docs/RELIABILITY.md "Soak"; not part of `make test`):
# N lockstep missions back to back through the same LCM processes (one armchair-planner, one
# armchair-robot per robot, one armchair-sim --missions N, in a private network namespace),
# none restarted; every few seconds the resident memory (VmRSS of /proc/PID/status) and the
# open file descriptors (ls /proc/PID/fd) of every process are sampled.
#
# usage: scripts/soak.sh [--missions N] [--scenario S] [--seed N] [--out DIR]
#                        [--interval S] [--warmup N]
#   --missions N   missions (default 200); mission i uses seed + i and a new mission id
#   --scenario S   scenario name or file (default env1_sparse)
#   --seed N       first seed (default 1)
#   --out DIR      output folder (default build/soak of the checkout; a relative DIR is
#                  the caller's)
#   --interval S   seconds between samples (default 2)
#   --warmup N     missions before the reference sample (default 10): allocators and
#                  GLPK reach their working size in the first missions
# Writes DIR/samples.tsv (time, missions done, process, VmRSS kB, fds), DIR/missions.txt
# (the sim's line per mission), DIR/*.log, DIR/soak.md (the figures). Exit status 0 when
# every mission completed, no process died, the fd count of every process stayed the same
# and no RSS grew by more than 1 MiB + 2 % from the reference sample to the end; 1
# otherwise; 2 bad usage (checked before anything starts). Every process it starts dies with
# it, also after kill -9 of the script (scripts/lib_cli.sh).
set -uo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=soak
. "$(dirname "$SELF")/lib_cli.sh"
export ARM_CALLER_PWD # the inner run (in its namespace) takes relative paths from it too
cd "$(dirname "$SELF")/.."
REPO=$PWD
BIN=$REPO/build/bin

missions=200; scenario=env1_sparse; seed=1; out=$REPO/build/soak; interval=2; warmup=10
orig_args=("$@")
while [ $# -gt 0 ]; do
  case "$1" in
    --missions) arm_need "$@"; missions=$2; shift 2 ;;
    --scenario) arm_need "$@"; scenario=$2; shift 2 ;;
    --seed) arm_need "$@"; seed=$2; shift 2 ;;
    --out) arm_need "$@"; out=$(arm_abspath "$2"); shift 2 ;;
    --interval) arm_need "$@"; interval=$2; shift 2 ;;
    --warmup) arm_need "$@"; warmup=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -uo/p' "$SELF" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) arm_usage "unknown option '$1'" ;;
  esac
done
arm_int --missions "$missions" 1 1000000
arm_int --seed "$seed" 0 999999999999999999
arm_int --warmup "$warmup" 0 1000000
arm_int --interval "$interval" 1 3600
if [ -f "$(arm_abspath "$scenario")" ]; then scn_file=$(arm_abspath "$scenario")
else scn_file=$REPO/scenarios/$scenario.scn; fi
[ -f "$scn_file" ] || arm_usage "--scenario: no scenario '$scenario' (a file, or a name in scenarios/)"

# the output folder is removed and made again: only when it is absent, empty or a soak's
if [ -d "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ] && [ ! -f "$out/.soak_output" ]; then
  arm_usage "--out $out: not empty and not written by soak.sh (nothing removed)"
fi

if [ -z "${ARM_SOAK_INNER:-}" ]; then
  for p in armchair-sim armchair-planner armchair-robot; do
    [ -x "$BIN/$p" ] || { echo "soak: $BIN/$p missing (run make)" >&2; exit 1; }
  done
  unshare -rn true 2>/dev/null || { echo "soak: cannot create a private network namespace" >&2; exit 1; }
  ARM_SOAK_INNER=1 exec unshare -rn "$SELF" "${orig_args[@]}"
fi
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo ||
  { echo "soak: cannot set up loopback multicast" >&2; exit 1; }
URL="udpm://239.255.76.67:7667?ttl=0"

desc=$("$BIN/armchair-sim" --scenario "$scn_file" --describe) || exit 2
n_robots=$(sed -n 's/^n_robots=//p' <<<"$desc")
human_table=$(sed -n 's/^human_table=//p' <<<"$desc")
airl_table=$(sed -n 's/^airl_table=//p' <<<"$desc")
rm -rf "$out" && mkdir -p "$out" && : >"$out/.soak_output"

declare -A PID=()
cleanup() {
  local n p t
  for n in "${!PID[@]}"; do kill -TERM "${PID[$n]}" 2>/dev/null; done
  for n in "${!PID[@]}"; do
    p=${PID[$n]}; t=0
    while kill -0 "$p" 2>/dev/null && [ $t -lt 50 ]; do sleep 0.1; t=$((t + 1)); done
    kill -KILL "$p" 2>/dev/null
  done
  wait 2>/dev/null
  PID=()
}
trap cleanup EXIT
trap 'echo "soak: interrupted" >&2; exit 1' INT TERM

group_users() { awk '$1 == "434CFFEF" { s += $2 } END { print s + 0 }' /proc/net/igmp 2>/dev/null; }

# the soak's key (docs/SECURITY.md): fresh, mode 0600, every message signed
(umask 077 && od -An -v -N32 -tx1 /dev/urandom | tr -d ' \n' >"$out/mission.key")
"${ARM_BOUND[@]}" "$BIN/armchair-planner" --scenario "$scn_file" --table "$airl_table" --robots "$n_robots" \
    --deterministic --lcm-url "$URL" --key "$out/mission.key" 2>"$out/planner.log" &
PID[planner]=$!
for ((i = 1; i <= n_robots; i++)); do
  "${ARM_BOUND[@]}" "$BIN/armchair-robot" --id "$i" --lcm-url "$URL" --scenario "$scn_file" \
      --key "$out/mission.key" 2>"$out/robot$i.log" &
  PID[robot$i]=$!
done
t=0
while [ "$(group_users)" -lt $((1 + n_robots)) ] && [ $t -lt 100 ]; do sleep 0.1; t=$((t + 1)); done
[ "$(group_users)" -ge $((1 + n_robots)) ] || { echo "soak: the peers do not listen" >&2; exit 1; }

"${ARM_BOUND[@]}" "$BIN/armchair-sim" --scenario "$scn_file" --table "$human_table" --seed "$seed" --lockstep \
    --missions "$missions" --lcm-url "$URL" --summary "$out/last_summary.json" \
    --key "$out/mission.key" \
    >"$out/missions.txt" 2>"$out/sim.log" &
PID[sim]=$!
sim_pid=${PID[sim]}
echo "soak: $missions missions of $(basename "$scn_file" .scn) from seed $seed, $n_robots robots," \
     "output $out"

sample() { # one line per process: time, missions done, name, VmRSS kB, fds
  local now=$1 done_n n p rss fds
  done_n=$(grep -c . "$out/missions.txt" 2>/dev/null)
  for n in "${!PID[@]}"; do
    p=${PID[$n]}
    [ -r "/proc/$p/status" ] || continue
    rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$p/status" 2>/dev/null)
    fds=$(ls "/proc/$p/fd" 2>/dev/null | wc -l)
    [ -n "$rss" ] && printf '%s\t%s\t%s\t%s\t%s\n' "$now" "$done_n" "$n" "$rss" "$fds"
  done
}
printf 'seconds\tmissions_done\tprocess\tvmrss_kb\tfds\n' >"$out/samples.tsv"
t0=$SECONDS
while kill -0 "$sim_pid" 2>/dev/null; do
  sample $((SECONDS - t0)) >>"$out/samples.tsv"
  for ((w = 0; w < interval * 10 && $(kill -0 "$sim_pid" 2>/dev/null && echo 1 || echo 0); w++)); do
    sleep 0.1
  done
done
wait "$sim_pid"; sim_rc=$?
unset "PID[sim]"
sample $((SECONDS - t0)) >>"$out/samples.tsv" # the peers after the last mission
elapsed=$((SECONDS - t0))
dead=""
for n in "${!PID[@]}"; do kill -0 "${PID[$n]}" 2>/dev/null || dead+="$n "; done
cleanup

done_n=$(grep -c "reached F\|max steps" "$out/missions.txt")
PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
"${ARM_BOUND[@]}" "$PY" - "$out/samples.tsv" "$warmup" "$missions" "$done_n" "$elapsed" "$sim_rc" "$dead" \
    >"$out/soak.md" <<'EOF'
import csv, sys
path, warmup, missions, done, elapsed, sim_rc, dead = sys.argv[1:8]
warmup, missions, done = int(warmup), int(missions), int(done)
rows = list(csv.DictReader(open(path), delimiter="\t"))
procs = sorted({r["process"] for r in rows}, key=lambda p: (p != "sim", p != "planner", p))
ok = done == missions and int(sim_rc) == 0 and not dead.strip()
print(f"{done}/{missions} missions completed in {elapsed} s (sim exit {sim_rc}); "
      f"processes that died: {dead.strip() or 'none'}\n")
print("| process | samples | VmRSS first (kB) | after mission %d (kB) | last (kB) | max (kB) | growth after warm-up (kB) | fds min | fds max |" % warmup)
print("|---|---|---|---|---|---|---|---|---|")
for p in procs:
    rs = [r for r in rows if r["process"] == p]
    if not rs:
        continue
    rss = [int(r["vmrss_kb"]) for r in rs]
    fds = [int(r["fds"]) for r in rs]
    ref = next((int(r["vmrss_kb"]) for r in rs if int(r["missions_done"]) >= warmup), rss[0])
    growth = rss[-1] - ref
    flat = growth <= 1024 + 0.02 * ref
    same_fds = min(fds) == max(fds)
    ok = ok and flat and same_fds
    print(f"| {p} | {len(rs)} | {rss[0]} | {ref} | {rss[-1]} | {max(rss)} | {growth:+d}{'' if flat else ' (GREW)'} | {min(fds)} | {max(fds)}{'' if same_fds else ' (CHANGED)'} |")
print("\nverdict:", "flat (RSS within 1 MiB + 2 % after warm-up, fds constant)" if ok else "NOT FLAT or incomplete")
sys.exit(0 if ok else 1)
EOF
rc=$?
cat "$out/soak.md"
exit $rc
