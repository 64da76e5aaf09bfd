"""The calibration pages (`calibrate --report FILE.html`, `--html FILE`) in the browser: the real
recording (data/real: three cameras, a marker's four corners on a Franka arm) with hostile camera
and file names; a rendered board on the tool (`--board`); the same board's images without robot
poses (`--no-robot`); and a simulated log large enough that the arrows are decimated with the
residuals CSV one click away.

The references are the command's other outputs and OpenCV: every residual the page embeds is
the calibrated rig (the --output JSON) projecting the logged point through cv2.projectPoints,
minus the observed pixel; the held-out errors, σ, bootstrap spreads, observability and flagged
poses are the JSON report's (written by the same run, --report cal.json beside --html); the
held-out error of every pose and the histograms are the residuals CSV's."""
import json
import math
import os
import re
import shutil
import time

import cv2
import numpy as np
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

from browser import HOSTILE, check, close, hover_at, num, open_page, read_csv, run, shoot

# The page rounds residuals to 6 significant digits and pixels to 9; OpenCV's projection of
# the written rig (9+ digits) agrees with the calibration's to far below this.
RESIDUAL_TOL_PX = 2e-5


def quat_rot(qw, qx, qy, qz):
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def read_log(path):
    """The poses of a vergence.motions/1 log: per row, position and rotation (tool in W)."""
    rows = [r for r in open(path).read().splitlines() if r and not r.startswith("#")]
    head = rows[0].split(",")
    out = []
    for r in rows[1:]:
        v = dict(zip(head, r.split(",")))
        out.append((np.array([float(v[c]) for c in "xyz"]),
                    quat_rot(*[float(v[c]) for c in ("qw", "qx", "qy", "qz")])))
    return out


def project(cam, points):
    """OpenCV's projection of points in W through a vergence.rig/1 camera."""
    R = np.array(cam["R"], float)
    c = np.array(cam["c"], float)
    rvec, _ = cv2.Rodrigues(R)
    uv, _ = cv2.projectPoints(np.array(points, float).reshape(-1, 1, 3), rvec, -R @ c,
                              np.array(cam["K"], float), np.array(cam.get("distortion", []), float))
    return uv.reshape(-1, 2)


def tracked_points(rig, board, log, rows):
    """Each CSV row's point in W from the written rig: the tool point(s) or the board on the tool
    at the logged pose."""
    out = []
    for r in rows:
        x, Rt = log[int(r["pose"]) - 1]
        j = int(r["point"])
        if board is not None:
            bt = rig["board_in_tool"]
            p = np.array(bt["R"]) @ np.array(board["points"][j]["xyz"]) + np.array(bt["t"])
        else:
            p = np.array(rig["tool_points"][j] if "tool_points" in rig else rig["tool_point"])
        out.append(x + Rt @ p)
    return out


def compare_residuals(name, data, rows, rig=None, board=None, log=None):
    """The embedded observations against the residuals CSV (every field) and, with the rig,
    against OpenCV's projection of the logged points."""
    O = data["observations"]
    by_key = {(int(r["pose"]), int(r["cam"]), int(r["point"])): r for r in rows}
    check(len(by_key) == len(rows), f"{name}: duplicate (pose, cam, point) rows in the CSV")
    bad = 0
    for k in range(O["shown"]):
        r = by_key.get((O["pose"][k], O["cam"][k], O["point"][k]))
        if r is None or not (close(O["u"][k], float(r["u"]), 1e-9) and
                             close(O["v"][k], float(r["v"]), 1e-9) and
                             close(O["du"][k], float(r["du"]), 1e-5, 1e-9) and
                             close(O["dv"][k], float(r["dv"]), 1e-5, 1e-9) and
                             O["inlier"][k] == int(r["inlier"])):
            bad += 1
    check(bad == 0, f"{name}: {bad} of {O['shown']} embedded observations differ from the CSV")
    if not O["decimated"]:
        check(O["shown"] == len(rows), f"{name}: {O['shown']} shown of {len(rows)} observations")
    if rig is None:
        return
    worst = 0.0
    cams = rig["cameras"]
    for c in range(len(cams)):
        sel = [r for r in rows if int(r["cam"]) == c]
        if not sel:
            continue
        uv = project(cams[c], tracked_points(rig, board, log, sel))
        for r, p in zip(sel, uv):
            worst = max(worst, abs(p[0] - float(r["u"]) - float(r["du"])),
                        abs(p[1] - float(r["v"]) - float(r["dv"])))
    check(worst < RESIDUAL_TOL_PX,
          f"{name}: residuals differ from OpenCV's projection of the written rig by {worst:.3g} px")


def compare_histograms(name, data, rows):
    """Each camera's histogram against the CSV's inlier components binned on the page's edges
    (a component within rounding of an edge may fall either side)."""
    for c, cam in enumerate(data["cameras"]):
        H = cam["histogram"]
        counts = {"du": [0] * H["bins"], "dv": [0] * H["bins"]}
        edge_cases = 0
        for r in rows:
            if int(r["cam"]) != c or r["inlier"] != "1":
                continue
            for a in ("du", "dv"):
                t = (float(r[a]) - H["start"]) / H["width"]
                if abs(t - round(t)) < 1e-6:
                    edge_cases += 1
                b = math.floor(t)
                if 0 <= b < H["bins"]:
                    counts[a][b] += 1
        diff = sum(abs(x - y) for a in ("du", "dv") for x, y in zip(counts[a], H[a]))
        check(diff <= edge_cases, f"{name}: camera {c} histogram differs from the CSV by {diff}")
        check(H["inliers"] == sum(1 for r in rows if int(r["cam"]) == c and r["inlier"] == "1"),
              f"{name}: camera {c} histogram inliers differ from the CSV")


def compare_quality(name, data, report, rows):
    """Held-out errors, σ, bootstrap spread and observability against the JSON report; every
    pose's held-out error against the residuals CSV."""
    q = report["quality"]
    H = data["held_out"]
    for pc, rc in zip(H["cameras"], q["held_out"]["cameras"]):
        for k in ("training_rms_px", "held_out_rms_px", "threshold_px"):
            check(close(pc[k], rc[k]), f"{name}: held-out {k} {pc[k]} != report {rc[k]}")
    check([(f["pose"], H["cameras"][f["camera"]]["name"]) for f in H["flagged"]] ==
          [(f["pose"], f["camera"]) for f in q["held_out"]["flagged"]],
          f"{name}: flagged poses differ from the report")
    bad = 0
    for r in rows:
        want = num(r["held_out_px"])
        got = data["poses"]["cameras"][int(r["cam"])]["held_out_px"][int(r["pose"]) - 1]
        bad += not close(got, want)
    check(bad == 0, f"{name}: {bad} rows' held-out error differ from the page's poses")
    params = q["bootstrap"]["parameters"]
    check(len(params) == len(data["parameters"]) and len(params) > 0,
          f"{name}: {len(data['parameters'])} parameters on the page, {len(params)} in the report")
    for p, r in zip(data["parameters"], params):
        check(p["name"] == r["name"] and p["unit"] == r["unit"] and close(p["sigma"], r["sigma"])
              and close(p["spread"], r["spread"]) and close(p["ratio"], r["ratio"]),
              f"{name}: parameter {p} differs from the report's {r}")
    ob, rob = data["observability"], q["observability"]
    check(ob["grade"] == rob["grade"] and close(ob["condition_number"], rob["condition_number"]),
          f"{name}: observability differs from the report")
    check([w["description"] for w in ob["weakest"]] == [w["description"] for w in rob["weakest"]],
          f"{name}: weakest directions differ from the report")
    for c, rc in zip(data["cameras"], report["cameras"]):
        check(close(c["rms_px"], rc["rms_px"]), f"{name}: camera RMS differs from the report")


def compare_rig(name, data, rig):
    for c, rc in zip(data["cameras"], rig["cameras"]):
        check(c["name"] == rc["name"], f"{name}: camera name {c['name']!r} != {rc['name']!r}")
        check(all(close(a, b, 1e-8, 1e-9) for a, b in zip(c["centre"], rc["c"])),
              f"{name}: camera {c['name']!r} centre differs from the written rig")


def hover_residual(d, name, data, rows, camera=0):
    """Hovers the inlier marker of camera `camera` farthest from every other marker; the
    tooltip's pose, point and residual must be the CSV row's."""
    g = d.find_element(By.ID, f"residuals-{camera}")
    d.execute_script("arguments[0].scrollIntoView({block: 'center'});", g)
    time.sleep(0.2)
    info = d.execute_script("""
        const g = arguments[0], L = g._fullLayout;
        const t = g.data.find((t) => t.name === 'inliers');
        const all = [];
        for (const s of g.data)
          if (s.mode === 'markers') s.x.forEach((x, i) => all.push([x, s.y[i]]));
        let best = 0, bd = -1;
        t.x.forEach((x, i) => {
          let m = Infinity;
          for (const [u, v] of all) {
            const e = Math.hypot(u - x, v - t.y[i]);
            if (e > 0 && e < m) m = e;
          }
          if (m > bd) { bd = m; best = i; }
        });
        const r = g.getBoundingClientRect();
        return {k: t.customdata[best],
                px: L.xaxis._offset + L.xaxis.l2p(t.x[best]) - r.width / 2,
                py: L.yaxis._offset + L.yaxis.l2p(t.y[best]) - r.height / 2};""", g)
    text = hover_at(d, g, info["px"], info["py"])
    if not check(text is not None, f"{name}: no tooltip on the residual field"):
        return
    m = re.search(r"pose (\d+), camera (.*), point (\d+)observed \((-?[0-9.e+-]+), "
                  r"(-?[0-9.e+-]+)\) pxresidual du (-?[0-9.e+-]+), dv (-?[0-9.e+-]+) px, "
                  r"\|r\| ([0-9.e+-]+) px", text)
    if not check(m is not None, f"{name}: tooltip not understood: {text!r}"):
        return
    check(m.group(2) == data["cameras"][camera]["name"],
          f"{name}: tooltip camera {m.group(2)!r} is not {data['cameras'][camera]['name']!r}")
    key = (m.group(1), str(camera), m.group(3))
    r = next((r for r in rows if (r["pose"], r["cam"], r["point"]) == key), None)
    if not check(r is not None, f"{name}: tooltip names no observation: {text!r}"):
        return
    k = info["k"]
    O = data["observations"]
    check((O["pose"][k], O["point"][k]) == (int(key[0]), int(key[2])),
          f"{name}: the tooltip is not the hovered observation ({text!r})")
    for got, col, tol in ((m.group(4), "u", 1e-6), (m.group(5), "v", 1e-6),
                          (m.group(6), "du", 1e-4), (m.group(7), "dv", 1e-4),
                          (m.group(8), "residual_px", 1e-4)):
        check(close(float(got), float(r[col]), tol, 1e-6),
              f"{name}: tooltip {col} {got} != CSV {r[col]} ({text!r})")
    ActionChains(d).move_by_offset(0, 0).perform()


def table_column(d, col):
    return d.execute_script(
        "return Array.from(document.querySelectorAll('#pose-table tbody tr')).map((tr) => "
        "[Number(tr.dataset.pose), tr.children[arguments[0]].textContent]);", col)


def sort_table(d, name, data, rows):
    """Sorts the pose table by the first camera's held-out error, both ways, and by pose; the
    order must be the CSV's."""
    per_pose = {}
    for r in rows:
        if r["cam"] == "0" and r["held_out_px"] != "":
            per_pose[int(r["pose"])] = float(r["held_out_px"])
    button = d.find_element(By.CSS_SELECTOR, "#pose-table button[data-key='cam0']")
    button.click()
    shown = table_column(d, 2)
    want = sorted(per_pose, key=lambda p: (-per_pose[p], p))
    check([p for p, _ in shown[:len(want)]] == want,
          f"{name}: sorted by camera 0 (largest first) {[p for p, _ in shown]}, CSV order {want}")
    check(all(t == "–" for _, t in shown[len(want):]),
          f"{name}: poses without a held-out error in camera 0 are not last")
    for (p, t) in shown[:len(want)]:
        check(close(float(t), per_pose[p], 5e-4), f"{name}: pose {p} shows {t}, CSV {per_pose[p]}")
    button.click()
    shown = table_column(d, 2)
    want = sorted(per_pose, key=lambda p: (per_pose[p], p))
    check([p for p, _ in shown[:len(want)]] == want, f"{name}: smallest-first order differs")
    d.find_element(By.CSS_SELECTOR, "#pose-table button[data-key='pose']").click()
    shown = table_column(d, 0)
    poses = [p for p, _ in shown]
    seen = {int(r["pose"]) for r in rows}
    check(poses == sorted(poses, reverse=True) and len(poses) == len(seen),
          f"{name}: sorted by pose {poses}")
    # Back to the default: the camera each pose hurts most first.
    d.find_element(By.CSS_SELECTOR, "#pose-table button[data-key='ratio']").click()


def change_arrow_scale(d, name, data):
    """Scale ×1: the arrows end at observed + residual."""
    Select(d.find_element(By.ID, "arrow-scale")).select_by_value("1")
    time.sleep(0.3)
    ends = d.execute_script("""
        const g = document.getElementById('residuals-0'), out = [];
        for (const t of g.data) if (t.mode === 'lines')
          for (let i = 0; i + 1 < t.x.length; i += 3)
            out.push([t.x[i], t.y[i], t.x[i + 1], t.y[i + 1]]);
        return out;""")
    O = data["observations"]
    want = {(round(O["u"][k], 6), round(O["v"][k], 6)):
            (O["u"][k] + O["du"][k], O["v"][k] + O["dv"][k])
            for k in range(O["shown"]) if O["cam"][k] == 0}
    bad = sum(1 for x0, y0, x1, y1 in ends
              if not (close(x1, want[(round(x0, 6), round(y0, 6))][0], 1e-9, 1e-6) and
                      close(y1, want[(round(x0, 6), round(y0, 6))][1], 1e-9, 1e-6)))
    check(len(ends) == len(want) and bad == 0,
          f"{name}: {bad} arrows of {len(ends)} do not end at observed + residual at scale 1")
    Select(d.find_element(By.ID, "arrow-scale")).select_by_index(0)


def change_ellipsoid_scale(d, name, data):
    """A ten times larger scale spreads the ellipsoid ten times as far from the centre."""
    def spread():
        return d.execute_script("""
            const g = document.getElementById('scene-3d');
            const m = g.data.find((t) => t.type === 'mesh3d');
            return m ? Math.max(...m.x) - Math.min(...m.x) : null;""")
    s = Select(d.find_element(By.ID, "ellipsoid-scale"))
    s.select_by_value("10")
    time.sleep(0.5)
    a = spread()
    s.select_by_value("100")
    time.sleep(0.5)
    b = spread()
    check(a is not None and b is not None and close(b, 10 * a, 1e-6),
          f"{name}: ellipsoid spread {a} at ×10, {b} at ×100")


def embedded_data(path):
    """The JSON a page embeds, read from the file (script#vergence-data)."""
    m = re.search(r'<script type="application/json" id="vergence-data">(.*?)</script>',
                  open(path).read(), re.S)
    return json.loads(m.group(1))


def hostile_init(src, d):
    rig = json.load(open(os.path.join(src, "data", "real", "intrinsics.json")))
    names = HOSTILE + ['cam "2" & <b>bold</b>']
    for cam, n in zip(rig["cameras"], names):
        cam["name"] = n
    path = os.path.join(d, "<img src=x onerror=alert(5)>.json")
    json.dump(rig, open(path, "w"))
    return path, names


def hostile_shown(d, name, names):
    texts = d.execute_script(
        "return Array.from(document.querySelectorAll('svg text')).map((t) => t.textContent)")
    cells = d.execute_script(
        "return Array.from(document.querySelectorAll('#pose-table th, #summary td'))"
        ".map((t) => t.textContent)")
    for h in names:
        check(any(h in t for t in texts), f"{name}: camera name {h!r} not shown as plot text")
        check(any(h in t for t in cells), f"{name}: camera name {h!r} not shown in the tables")
    check(d.execute_script("return document.querySelectorAll('b').length") ==
          d.execute_script("return document.querySelectorAll('#warnings > b, #weakest b').length"),
          f"{name}: a <b> element was injected")


def real_recording(ctx):
    binary, src, d, drv = ctx.binary, ctx.src, ctx.d, ctx.drv
    init, names = hostile_init(src, d)
    log = os.path.join(d, "<img src=x onerror=alert(6)>.csv")
    shutil.copy(os.path.join(src, "data", "real", "motions.csv"), log)
    run(binary, ["calibrate", "--log", log, "--init", init, "--points",
                 os.path.join(src, "data", "real", "observations.csv"), "-o", "real_rig.json",
                 "--report", "real.json", "--html", "real.html", "--residuals", "real_res.csv",
                 "-q"], d)
    name = "calibration page (real recording)"
    data = open_page(drv, d + "/real.html", name, ctx.library_bytes("full"))
    rows = read_csv(d + "/real_res.csv")
    rig = json.load(open(d + "/real_rig.json"))
    report = json.load(open(d + "/real.json"))
    check(data["format"] == "vergence.calibration-page/1", f"{name}: format {data['format']}")
    compare_residuals(name, data, rows, rig, None, read_log(log))
    compare_histograms(name, data, rows)
    compare_quality(name, data, report, rows)
    compare_rig(name, data, rig)
    check(len(data["scene"]["tool_positions"]) == 20, f"{name}: tool positions not the 20 poses")
    hostile_shown(drv, name, names)
    sort_table(drv, name, data, rows)
    change_arrow_scale(drv, name, data)
    change_ellipsoid_scale(drv, name, data)
    # --report FILE.html alone writes the same page.
    run(binary, ["calibrate", "--log", log, "--init", init, "--points",
                 os.path.join(src, "data", "real", "observations.csv"), "-o", "real_rig2.json",
                 "--report", "real2.html", "-q"], d)
    again = embedded_data(d + "/real2.html")
    check(again["poses"] == data["poses"] and again["cameras"] == data["cameras"] and
          all(again["observations"][k] == data["observations"][k]
              for k in ("cam", "pose", "point", "inlier", "u", "v", "du", "dv")),
          f"{name}: --report FILE.html and --html differ")
    drv.get("file://" + d + "/real.html")
    for _ in range(400):
        if drv.execute_script("return !!(window.vergencePage && window.vergencePage.rendered)"):
            break
        time.sleep(0.05)
    hover_residual(drv, name, data, rows)
    shoot(drv, "calibration page", ctx.shots)


def board_recordings(ctx):
    """A board on the tool (--board) and the same images without robot poses (--no-robot)."""
    binary, src, d, drv = ctx.binary, ctx.src, ctx.d, ctx.drv
    rig = json.load(open(os.path.join(src, "data", "rigs", "paper.json")))
    for cam in rig["cameras"]:
        cam["image_size"] = [1280, 720]
        cam["K"] = [[1400, 0, 640], [0, 1400, 360], [0, 0, 1]]
    json.dump(rig, open(d + "/rig1280.json", "w"))
    run(binary, ["board", "--type", "checkerboard", "--size", "8x6", "--square", "0.03",
                 "-o", "board.json", "-q"], d)
    # The rendered recording is an import folder (simulate-log --board -o DIR).
    run(binary, ["simulate-log", "--true", "rig1280.json", "--board", "board.json",
                 "--samples", "12", "--box", "x=-0.08:0.08,y=-0.12:0.12,z=-0.08:0.08",
                 "--max-tilt", "35", "--tool-offset", "0.01,-0.02,0.06", "--seed", "11",
                 "-o", "bcell"], d)
    run(binary, ["track-markers", "--board", "board.json", "--recording", "bcell", "--points",
                 "bpts.csv", "-o", "blog.csv", "--quiet"], d)
    intr = json.load(open(d + "/rig1280.json"))
    for cam in intr["cameras"]:
        for k in ("R", "c", "position", "orientation"):
            cam.pop(k, None)
    json.dump(intr, open(d + "/intr1280.json", "w"))
    board = json.load(open(d + "/board.json"))
    name = "calibration page (board on the tool)"
    run(binary, ["calibrate", "--log", "blog.csv", "--board", "board.json", "--points", "bpts.csv",
                 "--init", "rig1280.json", "-o", "brig.json", "--report", "brep.json",
                 "--html", "board.html", "--residuals", "bres.csv", "--bootstrap", "40", "-q"], d)
    data = open_page(drv, d + "/board.html", name, ctx.library_bytes("full"))
    rows = read_csv(d + "/bres.csv")
    brig = json.load(open(d + "/brig.json"))
    compare_residuals(name, data, rows, brig, board, read_log(d + "/blog.csv"))
    compare_histograms(name, data, rows)
    compare_quality(name, data, json.load(open(d + "/brep.json")), rows)
    compare_rig(name, data, brig)
    check(data["scene"]["board"] and len(data["scene"]["points"]["x"]) > 100,
          f"{name}: the board's points are not in the 3D view")
    shoot(drv, "calibration page, board", ctx.shots)

    name = "calibration page (board without robot poses)"
    run(binary, ["calibrate", "--no-robot", "--board", "board.json", "--points", "bpts.csv",
                 "--init", "intr1280.json", "-o", "nrig.json", "--report", "norobot.html",
                 "--residuals", "nres.csv", "-q"], d)
    data = open_page(drv, d + "/norobot.html", name, ctx.library_bytes("full"))
    rows = read_csv(d + "/nres.csv")
    compare_residuals(name, data, rows)
    compare_histograms(name, data, rows)
    compare_rig(name, data, json.load(open(d + "/nrig.json")))
    check(not data["robot"] and data["held_out"] is None and data["observability"] is None,
          f"{name}: a quality analysis without robot poses")
    check(data["scene"]["tool_positions"] == [], f"{name}: tool positions without a robot")
    # Each image's RMS in the table is the CSV's inliers of that image.
    per = {}
    for r in rows:
        if r["cam"] == "0" and r["inlier"] == "1":
            per.setdefault(int(r["pose"]), []).append(float(r["residual_px"]) ** 2)
    fit = data["poses"]["cameras"][0]["fit_rms_px"]
    check(all(close(fit[p - 1], math.sqrt(sum(v) / len(v))) for p, v in per.items()),
          f"{name}: per-image RMS differs from the CSV")
    nrig = json.load(open(d + "/nrig.json"))
    check(close(data["cameras"][1]["centre"][0], nrig["cameras"][1]["c"][0], 1e-8),
          f"{name}: the second camera's centre differs from the rig")
    shoot(drv, "calibration page, no robot", ctx.shots)


def decimated(ctx):
    """More observations than the page draws: every outlier, every s-th inlier, the note and
    the residuals CSV beside the page."""
    binary, src, d, drv = ctx.binary, ctx.src, ctx.d, ctx.drv
    run(binary, ["simulate-log", "--true", os.path.join(src, "data", "rigs", "paper.json"),
                 "--samples", "24000", "--outliers", "0.01:10:30", "--seed", "5", "-o",
                 "big.csv"], d)
    run(binary, ["calibrate", "--log", "big.csv", "--init",
                 os.path.join(src, "data", "calibration", "paper_nominal.json"), "-o",
                 "big_rig.json", "--report", "big.html", "--holdout", "none", "--bootstrap", "0",
                 "-q"], d)
    name = "calibration page (decimated)"
    data = open_page(drv, d + "/big.html", name, ctx.library_bytes("full"))
    O = data["observations"]
    check(O["decimated"] and O["shown"] <= 40000 and O["csv"] == "big_residuals.csv",
          f"{name}: decimation {O['decimated']}, {O['shown']} shown, csv {O['csv']!r}")
    rows = read_csv(d + "/big_residuals.csv")
    outliers = sum(1 for r in rows if r["inlier"] == "0")
    check(sum(1 for i in O["inlier"] if not i) == outliers, f"{name}: not every outlier drawn")
    compare_residuals(name, data, rows)
    compare_histograms(name, data, rows)
    href = drv.execute_script("const a = document.getElementById('residuals-csv');"
                              "return a ? a.getAttribute('href') : null;")
    check(href == "./big_residuals.csv", f"{name}: link to the residuals CSV {href!r}")
    check(drv.find_element(By.ID, "decimation-note").is_displayed(), f"{name}: no decimation note")


def check_pages(ctx):
    real_recording(ctx)
    board_recordings(ctx)
    decimated(ctx)
