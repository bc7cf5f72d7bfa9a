#!/usr/bin/env bash
# Run ARMCHAIR's test suites and print one closing line "tests: N passed, N failed".
# Usage: scripts/run_tests.sh SUITE...   (suites: c python, and those of mk/*.mk:
#   a suite "x" runs scripts/test_suite_x.sh, which prints "suite-x: N passed, N failed").
# Exit status: non-zero when any test failed or a suite could not run.
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export PYTHONPATH="$PWD/offline:$PWD/build/lcmgen/python:$PWD/scripts${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg
passed=0; failed=0; broken=()

run_c() {
  local bins
  # build/san/tests: every test with the sanitizers; build/rel/tests: those also built as
  # the programs are (-O2, mk/tests_rel.mk)
  bins=$(find build/san/tests build/rel/tests -type f -perm -u+x -name 'test_*' ! -name '*.d' \
         2>/dev/null | sort)
  if [ -z "$bins" ]; then broken+=("c: no test binaries (run make test-bins)"); return; fi
  for b in $bins; do
    local out rc p f
    out=$("$b" 2>&1); rc=$?
    p=$(grep -oP '\[  PASSED  \] \K[0-9]+' <<<"$out" | tail -1); p=${p:-0}
    f=$(grep -oP '\[  FAILED  \] \K[0-9]+' <<<"$out" | tail -1); f=${f:-0}
    if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
    passed=$((passed + p)); failed=$((failed + f))
    if [ $rc -ne 0 ]; then echo "$out"; echo "FAIL $b (exit $rc)"; else echo "ok   $b ($p)"; fi
  done
}

run_python() {
  if [ ! -x .venv/bin/python ]; then broken+=("python: no .venv (run make setup)"); return; fi
  local out rc p f
  out=$(.venv/bin/python -m pytest -q -rs -p no:cacheprovider tests/offline 2>&1); rc=$?
  echo "$out" | tail -n 25
  p=$(grep -oP '[0-9]+(?= passed)' <<<"$out" | tail -1); p=${p:-0}
  f=$(grep -oP '[0-9]+(?= failed)' <<<"$out" | tail -1); f=${f:-0}
  e=$(grep -oP '[0-9]+(?= error)' <<<"$out" | tail -1); e=${e:-0}
  f=$((f + e))
  if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  passed=$((passed + p)); failed=$((failed + f))
}

run_script_suite() {
  local s=$1 out rc p f
  out=$(scripts/test_suite_"$s".sh 2>&1); rc=$?
  echo "$out" | tail -n 40
  p=$(grep -oP "^suite-$s: \K[0-9]+(?= passed)" <<<"$out" | tail -1); p=${p:-0}
  f=$(grep -oP "^suite-$s: [0-9]+ passed, \K[0-9]+(?= failed)" <<<"$out" | tail -1); f=${f:-0}
  if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  passed=$((passed + p)); failed=$((failed + f))
}

# every suite named must exist before any runs (usage: exit 2)
case "${1:-}" in -h|--help) sed -n '2,5p' "$SELF" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ $# -gt 0 ] || { echo "run_tests: name at least one suite (try --help)" >&2; exit 2; }
for s in "$@"; do
  case "$s" in c|python) ;; *)
    [ -x scripts/test_suite_"$s".sh ] ||
      { echo "run_tests: no suite '$s' (no scripts/test_suite_$s.sh; try --help)" >&2; exit 2; } ;;
  esac
done
for s in "$@"; do
  echo "== suite $s"
  case "$s" in
    c) run_c ;;
    python) run_python ;;
    *) if [ -x scripts/test_suite_"$s".sh ]; then run_script_suite "$s";
       else broken+=("$s: no scripts/test_suite_$s.sh"); fi ;;
  esac
done
for b in "${broken[@]+"${broken[@]}"}"; do echo "BROKEN $b"; failed=$((failed + 1)); done
echo "tests: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
