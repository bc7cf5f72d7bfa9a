#!/usr/bin/env bash
# Validate scenario files (docs/FORMATS.md "Scenario files") from anywhere, no PYTHONPATH:
#   scripts/validate_scenario.sh FILE...
# Runs the Python validator (python -m armchair_offline.scenario; the C parser accepts and
# rejects the same files with the same messages). Prints "FILE: ok (...)" per valid file,
# "FILE:LINE: message" per invalid one. Exit status 0 all valid, 1 one is not, 2 usage.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
case "${1:-}" in
  -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") echo "validate_scenario: name at least one scenario file (try --help)" >&2; exit 2 ;;
esac
for a in "$@"; do # the files are named as they are; an option is a usage error
  case "$a" in -*) echo "validate_scenario: unknown option '$a' (try --help)" >&2; exit 2 ;; esac
done
PY=$root/.venv/bin/python; [ -x "$PY" ] || PY=python3
PYTHONPATH="$root/offline${PYTHONPATH:+:$PYTHONPATH}" exec "$PY" -m armchair_offline.scenario "$@"
