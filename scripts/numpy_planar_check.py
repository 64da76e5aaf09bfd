#!/usr/bin/python3
"""Independent NumPy implementation of the planar stability map, used to cross-check
`vergence stability-map planar` point by point and to measure NumPy throughput.

Geometry (the paper's planar problem)
-------------------------------------
Two cameras in the x-z plane at c_1 = (-L/2, 0) and c_2 = (+L/2, 0).  Camera i is
rotated by theta_i about the y axis; theta > 0 turns its optical axis toward +x:

    optical axis  z_i = (sin theta_i,  cos theta_i)
    image axis    x_i = (cos theta_i, -sin theta_i)

For a set point r = (x, z) let d_i = r - c_i = rho_i (sin phi_i, cos phi_i), i.e.
phi_i = atan2(x - c_ix, z) is the angle of the line of sight measured from +z toward +x.
Then x_i.d_i = rho_i sin(phi_i - theta_i) and z_i.d_i = rho_i cos(phi_i - theta_i), so the
normalised 1-D image coordinate is

    y_i = x_i.d_i / z_i.d_i = tan(phi_i - theta_i)                                (1)

(the identity holds for any phi_i, also for points behind the camera).  Its gradient is

    dy_i/dr = (1 + y_i^2) grad(phi_i) = (1 + y_i^2) / rho_i^2 * (d_iz, -d_ix)        (2)

and J(r; q) is the 2x2 matrix whose rows are (2) for i = 1, 2, with q = (L, theta_1, theta_2).

Closed loop
-----------
The true calibration q produces the measurement y = (y_1, y_2) by (1).  The controller
uses q_hat = (L_hat, theta_hat_1, theta_hat_2): it back-projects y_i through its own
camera i as the line through c_hat_i = (-/+ L_hat/2, 0) at angle psi_i = atan(y_i) +
theta_hat_i from +z, direction u_i = (sin psi_i, cos psi_i), and intersects the two lines:

    c_hat_1 + t_1 u_1 = c_hat_2 + t_2 u_2   =>   t_1 = L_hat cos psi_2 / sin(psi_1 - psi_2)
    r_hat = c_hat_1 + t_1 u_1                                                    (3)

(t_1 may be negative: r_hat behind an estimated camera is still a valid estimate).
The closed-loop matrix is M = J(r; q) J(r_hat; q_hat)^-1.  For a 2x2 M with A = J(r_hat;
q_hat):

    det M = det J / det A,      tr M = tr(J adj A) / det A,
    lambda_{1,2} = tr/2 +- sqrt(tr^2/4 - det).

A grid point is *valid* when r is strictly in front of both true cameras (z_i.d_i > 0)
and the triangulation and both Jacobians are non-singular (sin(psi_1 - psi_2) != 0,
det J != 0, det A != 0).  It is *stable* when both eigenvalues of M have positive real
part, which for 2x2 is exactly tr M > 0 and det M > 0.

Everything is vectorised over the grid (no Python loop over points).  The grid is stored
x fastest, then z, matching the C++ CSV rows.

Usage (from the repository root):
    /usr/bin/python3 scripts/numpy_planar_check.py [--repeat 5] [--json] [--cases ...]
Exit status: 0 when every valid/stable flag agrees with the C++ map except where the
NumPy margin is within --near-zero (relative) of the decision boundary, 1 otherwise.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent

# name -> (L, (theta1, theta2) deg, L_hat, (theta_hat1, theta_hat2) deg).
# The controller's defaults match the C++ CLI: L_hat = L, theta_hat = (0, 0).
CASES = {
    "inward15": (2.0, (15.0, -15.0), 2.0, (0.0, 0.0)),
    "outward15": (2.0, (-15.0, 15.0), 2.0, (0.0, 0.0)),
    "asymmetric": (2.0, (12.0, -4.0), 1.5, (2.0, -1.0)),
    "inward10": (2.0, (10.0, -10.0), 2.0, (0.0, 0.0)),
}


# ----------------------------------------------------------------------------- NumPy map
def _camera_rows(x, z, cx, theta):
    """Image coordinate (1) and the Jacobian row (2) of one camera at (cx, 0), angle theta.

    Returns y, (jx, jz) and the signed depth z_i.(r - c_i) divided by |r - c_i|."""
    dx = x - cx
    dz = z
    rho2 = dx * dx + dz * dz
    a = np.arctan2(dx, dz) - theta
    y = np.tan(a)
    g = (1.0 + y * y) / rho2
    return y, g * dz, -g * dx, np.cos(a)


def planar_terms(x, z, L, theta, L_hat, theta_hat):
    """tr M, det M, validity and the validity margin on arrays x, z (any common shape).

    theta, theta_hat in radians.  The margin is the smallest of |cos(phi_i - theta_i)|
    (front of true camera i), |sin(psi_1 - psi_2)| (ray intersection) and the
    normalised |det J|, |det A| (sine of the angle between the Jacobian rows)."""
    # True cameras: measurement y_i and the rows of J(r; q).
    y1, j11, j12, front1 = _camera_rows(x, z, -0.5 * L, theta[0])
    y2, j21, j22, front2 = _camera_rows(x, z, +0.5 * L, theta[1])

    # Controller: back-project through the estimated cameras and intersect, eq. (3).
    psi1 = np.arctan(y1) + theta_hat[0]
    psi2 = np.arctan(y2) + theta_hat[1]
    s12 = np.sin(psi1 - psi2)
    t1 = L_hat * np.cos(psi2) / s12
    xh = -0.5 * L_hat + t1 * np.sin(psi1)
    zh = t1 * np.cos(psi1)

    # Rows of A = J(r_hat; q_hat).
    _, a11, a12, _ = _camera_rows(xh, zh, -0.5 * L_hat, theta_hat[0])
    _, a21, a22, _ = _camera_rows(xh, zh, +0.5 * L_hat, theta_hat[1])

    det_j = j11 * j22 - j12 * j21
    det_a = a11 * a22 - a12 * a21
    # tr(J adj A), adj A = [[a22, -a12], [-a21, a11]].
    tr_jadj = j11 * a22 - j12 * a21 - j21 * a12 + j22 * a11
    tr = tr_jadj / det_a
    det = det_j / det_a

    # Sine of the angle between the rows of a 2x2 matrix (scale-free singularity measure).
    nj = np.hypot(j11, j12) * np.hypot(j21, j22)
    na = np.hypot(a11, a12) * np.hypot(a21, a22)
    sj = np.abs(det_j) / nj
    sa = np.abs(det_a) / na

    valid = ((front1 > 0) & (front2 > 0) & (s12 != 0) & (det_j != 0) & (det_a != 0)
             & np.isfinite(tr) & np.isfinite(det))
    valid_margin = np.minimum.reduce([np.abs(front1), np.abs(front2), np.abs(s12), sj, sa])
    return tr, det, valid, valid_margin


def grid(xs, zs):
    """Flattened grid coordinates, x fastest then z (the C++ row order)."""
    X, Z = np.meshgrid(xs, zs, indexing="xy")
    return X.ravel(), Z.ravel()


def planar_flags(xs, zs, L, theta, L_hat, theta_hat):
    """The stability pass: valid and stable flags only (what C++ points_per_second times)."""
    x, z = grid(xs, zs)
    with np.errstate(all="ignore"):
        tr, det, valid, _ = planar_terms(x, z, L, theta, L_hat, theta_hat)
    return valid, valid & (tr > 0) & (det > 0)


def planar_counts(xs, zs, L, theta, L_hat, theta_hat):
    """What the command's JSON summary holds: the valid, stable and visible (in front of both
    cameras) counts of the map."""
    x, z = grid(xs, zs)
    with np.errstate(all="ignore"):
        tr, det, valid, _ = planar_terms(x, z, L, theta, L_hat, theta_hat)
        front = ((np.cos(np.arctan2(x + 0.5 * L, z) - theta[0]) > 0)
                 & (np.cos(np.arctan2(x - 0.5 * L, z) - theta[1]) > 0))
    stable = valid & (tr > 0) & (det > 0)
    return dict(valid_points=int(valid.sum()), stable_points=int(stable.sum()),
                visible_points=int(front.sum()))


def child_cpu():
    """CPU seconds (user + system) of the finished child processes so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def best_cpu(fn, repeat):
    """Best CPU time (this process: NumPy is single-threaded here) of fn over repeat calls."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def command_wall(binary, case, xspec, zspec, repeat):
    """Best wall and best CPU time of the command end to end (process start to exit, one
    thread, JSON)."""
    L, th, Lh, thh = case
    best, best_c, summary = float("inf"), float("inf"), None
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "map.json")
        cmd = [str(binary), "stability-map", "planar", "--baseline", repr(L),
               "--theta", f"{th[0]!r},{th[1]!r}", "--est-baseline", repr(Lh),
               "--est-theta", f"{thh[0]!r},{thh[1]!r}", f"--x={xspec}", f"--z={zspec}",
               "--threads", "1", "--json", out]
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), child_cpu()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            best = min(best, time.perf_counter() - t0)
            best_c = min(best_c, child_cpu() - c0)
        with open(out) as f:
            summary = json.load(f)
    return best, best_c, summary


def planar_map(xs, zs, L, theta, L_hat, theta_hat):
    """Full map: flags, eigenvalues (NaN where invalid) and the two decision margins."""
    x, z = grid(xs, zs)
    with np.errstate(all="ignore"):
        tr, det, valid, valid_margin = planar_terms(x, z, L, theta, L_hat, theta_hat)
        stable = valid & (tr > 0) & (det > 0)
        # Eigenvalues of a 2x2 from trace and determinant.  The real pair uses the
        # cancellation-free form lambda_small = det / lambda_big.
        h = 0.5 * tr
        disc = h * h - det
        sq = np.sqrt(np.abs(disc))
        real = disc >= 0
        big = h + np.where(h >= 0, sq, -sq)
        small = np.where(big != 0, det / big, 0.0)
        l1 = np.where(real, big + 0j, h + 1j * sq)
        l2 = np.where(real, small + 0j, h - 1j * sq)
        eig = np.stack([l1, l2], axis=1)
        eig[~valid] = np.nan
        min_re = np.min(eig.real, axis=1)
        scale = np.max(np.abs(eig), axis=1)
        # Relative distance of the stability decision from its boundary.
        stable_margin = np.abs(min_re) / np.where(scale > 0, scale, 1.0)
    return dict(x=x, z=z, valid=valid, stable=stable, eig=eig,
                stable_margin=stable_margin, valid_margin=valid_margin)


# ----------------------------------------------------------------------------- C++ side
def parse_axis(spec):
    lo, hi, n = spec.split(":")
    return np.linspace(float(lo), float(hi), int(n))


def run_cxx(binary, case, xspec, zspec, outdir, csv=True, threads=None):
    """Runs the C++ map; returns (JSON summary, CSV path or None)."""
    L, th, Lh, thh = case
    csv_path = os.path.join(outdir, "map.csv")
    json_path = os.path.join(outdir, "map.json")
    cmd = [str(binary), "stability-map", "planar",
           "--baseline", repr(L), "--theta", f"{th[0]!r},{th[1]!r}",
           "--est-baseline", repr(Lh), "--est-theta", f"{thh[0]!r},{thh[1]!r}",
           f"--x={xspec}", f"--z={zspec}", "--json", json_path]
    if csv:
        cmd += ["--csv", csv_path]
    if threads is not None:
        cmd += ["--threads", str(threads)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(json_path) as f:
        summary = json.load(f)
    return summary, (csv_path if csv else None)


def load_csv(path):
    """C++ CSV -> arrays; empty eigenvalue fields (invalid points) become NaN."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        text = f.read()
    if header[-1] == "reason":  # the map's last column is a word (docs/formats.md): left out
        header = header[:-1]
        text = "\n".join(line.rsplit(",", 1)[0] for line in text.splitlines()) + "\n"
    # Fill empty fields so the fast C parser of np.loadtxt can read the file.
    while ",," in text:
        text = text.replace(",,", ",nan,")
    text = text.replace(",\n", ",nan\n")
    if text.endswith(","):
        text += "nan"
    data = np.loadtxt(text.splitlines(), delimiter=",", dtype=np.float64)
    return {name: data[:, i] for i, name in enumerate(header)}


# ----------------------------------------------------------------------------- compare
def compare(np_map, cxx, near_zero):
    valid_c = cxx["valid"] != 0
    stable_c = cxx["stable"] != 0
    out = {}
    for flag, mine, theirs, margin in (
            ("valid", np_map["valid"], valid_c, np_map["valid_margin"]),
            ("stable", np_map["stable"], stable_c, np_map["stable_margin"])):
        mism = mine != theirs
        if flag == "stable":
            # Only judge stability where both sides agree the point is valid; a
            # validity mismatch is counted once, under "valid".
            mism &= np_map["valid"] & valid_c
        near = mism & (margin <= near_zero)
        out[flag] = dict(mismatches=int(mism.sum()), near_zero=int(near.sum()),
                         unexplained=int((mism & ~near).sum()))
    # Eigenvalues where both are valid; the two orderings are tried and the better kept.
    both = np_map["valid"] & valid_c
    e = np_map["eig"][both]
    c = np.stack([cxx["eig1_re"] + 1j * cxx["eig1_im"],
                  cxx["eig2_re"] + 1j * cxx["eig2_im"]], axis=1)[both]
    scale = np.maximum(np.max(np.abs(c), axis=1), 1e-300)
    d_same = np.max(np.abs(e - c), axis=1)
    d_swap = np.max(np.abs(e - c[:, ::-1]), axis=1)
    rel = np.minimum(d_same, d_swap) / scale
    out["eig"] = dict(compared=int(both.sum()),
                      max_rel_diff=float(rel.max()) if rel.size else 0.0,
                      median_rel_diff=float(np.median(rel)) if rel.size else 0.0)
    return out


def best_time(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=str(REPO_ROOT / "build" / "bin" / "vergence"),
                    help="vergence executable (default: build/bin/vergence in the repo)")
    ap.add_argument("--cases", nargs="+", choices=list(CASES), default=list(CASES),
                    help="cases to run (default: all)")
    ap.add_argument("--x", default="-3:3:601", help="x samples MIN:MAX:N")
    ap.add_argument("--z", default="0.05:6:600", help="z samples MIN:MAX:N")
    ap.add_argument("--repeat", type=int, default=5,
                    help="timing repetitions, best kept (NumPy and C++)")
    ap.add_argument("--near-zero", type=float, default=1e-9,
                    help="relative margin under which a flag mismatch is tolerated")
    ap.add_argument("--json", action="store_true", help="print machine-readable JSON")
    ap.add_argument("--wall", metavar="X,Z",
                    help="also time end to end on this grid (e.g. --wall=-3:3:4001,0.05:6:4000): the "
                         "command's process wall time (one thread, JSON output) against NumPy "
                         "computing the same counts, best of --repeat each")
    args = ap.parse_args()

    xs, zs = parse_axis(args.x), parse_axis(args.z)
    npts = xs.size * zs.size
    results = []
    ok = True
    for name in args.cases:
        case = CASES[name]
        L, th, Lh, thh = case
        th_r, thh_r = np.radians(th), np.radians(thh)
        with tempfile.TemporaryDirectory() as tmp:
            summary, csv_path = run_cxx(args.binary, case, args.x, args.z, tmp)
            cxx = load_csv(csv_path)
            # C++ timing: best of --repeat runs (JSON only), all cores and one thread.
            pps_all, pps_one = summary["points_per_second"], 0.0
            threads = summary.get("threads")
            for _ in range(args.repeat):
                s, _ = run_cxx(args.binary, case, args.x, args.z, tmp, csv=False)
                pps_all = max(pps_all, s["points_per_second"])
                s, _ = run_cxx(args.binary, case, args.x, args.z, tmp, csv=False, threads=1)
                pps_one = max(pps_one, s["points_per_second"])

        m = planar_map(xs, zs, L, th_r, Lh, thh_r)
        coord_diff = float(max(np.max(np.abs(m["x"] - cxx["x"])),
                               np.max(np.abs(m["z"] - cxx["z"]))))
        cmp = compare(m, cxx, args.near_zero)
        if cmp["valid"]["unexplained"] or cmp["stable"]["unexplained"] or coord_diff > 1e-12:
            ok = False

        t_flags = best_time(lambda: planar_flags(xs, zs, L, th_r, Lh, thh_r), args.repeat)
        t_full = best_time(lambda: planar_map(xs, zs, L, th_r, Lh, thh_r), args.repeat)
        results.append(dict(
            case=name, baseline=L, theta_deg=list(th), est_baseline=Lh,
            est_theta_deg=list(thh), points=npts, coord_max_abs_diff=coord_diff,
            valid_points_numpy=int(m["valid"].sum()), stable_points_numpy=int(m["stable"].sum()),
            valid_points_cxx=int(summary["valid_points"]),
            stable_points_cxx=int(summary["stable_points"]),
            **{f"{k}_flags": v for k, v in cmp.items() if k != "eig"}, eig=cmp["eig"],
            numpy_flags_pps=npts / t_flags, numpy_full_pps=npts / t_full,
            cxx_pps=pps_all, cxx_threads=threads, cxx_pps_1thread=pps_one,
            ratio_cxx_over_numpy=pps_all / (npts / t_flags),
            ratio_cxx1_over_numpy=pps_one / (npts / t_flags)))
        if args.wall:
            wall_x, wall_z = args.wall.split(",")
            wx, wz = parse_axis(wall_x), parse_axis(wall_z)
            t_np = best_time(lambda: planar_counts(wx, wz, L, th_r, Lh, thh_r), args.repeat)
            c_np = best_cpu(lambda: planar_counts(wx, wz, L, th_r, Lh, thh_r), args.repeat)
            t_cmd, c_cmd, s_cmd = command_wall(args.binary, case, wall_x, wall_z, args.repeat)
            counts = planar_counts(wx, wz, L, th_r, Lh, thh_r)
            results[-1]["wall"] = dict(
                x=wall_x, z=wall_z, points=wx.size * wz.size,
                numpy_seconds=t_np, command_seconds=t_cmd,
                command_points_per_second=wx.size * wz.size / t_cmd, ratio=t_np / t_cmd,
                numpy_cpu_seconds=c_np, command_cpu_seconds=c_cmd,
                cpu_ratio=c_np / c_cmd if c_cmd > 0 else float("inf"),
                counts_numpy=counts,
                counts_equal=all(counts[k] == s_cmd[k] for k in counts))

    report = dict(grid=dict(x=args.x, z=args.z), repeat=args.repeat,
                  near_zero=args.near_zero, numpy=np.__version__,
                  python=sys.version.split()[0], cases=results, all_flags_match=ok)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"grid x={args.x} z={args.z} ({npts} points), best of {args.repeat}, "
              f"NumPy {np.__version__}")
        hdr = (f"{'case':<11} {'valid mism':>10} {'stable mism':>11} {'eig max rel':>11} "
               f"{'NumPy pts/s':>12} {'NumPy+eig':>11} {'C++ pts/s':>12} {'C++ 1thr':>11} "
               f"{'C++/NumPy':>9}")
        print(hdr)
        print("-" * len(hdr))
        for r in results:
            v, s = r["valid_flags"], r["stable_flags"]
            print(f"{r['case']:<11} {v['mismatches']:>5} ({v['near_zero']:>2}) "
                  f"{s['mismatches']:>6} ({s['near_zero']:>2}) {r['eig']['max_rel_diff']:>11.2e} "
                  f"{r['numpy_flags_pps']:>12.3e} {r['numpy_full_pps']:>11.3e} "
                  f"{r['cxx_pps']:>12.3e} {r['cxx_pps_1thread']:>11.3e} "
                  f"{r['ratio_cxx_over_numpy']:>8.1f}x")
        print("mismatch (n): n of the mismatches lie within the near-zero margin "
              f"({args.near_zero:g} relative). NumPy pts/s: flags only, the pass C++ "
              "points_per_second times; NumPy+eig also computes eigenvalues.")
        print(f"C++ threads (default run): {results[0]['cxx_threads'] if results else '-'}; "
              f"all flags match: {'yes' if ok else 'NO'}")
        for r in results:
            if "wall" not in r:
                continue
            w = r["wall"]
            print(f"{r['case']:<11} end to end on {w['points']} points: command "
                  f"{w['command_seconds']:.3f} s ({w['command_points_per_second']:.3e} pts/s, "
                  f"1 thread), NumPy {w['numpy_seconds']:.3f} s, ratio {w['ratio']:.0f}x; CPU "
                  f"{w['command_cpu_seconds']:.3f} s against {w['numpy_cpu_seconds']:.3f} s, "
                  f"ratio {w['cpu_ratio']:.0f}x; "
                  f"counts equal: {'yes' if w['counts_equal'] else 'NO'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
