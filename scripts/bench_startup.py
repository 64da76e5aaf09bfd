#!/usr/bin/env python3
"""Start-up and batch-overhead figures for reports/benchmarks.md.

Times whole commands as processes (hyperfine-style: many repetitions, min and median of the
wall time), counts the shared libraries each binary and library loads (ldd), and times the
batch overhead per run (a 50-run compare-bounds manifest, --jobs 1 and 2, forked runs and
exec'd runs) and the paper manifest's --jobs 2 scaling. Prints Markdown.

  scripts/bench_startup.py --binary build-release/bin/vergence [--repeat 40]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def timed(cmd, repeat, env=None, cwd=None):
    """min and median wall seconds of `cmd` over `repeat` runs (after one warm-up)."""
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=cwd,
                   check=False)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                           cwd=cwd, check=False)
        times.append(time.perf_counter() - t0)
        if p.returncode != 0:
            sys.exit(f"bench_startup: {' '.join(cmd)} failed ({p.returncode}): "
                     f"{p.stderr.decode()[-500:]}")
    return min(times), statistics.median(times)


def ldd_count(path):
    out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
    return sum(1 for line in out.splitlines() if line.strip())


def loaded_libraries(cmd, cwd):
    """Shared objects a command really maps (LD_DEBUG=files), vergence's own counted apart."""
    env = dict(os.environ, LD_DEBUG="files")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd, check=False)
    names = set()
    for line in p.stderr.splitlines():
        if "file=" in line and ("[0];  needed by" in line or "dynamically loaded by" in line):
            names.add(line.split("file=")[1].split()[0])
    return len(names), sum(1 for n in names if "libvergence_" in n)


def compare_manifest(path, runs):
    m = {
        "format": "vergence.batch/1",
        "title": "start-up benchmark: small compare-bounds runs",
        "experiments": [{
            "name": "small",
            "command": "compare-bounds",
            "params": {"baseline": 2, "x": "-1:1:5", "z": "1:3:5", "threads": 1},
            "sweep": {"alpha": [round(1 + 0.3 * i, 3) for i in range(runs)]},
        }],
    }
    with open(path, "w") as f:
        json.dump(m, f)


def batch_seconds(binary, manifest, jobs, exec_runs, repeat, work, cwd=None):
    env = dict(os.environ)
    if exec_runs:
        env["VERGENCE_BATCH_EXEC"] = "1"
    else:
        env.pop("VERGENCE_BATCH_EXEC", None)
    best = []
    for i in range(repeat):
        out = os.path.join(work, f"batch-{jobs}-{int(exec_runs)}-{i}")
        t0 = time.perf_counter()
        p = subprocess.run([binary, "batch", manifest, "--out", out, "--jobs", str(jobs), "-q"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=cwd,
                           check=False)
        best.append(time.perf_counter() - t0)
        if p.returncode != 0:
            sys.exit(f"bench_startup: batch failed: {p.stderr.decode()[-800:]}")
        shutil.rmtree(out)
    return min(best), statistics.median(best)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--repeat", type=int, default=40)
    ap.add_argument("--batch-repeat", type=int, default=3)
    ap.add_argument("--source-dir", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--skip-paper", action="store_true", help="skip the paper manifest scaling")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    libdir = os.path.join(os.path.dirname(os.path.dirname(binary)), "lib")
    work = tempfile.mkdtemp(prefix="vergence-bench-")
    try:
        out_json = os.path.join(work, "o.json")
        commands = [
            ("`/bin/true` (process start floor)", ["/bin/true"]),
            ("`vergence --version`", [binary, "--version"]),
            ("`compare-bounds`, 25 points, JSON", [binary, "compare-bounds", "--alpha", "15",
                                                  "--x=-1:1:5", "--z", "1:3:5", "--threads", "1",
                                                  "--json", out_json]),
            ("`stability-map planar` 101 x 101, JSON", [binary, "stability-map", "planar",
                                                         "--baseline", "2", "--theta", "15,-15",
                                                         "--x=-3:3:101", "--z", "0.05:6:101",
                                                         "--threads", "1", "--json", out_json]),
            ("`stability-map planar` 101 x 101, JSON + PNG", [
                binary, "stability-map", "planar", "--baseline", "2", "--theta", "15,-15",
                "--x=-3:3:101", "--z", "0.05:6:101", "--threads", "1", "--json", out_json,
                "--png", os.path.join(work, "o.png")]),
            ("`vergence --help` (every command)", [binary, "--help"]),
            ("`calibrate --help` (Ceres, OpenCV)", [binary, "calibrate", "--help"]),
        ]
        print("| command | min [ms] | median [ms] | shared objects mapped (vergence's own) |")
        print("|---|---:|---:|---:|")
        for name, cmd in commands:
            lo, med = timed(cmd, a.repeat, cwd=work)
            n, own = loaded_libraries(cmd, work) if cmd[0] == binary else (0, 0)
            libs = f"{n} ({own})" if cmd[0] == binary else "-"
            print(f"| {name} | {lo * 1e3:.1f} | {med * 1e3:.1f} | {libs} |")
        print()
        print("| binary or library | `ldd` lines |")
        print("|---|---:|")
        print(f"| bin/vergence | {ldd_count(binary)} |")
        for lib in sorted(os.listdir(libdir)) if os.path.isdir(libdir) else []:
            if lib.startswith("libvergence_") and lib.endswith(".so"):
                print(f"| lib/{lib} | {ldd_count(os.path.join(libdir, lib))} |")
        print()
        manifest = os.path.join(work, "small.json")
        compare_manifest(manifest, 50)
        print("| batch of 50 small compare-bounds runs | min [s] | median [s] | per run [ms] |")
        print("|---|---:|---:|---:|")
        for jobs in (1, 2):
            for exec_runs in (False, True):
                lo, med = batch_seconds(binary, manifest, jobs, exec_runs, a.batch_repeat, work)
                how = "exec per run (VERGENCE_BATCH_EXEC=1)" if exec_runs else "forked runs"
                print(f"| --jobs {jobs}, {how} | {lo:.2f} | {med:.2f} | {lo / 50 * 1e3:.1f} |")
        if not a.skip_paper:
            paper = os.path.join(a.source_dir, "data", "experiments", "paper.json")
            print()
            print("| paper manifest (data/experiments/paper.json) | --jobs 1 [s] | --jobs 2 [s] "
                  "| speed-up |")
            print("|---|---:|---:|---:|")
            fresh = {j: batch_seconds(binary, paper, j, False, a.batch_repeat, work,
                                      cwd=a.source_dir)[0] for j in (1, 2)}
            print(f"| fresh folder (start order from the manifest's expected_seconds) | {fresh[1]:.2f} | {fresh[2]:.2f} "
                  f"| {fresh[1] / fresh[2]:.2f}x |")
            # A rerun (--force) into a folder whose records hold each run's time: the runs
            # start longest first.
            out = os.path.join(work, "paper-rerun")
            subprocess.run([binary, "batch", paper, "--out", out, "--jobs", "1", "-q"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           cwd=a.source_dir, check=True)
            rerun = {}
            for j in (1, 2):
                rerun[j] = timed([binary, "batch", paper, "--out", out, "--jobs", str(j),
                                  "--force", "-q"], a.batch_repeat, cwd=a.source_dir)[0]
            print(f"| rerun with --force (times known: longest first) | {rerun[1]:.2f} "
                  f"| {rerun[2]:.2f} | {rerun[1] / rerun[2]:.2f}x |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
