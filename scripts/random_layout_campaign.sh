#!/usr/bin/env bash
# ARMCHAIR missions on the seeded random layouts of scripts/random_layouts.py (Appendix A
# distribution, fixed obstacles and F): COUNT layouts x MISSIONS missions each with
# armchair-campaign, then one line of sums (strict collisions by kind, plans that are
# guaranteed at the sampling instants only, fallbacks).
#   scripts/random_layout_campaign.sh [--count 20] [--missions 10] [--seed 1] [--out DIR]
#                                     [--bin build/bin/armchair-campaign] [-- CAMPAIGN OPTIONS]
# Needs the .venv with PyTorch for the tables (python -m armchair_offline.export).
set -euo pipefail
self="$(cd "$(dirname "$0")" && pwd)/$(basename "$0")"
cd "$(dirname "$self")/.."
count=20 missions=10 seed=1 out=out/random_layout_campaign bin=build/bin/armchair-campaign
extra=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --count) count=$2; shift 2 ;;
        --missions) missions=$2; shift 2 ;;
        --seed) seed=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --bin) bin=$2; shift 2 ;;
        --help) sed -n '2,8p' "$self" | sed 's/^# \{0,1\}//'; exit 0 ;;
        --) shift; extra=("$@"); break ;;
        *) echo "random_layout_campaign.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
lay="$out/layouts"
if [[ ! -f "$lay/.done-$count-$seed" ]]; then
    rm -rf "$lay"
    .venv/bin/python scripts/random_layouts.py --count "$count" --seed "$seed" --out "$lay" >/dev/null
    (cd offline && ../.venv/bin/python -m armchair_offline.export --models ../data/models \
        --scenarios "../$lay" --out "../$lay" >/dev/null)
    touch "$lay/.done-$count-$seed"
fi
for scn in "$lay"/*.scn; do
    n=$(basename "$scn" .scn)
    "$bin" --scenario "$scn" --method armchair --missions "$missions" --seed 1 \
        --human-table "$lay/$n.human.tbl" --airl-table "$lay/$n.airl.tbl" \
        --out "$out/csv" --quiet "${extra[@]}"
done
.venv/bin/python - "$out/csv" <<'PY'
import csv, glob, sys
cols = ["collisions_strict", "coll_strict_robot_robot", "coll_strict_robot_human",
        "coll_strict_robot_obstacle", "coll_strict_robot_wall", "collisions_sample",
        "planner_fallbacks", "plans", "plans_samples_only", "disconnections", "targets_by_robots"]
tot = {c: 0 for c in cols}
n = hit = 0
for f in sorted(glob.glob(sys.argv[1] + "/*.csv")):
    for r in csv.DictReader(ln for ln in open(f) if not ln.startswith("#")):
        n += 1
        hit += int(r["collisions_strict"]) > 0
        for c in cols:
            tot[c] += int(r.get(c) or 0)
print(f"missions {n}, with a strict collision {hit}; " +
      ", ".join(f"{c} {v}" for c, v in tot.items()))
PY
