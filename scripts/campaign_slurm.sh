#!/usr/bin/env bash
#SBATCH --job-name=armchair-campaign
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=512M
#SBATCH --time=02:00:00
# An ARMCHAIR campaign as a Slurm job array (docs/CAMPAIGN.md "Scale-out").
#
# usage: scripts/campaign_slurm.sh submit [--missions N] [--seed BASE] [--shards S]
#            [--out DIR] [--scenarios "..."] [--methods "..."] [--max-running K]
#            [--partition P] [--time HH:MM:SS] [--sbatch "ARGS"] [--all-tasks]
#            [--wait [--timeout S]] [-- CAMPAIGN_ARGS...]     (--timeout: seconds, 0 = none)
#        scripts/campaign_slurm.sh wait [--out DIR] [--timeout S]   (waits for the last
#            submission of DIR, reports failed or cancelled tasks; exit 0 when the
#            tables are written)
#        scripts/campaign_slurm.sh local [same options]     (no Slurm: runs every array task
#            here, one after the other, with SLURM_ARRAY_TASK_ID set, then the merge)
#        scripts/campaign_slurm.sh tasks [same options]     (prints the task -> shard map)
#
#   submit: one array task per (method, scenario, shard) — T = methods x scenarios x S
#   tasks, `sbatch --array=0-(T-1)%K` — then a merge job that runs after every task
#   succeeded (--dependency=afterok) and writes the tables (campaign_aggregate.py).
#   Only the tasks whose row file is not complete are submitted (a resubmission after a
#   failed or cancelled task runs just those; --all-tasks submits every task); a merge
#   job of an earlier submission still pending is cancelled. Each submission is one
#   line "array_job merge_job task_list" in DIR/slurm-jobs.txt. --sbatch passes more
#   options to both sbatch calls (--account, --qos ...).
#   Each task is armchair-campaign --shard k/S, i.e. about N/S missions in one process:
#   short runs packed into few tasks, as HPC sites ask (keep T under MaxArraySize and
#   the submission rate low). Task t: method = t / (n_scenarios S), scenario =
#   (t / S) mod n_scenarios, shard = t mod S. The checkout (built: make) and DIR must be
#   on a file system every node sees. A failed or cancelled task is rerun by submitting
#   again: tasks skip the missions already in their row files.
#   Parameters travel to the tasks in CAMPAIGN_* environment variables (--export). The
#   tasks run a snapshot of the program, DIR/bin/armchair-campaign, copied at submission
#   (a rebuild of the checkout meanwhile does not reach them); a resubmission with another
#   build is refused unless --new-build. Relative paths (--out, CAMPAIGN_BIN) are taken
#   from the directory the script is started in; the script works from any directory.
set -euo pipefail

# Inside a job sbatch runs a spooled copy of this file: use the checkout it was submitted
# from (CAMPAIGN_REPO, exported by submit; the submit directory for older submissions).
SCRIPT=$(readlink -f "$0")
CALLER_PWD=$PWD
mode=${1:-}
if { [ "$mode" = task ] || [ "$mode" = merge ]; } && [ -n "${SLURM_JOB_ID:-}" ]; then
  cd "${CAMPAIGN_REPO:-${SLURM_SUBMIT_DIR:?}}"
  CALLER_PWD=$PWD
else
  cd "$(dirname "$SCRIPT")/.."
fi
CAMPAIGN_REPO=$(pwd -P)
# (from the checkout: inside a job this file is slurm's spooled copy)
ARM_PROG=campaign_slurm
. "$CAMPAIGN_REPO/scripts/lib_cli.sh"
abspath() { case "$1" in /*) realpath -m -- "$1" ;; *) realpath -m -- "$CALLER_PWD/$1" ;; esac; }
case "$mode" in
  ""|-h|--help|submit|wait|task|merge|local|tasks) ;;
  *) arm_usage "unknown mode '$mode': submit, wait, local, tasks, task or merge" ;;
esac

CAMPAIGN_MISSIONS=${CAMPAIGN_MISSIONS:-1000}
CAMPAIGN_SEED=${CAMPAIGN_SEED:-1}
CAMPAIGN_SHARDS=${CAMPAIGN_SHARDS:-10}
CAMPAIGN_OUT=${CAMPAIGN_OUT:-$CAMPAIGN_REPO/out/campaign/slurm}
CAMPAIGN_SCENARIOS=${CAMPAIGN_SCENARIOS:-"env1_sparse env2_grouped"}
CAMPAIGN_METHODS=${CAMPAIGN_METHODS:-"armchair open-loop no-support"}
CAMPAIGN_EXTRA=${CAMPAIGN_EXTRA:-}
CAMPAIGN_BIN=${CAMPAIGN_BIN:-$CAMPAIGN_REPO/build/bin/armchair-campaign}

if [ -n "$mode" ]; then shift; fi
max_running=50; partition=""; timelimit=""; new_build=0; sbatch_args=""; all_tasks=0
do_wait=0; wait_timeout=0
while [ $# -gt 0 ]; do
  case "$1" in
    --missions) arm_need "$@"; CAMPAIGN_MISSIONS=$2; shift 2 ;;
    --seed) arm_need "$@"; CAMPAIGN_SEED=$2; shift 2 ;;
    --shards) arm_need "$@"; CAMPAIGN_SHARDS=$2; shift 2 ;;
    --out) arm_need "$@"; CAMPAIGN_OUT=$2; shift 2 ;;
    --scenarios) arm_need "$@"; CAMPAIGN_SCENARIOS=$2; shift 2 ;;
    --methods) arm_need "$@"; CAMPAIGN_METHODS=$2; shift 2 ;;
    --max-running) arm_need "$@"; max_running=$2; shift 2 ;;
    --partition) arm_need "$@"; partition=$2; shift 2 ;;
    --time) arm_need "$@"; timelimit=$2; shift 2 ;;
    --new-build) new_build=1; shift ;;
    --sbatch) arm_need "$@"; sbatch_args=$2; shift 2 ;;
    --all-tasks) all_tasks=1; shift ;;
    --wait) do_wait=1; shift ;;
    --timeout) arm_need "$@"; wait_timeout=$2; shift 2 ;;
    --) shift; CAMPAIGN_EXTRA="$*"; break ;;
    *) arm_usage "unknown option '$1'" ;;
  esac
done
case "$mode" in task|merge) ;; *)
  CAMPAIGN_OUT=$(abspath "$CAMPAIGN_OUT"); CAMPAIGN_BIN=$(abspath "$CAMPAIGN_BIN") ;; esac
for v in "$CAMPAIGN_MISSIONS" "$CAMPAIGN_SHARDS" "$max_running" "$wait_timeout"; do
  case $v in ''|*[!0-9]*) echo "campaign_slurm: '$v' is not a number (--missions, --shards, --max-running, --timeout)" >&2; exit 2 ;; esac
done
[ "$CAMPAIGN_SHARDS" -ge 1 ] || { echo "campaign_slurm: --shards must be at least 1" >&2; exit 2; }
read -r -a SCNS <<<"$CAMPAIGN_SCENARIOS"
read -r -a METHS <<<"$CAMPAIGN_METHODS"
S=$CAMPAIGN_SHARDS
T=$(( ${#METHS[@]} * ${#SCNS[@]} * S ))

task_args() {  # task id -> "scenario method shard"
  local t=$1
  echo "${SCNS[$(( (t / S) % ${#SCNS[@]} ))]} ${METHS[$(( t / (S * ${#SCNS[@]}) ))]} $(( t % S ))"
}

task_file() {  # task id -> its row file
  local scn meth k
  read -r scn meth k <<<"$(task_args "$1")"
  echo "$CAMPAIGN_OUT/$scn.$meth.shard-$k-of-$S.csv"
}

task_missing() {  # task id -> missions of its shard not yet in its row file (0: complete)
  local k f want have=0 nl com
  k=$(( $1 % S )); f=$(task_file "$1")
  want=$(( k < CAMPAIGN_MISSIONS ? (CAMPAIGN_MISSIONS - k + S - 1) / S : 0 ))
  if [ -f "$f" ]; then  # rows ending in a newline (a torn last row does not count)
    nl=$(tr -cd '\n' < "$f" | wc -c); com=$(grep -c '^#' "$f" || true)
    have=$(( nl - com - 1 )); [ "$have" -ge 0 ] || have=0
  fi
  echo $(( want > have ? want - have : 0 ))
}

ranges() {  # "0 1 2 5 7 8" -> "0-2,5,7-8"
  awk '{ for (i = 1; i <= NF; i++) { if (i > 1 && $i == p + 1) { p = $i; continue }
         if (i > 1) o = o (s == p ? s : s "-" p) ","; s = p = $i }
         if (NF) o = o (s == p ? s : s "-" p); print o }' <<<"$*"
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

job_field() {  # job_field "scontrol -o line" Key -> value
  tr ' ' '\n' <<<"$1" | sed -n "s/^$2=//p" | head -n 1
}

wait_campaign() {  # wait for the last submission of CAMPAIGN_OUT; 0 when the tables are in
  local rec="$CAMPAIGN_OUT/slurm-jobs.txt" jid mid tasks t0 q arr mq last=0 t n_bad=0
  local hopeless stuck=0
  [ -f "$rec" ] || { echo "campaign_slurm: no submission recorded in $rec" >&2; return 2; }
  read -r jid mid tasks < <(tail -n 1 "$rec")
  t0=$(date +%s)
  while :; do
    if ! q=$(squeue -h -o '%A %F %T %r' 2>&1); then
      echo "campaign_slurm: squeue failed: $q" >&2; q=""; sleep 5; continue
    fi
    arr=$(awk -v j="$jid" '$2 == j' <<<"$q" | wc -l)
    mq=$(awk -v m="$mid" '$1 == m { print $3 " " $4 }' <<<"$q")
    # Reasons that do not go away by waiting (the site's limits refuse the job).
    hopeless=$(awk -v j="$jid" -v m="$mid" '($2 == j || $1 == m) && $3 == "PENDING" &&
      $4 ~ /^(Partition(TimeLimit|NodeLimit|Down|Inactive)|InvalidAccount|InvalidQOS|BadConstraints|AssocMaxWallDurationPerJobLimit|QOSMaxWallDurationPerJobLimit|ReqNodeNotAvail)/ { print $1 " " $4; exit }' <<<"$q")
    if [ -n "$hopeless" ]; then
      stuck=$((stuck + 1))
      if [ "$stuck" -ge 15 ]; then
        echo "campaign_slurm: job ${hopeless% *} pending with reason ${hopeless#* }: the partition's limits refuse it (--time, --partition, --sbatch); scancel $jid $mid and submit again" >&2
        return 1
      fi
    else
      stuck=0
    fi
    if [ "$arr" -eq 0 ]; then
      [ -z "$mq" ] && break
      if [[ "$mq" == PENDING*DependencyNeverSatisfied* ]]; then
        echo "campaign_slurm: merge job $mid can never run (a task did not succeed); cancelling it" >&2
        scancel "$mid" 2>/dev/null || true
        break
      fi
    fi
    if [ $(( $(date +%s) - last )) -ge 10 ]; then
      last=$(date +%s)
      echo "campaign_slurm: waiting for array job $jid ($arr tasks queued or running), merge job $mid (${mq:-done}), $((last - t0)) s" >&2
    fi
    if [ "$wait_timeout" -gt 0 ] && [ $(( $(date +%s) - t0 )) -ge "$wait_timeout" ]; then
      echo "campaign_slurm: still running after $wait_timeout s (array job $jid, merge job $mid)" >&2
      return 1
    fi
    sleep 1
  done
  # The row files decide which tasks are done; scontrol adds the states while it has them.
  local info line state
  info=$( [ "$jid" = - ] || scontrol -o show job "$jid" 2>/dev/null || true)
  for ((t = 0; t < T; t++)); do
    n=$(task_missing "$t")
    [ "$n" -eq 0 ] && continue
    n_bad=$((n_bad + 1))
    line=$(grep -E "(^| )ArrayTaskId=$t( |$)" <<<"$info" | head -n 1 || true)
    state=" (no job record: cancelled before it started, or the record expired)"
    [ -n "$line" ] && state=" ($(job_field "$line" JobState), exit $(job_field "$line" ExitCode))"
    [ "$jid" = - ] && state=""
    echo "campaign_slurm: task $t ($(task_args "$t")): $n missions missing$state; log $CAMPAIGN_OUT/slurm-logs/${jid}_$t.out" >&2
  done
  line=$(scontrol -o show job "$mid" 2>/dev/null | head -n 1 || true)
  state=$(job_field "$line" JobState)
  if [ "$n_bad" -gt 0 ]; then
    echo "campaign_slurm: $n_bad of $T tasks incomplete, no tables; submit again to run just those" >&2
    return 1
  fi
  if [ -n "$state" ] && [ "$state" != COMPLETED ]; then
    echo "campaign_slurm: merge job $mid $state (exit $(job_field "$line" ExitCode)); log $CAMPAIGN_OUT/slurm-logs/merge_$mid.out" >&2
    return 1
  fi
  if [ ! -f "$CAMPAIGN_OUT/table.csv" ] || [ "$rec" -nt "$CAMPAIGN_OUT/table.csv" ]; then
    echo "campaign_slurm: every task done but the merge job $mid wrote no tables; log $CAMPAIGN_OUT/slurm-logs/merge_$mid.out" >&2
    return 1
  fi
  echo "campaign_slurm: $T tasks done, merged by job $mid: $CAMPAIGN_OUT/table.md ($(( $(date +%s) - t0 )) s waited)"
}

export CAMPAIGN_MISSIONS CAMPAIGN_SEED CAMPAIGN_SHARDS CAMPAIGN_OUT CAMPAIGN_SCENARIOS \
       CAMPAIGN_METHODS CAMPAIGN_EXTRA CAMPAIGN_BIN CAMPAIGN_REPO

case "$mode" in
  submit)
    command -v sbatch >/dev/null || { echo "campaign_slurm: sbatch not found (apt-get install slurm-client, or run on the cluster's login node)" >&2; exit 2; }
    [ -x "$CAMPAIGN_BIN" ] || { echo "campaign_slurm: $CAMPAIGN_BIN not built (make)" >&2; exit 2; }
    for scn in "${SCNS[@]}"; do
      [ -f "scenarios/$scn.scn" ] || { echo "campaign_slurm: no scenarios/$scn.scn" >&2; exit 2; }
    done
    mkdir -p "$CAMPAIGN_OUT/slurm-logs"
    snapshot
    export CAMPAIGN_BIN
    extra=()
    [ -n "$partition" ] && extra+=(--partition "$partition")
    [ -n "$timelimit" ] && extra+=(--time "$timelimit")
    # shellcheck disable=SC2206  # --sbatch is a word list by design
    [ -n "$sbatch_args" ] && extra+=($sbatch_args)
    todo=()
    for ((t = 0; t < T; t++)); do
      if [ "$all_tasks" -eq 1 ] || [ "$(task_missing "$t")" -gt 0 ]; then todo+=("$t"); fi
    done
    rec="$CAMPAIGN_OUT/slurm-jobs.txt"
    if [ -f "$rec" ]; then  # an earlier merge job still waiting (on a failed array) goes
      read -r _ old_mid _ < <(tail -n 1 "$rec")
      if [ -n "${old_mid:-}" ] && [ "$(squeue -h -j "$old_mid" -o %T 2>/dev/null || true)" = PENDING ]; then
        scancel "$old_mid" 2>/dev/null || true
        echo "campaign_slurm: cancelled the pending merge job $old_mid of the earlier submission"
      fi
    fi
    dep=(); jid=-
    if [ ${#todo[@]} -gt 0 ]; then
      list=$(ranges "${todo[*]}")
      jid=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" --array="$list%$max_running" \
            --export=ALL --output="$CAMPAIGN_OUT/slurm-logs/%A_%a.out" "$SCRIPT" task)
      jid=${jid%%;*}
      dep=(--dependency="afterok:$jid")
    fi
    mid=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" "${dep[@]+"${dep[@]}"}" \
          --job-name=armchair-campaign-merge --export=ALL \
          --output="$CAMPAIGN_OUT/slurm-logs/merge_%j.out" "$SCRIPT" merge)
    mid=${mid%%;*}
    echo "$jid $mid ${list:--}" >> "$rec"
    for v in CAMPAIGN_MISSIONS CAMPAIGN_SEED CAMPAIGN_SHARDS CAMPAIGN_SCENARIOS CAMPAIGN_METHODS; do
      printf '%s=%q\n' "$v" "${!v}"
    done > "$CAMPAIGN_OUT/slurm-campaign.env"  # what `wait` needs to know of the campaign
    if [ "$jid" = - ]; then
      echo "campaign_slurm: all $T tasks complete; merge job $mid; tables in $CAMPAIGN_OUT/table.md"
    else
      echo "campaign_slurm: array job $jid (tasks $list: ${#todo[@]} of $T, at most $max_running running), merge job $mid; tables in $CAMPAIGN_OUT/table.md"
    fi
    if [ "$do_wait" -eq 1 ]; then wait_campaign; exit $?; fi
    ;;
  wait)
    if [ -f "$CAMPAIGN_OUT/slurm-campaign.env" ]; then
      # shellcheck disable=SC1091
      . "$CAMPAIGN_OUT/slurm-campaign.env"
      read -r -a SCNS <<<"$CAMPAIGN_SCENARIOS"; read -r -a METHS <<<"$CAMPAIGN_METHODS"
      S=$CAMPAIGN_SHARDS; T=$(( ${#METHS[@]} * ${#SCNS[@]} * S ))
    fi
    wait_campaign; exit $?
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
    sed -n '6,/^set -euo/p' "$SCRIPT" | sed '$d; s/^# \{0,1\}//'
    [ -z "$mode" ] || [ "$mode" = "-h" ] || [ "$mode" = "--help" ] || exit 2
    ;;
esac
