"""The batch page (`report.html` beside a batch's report.md) in the browser: a small batch run
here (compare-bounds over alpha with a hostile swept variable, gain-bounds at two points, a run
that fails on a hostile parameter value, a hostile title and description), its table against
results.csv, sorting, the filters, the plot's hover and metric selector; and the paper's index
page (`reports/paper/index.html`) written by `vergence reproduce --index-only` from a small
paper folder (claims.json and figures made here), its tables against claims.json, sorting, an
interactive figure's points and hover, a PNG figure."""
import base64
import json
import os
import re
import shutil
import subprocess
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select

from browser import HOSTILE, check, close, num, open_page, read_csv, shoot

# Metrics the page shows to six significant digits (results_html.cc).
CELL_TOL = 5e-6


def run_batch(ctx, manifest, out):
    """Runs the batch; it exits non-zero (a run fails on purpose, an expectation fails)."""
    path = os.path.join(ctx.d, "batch-manifest.json")
    json.dump(manifest, open(path, "w"), indent=1)
    p = subprocess.run([ctx.binary, "batch", path, "--out", out, "--jobs", "2", "--quiet"],
                       cwd=ctx.src, capture_output=True, text=True)
    check(p.returncode != 0, "batch: the failing run should make the batch exit non-zero")
    check(os.path.exists(os.path.join(out, "report.html")), "batch: no report.html")
    return p


def csv_value(s):
    """A results.csv cell as the page's data holds it: a number, a boolean, a string or None."""
    if s == "":
        return None
    if s in ("true", "false"):
        return s == "true"
    try:
        return float(s)
    except ValueError:
        return s


def same(a, b, rel=1e-12):
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return close(float(a), float(b), rel)
    return str(a) == str(b)


def compare_data_with_csv(name, data, rows):
    """Every run of the page's data against its results.csv row, in the CSV's order."""
    R = data["runs"]
    if not check(len(R["id"]) == len(rows), f"{name}: {len(R['id'])} runs, CSV has {len(rows)}"):
        return
    P, M = data["columns"]["params"], data["columns"]["metrics"]
    header = list(rows[0].keys())
    check(header == ["experiment", "id", "status"] + P + M + ["error", "seconds"],
          f"{name}: the page's columns {P + M} are not results.csv's {header}")
    bad = 0
    for i, r in enumerate(rows):
        ok = data["experiments"][R["experiment"][i]]["name"] == r["experiment"]
        ok &= R["id"][i] == r["id"] and R["status"][i] == r["status"] and R["error"][i] == r["error"]
        for k, p in enumerate(P):
            ok &= same(R["params"][k][i], csv_value(r[p]))
        for k, m in enumerate(M):
            ok &= same(R["metrics"][k][i], csv_value(r[m]))
        if not ok:
            bad += 1
            print(f"{name}: run {r['id']} differs from its CSV row {r}")
    check(bad == 0, f"{name}: {bad} runs differ from results.csv")


def table(d):
    """The table as shown: its header labels and, per row, the run index and cell texts."""
    return d.execute_script("""
        const t = document.getElementById('results');
        const head = Array.from(t.querySelectorAll('thead th')).map((h) =>
            h.textContent.replace(/ [▲▼]$/, ''));
        const rows = Array.from(t.querySelectorAll('tbody tr')).map((tr) =>
            [Number(tr.dataset.run), Array.from(tr.children).map((td) => td.textContent)]);
        return [head, rows];""")


def cell_matches(text, csv_text, column):
    """A cell's text against results.csv: parameters and strings exactly, metrics to six
    significant digits."""
    v = csv_value(csv_text)
    if isinstance(v, float) and not isinstance(v, bool) and column not in ("id",):
        try:
            return close(float(text), v, CELL_TOL)
        except ValueError:
            return False
    return text == csv_text


def check_table_rows(name, d, rows, want_ids, what):
    """The table shows exactly the runs `want_ids` (in that order when a list), each row's
    cells equal to its results.csv row."""
    head, shown = table(d)
    by_id = {r["id"]: r for r in rows}
    ids = [by_id_row_id(rows, i) for i, _ in shown]
    if isinstance(want_ids, set):
        ok = check(set(ids) == want_ids and len(ids) == len(want_ids),
                   f"{name}: {what}: shown {sorted(ids)}, want {sorted(want_ids)}")
    else:
        ok = check(ids == want_ids, f"{name}: {what}: shown {ids}, want {want_ids}")
    if not ok:
        return ids
    bad = 0
    for (i, cells), rid in zip(shown, ids):
        r = by_id[rid]
        for h, text in zip(head, cells):
            if h == "expectations":
                continue
            if h not in r or not cell_matches(text, r[h], h):
                bad += 1
                if bad < 5:
                    print(f"{name}: {what}: run {rid} column {h}: {text!r} vs CSV {r.get(h)!r}")
    check(bad == 0, f"{name}: {what}: {bad} cells differ from results.csv")
    return ids


def by_id_row_id(rows, i):
    return rows[i]["id"]


def set_filter(d, experiment="", status="", text=""):
    d.execute_script("""
        const [e, s, f] = arguments;
        document.getElementById('experiment').value = e;
        document.getElementById('status').value = s;
        document.getElementById('experiment').dispatchEvent(new Event('change'));
        document.getElementById('status').dispatchEvent(new Event('change'));""",
                     experiment, status)
    box = d.find_element(By.ID, "filter")
    box.clear()
    if text:
        box.send_keys(text)
    else:
        d.execute_script("arguments[0].dispatchEvent(new Event('input'))", box)


def sort_key(v):
    """results.csv's value in the page's order: numbers first, then strings; empty last."""
    v = csv_value(v)
    if v is None:
        return (2, 0, "")
    if isinstance(v, bool):
        return (0, float(v), "")
    if isinstance(v, float):
        return (0, v, "")
    return (1, 0, v)


def check_sort(name, d, rows, column):
    """Clicking a header sorts by it, a second click reverses; empty cells stay last."""
    for direction in (1, -1):
        d.execute_script("""
            const h = Array.from(document.querySelectorAll('#results thead th'))
                .find((h) => h.textContent.replace(/ [▲▼]$/, '') === arguments[0]);
            h.click();""", column)
        full = [r for r in rows]
        filled = [r for r in full if r[column] != ""]
        empty = [r for r in full if r[column] == ""]
        # Ties keep results.csv's order (the page's sort is stable on the run's index).
        order = sorted(range(len(filled)), key=lambda k: (sort_key(filled[k][column]),
                                                          k if direction > 0 else -k))
        if direction < 0:
            order = order[::-1]
        want = [filled[k]["id"] for k in order] + [r["id"] for r in empty]
        check_table_rows(name, d, rows, want, f"sorted by {column} ({'up' if direction > 0 else 'down'})")


def hover_point(d, name, plot_id, trace, point, block="center"):
    """Scrolls the plot into view (`block`: where in the window), moves the mouse onto a point
    of a scatter trace; returns the tooltip's text."""
    g = d.find_element(By.ID, plot_id)
    d.execute_script("arguments[0].scrollIntoView({block: arguments[1]})", g, block)
    time.sleep(0.2)
    info = d.execute_script("""
        const g = arguments[0], L = g._fullLayout, t = g.data[arguments[1]], k = arguments[2];
        const r = g.getBoundingClientRect();
        return {px: L.xaxis._offset + L.xaxis.d2p(t.x[k]) - r.width / 2,
                py: L.yaxis._offset + L.yaxis.d2p(t.y[k]) - r.height / 2};""", g, trace, point)
    ActionChains(d).move_to_element_with_offset(g, int(round(info["px"])),
                                                int(round(info["py"]))).perform()
    for _ in range(60):
        t = d.execute_script("const h = arguments[0].querySelector('.hoverlayer .hovertext');"
                             "return h ? h.textContent : null;", g)
        if t:
            return t
        time.sleep(0.05)
    check(False, f"{name}: no tooltip on {plot_id}")
    return None


def check_plot(name, d, data, rows, k, metric, x):
    """The plot of experiment k: every drawn point is an ok run's (x, metric) of results.csv."""
    traces = d.execute_script("return document.getElementById('plot-' + arguments[0]).data"
                              ".map((t) => ({x: t.x, y: t.y, c: t.customdata}))", k)
    exp = data["experiments"][k]["name"]
    want = {r["id"] for r in rows if r["experiment"] == exp and r["status"] == "ok"
            and r[metric] != ""}
    seen, bad = set(), 0
    for t in traces:
        for xv, yv, i in zip(t["x"], t["y"], t["c"]):
            r = rows[i]
            seen.add(r["id"])
            m = csv_value(r[metric])
            m = float(m) if isinstance(m, bool) else m
            if not (close(xv, float(r[x]), 1e-12) and close(yv, m, 1e-12)):
                bad += 1
    check(bad == 0, f"{name}: {bad} points of plot-{k} differ from results.csv ({metric} vs {x})")
    check(seen == want, f"{name}: plot-{k} draws runs {sorted(seen)}, want {sorted(want)}")
    return traces


def check_batch_page(ctx):
    name = "batch page"
    out = os.path.join(ctx.d, "batch")
    manifest = {
        "format": "vergence.batch/1",
        "title": "batch " + HOSTILE[0],
        "experiments": [
            {"name": "cmp", "command": "compare-bounds", "description": "hostile " + HOSTILE[1],
             "params": {"baseline": 2, "x": "-3:3:31", "z": "0.05:6:30"},
             "sweep": {"alpha": [-15, -10, -5, 5, 10, 15], "$note": [HOSTILE[0], "plain"]},
             "expect": {"numeric_stable_fraction": ">= 0.5"},
             "plots": ["numeric_stable_fraction", "agreement"]},
            {"name": "gain", "command": "gain-bounds planar",
             "params": {"baseline": 2, "theta": "0,0", "point": "0,0,2"},
             "sweep": {"period": [0.04, 0.063, 0.1]}},
            {"name": "bad", "command": "compare-bounds",
             "params": {"x": "-3:3:11", "z": "0.05:6:10"},
             "sweep": {"alpha": [HOSTILE[1], 5]}},
        ],
    }
    run_batch(ctx, manifest, out)
    rows = read_csv(os.path.join(out, "results.csv"))
    page = os.path.join(out, "report.html")
    d = ctx.drv
    data = open_page(d, page, name, ctx.library_bytes())
    compare_data_with_csv(name, data, rows)
    statuses = {r["status"] for r in rows}
    check(statuses == {"ok", "failed"}, f"{name}: the batch should have ok and failed runs: {statuses}")
    check(bool(data["expectations"]["failures"]), f"{name}: no expectation failed (the test wants one)")

    # The whole table, then sorting by a metric, a parameter and a string column.
    check_table_rows(name, d, rows, [r["id"] for r in rows], "all runs")
    check_sort(name, d, rows, "numeric_stable_fraction")
    check_sort(name, d, rows, "alpha")
    check_sort(name, d, rows, "note")

    # Filters, each against the CSV.
    set_filter(d, experiment="0")
    check_table_rows(name, d, rows, {r["id"] for r in rows if r["experiment"] == "cmp"},
                     "experiment cmp")
    set_filter(d, status="failed")
    check_table_rows(name, d, rows, {r["id"] for r in rows if r["status"] == "failed"},
                     "status failed")
    f = "numeric_stable_fraction"
    set_filter(d, text=f"alpha>=5 {f}<0.9")
    want = {r["id"] for r in rows if r["alpha"] != "" and sort_key(r["alpha"])[0] == 0
            and float(r["alpha"]) >= 5 and r[f] != "" and float(r[f]) < 0.9}
    check(bool(want), f"{name}: the filter test needs runs with alpha >= 5 and {f} < 0.9")
    check_table_rows(name, d, rows, want, f"filter alpha>=5 {f}<0.9")
    set_filter(d, text="ALERT(")
    want = {r["id"] for r in rows if any("alert(" in v.lower() for k, v in r.items()
                                         if k != "seconds")}
    check(len(want) >= 2, f"{name}: the hostile strings should be in several rows")
    check_table_rows(name, d, rows, want, "filter text 'ALERT('")
    set_filter(d, status="expectation failed")
    failed = {f["id"] for f in data["expectations"]["failures"]}
    check_table_rows(name, d, rows, failed, "status expectation failed")
    set_filter(d, text="nosuchcolumn>3")
    check("no column named nosuchcolumn" in d.find_element(By.ID, "filter-note").text,
          f"{name}: an unknown column in the filter is not named")
    set_filter(d)

    # The plots: cmp's stable fraction against alpha (one line per note), gain's k_max
    # against period; the metric selector redraws from the data.
    exps = [e["name"] for e in data["experiments"]]
    k_cmp, k_gain = exps.index("cmp"), exps.index("gain")
    check(d.find_elements(By.ID, f"plot-{exps.index('bad')}") == [],
          f"{name}: 'bad' sweeps alpha over a string too: it has no numeric axis to plot")
    check(Select(d.find_element(By.ID, f"metric-{k_cmp}")).first_selected_option
          .get_attribute("value") == f, f"{name}: cmp's plot does not start at its first plot")
    tr = check_plot(name, d, data, rows, k_cmp, f, "alpha")
    check(len(tr) == 2, f"{name}: cmp's plot should have one line per note, has {len(tr)}")
    d.execute_script("const s = document.getElementById(arguments[0]); s.value = 'agreement';"
                     "s.dispatchEvent(new Event('change'));", f"metric-{k_cmp}")
    time.sleep(0.3)
    check_plot(name, d, data, rows, k_cmp, "agreement", "alpha")
    d.execute_script("const s = document.getElementById(arguments[0]); s.value = arguments[1];"
                     "s.dispatchEvent(new Event('change'));", f"metric-{k_cmp}", f)
    time.sleep(0.3)
    check_plot(name, d, data, rows, k_cmp, f, "alpha")
    check_plot(name, d, data, rows, k_gain, "k_max", "period")
    legend = d.execute_script(
        "return Array.from(document.querySelectorAll('#plot-' + arguments[0] + ' .legendtext'))"
        ".map((t) => t.textContent)", k_cmp)
    check(any(HOSTILE[0] in t for t in legend),
          f"{name}: the hostile note is not shown as text in the legend: {legend}")
    # Hover: the tooltip names a run; its parameters and metric are that run's CSV row.
    text = hover_point(d, name, f"plot-{k_cmp}", 0, 1, block="end")
    if text:
        m = re.search(r"run ([0-9a-f]{16})", text)
        if check(m is not None, f"{name}: tooltip without a run id: {text!r}"):
            r = next(r for r in rows if r["id"] == m.group(1))
            a = re.search(r"alpha = (-?[0-9.e+-]+)", text)
            v = re.search(f + r" = (-?[0-9.e+-]+)", text)
            check(a is not None and float(a.group(1)) == float(r["alpha"]),
                  f"{name}: tooltip alpha {text!r} is not run {r['id']}'s {r['alpha']}")
            check(v is not None and close(float(v.group(1)), float(r[f]), CELL_TOL),
                  f"{name}: tooltip {text!r} is not run {r['id']}'s {r[f]}")
            check(f"note = {r['note']}" in text, f"{name}: tooltip note {text!r} vs {r['note']!r}")

    # Hostile strings: shown as text (title, description, notes, the failed run's error).
    body = d.find_element(By.TAG_NAME, "body").text
    check(d.find_element(By.TAG_NAME, "h1").text == manifest["title"],
          f"{name}: the title is not shown as text")
    check(d.title == manifest["title"], f"{name}: the <title> is not the manifest's title")
    check(HOSTILE[1] in body, f"{name}: the hostile description is not shown as text")
    check(any(HOSTILE[1] in r["error"] for r in rows),
          f"{name}: the failed run's error should name its hostile alpha")
    shoot(d, "batch page", ctx.shots)


PAPER_TITLE = "Reproduction " + HOSTILE[0]


def paper_fixture(ctx):
    """A small paper folder: README.md with two sections and three figures (two with the data
    `vergence reproduce` wrote for them in reports/paper/figures/, one PNG alone), claims.json
    with hostile strings, and a batch folder's report.md and report.html that README.md links."""
    src = os.path.join(ctx.src, "reports", "paper")
    d = os.path.join(ctx.d, "paper")
    os.makedirs(os.path.join(d, "figures"), exist_ok=True)
    os.makedirs(os.path.join(d, "sweep"), exist_ok=True)
    for f in ("margin_inward_planar", "figure6_robot"):
        shutil.copy(os.path.join(src, f + ".png"), os.path.join(d, f + ".png"))
        shutil.copy(os.path.join(src, "figures", f + ".json"), os.path.join(d, "figures", f + ".json"))
    shutil.copy(os.path.join(src, "calibration_residuals.png"), d)
    for f in ("report.md", "report.html"):
        open(os.path.join(d, "sweep", f), "w").write("stand-in\n")
    open(os.path.join(d, "README.md"), "w").write(
        f"# {PAPER_TITLE}\n\nText.\n\n## Margins {HOSTILE[1]}\n\n"
        "A sweep ([`sweep/`](sweep/report.md)).\n\n"
        f"![margin map {HOSTILE[0]}](margin_inward_planar.png) ![robot](figure6_robot.png)\n\n"
        "### Calibration\n\n![residuals](calibration_residuals.png)\n")
    claims = {
        "format": "vergence.paper-claims/1",
        "claims": [
            {"claim": "b claim " + HOSTILE[0], "paper_section": "Stability, eq. 22",
             "reproduced": "k = 3.97", "holds": True},
            {"claim": "a claim", "paper_section": "Figure 6 " + HOSTILE[1],
             "reproduced": "overshoot 1 %", "holds": False},
            {"claim": "c claim", "paper_section": "eq. 21", "reproduced": "0 points",
             "holds": True},
            {"claim": "a claim", "paper_section": "eq. 10", "reproduced": "M = I", "holds": True},
        ],
        "checks": [
            {"check": "margin against its closed form", "result": "2e-4 deg", "holds": True},
            {"check": "batch expectations " + HOSTILE[0], "result": "1 failed", "holds": False},
        ],
        "claims_holding": 3, "checks_holding": 1,
    }
    json.dump(claims, open(os.path.join(d, "claims.json"), "w"), indent=1)
    return d, claims


def index_table(d, id_):
    return d.execute_script("""
        return Array.from(document.querySelectorAll('#' + arguments[0] + '-table tbody tr'))
            .map((tr) => [Number(tr.dataset.row),
                          Array.from(tr.children).map((td) => td.textContent)]);""", id_)


def check_index_rows(name, d, id_, rows, keys, want, what):
    shown = index_table(d, id_)
    got = [i for i, _ in shown]
    if not check(got == want, f"{name}: {id_} {what}: rows {got}, want {want}"):
        return
    for i, cells in shown:
        texts = [rows[i][k] for k in keys] + ["yes" if rows[i]["holds"] else "no"]
        check(cells == texts, f"{name}: {id_} row {i}: {cells} is not claims.json's {texts}")


def check_index_tables(name, d, claims):
    keys = {"claims": ["claim", "paper_section", "reproduced"], "checks": ["check", "result"]}
    for id_, k in keys.items():
        rows = claims[id_]
        check_index_rows(name, d, id_, rows, k, list(range(len(rows))), "as in claims.json")
    # Sort by the first column (ties keep claims.json's order), then the other way.
    rows = claims["claims"]
    d.execute_script("document.querySelector('#claims-table thead th').click()")
    up = sorted(range(len(rows)), key=lambda i: (rows[i]["claim"], i))
    check_index_rows(name, d, "claims", rows, keys["claims"], up, "sorted by claim")
    d.execute_script("document.querySelector('#claims-table thead th').click()")
    # Equal claims keep their order (the page's tie-break is the row's index).
    down = [i for g in sorted({rows[i]["claim"] for i in range(len(rows))}, reverse=True)
            for i in range(len(rows)) if rows[i]["claim"] == g]
    check_index_rows(name, d, "claims", rows, keys["claims"], down, "sorted by claim, down")
    # Filters: the verdict, then a word.
    d.execute_script("const s = document.getElementById('claims-holds'); s.value = 'no';"
                     "s.dispatchEvent(new Event('change'));")
    want = [i for i in down if not rows[i]["holds"]]
    check_index_rows(name, d, "claims", rows, keys["claims"], want, "holds = no")
    d.execute_script("const s = document.getElementById('claims-holds'); s.value = '';"
                     "s.dispatchEvent(new Event('change'));")
    box = d.find_element(By.ID, "claims-filter")
    box.send_keys("EQ.")
    want = [i for i in down if any("eq." in rows[i][k].lower() for k in keys["claims"])]
    check(len(want) == 3, f"{name}: the fixture should have three claims with 'eq.'")
    check_index_rows(name, d, "claims", rows, keys["claims"], want, "filter 'EQ.'")
    box.clear()
    d.execute_script("arguments[0].dispatchEvent(new Event('input'))", box)


def check_index_figures(name, d, folder):
    """The interactive figures' traces against the figure data `vergence reproduce` wrote; the
    PNG figure is its file; hover shows a point's numbers."""
    figs = d.execute_script("return window.vergencePage.figures.map((f) => f.file)")
    check(figs == ["margin_inward_planar.png", "figure6_robot.png", "calibration_residuals.png"],
          f"{name}: figures {figs} are not README.md's, in its order")
    # The heat map: z (what is drawn) against the figure's values and mask, cell by cell.
    fig = json.load(open(os.path.join(folder, "figures", "margin_inward_planar.json")))
    h = next(l for l in fig["panels"][0]["layers"] if l["kind"] == "heatmap")
    z = d.execute_script("return document.getElementById('fig-0-0').data[0].z")
    bad = 0
    for j in range(h["ny"]):
        for i in range(h["nx"]):
            k = j * h["nx"] + i
            want = None if ("mask" in h and not h["mask"][k]) else h["value"][k]
            bad += not close(z[j][i], want, 1e-12)
    check(bad == 0, f"{name}: {bad} heat-map cells differ from the figure's data")
    # The robot sweep: each marker layer's points are a trace's points.
    fig = json.load(open(os.path.join(folder, "figures", "figure6_robot.json")))
    traces = d.execute_script("return document.getElementById('fig-1-0').data"
                              ".map((t) => [t.x, t.y, t.mode])")
    markers = [l for l in fig["panels"][0]["layers"] if l["kind"] == "marker"]
    drawn = [t for t in traces if "markers" in t[2]]
    check(len(markers) == len(drawn) and all(
        len(t[0]) == len(m["x"]) and all(close(a, b, 1e-12) for a, b in zip(t[0] + t[1], m["x"] + m["y"]))
        for t, m in zip(drawn, markers)), f"{name}: the robot sweep's markers differ from its data")
    # Hover the marker point farthest from every other point drawn (no other point shares its
    # tooltip), and read its x and y back.
    pts = [(t, k, x, y) for t, (xs, ys, mode) in enumerate(traces) if "markers" in mode
           for k, (x, y) in enumerate(zip(xs, ys)) if x is not None and y is not None]
    xr = fig["panels"][0]["x_range"]
    yr = fig["panels"][0]["y_range"]
    sx, sy = xr[1] - xr[0], yr[1] - yr[0]
    def isolation(p):
        return min((((p[2] - q[2]) / sx) ** 2 + ((p[3] - q[3]) / sy) ** 2
                    for q in pts if q[:2] != p[:2]), default=1)
    tr, k, x, y = max(pts, key=isolation)
    text = hover_point(d, name, "fig-1-0", tr, k)
    if text:
        xl, yl = fig["panels"][0]["x_label"], fig["panels"][0]["y_label"]
        got = dict(re.findall(r"(" + re.escape(xl) + "|" + re.escape(yl) + r") = (-?[0-9.e+-]+)", text))
        check(xl in got and yl in got and close(float(got[xl]), x, 1e-5) and
              close(float(got[yl]), y, 1e-5),
              f"{name}: tooltip {text!r} does not show the point ({x}, {y})")
    # The PNG figure: its bytes.
    src = d.execute_script("return document.querySelector('img.png').src")
    want = base64.b64encode(open(os.path.join(folder, "calibration_residuals.png"), "rb").read())
    check(src == "data:image/png;base64," + want.decode(), f"{name}: the PNG figure is not its file")


def check_index_page(ctx):
    name = "paper index page"
    folder, claims = paper_fixture(ctx)
    subprocess.run([ctx.binary, "reproduce", "--index-only", "--out", folder], check=True,
                   capture_output=True)
    d = ctx.drv
    data = open_page(d, os.path.join(folder, "index.html"), name, ctx.library_bytes(), images=1)
    check(data["claims"] == claims["claims"] and data["checks"] == claims["checks"],
          f"{name}: the embedded claims and checks are not claims.json's")
    check_index_tables(name, d, claims)
    hrefs = d.execute_script("return Array.from(document.querySelectorAll('#markdown a'))"
                             ".map((a) => a.getAttribute('href'))")
    check(hrefs[:3] == ["README.md", "sweep/report.md", "sweep/report.html"],
          f"{name}: the Markdown links are {hrefs}")
    check(d.find_element(By.TAG_NAME, "h1").text == PAPER_TITLE, f"{name}: the title is not text")
    check(d.find_element(By.ID, "section-0").find_element(By.TAG_NAME, "h2").text ==
          "Margins " + HOSTILE[1], f"{name}: a section title is not shown as text")
    body = d.find_element(By.TAG_NAME, "body").text
    check(HOSTILE[0] in body and HOSTILE[1] in body, f"{name}: hostile strings not shown as text")
    check_index_figures(name, d, folder)
    shoot(d, "paper index page", ctx.shots)


def check_real_index(ctx):
    """The committed reports/paper/index.html: loads, draws every figure, holds the committed
    claims.json, within 20 MB beyond the library."""
    name = "paper index page (reports/paper)"
    folder = os.path.join(ctx.src, "reports", "paper")
    path = os.path.join(folder, "index.html")
    if not check(os.path.exists(path), f"{name}: {path} is missing (vergence reproduce)"):
        return
    data = json.loads(re.search(r'<script type="application/json" id="vergence-data">(.*?)</script>',
                                open(path).read(), re.S).group(1))
    pngs = sum(1 for s in data["sections"] for f in s["figures"] if "png" in f)
    data = open_page(ctx.drv, path, name, ctx.library_bytes(), images=pngs)
    claims = json.load(open(os.path.join(folder, "claims.json")))
    check(data["claims"] == claims["claims"] and data["checks"] == claims["checks"],
          f"{name}: the page's claims are not claims.json's (rerun vergence reproduce --index-only)")
    check(os.path.getsize(path) - ctx.library_bytes() <= 20e6, f"{name}: over 20 MB beyond Plotly")
    ctx.drv.execute_script("window.scrollTo(0, 0)")
    shoot(ctx.drv, "paper index page, reports-paper", ctx.shots)


def check_pages(ctx):
    check_batch_page(ctx)
    check_index_page(ctx)
    check_real_index(ctx)
