#!/usr/bin/env bash
# Suite "tools" (issue 15): what a user with only `make setup` does with a scenario of their
# own, and the tools around it. Cases:
#   tables-clean        make tables (armchair-tablegen) writes nothing: git status is the
#                       same before and after, and tables-check finds every table equal
#   own-missing-table   a new .scn in a temporary folder: run_mission.sh, armchair-campaign and
#                       armchair-sim refuse it naming data/tables/<name>.human.tbl and the
#                       armchair-tablegen command that makes it
#   own-validate        scripts/validate_scenario.sh accepts it (from another directory), and
#                       rejects a broken copy naming file and line
#   own-tables          the README's command compiles its two tables, the loader takes them
#   own-mission         one armchair mission over LCM (run_mission.sh, private namespace): it
#                       ends, and the metrics recomputed from the log agree
#   own-campaign        a small campaign of the three methods (armchair-campaign) and its
#                       table (scripts/campaign_aggregate.py)
#   random-campaign     campaign_random.py on 4 layouts: the table has 4 missions per method;
#                       a rerun in 2 shards + --aggregate-only gives the same table
#   c-format            make format-check passes; a misformatted file is caught
#   help-everywhere     every program of build/bin and every script of scripts/ (found, not
#                       listed: executable *.sh, *.py with a __main__): --help exit 0 with its
#                       text on stdout; an unknown option exit 2, one line on stderr, nothing
#                       on stdout
#   types-jar-decodes   make types-jar; every event of the own mission's log decodes through
#                       the jar by fingerprint (tools/java/LogDecode.java, lcm-spy's lookup),
#                       headless, on every channel the mission publishes
# Prints "suite-tools: N passed, N failed"; exit status non-zero on a failure.
set -uo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
REPO=$PWD
BIN=$REPO/build/bin
PY=$REPO/.venv/bin/python
[ -x "$PY" ] || PY=python3
export PYTHONPATH="$REPO/offline:$REPO/build/lcmgen/python:$REPO/scripts${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND=Agg
passed=0; failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1"; shift; for l in "$@"; do sed 's/^/     /' <<<"$l" | head -n 20; done
         failed=$((failed + 1)); }
finish() { echo "suite-tools: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }

for b in armchair-tablegen armchair-campaign armchair-sim armchair-planner armchair-robot; do
  [ -x "$BIN/$b" ] || { fail "build" "$BIN/$b missing (make all)"; finish; }
done
TMP=$(mktemp -d /tmp/armchair-tools.XXXXXX)
NAME=userpath_$$
cleanup() { rm -rf "$TMP"; rm -f "data/tables/$NAME.human.tbl" "data/tables/$NAME.airl.tbl"; }
trap cleanup EXIT

# ---- --help and a usage error everywhere ----------------------------------------------------
# Libraries (lib_cli.sh, lcm_log_wait.sh: sourced, not executable; atomic_out.py, arm_cli.py:
# no __main__) are not programs. A test suite is asked only when it answers --help through
# lib_cli.sh's arm_no_args (else --help would run it, this suite included).
# The time-out only catches a script that would start working instead: under a load of 15
# a Python script's imports alone took minutes here.
help_bad=(); declare -A n_help=([bin]=0 [sh]=0 [py]=0)
help_case() { # help_case KIND NAME CMD...: --help, then an unknown option
  local name=$2 out err rc; n_help[$1]=$((n_help[$1] + 1)); shift 2
  out=$(timeout -k 5 600 "$@" --help 2>/dev/null); rc=$?
  [ $rc -eq 0 ] && [ "$(grep -c . <<<"$out")" -ge 1 ] ||
    help_bad+=("$name --help: exit $rc, $(grep -c . <<<"$out") lines on stdout")
  out=$(timeout -k 5 600 "$@" --no-such-option 2>"$TMP/help.err"); rc=$?; err=$(cat "$TMP/help.err")
  [ $rc -eq 2 ] && [ -z "$out" ] && [ -n "$err" ] && [ "$(wc -l <<<"$err")" -eq 1 ] ||
    help_bad+=("$name --no-such-option: exit $rc, stdout '${out:0:80}', stderr '${err:0:300}'")
}
for f in "$BIN"/*; do
  [ -f "$f" ] && [ -x "$f" ] && help_case bin "${f#"$REPO"/}" "$f"
done
for f in scripts/*.sh; do
  [ -x "$f" ] || continue
  case "$f" in scripts/test_suite_*)
    grep -q '^\. scripts/lib_cli.sh && arm_no_args "\$@"' "$f" ||
      { help_bad+=("$f: no arm_no_args, --help would run it"); continue; } ;;
  esac
  help_case sh "$f" "$f"
done
for f in scripts/*.py; do
  grep -q '^if __name__ == "__main__":' "$f" && help_case py "$f" "$PY" "$f"
done
help_n="${n_help[bin]} programs, ${n_help[sh]} shell and ${n_help[py]} Python scripts"
if [ ${#help_bad[@]} -eq 0 ] && [ "${n_help[bin]}" -gt 0 ] && [ "${n_help[sh]}" -gt 0 ] &&
   [ "${n_help[py]}" -gt 0 ]; then
  ok "help-everywhere ($help_n)"
else
  fail help-everywhere "asked: $help_n" "${help_bad[@]+"${help_bad[@]}"}"
fi

# ---- make tables writes nothing -----------------------------------------------------------
before=$(git status --porcelain 2>&1)
out=$(make -s tables 2>&1); rc=$?
after=$(git status --porcelain 2>&1)
if [ $rc -eq 0 ] && [ "$before" = "$after" ] && make -s tables-check >/dev/null 2>&1; then
  ok tables-clean
else
  fail tables-clean "make tables exit $rc" "$out" "git status before:" "$before" "after:" "$after"
fi

# ---- a scenario of one's own, outside the repository ---------------------------------------
SCN=$TMP/$NAME.scn
cat >"$SCN" <<'EOF'
# A layout of my own: the fixed obstacles and F, other targets and starts.
map:
. . A . . . F
. . . . O . .
. . . . O B .
. . . . . . .
. . O . . . .
1 . O . . 2 .
. . . H . . B
EOF
o1=$(scripts/run_mission.sh --scenario "$SCN" --no-figures --out "$TMP/m0" 2>&1); r1=$?
o2=$("$BIN/armchair-campaign" --scenario "$SCN" --method armchair --missions 1 \
     --out "$TMP/c0" --quiet 2>&1); r2=$?
o3=$("$BIN/armchair-sim" --scenario "$SCN" --in-process 2>&1); r3=$?
want="data/tables/$NAME.human.tbl is missing; make it with: build/bin/armchair-tablegen $SCN"
if [ $r1 -ne 0 ] && [ $r2 -eq 2 ] && [ $r3 -eq 2 ] && grep -qF "$want" <<<"$o1" &&
   grep -qF "$want" <<<"$o2" && grep -qF "$want" <<<"$o3"; then
  ok own-missing-table
else
  fail own-missing-table "want: $want" "run_mission ($r1): $o1" "campaign ($r2): $o2" "sim ($r3): $o3"
fi

o1=$(cd / && "$REPO/scripts/validate_scenario.sh" "$SCN" 2>&1); r1=$?
sed '5d' "$SCN" >"$TMP/broken.scn"
o2=$(cd / && "$REPO/scripts/validate_scenario.sh" "$TMP/broken.scn" 2>&1); r2=$?
if [ $r1 -eq 0 ] && grep -q "^$SCN: ok (3 targets, 2 robots" <<<"$o1" && [ $r2 -eq 1 ] &&
   grep -q "^$TMP/broken.scn:[0-9]*: " <<<"$o2"; then
  ok own-validate
else
  fail own-validate "valid ($r1): $o1" "broken ($r2): $o2"
fi

o1=$("$BIN/armchair-tablegen" "$SCN" 2>&1); r1=$?
o2=$("$PY" -c "
from armchair_offline import scenario, tables
s = scenario.load('$SCN')
for k in ('human', 'airl'):
    h, p = tables.read_table(f'data/tables/{s.name}.{k}.tbl', scn=s, kind=k)
    assert p.shape == (8, 49, 5) and h['source'].startswith(('pi_star.pt', 'pi_hat.pt')), h
print('loaded')" 2>&1); r2=$?
if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ "$(grep -c '^wrote data/tables/' <<<"$o1")" -eq 2 ]; then
  ok own-tables
else
  fail own-tables "tablegen ($r1): $o1" "load ($r2): $o2"
fi

o1=$(scripts/run_mission.sh --scenario "$SCN" --seed 2 --no-figures --out "$TMP/m1" 2>&1); r1=$?
if [ $r1 -eq 0 ] && [ -s "$TMP/m1/mission.lcmlog" ] && [ -s "$TMP/m1/summary.json" ] &&
   grep -q "metrics recomputed from the log agree" <<<"$o1"; then
  ok own-mission
else
  fail own-mission "run_mission ($r1):" "$o1"
fi

o1=""; r1=0
for m in armchair open-loop no-support; do
  o1+=$("$BIN/armchair-campaign" --scenario "$SCN" --method "$m" --missions 3 --seed 5 \
        --out "$TMP/c1" --quiet 2>&1) || r1=1
done
o2=$("$PY" scripts/campaign_aggregate.py "$TMP/c1" --resamples 200 --no-figure 2>&1); r2=$?
if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ "$(ls "$TMP/c1"/$NAME.*.csv | wc -l)" -eq 3 ] &&
   [ -s "$TMP/c1/table.md" ]; then
  ok own-campaign
else
  fail own-campaign "campaign ($r1): $o1" "aggregate ($r2): $o2"
fi

# ---- random layouts ------------------------------------------------------------------------
RND=(--layouts 4 --seed 7 --jobs 2 --resamples 200 --quiet)
o1=$("$PY" scripts/campaign_random.py "${RND[@]}" --out "$TMP/r1" 2>&1); r1=$?
o2=""; r2=0
for s in 0 1; do
  o2+=$("$PY" scripts/campaign_random.py "${RND[@]}" --shard $s/2 --out "$TMP/r2" 2>&1) || r2=1
done
o2+=$("$PY" scripts/campaign_random.py "${RND[@]}" --aggregate-only --out "$TMP/r2" 2>&1) || r2=1
if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && grep -q '^| missions | 4 | 4 | 4 |$' "$TMP/r1/table.md" &&
   [ "$(ls "$TMP/r1/tables" | wc -l)" -eq 8 ] && cmp -s "$TMP/r1/table.md" "$TMP/r2/table.md"; then
  ok random-campaign
else
  fail random-campaign "single ($r1): $o1" "shards ($r2): $o2" \
    "$(diff "$TMP/r1/table.md" "$TMP/r2/table.md" 2>&1)"
fi

# ---- lcm-spy's types jar ---------------------------------------------------------------------
o1=$(make -s types-jar 2>&1); r1=$?
CP=/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:build/armchair_types.jar:build/java/tools
o2=$(java -Djava.awt.headless=true -cp "$CP" LogDecode "$TMP/m1/mission.lcmlog" 2>&1); r2=$?
chans_ok=1
for ch in TEAM_STATE PLAN ROBOT_STATE_1 ROBOT_STATE_2 ROBOT_CMD_1 ROBOT_CMD_2 MISSION_EVENT \
          MISSION_SUMMARY; do
  grep -q "^$ch [0-9]* armchair\." <<<"$o2" || chans_ok=0
done
if [ $r1 -eq 0 ] && [ $r2 -eq 0 ] && [ $chans_ok -eq 1 ] &&
   grep -q "^events [1-9][0-9]* decoded [1-9][0-9]* unknown 0 failed 0$" <<<"$o2"; then
  ok types-jar-decodes
else
  fail types-jar-decodes "make types-jar ($r1): $o1" "LogDecode ($r2):" "$o2"
fi
# c-format: every tracked C file is in the .clang-format style (make format-check), and the
# check does catch a file that is not (a badly formatted copy of a small file)
o1=$(make -s format-check 2>&1); r1=$?
mkdir -p "$TMP/fmt" && cp .clang-format "$TMP/fmt/" &&
  printf 'int  f( void ){return 0;}\n' >"$TMP/fmt/bad.c"
(cd "$TMP/fmt" && clang-format --dry-run --Werror bad.c >/dev/null 2>&1); r2=$?
if [ $r1 -eq 0 ] && [ $r2 -ne 0 ]; then
  ok "c-format (${o1##*: })"
else
  fail c-format "make format-check ($r1): $o1" "a misformatted file was accepted: $([ $r2 -ne 0 ] || echo yes)"
fi
finish
