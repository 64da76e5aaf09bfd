"""The validation, margin and calibration-plan pages in the browser (`validate --html`,
`margin --html`, `plan-calibration --html`), each from a rig with hostile camera and file names.

Validation: the points, their predictions, near-boundary flags and outcomes against the
command's CSV; the confusion matrices the page tallies against its JSON; the map drawn under
them against `stability-map rig` on the same grid (both predictions); a point's tooltip (its
runs' outcomes and final errors) and its runs' paths against `servo` started where the run
started; the filter and the prediction selector.
Margin: the worst perturbation, its margin and unstable fraction against the JSON; every region
point's margin against the eigenvalues `stability-map rig --perturb WORST` writes (continuous:
min Re 1/λ(M)); the worst-perturbed cameras against the documented perturbation (R' = Rot(a)ᵀ R,
c' = c + v R row) applied here; the tooltips and the magnification.
Plan: the poses against plan.csv, the σ per parameter and the views per camera against the JSON,
the σ bars' tooltips, a pose's tooltip in the 3D view."""
import json
import math
import os
import re
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

from browser import (HOSTILE, check, close, hostile_rig, hostile_text_shown, open_page, read_csv,
                     run, shoot)

RIG_FILE = "<img src=x onerror=alert(3)>.json"  # hostile_rig's file name


def move_away(d):
    ActionChains(d).move_to_element(d.find_element(By.TAG_NAME, "header")).perform()


def into_view(d, g):
    """Scrolls the plot into the window, its bottom at the window's (the page above it shows)."""
    d.execute_script("arguments[0].scrollIntoView({block: 'end'})", g)


def tooltip_at(d, plot_id, x, y, xaxis="xaxis", yaxis="yaxis", linear=False, leave=False):
    """Moves the mouse over data point (x, y) of a 2D plot; the tooltip's text (None: none).
    With leave, the mouse stays there (the tooltip shows in a screenshot)."""
    g = d.find_element(By.ID, plot_id)
    into_view(d, g)
    off = d.execute_script("""
        const g = arguments[0], L = g._fullLayout, r = g.getBoundingClientRect();
        const xa = L[arguments[3]], ya = L[arguments[4]];
        const px = arguments[5] ? xa.l2p(arguments[1]) : xa.d2p(arguments[1]);
        const py = arguments[5] ? ya.l2p(arguments[2]) : ya.d2p(arguments[2]);
        return [xa._offset + px - r.width / 2, ya._offset + py - r.height / 2];""",
                           g, x, y, xaxis, yaxis, linear)
    ActionChains(d).move_to_element_with_offset(g, int(round(off[0])), int(round(off[1]))).perform()
    text = None
    for _ in range(60):
        text = d.execute_script("const h = arguments[0].querySelector('.hoverlayer .hovertext');"
                                "return h ? h.textContent : null;", g)
        if text:
            break
        time.sleep(0.05)
    if not leave:
        move_away(d)
    return text


def numbers(text):
    return [float(v) for v in re.findall(r"-?[0-9]+(?:\.[0-9]*)?(?:e[+-]?[0-9]+)?", text)]


def page_title_is(d, name, *parts):
    h1 = d.execute_script("return document.querySelector('header h1').textContent")
    for p in parts:
        check(p in h1, f"{name}: the title {h1!r} does not show {p!r} as text")


# ----- validate --------------------------------------------------------------------------------

OBS = ["converged", "oscillating", "diverged", "undecided"]


def agrees(stable, observed):
    return observed == "converged" if stable else observed in ("oscillating", "diverged")


def check_validate(ctx):
    binary, src, d, drv, shots = ctx.binary, ctx.src, ctx.d, ctx.drv, ctx.shots
    name = "validation page"
    hr = hostile_rig(src, d)
    grid = ["--plane", "xy", "--at", "0", "--x=-0.6:1.2:61", "--y=-0.5:0.5:41"]
    loop = ["--gain", "2", "--period", "0.05", "--delay", "1"]
    common = ["--estimate", hr, "--perturb", "inward=8", *grid, *loop]
    run(binary, ["validate", *common, "--samples", "60", "--offsets", "2", "--duration", "8",
                 "--csv", "val.csv", "--json", "val.json", "--html", "val.html", "-q"], d)
    run(binary, ["stability-map", "rig", *common, "--model", "sampled", "--csv", "val_map.csv",
                 "-q"], d)
    rows = read_csv(d + "/val.csv")
    summary = json.load(open(d + "/val.json"))
    map_rows = read_csv(d + "/val_map.csv")
    data = open_page(drv, d + "/val.html", name, ctx.library_bytes("cartesian"))
    page_title_is(drv, name, RIG_FILE)
    P = data["points"]
    n = len(P["x"])
    check(n == len(rows), f"{name}: {n} points, the CSV {len(rows)}")
    # The points against the CSV (the same order: sorted by grid index).
    for i, r in enumerate(rows[:n]):
        ok = all(close(P[c][i], float(r[c]), 1e-9, 1e-9) for c in "xyz")
        ok &= P["continuous_stable"][i] == int(r["continuous_stable"])
        ok &= P["sampled_stable"][i] == int(r["sampled_stable"])
        ok &= P["near_continuous"][i] == int(r["near_continuous_boundary"])
        ok &= P["near_sampled"][i] == int(r["near_sampled_boundary"])
        ok &= data["observed_labels"][P["observed"][i]] == r["observed"]
        # A point's outcome is the worst of its runs'.
        rank = {"converged": 0, "undecided": 1, "oscillating": 2, "diverged": 3}
        worst = max((data["observed_labels"][run_["observed"]] for run_ in P["runs"][i]),
                    key=lambda o: rank[o])
        ok &= worst == r["observed"] and len(P["runs"][i]) == 2
        if not check(ok, f"{name}: point {i} differs from the CSV row {r}"):
            break
    # The confusion matrices the page tallied, and the ones it shows, against the JSON.
    conf = drv.execute_script("return window.vergencePage.confusion")
    for model in ("continuous", "sampled"):
        for subset, key in (("all", "all"), ("away", "away_from_boundary")):
            want = summary[model][key]
            got = conf[model + "_" + subset]
            for p, pred in enumerate(("predicted_stable", "predicted_unstable")):
                check([want["counts"][pred][o] for o in OBS] == got["counts"][p],
                      f"{name}: {model} {subset} {pred}: {got['counts'][p]} vs the JSON's "
                      f"{want['counts'][pred]}")
            check(got["agreeing"] == want["agreeing"] and got["total"] == want["points"],
                  f"{name}: {model} {subset}: agreement {got} vs {want}")
            cells = drv.execute_script(
                "return Array.from(document.querySelectorAll('#confusion-' + arguments[0] + "
                "' td')).map((t) => Number(t.textContent))", model + "-" + subset)
            flat = [want["counts"][p][o] for p in ("predicted_stable", "predicted_unstable")
                    for o in OBS]
            check(cells == flat, f"{name}: table {model}-{subset} shows {cells}, JSON {flat}")
    seen = set(data["observed_labels"][o] for o in P["observed"])
    check(len(seen) >= 2, f"{name}: the scenario has one outcome only ({seen})")

    # The map under the points: both predictions against stability-map on the same grid.
    M = data["map"]
    check(M is not None and not M["decimated"], f"{name}: no map, or decimated at 61 x 41")
    by_xy = {(round(float(r["x"]), 9), round(float(r["y"]), 9)): r for r in map_rows}
    bad = 0
    for j, yv in enumerate(M["y"]):
        for k, xv in enumerate(M["x"]):
            r = by_xy.get((round(xv, 9), round(yv, 9)))
            c = j * len(M["x"]) + k
            if r is None:
                bad += 1
                continue
            want_c = int(r["stable"]) if r["valid"] == "1" else None
            want_s = int(r["disc_stable"]) if r["valid"] == "1" else None
            bad += M["continuous"][c] != want_c or M["sampled"][c] != want_s
    check(bad == 0, f"{name}: {bad} map cells differ from stability-map's CSV")
    drawn = drv.execute_script("return document.getElementById('plot-map').data[0].z")
    check(drawn[5][7] == M[data["primary"]][5 * len(M["x"]) + 7],
          f"{name}: the heat map does not draw the {data['primary']} prediction")

    # Hover a point: its runs' numbers in the tooltip; the runs against `servo`.
    i = next((k for k in range(n) if P["observed"][k] == 0), 0)
    h, v = drv.execute_script("return window.vergencePage.axes")
    xyz = [P["x"][i], P["y"][i], P["z"][i]]
    text = tooltip_at(drv, "plot-map", xyz[h], xyz[v])
    if check(text is not None and "run 1:" in text, f"{name}: no point tooltip ({text!r})"):
        pt = re.search(r"point \(([^)]*)\) m", text)
        shown = [float(s) for s in pt.group(1).split(",")]
        check(all(close(a, b, 1e-5, 1e-7) for a, b in zip(shown, xyz)),
              f"{name}: the tooltip is of another point: {text!r}")
        check(("observed: " + rows[i]["observed"]) in text, f"{name}: tooltip outcome: {text!r}")
        finals = [float(m) for m in re.findall(r"final error (-?[0-9.e+-]+) mm", text)]
        check(len(finals) == 2, f"{name}: tooltip without the runs' final errors: {text!r}")
        S = summary
        for k, run_ in enumerate(P["runs"][i][:len(finals)]):
            start = ",".join(repr(s) for s in run_["start"])
            goal = ",".join(repr(s) for s in xyz)
            run(binary, ["servo", "--estimate", hr, "--perturb", "inward=8", "--start", start,
                         "--goal", goal, "--rate", repr(1 / S["period"]), "--latency",
                         repr((S["delay"] + S["delay_fraction"]) * S["period"]), "--gain",
                         repr(S["gain"]), "--robot", "ideal", "--duration",
                         repr(S["duration_s"]), "--tolerance", repr(S["offset_m"] / 20),
                         "--json", f"servo{k}.json", "--csv", f"servo{k}.csv", "-q"], d)
            sj = json.load(open(f"{d}/servo{k}.json"))
            want_mm = 1e3 * sj["final_position_error_m"]
            check(close(finals[k], want_mm, 2e-3, 1e-9),
                  f"{name}: run {k + 1} final error {finals[k]} mm, servo's {want_mm} mm")
            traj = read_csv(f"{d}/servo{k}.csv")
            by_t = {round(float(r["t"]), 6): r for r in traj}
            worst = 0.0
            for t, e in zip(run_["t"], run_["e"]):
                r = by_t.get(round(t, 6))
                if not check(r is not None, f"{name}: run {k + 1} time {t} is no servo frame"):
                    break
                want = [float(r[c]) - g for c, g in zip(("x", "y", "z"), xyz)]
                worst = max(worst, max(abs(a - b) for a, b in zip(e, want)))
            check(worst <= 1e-8 + 1e-5 * S["offset_m"],
                  f"{name}: run {k + 1}'s path differs from servo's by {worst} m")
    # Clicking draws that point's runs.
    drv.execute_script("window.vergencePage.selectPoint(arguments[0])", i)
    time.sleep(0.3)
    ys = drv.execute_script("return document.getElementById('plot-distance').data"
                            ".slice(0, 2).map((t) => t.y)")
    want = [[1e3 * math.sqrt(sum(c * c for c in e)) for e in r_["e"]] for r_ in P["runs"][i]]
    check(all(len(a) == len(b) and all(close(p, q, 1e-9, 1e-12) for p, q in zip(a, b))
              for a, b in zip(ys, want)), f"{name}: the distance plot is not point {i}'s runs")

    # The filter: disagreeing points of the shown prediction, counted from the CSV.
    model = data["primary"]
    disagreeing = sum(not agrees(r[model + "_stable"] == "1", r["observed"]) for r in rows)
    Select(drv.find_element(By.ID, "filter")).select_by_value("disagree")
    time.sleep(0.3)
    shown = drv.execute_script("return document.getElementById('plot-map').data"
                               ".filter((t) => t.customdata).reduce((a, t) => a + t.x.length, 0)")
    check(shown == disagreeing, f"{name}: the filter shows {shown} points, the CSV has "
          f"{disagreeing} disagreeing with the {model} prediction")
    Select(drv.find_element(By.ID, "filter")).select_by_value("all")
    other = "continuous" if model == "sampled" else "sampled"
    Select(drv.find_element(By.ID, "model")).select_by_value(other)
    time.sleep(0.3)
    z = drv.execute_script("return document.getElementById('plot-map').data[0].z")
    flat = [c for row in z for c in row]
    check(flat == M[other], f"{name}: the selector did not draw the {other} prediction")
    Select(drv.find_element(By.ID, "model")).select_by_value(model)
    time.sleep(0.3)
    hostile_text_shown(drv, name)
    tooltip_at(drv, "plot-map", xyz[h], xyz[v], leave=True)  # the tooltip in the screenshot
    shoot(drv, name, shots)


# ----- margin ----------------------------------------------------------------------------------

def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == 1:
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [list(r) for r in zip(*a)]


def perturbed_rig(rig, perturbation):
    """docs/formats.md's table: yaw/pitch/roll turn R' = Rot(a)ᵀ R about the camera's own y, x,
    z axis; x, y, z move c along R's rows; applied in order."""
    cams = [{"R": [list(r) for r in c["R"]], "c": list(c["c"])} for c in rig["cameras"]]
    names = [c["name"] for c in rig["cameras"]]
    for p in perturbation:
        cam_name, kind = p["parameter"].rsplit(".", 1)
        c = cams[names.index(cam_name)]
        if kind in ("yaw", "pitch", "roll"):
            axis = {"yaw": 1, "pitch": 0, "roll": 2}[kind]
            c["R"] = matmul(transpose(rot(axis, math.radians(p["value"]))), c["R"])
        elif kind in ("x", "y", "z"):
            row = c["R"]["xyz".index(kind)]
            c["c"] = [ci + p["value"] * ri for ci, ri in zip(c["c"], row)]
        else:
            raise ValueError(kind)
    return cams


def check_margin(ctx):
    binary, src, d, drv, shots = ctx.binary, ctx.src, ctx.d, ctx.drv, ctx.shots
    name = "margin page"
    hr = hostile_rig(src, d)
    rig = json.load(open(hr))
    axes = ["0:0.6:4", "-0.3:0.3:4", "-0.2:0.2:3"]
    region = "box:" + ",".join(f"{c}={a}" for c, a in zip("xyz", axes))
    run(binary, ["margin", "--estimate", hr, "--region", region, "--family", "rot=1,trans=0.01",
                 "--evaluations", "120", "--local-evaluations", "40", "--json", "margin.json",
                 "--html", "margin.html", "-q"], d)
    j = json.load(open(d + "/margin.json"))
    data = open_page(drv, d + "/margin.html", name, ctx.library_bytes("cartesian"))
    page_title_is(drv, name, RIG_FILE, "rot=1,trans=0.01")
    W = data["worst"]
    if not check(W is not None, f"{name}: no worst perturbation on the page"):
        return
    check(len(W["parameters"]) == len(j["worst_perturbation"]) == 12,
          f"{name}: {len(W['parameters'])} parameters, the JSON {len(j['worst_perturbation'])}")
    for a, b in zip(W["parameters"], j["worst_perturbation"]):
        check(a["parameter"] == b["parameter"] and close(a["value"], b["value"], 1e-5, 1e-12)
              and a["unit"] == b["unit"], f"{name}: parameter {a} vs the JSON's {b}")
    check(close(W["radius"], j["worst_radius"]), f"{name}: radius {W['radius']} vs {j['worst_radius']}")
    check(close(W["margin"], j["worst_margin"], 1e-5, 1e-9),
          f"{name}: worst margin {W['margin']} vs the JSON's {j['worst_margin']}")
    check(close(W["unstable"] / len(data["region"]["points"]), j["worst_unstable_fraction"]),
          f"{name}: unstable {W['unstable']} vs fraction {j['worst_unstable_fraction']}")
    check(close(data["nominal_margin"], j["nominal_margin"], 1e-5),
          f"{name}: nominal margin {data['nominal_margin']} vs {j['nominal_margin']}")
    check(W["unstable"] > 0, f"{name}: the worst perturbation leaves every point stable")

    # Every point's margin against stability-map's eigenvalues under the worst perturbation
    # (camera numbers instead of the hostile names: a name with '=' or ',' cannot be in a spec).
    names = [c["name"] for c in rig["cameras"]]
    spec = ",".join(str(names.index(p["parameter"].rsplit(".", 1)[0]) + 1) + "." +
                    p["parameter"].rsplit(".", 1)[1] + "=" + repr(p["value"])
                    for p in j["worst_perturbation"])
    for label, perturb, key in (("worst", spec, "worst"), ("nominal", "inward=0", "nominal")):
        run(binary, ["stability-map", "rig", "--estimate", hr, "--perturb", perturb, "--volume",
                     *[f"--{c}={a}" for c, a in zip("xyz", axes)], "--csv", f"mm_{label}.csv",
                     "-q"], d)
        rows = read_csv(f"{d}/mm_{label}.csv")
        by = {tuple(round(float(r[c]), 9) for c in "xyz"): r for r in rows}
        bad = []
        for p, m in zip(data["region"]["points"], data["region"][key]):
            r = by.get(tuple(round(x, 9) for x in p))
            if r is None:
                bad.append((p, "no map point"))
                continue
            if r["valid"] != "1":
                want = -1.0
            else:
                want = min(float(r[f"eig{k}_re"]) / (float(r[f"eig{k}_re"]) ** 2 +
                                                    float(r[f"eig{k}_im"]) ** 2) for k in (1, 2, 3))
            if not close(m, want, 1e-4, 1e-6):
                bad.append((p, m, want))
        check(not bad, f"{name}: {len(bad)} {label} margins differ from stability-map's "
              f"min Re 1/λ: {bad[:3]}")

    # The worst-perturbed cameras against the documented perturbation applied here.
    want = perturbed_rig(rig, j["worst_perturbation"])
    for c, w in zip(data["cameras"]["worst"], want):
        check(all(close(a, b, 1e-8, 1e-9) for a, b in zip(c["centre"], w["c"])),
              f"{name}: camera {c['name']!r} centre {c['centre']} vs {w['c']}")
        check(all(close(a, b, 1e-7, 1e-8) for a, b in zip(c["axis"], w["R"][2])),
              f"{name}: camera {c['name']!r} axis {c['axis']} vs {w['R'][2]}")
    # The magnified drawing: nominal + k (perturbed - nominal).
    k = 100
    Select(drv.find_element(By.ID, "magnify")).select_by_value(str(k))
    time.sleep(0.3)
    drawn = drv.execute_script(
        "return document.getElementById('plot-top').data.filter((t) => t.hovertext && "
        "/^worst/.test(t.hovertext[0])).map((t) => [t.x[0], t.y[0]])")
    nom = data["cameras"]["nominal"]
    for dr, c, n0 in zip(drawn, data["cameras"]["worst"], nom):
        exp = [n0["centre"][a] + k * (c["centre"][a] - n0["centre"][a]) for a in (0, 1)]
        check(close(dr[0], exp[0], 1e-9, 1e-12) and close(dr[1], exp[1], 1e-9, 1e-12),
              f"{name}: magnified centre {dr} vs {exp}")
    check(len(drawn) == 2, f"{name}: {len(drawn)} worst-perturbed cameras drawn")

    # Hover the lowest-margin point in the side view, and a bar of the perturbation.
    R = data["region"]
    i = min(range(len(R["worst"])), key=lambda q: R["worst"][q])
    text = tooltip_at(drv, "plot-side", R["points"][i][0], R["points"][i][2])
    if check(text is not None and "worst-case margin" in text, f"{name}: point tooltip {text!r}"):
        got = float(re.search(r"worst-case margin (-?[0-9.e+-]+)", text).group(1))
        pt = [float(s) for s in re.search(r"point \(([^)]*)\)", text).group(1).split(",")]
        # Points may share a side-view position: the tooltip's point must have its own margin.
        q = min(range(len(R["points"])), key=lambda q: sum((a - b) ** 2 for a, b in
                                                            zip(R["points"][q], pt)))
        check(close(got, R["worst"][q], 1e-4, 1e-6), f"{name}: tooltip {got} vs {R['worst'][q]}")
        check(abs(pt[0] - R["points"][i][0]) < 1e-6 and abs(pt[2] - R["points"][i][2]) < 1e-6,
              f"{name}: the tooltip {text!r} is not the hovered point")
    # A bar of the perturbation: the largest, in its unit's chart (one chart per unit).
    b = max(range(len(W["parameters"])), key=lambda q: abs(W["parameters"][q]["value"]))
    units = list(dict.fromkeys(p["unit"] for p in W["parameters"]))
    same = [p for p in W["parameters"] if p["unit"] == W["parameters"][b]["unit"]]
    text = tooltip_at(drv, f"plot-perturbation-{units.index(W['parameters'][b]['unit'])}",
                      W["parameters"][b]["value"] / 2, same.index(W["parameters"][b]),
                      linear=True)
    if check(text is not None, f"{name}: no tooltip on the perturbation's bar {b}"):
        p = j["worst_perturbation"][b]
        check(text.startswith(p["parameter"] + ":"), f"{name}: bar tooltip {text!r} vs {p}")
        got = numbers(text.split(":", 1)[1])[0]
        check(close(got, p["value"], 1e-5, 1e-12), f"{name}: bar tooltip {got} vs {p['value']}")
    hostile_text_shown(drv, name)
    Select(drv.find_element(By.ID, "magnify")).select_by_value(str(data["magnify"]))
    time.sleep(0.3)
    tooltip_at(drv, "plot-top", R["points"][i][0], R["points"][i][1], leave=True)
    shoot(drv, name, shots)


# ----- plan-calibration ------------------------------------------------------------------------

def check_plan(ctx):
    binary, src, d, drv, shots = ctx.binary, ctx.src, ctx.d, ctx.drv, ctx.shots
    name = "calibration plan page"
    hr = hostile_rig(src, d)
    run(binary, ["plan-calibration", "--estimate", hr, "--box",
                 "x=-0.2:0.3,y=-0.2:0.2,z=-0.15:0.15", "--poses", "14", "--candidates-count",
                 "1500", "--no-refine", "-o", "plan.csv", "--json", "plan.json", "--html",
                 "plan.html"], d)
    rows = read_csv_comments(d + "/plan.csv")
    j = json.load(open(d + "/plan.json"))
    data = open_page(drv, d + "/plan.html", name, ctx.library_bytes("full"))
    page_title_is(drv, name, RIG_FILE)
    P = data["poses"]
    check(len(P["x"]) == len(rows) == j["poses"] == 14,
          f"{name}: {len(P['x'])} poses, plan.csv {len(rows)}, the JSON {j['poses']}")
    for i, r in enumerate(rows):
        ok = all(close(P[c][i], float(r[c]), 1e-8, 1e-9) for c in "xyz")
        ok &= P["candidate"][i] == j["plan"][i]["candidate"]
        if not check(ok, f"{name}: pose {i + 1} differs from plan.csv {r}"):
            break
    for k, views in enumerate(j["views_per_camera"]):
        check(sum(s[k] for s in P["seen"]) == views,
              f"{name}: camera {k + 1} sees {sum(s[k] for s in P['seen'])} poses, JSON {views}")
    for a, b in zip(data["parameters"], j["parameters"]):
        check(a["name"] == b["name"] and a["unit"] == b["unit"] and
              close(a["sigma"], b["sigma"], 1e-5, 1e-12), f"{name}: σ {a} vs the JSON's {b}")
        check(a["baseline_sigma"] is not None and a["baseline_sigma"] > 0,
              f"{name}: no baseline σ for {a['name']}")
    check(len(data["parameters"]) == len(j["parameters"]) == 12, f"{name}: parameter count")
    check(data["candidates"]["total"] == j["candidates"], f"{name}: candidate count")
    # The σ bars' tooltips (a centre parameter of the second camera, the planned bar).
    ps = [p for p in data["parameters"] if p["unit"] == "mm"]
    k = len(ps) - 1
    text = tooltip_at(drv, "plot-sigma-mm", k - 0.2, ps[k]["sigma"] / 2, linear=True)
    if check(text is not None and "planned σ" in text, f"{name}: σ bar tooltip {text!r}"):
        want = next(p for p in j["parameters"] if p["name"] == ps[k]["name"])
        check(text.startswith(want["name"] + ":"), f"{name}: tooltip {text!r} vs {want['name']}")
        got = float(re.search(r"planned σ (-?[0-9.e+-]+) mm", text).group(1))
        check(close(got, want["sigma"], 1e-3), f"{name}: tooltip σ {got} vs {want['sigma']}")
        ratio = float(re.search(r"plan / baseline (-?[0-9.e+-]+)", text).group(1))
        check(close(ratio, ps[k]["sigma"] / ps[k]["baseline_sigma"], 2e-3),
              f"{name}: tooltip ratio {ratio}")
    # A pose's tooltip in the 3D view: the mouse at the pose's projection through the scene's
    # camera.
    i = 3
    text = hover3d(drv, "plot-poses", [P["x"][i], P["y"][i], P["z"][i]])
    if check(text is not None and "pose" in text, f"{name}: no 3D tooltip ({text!r})"):
        m = re.search(r"pose ([0-9]+) of [0-9]+: \(([^)]*)\) m", text)
        q = int(m.group(1)) - 1
        shown = [float(s) for s in m.group(2).split(",")]
        check(all(close(a, float(rows[q][c]), 1e-5, 1e-7) for a, c in zip(shown, "xyz")),
              f"{name}: 3D tooltip {text!r} vs plan.csv row {q + 1}")
        cams = [c["name"] for c in data["cameras"]]
        check(("seen by " + ", ".join(c for c, s in zip(cams, P["seen"][q]) if s)) in text,
              f"{name}: 3D tooltip cameras: {text!r}")
    hostile_text_shown3d(drv, name)
    hover3d(drv, "plot-poses", [P["x"][i], P["y"][i], P["z"][i]], leave=True)
    shoot(drv, name, shots)


def read_csv_comments(path):
    import csv
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def hover3d(d, plot_id, p, leave=False):
    """Moves the mouse to where the scene's camera projects point p; the tooltip's text."""
    g = d.find_element(By.ID, plot_id)
    into_view(d, g)
    off = d.execute_script("""
        const g = arguments[0], p = arguments[1];
        const s = g._fullLayout.scene._scene, c = s.glplot.cameraParams, k = s.dataScale;
        const v = [p[0] * k[0], p[1] * k[1], p[2] * k[2], 1];
        const mul = (m, x) => [0, 1, 2, 3].map((r) => m[r] * x[0] + m[4 + r] * x[1] +
                                               m[8 + r] * x[2] + m[12 + r] * x[3]);
        const q = mul(c.projection, mul(c.view, mul(c.model, v)));
        const canvas = s.glplot.canvas.getBoundingClientRect(), r = g.getBoundingClientRect();
        const vp = s.glplot.viewport || [0, 0, canvas.width, canvas.height];
        const fl = g._fullLayout, dom = fl.scene.domain;
        const x0 = fl._size.l + dom.x[0] * fl._size.w, w = (dom.x[1] - dom.x[0]) * fl._size.w;
        const y0 = fl._size.t + (1 - dom.y[1]) * fl._size.h, h = (dom.y[1] - dom.y[0]) * fl._size.h;
        return [x0 + (q[0] / q[3] + 1) / 2 * w - r.width / 2,
                y0 + (1 - q[1] / q[3]) / 2 * h - r.height / 2];""", g, p)
    # The 3D view redraws its tooltip every frame (it may be gone when looked for): every
    # tooltip that appears is recorded as it is added.
    d.execute_script("""
        window.__tips = [];
        if (window.__tipObserver) window.__tipObserver.disconnect();
        window.__tipObserver = new MutationObserver(() => {
          for (const h of arguments[0].querySelectorAll('.hovertext'))
            window.__tips.push(h.textContent);
        });
        window.__tipObserver.observe(arguments[0], {childList: true, subtree: true});""", g)
    text = None
    # WebGL picking answers on a later frame: move onto the point, then by a pixel, and wait.
    for attempt in range(4):
        ActionChains(d).move_to_element_with_offset(g, int(round(off[0])) + attempt % 2,
                                                    int(round(off[1]))).perform()
        for _ in range(100):
            tips = d.execute_script("return window.__tips")
            if tips:
                text = tips[-1]
                break
            time.sleep(0.1)
        if text:
            break
    d.execute_script("window.__tipObserver.disconnect()")
    if not leave:
        move_away(d)
    return text


def hostile_text_shown3d(d, name):
    """The hostile camera names: as text in the page (3D labels are drawn in WebGL, so the
    scene's trace text is read back and the document must hold no injected element)."""
    texts = d.execute_script(
        "return document.getElementById('plot-poses')._fullData.filter((t) => t.text)"
        ".flatMap((t) => [].concat(t.text))")
    for h in HOSTILE:
        check(h in texts, f"{name}: camera name {h!r} is not a 3D label as it is")
    hovers = d.execute_script("return Array.from(document.querySelectorAll('svg text'))"
                              ".map((t) => t.textContent)")
    summary = d.execute_script("return document.querySelector('table.summary').textContent")
    for h in HOSTILE:
        check(any(h in t for t in hovers) or h in summary,
              f"{name}: camera name {h!r} not shown as text")


def check_pages(ctx):
    """The validation (cartesian bundle), margin (cartesian) and plan (full bundle) pages."""
    check_validate(ctx)
    check_margin(ctx)
    check_plan(ctx)
