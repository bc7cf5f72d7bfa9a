#!/usr/bin/env python3
"""Differential check of the two scenario parsers over a corpus (`make fuzz-diff`).

    .venv/bin/python fuzz/diff_scenario.py [DIR_OR_FILE]...
    (default: fuzz/corpus/fuzz_scenario, build/fuzz/corpus/fuzz_scenario,
     fuzz/regress/fuzz_scenario)

docs/FORMATS.md says core/scenario.c and armchair_offline/scenario.py accept and reject
exactly the same files with the same first message. The libFuzzer run leaves thousands of
odd scenario files in build/fuzz/corpus/fuzz_scenario/; this script gives each one to both
parsers (the C side through build/fuzz/scn_result) and compares the verdict: the message
bytes on a rejection; name, layout hash, H, F, targets, robots and every parameter on an
acceptance. Prints the differing files (at most 20) and "diff_scenario: N files, N differ";
exit status 1 when any differ.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "offline"))

from armchair_offline import scenario as S  # noqa: E402

HELPER = os.path.join(ROOT, "build", "fuzz", "scn_result")


def py_verdict(path: str) -> list[str]:
    try:
        s = S.load(path)
    except S.ScenarioError as e:
        return [str(-1), e.as_bytes().hex()]
    except Exception as e:  # a crash of the Python parser is a difference too
        return ["python-exception", f"{type(e).__name__}: {e}"]
    p = s.params
    reals = [p.reward_a, p.reward_b, p.reward_collision, p.reward_move, p.reward_fail, p.gamma,
             p.robot_size_m, p.human_size_x_m, p.human_size_y_m, p.v_max_mps, p.a_max_mps2,
             p.comm_radius_m, p.gamma_u, p.gamma_t]
    params = " ".join(["%.17g" % p.sample_period_s, str(p.substeps), str(p.max_steps),
                       str(p.horizon_max)] + ["%.17g" % v for v in reals])
    return ["0", s.name, "%016x" % S.layout_hash(s),
            "%d:%d" % tuple(s.human_start), "%d:%d" % tuple(s.terminal),
            ",".join("%d:%d:%d" % tuple(t) for t in s.targets),
            ",".join("%d:%d" % tuple(r) for r in s.robot_starts), params]


def main(argv: list[str]) -> int:
    if not os.access(HELPER, os.X_OK):
        print(f"diff_scenario: {HELPER} missing (make fuzz-build)", file=sys.stderr)
        return 2
    args = argv or [os.path.join(ROOT, d) for d in
                    ("fuzz/corpus/fuzz_scenario", "build/fuzz/corpus/fuzz_scenario",
                     "fuzz/regress/fuzz_scenario")]
    # A snapshot: a running fuzzer adds and removes files in its corpus meanwhile.
    snap = tempfile.mkdtemp(prefix="diff_scenario-")
    files: list[str] = []
    for k, a in enumerate(args):
        names = sorted(os.listdir(a)) if os.path.isdir(a) else [a] if os.path.isfile(a) else []
        d = os.path.join(snap, str(k))
        os.makedirs(d)
        for n in names:
            src = os.path.join(a, n) if os.path.isdir(a) else n
            dst = os.path.join(d, os.path.basename(n))
            try:
                shutil.copyfile(src, dst)
            except OSError:
                continue
            files.append(dst)
    c_out: dict[str, list[str]] = {}
    for i in range(0, len(files), 500):
        out = subprocess.run([HELPER] + files[i:i + 500], check=True, capture_output=True).stdout
        for line in out.decode("latin-1").splitlines():
            f = line.split("\t")
            c_out[f[0]] = f[1:]
    differ = 0
    for path in files:
        c = c_out.get(path, ["missing"])
        py = py_verdict(path)
        same = (c[0] == "0") == (py[0] == "0") and (c[1:] == py[1:] if c[0] == "0" else
                                                    c[-1] == py[-1])
        if not same:
            differ += 1
            if differ <= 20:
                def show(v):
                    if v[0] not in ("0", "missing", "python-exception"):
                        return bytes.fromhex(v[-1]).decode("latin-1")
                    return "\t".join(v)
                print(f"DIFF {path}\n    C:      {show(c)}\n    Python: {show(py)}")
    shutil.rmtree(snap, ignore_errors=True)
    print(f"diff_scenario: {len(files)} files, {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
