#!/usr/bin/env python3
"""The interactive HTML pages the commands write, opened from disk in headless Chromium
(Debian chromium and chromium-driver, driven by python3-selenium).

For each page type: the page loads with no console error, no failed request and no request
beyond its own file; every plot rendered (an SVG with drawn cells or a canvas); the data the
page embeds, read back through the page's JavaScript, and the numbers it plots equal the
command's CSV at sampled points; the mouse hovered over a map cell shows that point's numbers
(coordinates, eigenvalues, reason) in the tooltip; moving a volume's slider with the keyboard
changes the slice, and the new slice is the CSV's; strings from users' files (camera names,
file names) show as text and never run or inject markup. Each page is screenshotted.

  pages_check.py --binary build/bin/vergence --source-dir .
      [--screenshots DIR]    keep one screenshot per page type (docs/images/ holds them)
      [--write-report FILE]  write page sizes and load times into FILE's html-pages block
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

FAILURES = []
MEASURES = []  # (page, bytes, bytes beyond the library, points shown, load ms)
HOSTILE = ['<script>alert(1)</script>', '<img src=x onerror=alert(2)>']
# Rounding of the page's data: six significant digits (map_html.cc).
REL_TOL = 1e-5


def check(ok, what):
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what)
    return ok


def run(binary, args, cwd):
    p = subprocess.run([binary] + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"pages_check: vergence {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def close(a, b, rel=REL_TOL, abs_tol=1e-9):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= max(rel * abs(b), abs_tol)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(s):
    return None if s == "" else float(s)


def browser(user_dir):
    o = webdriver.ChromeOptions()
    o.binary_location = "/usr/bin/chromium"
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
              "--no-first-run", "--disable-background-networking", "--disable-component-update",
              "--disable-sync", "--disable-dev-shm-usage", f"--user-data-dir={user_dir}",
              "--window-size=1400,1100"]:
        o.add_argument(a)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    d = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)
    # Before any script of the page: record what alert/confirm/prompt would have shown.
    d.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": """
        window.__alerts = [];
        for (const f of ['alert', 'confirm', 'prompt'])
          window[f] = (m) => { window.__alerts.push(f + ':' + m); };"""})
    return d


def open_page(d, path, name, library_bytes):
    """Loads the page, waits for it to render, checks the console and the network, the plots
    and the injected markup; returns the page's data."""
    d.get_log("browser")
    d.get_log("performance")
    url = "file://" + os.path.abspath(path)
    d.get(url)
    for _ in range(1200):
        if d.execute_script("return !!(window.vergencePage && window.vergencePage.rendered)"):
            break
        time.sleep(0.05)
    else:
        for entry in d.get_log("browser"):
            print(f"{name}: console: {entry['message']}")
        print(f"FAIL: {name}: the page did not finish rendering in 60 s")
        sys.exit(1)
    load_ms = d.execute_script("return window.vergencePage.rendered_ms")
    for entry in d.get_log("browser"):
        check(entry["level"] not in ("SEVERE", "ERROR"), f"{name}: console: {entry['message']}")
    for entry in d.get_log("performance"):
        m = json.loads(entry["message"])["message"]
        if m["method"] == "Network.loadingFailed":
            check(False, f"{name}: failed request {m['params']}")
        if m["method"] == "Network.requestWillBeSent":
            u = m["params"]["request"]["url"]
            check(u == url or u.startswith("data:"), f"{name}: requested {u}")
    check(d.execute_script("return window.__alerts.length") == 0,
          f"{name}: a script ran: {d.execute_script('return window.__alerts')}")
    check(d.execute_script("return document.querySelectorAll('script').length") == 3,
          f"{name}: a <script> element was injected")
    check(d.execute_script("return document.querySelectorAll('img, iframe, object').length") == 0,
          f"{name}: markup was injected")
    plots = d.find_elements(By.CSS_SELECTOR, ".js-plotly-plot")
    check(len(plots) > 0, f"{name}: no plot")
    for p in plots:
        drawn = d.execute_script(
            "const g = arguments[0]; return g.querySelectorAll('svg.main-svg').length > 0 && "
            "(g.querySelectorAll('.hm image, canvas').length + "
            "g.querySelectorAll('.scatterlayer path, .barlayer path').length) > 0", p)
        check(drawn, f"{name}: plot {p.get_attribute('id')} drew nothing")
    size = os.path.getsize(path)
    data = d.execute_script("return JSON.parse(document.getElementById('vergence-data').textContent)")
    MEASURES.append((name, size, size - library_bytes, data.get("display", {}).get("points"), load_ms))
    return data


def bare_page(d, path, library):
    """The time Chromium takes to load a page holding only the Plotly bundle."""
    with open(path, "w") as f:
        f.write("<!DOCTYPE html><html><head><meta charset=\"utf-8\"></head><body><script>")
        f.write(open(library).read())
        f.write("</script><script>window.vergencePage = {rendered: true, "
                "rendered_ms: performance.now()};</script></body></html>")
    d.get("file://" + path)
    ms = d.execute_script("return window.vergencePage.rendered_ms")
    MEASURES.append(("Plotly alone", os.path.getsize(path), 0, None, ms))


def shoot(d, name, shots):
    """A screenshot of the page as it is (after the hover: the tooltip shows)."""
    if shots:
        d.save_screenshot(os.path.join(shots, name.replace(" ", "_").replace("×", "x") + ".png"))


def grid_row(data, rows, xyz):
    """The CSV row (in the map's order: x fastest, then y, then z) at a grid point, found from
    its coordinates through the grid's axes; None when they are no grid point."""
    ijk = []
    for c, v in zip("xyz", xyz):
        a = data["grid"][c]
        step = (a["max"] - a["min"]) / (a["n"] - 1) if a["n"] > 1 else 1.0
        i = round((v - a["min"]) / step)
        if not 0 <= i < a["n"] or abs(a["min"] + i * step - v) > 1e-6 * max(1.0, abs(v)):
            return None
        ijk.append(i)
    nx, ny = data["grid"]["x"]["n"], data["grid"]["y"]["n"]
    r = rows[(ijk[2] * ny + ijk[1]) * nx + ijk[0]]
    if any(abs(float(r[c]) - v) > 1e-6 * max(1.0, abs(v)) for c, v in zip("xyz", xyz)):
        return None
    return r


def map_point(data, p):
    nx, ny = len(data["display"]["x"]), len(data["display"]["y"])
    return (data["display"]["x"][p % nx], data["display"]["y"][(p // nx) % ny],
            data["display"]["z"][p // (nx * ny)])


def compare_map_data(name, data, rows, samples=400):
    """The embedded data against the CSV at sampled display points."""
    n = data["display"]["points"]
    fields = {f["key"]: f["values"] for f in data["fields"]}
    dim = data["dim"]
    step = max(1, n // samples)
    seen_valid = seen_invalid = 0
    for p in list(range(0, n, step)) + [n - 1]:
        key = map_point(data, p)
        r = grid_row(data, rows, key)
        if not check(r is not None, f"{name}: display point {key} is not a CSV row"):
            return
        valid = r["valid"] == "1"
        seen_valid += valid
        seen_invalid += not valid
        ok = data["valid"][p] == valid and data["stable"][p] == (r["stable"] == "1")
        ok &= data["reasons"][data["reason"][p]] == r["reason"]
        if "visible" in r:
            ok &= data["visible"][p] == (r["visible"] == "1")
        if valid:
            re_ = [float(r[f"eig{k + 1}_re"]) for k in range(dim)]
            im_ = [float(r[f"eig{k + 1}_im"]) for k in range(dim)]
            for k in range(dim):
                ok &= close(data["eig"][p * 2 * dim + 2 * k], re_[k])
                ok &= close(data["eig"][p * 2 * dim + 2 * k + 1], im_[k])
            ok &= close(fields["min_real_eig"][p], min(re_))
        else:
            ok &= fields["min_real_eig"][p] is None
        for col in ("p_stable", "p_disc_stable", "max_root_modulus"):
            if col in r:
                ok &= close(fields[col][p], num(r[col]))
        if "certified" in r:
            ok &= data["certified_labels"][data["certified"][p]] == r["certified"]
        if not check(ok, f"{name}: point {key} differs from the CSV row {r}"):
            return
    check(seen_valid > 0, f"{name}: no valid point sampled")


def plotted_equals_csv(d, name, plot_id, data, rows, field):
    """The heat map's z (what is drawn) at every cell of the current slice against the CSV."""
    tr = d.execute_script("const g = document.getElementById(arguments[0]);"
                          "return {x: g.data[0].x, y: g.data[0].y, z: g.data[0].z};", plot_id)
    plane = plot_id.split("-")[1]
    h, v = "xyz".index(plane[0]), "xyz".index(plane[1])
    w = 3 - h - v
    at = d.execute_script("const s = document.getElementById('slider-' + arguments[0]);"
                          "return s ? Number(s.value) : 0;", "xyz"[w])
    fixed = data["display"]["xyz"[w]][at]
    bad = 0
    for j, yv in enumerate(tr["y"]):
        for i, xv in enumerate(tr["x"]):
            key = [0.0, 0.0, 0.0]
            key[h], key[v], key[w] = xv, yv, fixed
            r = grid_row(data, rows, key)
            if r is None:
                bad += 1
                continue
            want = None
            if field == "min_real_eig":
                want = (min(float(r[f"eig{k + 1}_re"]) for k in range(data["dim"]))
                        if r["valid"] == "1" else None)
            elif field == "certified":
                want = data["certified_labels"].index(r["certified"])
            else:
                want = num(r[field])
            if not close(tr["z"][j][i], want):
                bad += 1
    check(bad == 0, f"{name}: {bad} cells of {plot_id} differ from the CSV")
    return tr["z"]


def hover(d, name, plot_id, data, rows):
    """Moves the mouse over a valid cell near the plot's middle and checks the tooltip."""
    g = d.find_element(By.ID, plot_id)
    info = d.execute_script("""
        const g = arguments[0], L = g._fullLayout, t = g.data[0];
        const nx = t.x.length, ny = t.y.length;
        let best = null;
        for (let dj = 0; dj < ny && !best; ++dj) for (const s of [1, -1]) {
          const j = Math.floor(ny / 2) + s * dj; if (j < 0 || j >= ny) continue;
          for (let i = Math.floor(nx / 3); i < nx; ++i)
            if (t.z[j][i] !== null && /eigenvalues/.test(t.text[j][i])) { best = [i, j]; break; }
          if (best) break;
        }
        const [i, j] = best, r = g.getBoundingClientRect();
        return {i: i, j: j, x: t.x[i], y: t.y[j],
                px: L.xaxis._offset + L.xaxis.d2p(t.x[i]) - r.width / 2,
                py: L.yaxis._offset + L.yaxis.d2p(t.y[j]) - r.height / 2};""", g)
    ActionChains(d).move_to_element_with_offset(g, int(round(info["px"])),
                                                int(round(info["py"]))).perform()
    text = None
    for _ in range(60):
        t = d.execute_script("const h = arguments[0].querySelector('.hoverlayer .hovertext');"
                             "return h ? h.textContent : null;", g)
        if t:
            text = t
            break
        time.sleep(0.05)
    if not check(text is not None, f"{name}: no tooltip on {plot_id}"):
        return
    # The tooltip's coordinates name the CSV row; its eigenvalues must be that row's.
    coords = dict(re.findall(r"([xyz]) = (-?[0-9.e+-]+) m", text))
    if not check(len(coords) == 3, f"{name}: tooltip without coordinates: {text!r}"):
        return
    r = min(rows, key=lambda r: sum((float(r[c]) - float(coords[c])) ** 2 for c in "xyz"))
    for c in "xyz":
        check(close(float(coords[c]), float(r[c]), 1e-5, 1e-9),
              f"{name}: tooltip {c} = {coords[c]} is no grid point")
    h = plot_id.split("-")[1][0]
    step = (data["grid"][h]["max"] - data["grid"][h]["min"]) / (data["grid"][h]["n"] - 1)
    check(abs(float(coords[h]) - info["x"]) < 0.5 * step,
          f"{name}: tooltip is not the hovered cell ({text!r}, cell {h} = {info['x']})")
    eig = re.search(r"eigenvalues of M: ([^a-z]*)", text)
    if not check(eig is not None, f"{name}: tooltip without eigenvalues: {text!r}"):
        return
    shown = [float(v) for v in re.findall(r"(?<![0-9.e])(-?[0-9]+\.?[0-9]*(?:e[+-]?[0-9]+)?)(?!i)",
                                           eig.group(1).split("i")[0].split(",")[0])]
    real_parts = sorted(float(r[f"eig{k + 1}_re"]) for k in range(data["dim"]))
    check(any(close(shown[0], v, 1e-4) for v in real_parts),
          f"{name}: tooltip eigenvalue {shown[0]} not in the CSV's {real_parts} ({text!r})")
    check(("reason: " + r["reason"]) in text, f"{name}: tooltip reason differs: {text!r}")
    ActionChains(d).move_by_offset(0, 0).perform()
    return text


def move_slider(d, name, axis, data, rows):
    plot = {"z": "plot-xy", "y": "plot-xz", "x": "plot-yz"}[axis]
    before = d.execute_script("return JSON.stringify(document.getElementById(arguments[0]).data[0].z)",
                              plot)
    s = d.find_element(By.ID, "slider-" + axis)
    v0 = int(s.get_attribute("value"))
    s.click()
    s.send_keys(Keys.ARROW_RIGHT * 3)
    for _ in range(200):
        after = d.execute_script(
            "return JSON.stringify(document.getElementById(arguments[0]).data[0].z)", plot)
        if after != before:
            break
        time.sleep(0.05)
    v1 = int(s.get_attribute("value"))
    check(v1 != v0, f"{name}: slider {axis} did not move")
    check(after != before, f"{name}: slider {axis} moved but the slice stayed the same")
    plotted_equals_csv(d, name, plot, data, rows, data["primary"])


def hostile_text_shown(d, name):
    """Each hostile camera name appears verbatim as text in some plot."""
    texts = d.execute_script(
        "return Array.from(document.querySelectorAll('svg text')).map((t) => t.textContent)")
    for h in HOSTILE:
        check(any(h in t for t in texts), f"{name}: camera name {h!r} not shown as text")


def write_report(path, load):
    lines = ["<!-- html-pages:begin -->",
             "Generated by `tests/html/pages_check.py --write-report` (headless Chromium "
             f"{chromium_version()}, {os.cpu_count()} cores, load average "
             f"{load[0]:.1f} before and {load[1]:.1f} after the run): the size of each page, the "
             "part beyond the inlined Plotly bundle, the map points it embeds, and the time from "
             "navigation to the last plot drawn (the page's `performance.now()` when every "
             "`Plotly.react` has resolved). The row \"Plotly alone\" is a page with the bundle "
             "and nothing else: the part of each time that is Chromium parsing and starting "
             "the library.", "",
             "| page | size (MB) | beyond Plotly (MB) | points shown | load and render (ms) |",
             "|---|---:|---:|---:|---:|"]
    for name, size, beyond, pts, ms in MEASURES:
        lines.append(f"| {name} | {size / 1e6:.2f} | {max(beyond, 0) / 1e6:.2f} | "
                     f"{pts if pts is not None else '–'} | {ms:.0f} |")
    lines.append("<!-- html-pages:end -->")
    text = open(path).read()
    block = "\n".join(lines)
    if "<!-- html-pages:begin -->" in text:
        text = re.sub(r"<!-- html-pages:begin -->.*?<!-- html-pages:end -->", lambda m: block,
                      text, flags=re.S)
    else:
        text = text.rstrip("\n") + "\n\n## Interactive pages (a 600 × 600 map page at most 5 MB " \
               "beyond the inlined library; every page drawn within 3 s)\n\n" + block + "\n"
    open(path, "w").write(text)


def chromium_version():
    p = subprocess.run(["/usr/bin/chromium", "--version"], capture_output=True, text=True)
    m = re.search(r"[0-9]+\.[0-9.]+", p.stdout)
    return m.group(0) if m else "unknown"


def hostile_rig(src, d):
    rig = json.load(open(os.path.join(src, "data", "rigs", "paper.json")))
    for cam, name in zip(rig["cameras"], HOSTILE):
        cam["name"] = name
    path = os.path.join(d, "<img src=x onerror=alert(3)>.json")
    json.dump(rig, open(path, "w"))
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--screenshots")
    ap.add_argument("--write-report")
    a = ap.parse_args()
    src = os.path.abspath(a.source_dir)
    binary = os.path.abspath(a.binary)
    shots = os.path.abspath(a.screenshots) if a.screenshots else None
    if shots:
        os.makedirs(shots, exist_ok=True)
    library = os.path.join(src, "src", "vergence", "report", "plotly", "node_modules",
                           "plotly.js-cartesian-dist-min", "plotly-cartesian.min.js")
    library_bytes = os.path.getsize(library)
    rig = os.path.join(src, "data", "rigs", "paper.json")
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as d:
        drv = browser(os.path.join(d, "chromium-profile"))
        try:
            bare_page(drv, d + "/bare.html", library)
            # A planar map with its analytic circle.
            run(binary, ["stability-map", "planar", "--baseline", "2", "--theta", "15,-15",
                         "--x=-3:3:121", "--z", "0.05:6:120", "--csv", "q.csv", "--html",
                         "q.html", "-q"], d)
            rows = read_csv(d + "/q.csv")
            data = open_page(drv, d + "/q.html", "planar map", library_bytes)
            check(not data["display"]["decimated"], "planar map: decimated at 14 520 points")
            check(data["display"]["points"] == len(rows), "planar map: not every point embedded")
            compare_map_data("planar map", data, rows, samples=len(rows))
            plotted_equals_csv(drv, "planar map", "plot-xz", data, rows, "min_real_eig")
            check(drv.execute_script("return document.getElementById('plot-xz').data.some("
                                     "(t) => /analytic/.test(t.name))"),
                  "planar map: no analytic bound drawn")
            hover(drv, "planar map", "plot-xz", data, rows)
            shoot(drv, "planar map", shots)

            # A rig volume, hostile camera and file names, sampled model: three slices.
            hr = hostile_rig(src, d)
            run(binary, ["stability-map", "rig", "--estimate", hr, "--perturb", "1.yaw=10,2.roll=15",
                         "--volume", "--x=-0.5:0.5:31", "--y=-0.4:0.4:25", "--z=-0.4:0.4:25",
                         "--model", "sampled", "--gain", "2", "--csv", "<svg onload=alert(4)>.csv",
                         "--html", "v.html", "-q"], d)
            rows = read_csv(d + "/<svg onload=alert(4)>.csv")
            data = open_page(drv, d + "/v.html", "rig volume", library_bytes)
            check(data["primary"] == "max_root_modulus", "rig volume: not coloured by |root|")
            compare_map_data("rig volume", data, rows)
            for plot in ("plot-xy", "plot-xz", "plot-yz"):
                plotted_equals_csv(drv, "rig volume", plot, data, rows, "max_root_modulus")
            hover(drv, "rig volume", "plot-xz", data, rows)
            for axis in "zyx":
                move_slider(drv, "rig volume", axis, data, rows)
            hostile_text_shown(drv, "rig volume")
            hover(drv, "rig volume", "plot-xy", data, rows)
            shoot(drv, "rig volume", shots)

            # A certified plane.
            run(binary, ["stability-map", "rig", "--estimate", rig, "--perturb", "inward=8",
                         "--plane", "xy", "--at", "0", "--x=-0.6:1.2:73", "--y=-0.5:0.5:41",
                         "--certify", "--csv", "c.csv", "--html", "c.html", "-q"], d)
            rows = read_csv(d + "/c.csv")
            data = open_page(drv, d + "/c.html", "certified map", library_bytes)
            check(data["primary"] == "certified", "certified map: not coloured by the label")
            compare_map_data("certified map", data, rows)
            plotted_equals_csv(drv, "certified map", "plot-xy", data, rows, "certified")
            hover(drv, "certified map", "plot-xy", data, rows)
            shoot(drv, "certified map", shots)
            ticks = drv.execute_script(
                "return Array.from(document.querySelectorAll('.colorbar .cbaxis text, "
                ".colorbar text')).map((t) => t.textContent)")
            for label in ("undecided", "proved_stable", "proved_unstable"):
                check(label in ticks, f"certified map: label {label} missing from the scale")

            # A probability plane from a calibration's covariance.
            run(binary, ["simulate-log", "--true",
                         os.path.join(src, "data/calibration/paper_true.json"), "--samples",
                         "60", "--seed", "3", "-o", "log.csv", "--nominal-out", "nominal.json"], d)
            run(binary, ["calibrate", "--log", "log.csv", "--init", "nominal.json", "-o",
                         "cal.json"], d)
            run(binary, ["stability-map", "rig", "--estimate", "cal.json", "--covariance",
                         "cal.json", "--samples", "40", "--plane", "xy", "--at", "0",
                         "--x=-0.6:1.2:61", "--y=-0.5:0.5:41", "--csv", "p.csv", "--html",
                         "p.html", "-q"], d)
            rows = read_csv(d + "/p.csv")
            data = open_page(drv, d + "/p.html", "probability map", library_bytes)
            check(data["primary"] == "p_stable", "probability map: not coloured by P(stable)")
            compare_map_data("probability map", data, rows)
            plotted_equals_csv(drv, "probability map", "plot-xy", data, rows, "p_stable")
            check(drv.execute_script("const c = document.getElementById('plot-xy').data[0];"
                                     "return c.zmin === 0 && c.zmax === 1"),
                  "probability map: scale is not 0..1")
            hover(drv, "probability map", "plot-xy", data, rows)
            shoot(drv, "probability map", shots)

            # 600 x 600: decimated, with the full CSV one click away.
            run(binary, ["stability-map", "planar", "--baseline", "2", "--theta", "15,-15",
                         "--x=-3:3:600", "--z", "0.05:6:600", "--html", "big.html", "-q"], d)
            rows = read_csv(d + "/big.csv")
            check(len(rows) == 360000, "600 x 600: the CSV beside the page is not the full map")
            data = open_page(drv, d + "/big.html", "600 x 600 map", library_bytes)
            check(data["display"]["decimated"], "600 x 600: not decimated")
            check(os.path.getsize(d + "/big.html") - library_bytes <= 5e6,
                  "600 x 600: page over 5 MB beyond the library")
            note = drv.find_element(By.ID, "decimation-note").text
            check("360,000" in note and "every" in note, f"600 x 600: note says {note!r}")
            href = drv.find_element(By.ID, "full-csv").get_attribute("href")
            check(href == "file://" + d + "/big.csv", f"600 x 600: link {href}")
            compare_map_data("600 x 600 map", data, rows)
            hover(drv, "600 x 600 map", "plot-xz", data, rows)
            shoot(drv, "600 x 600 map", shots)
        finally:
            drv.quit()
    for name, size, beyond, pts, ms in MEASURES:
        print(f"{name}: {size / 1e6:.2f} MB ({beyond / 1e6:.2f} MB beyond Plotly), "
              f"{pts} points, drawn in {ms:.0f} ms")
    if a.write_report and not FAILURES:
        write_report(a.write_report, (load_before, os.getloadavg()[0]))
    if FAILURES:
        print(f"{len(FAILURES)} failure(s)")
        return 1
    print("every page loaded, rendered and agreed with the command's CSV")
    return 0


if __name__ == "__main__":
    sys.exit(main())
