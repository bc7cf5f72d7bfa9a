#!/usr/bin/env bash
# The campaign of issue #12 (docs/CAMPAIGN.md "Configurations and ablation", "Deviation"):
# every configuration as its own campaign (scripts/campaign_parallel.sh) in a folder of
# OUT, then the suite's tables (scripts/campaign_aggregate.py --suite).
#
# usage: scripts/campaign_suite.sh main|ablation|deviation|all [--missions N]
#            [--ablation-missions N] [--deviation-missions N] [--seed BASE] [--shards S]
#            [--jobs J] [--out OUT] [--epsilons "0.1 0.2 0.4"] [--no-aggregate]
#            [-- CAMPAIGN_ARGS...]
#
#   main       OUT/paper   --model paper: ARMCHAIR, open-loop, no support (the paper as
#                          printed; Tables 2 and 3)
#              OUT/ours    the default model: the same three methods
#   ablation   OUT/ours-without-<switch>: ARMCHAIR with one addition of ours switched off,
#              for each switch of planner.h (continuous, sampled-retry, shifted-fallback,
#              cut-connectivity, self-loop-guard, human-link-prev, sampled-check)
#   deviation  OUT/deviation/eps-<E>/{paper,ours}: the human takes an epsilon-random action
#              (armchair-campaign --human-epsilon E); paper: ARMCHAIR; ours: ARMCHAIR,
#              open-loop, no support. Epsilon 0 is the main rows (same seeds, same rows).
#   all        the three, in this order.
# Then campaign_aggregate.py --suite OUT (OUT/suite.md: the README's campaign tables) and,
# for deviation, scripts/campaign_deviation.py OUT (OUT/deviation/*.png).
# Defaults: 1000 missions for the main rows, 200 for the ablation and the deviation
# points, seed 1, 10 shards, -j $(nproc), OUT = out/campaign/full. Rerunning resumes.
# Every argument is checked before anything starts (exit 2); relative paths (--out) are the
# caller's; the campaigns and the aggregation die with the script (scripts/lib_cli.sh).
set -euo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=campaign_suite
. "$(dirname "$SELF")/lib_cli.sh"
cd "$(dirname "$SELF")/.."
what=${1:-}; [ $# -gt 0 ] && shift
case "$what" in main|ablation|deviation|all) ;; *)
  [ "$what" = "-h" ] || [ "$what" = "--help" ] && { sed -n '2,/^set -euo/p' "$SELF" | sed '$d; s/^# \{0,1\}//'; exit 0; }
  arm_usage "first argument: main, ablation, deviation or all" ;;
esac
missions=1000; abl_missions=200; dev_missions=200; seed=1; shards=10
jobs=$(nproc 2>/dev/null || echo 2); out=out/campaign/full; epsilons="0.1 0.2 0.4"; aggregate=1
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --missions) arm_need "$@"; missions=$2; shift 2 ;;
    --ablation-missions) arm_need "$@"; abl_missions=$2; shift 2 ;;
    --deviation-missions) arm_need "$@"; dev_missions=$2; shift 2 ;;
    --seed) arm_need "$@"; seed=$2; shift 2 ;;
    --shards) arm_need "$@"; shards=$2; shift 2 ;;
    --jobs) arm_need "$@"; jobs=$2; shift 2 ;;
    --out) arm_need "$@"; out=$(arm_abspath "$2"); shift 2 ;;
    --epsilons) arm_need "$@"; epsilons=$2; shift 2 ;;
    --no-aggregate) aggregate=0; shift ;;
    --) shift; extra=("$@"); break ;;
    *) arm_usage "unknown option '$1'" ;;
  esac
done
arm_int --missions "$missions" 1 100000000
arm_int --ablation-missions "$abl_missions" 1 100000000
arm_int --deviation-missions "$dev_missions" 1 100000000
arm_int --seed "$seed" 0 999999999999999999
arm_int --shards "$shards" 1 100000
arm_int --jobs "$jobs" 1 4096
for e in $epsilons; do
  [[ "$e" =~ ^(0(\.[0-9]+)?|1(\.0*)?)$ ]] || arm_usage "--epsilons: '$e' is not a number in [0, 1]"
done
PY=${PY:-.venv/bin/python}; [ -x "$PY" ] || PY=python3
SWITCHES="continuous sampled-retry shifted-fallback cut-connectivity self-loop-guard human-link-prev sampled-check"

run() {  # run DIR MISSIONS METHODS CAMPAIGN_ARGS...
  local dir=$1 n=$2 meths=$3; shift 3
  "${ARM_BOUND[@]}" scripts/campaign_parallel.sh --missions "$n" --seed "$seed" --shards "$shards" --jobs "$jobs" \
    --out "$dir" --methods "$meths" --no-aggregate --quiet -- "$@" "${extra[@]+"${extra[@]}"}"
}

if [ "$what" = main ] || [ "$what" = all ]; then
  run "$out/paper" "$missions" "armchair open-loop no-support" --model paper
  run "$out/ours" "$missions" "armchair open-loop no-support" --model ours
fi
if [ "$what" = ablation ] || [ "$what" = all ]; then
  for sw in $SWITCHES; do
    run "$out/ours-without-$sw" "$abl_missions" armchair --model ours --without "$sw"
  done
fi
if [ "$what" = deviation ] || [ "$what" = all ]; then
  for e in $epsilons; do
    run "$out/deviation/eps-$e/paper" "$dev_missions" armchair --model paper --human-epsilon "$e"
    run "$out/deviation/eps-$e/ours" "$dev_missions" "armchair open-loop no-support" \
      --model ours --human-epsilon "$e"
  done
fi
if [ $aggregate -eq 1 ]; then
  "${ARM_BOUND[@]}" "$PY" scripts/campaign_aggregate.py --suite "$out" --quiet
  if [ "$what" = deviation ] || [ "$what" = all ]; then
    "${ARM_BOUND[@]}" "$PY" scripts/campaign_deviation.py "$out" --missions "$dev_missions"
  fi
fi
