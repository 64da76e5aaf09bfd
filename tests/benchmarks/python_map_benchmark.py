#!/usr/bin/env python3
"""A 10^6-point stability map from Python against the same C++ call.

Part 1, against the whole C++ call: bench_stability_map's BM_PlanarMap (Google Benchmark,
real time of one PlanarMap call: allocation, kernel, result; 1201 x 1200 points, L = 2,
theta = 15, -15 deg, exact estimate) against vergence.stability_map on the same problem.

Part 2, for each case below: the wall time of vergence.stability_map(...) as a Python caller sees it
(arguments, the library's ComputeMap, the NumPy arrays and the summary dict), the time the
library itself reports for that ComputeMap inside the same call (compute_seconds, the
stability pass), and the CLI's compute_seconds for the same map (vergence stability-map
--json, the same library call from C++). Best of --repeat runs each. Not run by ctest.

    PYTHONPATH=build/python /usr/bin/python3 tests/benchmarks/python_map_benchmark.py \
        --binary build/bin/vergence
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import vergence

ROOT = Path(__file__).resolve().parents[2]
PAPER = str(ROOT / "data" / "rigs" / "paper.json")

CASES = [
    # name, python kwargs, CLI arguments (the same map)
    ("planar 1000x1000", dict(truth=vergence.Planar(2, (15, -15)), x="-3:3:1000",
                              z="0.05:6:1000"),
     ["stability-map", "planar", "--baseline", "2", "--theta", "15,-15", "--x=-3:3:1000",
      "--z", "0.05:6:1000"]),
    ("rig plane xy 1000x1000 drop4", dict(plane=True, x="-0.3:0.6:1000", y="-0.4:0.4:1000",
                                          z=0.0),
     ["stability-map", "rig", "--estimate", PAPER, "--perturb", "inward=5", "--plane", "xy",
      "--at", "0", "--x=-0.3:0.6:1000", "--y=-0.4:0.4:1000"]),
    ("rig volume 100^3 drop4", dict(plane=True, x="-0.2:0.2:100", y="-0.2:0.2:100",
                                    z="-0.2:0.2:100"),
     ["stability-map", "rig", "--estimate", PAPER, "--perturb", "inward=5", "--volume",
      "--x=-0.2:0.2:100", "--y=-0.2:0.2:100", "--z=-0.2:0.2:100"]),
]


def whole_call(args):
    planar = vergence.Planar(2, (15, -15))
    print(f"{'PlanarMap 1201x1200 (1.44 M points)':40s} {'thr':>3s} {'C++ call':>10s} "
          f"{'Python call':>12s} {'Python / C++':>13s}")
    for threads in map(int, args.threads.split(",")):
        p = subprocess.run([args.bench, f"--benchmark_filter=BM_PlanarMap/{threads}/0/",
                            f"--benchmark_repetitions={args.repeat}",
                            "--benchmark_format=json"], check=True, capture_output=True,
                           text=True)
        runs = [b for b in json.loads(p.stdout)["benchmarks"] if b["run_type"] == "iteration"]
        cpp = min(b["real_time"] for b in runs) / 1e3  # ms -> s
        wall = []
        for _ in range(max(args.repeat, 10)):
            m = None
            t0 = time.perf_counter()
            m = vergence.stability_map(planar, x="-3:3:1201", z="0.05:6:1200", threads=threads)
            wall.append(time.perf_counter() - t0)
        assert m["valid"].size == 1201 * 1200
        w = min(wall)
        print(f"{'':40s} {threads:3d} {cpp * 1e3:8.1f}ms {w * 1e3:10.1f}ms {w / cpp:12.3f}")
    print()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=str(ROOT / "build" / "bin" / "vergence"))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--bench", default=str(ROOT / "build" / "bin" / "bench_stability_map"),
                    help="the Google Benchmark program (part 1 is left out when missing)")
    args = ap.parse_args()
    if os.path.exists(args.bench):
        whole_call(args)
    est = vergence.Rig.load(PAPER)
    truth = est.perturb("inward=5")
    tmp = tempfile.mkdtemp()
    print(f"{'case':32s} {'thr':>3s} {'python call':>12s} {'its ComputeMap':>15s} "
          f"{'overhead':>9s} {'CLI ComputeMap':>15s} {'vs CLI':>8s}")
    for name, kw, cli in CASES:
        kw = dict(kw)
        if kw.pop("plane", False):
            kw["truth"], kw["estimate"] = truth, est
        for threads in map(int, args.threads.split(",")):
            wall, inner = [], []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                m = vergence.stability_map(**kw, threads=threads)
                wall.append(time.perf_counter() - t0)
                inner.append(m["compute_seconds"])
            assert m["valid"].size == 10**6 or m["valid"].size == 1000 * 1000
            out = os.path.join(tmp, "m.json")
            cli_secs = []
            for _ in range(args.repeat):
                subprocess.run([args.binary, *cli, "--threads", str(threads), "--json", out],
                               check=True, capture_output=True)
                with open(out) as f:
                    cli_secs.append(json.load(f)["compute_seconds"])
            w, i, c = min(wall), min(inner), min(cli_secs)
            print(f"{name:32s} {threads:3d} {w * 1e3:10.1f}ms {i * 1e3:13.1f}ms "
                  f"{100 * (w / i - 1):8.1f}% {c * 1e3:13.1f}ms {100 * (w / c - 1):7.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
