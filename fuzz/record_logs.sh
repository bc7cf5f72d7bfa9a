#!/usr/bin/env bash
# Record short LCM logs of real missions for the fuzz seed corpora (fuzz/make_corpus.py --log).
#   fuzz/record_logs.sh [OUTDIR]     (default build/fuzz/logs; needs `make all`)
# 1. no robot support, lockstep, written by the sim itself through LCM's file provider
#    (TEAM_STATE, MISSION_EVENT, MISSION_SUMMARY; no network at all);
# 2. two robots: armchair-sim, one armchair-robot per robot, armchair-planner when it has
#    been built, and lcm-logger, inside a private network namespace (unshare -n) whose only
#    interface is loopback with the multicast route on it: nothing leaves the machine.
#    Lockstep when a planner runs, else real time (no PLAN then; the robots hold).
# All unsigned (--insecure): the corpora hold the plain encoded messages (docs/SECURITY.md).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/fuzz/logs}
mkdir -p "$out"
out=$(cd "$out" && pwd)
bin=build/bin
rm -f "$out"/*.log

"$bin"/armchair-sim --scenario scenarios/env1_sparse.scn --no-robots --seed 3 --mission-id 77 \
  --insecure --lcm-url "file://$out/no_support.log?mode=w" >/dev/null 2>&1 || echo "record_logs: no-support mission failed" >&2

if ! command -v unshare >/dev/null || ! command -v lcm-logger >/dev/null; then
  echo "record_logs: no unshare or lcm-logger: only the no-support log" >&2; exit 0
fi
timeout 120 unshare -n bash -c '
  set -u
  out=$1; bin=$2
  ip link set lo up && ip route add 224.0.0.0/4 dev lo || exit 3
  export LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0"
  lcm-logger -q "$out/robots.log" & logger=$!
  pids=()
  "$bin"/armchair-robot --id 1 --scenario scenarios/env2_grouped.scn --insecure >/dev/null 2>&1 & pids+=($!)
  "$bin"/armchair-robot --id 2 --scenario scenarios/env2_grouped.scn --insecure >/dev/null 2>&1 & pids+=($!)
  mode=(--realtime --max-steps 3)
  if [ -x "$bin"/armchair-planner ]; then
    tbl=data/tables/env2_grouped.airl.tbl
    [ -f "$tbl" ] || tbl=tests/data/tables/env2_grouped.heur.airl.tbl
    "$bin"/armchair-planner --scenario scenarios/env2_grouped.scn --table "$tbl" \
      --deterministic --insecure >"$out/planner.txt" 2>&1 & pids+=($!)
    mode=(--lockstep --max-steps 6 --peer-timeout-s 20 --retry-s 1)
  fi
  sleep 1
  "$bin"/armchair-sim --scenario scenarios/env2_grouped.scn "${mode[@]}" --seed 5 --mission-id 78 --insecure \
    >"$out/sim.txt" 2>&1 || { echo "record_logs: robot mission failed:" >&2; tail -3 "$out/sim.txt" >&2; }
  sleep 0.3
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  kill -INT $logger; wait' _ "$out" "$bin" || echo "record_logs: namespace run failed" >&2
ls -1 "$out"/*.log
