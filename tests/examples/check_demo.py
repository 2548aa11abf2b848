#!/usr/bin/env python3
"""Runs an example blending spec with `blendsim run` and checks the mixing trend.

Usage: check_demo.py BLENDSIM SPEC OUT_DIR
Passes when the run prints the content/CU table and the end-point line, and the series shows
mixing: CU at the last T_i below half of CU at T_0 and the Lacey index rising by at least 0.1.
"""
import json
import pathlib
import subprocess
import sys


def main() -> int:
    blendsim, spec, out = sys.argv[1:4]
    run = subprocess.run([blendsim, "run", spec, "--out", out, "--quiet", "--overwrite"],
                         capture_output=True,
                         text=True)
    print(run.stdout)
    if run.returncode != 0:
        print(run.stderr, file=sys.stderr)
        return 1
    if "content_%" not in run.stdout or "blend end-point" not in run.stdout:
        print("missing content/CU table or end-point line", file=sys.stderr)
        return 1
    series = json.loads((pathlib.Path(out) / "series.json").read_text())["series"]
    first, last = series[0], series[-1]
    print(f"CU {first['cu_pct']:.2f} -> {last['cu_pct']:.2f} %, "
          f"Lacey {first['lacey_index']:.3f} -> {last['lacey_index']:.3f}")
    ok = last["cu_pct"] < 0.5 * first["cu_pct"] and last["lacey_index"] > first["lacey_index"] + 0.1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
