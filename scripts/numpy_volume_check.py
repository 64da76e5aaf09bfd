#!/usr/bin/python3
"""Independent NumPy implementation of the stereo-rig stability map (a drop-row reduction,
default drop4) over a 3-D volume, used to cross-check `vergence stability-map rig --volume`
point by point and to compare wall-clock times.

Model (docs/method.md; written here from the definitions, not from the C++ kernels)
-----------------------------------------------------------------------------------
Camera i of a rig: intrinsics K_i, rotation R_i (world to camera), centre c_i, OpenCV
distortion, image size. The controller normalises pixels with its own K̂_i, so the
normalised measurement it sees of a set point r through the true camera i is

    p_i = K̂_i^-1 K_i R_i (r - c_i),   y_i = (p_i,0 / p_i,2, p_i,1 / p_i,2)

(with a distortion-free projection: the loop's model of the measurement), and its
Jacobian rows are d(p_0/p_2)/dr = (P_0 p_2 - p_0 P_2) / p_2^2 for the rows P_k of
P_i = K̂_i^-1 K_i R_i.  The four rows (left u, left v, right u, right v) are g(r); the
reduction drop-k keeps the three others.  The controller triangulates r̂ from the kept
rows with its own views (P̂_i = R̂_i, ĉ_i): row (i, a) of the linear system is
y_ia P̂_i,2 - P̂_i,a, right-hand side that row dotted with ĉ_i.  Then

    M = Ĵ(r̂)^-1 J(r),   Ĵ, J the kept rows of the Jacobians at r̂ (estimate) and r (truth).

A point is valid when r is strictly in front of both true cameras, the triangulation and Ĵ
are of full rank (|det|^2 > 1e-20 times the product of the squared row norms) and r̂ is not in
an estimated camera's focal plane; the first failing check is its `reason`.  It is stable when
every eigenvalue of M has a positive real part: for 3x3, with the characteristic polynomial
det(sI + M) = s^3 + tr M s^2 + c2(M) s + det M (c2 the sum of the principal 2x2 minors),
Routh-Hurwitz: tr M > 0, det M > 0 and tr M c2(M) > det M.  M is formed here explicitly from Ĵ^-1 (adjugate over
determinant); a sample of points is also checked with np.linalg.eigvals.  `visible`: r in front
of both true cameras and its distorted pixel inside both images (less --image-margin).

Everything is vectorised over the grid (x fastest, then y, then z, the C++ order).

Usage (from the repository root):
    /usr/bin/python3 scripts/numpy_volume_check.py [--repeat 3] [--check=X,Y,Z] [--time=X,Y,Z]
Exit status: 0 when every flag agrees with the C++ map (except stability flags within
--near-zero of the boundary), 1 otherwise.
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
REASONS = ["ok", "behind_camera", "singular_triangulation", "estimate_in_focal_plane",
           "singular_interaction"]
KEPT = {"drop1": (1, 2, 3), "drop2": (0, 2, 3), "drop3": (0, 1, 3), "drop4": (0, 1, 2)}


def rig_from_json(doc):
    cams = []
    for c in doc["cameras"]:
        cams.append(dict(K=np.array(c["K"], float), R=np.array(c["R"], float),
                         c=np.array(c["c"], float),
                         dist=np.array((list(c.get("distortion", [])) + [0.0] * 8)[:8]),
                         size=c.get("image_size")))
    return cams


def rows_and_jacobian(P, c, r):
    """p = P (r - c) on points r (3, n); y (2, n), depth p_2 (n) and the Jacobian (2, 3, n)."""
    d = r - c[:, None]
    p = P @ d
    inv = 1.0 / p[2]
    y = p[:2] * inv
    jac = (P[:2, :, None] - y[:, None, :] * P[2][None, :, None]) * inv
    return y, p[2], jac


def det3(m):
    """Determinants of (3, 3, n) stacks."""
    return (m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
            - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
            + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]))


def adj3(m):
    """Adjugates of (3, 3, n) stacks (transposed cofactors)."""
    a = np.empty_like(m)
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != j]
            s = [k for k in range(3) if k != i]
            minor = m[r[0], s[0]] * m[r[1], s[1]] - m[r[0], s[1]] * m[r[1], s[0]]
            a[i, j] = minor if (i + j) % 2 == 0 else -minor
    return a


def full_rank(m):
    norms = np.prod(np.sum(m * m, axis=1), axis=0)
    return det3(m) ** 2 > 1e-20 * norms


def seen(cam, r, margin):
    """Distorted pixel inside the image less the margin, and in front (the visibility test)."""
    p = cam["R"] @ (r - cam["c"][:, None])
    x, y = p[0] / p[2], p[1] / p[2]
    k = cam["dist"]
    r2 = x * x + y * y
    radial = (1 + k[0] * r2 + k[1] * r2 ** 2 + k[4] * r2 ** 3) / (
        1 + k[5] * r2 + k[6] * r2 ** 2 + k[7] * r2 ** 3)
    xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x)
    yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y
    K = cam["K"]
    w = K[2, 0] * xd + K[2, 1] * yd + K[2, 2]
    u = (K[0, 0] * xd + K[0, 1] * yd + K[0, 2]) / w
    v = (K[1, 0] * xd + K[1, 1] * yd + K[1, 2]) / w
    ok = p[2] > 0
    if cam["size"]:
        W, H = cam["size"]
        ok &= (u >= margin) & (u <= W - margin) & (v >= margin) & (v <= H - margin)
    return ok


def volume_map(truth, est, xs, ys, zs, kept, margin=0.0):
    """Flags and counts of the map on the grid xs x ys x zs (x fastest)."""
    Z, Y, X = np.meshgrid(zs, ys, xs, indexing="ij")
    r = np.stack([X.ravel(), Y.ravel(), Z.ravel()])
    with np.errstate(all="ignore"):
        y_rows, J_rows, front = [], [], np.ones(r.shape[1], bool)
        for t, e in zip(truth, est):
            P = np.linalg.inv(e["K"]) @ t["K"] @ t["R"]
            y, depth, jac = rows_and_jacobian(P, t["c"], r)
            front &= depth > 0
            y_rows += [y[0], y[1]]
            J_rows += [jac[0], jac[1]]
        # Triangulation with the estimate from the kept rows.
        A = np.empty((3, 3, r.shape[1]))
        b = np.empty((3, r.shape[1]))
        for j, row in enumerate(kept):
            cam = est[row // 2]
            A[j] = y_rows[row] * cam["R"][2][:, None] - cam["R"][row % 2][:, None]
            b[j] = np.einsum("kn,k->n", A[j], cam["c"])
        tri = full_rank(A)
        r_hat = np.einsum("ijn,jn->in", adj3(A), b) / det3(A)
        H_rows, defined = [], np.ones(r.shape[1], bool)
        for e in est:
            _, depth, jac = rows_and_jacobian(e["R"], e["c"], r_hat)
            defined &= depth != 0
            H_rows += [jac[0], jac[1]]
        H = np.stack([H_rows[k] for k in kept])
        J = np.stack([J_rows[k] for k in kept])
        inter = full_rank(H)
        M = np.einsum("ijn,jkn->ikn", adj3(H), J) / det3(H)
        tr = M[0, 0] + M[1, 1] + M[2, 2]
        c2 = (M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0] + M[0, 0] * M[2, 2] - M[0, 2] * M[2, 0]
              + M[1, 1] * M[2, 2] - M[1, 2] * M[2, 1])
        det = det3(M)
        reason = np.select([~front, ~tri, ~defined, ~inter], [1, 2, 3, 4], 0).astype(np.uint8)
        valid = reason == 0
        stable = valid & (tr > 0) & (det > 0) & (tr * c2 - det > 0)
        visible = seen(truth[0], r, margin) & seen(truth[1], r, margin)
    counts = dict(valid_points=int(valid.sum()), stable_points=int(stable.sum()),
                  visible_points=int(visible.sum()),
                  valid_visible_points=int((valid & visible).sum()),
                  stable_visible_points=int((stable & visible).sum()),
                  reasons={name: int((reason == k).sum()) for k, name in enumerate(REASONS)})
    return dict(r=r, M=M, valid=valid, stable=stable, visible=visible, reason=reason,
                counts=counts)


def stable_margin(M, idx):
    """|min Re λ| / max |λ| of M at the points idx: how near the decision is to its boundary."""
    lam = np.linalg.eigvals(np.moveaxis(M[:, :, idx], 2, 0))
    return np.abs(np.min(lam.real, axis=1)) / np.maximum(np.max(np.abs(lam), axis=1), 1e-300)


def volume_counts(truth, est, xs, ys, zs, kept, margin=0.0, chunk=1 << 20):
    """The counts of volume_map, computed in slabs of z of about `chunk` points (bounded
    memory: a whole 8 M-point volume would need several GB of temporaries)."""
    per_z = max(1, chunk // (xs.size * ys.size))
    total = None
    for k in range(0, zs.size, per_z):
        c = volume_map(truth, est, xs, ys, zs[k:k + per_z], kept, margin)["counts"]
        if total is None:
            total = c
            continue
        for key, value in c.items():
            if isinstance(value, dict):
                for name in value:
                    total[key][name] += value[name]
            else:
                total[key] += value
    return total


def axis(spec):
    lo, hi, n = spec.split(":")
    return np.linspace(float(lo), float(hi), int(n))


def command(binary, args, spec, threads, extra):
    return [str(binary), "stability-map", "rig", "--estimate", args.estimate, "--perturb",
            args.perturb, "--projection", args.projection, "--volume", f"--x={spec[0]}",
            f"--y={spec[1]}", f"--z={spec[2]}", "--image-margin", repr(args.image_margin),
            "--threads", str(threads), "--quiet"] + extra


def load_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f]
    col = {name: i for i, name in enumerate(header)}
    get = lambda name, conv: np.array([conv(r[col[name]]) for r in rows])
    return dict(x=get("x", float), y=get("y", float), z=get("z", float),
                valid=get("valid", int) == 1, stable=get("stable", int) == 1,
                visible=get("visible", int) == 1,
                reason=get("reason", REASONS.index).astype(np.uint8),
                eig_re=np.stack([get(f"eig{k}_re", lambda s: float(s) if s else np.nan)
                                 for k in (1, 2, 3)], axis=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=str(REPO_ROOT / "build" / "bin" / "vergence"))
    ap.add_argument("--estimate", default=str(REPO_ROOT / "data" / "rigs" / "paper.json"))
    ap.add_argument("--perturb", default="inward=5", help="the true rig (default inward=5)")
    ap.add_argument("--projection", default="drop4", choices=sorted(KEPT))
    ap.add_argument("--image-margin", type=float, default=0.0)
    ap.add_argument("--check", default="-0.6:1.2:37,-0.4:0.4:29,-0.3:0.3:27",
                    help="grid compared point by point (CSV): X,Y,Z each MIN:MAX:N (default: "
                         "from behind the cameras, at x = 0.9, to beyond the target)")
    ap.add_argument("--time", default="-0.3:0.3:201,-0.3:0.3:201,-0.3:0.3:200",
                    help="grid timed (JSON only): X,Y,Z each MIN:MAX:N")
    ap.add_argument("--repeat", type=int, default=3, help="timing repetitions, best kept")
    ap.add_argument("--near-zero", type=float, default=1e-9)
    ap.add_argument("--json", action="store_true", help="print machine-readable JSON")
    args = ap.parse_args()
    args.check, args.time = args.check.split(","), args.time.split(",")

    from_rig = lambda path: rig_from_json(json.load(open(path)))
    est = from_rig(args.estimate)
    with tempfile.TemporaryDirectory() as tmp:
        # The true rig as the command builds it from --perturb (its JSON summary's inputs).
        js = os.path.join(tmp, "c.json")
        csv = os.path.join(tmp, "c.csv")
        subprocess.run(command(args.binary, args, args.check, 1, ["--csv", csv, "--json", js]),
                       check=True)
        summary = json.load(open(js))
        truth = rig_from_json(summary["inputs"]["truth"])
        cxx = load_csv(csv)
        ref = volume_map(truth, est, *(axis(s) for s in args.check), KEPT[args.projection],
                         args.image_margin)
        ok = True
        out = {}
        coord = float(np.max(np.abs(ref["r"] - np.stack([cxx["x"], cxx["y"], cxx["z"]]))))
        ok &= coord < 1e-12
        for flag in ("valid", "visible", "reason"):
            out[flag + "_mismatches"] = int((ref[flag] != cxx[flag]).sum())
            ok &= out[flag + "_mismatches"] == 0
        both = ref["valid"] & cxx["valid"]
        mism = np.flatnonzero((ref["stable"] != cxx["stable"]) & both)
        out["stable_mismatches"] = int(mism.size)
        out["stable_unexplained"] = int((stable_margin(ref["M"], mism) > args.near_zero).sum())
        ok &= out["stable_unexplained"] == 0
        # Eigenvalues of M on a sample of valid points, against the C++ eigenvalue columns.
        idx = np.flatnonzero(both)[:: max(1, both.sum() // 2000)]
        lam = np.linalg.eigvals(np.moveaxis(ref["M"][:, :, idx], 2, 0))
        mine = np.sort(lam.real, axis=1)
        theirs = np.sort(cxx["eig_re"][idx], axis=1)
        rel = np.max(np.abs(mine - theirs), axis=1) / np.maximum(np.max(np.abs(lam), axis=1), 1e-300)
        out["eig_compared"] = int(idx.size)
        out["eig_max_rel_diff"] = float(rel.max()) if rel.size else 0.0
        ok &= out["eig_max_rel_diff"] < 1e-6
        out["eig_sign_vs_stable_mismatches"] = int(
            ((np.min(lam.real, axis=1) > 0) != ref["stable"][idx]).sum())
        ok &= out["eig_sign_vs_stable_mismatches"] == 0
        out["reasons_in_check_grid"] = ref["counts"]["reasons"]
        out["not_visible_in_check_grid"] = int((~ref["visible"]).sum())
        # The counts the command's summary reports, on the checked grid.
        for key, value in ref["counts"].items():
            theirs = summary[key]
            out["count_" + key] = "equal" if value == theirs else f"{value} != {theirs}"
            ok &= value == theirs

        # Timing: the command end to end (process wall time, JSON only, one thread) and the
        # NumPy map with the same counts, each the best of --repeat.
        xs, ys, zs = (axis(s) for s in args.time)
        n = xs.size * ys.size * zs.size
        # CPU times too (NumPy's: this process, single-threaded here; the command's: the
        # child's user + system time), the steadier measure on a loaded machine.
        child_cpu = lambda: sum(resource.getrusage(resource.RUSAGE_CHILDREN)[:2])
        best_np = best_cmd = cpu_np = cpu_cmd = float("inf")
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            counts = volume_counts(truth, est, xs, ys, zs, KEPT[args.projection], args.image_margin)
            best_np = min(best_np, time.perf_counter() - t0)
            cpu_np = min(cpu_np, time.process_time() - c0)
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), child_cpu()
            subprocess.run(command(args.binary, args, args.time, 1, ["--json", js]), check=True)
            best_cmd = min(best_cmd, time.perf_counter() - t0)
            cpu_cmd = min(cpu_cmd, child_cpu() - c0)
        summary = json.load(open(js))
        out["time_grid_counts_equal"] = all(summary[k] == v for k, v in counts.items())
    report = dict(check_grid=args.check, time_grid=args.time, points=n, repeat=args.repeat,
                  numpy=np.__version__, numpy_seconds=best_np, command_seconds=best_cmd,
                  command_points_per_second=n / best_cmd, numpy_points_per_second=n / best_np,
                  ratio=best_np / best_cmd, numpy_cpu_seconds=cpu_np, command_cpu_seconds=cpu_cmd,
                  cpu_ratio=cpu_np / cpu_cmd if cpu_cmd > 0 else float("inf"),
                  all_match=bool(ok), **out)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for k, v in report.items():
            print(f"{k:<32} {v}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
