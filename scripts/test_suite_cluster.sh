#!/usr/bin/env bash
# Campaigns on a real Slurm cluster and over real ssh (suite "cluster" of make test;
# docs/CAMPAIGN.md "On a real cluster"):
#   1. Slurm: scripts/slurm_local.sh starts munge, slurmctld and slurmd in a scratch folder;
#      scripts/campaign_slurm.sh submit sends the job array and the merge job to it, the
#      merged rows equal a local armchair-campaign run of the same missions; a submission
#      over the partition's time limit is refused; an array task that fails (a row file of
#      another configuration) and a task cancelled with scancel leave the merge undone
#      and are named by `wait`; a resubmission runs only the missing shards and then
#      equals the local run; down leaves no process of the cluster.
#   2. GNU parallel over ssh: scripts/sshd_local.sh starts sshd on 127.0.0.1 with its own
#      keys; two hosts as two ssh logins on a shared file system, then two hosts with
#      private copies of the checkout (mount namespaces) and --transfer; rows equal the
#      local run; --transfer without rsync is refused with a clear error.
# The scripts are started from scripts/ (not the checkout's root) on purpose.
# Skips (with the reason) what this machine lacks: root, slurm-wlm + munge, openssh-server
# + rsync, mount namespaces. Knobs: CLUSTER_MISSIONS (default 4), CLUSTER_OUT
# (default out/cluster, inside the checkout: --transfer needs that).
# Prints "suite-cluster: N passed, N failed"; exit status non-zero on a failure.
set -uo pipefail
SCRIPT=$(readlink -f "$0")
cd "$(dirname "$SCRIPT")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
REPO=$(pwd -P)
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg

N=${CLUSTER_MISSIONS:-4}
OUT=$(realpath -m "${CLUSTER_OUT:-out/cluster}")
BIN=build/bin/armchair-campaign
PY=$REPO/.venv/bin/python; [ -x "$PY" ] || PY=python3
CHECKS="$PY $REPO/scripts/campaign_checks.py"
passed=0; failed=0; skipped=0

ok() { echo "ok   $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1"; failed=$((failed + 1)); }
skip() { echo "skip $1"; skipped=$((skipped + 1)); }
check() {  # check NAME CMD...: passes when CMD exits 0 (its output is shown on failure)
  local name=$1 out t=$SECONDS; shift
  if out=$("$@" 2>&1); then ok "$name ($((SECONDS - t)) s)"
  else fail "$name ($((SECONDS - t)) s)"; sed 's/^/     /' <<<"$out" | tail -n 25; fi
}
t0=$SECONDS
finish() {
  echo "cluster suite: $N missions per group, $((SECONDS - t0)) s"
  echo "suite-cluster: $passed passed, $failed failed"
  [ "$failed" -eq 0 ]; exit $?
}

have() { local c; for c in "$@"; do command -v "$c" >/dev/null || [ -x "/usr/sbin/$c" ] || { echo "$c"; return 1; }; done; }
if [ "$(id -u)" -ne 0 ]; then skip "whole suite: needs root (the daemons run as root)"; finish; fi
if [ ! -x "$BIN" ]; then fail "build: $BIN missing (make $BIN)"; finish; fi
slurm_ok=1; ssh_ok=1; ns_ok=1
if miss=$(have munged mungekey slurmctld slurmd sbatch squeue scancel sinfo scontrol); then :; else
  slurm_ok=0; skip "Slurm part: $miss not installed (apt-get install slurm-wlm munge; make setup)"; fi
if miss=$(have sshd ssh ssh-keygen rsync parallel); then :; else
  ssh_ok=0; skip "ssh part: $miss not installed (apt-get install openssh-server openssh-client rsync parallel; make setup)"; fi
if ! unshare -m --propagation private true 2>/dev/null; then
  ns_ok=0; skip "ssh --transfer part: no mount namespaces here (unshare -m) for hosts with their own file system"; fi

if [ $slurm_ok -eq 0 ] && [ $ssh_ok -eq 0 ]; then finish; fi
rm -rf "$OUT"; mkdir -p "$OUT/bin"
cp "$BIN" "$OUT/bin/armchair-campaign"; BIN=$OUT/bin/armchair-campaign  # one build throughout
SCRATCH=$(mktemp -d "${TMPDIR:-/tmp}/armchair-cluster.XXXXXX")  # short paths (sockets)
chmod 711 "$SCRATCH"  # munged: every folder above its socket searchable by all
SD=$SCRATCH/slurm; SSD=$SCRATCH/ssh; SSD2=$SCRATCH/ssh-private
cleanup() {
  [ -f "$SD/pids" ] && scripts/slurm_local.sh down "$SD" >/dev/null 2>&1
  [ -f "$SSD/pids" ] && scripts/sshd_local.sh down "$SSD" >/dev/null 2>&1
  [ -f "$SSD2/pids" ] && scripts/sshd_local.sh down "$SSD2" >/dev/null 2>&1
  rm -rf "$SCRATCH"
}
trap cleanup EXIT
nothing_left() {  # no process of the daemons started from DIR (pids.stopped) nor using DIR
  local dir=$1 pid bad=""
  [ ! -f "$dir/pids" ] || { echo "$dir/pids still there (down did not run)"; return 1; }
  while read -r name pid; do kill -0 "$pid" 2>/dev/null && bad+=" $name($pid)"; done < "$dir/pids.stopped"
  for pid in $(pgrep -f "$dir/" 2>/dev/null); do
    [ "$pid" = $$ ] || bad+=" $pid:$(ps -o comm= -p "$pid" 2>/dev/null)"
  done
  for pid in $(pgrep -x slurmstepd 2>/dev/null); do
    grep -qzx "SLURM_CONF=$dir/slurm.conf" "/proc/$pid/environ" 2>/dev/null && bad+=" slurmstepd($pid)"
  done
  [ -z "$bad" ] || { echo "still running:$bad"; return 1; }
}

# ---- the local reference: one armchair-campaign process per (scenario, method) ----------
ref() {
  local s m
  for s in env1_sparse env2_grouped; do for m in armchair open-loop no-support; do
    "$BIN" --scenario "scenarios/$s.scn" --method "$m" --missions "$N" --seed 1 \
      --out "$OUT/local" --quiet || return 1
  done; done
}
check "local reference run: $N missions x 2 environments x 3 methods, seed 1" ref
LOCAL=$OUT/local

# ---- 1. Slurm ---------------------------------------------------------------------------
if [ $slurm_ok -eq 1 ]; then
  check "slurm_local.sh up: munged, slurmctld, slurmd in $SD, partition armchair" \
    scripts/slurm_local.sh up "$SD" --max-time 00:30:00
  export SLURM_CONF=$SD/slurm.conf
  node_ok() {  # one idle node with this machine's cores in partition armchair
    local line; line=$(sinfo -h -N -o '%N %P %T %c') || return 1
    echo "$line"; [ "$line" = "armchair-node armchair* idle $(nproc)" ]
  }
  check "sinfo: armchair-node idle in partition armchair with $(nproc) CPUs" node_ok
  CS=(./campaign_slurm.sh)  # from scripts/: the script must not depend on the directory
  over_limit() {  # --time above the partition's MaxTime: refused by sbatch, nothing queued
    local out
    out=$(cd scripts && "${CS[@]}" submit --missions "$N" --shards 2 --out ../out/cluster/slurm-limit \
      --time 01:00:00 2>&1) && { echo "submission over MaxTime accepted"; return 1; }
    echo "$out"; grep -q "time limit" <<<"$out" || return 1
    [ -z "$(squeue -h -o %A)" ] || { squeue; return 1; }
  }
  check "a submission over the partition's time limit (--time 01:00:00 > MaxTime 30 min) is refused" over_limit

  A=$OUT/slurm
  happy() {
    (cd scripts && CAMPAIGN_BIN=$BIN "${CS[@]}" submit --missions "$N" --seed 1 --shards 2 \
      --out ../out/cluster/slurm --time 00:10:00 --partition armchair --wait --timeout 300) || return 1
    local jid t
    read -r jid _ < "$A/slurm-jobs.txt"
    for ((t = 0; t < 12; t++)); do  # every array task ran here and left its log
      grep -q "armchair-campaign: " "$A/slurm-logs/${jid}_$t.out" || { echo "no log of task $t"; return 1; }
    done
    test -s "$A/table.csv" -a -s "$A/merged.csv"
  }
  check "campaign_slurm.sh submit --wait (from scripts/): 12 array tasks, merge job after them" happy
  check "the Slurm campaign's merged rows equal the local run (every column but timing)" \
    $CHECKS same-rows "$A/merged.csv" "$LOCAL"

  B=$OUT/slurm-fail; SUB=(--missions "$N" --seed 1 --shards 2 --methods "open-loop no-support" --out "$B" --time 00:10:00)
  # task 7 = (env2_grouped, no-support, shard 1): a row file of another configuration
  # (seed 99), torn, so the task runs, and armchair-campaign refuses it (exit 2)
  plant() {
    local f=$B/env2_grouped.no-support.shard-1-of-2.csv
    mkdir -p "$SCRATCH/seed99" "$B"
    "$BIN" --scenario scenarios/env2_grouped.scn --method no-support --missions "$N" --seed 99 \
      --shard 1/2 --out "$SCRATCH/seed99" --quiet || return 1
    head -c -5 "$SCRATCH/seed99/$(basename "$f")" > "$f"
  }
  failed_task() {
    local out rc jid
    out=$(cd scripts && CAMPAIGN_BIN=$BIN "${CS[@]}" submit "${SUB[@]}" --wait --timeout 300 2>&1); rc=$?
    echo "$out"
    [ $rc -ne 0 ] || { echo "wait succeeded"; return 1; }
    grep -q "task 7 (env2_grouped no-support 1): .* (FAILED, exit 2:0)" <<<"$out" || return 1
    [ "$(grep -c '^campaign_slurm: task ' <<<"$out")" -eq 1 ] || { echo "another task reported"; return 1; }
    [ ! -e "$B/table.csv" ] || { echo "tables written despite the failure"; return 1; }
    read -r jid mid _ < "$B/slurm-jobs.txt"
    [ -z "$(squeue -h -j "$mid" -o %A 2>/dev/null)" ] || { echo "merge job $mid still queued"; return 1; }
    grep -q "configuration" "$B/slurm-logs/${jid}_7.out" || { echo "task log does not name the mismatch"; return 1; }
  }
  resubmit() {  # resubmission: only the tasks listed, then the tables
    local want=$1 dir=$2 out rc; shift 2
    out=$(cd scripts && CAMPAIGN_BIN=$BIN "${CS[@]}" submit "$@" --wait --timeout 300 2>&1); rc=$?
    echo "$out"
    [ $rc -eq 0 ] || return 1
    grep -q "(tasks $want: " <<<"$out" || { echo "expected exactly tasks $want submitted"; return 1; }
    [ "$(tail -n 1 "$dir/slurm-jobs.txt" | cut -d' ' -f3)" = "$want" ] && test -s "$dir/merged.csv"
  }
  check "array task failure: a row file of another configuration for task 7" plant
  check "the failed task is named by wait (FAILED, exit 2), the merge job cancelled, no tables" failed_task
  rm -f "$B/env2_grouped.no-support.shard-1-of-2.csv"
  check "resubmission after removing the bad file runs only task 7, then merges" resubmit 7 "$B" "${SUB[@]}"
  check "rows after the failure and the resubmission equal the local run" \
    $CHECKS same-rows "$B/merged.csv" "$LOCAL" --methods open-loop,no-support

  C=$OUT/slurm-cancel; SUBC=(--missions "$N" --seed 1 --shards 2 --methods "open-loop no-support" --out "$C" --time 00:10:00)
  cancelled() {  # one task at a time (%1); the last one cancelled while it waits its turn
    local out rc jid
    (cd scripts && CAMPAIGN_BIN=$BIN "${CS[@]}" submit "${SUBC[@]}" --max-running 1) || return 1
    read -r jid _ < "$C/slurm-jobs.txt"
    scancel "${jid}_7" || return 1
    out=$(cd scripts && "${CS[@]}" wait --out ../out/cluster/slurm-cancel --timeout 300 2>&1); rc=$?
    echo "$out"
    [ $rc -ne 0 ] || { echo "wait succeeded"; return 1; }
    # Slurm 22.05 keeps no record of an array element cancelled while pending
    grep -Eq "task 7 \(env2_grouped no-support 1\): 2 missions missing \((CANCELLED|no job record: cancelled before it started)" <<<"$out" || return 1
    [ "$(grep -c '^campaign_slurm: task ' <<<"$out")" -eq 1 ] || { echo "another task reported"; return 1; }
    [ ! -e "$C/env2_grouped.no-support.shard-1-of-2.csv" ] && [ ! -e "$C/table.csv" ]
  }
  check "scancel of array task 7 (pending): wait names it, no tables" cancelled
  check "resubmission after the cancel runs only task 7, then merges" resubmit 7 "$C" "${SUBC[@]}"
  check "rows after the cancel and the resubmission equal the local run" \
    $CHECKS same-rows "$C/merged.csv" "$LOCAL" --methods open-loop,no-support
  all_done() {  # nothing missing: a resubmission sends only the merge job
    local out; out=$(cd scripts && CAMPAIGN_BIN=$BIN "${CS[@]}" submit "${SUBC[@]}" --wait --timeout 120 2>&1) || { echo "$out"; return 1; }
    echo "$out"; grep -q "all 8 tasks complete; merge job" <<<"$out"
  }
  check "a resubmission of a complete campaign sends only the merge job" all_done
  check "slurm_local.sh down" scripts/slurm_local.sh down "$SD"
  check "nothing of the Slurm cluster left running" nothing_left "$SD"
  unset SLURM_CONF
fi

# ---- 2. GNU parallel over ssh -----------------------------------------------------------
if [ $ssh_ok -eq 1 ]; then
  check "sshd_local.sh up: sshd on 127.0.0.1, 2 hosts as 2 logins" scripts/sshd_local.sh up "$SSD"
  both_hosts() {  # parallel's job log: jobs ran on both logins
    local log=$1 h
    for h in armchair-host-1 armchair-host-2; do
      [ "$(awk -F'\t' -v h="$h" 'NR > 1 && $2 ~ h"$" && $7 == 0' "$log" | wc -l)" -gt 0 ] || { echo "no job on $h"; cat "$log"; return 1; }
    done
  }
  shared() {
    (cd scripts && ./campaign_parallel.sh --missions "$N" --seed 1 --shards 2 --jobs 1 \
      --sshloginfile "$SSD/sshloginfile" --out ../out/cluster/ssh --bin "$BIN" --no-aggregate --quiet) &&
      both_hosts "$OUT/ssh/joblog.tsv"
  }
  check "campaign_parallel.sh over ssh (shared file system): 12 jobs on 2 hosts" shared
  check "its rows equal the local run" $CHECKS same-rows "$OUT/ssh" "$LOCAL"
  check "sshd_local.sh down" scripts/sshd_local.sh down "$SSD"
  check "nothing of that sshd left running" nothing_left "$SSD"

  if [ $ns_ok -eq 1 ]; then
    check "sshd_local.sh up --private: 2 hosts, each its own sshd and copy of the checkout" \
      scripts/sshd_local.sh up "$SSD2" --private
    T=$OUT/ssh-transfer
    transfer() {
      local h
      for h in 1 2; do  # the hosts do not see this machine's out/
        [ ! -e "$SSD2/host-$h/checkout/out" ] || { echo "host $h sees out/"; return 1; }
        ssh -F "$SSD2/ssh_config" "armchair-host-$h" test ! -e "$REPO/out" || { echo "host $h sees $REPO/out"; return 1; }
      done
      (cd scripts && ./campaign_parallel.sh --missions "$N" --seed 1 --shards 2 --jobs 1 \
        --methods "open-loop no-support" --sshloginfile "$SSD2/sshloginfile" --transfer \
        --out ../out/cluster/ssh-transfer --bin "$BIN" --no-aggregate --quiet) || return 1
      both_hosts "$T/joblog.tsv" || return 1
      for h in 1 2; do  # returned, then cleaned up there (--return, --cleanup)
        if find "$SSD2/host-$h/checkout/out" -name '*.csv' 2>/dev/null | grep -q .; then
          echo "row files left on host $h"; return 1; fi
      done
      [ "$(ls "$T"/*.shard-*-of-2.csv | wc -l)" -eq 8 ]
    }
    check "campaign_parallel.sh --transfer to 2 hosts without a shared file system: 8 row files back" transfer
    check "its rows equal the local run" $CHECKS same-rows "$T" "$LOCAL" --methods open-loop,no-support
    check "sshd_local.sh down (private hosts)" scripts/sshd_local.sh down "$SSD2"
    check "nothing of those sshd left running" nothing_left "$SSD2"
  fi

  no_rsync() {  # --transfer on a machine without rsync: a clear error, exit 2, no job
    local p=$SCRATCH/path-without-rsync f out rc
    echo : > "$SCRATCH/hosts.txt"
    if [ $ns_ok -eq 1 ]; then  # this machine with rsync hidden (a private mount namespace)
      out=$(cd scripts && unshare -m --propagation private sh -c \
        'for r in $(which -a rsync); do mount --bind /dev/null "$r"; done; [ ! -x /usr/bin/rsync ] || exit 99; exec "$@"' sh \
        ./campaign_parallel.sh --missions 1 --shards 1 --sshloginfile "$SCRATCH/hosts.txt" \
        --transfer --out ../out/cluster/no-rsync 2>&1 < /dev/null); rc=$?
    else  # a PATH of symbolic links to every program but rsync
      mkdir -p "$p"
      for f in /usr/bin/*; do [ "$(basename "$f")" = rsync ] || ln -sf "$f" "$p/" 2>/dev/null; done
      out=$(cd scripts && PATH=$p ./campaign_parallel.sh --missions 1 --shards 1 --sshloginfile \
        "$SCRATCH/hosts.txt" --transfer --out ../out/cluster/no-rsync 2>&1 < /dev/null); rc=$?
    fi
    echo "$out (exit $rc)"
    [ $rc -eq 2 ] && grep -q "needs rsync" <<<"$out" && [ ! -e "$OUT/no-rsync/joblog.tsv" ]
  }
  check "--transfer without rsync: exit 2, 'needs rsync', nothing run" no_rsync
fi

finish
