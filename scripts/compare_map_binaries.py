#!/usr/bin/python3
"""Runs two `vergence` binaries on the same stability maps and checks that their outputs are
identical: every CSV and VTK file byte for byte, and every JSON summary field except the
timings (which differ between any two runs).

Use it around a change to the map kernels that must not change a single result:

    /usr/bin/python3 scripts/compare_map_binaries.py --old OLD/vergence --new build/bin/vergence

OLD is a build of the commit before the change (its shared libraries found through
LD_LIBRARY_PATH, --old-lib). The cases cover the planar problem (inward, outward, asymmetric
estimate, a grid reaching behind the cameras), every rig reduction (drop1..drop4, position,
full) on planes and a volume, an image margin, and the sampled model (which takes the
invariants from the kernels). Exit status 0 when everything matches, 1 otherwise.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
RIG = str(REPO_ROOT / "data" / "rigs" / "paper.json")

PLANAR = ["stability-map", "planar", "--baseline", "2"]
RIG_MAP = ["stability-map", "rig", "--estimate", RIG]
CASES = {
    "planar-inward15": PLANAR + ["--theta", "15,-15", "--x=-3:3:301", "--z=0.05:6:300"],
    "planar-outward15": PLANAR + ["--theta", "-15,15", "--x=-3:3:257", "--z=0.05:6:255"],
    "planar-asymmetric": PLANAR + ["--theta", "12,-4", "--est-baseline", "1.5",
                                   "--est-theta", "2,-1", "--x=-4:4:333", "--z=-2:6:321"],
    "planar-behind": PLANAR + ["--theta", "30,-30", "--x=-5:5:101", "--z=-3:3:99"],
    "planar-sampled": PLANAR + ["--theta", "10,-10", "--x=-3:3:201", "--z=0.05:6:200",
                                "--model", "sampled", "--period", "0.063", "--delay", "2"],
    "rig-volume-drop4": RIG_MAP + ["--perturb", "inward=5", "--volume", "--x=-0.3:0.3:41",
                                   "--y=-0.3:0.3:37", "--z=-0.4:0.4:35"],
    "rig-volume-margin": RIG_MAP + ["--perturb", "left.yaw=2,right.pitch=-1", "--volume",
                                    "--x=-0.5:0.5:33", "--y=-0.4:0.4:31", "--z=-0.6:0.6:29",
                                    "--image-margin", "40"],
    "rig-xy-drop1": RIG_MAP + ["--perturb", "inward=3", "--projection", "drop1",
                               "--plane", "xy", "--at", "0.1", "--x=-0.4:0.4:121",
                               "--y=-0.4:0.4:117"],
    "rig-xz-drop2": RIG_MAP + ["--perturb", "left.f=1.02", "--projection", "drop2",
                               "--plane", "xz", "--at", "0", "--x=-0.6:1.2:131",
                               "--z=-0.5:0.5:97"],
    "rig-yz-drop3": RIG_MAP + ["--perturb", "right.roll=4", "--projection", "drop3",
                               "--plane", "yz", "--at", "-0.2", "--y=-0.4:0.4:99",
                               "--z=-0.4:0.4:101"],
    "rig-position": RIG_MAP + ["--perturb", "inward=4", "--projection", "position",
                               "--plane", "xy", "--at", "0", "--x=-0.3:0.3:61", "--y=-0.3:0.3:59"],
    "rig-full": RIG_MAP + ["--perturb", "inward=4", "--projection", "full", "--plane", "xy",
                           "--at", "0", "--x=-0.3:0.3:61", "--y=-0.3:0.3:59"],
    "rig-sampled-drop4": RIG_MAP + ["--perturb", "inward=6", "--plane", "xy", "--at", "0",
                                    "--x=-0.3:0.3:81", "--y=-0.3:0.3:79", "--model", "sampled",
                                    "--gain", "2"],
}
# Summary fields that are timings (or derived from them): left out of the comparison.
TIMINGS = {"compute_seconds", "points_per_second", "classify_seconds",
           "classify_points_per_second", "seconds"}


def strip_timings(value):
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def run(binary, lib, args, outdir, threads):
    env = dict(os.environ)
    if lib:
        env["LD_LIBRARY_PATH"] = lib
    outputs = {"csv": os.path.join(outdir, "map.csv"), "json": os.path.join(outdir, "map.json")}
    cmd = [binary] + args + ["--csv", outputs["csv"], "--json", outputs["json"], "--quiet",
                             "--threads", str(threads)]
    if "--volume" in args or "planar" in args:
        outputs["vti"] = os.path.join(outdir, "map.vti")
        cmd += ["--vti", outputs["vti"]]
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    return outputs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--old", required=True, help="the vergence binary before the change")
    ap.add_argument("--old-lib", default="", help="LD_LIBRARY_PATH for --old (its libraries)")
    ap.add_argument("--new", default=str(REPO_ROOT / "build" / "bin" / "vergence"))
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                    help="thread counts to run each case with (default 1 2)")
    args = ap.parse_args()
    failed = 0
    for name, case in CASES.items():
        for threads in args.threads:
            with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
                old = run(args.old, args.old_lib, case, a, threads)
                new = run(args.new, "", case, b, threads)
                diffs = []
                for kind in old:
                    if kind == "json":
                        with open(old[kind]) as f, open(new[kind]) as g:
                            same = strip_timings(json.load(f)) == strip_timings(json.load(g))
                    else:
                        same = Path(old[kind]).read_bytes() == Path(new[kind]).read_bytes()
                    if not same:
                        diffs.append(kind)
                size = Path(new["csv"]).stat().st_size
                status = "identical" if not diffs else "DIFFERENT: " + ", ".join(diffs)
                print(f"{name:<20} threads {threads}  csv {size:>9} bytes  {status}")
                failed += bool(diffs)
    print("all identical" if not failed else f"{failed} runs differ")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
