#!/usr/bin/env bash
# Test helper of the suite "pil" (a bridge restart): stands in for armchair-pil-bridge in
# scripts/run_mission.sh (ARM_PIL_BRIDGE="scripts/pil_restart_bridge.sh N"). Starts QEMU
# itself with the image (the --qemu ELF among the options) on a unix socket, runs the bridge
# on that socket with the other options and --fault-cut-after N (past N frames and the
# firmware's first command it sends half a frame and exits 3, as a crash would), then starts
# it again without the cut against the same running firmware; SIGTERM is passed on; QEMU is
# stopped at the end.
# usage: scripts/pil_restart_bridge.sh N BRIDGE-OPTIONS...
set -uo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=pil_restart_bridge
. "$(dirname "$SELF")/lib_cli.sh"
REPO=$(cd "$(dirname "$SELF")/.." && pwd)
case "${1:-}" in -h|--help) sed -n '2,9p' "$SELF" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ $# -ge 1 ] || arm_usage "usage: pil_restart_bridge.sh N BRIDGE-OPTIONS..."
arm_int N "$1" 1 1000000; cut=$1; shift
args=(); elf=""
while [ $# -gt 0 ]; do
  if [ "$1" = --qemu ]; then arm_need "$@"; elf=$2; shift 2; else args+=("$1"); shift; fi
done
[ -n "$elf" ] || arm_usage "no --qemu ELF in the options"
dir=$(mktemp -d /tmp/armchair-pil-restart-XXXXXX)
sock=$dir/uart.sock
setpriv --pdeathsig KILL qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -monitor none \
  -chardev "socket,id=pil,path=$sock,server=on,wait=off" -serial chardev:pil -kernel "$elf" &
qemu=$!
bridge=""
stop=0
on_term() { stop=1; [ -n "$bridge" ] && kill -TERM "$bridge" 2>/dev/null; }
trap on_term TERM INT
finish() { kill -TERM "$qemu" 2>/dev/null; wait "$qemu" 2>/dev/null; rm -rf "$dir"; }
trap finish EXIT
setpriv --pdeathsig KILL "$REPO/build/bin/armchair-pil-bridge" --socket "$sock" "${args[@]}" \
  --fault-cut-after "$cut" &
bridge=$!
wait "$bridge"; rc=$?
echo "pil_restart_bridge: the bridge exited with $rc; starting it again" >&2
[ "$stop" -eq 1 ] && exit 0
setpriv --pdeathsig KILL "$REPO/build/bin/armchair-pil-bridge" --socket "$sock" "${args[@]}" &
bridge=$!
while kill -0 "$bridge" 2>/dev/null; do wait "$bridge"; done
exit 0
