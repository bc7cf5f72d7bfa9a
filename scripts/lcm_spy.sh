#!/usr/bin/env bash
# lcm-spy with ARMCHAIR's message types (README "Watching LCM traffic"):
#   scripts/lcm_spy.sh [--lcm-url URL]     (lcm-spy's one option; anything else: exit 2)
# Builds build/armchair_types.jar if needed (make types-jar) and runs lcm-spy's class with
# it on the class path. Debian bookworm's /usr/bin/lcm-spy passes -Xincgc, which Java 17
# refuses ("Unrecognized option"), so this calls java directly. Needs a display.
set -euo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
case "${1:-}" in -h|--help) sed -n '2,6p' "$SELF" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
ARM_PROG=lcm_spy
. scripts/lib_cli.sh
args=("$@")
while [ $# -gt 0 ]; do # checked here: lcm-spy answers a bad option with its usage, exit 1
  case "$1" in
    --lcm-url|-l) arm_need "$@"; shift 2 ;;
    --lcm-url=?*) shift ;;
    *) arm_usage "unknown option '$1'" ;;
  esac
done
set -- "${args[@]+"${args[@]}"}"
make -s types-jar
exec java -Djava.net.preferIPv4Stack=true -Xmx256m \
  -cp /usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:build/armchair_types.jar \
  lcm.spy.Spy "$@"
