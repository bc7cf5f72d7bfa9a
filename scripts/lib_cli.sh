# shellcheck shell=bash
# Shared by the scripts of scripts/ (issue 14, docs/RELIABILITY.md "The scripts"): strict
# arguments checked before anything starts, and children bound to the script.
#   . "$(dirname "$(readlink -f "$0")")/lib_cli.sh"; ARM_PROG=soak
#   arm_need "$@"                      in a case branch: the option has a value, else usage
#   arm_int OPT VALUE LO HI            a decimal integer LO..HI (no sign, no junk), else usage
#   arm_usage MESSAGE                  "PROG: MESSAGE (try --help)" on stderr, exit 2
#   arm_abspath PATH                   PATH taken from the caller's directory (ARM_CALLER_PWD)
#   arm_no_args "$@"                   a script without arguments (the test suites): --help
#                                      prints its opening comment, exit 0; any word: usage
#   "${ARM_BOUND[@]}" CMD ARGS... &    CMD dies with the script, also after kill -9 of it
#                                      (setpriv --pdeathsig KILL: the kernel signals it when
#                                      its parent, the script, dies); a job run by another
#                                      program (GNU parallel) is bound with `exec` in front
#   arm_parent_alive                   in a background loop of the script: false once the
#                                      script is gone (a loop that polls it ends in 1 s)
ARM_PROG=${ARM_PROG:-$(basename "$0" .sh)}
ARM_CALLER_PWD=${ARM_CALLER_PWD:-$PWD}
ARM_SCRIPT_PID=$$
if command -v setpriv >/dev/null 2>&1; then ARM_BOUND=(setpriv --pdeathsig KILL); else ARM_BOUND=(); fi

arm_usage() { echo "$ARM_PROG: $* (try --help)" >&2; exit 2; }
arm_need() { [ $# -ge 2 ] && [ -n "$2" ] || arm_usage "$1: missing value"; }
arm_int() {
  local opt=$1 v=$2 lo=$3 hi=$4
  [[ "$v" =~ ^[0-9]+$ ]] && [ ${#v} -le 18 ] && [ $((10#$v)) -ge "$lo" ] && [ $((10#$v)) -le "$hi" ] ||
    arm_usage "$opt: expected an integer in $lo..$hi, got '$v'"
}
arm_abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$ARM_CALLER_PWD/$1" ;; esac; }
arm_parent_alive() { kill -0 "$ARM_SCRIPT_PID" 2>/dev/null; }
arm_no_args() {
  case "${1:-}" in
    "") return 0 ;;
    -h|--help) sed -n '2,/^[^#]/p' "$(readlink -f "$0")" | sed '/^[^#]/d; s/^# \{0,1\}//'; exit 0 ;;
    -*) arm_usage "unknown option '$1'" ;;
    *) arm_usage "unexpected argument '$1': the suite takes none" ;;
  esac
}
