"""The map pages (`stability-map ... --html`) in the browser: a planar map with its analytic
circle, a rig volume with hostile camera and file names (three slices and their sliders), a
certified plane, a probability plane from a calibration's covariance, and a 600 x 600 map
decimated for display with the full CSV one click away."""
import os
import re
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from browser import (check, close, hostile_rig, hostile_text_shown, num, open_page, read_csv,
                     run, shoot)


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


def check_pages(ctx):
    """Every map page type (they inline Plotly's cartesian bundle)."""
    binary, src, d, drv, shots = ctx.binary, ctx.src, ctx.d, ctx.drv, ctx.shots
    library_bytes = ctx.library_bytes("cartesian")
    rig = os.path.join(src, "data", "rigs", "paper.json")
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
