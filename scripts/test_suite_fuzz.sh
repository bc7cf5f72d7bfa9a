#!/usr/bin/env bash
# Suite "fuzz" of `make test` (scripts/run_tests.sh): every fuzz target of build/fuzz/ runs
# once over its seed corpus fuzz/corpus/<target>/ and its regression inputs
# fuzz/regress/<target>/ (inputs that crashed once), without fuzzing. One test = one input;
# a crash fails that input and the run goes on with the next. Closing line:
#   suite-fuzz: N passed, N failed
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
passed=0; failed=0
targets=$(cd fuzz && ls fuzz_*.c 2>/dev/null | sed 's/\.c$//')
[ -n "$targets" ] || { echo "suite-fuzz: 0 passed, 1 failed (no fuzz/fuzz_*.c)"; exit 1; }
for t in $targets; do
  bin=build/fuzz/$t
  if [ ! -x "$bin" ]; then
    echo "FAIL $t: $bin missing (make fuzz-build)"; failed=$((failed + 1)); continue
  fi
  mapfile -t files < <(find fuzz/corpus/"$t" fuzz/regress/"$t" -type f 2>/dev/null | sort)
  if [ ${#files[@]} -eq 0 ]; then echo "FAIL $t: no inputs"; failed=$((failed + 1)); continue; fi
  p=0; f=0; i=0
  while [ $i -lt ${#files[@]} ]; do
    out=$("$bin" -rss_limit_mb=2048 -timeout=20 "${files[@]:$i}" 2>&1); rc=$?
    n=$(grep -c '^Executed ' <<<"$out")
    p=$((p + n)); i=$((i + n))
    if [ $rc -ne 0 ]; then
      bad=${files[$i]:-?}
      f=$((f + 1)); i=$((i + 1))
      echo "FAIL $t: $bad"
      grep -E 'ERROR|FUZZ_CHECK|runtime error|SUMMARY|#[0-9]+ 0x' <<<"$out" | head -12 | sed 's/^/    /'
    fi
  done
  if [ $f -eq 0 ]; then echo "ok   $t ($p inputs)"; else echo "FAIL $t ($p inputs passed, $f failed)"; fi
  passed=$((passed + p)); failed=$((failed + f))
done
echo "suite-fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
