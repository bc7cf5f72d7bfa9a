#!/usr/bin/env bash
#SBATCH --job-name=armchair-campaign
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=512M
#SBATCH --time=02:00:00
# An ARMCHAIR campaign as a Slurm job array (docs/CAMPAIGN.md "Scale-out").
#
# usage: scripts/campaign_slurm.sh submit [--missions N] [--seed BASE] [--shards S]
#            [--out DIR] [--scenarios "..."] [--methods "..."] [--max-running K]
#            [--partition P] [--time HH:MM:SS] [-- CAMPAIGN_ARGS...]
#        scripts/campaign_slurm.sh local [same options]     (no Slurm: runs every array task
#            here, one after the other, with SLURM_ARRAY_TASK_ID set, then the merge)
#        scripts/campaign_slurm.sh tasks [same options]     (prints the task -> shard map)
#
#   submit: one array task per (method, scenario, shard) — T = methods x scenarios x S
#   tasks, `sbatch --array=0-(T-1)%K` — then a merge job that runs after every task
#   succeeded (--dependency=afterok) and writes the tables (campaign_aggregate.py).
#   Each task is armchair-campaign --shard k/S, i.e. about N/S missions in one process:
#   short runs packed into few tasks, as HPC sites ask (keep T under MaxArraySize and
#   the submission rate low). Task t: method = t / (n_scenarios S), scenario =
#   (t / S) mod n_scenarios, shard = t mod S. The checkout (built: make) and DIR must be
#   on a file system every node sees. A failed or cancelled task is rerun by submitting
#   again: tasks skip the missions already in their row files.
#   Parameters travel to the tasks in CAMPAIGN_* environment variables (--export). The
#   tasks run a snapshot of the program, DIR/bin/armchair-campaign, copied at submission
#   (a rebuild of the checkout meanwhile does not reach them); a resubmission with another
#   build is refused unless --new-build.
set -euo pipefail

# Inside a job sbatch runs a spooled copy of this file: use the checkout it was submitted
# from (submit mode calls sbatch from the checkout's root).
if [ -n "${SLURM_JOB_ID:-}" ] && [ -n "${SLURM_SUBMIT_DIR:-}" ]; then
  cd "$SLURM_SUBMIT_DIR"
else
  cd "$(dirname "$0")/.."
fi

CAMPAIGN_MISSIONS=${CAMPAIGN_MISSIONS:-1000}
CAMPAIGN_SEED=${CAMPAIGN_SEED:-1}
CAMPAIGN_SHARDS=${CAMPAIGN_SHARDS:-10}
CAMPAIGN_OUT=${CAMPAIGN_OUT:-out/campaign/slurm}
CAMPAIGN_SCENARIOS=${CAMPAIGN_SCENARIOS:-"env1_sparse env2_grouped"}
CAMPAIGN_METHODS=${CAMPAIGN_METHODS:-"armchair open-loop no-support"}
CAMPAIGN_EXTRA=${CAMPAIGN_EXTRA:-}
CAMPAIGN_BIN=${CAMPAIGN_BIN:-build/bin/armchair-campaign}

mode=${1:-}
if [ -n "$mode" ]; then shift; fi
max_running=50; partition=""; timelimit=""; new_build=0
while [ $# -gt 0 ]; do
  case "$1" in
    --missions) CAMPAIGN_MISSIONS=$2; shift 2 ;;
    --seed) CAMPAIGN_SEED=$2; shift 2 ;;
    --shards) CAMPAIGN_SHARDS=$2; shift 2 ;;
    --out) CAMPAIGN_OUT=$2; shift 2 ;;
    --scenarios) CAMPAIGN_SCENARIOS=$2; shift 2 ;;
    --methods) CAMPAIGN_METHODS=$2; shift 2 ;;
    --max-running) max_running=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) timelimit=$2; shift 2 ;;
    --new-build) new_build=1; shift ;;
    --) shift; CAMPAIGN_EXTRA="$*"; break ;;
    *) echo "campaign_slurm: unknown option '$1'" >&2; exit 2 ;;
  esac
done
read -r -a SCNS <<<"$CAMPAIGN_SCENARIOS"
read -r -a METHS <<<"$CAMPAIGN_METHODS"
S=$CAMPAIGN_SHARDS
T=$(( ${#METHS[@]} * ${#SCNS[@]} * S ))

task_args() {  # task id -> "scenario method shard"
  local t=$1
  echo "${SCNS[$(( (t / S) % ${#SCNS[@]} ))]} ${METHS[$(( t / (S * ${#SCNS[@]}) ))]} $(( t % S ))"
}

run_task() {
  local t=$1 scn meth k
  read -r scn meth k <<<"$(task_args "$t")"
  # shellcheck disable=SC2086  # CAMPAIGN_EXTRA is a word list by design
  "$CAMPAIGN_BIN" --scenario "scenarios/$scn.scn" --method "$meth" --shard "$k/$S" \
    --missions "$CAMPAIGN_MISSIONS" --seed "$CAMPAIGN_SEED" --out "$CAMPAIGN_OUT" \
    $CAMPAIGN_EXTRA
}

snapshot() {  # copy the program into the campaign folder; tasks run the copy
  local snap="$CAMPAIGN_OUT/bin/armchair-campaign"
  mkdir -p "$CAMPAIGN_OUT/bin"
  if [ -f "$snap" ] && ! cmp -s "$CAMPAIGN_BIN" "$snap"; then
    if [ "$new_build" -eq 0 ]; then
      echo "campaign_slurm: $CAMPAIGN_BIN differs from this campaign's build ($snap);" \
           "--new-build to continue with it (rows of two builds), or another --out" >&2
      exit 2
    fi
    echo "campaign_slurm: warning: --new-build: the rows of $CAMPAIGN_OUT will mix builds" >&2
  fi
  if [ "$CAMPAIGN_BIN" != "$snap" ]; then cp "$CAMPAIGN_BIN" "$snap.tmp" && mv "$snap.tmp" "$snap"; fi
  CAMPAIGN_BIN=$snap
}

merge() {
  local py=.venv/bin/python
  [ -x "$py" ] || py=python3
  "$py" scripts/campaign_aggregate.py "$CAMPAIGN_OUT" --expect-missions "$CAMPAIGN_MISSIONS" "$@"
}

export CAMPAIGN_MISSIONS CAMPAIGN_SEED CAMPAIGN_SHARDS CAMPAIGN_OUT CAMPAIGN_SCENARIOS \
       CAMPAIGN_METHODS CAMPAIGN_EXTRA CAMPAIGN_BIN

case "$mode" in
  submit)
    command -v sbatch >/dev/null || { echo "campaign_slurm: sbatch not found" >&2; exit 2; }
    [ -x "$CAMPAIGN_BIN" ] || { echo "campaign_slurm: $CAMPAIGN_BIN not built (make)" >&2; exit 2; }
    mkdir -p "$CAMPAIGN_OUT/slurm-logs"
    snapshot
    export CAMPAIGN_BIN
    extra=()
    [ -n "$partition" ] && extra+=(--partition "$partition")
    [ -n "$timelimit" ] && extra+=(--time "$timelimit")
    jid=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" --array="0-$((T - 1))%$max_running" \
          --export=ALL --output="$CAMPAIGN_OUT/slurm-logs/%A_%a.out" "$0" task)
    mid=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" --dependency="afterok:${jid%%;*}" \
          --job-name=armchair-campaign-merge --export=ALL \
          --output="$CAMPAIGN_OUT/slurm-logs/merge_%j.out" "$0" merge)
    echo "campaign_slurm: array job $jid ($T tasks, at most $max_running running), merge job $mid; tables in $CAMPAIGN_OUT/table.md"
    ;;
  task)
    [ -n "${SLURM_ARRAY_TASK_ID:-}" ] || { echo "campaign_slurm: task mode needs SLURM_ARRAY_TASK_ID" >&2; exit 2; }
    [ "$SLURM_ARRAY_TASK_ID" -lt "$T" ] || { echo "campaign_slurm: task $SLURM_ARRAY_TASK_ID >= $T" >&2; exit 2; }
    run_task "$SLURM_ARRAY_TASK_ID"
    ;;
  merge)
    merge
    ;;
  local)
    snapshot
    CAMPAIGN_EXTRA="$CAMPAIGN_EXTRA --quiet"
    for ((t = 0; t < T; t++)); do
      SLURM_ARRAY_TASK_ID=$t run_task "$t"
    done
    merge --quiet
    ;;
  tasks)
    for ((t = 0; t < T; t++)); do echo "$t $(task_args "$t")"; done
    ;;
  *)
    sed -n '6,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
    [ -z "$mode" ] || [ "$mode" = "-h" ] || [ "$mode" = "--help" ] || exit 2
    ;;
esac
