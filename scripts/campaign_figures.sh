#!/usr/bin/env bash
# Figures of representative missions (the paper's Figures 5 to 8) from a finished campaign:
# missions picked from its rows by what they show, replayed over LCM with the same seed
# (scripts/run_mission.sh: the campaign row and the LCM run are the same mission, as the
# quick campaign checks) and drawn by scripts/plot_mission.py.
#
# usage: scripts/campaign_figures.sh [DIR] [--copy-to DOCDIR] [--model ours|paper]
#   DIR        campaign folder with merged.csv (default out/campaign/full/ours)
#   --copy-to  also copy each mission_steps.png to DOCDIR/<fig>_<scenario>_<method>_s<seed>.png
#              (<method>_paper with --model paper)
#   --model    the planner model the rows were run with (run_mission.sh --model)
# Picks (first mission, by index, that fits):
#   fig5  env1 open-loop with a redundant visit where ARMCHAIR (same seed) has none, and
#         that ARMCHAIR mission (none such: the first open-loop mission and its ARMCHAIR one)
#   fig6  env1 ARMCHAIR: two missions where the robots captured targets, no redundant visit
#   fig7  env2 open-loop with targets left, and the same seed under ARMCHAIR (none such:
#         the first open-loop mission)
#   fig8  env2 ARMCHAIR: two missions where the robots captured at least two targets (none
#         such: the first two ARMCHAIR missions not picked above)
#   figD  per environment, the first open-loop mission with a disconnection and the first
#         ARMCHAIR one (where the disconnections of the tables come from)
# Writes DIR/figures/<fig>-<scenario>-<method>-s<seed>/ (log, summary, figures/) and
# DIR/figures/picks.txt.
# Arguments are checked before anything starts (exit 2); relative paths are the caller's;
# the missions and the plots die with the script (scripts/lib_cli.sh).
set -euo pipefail
SELF=$(readlink -f "$0")
ARM_PROG=campaign_figures
. "$(dirname "$SELF")/lib_cli.sh"
cd "$(dirname "$SELF")/.."
dir=out/campaign/full/ours; copy_to=""; model=ours; dir_given=0
while [ $# -gt 0 ]; do
  case "$1" in
    --copy-to) arm_need "$@"; copy_to=$(arm_abspath "$2"); shift 2 ;;
    --model) arm_need "$@"; model=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$SELF" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) arm_usage "unknown option '$1'" ;;
    *) [ $dir_given -eq 0 ] || arm_usage "one DIR only, got '$dir' and '$1'"
       dir=$(arm_abspath "$1"); dir_given=1; shift ;;
  esac
done
case "$model" in ours|paper) ;; *) arm_usage "--model: ours or paper, not '$model'" ;; esac
[ -f "$dir/merged.csv" ] || arm_usage "no $dir/merged.csv (run the aggregation)"
PY=.venv/bin/python; [ -x "$PY" ] || PY=python3
mkdir -p "$dir/figures"
"${ARM_BOUND[@]}" "$PY" - "$dir/merged.csv" > "$dir/figures/picks.txt" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def g(scn, meth):
    return sorted((r for r in rows if r["scenario"] == scn and r["method"] == meth),
                  key=lambda r: int(r["index"]))
def num(r, c):
    return float(r[c])
picks = []
def first(rs, pred, n=1):
    return [r for r in rs if pred(r)][:n]
e1o, e1a = g("env1_sparse", "open-loop"), g("env1_sparse", "armchair")
e2o, e2a = g("env2_grouped", "open-loop"), g("env2_grouped", "armchair")
arm1 = {r["seed"]: r for r in e1a}
f5 = first(e1o, lambda r: num(r, "redundant_visits") > 0 and r["seed"] in arm1
           and num(arm1[r["seed"]], "redundant_visits") == 0) or e1o[:1]  # else the first
for r in f5:
    picks += [("fig5", "env1_sparse", "open-loop", r["seed"]), ("fig5", "env1_sparse", "armchair", r["seed"])]
used = {(p[1], p[2], p[3]) for p in picks}
for r in first(e1a, lambda r: num(r, "targets_by_robots") > 0 and num(r, "redundant_visits") == 0
               and ("env1_sparse", "armchair", r["seed"]) not in used, 2):
    picks.append(("fig6", "env1_sparse", "armchair", r["seed"]))
f7 = first(e2o, lambda r: num(r, "targets_total") < num(r, "n_targets")) or e2o[:1]
for r in f7:
    picks += [("fig7", "env2_grouped", "open-loop", r["seed"]), ("fig7", "env2_grouped", "armchair", r["seed"])]
used = {(p[1], p[2], p[3]) for p in picks}
f8 = first(e2a, lambda r: num(r, "targets_by_robots") >= 2
           and ("env2_grouped", "armchair", r["seed"]) not in used, 2)
if not f8:  # no mission where the robots took two targets: the first two others
    f8 = first(e2a, lambda r: ("env2_grouped", "armchair", r["seed"]) not in used, 2)
for r in f8:
    picks.append(("fig8", "env2_grouped", "armchair", r["seed"]))
used = {(p[1], p[2], p[3]) for p in picks}
for scn, rs in (("env1_sparse", e1o), ("env1_sparse", e1a), ("env2_grouped", e2o),
                ("env2_grouped", e2a)):
    for r in first(rs, lambda r: num(r, "disconnections") > 0
                   and (scn, r["method"], r["seed"]) not in used):
        picks.append(("figD", scn, r["method"], r["seed"]))
for p in picks:
    print(" ".join(p))
EOF
rc=0
while read -r fig scn meth seed; do
  [ -n "$fig" ] || continue
  out="$dir/figures/$fig-$scn-$meth-s$seed"
  echo "campaign_figures: $fig: $scn $meth seed $seed -> $out"
  same=""  # the same mission drawn before under another figure's name
  for d in "$dir"/figures/*-"$scn-$meth-s$seed"; do
    [ "$d" != "$out" ] && [ -s "$d/figures/mission_steps.png" ] && [ -s "$d/summary.json" ] && same=$d
  done
  if [ -s "$out/figures/mission_steps.png" ] && [ -s "$out/summary.json" ]; then
    echo "campaign_figures: drawn before, kept (remove $out to redraw)"
  elif [ -n "$same" ]; then
    echo "campaign_figures: the same mission as $same"
    mkdir -p "$out/figures" && cp "$same/summary.json" "$out/" &&
      cp "$same/figures/mission_steps.png" "$out/figures/"
  else
    # exit 1 with a log: the mission ran but its log check disagreed (drawn all the same)
    "${ARM_BOUND[@]}" scripts/run_mission.sh --scenario "$scn" --method "$meth" --seed "$seed" --out "$out" \
      --model "$model" --no-build --no-figures >"$out.log" 2>&1 || \
      echo "campaign_figures: run_mission reported a failure (see $out.log)" >&2
    if [ ! -f "$out/mission.lcmlog" ] ||
       ! MPLBACKEND=Agg "${ARM_BOUND[@]}" "$PY" scripts/plot_mission.py "$out/mission.lcmlog" \
           --scenario "scenarios/$scn.scn" --out "$out/figures" >>"$out.log" 2>&1; then
      echo "campaign_figures: no figure for $fig $scn $meth seed $seed (see $out.log)" >&2
      rc=1; continue
    fi
  fi
  if [ -n "$copy_to" ]; then
    mkdir -p "$copy_to"
    tag=$meth; [ "$model" = ours ] || tag=${meth}_$model
    cp "$out/figures/mission_steps.png" "$copy_to/${fig}_${scn}_${tag}_s$seed.png"
  fi
done < "$dir/figures/picks.txt"
exit $rc
