#!/usr/bin/env python3
"""The loop identified back from the servo simulator's own runs, over seeds.

    scripts/identify_sweep.py --binary build/bin/vergence [--seeds 20] [--noise-px 0.3]

For each seed a latency (0-120 ms), a second-order robot (1.5-5 Hz, damping 0.3-1) and pixel
noise: `vergence servo --task square --csv` on the paper's rig at exact calibration, then
`vergence identify-loop --model second-order --servo-rate 140 --json`. Prints a Markdown
table of truth against the identified values with sigma, and the largest errors against the
targets (delay within 5 ms, frequency and damping within 15 %). Exits 1 when a target is missed.
"""

import argparse
import json
import pathlib
import random
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--noise-px", type=float, default=0.3)
    a = ap.parse_args()
    src = pathlib.Path(__file__).resolve().parent.parent
    rows, worst = [], {"delay": 0.0, "hz": 0.0, "zeta": 0.0}
    with tempfile.TemporaryDirectory() as d:
        for seed in range(1, a.seeds + 1):
            rng = random.Random(seed)
            lat, hz, zeta = rng.uniform(0, 0.12), rng.uniform(1.5, 5), rng.uniform(0.3, 1)
            run, loop = f"{d}/run{seed}.csv", f"{d}/loop{seed}.json"
            subprocess.run([a.binary, "servo", "--estimate", "data/rigs/paper.json", "--perturb",
                            "inward=0", "--start", "0.03,0.02,-0.02", "--goal", "0,0,0", "--task",
                            "square", "--gain", "2", "--duration", "12", "--noise-px",
                            str(a.noise_px), "--seed", str(seed), "--latency", repr(lat),
                            "--robot-response", "second-order", "--robot-bandwidth", repr(hz),
                            "--robot-damping", repr(zeta), "--csv", run], cwd=src, check=True,
                           capture_output=True)
            subprocess.run([a.binary, "identify-loop", "--log", run, "--model", "second-order",
                            "--servo-rate", "140", "--json", loop], cwd=src, check=True,
                           capture_output=True)
            f = json.load(open(loop))["fit"]
            dd, fh, fz = f["delay"]["s"], f["natural_frequency_hz"], f["damping"]
            e_d = abs(dd - lat)
            e_h = abs(fh["value"] - hz) / hz if fh["identifiable"] else float("inf")
            e_z = abs(fz["value"] - zeta) / zeta if fz["identifiable"] else float("inf")
            worst = {"delay": max(worst["delay"], e_d), "hz": max(worst["hz"], e_h),
                     "zeta": max(worst["zeta"], e_z)}
            fmt = lambda e: "not identifiable" if not e["identifiable"] else \
                "%.3f ± %.3f" % (e["value"], e["std"])
            rows.append("| %d | %.1f | %.1f ± %.2f | %.2f | %s | %.2f | %s |" % (
                seed, 1000 * lat, 1000 * dd, 1000 * (f["delay"]["std_s"] or 0), hz, fmt(fh), zeta,
                fmt(fz)))
    print("| seed | latency (ms) | delay (ms) | robot (Hz) | identified (Hz) | damping | "
          "identified |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print("\nlargest errors over %d seeds (pixel noise %g px): delay %.2f ms, natural frequency "
          "%.1f %%, damping %.1f %%" % (a.seeds, a.noise_px, 1000 * worst["delay"],
                                        100 * worst["hz"], 100 * worst["zeta"]))
    ok = worst["delay"] <= 0.005 and worst["hz"] <= 0.15 and worst["zeta"] <= 0.15
    print("targets (5 ms, 15 %, 15 %):", "met" if ok else "MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
