#!/usr/bin/env python3
"""The interactive HTML pages the commands write, opened from disk in headless Chromium
(Debian chromium and chromium-driver, driven by python3-selenium).

For each page type: the page loads with no console error, no failed request and no request
beyond its own file; every plot rendered (an SVG with drawn cells or a canvas); the data the
page embeds, read back through the page's JavaScript, and the numbers it plots equal the
command's outputs (CSV or JSON) at sampled points; hovering shows that point's numbers in the
tooltip; moving a slider changes what is shown, to the command's numbers; strings from users'
files (camera names, file names) show as text and never run or inject markup. Each page is
screenshotted.

The page types live in modules beside this script (browser.py holds what they share), each with
check_pages(ctx): map_pages.py (stability-map --html), analysis_pages.py (validate, margin and
plan-calibration --html), calibration_pages.py (calibrate --report FILE.html / --html).

  pages_check.py --binary build/bin/vergence --source-dir .
      [--screenshots DIR]    keep one screenshot per page type (docs/images/html/ holds them)
      [--write-report FILE]  write page sizes and load times into FILE's html-pages block
      [--only MODULE ...]    only these page modules (e.g. map_pages)
"""
import argparse
import importlib
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import browser  # noqa: E402

# The page modules, in the order they run.
PAGE_MODULES = ["map_pages", "analysis_pages", "calibration_pages", "batch_pages"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--screenshots")
    ap.add_argument("--write-report")
    ap.add_argument("--only", nargs="+", choices=PAGE_MODULES)
    a = ap.parse_args()
    src = os.path.abspath(a.source_dir)
    binary = os.path.abspath(a.binary)
    shots = os.path.abspath(a.screenshots) if a.screenshots else None
    if shots:
        os.makedirs(shots, exist_ok=True)
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as d:
        drv = browser.browser(os.path.join(d, "chromium-profile"))
        try:
            browser.bare_page(drv, d + "/bare.html", browser.library_path(src, "cartesian"),
                              "Plotly alone (cartesian bundle)")
            browser.bare_page(drv, d + "/bare-full.html", browser.library_path(src, "full"),
                              "Plotly alone (full bundle)")
            ctx = browser.Context(binary, src, d, drv, shots)
            for name in a.only or PAGE_MODULES:
                importlib.import_module(name).check_pages(ctx)
        finally:
            drv.quit()
    for name, size, beyond, pts, ms in browser.MEASURES:
        print(f"{name}: {size / 1e6:.2f} MB ({beyond / 1e6:.2f} MB beyond Plotly), "
              f"{pts} points, drawn in {ms:.0f} ms")
    if a.write_report and not browser.FAILURES and not a.only:
        browser.write_report(a.write_report, (load_before, os.getloadavg()[0]))
    if browser.FAILURES:
        print(f"{len(browser.FAILURES)} failure(s)")
        return 1
    print("every page loaded, rendered and agreed with the command's outputs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
