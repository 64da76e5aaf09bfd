"""What every browser check of the HTML pages shares (tests/html/pages_check.py and the page
modules beside it): the headless Chromium session, loading a page with its console, network,
injected-markup and drawn-plot checks, failures and measures, screenshots, the report block."""
import csv
import json
import os
import re
import subprocess
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By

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
              "--disable-sync", "--disable-dev-shm-usage", "--enable-unsafe-swiftshader",
              f"--user-data-dir={user_dir}",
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


def open_page(d, path, name, library_bytes, images=0):
    """Loads the page, waits for it to render, checks the console and the network, the plots
    and the injected markup (`images`: the <img> elements the page itself shows, whose sources
    the caller checks); returns the page's data."""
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
    check(d.execute_script("return document.querySelectorAll('iframe, object').length") == 0 and
          d.execute_script("return document.querySelectorAll('img').length") == images,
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


def hover_at(d, plot, px, py, wait_s=10):
    """Moves the mouse to (px, py) from the centre of the plot element and returns the text of
    the tooltip Plotly shows there (None when none shows within wait_s)."""
    ActionChains(d).move_to_element_with_offset(plot, int(round(px)), int(round(py))).perform()
    end = time.time() + wait_s
    while time.time() < end:
        text = d.execute_script("const h = arguments[0].querySelector('.hoverlayer .hovertext');"
                                "return h ? h.textContent : null;", plot)
        if text:
            return text
        time.sleep(0.05)
    return None


def bare_page(d, path, library, name="Plotly alone"):
    """The time Chromium takes to load a page holding only the Plotly bundle."""
    with open(path, "w") as f:
        f.write("<!DOCTYPE html><html><head><meta charset=\"utf-8\"></head><body><script>")
        f.write(open(library).read())
        f.write("</script><script>window.vergencePage = {rendered: true, "
                "rendered_ms: performance.now()};</script></body></html>")
    d.get("file://" + path)
    ms = d.execute_script("return window.vergencePage.rendered_ms")
    MEASURES.append((name, os.path.getsize(path), 0, None, ms))


def shoot(d, name, shots):
    """A screenshot of the page as it is (after the hover: the tooltip shows)."""
    if shots:
        d.save_screenshot(os.path.join(shots, name.replace(" ", "_").replace("×", "x") + ".png"))


def hostile_text_shown(d, name):
    """Each hostile camera name appears verbatim as text in some plot."""
    texts = d.execute_script(
        "return Array.from(document.querySelectorAll('svg text')).map((t) => t.textContent)")
    for h in HOSTILE:
        check(any(h in t for t in texts), f"{name}: camera name {h!r} not shown as text")


def write_report(path, load):
    """Writes the sizes and load times of every page checked into FILE's html-pages block."""
    lines = ["<!-- html-pages:begin -->",
             "Generated by `tests/html/pages_check.py --write-report` (headless Chromium "
             f"{chromium_version()}, {os.cpu_count()} cores, load average "
             f"{load[0]:.1f} before and {load[1]:.1f} after the run): the size of each page, the "
             "part beyond the inlined Plotly bundle, the map points it embeds, and the time from "
             "navigation to the last plot drawn (the page's `performance.now()` when every "
             "`Plotly.react` has resolved). The rows \"Plotly alone\" are pages with a bundle "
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



# Plotly's bundles as the pages inline them (src/vergence/report/html_page.h): the cartesian one
# for 2D pages, the full one for pages with a 3D view.
def library_path(src, kind="cartesian"):
    base = os.path.join(src, "src", "vergence", "report", "plotly", "node_modules")
    if kind == "full":
        return os.path.join(base, "plotly.js-dist-min", "plotly.min.js")
    return os.path.join(base, "plotly.js-cartesian-dist-min", "plotly-cartesian.min.js")



class Context:
    """What a page module's check_pages(ctx) gets: the vergence binary, the source tree, a
    scratch folder, the Chromium session, the screenshot folder (or None)."""

    def __init__(self, binary, src, d, drv, shots):
        self.binary, self.src, self.d, self.drv, self.shots = binary, src, d, drv, shots

    def library_bytes(self, kind="cartesian"):
        """The size of the Plotly bundle of that kind, as a page inlines it."""
        return os.path.getsize(library_path(self.src, kind))
