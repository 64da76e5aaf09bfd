#!/usr/bin/env python3
"""The .vti files of `stability-map --vti` read by VTK itself (Debian python3-vtk9,
vtkXMLImageDataReader): dimensions, origin, spacing and every point array equal to the
same map's CSV, for a rig volume (continuous and sampled), a probability volume (p_stable,
from a calibrated rig's covariance) and a planar map; a batch run can ask for it as an
output. Exit 1 on any difference.

  vti_check.py --binary build/bin/vergence --source-dir .
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLImageDataReader

FAILURES = []


def check(ok, what):
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what)


def run(binary, args, cwd):
    p = subprocess.run([binary] + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"vti_check: vergence {' '.join(args)} failed ({p.returncode}): {p.stderr}")


def read_vti(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    if img is None or img.GetNumberOfPoints() == 0:
        sys.exit(f"vti_check: VTK read no points from {path}")
    arrays = {}
    pd = img.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        arrays[pd.GetArrayName(i)] = vtk_to_numpy(pd.GetArray(i)).astype(float)
    return img, arrays


# The map's reason tokens in the order of their VTK reason_code (docs/formats.md).
REASONS = ["ok", "behind_camera", "singular_triangulation", "estimate_in_focal_plane",
           "singular_interaction"]


def read_csv(path):
    """Columns as floats (empty: NaN; damping words: 0); `reason` as its code."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for k in rows[0].keys():
        if k == "reason":
            cols[k] = np.array([float(REASONS.index(r[k])) for r in rows])
            continue
        cols[k] = np.array([float(r[k]) if r[k] not in ("", "overdamped", "underdamped", "unstable")
                            else (math.nan if r[k] == "" else 0.0) for r in rows])
    return cols


def compare(name, vti, csv_path, axes, expect_arrays, mixed=True):
    img, arr = read_vti(vti)
    cols = read_csv(csv_path)
    n = len(cols["x"])
    dims = img.GetDimensions()
    check(dims == tuple(a[2] for a in axes), f"{name}: dimensions {dims} != {axes}")
    check(img.GetNumberOfPoints() == n, f"{name}: {img.GetNumberOfPoints()} points, CSV {n}")
    for k, (lo, hi, cnt) in enumerate(axes):
        step = (hi - lo) / (cnt - 1) if cnt > 1 else 1.0
        check(abs(img.GetOrigin()[k] - lo) < 1e-12, f"{name}: origin[{k}] {img.GetOrigin()[k]}")
        check(abs(img.GetSpacing()[k] - step) < 1e-12 * max(1, abs(step)),
              f"{name}: spacing[{k}] {img.GetSpacing()[k]} != {step}")
    # Point positions from VTK's own indexing equal the CSV's x, y, z.
    pts = np.array([img.GetPoint(i) for i in range(n)])
    for k, c in enumerate("xyz"):
        check(np.max(np.abs(pts[:, k] - cols[c])) < 1e-9, f"{name}: point {c} differs")
    check(sorted(arr) == sorted(expect_arrays), f"{name}: arrays {sorted(arr)}")
    for a in ("valid", "stable", "disc_stable", "visible"):
        if a in arr:
            check(np.array_equal(arr[a], cols[a]), f"{name}: {a} differs from the CSV")
    check(np.array_equal(arr["reason_code"], cols["reason"]), f"{name}: reason_code differs")
    check(np.array_equal(arr["valid"] == 1, arr["reason_code"] == 0),
          f"{name}: valid is not reason == ok")
    if "min_real_eig" in arr:
        eig = [c for c in cols if c.endswith("_re")]
        want = np.where(cols["valid"] == 1, np.min(np.stack([cols[c] for c in eig]), axis=0),
                        math.nan)
        both = np.isnan(want) == np.isnan(arr["min_real_eig"])
        check(both.all(), f"{name}: min_real_eig NaN pattern")
        ok = ~np.isnan(want)
        # The CSV holds 17 significant digits (io::AppendNumber): the same doubles.
        check(np.allclose(arr["min_real_eig"][ok], want[ok], rtol=1e-15, atol=0),
              f"{name}: min_real_eig differs")
    for a in ("max_root_modulus", "p_stable", "p_disc_stable"):
        if a in arr:
            same_nan = np.array_equal(np.isnan(arr[a]), np.isnan(cols[a]))
            ok = ~np.isnan(cols[a])
            check(same_nan and np.allclose(arr[a][ok], cols[a][ok], rtol=1e-15, atol=0),
                  f"{name}: {a} differs from the CSV")
    if mixed:  # the case is chosen so that a swapped or shifted array would show
        check(0 < arr["stable"].sum() < n, f"{name}: all or no point stable")
    print(f"{name}: {dims} points, arrays {', '.join(sorted(arr))}: equal to the CSV")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source-dir", required=True)
    a = ap.parse_args()
    src = os.path.abspath(a.source_dir)
    a.binary = os.path.abspath(a.binary)
    rig = os.path.join(src, "data", "rigs", "paper.json")
    with tempfile.TemporaryDirectory() as d:
        vol = ["--x=-0.4:0.4:9", "--y=-0.3:0.3:7", "--z", "0.3:2.5:11"]
        axes = [(-0.4, 0.4, 9), (-0.3, 0.3, 7), (0.3, 2.5, 11)]
        run(a.binary, ["stability-map", "rig", "--estimate", rig, "--perturb", "1.yaw=30",
                       "--volume", *vol, "--csv", d + "/v.csv", "--vti", d + "/v.vti"], d)
        compare("rig volume", d + "/v.vti", d + "/v.csv", axes,
                ["valid", "stable", "min_real_eig", "visible", "reason_code"])
        run(a.binary, ["stability-map", "rig", "--estimate", rig, "--perturb", "inward=8",
                       "--volume", *vol, "--model", "sampled", "--gain", "6", "--csv",
                       d + "/s.csv", "--vti", d + "/s.vti"], d)
        compare("rig volume, sampled", d + "/s.vti", d + "/s.csv", axes,
                ["valid", "stable", "min_real_eig", "disc_stable", "max_root_modulus", "visible",
                 "reason_code"])
        run(a.binary, ["simulate-log", "--true", os.path.join(src, "data/calibration/paper_true.json"),
                       "--samples", "60", "--seed", "3", "-o", d + "/log.csv", "--nominal-out",
                       d + "/nominal.json"], d)
        run(a.binary, ["calibrate", "--log", d + "/log.csv", "--init", d + "/nominal.json",
                       "-o", d + "/cal.json"], d)
        run(a.binary, ["stability-map", "rig", "--estimate", d + "/cal.json", "--covariance",
                       d + "/cal.json", "--samples", "20", "--volume", "--x=-1.5:1.5:9",
                       "--y=-0.3:0.3:7", "--z", "0.05:2.5:11", "--csv", d + "/p.csv", "--vti",
                       d + "/p.vti"], d)
        compare("probability volume", d + "/p.vti", d + "/p.csv",
                [(-1.5, 1.5, 9), (-0.3, 0.3, 7), (0.05, 2.5, 11)],
                ["valid", "stable", "min_real_eig", "p_stable", "visible", "reason_code"],
                mixed=False)
        run(a.binary, ["stability-map", "planar", "--baseline", "2", "--theta", "15,-15",
                       "--x=-3:3:31", "--z", "0.05:6:30", "--csv", d + "/q.csv", "--vti",
                       d + "/q.vti"], d)
        compare("planar map", d + "/q.vti", d + "/q.csv", [(-3, 3, 31), (0, 0, 1), (0.05, 6, 30)],
                ["valid", "stable", "min_real_eig", "visible", "reason_code"])
        # A batch run asked for it as an output writes map.vti in its run folder.
        with open(d + "/m.json", "w") as f:
            f.write('{"experiments": [{"name": "q", "command": "stability-map planar", '
                    '"params": {"baseline": 2, "theta": "15,-15", "x": "-3:3:31", '
                    '"z": "0.05:6:30"}, "outputs": ["vti", "csv"]}]}')
        run(a.binary, ["batch", d + "/m.json", "--out", d + "/b", "-q"], d)
        runs = [os.path.join(d, "b", "q", r) for r in os.listdir(d + "/b/q")]
        check(len(runs) == 1, "batch: one run folder")
        compare("batch output", runs[0] + "/map.vti", runs[0] + "/data.csv",
                [(-3, 3, 31), (0, 0, 1), (0.05, 6, 30)],
                ["valid", "stable", "min_real_eig", "visible", "reason_code"])
        # A truncated file does not read as a map.
        data = open(d + "/v.vti").read()
        open(d + "/cut.vti", "w").write(data[: len(data) // 2])
        r = vtkXMLImageDataReader()
        r.SetFileName(d + "/cut.vti")
        r.Update()
        check(r.GetOutput().GetNumberOfPoints() == 0 or r.GetErrorCode() != 0,
              "a truncated .vti read as a map")
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("all .vti files agree with the CSV")
    return 0


if __name__ == "__main__":
    sys.exit(main())
