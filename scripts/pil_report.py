#!/usr/bin/env python3
"""Processor-in-the-loop reports (docs/FIRMWARE.md "Processor-in-the-loop").

  pil_report.py compare HOST_DIR PIL_DIR [--robot I]
      The two run_mission.sh outputs of one mission (robot I on the host firmware, then on
      the emulated MCU): the summaries must be equal (but for mission_id, from the clock,
      and the message counts of "auth")
      and every ROBOT_CMD_<I> of the logs equal field for field, the accelerations bit for
      bit. Prints the counts; exit 1 on any difference (the first ones are printed).
  pil_report.py timing STATS_JSON [--mhz 168] [--markdown]
      The firmware's timings from the bridge's --stats-out (a run under QEMU -icount):
      instructions per control step and per plan decode, and the time at the given clock.
  pil_report.py faults STATS_JSON LOG [--robot I]
      Counts of a run with wire faults: what the bridge damaged, what the firmware rejected,
      the modes of ROBOT_CMD_<I> (JSON on stdout).

Exit status: 0 ok, 1 a difference, 2 bad usage or input.
"""
from __future__ import annotations

import json
import struct
import sys
from collections import Counter

import mission_log as ml  # noqa: E402  (the log reader: LCM_SELF_TEST skipped)

from armchair import robot_cmd_t  # noqa: E402  (build/lcmgen/python)
import arm_cli  # noqa: E402  (scripts/: one-line usage errors)

CMD_FIELDS = ("utime", "robot_id", "plan_utime", "plan_step", "mode", "rejected_msgs")


def commands(log_path: str, robot: int):
    out = []
    chan = f"ROBOT_CMD_{robot}"
    for ev in ml.log_events(log_path):
        if ev.channel == chan:
            out.append(robot_cmd_t.decode(ev.data))
    return out


def bits(x: float) -> int:
    return struct.unpack("<q", struct.pack("<d", x))[0]


def cmd_compare(args) -> int:
    try:
        host = json.load(open(f"{args.host}/summary.json"))
        pil = json.load(open(f"{args.pil}/summary.json"))
    except (OSError, ValueError) as e:
        print(f"pil_report: {e}", file=sys.stderr)
        return 2
    # mission_id comes from the clock; "auth" counts messages of the transport (signed or
    # not, repeats), not the mission (docs/SECURITY.md)
    diffs = [k for k in sorted(set(host) | set(pil))
             if k not in ("mission_id", "auth") and host.get(k) != pil.get(k)]
    for k in diffs[:10]:
        print(f"summary {k}: host {host.get(k)!r}, pil {pil.get(k)!r}")
    a = commands(f"{args.host}/mission.lcmlog", args.robot)
    b = commands(f"{args.pil}/mission.lcmlog", args.robot)
    n_diff = 0
    if len(a) != len(b):
        print(f"ROBOT_CMD_{args.robot}: {len(a)} commands on the host, {len(b)} on the MCU")
        n_diff += 1
    max_abs = 0.0
    for k, (x, y) in enumerate(zip(a, b)):
        bad = [f for f in CMD_FIELDS if getattr(x, f) != getattr(y, f)]
        for j in range(2):
            d = abs(x.accel_mps2[j] - y.accel_mps2[j])
            max_abs = max(max_abs, d)
            if bits(x.accel_mps2[j]) != bits(y.accel_mps2[j]):
                bad.append(f"accel_mps2[{j}] ({x.accel_mps2[j]!r} vs {y.accel_mps2[j]!r})")
        if bad:
            n_diff += 1
            if n_diff <= 5:
                print(f"command {k} (utime {x.utime}): {', '.join(bad)}")
    modes = Counter(c.mode for c in b)
    print(f"compare: {len(a)} host / {len(b)} MCU commands of robot {args.robot}, "
          f"{n_diff} differ (largest |d accel| {max_abs:.3g} m/s^2), modes {dict(sorted(modes.items()))}; "
          f"summary fields differing (mission_id aside): {len(diffs)}")
    return 0 if n_diff == 0 and not diffs and len(a) > 0 else 1


def timing_rows(st: dict, mhz: float):
    f = st["firmware"]
    ipt = f["calib_insns"] / f["calib_ticks"]            # instructions per SysTick tick
    empty = f["timer_ticks"] / 1024.0                      # ticks of an empty interval
    rows = []
    for what, n, s, mx in (("control step (ROBOT_STATE in, ROBOT_CMD out)", f["step_count"],
                            f["step_ticks"], f["step_ticks_max"]),
                           ("plan decode (18346-byte PLAN, row kept)", f["plan_count"],
                            f["plan_ticks"], f["plan_ticks_max"])):
        if n == 0:
            continue
        mean_i = (s / n - empty) * ipt
        max_i = (mx - empty) * ipt
        rows.append((what, n, mean_i, max_i, mean_i / mhz, max_i / mhz))
    return ipt, rows


def cmd_timing(args) -> int:
    try:
        st = json.load(open(args.stats))
    except (OSError, ValueError) as e:
        print(f"pil_report: {e}", file=sys.stderr)
        return 2
    if "firmware" not in st:
        print("pil_report: no firmware stats in the file", file=sys.stderr)
        return 2
    ipt, rows = timing_rows(st, args.mhz)
    if args.markdown:
        print(f"| what | count | instructions, mean | max | at {args.mhz:g} MHz, mean | max |")
        print("|---|---|---|---|---|---|")
        for w, n, mi, xi, mt, xt in rows:
            print(f"| {w} | {n} | {mi:.0f} | {xi:.0f} | {mt:.1f} us | {xt:.1f} us |")
    else:
        for w, n, mi, xi, mt, xt in rows:
            print(f"{w}: {n} timed, {mi:.0f} instructions mean, {xi:.0f} max; "
                  f"{mt:.1f} us mean, {xt:.1f} us max at {args.mhz:g} MHz")
    print(f"(SysTick calibration: {ipt:.3f} instructions per tick; node {st['firmware']['node_bytes']} B, "
          f"stack used {st['firmware']['stack_used']} B)")
    return 0


def cmd_faults(args) -> int:
    try:
        st = json.load(open(args.stats))
    except (OSError, ValueError) as e:
        print(f"pil_report: {e}", file=sys.stderr)
        return 2
    cmds = commands(args.log, args.robot)
    fw = st.get("firmware", {})
    out = {
        "bridge_corrupted": st["bridge"]["corrupted"], "bridge_cut": st["bridge"]["cut"],
        "fw_crc_errors": fw.get("crc_errors"), "fw_format_errors": fw.get("format_errors"),
        "fw_rejected_total": fw.get("rejected_total"), "fw_configs": fw.get("configs"),
        "fw_plans_applied": fw.get("plans_applied"), "commands": len(cmds),
        "max_rejected_msgs": max((c.rejected_msgs for c in cmds), default=0),
        "modes": dict(sorted(Counter(c.mode for c in cmds).items())),
    }
    print(json.dumps(out))
    return 0


def main(argv=None) -> int:
    p = arm_cli.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare")
    c.add_argument("host")
    c.add_argument("pil")
    c.add_argument("--robot", type=int, default=1)
    t = sub.add_parser("timing")
    t.add_argument("stats")
    t.add_argument("--mhz", type=float, default=168.0)
    t.add_argument("--markdown", action="store_true")
    f = sub.add_parser("faults")
    f.add_argument("stats")
    f.add_argument("log")
    f.add_argument("--robot", type=int, default=1)
    a = p.parse_args(argv)
    return {"compare": cmd_compare, "timing": cmd_timing, "faults": cmd_faults}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
