#!/usr/bin/env bash
# Suite "pil" of make test (docs/FIRMWARE.md "Target build", "Processor-in-the-loop"):
#   1. make firmware-m4: the image builds from the firmware/ sources;
#   2. it fits the budget: flash (text + data) <= 64 KiB, RAM (data + bss, the stack
#      included) <= 16 KiB (arm-none-eabi-size), and holds no heap or stdio symbol;
#   3. the link fails when something references malloc or printf (a probe object);
#   4. one short lockstep mission with robot 1 on the emulated MCU (QEMU mps2-an386) equals
#      the same mission on the host firmware: the summary and every ROBOT_CMD_1 field, the
#      accelerations bit for bit (scripts/pil_report.py compare);
#   5. faults on the wire: corrupted and cut frames and, from the 2nd plan on, every PLAN
#      corrupted: the mission completes, the firmware counts the bad frames and reports them
#      in rejected_msgs, and brakes on the stale plan;
#   6. a bridge restart (half a frame, then a new bridge on the same running firmware):
#      the firmware resynchronises, keeps its configuration and answers again.
# Knobs: PIL_OUT (default out/pil), PIL_SCENARIO (env1_sparse), PIL_SEED (3), PIL_STEPS (6).
# Prints "suite-pil: N passed, N failed"; exit status non-zero on a failure.
set -uo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
. scripts/lib_cli.sh && arm_no_args "$@" # --help: the cases above
export PYTHONPATH="$PWD/offline:$PWD/build/lcmgen/python:$PWD/scripts${PYTHONPATH:+:$PYTHONPATH}"
OUT=${PIL_OUT:-out/pil}
SCN=${PIL_SCENARIO:-env1_sparse}
SEED=${PIL_SEED:-3}
STEPS=${PIL_STEPS:-6}
ELF=build/m4/armchair-robot-m4.elf
PY=.venv/bin/python; [ -x "$PY" ] || PY=python3
passed=0; failed=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
fail() { echo "FAIL $1"; failed=$((failed + 1)); }
check() {  # check NAME CMD...: passes when CMD exits 0 (its output is shown either way)
  local name=$1 out; shift
  if out=$("$@" 2>&1); then ok "$name"; else fail "$name"; fi
  sed 's/^/     /' <<<"$out" | tail -n 12
}
finish() { echo "suite-pil: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit $?; }
rm -rf "$OUT"; mkdir -p "$OUT"
t0=$SECONDS

# ---- 1-3. the cross build ---------------------------------------------------------------
check "make firmware-m4" make -s firmware-m4
if [ ! -f "$ELF" ]; then fail "no $ELF"; finish; fi
budget() {
  read -r text data bss _ < <(arm-none-eabi-size -B "$ELF" | tail -n 1)
  echo "flash $((text + data)) B of 65536, RAM $((data + bss)) B of 16384 (stack 4096 included)"
  [ $((text + data)) -le 65536 ] && [ $((data + bss)) -le 16384 ]
}
check "the image fits 64 KiB flash and 16 KiB RAM" budget
no_forbidden() {
  local hits
  hits=$(arm-none-eabi-nm "$ELF" | grep -E ' [TtWwDdBb] (malloc|free|calloc|realloc|_malloc_r|_free_r|_sbrk|printf|fprintf|sprintf|snprintf|vsnprintf|vfprintf|_vfprintf_r|puts|fwrite|fopen|_write)$')
  [ -z "$hits" ] || { echo "$hits"; return 1; }
  echo "none of malloc/free/_sbrk/printf/... in the image"
}
check "no heap or stdio symbol in the image" no_forbidden
probe() {  # a firmware that calls malloc and printf must not link
  mkdir -p build/m4/probe
  printf '#include <stdio.h>\n#include <stdlib.h>\nvoid probe(void) { printf("%%p", malloc(4)); }\n' \
    > build/m4/probe/probe.c
  if make -s m4-probe M4_PROBE=build/m4/probe/probe.c >"$OUT/probe.log" 2>&1; then
    echo "the probe linked"; return 1
  fi
  grep -m 2 -E "__wrap_(malloc|printf)" "$OUT/probe.log"
}
check "a reference to malloc or printf fails the link" probe

# ---- 4. equivalence -----------------------------------------------------------------------
mission() {  # mission DIR [run_mission options]: a short lockstep mission
  local dir=$1; shift
  scripts/run_mission.sh --scenario "$SCN" --seed "$SEED" --max-steps "$STEPS" --no-build \
    --no-figures --timeout 300 --out "$dir" "$@" > "$dir.out" 2>&1
  local rc=$?
  tail -n 3 "$dir.out"
  return $rc
}
check "host mission ($SCN, seed $SEED, $STEPS steps)" mission "$OUT/host"
check "PIL mission: robot 1 on the emulated Cortex-M4" mission "$OUT/pil" --pil 1
check "the PIL mission equals the host's: summary, ROBOT_CMD_1 bit for bit" \
  "$PY" scripts/pil_report.py compare "$OUT/host" "$OUT/pil" --robot 1

# ---- 5. faults on the wire --------------------------------------------------------------------
fault_mission() {
  ARM_SIM_ARGS="--cmd-retry-ms 300" \
  ARM_PIL_BRIDGE_ARGS="--fault-corrupt-every 9 --fault-drop-every 13 --fault-plans-after 1 --fault-seed 5" \
    mission "$OUT/faults" --pil 1 --max-steps 5 --allow-degraded || return 1
  "$PY" scripts/pil_report.py faults "$OUT/faults/pil_stats.json" "$OUT/faults/mission.lcmlog" \
    > "$OUT/faults.json" || return 1
  cat "$OUT/faults.json"
  "$PY" - "$OUT/faults.json" <<'PYEOF'
import json, sys
f = json.load(open(sys.argv[1]))
bad = f["fw_crc_errors"] + f["fw_format_errors"]
damaged = f["bridge_corrupted"] + f["bridge_cut"]
assert damaged >= 3, "the bridge damaged too few frames: %r" % f
assert bad >= 1, "the firmware counted no bad frame: %r" % f
assert f["fw_rejected_total"] >= bad, "wire rejects not in the controller's count: %r" % f
assert f["max_rejected_msgs"] >= bad - 1, "rejected_msgs does not report them: %r" % f
assert f["fw_plans_applied"] <= 1, "a corrupted plan was applied: %r" % f
assert f["modes"].get("2", 0) + f["modes"].get("3", 0) > 0, "no braking on the stale plan: %r" % f
print("note: %d frames damaged, %d rejected by the firmware (CRC %d, length/COBS %d), "
      "modes %s" % (damaged, bad, f["fw_crc_errors"], f["fw_format_errors"], f["modes"]))
PYEOF
}
check "faults: corrupted and cut frames, stale plans: counted, braking, mission complete" fault_mission

# ---- 6. bridge restart ------------------------------------------------------------------------
restart_mission() {
  ARM_SIM_ARGS="--cmd-retry-ms 300" ARM_PIL_BRIDGE="scripts/pil_restart_bridge.sh 20" \
    mission "$OUT/restart" --pil 1 --max-steps 4 --allow-degraded || return 1
  grep -h "pil_restart_bridge\|cut frame" "$OUT/restart/robot1.log" | head -n 3
  "$PY" - "$OUT/restart/pil_stats.json" <<'PYEOF'
import json, sys
f = json.load(open(sys.argv[1]))["firmware"]
b = json.load(open(sys.argv[1]))["bridge"]  # the second bridge's
assert f["configs"] == 1, "the firmware was re-initialised: %r" % f
assert b["cmds"] > 0, "no commands through the second bridge: %r" % b
# The firmware's counters may be a second old (its last STATS before the final one, which a
# loaded QEMU can answer too late): compare them with what this bridge had carried when they
# came. More means the same firmware answered the first bridge too (it cuts only after a
# command) and its count ran on.
assert f["cmds"] > b["cmds_at_stats"], \
    "the firmware's commands not beyond the second bridge's: %r, %r" % (f, b)
assert f["format_errors"] <= 1, "more than the half frame rejected: %r" % f
print("note: after the restart: configs %d, format errors %d (the half frame, when QEMU "
      "passed it on), %d states, %d commands, %d of them then through the second bridge "
      "(%d at its end)"
      % (f["configs"], f["format_errors"], f["states"], f["cmds"], b["cmds_at_stats"],
         b["cmds"]))
PYEOF
}
check "bridge restart: resynchronised on the running firmware" restart_mission

echo "suite-pil: $((SECONDS - t0)) s"
finish
