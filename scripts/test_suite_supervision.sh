#!/usr/bin/env bash
# Supervision suite (issue 14; docs/RELIABILITY.md "Degraded missions", "The run script"):
# scripts/run_mission.sh as a supervisor, degraded missions, atomic outputs, complete logs.
# Prints one line per case and "suite-supervision: N passed, N failed".
#
# Cases:
#   usage-before-start  a flag without its value, --seed beyond int64, --max-steps 0: exit 2
#                       with the reason, before anything starts (no output folder made)
#   any-cwd             run_mission.sh run as ./run_mission.sh from scripts/ with a relative
#                       --out: the mission runs, the folder is the caller's
#   foreign-files       --out holding notes.log: untouched by a run; holding a sim.log the
#                       script did not write: exit 2, the file unchanged
#   dead-robot          armchair-robot 1 killed (SIGKILL) during a real-time mission: the
#                       run ends within 2 s, exit 1, naming the robot and its last lines
#   kill9-script        run_mission.sh killed with SIGKILL: within 1 s no process it started
#                       is alive (parent death signal)
#   scripts-usage       10 scripts of scripts/ (soak, campaign_parallel, campaign_suite,
#                       campaign_figures, replay_planner, fuzz_run, run_mission, campaign_slurm,
#                       run_tests): a value missing or out of range, an unknown scenario or
#                       method: exit 2 naming it, the --out folder not made
#   scripts-any-cwd     every script's --help run as ./NAME.sh from scripts/: exit 0 and the
#                       text (campaign_suite.sh and lcm_spy.sh printed nothing: $0 after cd)
#   kill9-scripts       kill -9 of campaign_parallel.sh (GNU parallel, 2 armchair-campaign
#                       jobs) and of soak.sh (planner, 2 robots, sim): 1 s later none alive
#   degraded-exit       robot 2 stopped (SIGSTOP) 2 s in a real-time mission: summary.json
#                       "degraded" with commands-substituted, robot 2 at fault, exit 3;
#                       with --allow-degraded exit 0
#   degraded-planner    a real-time mission whose planner has --robots 1 against 2 robots
#                       (it rejects every state): degraded, plans-missing, peer-rejections,
#                       the planner at fault (before: a success)
#   duplicate-id        two armchair-robot --id 1 in a lockstep mission: duplicate_ids = 1,
#                       duplicate-robot-ids
#   duplicate-planner   two armchair-planners on one LCM URL (two setups): the sim's summary
#                       degraded with duplicate-planners and the planner at fault; each
#                       planner's closing lines report the other's PLANs
#   full-disk           --summary on a full tmpfs (mounted in a user namespace): exit 1,
#                       "No space left on device", no summary.json and no temporary file
#   full-disk-campaign  armchair-campaign rows on a full tmpfs: with no room, exit 1 and no
#                       row file; with one page, whole rows only (each appended by one record
#                       write, cut back on a short write), exit 1; with room again the rerun
#                       resumes and completes every mission
#   full-disk-tablegen  armchair-tablegen on a full tmpfs: exit 1, the table named with the
#                       reason, no table and no temporary file
#   full-disk-figures   scripts/campaign_aggregate.py on a tmpfs with room for its tables but
#                       not its figure: exit 1 naming figure.png, the tables complete, no
#                       figure and no temporary file (scripts/atomic_out.py)
#   strict-cli          armchair-planner --robots abc / 0 / 2x, --time-limit-ms 99999999999999,
#                       a missing scenario: exit 2 with the option named (before: atoi took
#                       them, and a bad scenario gave exit 1)
#   cli-every-program   every C program (sim, planner, robot, campaign, fault proxy, tablegen,
#                       pil bridge, benches): an option without its value, an unknown or an
#                       abbreviated option, a stray word: exit 2 with one line naming it
#   strict-state        --solve state files with a 5000-character comment, trailing junk, a
#                       second 'human', step 99999999999999999999, a robot inside an obstacle,
#                       a utime that contradicts the step: each rejected with its line
#   signal-inprocess    armchair-sim --in-process of a 5-robot mission and armchair-campaign:
#                       SIGINT / SIGTERM end them within 1 s, exit 1, no summary / no torn row
#   log-wait            wait_log_summary (scripts/lcm_log_wait.sh) on a log that gets its
#                       MISSION_SUMMARY after 12 s of slow growth: it waits (no 10 s cut-off)
#                       and returns 0; on a dead logger it returns 1 with the reason
# Environment: ARM_SUP_OUT (default build/supervision).
set -uo pipefail
SELF=$(readlink -f "$0")
cd "$(dirname "$SELF")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
REPO=$PWD
BIN=$REPO/build/bin
OUT=${ARM_SUP_OUT:-build/supervision}
passed=0; failed=0
pass() { passed=$((passed + 1)); echo "ok   $1${2:+ ($2)}"; }
fail() { failed=$((failed + 1)); echo "FAIL $1: $2"; }
finish() { echo "suite-supervision: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }
for p in armchair-sim armchair-planner armchair-robot; do
  [ -x "$BIN/$p" ] || { fail build "$BIN/$p missing (run make)"; finish; }
done
unshare -rn true 2>/dev/null || { fail netns "cannot create a private network namespace"; finish; }
rm -rf "$OUT" && mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)
RUN=(scripts/run_mission.sh --no-build --no-figures)

# live_in_session SID: pids of the session that are not zombies
live_in_session() { ps -e -o sid=,stat=,pid= | awk -v s="$1" '$1 == s && $2 !~ /^Z/ { print $3 }'; }
# start_bg NAME ARGS...: run_mission.sh in its own session in the background; sets BG_PID,
# BG_SID and waits (30 s at most) until it has started the sim
start_bg() {
  local name=$1; shift
  setsid bash -c 'echo $$ >"$0"; exec "$@"' "$OUT/$name.sid" "${RUN[@]}" "$@" \
    >"$OUT/$name.out" 2>&1 &
  BG_PID=$!
  local t=0
  while ! grep -q "^run_mission: .*output" "$OUT/$name.out" 2>/dev/null && [ $t -lt 300 ]; do
    sleep 0.1; t=$((t + 1))
  done
  BG_SID=$(cat "$OUT/$name.sid" 2>/dev/null)
}
# pid_of SID PATTERN: the process of session SID whose command line matches PATTERN
pid_of() {
  local p
  for p in $(live_in_session "$1"); do
    tr '\0' ' ' 2>/dev/null <"/proc/$p/cmdline" | grep -qE "$2" && { echo "$p"; return 0; }
  done
  return 1
}
cleanup_session() { [ -n "${1:-}" ] && for p in $(live_in_session "$1"); do kill -KILL "$p" 2>/dev/null; done; }

# ---- usage-before-start -------------------------------------------------------------------
msgs=""; ok=1
for args in "--seed" "--seed 99999999999999999999" "--max-steps 0" "--timeout" "--seed 2x"; do
  d=$OUT/usage-$RANDOM
  # shellcheck disable=SC2086
  out=$("${RUN[@]}" --out "$d" $args 2>&1); rc=$?
  if [ $rc -ne 2 ] || [ -e "$d" ] || ! grep -q "^run_mission: --" <<<"$out"; then
    ok=0; msgs+="'$args': exit $rc, $(head -n 1 <<<"$out"); "
  fi
done
if [ $ok -eq 1 ]; then pass usage-before-start "5 bad command lines: exit 2, nothing started"
else fail usage-before-start "$msgs"; fi

# ---- any-cwd ------------------------------------------------------------------------------
mkdir -p "$OUT/cwd"
out=$(cd scripts && ./run_mission.sh --no-build --no-figures --out ../build/supervision-cwd-tmp 2>&1); rc=$?
if [ $rc -eq 0 ] && [ -s build/supervision-cwd-tmp/summary.json ]; then
  pass any-cwd "./run_mission.sh from scripts/, relative --out: exit 0"
else
  fail any-cwd "exit $rc: $(tail -n 2 <<<"$out" | tr '\n' ' ')"
fi
rm -rf build/supervision-cwd-tmp

# ---- foreign-files ------------------------------------------------------------------------
d=$OUT/foreign; mkdir -p "$d"; echo "mine" >"$d/notes.log"
"${RUN[@]}" --out "$d" >"$OUT/foreign.out" 2>&1; rc1=$?
"${RUN[@]}" --out "$d" >>"$OUT/foreign.out" 2>&1; rc2=$? # a second run: its own files go
d2=$OUT/foreign2; mkdir -p "$d2"; echo "mine" >"$d2/sim.log"
out=$("${RUN[@]}" --out "$d2" 2>&1); rc3=$?
if [ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] && [ "$(cat "$d/notes.log")" = mine ] && [ $rc3 -eq 2 ] &&
   [ "$(cat "$d2/sim.log")" = mine ] && [ ! -e "$d2/mission.lcmlog" ]; then
  pass foreign-files "notes.log kept over two runs; a foreign sim.log: exit 2, kept"
else
  fail foreign-files "runs $rc1 $rc2, notes.log '$(cat "$d/notes.log" 2>&1)', foreign sim.log run $rc3: $(head -n 1 <<<"$out")"
fi

# ---- dead-robot ---------------------------------------------------------------------------
start_bg dead --realtime --out "$OUT/dead"
sleep 3
rp=$(pid_of "$BG_SID" 'armchair-robot --id 1 ')
if [ -z "$rp" ]; then
  fail dead-robot "no robot 1 in session $BG_SID"
else
  t_kill=$(date +%s%N); kill -KILL "$rp"
  wait "$BG_PID"; rc=$?; t_end=$(date +%s%N)
  ms=$(( (t_end - t_kill) / 1000000 ))
  if [ $rc -eq 1 ] && [ $ms -le 2000 ] && grep -q "armchair-robot --id 1 (pid $rp) died" "$OUT/dead.out"; then
    pass dead-robot "ended ${ms} ms after the kill, robot named"
  else
    fail dead-robot "exit $rc after $ms ms: $(grep run_mission "$OUT/dead.out" | tail -n 2 | tr '\n' ' ')"
  fi
fi
cleanup_session "$BG_SID"

# ---- kill9-script -------------------------------------------------------------------------
start_bg kill9 --realtime --out "$OUT/kill9"
sleep 3
before=$(live_in_session "$BG_SID" | wc -l)
kill -KILL "$BG_SID"
sleep 1
left=$(live_in_session "$BG_SID" | tr '\n' ' ')
wait "$BG_PID" 2>/dev/null
if [ "$before" -ge 5 ] && [ -z "$left" ]; then
  pass kill9-script "$before processes before, none alive 1 s after kill -9 of the script"
else
  fail kill9-script "$before processes before; alive after: '$left'"
fi
cleanup_session "$BG_SID"

# ---- degraded-exit ------------------------------------------------------------------------
for allow in 0 1; do
  name=degraded$allow; extra=(); [ $allow -eq 1 ] && extra=(--allow-degraded)
  start_bg "$name" --realtime --out "$OUT/$name" "${extra[@]}"
  sleep 3
  rp=$(pid_of "$BG_SID" 'armchair-robot --id 2 ')
  [ -n "$rp" ] && kill -STOP "$rp" && sleep 2 && kill -CONT "$rp"
  [ -n "$rp" ] || echo "no robot 2 to stop" >>"$OUT/$name.out"
  wait "$BG_PID"; rc=$?
  eval "rc_$allow=$rc"
  cleanup_session "$BG_SID"
done
s=$OUT/degraded0/summary.json
if [ "$rc_0" -eq 3 ] && [ "$rc_1" -eq 0 ] && grep -q '"degraded": true' "$s" &&
   grep -q 'commands-substituted' "$s" && grep -q 'armchair-robot --id 2' "$s" &&
   grep -q 'DEGRADED' "$OUT/degraded0.out"; then
  pass degraded-exit "exit 3, 0 with --allow-degraded; $(sed -n 's/^  "cmds_substituted": \(.*\),/\1/p' "$s") commands substituted"
else
  fail degraded-exit "exits $rc_0 / $rc_1: $(grep -E 'degraded|at_fault' "$s" 2>&1 | tr '\n' ' ')"
fi

# ---- scripts-usage, scripts-any-cwd: every script of scripts/ a user runs -----------------
# a value missing or out of range: exit 2 with one line naming it, before anything is made
# (the --out folder named does not appear); --help from scripts/ as ./NAME.sh: exit 0
msgs=""; ok=1; n=0
bad_out=$OUT/never-made
while IFS='|' read -r script args want; do
  n=$((n + 1))
  # shellcheck disable=SC2086
  err=$(scripts/$script $args 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 2 ] || ! grep -qE -- "$want" <<<"$err" || [ -e "$bad_out" ]; then
    ok=0; msgs+="$script $args: exit $rc '$err'$([ -e "$bad_out" ] && echo ' (made the folder)'); "
  fi
  rm -rf "$bad_out"
done <<LIST
soak.sh|--out $bad_out --missions|--missions: missing value
soak.sh|--out $bad_out --missions 0|--missions: expected an integer in 1\.\.
soak.sh|--out $bad_out --interval x|--interval: expected an integer
campaign_parallel.sh|--out $bad_out --missions|--missions: missing value
campaign_parallel.sh|--out $bad_out --shards 0|--shards: expected an integer in 1\.\.
campaign_parallel.sh|--out $bad_out --scenarios nope|no scenarios/nope.scn
campaign_parallel.sh|--out $bad_out --methods fast|--methods: armchair, open-loop or no-support
campaign_suite.sh|main --out $bad_out --jobs|--jobs: missing value
campaign_suite.sh|main --out $bad_out --epsilons 2|--epsilons: '2' is not a number
campaign_figures.sh|--model|--model: missing value
replay_planner.sh|--out $bad_out --log|--log: missing value
replay_planner.sh|--out $bad_out --log /no/such.lcmlog|--log: no file
fuzz_run.sh|run 5s fuzz_lcm_plan_t|SECONDS: expected an integer
run_mission.sh|--out $bad_out --model|--model: needs a value
campaign_slurm.sh|submit --out $bad_out --missions|--missions: missing value
run_tests.sh|no-such-suite|no suite 'no-such-suite'
LIST
cwd_bad=""
for f in scripts/*.sh; do
  b=$(basename "$f")
  case "$b" in lcm_log_wait.sh|lib_cli.sh|test_suite_*) continue ;; esac # libraries; the suites run from make
  # the text itself, not only the exit status: a script that read "$0" after its cd printed
  # nothing (sed: ./NAME.sh: No such file) and still exited 0
  h=$(cd scripts && "./$b" --help 2>&1) && [ "$(grep -c . <<<"$h")" -ge 2 ] &&
    ! grep -q "No such file" <<<"$h" || cwd_bad+="$b "
done
if [ $ok -eq 1 ]; then pass scripts-usage "$n bad command lines of 10 scripts: exit 2, named, nothing made"
else fail scripts-usage "$msgs"; fi
if [ -z "$cwd_bad" ]; then pass scripts-any-cwd "every script: ./NAME.sh --help from scripts/ prints its text, exit 0"
else fail scripts-any-cwd "--help from scripts/ failed: $cwd_bad"; fi

# ---- kill9-scripts: campaign_parallel.sh and soak.sh killed with SIGKILL ------------------
# (their jobs: GNU parallel and armchair-campaign; the planner, robots and sim of the soak)
msgs=""; ok=1
for which in campaign soak; do
  rm -rf "$OUT/k9-$which"
  if [ $which = campaign ]; then
    cmd=(scripts/campaign_parallel.sh --missions 40 --shards 2 --jobs 2 --methods armchair
         --scenarios env1_sparse --out "$OUT/k9-$which" --no-aggregate --quiet)
    want=armchair-campaign
  else
    cmd=(scripts/soak.sh --missions 500 --out "$OUT/k9-$which")
    want=armchair-sim
  fi
  setsid bash -c 'echo $$ >"$0"; exec "$@"' "$OUT/k9-$which.sid" "${cmd[@]}" >"$OUT/k9-$which.out" 2>&1 &
  k9=$!
  t=0; sid=""
  while [ $t -lt 300 ]; do
    sid=$(cat "$OUT/k9-$which.sid" 2>/dev/null)
    [ -n "$sid" ] && pid_of "$sid" "$want" >/dev/null && break
    sleep 0.1; t=$((t + 1))
  done
  sleep 1
  before=$(live_in_session "$sid" | wc -l)
  kill -KILL "$sid" 2>/dev/null
  sleep 1
  left=$(live_in_session "$sid" | tr '\n' ' ')
  wait "$k9" 2>/dev/null
  if [ "$before" -lt 3 ] || [ -n "$left" ]; then
    ok=0; msgs+="$which: $before processes before, alive 1 s after: '$left'; "
  else
    msgs+="$which: $before processes, none left; "
  fi
  cleanup_session "$sid"
done
if [ $ok -eq 1 ]; then pass kill9-scripts "$msgs"; else fail kill9-scripts "$msgs"; fi

# ---- degraded-planner and duplicate-id: processes by hand in a private namespace ----------
desc=$("$BIN/armchair-sim" --scenario scenarios/env1_sparse.scn --describe)
human_table=$(sed -n 's/^human_table=//p' <<<"$desc")
airl_table=$(sed -n 's/^airl_table=//p' <<<"$desc")
by_hand() { # by_hand DIR MODE PLANNER_ROBOTS N_PLANNERS ROBOT_IDS...
  local dir=$1 mode=$2 pr=$3 np=$4; shift 4
  mkdir -p "$dir"
  unshare -rn bash -c '
    ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
    bin=$1 dir=$2 mode=$3 pr=$4 ht=$5 at=$6 np=$7; shift 7
    pids=()
    key=$dir/mission.key # the mission key (docs/SECURITY.md), as run_mission.sh makes it
    (umask 077 && od -An -v -N32 -tx1 /dev/urandom | tr -d " \n" >"$key")
    : >"$dir/planner.log"
    for _ in $(seq 1 "$np"); do
      setpriv --pdeathsig KILL "$bin/armchair-planner" --scenario scenarios/env1_sparse.scn \
          --table "$at" --robots "$pr" --deterministic --key "$key" 2>>"$dir/planner.log" & pids+=($!)
    done
    for id in "$@"; do
      setpriv --pdeathsig KILL "$bin/armchair-robot" --id "$id" --scenario scenarios/env1_sparse.scn \
          --key "$key" 2>>"$dir/robots.log" & pids+=($!)
    done
    sleep 1.5
    timeout 60 "$bin/armchair-sim" --scenario scenarios/env1_sparse.scn --table "$ht" --seed 1 \
        "--$mode" --peer-timeout-s 20 --summary "$dir/summary.json" --key "$key" 2>"$dir/sim.log" >/dev/null
    echo "sim exit $?" >"$dir/sim.rc"
    kill -TERM "${pids[@]}" 2>/dev/null; wait
  ' _ "$BIN" "$dir" "$mode" "$pr" "$human_table" "$airl_table" "$np" "$@"
}
d=$OUT/degraded-planner
by_hand "$d" realtime 1 1 1 2
s=$d/summary.json
if grep -q '"degraded": true' "$s" 2>/dev/null && grep -q 'plans-missing' "$s" &&
   grep -q '"at_fault": \["armchair-planner' "$s" && grep -q 'DEGRADED' "$d/sim.log"; then
  pass degraded-planner "$(sed -n 's/^  "plans_missing": \(.*\),/\1/p' "$s") steps without a plan, planner at fault"
else
  fail degraded-planner "$(cat "$d/sim.rc" 2>&1); $(grep -E 'degraded|at_fault|plans_missing' "$s" 2>&1 | tr '\n' ' ')"
fi
d=$OUT/duplicate-id
by_hand "$d" lockstep 2 1 1 1 2
s=$d/summary.json
if grep -q '"duplicate_ids": 1,' "$s" 2>/dev/null && grep -q 'duplicate-robot-ids' "$s" &&
   grep -q 'armchair-robot --id 1: .*answered by two processes' "$s"; then
  pass duplicate-id "two --id 1: duplicate_ids 1, robot 1 at fault"
else
  fail duplicate-id "$(cat "$d/sim.rc" 2>&1); $(grep -E 'duplicate|at_fault' "$s" 2>&1 | tr '\n' ' ')"
fi

d=$OUT/duplicate-planner
by_hand "$d" lockstep 2 2 1 2
s=$d/summary.json
dp=$(sed -n 's/^  "duplicate_plans": \(.*\),/\1/p' "$s" 2>/dev/null)
nd=$(grep -c 'armchair-planner: DUPLICATE: [1-9][0-9]* PLANs of another planner' "$d/planner.log" 2>/dev/null)
if [ "${dp:-0}" -gt 0 ] && grep -q '"degraded_reasons": \[[^]]*"duplicate-planners"' "$s" &&
   grep -q '"armchair-planner: .*answered by two planners' "$s" && grep -q 'DEGRADED' "$d/sim.log" &&
   [ "$nd" = 2 ]; then
  pass duplicate-planner "two planners on one URL: $dp PLANs beyond the states sent, both planners report the other"
else
  fail duplicate-planner "$(cat "$d/sim.rc" 2>&1); duplicate_plans '$dp', planners reporting $nd; $(grep -E 'degraded_reasons|at_fault' "$s" 2>&1 | tr '\n' ' ')"
fi

# ---- full-disk ----------------------------------------------------------------------------
d=$OUT/fulldisk; mkdir -p "$d/fs"
unshare -rm bash -c '
  mount -t tmpfs -o size=16k tmpfs "$1/fs" || exit 9
  head -c 16384 /dev/zero >"$1/fs/fill" 2>/dev/null
  "$2/armchair-sim" --scenario scenarios/env1_sparse.scn --in-process --deterministic \
      --max-steps 3 --summary "$1/fs/summary.json" >/dev/null 2>"$1/sim.log"
  echo $? >"$1/rc"; ls -A "$1/fs" >"$1/ls"
' _ "$d" "$BIN"
if [ "$(cat "$d/rc")" = 1 ] && grep -q "No space left on device" "$d/sim.log" &&
   [ "$(cat "$d/ls")" = fill ]; then
  pass full-disk "exit 1, $(grep -o 'summary.json: .*' "$d/sim.log"), only the filler file there"
else
  fail full-disk "exit $(cat "$d/rc" 2>&1), files '$(tr '\n' ' ' <"$d/ls" 2>&1)': $(tail -n 1 "$d/sim.log")"
fi

# ---- full-disk-campaign: whole rows only, a rerun resumes; no file when nothing fits ------
d=$OUT/fulldisk-campaign; rm -rf "$d"; mkdir -p "$d/fs"
unshare -rm bash -c '
  d=$1 bin=$2
  camp() { "$bin/armchair-campaign" --scenario scenarios/env1_sparse.scn --method no-support \
               --missions 60 --out "$d/fs/c" --quiet; }
  mount -t tmpfs -o size=16k tmpfs "$d/fs" || exit 9
  head -c 16384 /dev/zero >"$d/fs/fill" 2>/dev/null   # nothing free: not even the header
  camp 2>"$d/none.err"; echo $? >"$d/none.rc"; ls -A "$d/fs/c" >"$d/none.ls" 2>/dev/null
  rm "$d/fs/fill"; head -c 12288 /dev/zero >"$d/fs/fill"  # one page free: some rows
  camp 2>"$d/full.err"; echo $? >"$d/full.rc"
  cp "$d"/fs/c/*.csv "$d/full.csv"
  rm "$d/fs/fill"                                        # room again: the rerun resumes
  camp 2>"$d/resume.err"; echo $? >"$d/resume.rc"
  cp "$d"/fs/c/*.csv "$d/resumed.csv"
' _ "$d" "$BIN"
rows_full=$(grep -v '^#' "$d/full.csv" 2>/dev/null | tail -n +2 | wc -l)
last=$(tail -c 1 "$d/full.csv" 2>/dev/null | od -An -c | tr -d ' ')
torn=$(grep -v '^#' "$d/full.csv" 2>/dev/null | awk -F, 'NR == 1 { n = NF } NF != n { t++ } END { print t + 0 }')
uniq_resumed=$(grep -v '^#' "$d/resumed.csv" 2>/dev/null | tail -n +2 | cut -d, -f1 | sort -un | wc -l)
if [ "$(cat "$d/none.rc" 2>&1)" = 1 ] && grep -q "No space left on device" "$d/none.err" &&
   [ ! -s "$d/none.ls" ] && [ "$(cat "$d/full.rc")" = 1 ] &&
   grep -q "No space left on device (nothing of this record written)" "$d/full.err" &&
   [ "$rows_full" -gt 0 ] && [ "$last" = '\n' ] && [ "$torn" = 0 ] &&
   [ "$(cat "$d/resume.rc")" = 0 ] && [ "$uniq_resumed" = 60 ]; then
  pass full-disk-campaign "no room: exit 1, no row file; one page: $rows_full whole rows, exit 1; the rerun completed 60"
else
  fail full-disk-campaign "none: exit $(cat "$d/none.rc" 2>&1) files '$(cat "$d/none.ls" 2>&1)'; full: exit $(cat "$d/full.rc" 2>&1), $rows_full rows, last byte '$last', torn $torn ($(tail -n 1 "$d/full.err" 2>&1)); resume: exit $(cat "$d/resume.rc" 2>&1), $uniq_resumed missions"
fi

# ---- full-disk-tablegen: a table on a full tmpfs: exit 1, named, no file -------------------
d=$OUT/fulldisk-tablegen; rm -rf "$d"; mkdir -p "$d/fs"
unshare -rm bash -c '
  mount -t tmpfs -o size=16k tmpfs "$1/fs" || exit 9
  head -c 16384 /dev/zero >"$1/fs/fill" 2>/dev/null
  "$2/armchair-tablegen" --out "$1/fs/t" --kind human scenarios/env1_sparse.scn 2>"$1/tg.err"
  echo $? >"$1/rc"; ls -A "$1/fs/t" >"$1/ls" 2>&1
' _ "$d" "$BIN"
if [ "$(cat "$d/rc")" = 1 ] && grep -q "env1_sparse.human.tbl: write failed: No space left on device (no table written)" "$d/tg.err" &&
   [ ! -s "$d/ls" ]; then
  pass full-disk-tablegen "exit 1, '$(grep -o 'write failed.*' "$d/tg.err")', no file"
else
  fail full-disk-tablegen "exit $(cat "$d/rc" 2>&1), files '$(cat "$d/ls" 2>&1)': $(tail -n 1 "$d/tg.err" 2>&1)"
fi

# ---- full-disk-figures: campaign_aggregate.py with room for its tables, not its figure ----
d=$OUT/fulldisk-figures; rm -rf "$d"; mkdir -p "$d/rows" "$d/fs"
PY=$REPO/.venv/bin/python; [ -x "$PY" ] || PY=python3
cp "$OUT/fulldisk-campaign/resumed.csv" "$d/rows/env1_sparse.no-support.shard-0-of-1.csv" 2>/dev/null
unshare -rm bash -c '
  mount -t tmpfs -o size=64k tmpfs "$1/fs" || exit 9
  mkdir "$1/fs/agg"; head -c 32768 /dev/zero >"$1/fs/fill"   # 8 pages: the tables, not the figure
  MPLBACKEND=Agg "$2" scripts/campaign_aggregate.py "$1/rows" --out "$1/fs/agg" --quiet 2>"$1/agg.err"
  echo $? >"$1/rc"; ls -A "$1/fs/agg" | tr "\n" " " >"$1/ls"
' _ "$d" "$PY"
if [ "$(cat "$d/rc")" = 1 ] && grep -q "figure.png: No space left on device (nothing written)" "$d/agg.err" &&
   [ "$(cat "$d/ls")" = "merged.csv table.csv table.md table_vs_paper.md " ]; then
  pass full-disk-figures "exit 1, '$(cat "$d/agg.err")'; the four tables complete, no figure, no temporary file"
else
  fail full-disk-figures "exit $(cat "$d/rc" 2>&1), files '$(cat "$d/ls" 2>&1)': $(tail -n 1 "$d/agg.err" 2>&1)"
fi

# ---- strict-cli ---------------------------------------------------------------------------
SCN=scenarios/env1_sparse.scn
good=$OUT/good.state; printf 'human 0 0\n' >"$good"
msgs=""; ok=1
for bad in "--robots abc" "--robots 0" "--robots 2x" "--time-limit-ms 99999999999999"; do
  # shellcheck disable=SC2086
  out=$("$BIN/armchair-planner" --solve "$SCN" --state "$good" $bad 2>&1 >/dev/null); rc=$?
  opt=${bad%% *}
  if [ $rc -ne 2 ] || ! grep -q "armchair-planner: $opt: expected an integer" <<<"$out"; then
    ok=0; msgs+="'$bad': exit $rc '$out'; "
  fi
done
out=$("$BIN/armchair-planner" --solve "$OUT/no-such.scn" --state "$good" 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] || { ok=0; msgs+="missing scenario: exit $rc; "; }
if [ $ok -eq 1 ]; then pass strict-cli "4 bad values and a missing scenario: exit 2, option named"
else fail strict-cli "$msgs"; fi

# ---- cli-every-program: the shared option parser (core/cli.h) ---------------------------
# each program: an option without its value at the end, an unknown option, an abbreviated
# option, a stray word (tablegen takes words: its scenario files) -> exit 2, one line on
# stderr naming the word, nothing on stdout; --help -> exit 0, usage on stdout
msgs=""; ok=1; n=0
cli_case() { # cli_case PROGNAME WANT-REGEX ARGS...
  local name=$1 want=$2 out err rc; shift 2
  out=$("$@" 2>"$OUT/cli.err"); rc=$?; err=$(cat "$OUT/cli.err")
  n=$((n + 1))
  if [ $rc -ne 2 ] || [ -n "$out" ] || [ "$(wc -l <<<"$err")" -ne 1 ] ||
     ! grep -qE "^$name: .*$want" <<<"$err"; then
    ok=0; msgs+="'${*:2}': exit $rc, stderr '$err'; "
  fi
}
while read -r prog pre value abbrev; do
  exe=$BIN/$prog; [ "$pre" = - ] && pre=""
  [ -x "$exe" ] || { ok=0; msgs+="$prog not built; "; continue; }
  # shellcheck disable=SC2086
  {
    cli_case "$prog" "$value: missing value" "$exe" $pre "$value"
    cli_case "$prog" "unknown option '--no-such-option'" "$exe" $pre --no-such-option
    cli_case "$prog" "unknown option '${abbrev%%=*}': options are written in full" "$exe" $pre "$abbrev"
    [ "$prog" = armchair-tablegen ] ||
      cli_case "$prog" "unexpected argument 'stray'" "$exe" $pre stray
    h=$("$exe" $pre --help 2>/dev/null); rc=$?
    if [ $rc -ne 0 ] || ! grep -qi usage <<<"$h"; then ok=0; msgs+="$prog --help: exit $rc; "; fi
  }
done <<'LIST'
armchair-sim - --seed --max-step=3
armchair-planner - --robots --rob=2
armchair-robot - --id --watchdog=2
armchair-campaign - --missions --miss=3
armchair-fault-proxy relay --seed --drop-pla=0.1
armchair-tablegen - --kind --mod=x
armchair-pil-bridge - --id --icount=2
bench-planner - --seed --stall=3
bench-auth - --iters --iter=500
LIST
if [ $ok -eq 1 ]; then pass cli-every-program "9 programs, $n bad command lines: exit 2 with one line; --help exit 0"
else fail cli-every-program "$msgs"; fi

# ---- strict-state -------------------------------------------------------------------------
msgs=""; ok=1
long=$(head -c 5000 /dev/zero | tr '\0' x)
check_state() { # check_state NAME EXPECTED-REGEX CONTENT
  local f=$OUT/$1.state out rc
  printf '%b' "$3" >"$f"
  out=$("$BIN/armchair-planner" --solve "$SCN" --state "$f" 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 2 ] || ! grep -qE "$2" <<<"$out"; then ok=0; msgs+="$1: exit $rc '$out'; "; fi
}
printf '# %s\nhuman 0 0\n' "$long" >"$OUT/longline.state"
out=$("$BIN/armchair-planner" --solve "$SCN" --state "$OUT/longline.state" --deterministic 2>&1 >/dev/null); rc=$?
[ $rc -eq 0 ] || [ $rc -eq 3 ] || { ok=0; msgs+="long comment: exit $rc '$(tail -n 1 <<<"$out")'; "; }
check_state junk ':1: .human. takes two values' 'human 0 0 junk\n'
check_state duphuman ":2: duplicate 'human' \(first on line 1\)" 'human 0 0\nhuman 1 0\n'
check_state overflow ':2: step: expected an integer in 0..1000' 'human 0 0\nstep 99999999999999999999\n'
check_state obstacle ':2: robot 1 at \(2.5, 1.5\) is inside the obstacle cell \(2, 1\)' 'human 0 0\nrobot 1 2.5 0 1.5 0\n'
check_state outside ':2: robot 2 RY: expected a real in \[0, 7\]' 'human 0 0\nrobot 2 1.5 0 -0.5 0\n'
check_state utime ':3: utime 5 is not step 2' 'human 0 0\nstep 2\nutime 5\n'
check_state duprobot ":3: duplicate 'robot 1' \(first on line 2\)" 'human 0 0\nrobot 1 2.5 0 0.5 0\nrobot 1 2.5 0 0.5 0\n'
if [ $ok -eq 1 ]; then pass strict-state "a 5000-character comment read; 7 bad files rejected at their line"
else fail strict-state "$msgs"; fi

# ---- signal-inprocess ---------------------------------------------------------------------
# a mission long enough to be inside the planner when the signal comes: 5 robots of a
# scenario made here from env1 (robots on free cells of the bottom rows)
scn5=$OUT/env5.scn
sed 's/^H \. 1 \. \. \. \.$/H . 1 3 4 5 ./' "$SCN" >"$scn5"
msgs=""; ok=1
for sig in INT TERM; do
  rm -f "$OUT/sig.json"
  "$BIN/armchair-sim" --scenario "$scn5" --table "$human_table" --airl-table "$airl_table" \
      --in-process --deterministic --summary "$OUT/sig.json" >/dev/null 2>"$OUT/sig-$sig.log" &
  sp=$!
  sleep 2
  if ! kill -0 "$sp" 2>/dev/null; then ok=0; msgs+="SIG$sig: the mission ended before the signal ($(tail -n 1 "$OUT/sig-$sig.log")); "; continue; fi
  t0=$(date +%s%N); kill -"$sig" "$sp"; wait "$sp"; rc=$?; ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  if [ $rc -ne 1 ] || [ $ms -gt 1000 ] || [ -e "$OUT/sig.json" ] || ls "$OUT"/sig.json.tmp.* >/dev/null 2>&1; then
    ok=0; msgs+="SIG$sig: exit $rc after $ms ms, summary $(ls "$OUT"/sig.json* 2>/dev/null | tr '\n' ' '); "
  else
    msgs+="SIG$sig ${ms} ms; "
  fi
done
if [ -x "$BIN/armchair-campaign" ]; then
  cd_out=$OUT/campaign; rm -rf "$cd_out"; mkdir -p "$cd_out"
  "$BIN/armchair-campaign" --scenario "$scn5" --human-table "$human_table" --airl-table "$airl_table" \
      --method armchair --missions 4 --out "$cd_out" --quiet >/dev/null 2>"$OUT/camp.log" &
  cp_=$!
  sleep 2
  t0=$(date +%s%N); kill -INT "$cp_"; wait "$cp_"; rc=$?; ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  torn=$(cat "$cd_out"/*.csv 2>/dev/null | grep -v '^#' | awk -F, 'NR > 1 && NF != n { t++ } NR == 1 { n = NF } END { print t + 0 }')
  if [ $rc -ne 1 ] || [ $ms -gt 1000 ] || [ "$torn" != 0 ]; then
    ok=0; msgs+="campaign: exit $rc after $ms ms, torn rows $torn ($(tail -n 1 "$OUT/camp.log")); "
  else
    msgs+="campaign ${ms} ms"
  fi
fi
if [ $ok -eq 1 ]; then pass signal-inprocess "$msgs"; else fail signal-inprocess "$msgs"; fi

# ---- log-wait -----------------------------------------------------------------------------
. scripts/lcm_log_wait.sh
log=$OUT/slow.lcmlog; : >"$log"
( for i in $(seq 1 24); do echo "event $i" >>"$log"; sleep 0.5; done; echo MISSION_SUMMARY >>"$log"; sleep 30 ) &
writer=$!
t0=$SECONDS
wait_log_summary "$log" "$writer" 5; r1=$?
dt=$((SECONDS - t0))
kill "$writer" 2>/dev/null; wait "$writer" 2>/dev/null
log2=$OUT/dead.lcmlog; : >"$log2"
( sleep 0.5 ) & dead=$!
wait_log_summary "$log2" "$dead" 5; r2=$?; why=$LOG_WAIT_WHY
if [ $r1 -eq 0 ] && grep -q MISSION_SUMMARY "$log" && [ $dt -ge 11 ] && [ $r2 -eq 1 ] &&
   grep -q "exited before" <<<"$why"; then
  pass log-wait "waited ${dt} s for a slow log; a dead logger: '$why'"
else
  fail log-wait "slow log: return $r1 after $dt s; dead logger: return $r2 '$why'"
fi

finish
