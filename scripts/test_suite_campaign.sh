#!/usr/bin/env bash
# The quick campaign (make campaign-quick; suite "campaign" of make test): a small, seeded
# campaign of both environments and the three methods, and what must hold whatever the
# human does (docs/CAMPAIGN.md "Quick campaign"):
#   1. the same seed gives the same rows (two independent single-process runs);
#   2. a resumed run (stopped half-way, a torn last row) equals an uninterrupted one;
#   3. merged shards equal one run: GNU parallel over 2 shards per group
#      (scripts/campaign_parallel.sh) gives the rows and the table of the single run;
#      the Slurm array script's tasks, run here, give them too;
#   4. metrics recomputed from mission logs equal the runner's: a sample of the campaign's
#      missions is run again as separate processes over LCM (scripts/run_mission.sh) and
#      its summary and the metrics scripts/mission_log.py recomputes from the log must
#      equal the campaign row;
#   5. ARMCHAIR has no disconnection on any mission where no plan fell back; robots add
#      targets over no support (and row sanity).
#   6. the paper configuration (--model paper, docs/PLANNER_MODEL.md): the same campaign,
#      its no-support rows equal ours (the model is the planner's only), its worst robot
#      missions replayed over LCM (armchair-planner --model paper) equal their rows, and
#      the invariants of 5 adapted (the no-disconnection one is reported, not asserted:
#      the paper's printed human-link index gives no guarantee, docs/CAMPAIGN.md).
#   7. scripts/campaign_mechanisms.py on both configurations: 5 missions of every group
#      replayed with a trajectory dump equal their rows, and pi_hat's prediction recomputed
#      from the table equals every plan's n_pred.
# Knobs: QUICK_MISSIONS (default 30), QUICK_SEED (default 1000), QUICK_OUT
# (default out/campaign/quick), QUICK_LCM=0 skips step 4 (no LCM on this machine).
# Prints "suite-campaign: N passed, N failed"; exit status non-zero on a failure.
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
export PYTHONPATH="$PWD/offline:$PWD/build/lcmgen/python:$PWD/scripts${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg

N=${QUICK_MISSIONS:-30}
SEED=${QUICK_SEED:-1000}
OUT=${QUICK_OUT:-out/campaign/quick}
LCM_CHECK=${QUICK_LCM:-1}
BIN=build/bin/armchair-campaign
PY=.venv/bin/python; [ -x "$PY" ] || PY=python3
SCENARIOS="env1_sparse env2_grouped"
METHODS="armchair open-loop no-support"
passed=0; failed=0

ok() { echo "ok   $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1"; failed=$((failed + 1)); }
check() {  # check NAME CMD...: passes when CMD exits 0 (its output is shown on failure)
  local name=$1 out; shift
  if out=$("$@" 2>&1); then ok "$name"; grep '^note:' <<<"$out" | sed 's/^/     /'
  else fail "$name"; sed 's/^/     /' <<<"$out" | head -n 20; fi
}
finish() { echo "suite-campaign: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

if [ ! -x "$BIN" ]; then fail "build: $BIN missing (make $BIN)"; finish; fi
rm -rf "$OUT"; mkdir -p "$OUT/bin"
# Every step runs one snapshot of the program (a rebuild of the checkout meanwhile, by
# someone else's make, must not change the rows half-way).
cp "$BIN" "$OUT/bin/armchair-campaign"; BIN=$OUT/bin/armchair-campaign
run_single() {  # run_single DIR MISSIONS [ARGS]: every scenario and method, one process each
  local dir=$1 n=$2 s m; shift 2
  for s in $SCENARIOS; do for m in $METHODS; do
    "$BIN" --scenario "scenarios/$s.scn" --method "$m" --missions "$n" --seed "$SEED" \
      --out "$dir" --quiet "$@" || return 1
  done; done
}
t0=$SECONDS

# ---- 1. same seed, same rows ------------------------------------------------------------
check "single run A: $N missions x 2 environments x 3 methods, seed $SEED" run_single "$OUT/single" "$N"
check "single run B (independent process)" run_single "$OUT/repeat" "$N"
check "same seed gives the same rows (A = B)" "$PY" scripts/campaign_checks.py same-rows "$OUT/single" "$OUT/repeat"

# ---- 2. resume ------------------------------------------------------------------------------
half=$(( N / 2 ))
resume() {
  run_single "$OUT/resumed" "$half" || return 1
  local f
  for f in "$OUT"/resumed/*.csv; do  # tear the last row, as a kill during a write would
    head -c -7 "$f" > "$f.tmp" && mv "$f.tmp" "$f"
  done
  run_single "$OUT/resumed" "$N"
}
check "resumed run: $half missions, torn last rows, rerun to $N" resume
check "the resumed run equals the uninterrupted one" "$PY" scripts/campaign_checks.py same-rows "$OUT/resumed" "$OUT/single"
rerun_noop() {  # a rerun of a finished campaign runs nothing and changes nothing
  local before after
  before=$(cat "$OUT"/single/*.csv | md5sum)
  run_single "$OUT/single" "$N" || return 1
  after=$(cat "$OUT"/single/*.csv | md5sum)
  [ "$before" = "$after" ]
}
check "a rerun of a finished campaign adds nothing" rerun_noop
refuse() {  # another base seed into the same folder is refused (exit 2), the file untouched
  "$BIN" --scenario scenarios/env1_sparse.scn --method no-support --missions "$N" \
    --seed $((SEED + 1)) --out "$OUT/single" --quiet 2>/dev/null
  [ $? -eq 2 ]
}
check "a different configuration is refused in the same folder" refuse

# ---- 3. shards: GNU parallel and the Slurm array script -----------------------------------
check "GNU parallel: 2 shards per group, 2 jobs (scripts/campaign_parallel.sh)" \
  scripts/campaign_parallel.sh --missions "$N" --seed "$SEED" --shards 2 --jobs 2 \
    --out "$OUT/parallel" --resamples 2000 --quiet --bin "$BIN"
check "merged shards equal the single run (rows)" "$PY" scripts/campaign_checks.py same-rows "$OUT/parallel/merged.csv" "$OUT/single"
check "aggregate the single run" "$PY" scripts/campaign_aggregate.py "$OUT/single" --resamples 2000 --expect-missions "$N" --quiet
check "merged shards equal the single run (table.csv)" "$PY" scripts/campaign_checks.py same-table "$OUT/parallel/table.csv" "$OUT/single/table.csv"
check "the aggregation wrote table.md, table.csv, merged.csv, figure.png" \
  test -s "$OUT/single/table.md" -a -s "$OUT/single/table.csv" -a -s "$OUT/single/merged.csv" -a -s "$OUT/single/figure.png"
slurm_n=$(( N < 6 ? N : 6 ))
check "Slurm array tasks run here (scripts/campaign_slurm.sh local, 3 shards, $slurm_n missions)" \
  env CAMPAIGN_BIN="$BIN" scripts/campaign_slurm.sh local --missions "$slurm_n" --seed "$SEED" --shards 3 --out "$OUT/slurm"
check "the Slurm tasks' merged rows equal the single run" "$PY" scripts/campaign_checks.py same-rows "$OUT/slurm/merged.csv" "$OUT/single" --first "$slurm_n"

# ---- 4. mission logs: the same missions over LCM, metrics recomputed from the logs --------
if [ "$LCM_CHECK" = 1 ]; then
  lcm_opts=()
  unshare -rn true 2>/dev/null || lcm_opts=(--host-lcm)
  picks=$("$PY" scripts/campaign_checks.py pick "$OUT/single")
  while read -r s m seed; do
    [ -n "$s" ] || continue
    d="$OUT/lcm/$s-$m-s$seed"
    check "LCM run of $s/$m seed $seed: log check agrees (scripts/run_mission.sh)" \
      scripts/run_mission.sh --scenario "$s" --method "$m" --seed "$seed" --out "$d" \
        --no-build --no-figures --timeout 300 "${lcm_opts[@]+"${lcm_opts[@]}"}"
    check "campaign row of $s/$m seed $seed = LCM summary = metrics recomputed from the log" \
      "$PY" scripts/campaign_checks.py against-run "$OUT/single" "$s" "$m" "$seed" "$d"
  done <<<"$picks"
else
  echo "skip mission-log checks (QUICK_LCM=0)"
fi

# ---- 5. what must hold whatever the human does --------------------------------------------
check "ARMCHAIR: no disconnection without a fallback; robots add targets; row sanity" \
  "$PY" scripts/campaign_checks.py invariants "$OUT/single"

# ---- 6. the paper configuration --------------------------------------------------------------
check "paper configuration: $N missions x 2 environments x 3 methods (--model paper)" \
  run_single "$OUT/paper" "$N" --model paper
check "paper: no-support rows equal ours (the model changes the planner only)" \
  "$PY" scripts/campaign_checks.py same-rows "$OUT/paper" "$OUT/single" --methods no-support
check "paper: the rows differ from ours for ARMCHAIR (the switches reach the planner)" \
  "$PY" scripts/campaign_checks.py differ "$OUT/paper" "$OUT/single" --methods armchair
if [ "$LCM_CHECK" = 1 ]; then
  picks=$("$PY" scripts/campaign_checks.py pick "$OUT/paper" --worst-only)
  while read -r s m seed; do
    [ -n "$s" ] || continue
    d="$OUT/lcm-paper/$s-$m-s$seed"
    check "paper: LCM run of $s/$m seed $seed (armchair-planner --model paper): log check agrees" \
      scripts/run_mission.sh --scenario "$s" --method "$m" --seed "$seed" --out "$d" --model paper \
        --no-build --no-figures --timeout 300 "${lcm_opts[@]+"${lcm_opts[@]}"}"
    check "paper: campaign row of $s/$m seed $seed = LCM summary = metrics recomputed from the log" \
      "$PY" scripts/campaign_checks.py against-run "$OUT/paper" "$s" "$m" "$seed" "$d"
  done <<<"$picks"
fi
check "paper: robots add targets; row sanity (disconnections without a fallback reported)" \
  "$PY" scripts/campaign_checks.py invariants "$OUT/paper" --model paper

# ---- 7. the mechanisms script on both configurations ---------------------------------------
check "mechanisms: replays of both configurations equal their rows, Algorithm 1 recomputed equals every plan's n_pred (scripts/campaign_mechanisms.py)" \
  "$PY" scripts/campaign_mechanisms.py "$OUT" --config ours="$OUT/single" --config paper="$OUT/paper" \
    --out "$OUT/mechanisms" --replay 5 --jobs 2 --resamples 500 --quiet

echo "quick campaign: $N missions per method and environment, seed $SEED, $((SECONDS - t0)) s; table in $OUT/single/table.md"
finish
