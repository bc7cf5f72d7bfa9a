#!/usr/bin/env bash
# Run libFuzzer targets for a bounded time, one after the other (one process at a time).
#   scripts/fuzz_run.sh run SECONDS TARGET...     (make fuzz / make fuzz-one)
# Each target starts from fuzz/corpus/<target>/ and fuzz/regress/<target>/; new inputs go to
# build/fuzz/corpus/<target>/, a crash to build/fuzz/crash/<target>/, the log to
# build/fuzz/logs/<target>.log. Prints one line per target (execs, crashes) and a total;
# exit status 1 when any target crashed. A crash stops that target's run (libFuzzer's
# default), the next target still runs. Extra libFuzzer flags: FUZZ_FLAGS.
#   scripts/fuzz_run.sh open                      (make fuzz-open)
# runs every input of fuzz/open/<target>/ (open findings of other parts) with FUZZ_STRICT=1
# and says, per input, whether it still fails; exit status 1 when any does.
# Arguments are checked before anything runs (exit 2); each fuzzer dies with the script.
set -uo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=fuzz_run
. "$(dirname "$SELF")/lib_cli.sh"
cd "$(dirname "$SELF")/.."
if [ "${1:-}" = open ]; then
  still=0; n=0
  for f in $(find fuzz/open -type f 2>/dev/null | sort); do
    t=$(basename "$(dirname "$f")"); n=$((n + 1))
    if FUZZ_STRICT=1 "${ARM_BOUND[@]}" build/fuzz/"$t" "$f" >/dev/null 2>&1; then echo "fixed     $f"
    else echo "still open $f"; still=$((still + 1)); fi
  done
  echo "fuzz-open: $n inputs, $still still failing"
  [ "$still" -eq 0 ]; exit
fi
case "${1:-}" in -h|--help) sed -n '2,11p' "$SELF" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ "${1:-}" = run ] || arm_usage "usage: fuzz_run.sh run SECONDS TARGET... | fuzz_run.sh open"
[ $# -ge 2 ] || arm_usage "run: SECONDS missing"
arm_int SECONDS "$2" 1 604800
secs=$2; shift 2
[ $# -gt 0 ] || arm_usage "no target"
for t in "$@"; do
  case "$t" in fuzz_*) ;; *) arm_usage "'$t' is not a fuzz target (fuzz_NAME)" ;; esac
done
total_execs=0; total_crashes=0
for t in "$@"; do
  bin=build/fuzz/$t
  if [ ! -x "$bin" ]; then echo "fuzz_run: $bin missing (make fuzz-build)" >&2; total_crashes=$((total_crashes + 1)); continue; fi
  work=build/fuzz/corpus/$t; crash=build/fuzz/crash/$t; log=build/fuzz/logs/$t.log
  mkdir -p "$work" "$crash" build/fuzz/logs
  seeds=(fuzz/corpus/"$t")
  [ -d fuzz/regress/"$t" ] && seeds+=(fuzz/regress/"$t")
  # crash-, leak-, timeout-, oom- files are failures; slow-unit- files are not (a unit over
  # 10 s, also what a process stopped by a signal leaves)
  count() { find "$crash" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
              -o -name 'oom-*' \) | wc -l; }
  before=$(count)
  start=$(date +%s)
  # -timeout: one input may take at most 10 s; -rss_limit_mb: 2 GiB (shared machine).
  "${ARM_BOUND[@]}" "$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$crash/" ${FUZZ_FLAGS:-} "$work" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  took=$(( $(date +%s) - start ))
  execs=$(grep -oP 'stat::number_of_executed_units: *\K[0-9]+' "$log" | tail -1)
  if [ -z "$execs" ]; then execs=$(grep -oP '^#\K[0-9]+(?=\s)' "$log" | tail -1); fi
  execs=${execs:-0}
  cov=$(grep -oP 'cov: \K[0-9]+' "$log" | tail -1)
  crashes=$(( $(count) - before ))
  [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ] && crashes=1
  total_execs=$((total_execs + execs)); total_crashes=$((total_crashes + crashes))
  printf '%-28s %12s execs in %4s s, cov %5s, corpus %5s, crashes %s\n' "$t" "$execs" "$took" \
    "${cov:-?}" "$(find "$work" -type f | wc -l)" "$crashes"
  if [ "$crashes" -gt 0 ]; then
    grep -m3 -E 'ERROR|FUZZ_CHECK|runtime error|SUMMARY' "$log" | sed 's/^/    /'
    find "$crash" -type f -newer "$log" -o -type f -cnewer "$work" 2>/dev/null | head -3 | sed 's/^/    input: /'
    echo "    log: $log"
  fi
done
echo "fuzz: $total_execs execs, $total_crashes crashes"
[ "$total_crashes" -eq 0 ]
