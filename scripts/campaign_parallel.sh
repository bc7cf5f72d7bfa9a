#!/usr/bin/env bash
# Run an ARMCHAIR campaign as shards with GNU parallel, on this machine or on SSH hosts,
# then merge and tabulate it (docs/CAMPAIGN.md "Scale-out").
#
# usage: scripts/campaign_parallel.sh [--missions N] [--seed BASE] [--shards S] [--jobs J]
#            [--out DIR] [--scenarios "env1_sparse env2_grouped"]
#            [--methods "armchair open-loop no-support"] [--sshloginfile FILE [--transfer]]
#            [--bin PATH] [--new-build] [--no-aggregate] [--resamples B] [--quiet]
#            [-- CAMPAIGN_ARGS...]
#
#   One job per (method, scenario, shard): armchair-campaign --shard k/S, the slow methods
#   first so the shards balance. Every job appends to its own row file in DIR and skips the
#   missions already there, so rerunning the same command resumes a stopped campaign
#   (the joblog DIR/joblog.tsv records every job). A progress line every 10 s counts the
#   rows of DIR: missions done, rate and time left.
#
#   The jobs run a snapshot of the program, DIR/bin/armchair-campaign, copied from --bin
#   (default build/bin/armchair-campaign) when the campaign starts: a rebuild in the
#   checkout during the campaign does not reach it, so every row of a campaign comes from
#   one build. Resuming after the build changed is refused unless --new-build (the
#   snapshot is replaced; the aggregation then warns that the rows mix builds).
#
#   --sshloginfile FILE  run the jobs on the hosts of FILE (GNU parallel's format, ":" for
#                        this machine). Every host needs this checkout, built, at the same
#                        path. Without --transfer DIR must be on a shared file system;
#                        with --transfer each row file is copied back (--return) and removed
#                        there (--cleanup), DIR then has to be relative to the checkout;
#                        the snapshot is sent to every host (--basefile); --transfer needs
#                        rsync here and on every host. Before the first job every host is
#                        checked (parallel --nonall): the checkout at the same path, the
#                        scenarios, and rsync with --transfer; a failing host is named.
#   CAMPAIGN_ARGS        passed to every armchair-campaign (--human-table, --airl-table).
# Then scripts/campaign_aggregate.py DIR --expect-missions N (tables, merged rows, figure).
#   Relative paths (--out, --bin, --sshloginfile) are taken from the directory the script
#   is started in; the script works from any directory.
#   Every argument is checked before anything starts (bad usage: exit 2, nothing made);
#   GNU parallel, the local jobs and the aggregation die with the script, also after kill -9
#   of it (scripts/lib_cli.sh; jobs on SSH hosts end with their ssh connection).
# Exit status: non-zero when a job or the aggregation failed; 2 on bad usage or a host
# that cannot run the jobs.
set -euo pipefail
SCRIPT=$(readlink -f "$0")
CALLER_PWD=$PWD
ARM_PROG=campaign_parallel
. "$(dirname "$SCRIPT")/lib_cli.sh"
cd "$(dirname "$SCRIPT")/.."
REPO=$(pwd -P)
abspath() { case "$1" in /*) realpath -m -- "$1" ;; *) realpath -m -- "$CALLER_PWD/$1" ;; esac; }

missions=1000; seed=1; shards=10; jobs=$(nproc 2>/dev/null || echo 2); out=out/campaign/full
scenarios="env1_sparse env2_grouped"; methods="armchair open-loop no-support"
sshlogin=""; transfer=0; bin=build/bin/armchair-campaign; aggregate=1; resamples=""; quiet=0
new_build=0; out_given=0; bin_given=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --missions) arm_need "$@"; missions=$2; shift 2 ;;
    --seed) arm_need "$@"; seed=$2; shift 2 ;;
    --shards) arm_need "$@"; shards=$2; shift 2 ;;
    --jobs) arm_need "$@"; jobs=$2; shift 2 ;;
    --out) arm_need "$@"; out=$2; out_given=1; shift 2 ;;
    --scenarios) arm_need "$@"; scenarios=$2; shift 2 ;;
    --methods) arm_need "$@"; methods=$2; shift 2 ;;
    --sshloginfile) arm_need "$@"; sshlogin=$2; shift 2 ;;
    --transfer) transfer=1; shift ;;
    --bin) arm_need "$@"; bin=$2; bin_given=1; shift 2 ;;
    --new-build) new_build=1; shift ;;
    --no-aggregate) aggregate=0; shift ;;
    --resamples) arm_need "$@"; resamples=$2; shift 2 ;;
    --quiet) quiet=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,/^set -euo/p' "$SCRIPT" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) arm_usage "unknown option '$1'" ;;
  esac
done
# the values, as armchair-campaign takes them, before anything is made
arm_int --missions "$missions" 1 100000000
arm_int --seed "$seed" 0 999999999999999999
arm_int --shards "$shards" 1 100000
arm_int --jobs "$jobs" 1 4096
[ -z "$resamples" ] || arm_int --resamples "$resamples" 1 10000000
[ -n "${scenarios// /}" ] || arm_usage "--scenarios: no scenario given"
[ -n "${methods// /}" ] || arm_usage "--methods: no method given"
for s in $scenarios; do
  [ -f "scenarios/$s.scn" ] || arm_usage "--scenarios: no scenarios/$s.scn"
done
for m in $methods; do
  case "$m" in armchair|open-loop|no-support) ;;
    *) arm_usage "--methods: armchair, open-loop or no-support, not '$m'" ;; esac
done
# Paths given on the command line are the caller's; the defaults are the checkout's.
if [ $out_given -eq 1 ]; then out=$(abspath "$out"); else out=$REPO/$out; fi
if [ $bin_given -eq 1 ]; then bin=$(abspath "$bin"); else bin=$REPO/$bin; fi
[ -z "$sshlogin" ] || sshlogin=$(abspath "$sshlogin")
[ -z "$sshlogin" ] || [ -f "$sshlogin" ] || { echo "campaign_parallel: --sshloginfile $sshlogin: no such file" >&2; exit 2; }
if [ $transfer -eq 1 ]; then
  [ -n "$sshlogin" ] || { echo "campaign_parallel: --transfer needs --sshloginfile" >&2; exit 2; }
  r=$(command -v rsync) && [ -f "$r" ] && [ -x "$r" ] || { echo "campaign_parallel: --transfer needs rsync on this machine and on every host (apt-get install rsync)" >&2; exit 2; }
  # the hosts see the checkout at the same path, so the rows go to the same path relative to it
  case "$out/" in "$REPO"/*) out=${out#"$REPO"/} ;;
    *) echo "campaign_parallel: --transfer: --out must be inside the checkout ($REPO), got $out" >&2; exit 2 ;; esac
fi
command -v parallel >/dev/null || { echo "campaign_parallel: GNU parallel not found (apt-get install parallel)" >&2; exit 2; }
[ -x "$bin" ] || { echo "campaign_parallel: $bin not built (make $bin)" >&2; exit 2; }
mkdir -p "$out/bin"
snap="$out/bin/armchair-campaign"
if [ -f "$snap" ] && ! cmp -s "$bin" "$snap"; then
  if [ $new_build -eq 0 ]; then
    echo "campaign_parallel: $bin differs from the build this campaign started with ($snap)." >&2
    echo "  Resume with the old build: --bin $snap; continue with the new one (rows of two" >&2
    echo "  builds): --new-build; or start a new campaign in another --out." >&2
    exit 2
  fi
  echo "campaign_parallel: warning: --new-build: the rows of $out will mix builds" >&2
fi
if [ "$bin" != "$snap" ]; then cp "$bin" "$snap.tmp" && mv "$snap.tmp" "$snap"; fi

joblist="$out/jobs.txt"
: > "$joblist"
for m in $methods; do
  for s in $scenarios; do
    for ((k = 0; k < shards; k++)); do echo "$s $m $k" >> "$joblist"; done
  done
done
n_groups=$(( $(wc -w <<<"$scenarios") * $(wc -w <<<"$methods") ))
total=$(( n_groups * missions ))

popts=(--colsep ' ' --jobs "$jobs" --joblog "$out/joblog.tsv" --halt soon,fail=1)
if [ -n "$sshlogin" ]; then
  # Every host: the checkout at this path, its scenarios, rsync for --transfer.
  probe="cd $(printf '%q' "$REPO") || { echo 'no checkout at $REPO'; exit 1; }"
  for s in $scenarios; do probe+=" && { [ -f scenarios/$s.scn ] || { echo 'no scenarios/$s.scn in $REPO'; exit 1; }; }"; done
  [ $transfer -eq 1 ] && probe+=" && { [ -x \"\$(command -v rsync)\" ] || { echo 'no rsync (apt-get install rsync)'; exit 1; }; }"
  [ $transfer -eq 1 ] || probe+=" && { [ -x $(printf '%q' "$snap") ] || { echo 'no $snap (not a shared file system? then --transfer)'; exit 1; }; }"
  if ! pout=$(parallel --nonall --tag --sshloginfile "$sshlogin" "$probe" 2>&1); then
    echo "campaign_parallel: a host cannot run the jobs:" >&2
    sed 's/^/  /' <<<"$pout" >&2
    exit 2
  fi
  popts+=(--sshloginfile "$sshlogin" --workdir "$REPO")
  if [ $transfer -eq 1 ]; then
    popts+=(--basefile "$snap" --return "$out/{1}.{2}.shard-{3}-of-$shards.csv" --cleanup)
  fi
fi
q_extra=""
for a in "${extra[@]+"${extra[@]}"}"; do q_extra+=" $(printf '%q' "$a")"; done
# a local job is bound to parallel (exec: the job's process is parallel's child), parallel
# to the script: kill -9 of the script ends every job
bind=""; [ -z "$sshlogin" ] && [ ${#ARM_BOUND[@]} -gt 0 ] && bind="exec ${ARM_BOUND[*]} "
cmd="mkdir -p $(printf '%q' "$out") && $bind$(printf '%q' "$snap") --scenario scenarios/{1}.scn --method {2} --shard {3}/$shards --missions $missions --seed $seed --out $(printf '%q' "$out") --quiet$q_extra"

count_rows() {  # data rows in the row files of $out (each file has one column header)
  local n=0 f c
  for f in "$out"/*.shard-*-of-"$shards".csv; do
    [ -f "$f" ] || continue
    c=$(grep -vc '^#' "$f" || true); n=$((n + c - 1))
  done
  echo $n
}
fmt_s() { local t=$1; if [ "$t" -ge 3600 ]; then printf '%dh%02dm' $((t/3600)) $((t/60%60));
          elif [ "$t" -ge 60 ]; then printf '%dm%02ds' $((t/60)) $((t%60)); else printf '%ds' "$t"; fi; }

start_rows=$(count_rows)
t0=$(date +%s)
echo "campaign_parallel: $total missions ($missions x $n_groups groups, seeds $seed..$((seed + missions - 1))), $(wc -l < "$joblist") jobs on ${sshlogin:-this machine} (-j $jobs) -> $out; $start_rows already done" >&2
monitor() {
  local tick=0
  while sleep 1; do
    arm_parent_alive || exit 0 # the script is gone (kill -9): so is the monitor, within 1 s
    tick=$((tick + 1)); [ $((tick % 10)) -eq 0 ] || continue
    local n now el rate eta
    n=$(count_rows); now=$(date +%s); el=$((now - t0))
    rate=$(awk -v a="$n" -v b="$start_rows" -v e="$el" 'BEGIN{ printf "%.3f", (e > 0 ? (a - b) / e : 0) }')
    eta=$(awk -v r="$rate" -v left=$((total - n)) 'BEGIN{ print (r > 0 ? int(left / r) : -1) }')
    printf 'campaign_parallel: %d/%d missions, %s missions/s, elapsed %s, ETA %s\n' "$n" "$total" \
      "$rate" "$(fmt_s $el)" "$( [ "$eta" -ge 0 ] && fmt_s "$eta" || echo '?')" >&2
  done
}
mon_pid=""
if [ $quiet -eq 0 ]; then monitor & mon_pid=$!; fi
rc=0
"${ARM_BOUND[@]}" parallel "${popts[@]}" "$cmd" :::: "$joblist" || rc=$?
if [ -n "$mon_pid" ]; then kill "$mon_pid" 2>/dev/null || true; wait "$mon_pid" 2>/dev/null || true; fi
el=$(( $(date +%s) - t0 ))
n=$(count_rows)
echo "campaign_parallel: $n/$total missions in the row files; this run: $((n - start_rows)) missions in $(fmt_s $el) wall" >&2
if [ $rc -ne 0 ]; then
  echo "campaign_parallel: a job failed (exit $rc; see $out/joblog.tsv); rerun the same command to resume" >&2
  exit $rc
fi
if [ $aggregate -eq 1 ]; then
  PY=${PY:-.venv/bin/python}; [ -x "$PY" ] || PY=python3
  aopts=(--expect-missions "$missions")
  [ -n "$resamples" ] && aopts+=(--resamples "$resamples")
  [ $quiet -eq 1 ] && aopts+=(--quiet)
  "${ARM_BOUND[@]}" "$PY" scripts/campaign_aggregate.py "$out" "${aopts[@]}"
fi
