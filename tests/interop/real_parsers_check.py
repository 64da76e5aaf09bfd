#!/usr/bin/env python3
"""Rig files checked against the real parsers and an independent composition, not only
against vergence's own reader:

- OpenCV: vergence's opencv files (YAML, XML, JSON) read by cv2.FileStorage, matrices equal;
  files written by cv2.FileStorage (one camera in the cameraMatrix/distCoeffs/rvec/tvec
  spelling; cv2.stereoCalibrate's M1 D1 M2 D2 R T on synthetic views) read by vergence.
- ROS: vergence's camera_info read by camera_calibration_parsers (Python readCalibration and
  the C++ library); the C++ writer's files read by vergence.
- Conventions: a rig exported as tf lines and as easy_handeye2 .calib files, composed by hand
  with NumPy (world point -> optical frame; the body frame through REP 103's fixed rotation)
  and projected with cv2.projectPoints using the K and D the ROS parser read, lands on the
  pixels vergence's own projection gives, to 1e-9 px.

  real_parsers_check.py --binary build/bin/vergence --source-dir . --python-dir build/python
                        [--ros-tool build/bin/ros_camera_info_tool]
Exit 1 on any difference.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np
import yaml

FAILURES = []


def check(ok, what):
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what)


def run(binary, *args):
    p = subprocess.run([binary, *args], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"vergence {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def quat_to_R(x, y, z, w):
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rpy_to_R(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def load_rig(path):
    with open(path) as f:
        return {c["name"]: c for c in json.load(f)["cameras"]}


def check_opencv(binary, rig_path, tmp):
    rig = load_rig(rig_path)
    for ext in ("yaml", "xml", "json"):
        out = os.path.join(tmp, "rig." + ext)
        run(binary, "convert", rig_path, out, "--to", "opencv", "-q")
        fs = cv2.FileStorage(out, cv2.FILE_STORAGE_READ)
        check(fs.isOpened(), f"cv2.FileStorage opens {out}")
        cams = fs.getNode("cameras")
        check(cams.isSeq() and cams.size() == len(rig), f"{ext}: cameras sequence of {len(rig)}")
        for i in range(cams.size()):
            node = cams.at(i)
            name = node.getNode("name").string()
            ref = rig[name]
            K = node.getNode("camera_matrix").mat()
            D = node.getNode("distortion_coefficients").mat().ravel()
            R = node.getNode("R").mat()
            T = node.getNode("T").mat().ravel()
            check(np.array_equal(K, np.array(ref["K"])), f"{ext} {name}: K as OpenCV reads it")
            check(np.array_equal(D, np.array(ref["distortion"])), f"{ext} {name}: D")
            check(np.array_equal(R, np.array(ref["R"])), f"{ext} {name}: R")
            t = -np.array(ref["R"]) @ np.array(ref["c"])
            check(np.abs(T - t).max() < 1e-15, f"{ext} {name}: T = -R c")
            check(int(node.getNode("image_width").real()) == ref["image_size"][0], f"{ext}: width")
        fs.release()
    # One camera, flat, as calibrateCamera users write it (cameraMatrix, distCoeffs, rvec, tvec).
    K = np.array([[612.5, 0.0, 318.25], [0.0, 611.75, 243.5], [0.0, 0.0, 1.0]])
    D = np.array([[0.11, -0.23, 0.001, -0.002, 0.05]])
    rvec = np.array([[0.2], [-0.1], [0.3]])
    tvec = np.array([[0.1], [-0.2], [1.5]])
    for ext, flag in (("xml", cv2.FILE_STORAGE_FORMAT_XML), ("json", cv2.FILE_STORAGE_FORMAT_JSON)):
        path = os.path.join(tmp, "single." + ext)
        fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE | flag)
        fs.write("camera_name", "wrist")
        fs.write("image_width", 640)
        fs.write("image_height", 480)
        fs.write("cameraMatrix", K)
        fs.write("distCoeffs", D)
        fs.write("rvec", rvec)
        fs.write("tvec", tvec)
        fs.release()
        out = os.path.join(tmp, "single_" + ext + ".json")
        run(binary, "convert", path, out, "-q")
        cam = load_rig(out)["wrist"]
        R, _ = cv2.Rodrigues(rvec)
        check(np.array_equal(np.array(cam["K"]), K), f"cv2-written {ext}: K")
        check(np.abs(np.array(cam["distortion"]) - D.ravel()).max() == 0, f"cv2-written {ext}: D")
        check(np.abs(np.array(cam["R"]) - R).max() < 1e-12, f"cv2-written {ext}: R of rvec")
        check(np.abs(np.array(cam["c"]) - (-R.T @ tvec.ravel())).max() < 1e-12,
              f"cv2-written {ext}: c = -Rᵀ tvec")
    # cv2.stereoCalibrate on synthetic views of a chessboard, saved as its users save it.
    K1 = np.array([[800.0, 0, 320], [0, 800.0, 240], [0, 0, 1]])
    K2 = np.array([[810.0, 0, 316], [0, 805.0, 244], [0, 0, 1]])
    D1 = np.array([[-0.1, 0.02, 0, 0, 0]])
    D2 = np.array([[-0.05, 0.01, 0, 0, 0]])
    R12, _ = cv2.Rodrigues(np.array([[0.0], [-0.3], [0.01]]))
    T12 = np.array([[-0.3], [0.002], [0.05]])
    board = np.array([[x * 0.03, y * 0.03, 0.0] for y in range(6) for x in range(9)], np.float32)
    rng = np.random.default_rng(3)
    obj, p1, p2 = [], [], []
    for _ in range(12):
        rv = rng.normal(0, 0.25, (3, 1))
        tv = np.array([[-0.12 + rng.normal(0, 0.03)], [-0.08 + rng.normal(0, 0.03)], [0.8 + rng.normal(0, 0.1)]])
        a, _ = cv2.projectPoints(board, rv, tv, K1, D1)
        Rb, _ = cv2.Rodrigues(rv)
        rv2, _ = cv2.Rodrigues(R12 @ Rb)
        b, _ = cv2.projectPoints(board, rv2, R12 @ tv + T12, K2, D2)
        obj.append(board)
        p1.append(a.astype(np.float32))
        p2.append(b.astype(np.float32))
    rms, M1, d1, M2, d2, R, T, _, _ = cv2.stereoCalibrate(
        obj, p1, p2, K1, D1, K2, D2, (640, 480), flags=cv2.CALIB_FIX_INTRINSIC)
    check(rms < 1e-3 and np.abs(T - T12).max() < 1e-3, f"stereoCalibrate recovers R, T (rms {rms})")
    path = os.path.join(tmp, "stereo.yml")
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    for k, v in (("M1", M1), ("D1", d1), ("M2", M2), ("D2", d2), ("R", R), ("T", T)):
        fs.write(k, v)
    fs.release()
    out = os.path.join(tmp, "stereo.json")
    run(binary, "convert", path, out, "-q")
    cams = list(load_rig(out).values())
    check(len(cams) == 2, "stereoCalibrate file: two cameras")
    check(np.abs(np.array(cams[0]["R"]) - np.eye(3)).max() == 0 and
          np.abs(np.array(cams[0]["c"])).max() == 0, "stereoCalibrate: camera 1 at the origin")
    check(np.abs(np.array(cams[1]["R"]) - R).max() < 1e-12, "stereoCalibrate: R of camera 2")
    check(np.abs(np.array(cams[1]["c"]) - (-R.T @ T.ravel())).max() < 1e-12,
          "stereoCalibrate: c2 = -Rᵀ T")
    check(np.array_equal(np.array(cams[1]["K"]), M2), "stereoCalibrate: M2")


def check_ros(binary, rig_path, tmp, ros_tool):
    import camera_calibration_parsers as ccp
    rig = load_rig(rig_path)
    pattern = os.path.join(tmp, "ros-{camera}.yaml")
    run(binary, "convert", rig_path, pattern, "--to", "ros", "-q")
    for name, ref in rig.items():
        path = pattern.replace("{camera}", name)
        got_name, info = ccp.readCalibration(path)
        check(got_name == name, f"ROS reads camera_name {name}")
        check(np.array_equal(np.array(info.K).reshape(3, 3), np.array(ref["K"])), f"ROS K of {name}")
        check(np.array_equal(np.array(info.D), np.array(ref["distortion"])), f"ROS D of {name}")
        check((info.width, info.height) == tuple(ref["image_size"]), f"ROS image size of {name}")
        check(info.distortion_model == "plumb_bob", f"ROS distortion model of {name}")
        if ros_tool:
            written = os.path.join(tmp, f"ros-written-{name}.yaml")
            p = subprocess.run([ros_tool, path, written], capture_output=True, text=True)
            check(p.returncode == 0, f"the C++ ROS parser reads and writes {path}: {p.stderr}")
            fields = p.stdout.split()
            check(fields[0] == name and [int(fields[1]), int(fields[2])] == ref["image_size"],
                  f"C++ ROS parser: name and size of {name}")
            check(np.array_equal(np.array([float(v) for v in fields[3:12]]).reshape(3, 3),
                                 np.array(ref["K"])), f"C++ ROS parser: K of {name}")
            back = os.path.join(tmp, f"ros-back-{name}.json")
            run(binary, "convert", written, back, "-q")
            cam = load_rig(back)[name]
            check(np.abs(np.array(cam["K"]) - np.array(ref["K"])).max() < 1e-12 and
                  np.abs(np.array(cam["distortion"]) - np.array(ref["distortion"])).max() < 1e-12,
                  f"vergence reads the file ROS wrote for {name}")
    return {name: ccp.readCalibration(pattern.replace("{camera}", name))[1] for name in rig}


def check_conventions(binary, rig_path, tmp, python_dir, ros_infos):
    sys.path.insert(0, python_dir)
    import vergence
    rig = vergence.Rig.load(rig_path)
    rng = np.random.default_rng(1)
    points = rng.uniform([-0.15, -0.15, -0.15], [0.15, 0.15, 0.15], (50, 3))
    body_from_optical = rpy_to_R(-np.pi / 2, 0, -np.pi / 2)  # REP 103 camera_link -> optical

    def compare(name, R_base_frame, t_base_frame, frame_is_body, what):
        R_base_opt = R_base_frame @ body_from_optical if frame_is_body else R_base_frame
        info = ros_infos[name]
        K = np.array(info.K).reshape(3, 3)
        D = np.array(info.D)
        p_opt = (points - t_base_frame) @ R_base_opt  # rows: R_base_optᵀ (X - t)
        uv, _ = cv2.projectPoints(p_opt.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
        cam = next(c for c in rig.cameras if c.name == name)
        ours = np.array([cam.project(p) for p in points])
        err = np.abs(uv.reshape(-1, 2) - ours).max()
        check(err < 1e-9, f"{what} {name}: hand composition vs vergence {err:.3g} px")

    for frame in ("optical", "body"):
        tf = os.path.join(tmp, f"rig-{frame}.tf")
        run(binary, "convert", rig_path, tf, "--to", "tf", "--out-camera-frame", frame, "-q")
        for line in open(tf):
            if not line.startswith("ros2 run"):
                continue
            w = line.split()
            v = {w[i]: w[i + 1] for i in range(4, len(w) - 1, 2)}
            child = v["--child-frame-id"]
            name = child[: -len("_optical_frame")] if frame == "optical" else child[: -len("_link")]
            R = quat_to_R(*(float(v[k]) for k in ("--qx", "--qy", "--qz", "--qw")))
            t = np.array([float(v[k]) for k in ("--x", "--y", "--z")])
            compare(name, R, t, frame == "body", f"tf ({frame} frame)")
        calib = os.path.join(tmp, f"he-{frame}-{{camera}}.calib")
        run(binary, "convert", rig_path, calib, "--out-camera-frame", frame, "-q")
        for c in rig.cameras:
            doc = yaml.safe_load(open(calib.replace("{camera}", c.name)))
            tr, q = doc["transform"]["translation"], doc["transform"]["rotation"]
            check(doc["parameters"]["calibration_type"] == "eye_on_base", "calib: eye_on_base")
            compare(c.name, quat_to_R(q["x"], q["y"], q["z"], q["w"]),
                    np.array([tr["x"], tr["y"], tr["z"]]), frame == "body",
                    f"easy_handeye2 ({frame} frame)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--python-dir", required=True)
    ap.add_argument("--ros-tool", default="")
    a = ap.parse_args()
    rig_path = os.path.join(a.source_dir, "data", "rigs", "paper.json")
    with tempfile.TemporaryDirectory() as tmp:
        check_opencv(a.binary, rig_path, tmp)
        infos = check_ros(a.binary, rig_path, tmp, a.ros_tool)
        check_conventions(a.binary, rig_path, tmp, a.python_dir, infos)
    if FAILURES:
        print(f"{len(FAILURES)} checks failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
