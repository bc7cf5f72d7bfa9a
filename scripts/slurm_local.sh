#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, in a scratch folder (docs/CAMPAIGN.md "On a
# real cluster"; suite "cluster" of make test).
#
# usage: scripts/slurm_local.sh up DIR [--cpus N] [--partition NAME] [--max-time T]
#                                      [--port P]
#        scripts/slurm_local.sh down DIR
#        scripts/slurm_local.sh env DIR       (prints: export SLURM_CONF=DIR/slurm.conf)
#        scripts/slurm_local.sh status DIR
#
#   up: generates DIR/slurm.conf (one node "armchair-node" with this machine's cores
#   (nproc; the topology and memory as slurmd -C reports them), or --cpus N; one partition, default "armchair",
#   MaxTime --max-time, default 01:00:00), a munge key, and starts munged, slurmctld and
#   slurmd as root with every socket, pid, log, state and spool file under DIR; the
#   daemons listen on 127.0.0.1 only (slurmctld on port P, default the first free port
#   from 16817, slurmd on the next free one). It returns when the node is idle. Nothing
#   outside DIR is written (no /etc, no /run, no systemd): the clients find the cluster
#   through SLURM_CONF=DIR/slurm.conf, which `env` prints.
#   down: cancels the cluster's jobs, stops the three daemons up started (their process
#   ids are in DIR/pids, each the leader of its own session) and any process left in
#   those sessions (slurmstepd, job steps), and checks that none remains. DIR (the logs)
#   is left for inspection; remove it yourself.
#   Needs the Debian packages slurm-wlm and munge (scripts/setup.sh installs them), and
#   root (the daemons run as root; SlurmUser=root).
# Exit status: 0 done; 1 a daemon failed to start or to stop (its log tail is printed);
# 2 usage error or a missing package.
set -euo pipefail
SCRIPT=$(readlink -f "${BASH_SOURCE[0]}")
ARM_PROG=slurm_local
. "$(dirname "$SCRIPT")/lib_cli.sh"
NODE=armchair-node

usage() { sed -n '2,/^set -euo/p' "$SCRIPT" | sed '$d; s/^# \{0,1\}//'; }
die() { echo "slurm_local: $*" >&2; exit 2; }

mode=${1:-}; [ $# -gt 0 ] && shift
case "$mode" in
  up|down|env|status) ;;
  -h|--help) usage; exit 0 ;;
  "") arm_usage "name a mode: up, down, env or status" ;;
  *) arm_usage "unknown mode '$mode': up, down, env or status" ;;
esac
[ $# -gt 0 ] || die "$mode: missing DIR (the scratch folder)"
dir=$1; shift
cpus=""; partition=armchair; maxtime=01:00:00; port=16817
while [ $# -gt 0 ]; do
  case "$1" in
    --cpus) arm_need "$@"; cpus=$2; shift 2 ;;
    --partition) arm_need "$@"; partition=$2; shift 2 ;;
    --max-time) arm_need "$@"; maxtime=$2; shift 2 ;;
    --port) arm_need "$@"; port=$2; shift 2 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
mkdir -p "$dir" 2>/dev/null || die "cannot create '$dir'"
dir=$(cd "$dir" && pwd)
conf=$dir/slurm.conf
export SLURM_CONF=$conf

alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
pid_of() { awk -v n="$1" '$1 == n { print $2 }' "$dir/pids" 2>/dev/null; }
port_free() { ! ss -Hltn "sport = :$1" 2>/dev/null | grep -q .; }
tail_log() { [ -f "$1" ] && { echo "---- $1 (last lines)" >&2; tail -n 15 "$1" >&2; }; return 0; }

start_daemon() {  # start_daemon NAME LOG CMD...: in its own session, recorded in DIR/pids
  local name=$1 log=$2; shift 2
  setsid "$@" >>"$log" 2>&1 < /dev/null &
  echo "$name $!" >> "$dir/pids"
}

ours() {  # the processes up started and their offspring: the daemons' sessions, this
  # cluster's slurmstepd (it forks off into a session of its own; slurmd hands it
  # SLURM_CONF=DIR/slurm.conf), and every descendant of those (the jobs)
  local sid p seeds=() all
  for sid in "$@"; do seeds+=($(pgrep -s "$sid" 2>/dev/null || true)); done
  for p in /proc/[0-9]*; do
    [ "$(cat "$p/comm" 2>/dev/null)" = slurmstepd ] || continue
    grep -qzx "SLURM_CONF=$conf" "$p/environ" 2>/dev/null && seeds+=("${p#/proc/}")
  done
  [ ${#seeds[@]} -gt 0 ] || return 0
  all=$(ps -e -o pid=,ppid= | awk -v s="${seeds[*]}" '
    BEGIN { n = split(s, a, " "); for (i = 1; i <= n; i++) keep[a[i]] = 1 }
    { par[$1] = $2 }
    END { do { ch = 0; for (p in par) if (!(p in keep) && (par[p] in keep)) { keep[p] = 1; ch = 1 } } while (ch)
          for (p in keep) if (p in par) print p }')
  { echo "$all" | grep -vx "$$" || true; } | sort -un | tr '\n' ' '
}

stop() {  # stop what DIR/pids names; returns 1 if something survived
  [ -f "$dir/pids" ] || { echo "slurm_local: nothing started in $dir (no pids file)"; return 0; }
  local ctld jobs t name pid left=0 sids=()
  ctld=$(pid_of slurmctld)
  if alive "$ctld" && alive "$(pid_of munged)"; then
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
    if [ -n "${jobs// /}" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for ((t = 0; t < 30; t++)); do
        [ -z "$(squeue -h -t R,CG -o %A 2>/dev/null)" ] && break
        sleep 1
      done
    fi
  fi
  for name in slurmd slurmctld munged; do  # the reverse of the start order
    pid=$(pid_of "$name")
    [ -n "$pid" ] || continue
    sids+=("$pid")
    alive "$pid" || continue
    kill -TERM "$pid" 2>/dev/null || true
    for ((t = 0; t < 100; t++)); do alive "$pid" || break; sleep 0.1; done
    if alive "$pid"; then kill -KILL "$pid" 2>/dev/null || true; sleep 0.2; fi
  done
  local rest
  rest=$(ours "${sids[@]}")  # slurmstepd and job processes left behind
  if [ -n "${rest// /}" ]; then
    # shellcheck disable=SC2086
    kill -TERM $rest 2>/dev/null || true; sleep 1
    rest=$(ours "${sids[@]}")
    # shellcheck disable=SC2086
    [ -z "${rest// /}" ] || { kill -KILL $rest 2>/dev/null || true; sleep 0.5; }
  fi
  rest=$(ours "${sids[@]}")
  if [ -n "${rest// /}" ]; then
    echo "slurm_local: processes of this cluster still running: $rest" >&2
    left=1
  fi
  mv "$dir/pids" "$dir/pids.stopped"
  [ $left -eq 0 ] && echo "slurm_local: stopped munged, slurmctld, slurmd of $dir"
  return $left
}

case "$mode" in
  env) echo "export SLURM_CONF=$conf"; exit 0 ;;
  status)
    for name in munged slurmctld slurmd; do
      pid=$(pid_of "$name"); st=stopped; alive "$pid" && st="running (pid $pid)"
      echo "$name: $st"
    done
    [ -f "$dir/pids" ] && alive "$(pid_of slurmctld)" && sinfo -N -o '%N %P %T %c %m' || true
    exit 0 ;;
  down) stop; exit $? ;;
esac

# ---- up ---------------------------------------------------------------------------------
for p in munged mungekey slurmctld slurmd sinfo sbatch; do
  command -v "$p" >/dev/null || die "$p not found: apt-get install slurm-wlm munge (make setup)"
done
[ "$(id -u)" -eq 0 ] || die "up runs the daemons as root (SlurmUser=root); run it as root"
if [ -f "$dir/pids" ]; then
  for name in munged slurmctld slurmd; do
    alive "$(pid_of "$name")" && die "$dir already has a running cluster ($name); down first"
  done
  rm -f "$dir/pids"
fi
sock=$dir/munge/munge.socket
[ ${#sock} -lt 100 ] || die "'$dir' is too long a path for the munge socket (${#sock} >= 100 characters)"
d=$dir  # munged wants every folder above its socket searchable by all
while [ "$d" != / ]; do
  d=$(dirname "$d")
  [ "$(( 0$(stat -c %a "$d") & 1 ))" -eq 1 ] || die "'$d' is not searchable by all (munged refuses its socket below it): chmod o+x it or choose another DIR"
done
case $maxtime in *[!0-9:-]*|"") die "--max-time '$maxtime': expected [D-]HH:MM:SS" ;; esac
case $port in *[!0-9]*|"") die "--port '$port': expected a number" ;; esac

rm -rf "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
chmod a+x "$dir"; chmod 755 "$dir/munge"  # munged: the socket's folders searchable by all
mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null
chmod 600 "$dir/munge/munge.key"

# This machine as slurmd sees it: CPUs, sockets, cores, threads, memory.
hw=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]* //')
real_cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$hw")
mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$hw")
[ -n "$cpus" ] || cpus=$(nproc)  # the cores this process may use (a container's share)
case $cpus in *[!0-9]*|0) die "--cpus '$cpus': expected a positive number" ;; esac
[ "$cpus" -le "$real_cpus" ] || die "--cpus $cpus: this machine has $real_cpus"
node_hw=$hw; [ "$cpus" -eq "$real_cpus" ] || node_hw="CPUs=$cpus RealMemory=$mem"
while ! port_free "$port"; do port=$((port + 1)); done
ctld_port=$port; port=$((port + 1))
while ! port_free "$port"; do port=$((port + 1)); done
slurmd_port=$port
host=$(hostname -s)

cat > "$conf" <<EOF
# Generated by scripts/slurm_local.sh up $dir: a one-node cluster on 127.0.0.1.
ClusterName=armchair
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Evaluate dependencies and start jobs every 2 s (the default, 60 s, is for big sites).
SchedulerParameters=sched_interval=2,bf_interval=2
ReturnToService=2
# A job over the partition's limits (--time above MaxTime) is refused at submission, not
# left pending forever with reason PartitionTimeLimit.
EnforcePartLimits=ALL
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=900
MaxArraySize=10001
NodeName=$NODE NodeHostname=$host NodeAddr=127.0.0.1 $node_hw State=UNKNOWN
PartitionName=$partition Nodes=$NODE Default=YES MaxTime=$maxtime DefaultTime=00:10:00 State=UP
EOF

: > "$dir/pids"
start_daemon munged "$dir/munge/munged.out" munged --foreground --socket="$sock" \
  --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
for ((t = 0; t < 50; t++)); do [ -S "$sock" ] && break; sleep 0.1; done
if [ ! -S "$sock" ]; then
  echo "slurm_local: munged did not start" >&2; tail_log "$dir/munge/munged.log"
  tail_log "$dir/munge/munged.out"; stop >/dev/null || true; exit 1
fi
start_daemon slurmctld "$dir/log/slurmctld.out" slurmctld -D -f "$conf"
start_daemon slurmd "$dir/log/slurmd.out" slurmd -D -f "$conf" -N "$NODE"

state=""
for ((t = 0; t < 60; t++)); do
  for name in munged slurmctld slurmd; do
    if ! alive "$(pid_of "$name")"; then
      echo "slurm_local: $name exited during start" >&2
      tail_log "$dir/log/$name.log"; tail_log "$dir/log/$name.out"
      stop >/dev/null || true; exit 1
    fi
  done
  state=$(sinfo -h -N -n "$NODE" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
if [ "$state" != idle ]; then
  echo "slurm_local: node $NODE not idle after 60 s (state '${state:-unknown}')" >&2
  tail_log "$dir/log/slurmctld.log"; tail_log "$dir/log/slurmd.log"
  stop >/dev/null || true; exit 1
fi
echo "slurm_local: up in $dir: partition $partition, node $NODE ($cpus CPUs), slurmctld 127.0.0.1:$ctld_port, slurmd :$slurmd_port"
echo "export SLURM_CONF=$conf"
