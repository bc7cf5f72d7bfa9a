#!/usr/bin/env bash
# SSH "hosts" on the loopback for GNU parallel (docs/CAMPAIGN.md "On a real cluster";
# suite "cluster" of make test).
#
# usage: scripts/sshd_local.sh up DIR [--hosts N] [--port P] [--private]
#        scripts/sshd_local.sh down DIR
#
#   up: host and client keys (ed25519), DIR/authorized_keys, DIR/sshd_config and
#   DIR/ssh_config, all in DIR; starts sshd on 127.0.0.1 only, port P (default the first
#   free port from 22220), and writes DIR/sshloginfile: N (default 2) hosts for GNU
#   parallel, "1/ssh -F DIR/ssh_config armchair-host-<i>", i = 1..N (root logins with the
#   client key; StrictModes off, no password, no PAM).
#     without --private the N hosts are N logins to one sshd: they see this machine's file
#     system (the checkout and the rows "on a shared file system");
#     with --private every host is an sshd of its own (ports P, P+1, ...) in a private
#     mount namespace where the checkout's path shows DIR/host-<i>/checkout, a copy of
#     the checkout's tracked files and build/bin: a host with the checkout built at the
#     same path but no shared file system (what campaign_parallel.sh --transfer is for).
#   Nothing outside DIR is written, except the privilege separation folder /run/sshd that
#   sshd requires (created if missing, and then removed by down).
#   down: stops the sshd processes up started (DIR/pids) and the logins they serve (their
#   descendants), checks that none remains. DIR is left for inspection; remove it yourself.
#   Needs openssh-server, openssh-client (and util-linux's unshare for --private); root.
# Exit status: 0 done; 1 sshd failed to start or to stop; 2 usage error or missing package.
set -euo pipefail
SCRIPT=$(readlink -f "${BASH_SOURCE[0]}")
ARM_PROG=sshd_local
. "$(dirname "$SCRIPT")/lib_cli.sh"
REPO=$(cd "$(dirname "$SCRIPT")/.." && pwd -P)

usage() { sed -n '2,/^set -euo/p' "$SCRIPT" | sed '$d; s/^# \{0,1\}//'; }
die() { echo "sshd_local: $*" >&2; exit 2; }

mode=${1:-}; [ $# -gt 0 ] && shift
case "$mode" in
  up|down) ;;
  -h|--help) usage; exit 0 ;;
  "") arm_usage "name a mode: up or down" ;;
  *) arm_usage "unknown mode '$mode': up or down" ;;
esac
[ $# -gt 0 ] || die "$mode: missing DIR (the scratch folder)"
dir=$1; shift
hosts=2; port=22220; private=0
while [ $# -gt 0 ]; do
  case "$1" in
    --hosts) arm_need "$@"; hosts=$2; shift 2 ;;
    --port) arm_need "$@"; port=$2; shift 2 ;;
    --private) private=1; shift ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
case $hosts in *[!0-9]*|""|0) die "--hosts '$hosts': expected a positive number" ;; esac
case $port in *[!0-9]*|"") die "--port '$port': expected a number" ;; esac
mkdir -p "$dir" 2>/dev/null || die "cannot create '$dir'"
dir=$(cd "$dir" && pwd -P)

alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
port_free() { ! ss -Hltn "sport = :$1" 2>/dev/null | grep -q .; }

descendants() {  # every process under the given pids (sshd's per-login children call
  # setsid, so the sessions are found by parentage), the pids themselves if alive
  ps -e -o pid=,ppid= | awk -v s="$*" '
    BEGIN { n = split(s, a, " "); for (i = 1; i <= n; i++) keep[a[i]] = 1 }
    { par[$1] = $2 }
    END { do { ch = 0; for (p in par) if (!(p in keep) && (par[p] in keep)) { keep[p] = 1; ch = 1 } } while (ch)
          for (p in keep) if (p in par) print p }' | sort -un | tr '\n' ' '
}

stop() {
  [ -f "$dir/pids" ] || { echo "sshd_local: nothing started in $dir (no pids file)"; return 0; }
  local pid t left=0 all sids=()
  while read -r _ pid; do sids+=("$pid"); done < "$dir/pids"
  all=$(descendants "${sids[@]}")
  for pid in "${sids[@]}"; do
    alive "$pid" || continue
    kill -TERM "$pid" 2>/dev/null || true
    for ((t = 0; t < 50; t++)); do alive "$pid" || break; sleep 0.1; done
    if alive "$pid"; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  for pid in $all; do  # login sessions still open
    alive "$pid" && kill -TERM "$pid" 2>/dev/null || true
  done
  sleep 0.3
  for pid in $all; do
    if alive "$pid"; then kill -KILL "$pid" 2>/dev/null || true; fi
  done
  sleep 0.2
  for pid in $all; do
    if alive "$pid" && [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ]; then
      echo "sshd_local: process $pid ($(ps -o comm= -p "$pid")) still running" >&2; left=1
    fi
  done
  if [ -f "$dir/created-run-sshd" ]; then rmdir /run/sshd 2>/dev/null || true; rm -f "$dir/created-run-sshd"; fi
  mv "$dir/pids" "$dir/pids.stopped"
  [ $left -eq 0 ] && echo "sshd_local: stopped the sshd of $dir"
  return $left
}

if [ "$mode" = down ]; then stop; exit $?; fi

# ---- up ---------------------------------------------------------------------------------
SSHD=$(command -v sshd || echo /usr/sbin/sshd)
[ -x "$SSHD" ] || die "sshd not found: apt-get install openssh-server (make setup)"
for p in ssh ssh-keygen; do command -v "$p" >/dev/null || die "$p not found: apt-get install openssh-client (make setup)"; done
[ "$private" -eq 0 ] || command -v unshare >/dev/null || die "unshare not found (util-linux)"
[ "$(id -u)" -eq 0 ] || die "up logs in as root with a key; run it as root"
if [ -f "$dir/pids" ]; then
  while read -r _ pid; do alive "$pid" && die "$dir already has a running sshd ($pid); down first"; done < "$dir/pids"
  rm -f "$dir/pids"
fi
id sshd >/dev/null 2>&1 || die "no user 'sshd' (sshd's privilege separation user; apt-get install openssh-server)"
if [ ! -d /run/sshd ]; then mkdir -m 755 /run/sshd; touch "$dir/created-run-sshd"; fi

rm -f "$dir"/host_ed25519* "$dir"/id_ed25519* "$dir/known_hosts"
ssh-keygen -q -t ed25519 -N '' -C armchair-sshd-local-host -f "$dir/host_ed25519"
ssh-keygen -q -t ed25519 -N '' -C armchair-sshd-local-client -f "$dir/id_ed25519"
echo "from=\"127.0.0.1\" $(cat "$dir/id_ed25519.pub")" > "$dir/authorized_keys"
chmod 600 "$dir/authorized_keys"

n_sshd=1; [ "$private" -eq 1 ] && n_sshd=$hosts
ports=()
for ((i = 0; i < n_sshd; i++)); do
  while ! port_free "$port"; do port=$((port + 1)); done
  ports+=("$port"); port=$((port + 1))
done

: > "$dir/pids"; : > "$dir/ssh_config"; : > "$dir/sshloginfile"; : > "$dir/known_hosts"
for ((i = 0; i < n_sshd; i++)); do
  cfg=$dir/sshd_config.$((i + 1))
  cat > "$cfg" <<EOF
# Generated by scripts/sshd_local.sh up $dir
Port ${ports[$i]}
ListenAddress 127.0.0.1
HostKey $dir/host_ed25519
PidFile $dir/sshd.$((i + 1)).pid
AuthorizedKeysFile $dir/authorized_keys
PermitRootLogin prohibit-password
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
AllowTcpForwarding no
X11Forwarding no
PrintMotd no
LogLevel INFO
EOF
  if [ "$private" -eq 1 ]; then
    root=$dir/host-$((i + 1))/checkout
    rm -rf "$root"; mkdir -p "$root"
    if git -C "$REPO" rev-parse --git-dir >/dev/null 2>&1; then
      (cd "$REPO" && git ls-files -z | xargs -0 cp --parents -a -t "$root" 2>/dev/null) || true
    else
      (cd "$REPO" && tar --exclude=./out --exclude=./build -cf - .) | tar -C "$root" -xf -
    fi
    [ -d "$REPO/build/bin" ] && mkdir -p "$root/build" && cp -a "$REPO/build/bin" "$root/build/"
    setsid unshare -m --propagation private \
      sh -c 'mount --bind "$1" "$2" && exec "$3" -D -e -f "$4"' sh "$root" "$REPO" "$SSHD" "$cfg" \
      >> "$dir/sshd.$((i + 1)).log" 2>&1 < /dev/null &
  else
    setsid "$SSHD" -D -e -f "$cfg" >> "$dir/sshd.$((i + 1)).log" 2>&1 < /dev/null &
  fi
  echo "sshd $!" >> "$dir/pids"
  echo "[127.0.0.1]:${ports[$i]} $(cut -d' ' -f1,2 "$dir/host_ed25519.pub")" >> "$dir/known_hosts"
done
for ((h = 1; h <= hosts; h++)); do
  p=${ports[0]}; [ "$private" -eq 1 ] && p=${ports[$((h - 1))]}
  cat >> "$dir/ssh_config" <<EOF
Host armchair-host-$h
  HostName 127.0.0.1
  Port $p
  User root
  IdentityFile $dir/id_ed25519
  IdentitiesOnly yes
  UserKnownHostsFile $dir/known_hosts
  StrictHostKeyChecking yes
  BatchMode yes
  LogLevel ERROR
EOF
  echo "1/ssh -F $dir/ssh_config armchair-host-$h" >> "$dir/sshloginfile"
done

for ((h = 1; h <= hosts; h++)); do  # up when every host takes a login
  ok=0
  for ((t = 0; t < 50; t++)); do
    if ssh -F "$dir/ssh_config" "armchair-host-$h" true 2>/dev/null; then ok=1; break; fi
    sleep 0.2
  done
  if [ $ok -eq 0 ]; then
    echo "sshd_local: armchair-host-$h takes no login" >&2
    for f in "$dir"/sshd.*.log; do echo "---- $f" >&2; tail -n 10 "$f" >&2; done
    ssh -F "$dir/ssh_config" "armchair-host-$h" true >&2 || true
    stop >/dev/null || true; exit 1
  fi
done
kind="logins to one sshd (shared file system)"
[ "$private" -eq 1 ] && kind="sshd each, private copies of the checkout at $REPO"
echo "sshd_local: up in $dir: $hosts hosts ($kind), 127.0.0.1 port(s) ${ports[*]}; hosts file $dir/sshloginfile"
