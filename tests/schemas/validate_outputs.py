#!/usr/bin/env python3
"""Validates the JSON documents the real `vergence` binary writes against docs/schemas/.

    validate_outputs.py --binary build/apps/vergence [--source-dir .] [--keep DIR]

1. Every schema under docs/schemas/ is itself a valid draft 2020-12 schema, names its
   file in "$id", and (except common.schema.json) pins properties.format.const to its tag.
2. Every format tag in src/ and apps/ ("vergence.NAME/N") has a schema (CSV formats are
   listed below) and a section in docs/formats.md that names every property of its schema.
3. Small, fast runs of every command that writes JSON (stability-map planar/rig,
   continuous/sampled/probability/volume/image margin, accuracy-map with and without a
   covariance, compare-bounds, gain-bounds point/map, margin
   radius/worst case, servo fast/faults/observer/square, validate, simulate-log
   --nominal-out and --board, calibrate --output/--report/--html, plan-calibration --json, import-recording,
   board for every board type and a Kalibr target, track-markers --board, batch done.json/params.json/manifest.json/report.html)
   and the committed input files (data/**/*.json rigs, the batch manifest) and the paper
   report's data (reports/paper: claims.json, figures/*.json, index.html) validate
   against the schema their "format" names, and every JSON format is exercised.
4. The schemas can fail: for one real document per format, a changed format tag, a
   removed required field, a wrong-typed field and (for closed documents) an unknown
   key must each be rejected.
Exits 1 with a list of failures.
"""

import argparse
import copy
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

from jsonschema import Draft202012Validator

# Subprocess limits are multiplied by this (ctest sets it: 10 in the sanitized builds, where the
# binary runs up to 25 times slower; tests/CMakeLists.txt).
TIMEOUT_SCALE = float(os.environ.get("VERGENCE_TEST_TIMEOUT_SCALE", "1"))

# Format tags that are not JSON documents (no schema; documented in docs/formats.md).
NON_JSON_FORMATS = {"vergence.motions/1": "CSV"}
SCHEMA_BASE = "https://vergence.invalid/schemas/"

failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg, flush=True)


def schema_file_for(tag):
    m = re.fullmatch(r"vergence\.([a-z0-9-]+)/(\d+)", tag)
    return None if not m else m.group(1) + ".schema.json"


def load_schemas(schema_dir):
    schemas = {}
    for path in sorted(schema_dir.glob("*.schema.json")):
        try:
            schemas[path.name] = json.loads(path.read_text())
        except ValueError as e:
            fail(f"{path}: not JSON ({e})")
    return schemas


def make_validator_factory(schemas):
    try:  # jsonschema >= 4.18
        from referencing import Registry, Resource

        registry = Registry().with_resources(
            [(s["$id"], Resource.from_contents(s)) for s in schemas.values() if "$id" in s])

        def factory(schema):
            return Draft202012Validator(schema, registry=registry)
    except ImportError:  # Debian 12: jsonschema 4.10
        from jsonschema import RefResolver

        store = {s["$id"]: s for s in schemas.values() if "$id" in s}

        def factory(schema):
            return Draft202012Validator(schema, resolver=RefResolver.from_schema(schema, store=store))

    return factory


def strip_comments(text):
    """Removes // comments outside strings (batch manifests allow them)."""
    out, i, in_str = [], 0, False
    while i < len(text):
        c = text[i]
        if in_str:
            out.append(c)
            if c == "\\":
                out.append(text[i + 1])
                i += 1
            elif c == '"':
                in_str = False
        elif c == '"':
            in_str = True
            out.append(c)
        elif text.startswith("//", i):
            while i < len(text) and text[i] != "\n":
                i += 1
            continue
        else:
            out.append(c)
        i += 1
    return "".join(out)


def property_names(node, out):
    """Every key of every "properties" object in a schema (not following $ref)."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "properties" and isinstance(v, dict):
                out.update(v.keys())
            property_names(v, out)
    elif isinstance(node, list):
        for v in node:
            property_names(v, out)
    return out


def doc_section(formats_md, needle):
    """The text of the docs/formats.md section whose heading contains `needle`."""
    lines = formats_md.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^(#+) ", line)
        if m and needle in line:
            level = len(m.group(1))
            body = []
            for nxt in lines[i + 1:]:
                m2 = re.match(r"^(#+) ", nxt)
                if m2 and len(m2.group(1)) <= level:
                    break
                body.append(nxt)
            return "\n".join(body)
    return None


def check_schemas(schemas, src_root, formats_md):
    tags_in_schemas = {}
    for name, s in schemas.items():
        try:
            Draft202012Validator.check_schema(s)
        except Exception as e:  # jsonschema.exceptions.SchemaError
            fail(f"docs/schemas/{name}: not a valid draft 2020-12 schema: {e}")
            continue
        if s.get("$schema") != "https://json-schema.org/draft/2020-12/schema":
            fail(f"docs/schemas/{name}: $schema is not draft 2020-12")
        if s.get("$id") != SCHEMA_BASE + name:
            fail(f"docs/schemas/{name}: $id should be {SCHEMA_BASE + name}")
        if name == "common.schema.json":
            continue
        tag = s.get("properties", {}).get("format", {}).get("const")
        if not isinstance(tag, str):
            fail(f"docs/schemas/{name}: no properties.format.const")
            continue
        if schema_file_for(tag) != name:
            fail(f"docs/schemas/{name}: format tag {tag} does not match the file name")
        tags_in_schemas[tag] = name

    # Tags written or read anywhere in the sources.
    tags_in_src = set()
    for d in ("src", "apps"):
        for path in (src_root / d).rglob("*"):
            if path.suffix in (".cc", ".h"):
                tags_in_src.update(re.findall(r"vergence\.[a-z0-9-]+/\d+", path.read_text()))
    for tag in sorted(tags_in_src):
        if tag in NON_JSON_FORMATS:
            continue
        if tag not in tags_in_schemas:
            fail(f"format {tag} (in the sources) has no schema docs/schemas/{schema_file_for(tag)}")
    for tag in sorted(tags_in_schemas):
        if tag not in tags_in_src:
            fail(f"docs/schemas/{tags_in_schemas[tag]}: {tag} appears nowhere in src/ or apps/")

    # Every format has a section in docs/formats.md naming every property of its schema.
    for tag in sorted(tags_in_src | set(tags_in_schemas)):
        section = doc_section(formats_md, "`" + tag + "`")
        if section is None:
            fail(f"docs/formats.md: no section whose heading names `{tag}`")
            continue
        name = tags_in_schemas.get(tag)
        if not name:
            continue
        for prop in sorted(property_names(schemas[name], set())):
            if "`" + prop + "`" not in section and "`" + prop + "." not in section:
                fail(f"docs/formats.md, section {tag}: property `{prop}` is not documented")
    common = doc_section(formats_md, "common.schema.json")
    if common is None:
        fail("docs/formats.md: no section for the shared pieces (common.schema.json)")
    elif "common.schema.json" in schemas:
        for prop in sorted(property_names(schemas["common.schema.json"], set())):
            if "`" + prop + "`" not in common:
                fail(f"docs/formats.md, shared pieces: property `{prop}` is not documented")
    return tags_in_schemas


class Runner:
    def __init__(self, binary, source_dir, out_dir):
        self.binary = binary
        self.source_dir = source_dir
        self.out = out_dir
        self.documents = []  # (label, path, expected tag)

    def run(self, label, args, outputs, expect_rc=0, timeout=60):
        """Runs `vergence ARGS` (paths in ARGS may use {out}); outputs: {path: tag}."""
        argv = [self.binary] + [a.format(out=self.out) for a in args]
        t0 = time.monotonic()
        p = subprocess.run(argv, cwd=self.source_dir, capture_output=True, text=True,
                           timeout=timeout * TIMEOUT_SCALE)
        secs = time.monotonic() - t0
        print(f"  {label}: exit {p.returncode} in {secs:.2f} s", flush=True)
        if expect_rc is not None and p.returncode != expect_rc:
            fail(f"{label}: exit {p.returncode} (expected {expect_rc}): {' '.join(argv)}\n"
                 f"{p.stderr.strip()[-2000:]}")
            return False
        for path, tag in outputs.items():
            self.documents.append((label, pathlib.Path(path.format(out=self.out)), tag))
        return True


def run_commands(r, src):
    rig = "data/rigs/paper.json"
    o = "{out}/"
    plane_xy = ["--plane", "xy", "--at", "0", "--x=-0.3:0.6:21", "--y=-0.4:0.4:21"]
    # Maps.
    r.run("stability-map planar", ["stability-map", "planar", "--baseline", "2", "--theta", "5,5",
          "--x=-3:3:41", "--z", "0.05:6:40", "--json", o + "map_planar.json"],
          {o + "map_planar.json": "vergence.stability-map/1"})
    r.run("stability-map planar sampled",
          ["stability-map", "planar", "--baseline", "2", "--theta", "-5,5", "--est-theta", "1,0",
           "--x=-3:3:41", "--z", "0.05:6:40", "--model", "sampled", "--gain", "2",
           "--json", o + "map_planar_sampled.json"],
          {o + "map_planar_sampled.json": "vergence.stability-map/1"})
    r.run("stability-map rig", ["stability-map", "rig", "--estimate", rig, "--perturb",
          "inward=4", *plane_xy, "--json", o + "map_rig.json"],
          {o + "map_rig.json": "vergence.stability-map/1"})
    r.run("stability-map rig --true, sampled PI",
          ["stability-map", "rig", "--estimate", rig, "--true", "data/calibration/paper_nominal.json",
           "--projection", "full", *plane_xy, "--model", "sampled", "--integral-gain", "0.5",
           "--json", o + "map_rig_sampled.json"],
          {o + "map_rig_sampled.json": "vergence.stability-map/1"})
    r.run("stability-map rig --html, sampled",
          ["stability-map", "rig", "--estimate", rig, "--perturb", "inward=4", *plane_xy,
           "--model", "sampled", "--html", o + "map_rig.html"],
          {o + "map_rig.html": "vergence.map-page/1"})
    r.run("stability-map rig --volume",
          ["stability-map", "rig", "--estimate", rig, "--perturb", "inward=2", "--volume",
           "--x=-0.2:0.2:5", "--y=-0.2:0.2:5", "--z=-0.1:0.1:3", "--json", o + "map_volume.json"],
          {o + "map_volume.json": "vergence.stability-map/1"})
    r.run("stability-map rig --image-margin", ["stability-map", "rig", "--estimate", rig,
          "--perturb", "inward=4", *plane_xy, "--image-margin", "30", "--model", "sampled",
          "--json", o + "map_rig_margin.json"],
          {o + "map_rig_margin.json": "vergence.stability-map/1"})
    r.run("accuracy-map", ["accuracy-map", "--estimate", rig, "--volume", "--x=-0.2:0.2:5",
          "--y=-0.2:0.2:5", "--z=-0.1:0.1:3", "--noise-px", "0.5", "--json",
          o + "accuracy.json"], {o + "accuracy.json": "vergence.accuracy-map/1"})
    r.run("compare-bounds inward", ["compare-bounds", "--alpha", "10", "--x=-3:3:61",
          "--z", "0.05:6:60", "--json", o + "compare_in.json"],
          {o + "compare_in.json": "vergence.compare-bounds/1"})
    r.run("compare-bounds outward", ["compare-bounds", "--alpha=-10", "--x=-3:3:61",
          "--z", "0.05:6:60", "--json", o + "compare_out.json"],
          {o + "compare_out.json": "vergence.compare-bounds/1"})
    r.run("gain-bounds planar --point", ["gain-bounds", "planar", "--baseline", "2", "--theta",
          "0,0", "--point", "0,0,2", "--json", o + "gain_point.json"],
          {o + "gain_point.json": "vergence.gain-bounds/1"})
    r.run("gain-bounds rig --point", ["gain-bounds", "rig", "--estimate", rig, "--perturb",
          "inward=3", "--point", "0,0,0", "--delay", "2", "--json", o + "gain_point_rig.json"],
          {o + "gain_point_rig.json": "vergence.gain-bounds/1"})
    r.run("gain-bounds rig --point --gain (delay margins, fractional latency)",
          ["gain-bounds", "rig", "--estimate", rig, "--perturb", "inward=3", "--point", "0,0,0",
           "--latency", "0.08", "--gain", "3", "--json", o + "gain_margin_rig.json"],
          {o + "gain_margin_rig.json": "vergence.gain-bounds/1"})
    r.run("gain-bounds planar map", ["gain-bounds", "planar", "--baseline", "2", "--theta",
          "5,5", "--x=-3:3:31", "--z", "0.05:6:30", "--json", o + "gain_map.json"],
          {o + "gain_map.json": "vergence.gain-bounds-map/1"})
    r.run("gain-bounds rig map", ["gain-bounds", "rig", "--estimate", rig, "--perturb",
          "inward=4", *plane_xy, "--json", o + "gain_map_rig.json"],
          {o + "gain_map_rig.json": "vergence.gain-bounds-map/1"})
    # Margins.
    r.run("margin planar", ["margin", "--planar", "2", "--region", "point:0,6", "--family",
          "inward+", "--json", o + "margin.json"], {o + "margin.json": "vergence.margin/1"})
    r.run("margin planar --radius, sampled",
          ["margin", "--planar", "2", "--region", "disc:0,3,0.5", "--region-samples", "3",
           "--family", "theta=1", "--radius", "2", "--model", "sampled",
           "--json", o + "margin_radius.json"], {o + "margin_radius.json": "vergence.margin/1"})
    r.run("margin rig", ["margin", "--estimate", rig, "--region", "point:0,0,0", "--family",
          "rot=1,trans=0.01", "--evaluations", "60", "--local-evaluations", "20",
          "--json", o + "margin_rig.json"], {o + "margin_rig.json": "vergence.margin/1"})
    r.run("margin rig --html", ["margin", "--estimate", rig, "--region",
          "box:x=0:0.2:2,y=-0.05:0.05:2,z=-0.05:0.05:2",
          "--family", "rot=1", "--evaluations", "60", "--local-evaluations", "20",
          "--html", o + "margin_rig.html"], {o + "margin_rig.html": "vergence.margin-page/1"})
    r.run("margin planar --html", ["margin", "--planar", "2", "--region", "point:0,6", "--family",
          "inward+", "--html", o + "margin_planar.html"],
          {o + "margin_planar.html": "vergence.margin-page/1"})
    # Servo runs.
    servo = ["servo", "--estimate", rig, "--start", "0.01,-0.005,0.005", "--goal", "0,0,0"]
    r.run("servo fast", servo + ["--perturb", "inward=2", "--duration", "3",
          "--json", o + "servo.json"], {o + "servo.json": "vergence.servo/1"})
    r.run("servo faults", servo + ["--perturb", "inward=0", "--duration", "4", "--robot", "ideal",
          "--fault", "drop@1+0.3", "--fault", "lose@1.5+0.2:1", "--fault", "spike@2+0.1:0.05",
          "--fault", "move@2.5:1.yaw=1", "--noise-px", "0.1", "--json", o + "servo_faults.json"],
          {o + "servo_faults.json": "vergence.servo/1"})
    r.run("servo observer PI", servo + ["--perturb", "inward=7.45", "--duration", "2",
          "--gain", "1", "--integral-gain", "0.2", "--observer-gain", "5", "--projection",
          "full", "--json", o + "servo_observer.json"],
          {o + "servo_observer.json": "vergence.servo/1"})
    r.run("servo square", servo + ["--perturb", "inward=0", "--task", "square", "--duration",
          "4", "--json", o + "servo_square.json"], {o + "servo_square.json": "vergence.servo/1"})
    r.run("servo csv", servo + ["--perturb", "inward=0", "--task", "square", "--duration", "6",
          "--robot-response", "second-order", "--robot-bandwidth", "3", "--robot-damping", "0.7",
          "--noise-px", "0.2", "--csv", o + "servo_run.csv"], {})
    r.run("identify-loop", ["identify-loop", "--log", o + "servo_run.csv", "--model",
          "second-order", "--servo-rate", "140", "--json", o + "loop.json"],
          {o + "loop.json": "vergence.loop/1"})
    # The identified loop in the sampled analyses and the simulator (--loop).
    lp = ["--loop", o + "loop.json"]
    r.run("gain-bounds rig --point --loop", ["gain-bounds", "rig", "--estimate", rig, "--perturb",
          "inward=3", "--point", "0,0,0", "--gain", "3", *lp, "--json", o + "gain_loop.json"],
          {o + "gain_loop.json": "vergence.gain-bounds/1"})
    r.run("gain-bounds rig map --loop", ["gain-bounds", "rig", "--estimate", rig, "--perturb",
          "inward=3", *plane_xy, *lp, "--json", o + "gain_map_loop.json"],
          {o + "gain_map_loop.json": "vergence.gain-bounds-map/1"})
    r.run("stability-map rig --model sampled --loop", ["stability-map", "rig", "--estimate", rig,
          "--perturb", "inward=3", *plane_xy, "--model", "sampled", *lp, "--json",
          o + "map_loop.json"], {o + "map_loop.json": "vergence.stability-map/1"})
    r.run("margin --loop", ["margin", "--planar", "2", "--region", "point:0,6", "--family",
          "inward+", "--model", "sampled", *lp, "--json", o + "margin_loop.json"],
          {o + "margin_loop.json": "vergence.margin/1"})
    r.run("servo --loop", servo + ["--perturb", "inward=0", "--duration", "2", *lp, "--json",
          o + "servo_loop.json"], {o + "servo_loop.json": "vergence.servo/1"})
    r.run("validate --loop", ["validate", "--estimate", rig, "--perturb", "inward=7.45",
          "--plane", "xz", "--at", "0", "--x=-0.3:0.5:9", "--z=-0.2:0.2:5", "--samples", "4",
          "--offsets", "1", "--duration", "3", *lp, "--json", o + "validate_loop.json"],
          {o + "validate_loop.json": "vergence.validate/1"})
    r.run("validate", ["validate", "--estimate", rig, "--perturb", "inward=7.45", "--plane", "xz",
          "--at", "0", "--x=-0.3:0.5:17", "--z=-0.2:0.2:9", "--model", "sampled",
          "--samples", "8", "--offsets", "1", "--duration", "5", "--json", o + "validate.json"],
          {o + "validate.json": "vergence.validate/1"})
    r.run("validate --html", ["validate", "--estimate", rig, "--perturb", "inward=7.45", "--plane",
          "xz", "--at", "0", "--x=-0.3:0.5:9", "--z=-0.2:0.2:5", "--samples", "4", "--offsets",
          "2", "--duration", "3", "--html", o + "validate.html"],
          {o + "validate.html": "vergence.validate-page/1"})
    # Calibration: a simulated log, its nominal rig, the calibrated rig and the report.
    r.run("simulate-log", ["simulate-log", "--true", "data/calibration/paper_true.json",
          "--samples", "60", "--seed", "3", "--orientations", "--tool-offset", "0.01,0,0.02",
          "-o", o + "log.csv", "--nominal-out", o + "nominal.json"],
          {o + "nominal.json": "vergence.rig/1"})
    r.run("calibrate --html", ["calibrate", "--log", o + "log.csv", "--init", o + "nominal.json",
          "-o", o + "calibrated_page.json", "--html", o + "calibration.html", "--bootstrap", "20"],
          {o + "calibration.html": "vergence.calibration-page/1"})
    if r.run("calibrate", ["calibrate", "--log", o + "log.csv", "--init", o + "nominal.json",
             "-o", o + "calibrated.json", "--report", o + "report.json"],
             {o + "calibrated.json": "vergence.rig/1",
              o + "report.json": "vergence.calibration-report/1"}):
        r.run("stability-map rig --covariance",
              ["stability-map", "rig", "--estimate", o + "calibrated.json", "--covariance",
               o + "calibrated.json", "--samples", "20", *plane_xy, "--model", "sampled",
               "--json", o + "map_probability.json"],
              {o + "map_probability.json": "vergence.stability-map/1"})
        r.run("accuracy-map --covariance",
              ["accuracy-map", "--estimate", o + "calibrated.json", "--covariance",
               o + "calibrated.json", *plane_xy, "--image-margin", "20",
               "--json", o + "accuracy_cov.json"],
              {o + "accuracy_cov.json": "vergence.accuracy-map/1"})
    # The clock offset: a continuous-motion log with its robot trajectory, δ estimated (the
    # rig's time_offset and the report's quality.time_offset).
    r.run("simulate-log --trajectory", ["simulate-log", "--true", "data/calibration/paper_true.json",
          "--samples", "120", "--seed", "3", "--orientations", "--tool-offset", "0.01,0,0.02",
          "--trajectory", o + "robot.csv", "--trajectory-rate", "200", "--speed", "0.15",
          "--time-offset", "0.02", "-o", o + "log_moving.csv", "--nominal-out",
          o + "nominal_moving.json"], {o + "nominal_moving.json": "vergence.rig/1"})
    r.run("calibrate --time-offset estimate", ["calibrate", "--log", o + "log_moving.csv",
          "--init", o + "nominal_moving.json", "--trajectory", o + "robot.csv", "--time-offset",
          "estimate", "-o", o + "calibrated_moving.json", "--report", o + "report_moving.json",
          "--bootstrap", "20"],
          {o + "calibrated_moving.json": "vergence.rig/1",
           o + "report_moving.json": "vergence.calibration-report/1"})
    # A calibration plan (with orientations and a target: every optional field filled).
    r.run("plan-calibration", ["plan-calibration", "--estimate", "data/calibration/paper_nominal.json",
          "--box", "x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1", "--candidates-count", "300",
          "--orientations", "--tool-offset", "0,0,0.1", "--target-std", "1mm", "-o", o + "plan.csv",
          "--json", o + "plan.json", "--html", o + "plan.html"],
          {o + "plan.json": "vergence.calibration-plan/1", o + "plan.html": "vergence.plan-page/1"})
    r.run("calibrate refine", ["calibrate", "--log", "data/calibration/paper_log.csv", "--init",
          "data/calibration/paper_nominal.json", "--refine", "intrinsics", "--loss", "huber",
          "-o", o + "calibrated_refined.json", "--report", o + "report_refined.json"],
          {o + "calibrated_refined.json": "vergence.rig/1",
           o + "report_refined.json": "vergence.calibration-report/1"})
    # import-recording: import.json and the intrinsics-only rig from the CameraInfo.
    r.run("import-recording", ["import-recording", "tests/reliability/recordings/base.mcap", "-o",
          o + "imported", "--base", "base", "--tool", "tool", "-q"],
          {o + "imported/import.json": "vergence.import/1",
           o + "imported/intrinsics.json": "vergence.rig/1"})
    # vergence board: every board type, and a Kalibr target.
    for name, args in [("charuco", ["--type", "charuco", "--size", "5x4", "--square", "0.03",
                                    "--legacy", "--first-id", "3"]),
                       ("checkerboard", ["--type", "checkerboard", "--size", "7x5", "--square", "0.02"]),
                       ("circles", ["--type", "circles", "--size", "4x3", "--square", "0.02"]),
                       ("acircles", ["--type", "asymmetric-circles", "--size", "4x5", "--square", "0.02"]),
                       ("aprilgrid", ["--type", "apriltag-grid", "--size", "3x2", "--square", "0.04",
                                      "--spacing", "0.25", "--dictionary", "tag25h9"])]:
        r.run("board " + name, ["board", *args, "-o", o + "board_" + name + ".json", "-q"],
              {o + "board_" + name + ".json": "vergence.board/1"})
    kalibr = r.out / "aprilgrid.yaml"
    kalibr.write_text("target_type: 'aprilgrid'\ntagCols: 3\ntagRows: 4\ntagSize: 0.05\ntagSpacing: 0.3\n")
    r.run("board --from-kalibr", ["board", "--from-kalibr", str(kalibr), "-o", o + "board_kalibr.json",
          "-q"], {o + "board_kalibr.json": "vergence.board/1"})
    # track-markers --board on the board's own page as the image of one pose.
    (r.out / "track_images").mkdir(exist_ok=True)
    r.run("board png", ["board", "--type", "charuco", "--size", "5x4", "--square", "0.03", "-o",
          o + "track_board.json", "--png", o + "track_images/pose00_cam0.png", "--dpi", "100", "-q"], {})
    (r.out / "track_poses.csv").write_text("x,y,z,qw,qx,qy,qz\n0.5,0,0.3,1,0,0,0\n")
    r.run("track-markers --board", ["track-markers", "--poses", o + "track_poses.csv", "--images",
          o + "track_images", "--cameras", "1", "--pattern", "pose{{NN}}_cam{{C}}.png", "--board",
          o + "track_board.json", "--points", o + "track_points.csv", "--summary",
          o + "tracking.json", "-o", o + "track_log.csv", "-q"],
          {o + "tracking.json": "vergence.tracking/1"})
    # simulate-log --board: the rendered recording folder, as import-recording writes one.
    r.run("simulate-log --board", ["simulate-log", "--true", rig, "--board", o + "track_board.json",
          "--samples", "2", "--seed", "3", "-o", o + "simulated_cell"],
          {o + "simulated_cell/import.json": "vergence.import/1",
           o + "simulated_cell/intrinsics.json": "vergence.rig/1"})
    # A batch: done.json (ok and failed), params.json, the manifest copy.
    manifest = {
        "format": "vergence.batch/1",
        "title": "schema test",
        "seed": 7,
        "defaults": {"baseline": 2},
        "experiments": [
            {"name": "cmp", "command": "compare-bounds",
             "params": {"x": "-3:3:21", "z": "0.05:6:20"}, "sweep": {"alpha": [-5, 5]},
             "expect": {"agreement": ">= 0.9"}},
            {"name": "gain", "command": "gain-bounds planar",
             "params": {"theta": [0, 0], "point": "0,0,2"},
             "zip": {"period": [0.05, 0.063], "delay": [1, 2]}},
            {"name": "bad", "command": "compare-bounds", "description": "fails: alpha = 0",
             "params": {"alpha": 0, "x": "-3:3:5", "z": "0.05:6:5"}, "timeout": 30},
        ],
    }
    mpath = r.out / "manifest.json"
    mpath.write_text(json.dumps(manifest, indent=2))
    r.documents.append(("batch manifest (test)", mpath, "vergence.batch/1"))
    # One run fails on purpose: the batch exits non-zero and still writes its done.json.
    r.run("batch", ["batch", str(mpath), "--out", o + "batch", "--jobs", "2"], {}, expect_rc=None)
    batch_dir = r.out / "batch"
    done = sorted(batch_dir.glob("*/*/done.json"))
    params = sorted(batch_dir.glob("*/*/params.json"))
    if len(done) != 5 or len(params) != 5:
        fail(f"batch: expected 5 done.json and 5 params.json, got {len(done)} and {len(params)}")
    statuses = set()
    for p in done:
        r.documents.append(("batch " + p.parent.parent.name, p, "vergence.batch-done/1"))
        try:
            statuses.add(json.loads(p.read_text()).get("status"))
        except ValueError:
            pass
    if statuses != {"ok", "failed"}:
        fail(f"batch: expected ok and failed runs, got statuses {sorted(statuses)}")
    for p in params:
        r.documents.append(("batch " + p.parent.parent.name, p, "vergence.batch-params/1"))
    for p in sorted(batch_dir.glob("*/*/summary.json")):
        tag = "vergence.compare-bounds/1" if p.parent.parent.name != "gain" else "vergence.gain-bounds/1"
        r.documents.append(("batch summary " + p.parent.parent.name, p, tag))
    r.documents.append(("batch manifest copy", batch_dir / "manifest.json", "vergence.batch/1"))
    r.documents.append(("batch report.html", batch_dir / "report.html", "vergence.batch-page/1"))
    # The paper report's committed data (vergence reproduce): claims, figures, the index page.
    paper = src / "reports" / "paper"
    r.documents.append(("reports/paper/claims.json", paper / "claims.json",
                        "vergence.paper-claims/1"))
    for p in sorted((paper / "figures").glob("*.json")):
        r.documents.append((str(p.relative_to(src)), p, "vergence.figure/1"))
    r.documents.append(("reports/paper/index.html", paper / "index.html", "vergence.paper-page/1"))
    # Committed inputs.
    for p in sorted((src / "data").rglob("*.json")):
        rel = p.relative_to(src)
        if rel.parts[1] == "experiments":
            r.documents.append((str(rel), p, "vergence.batch/1"))
        else:
            r.documents.append((str(rel), p, "vergence.rig/1"))


def read_document(path):
    text = path.read_text()
    if path.suffix == ".html":
        # An interactive page: the JSON document the page embeds.
        m = re.search(r'<script type="application/json" id="vergence-data">(.*?)</script>', text,
                      re.S)
        return json.loads(m.group(1)) if m else {}
    return json.loads(strip_comments(text) if path.name != "done.json" else text)


def semantic_errors(doc):
    """What the schemas cannot say: lengths that must agree, counts that must nest."""
    out = []
    cov = doc.get("covariance") if doc.get("format") == "vergence.rig/1" else None
    if isinstance(cov, dict):
        n = len(cov.get("parameters", []))
        m = cov.get("matrix", [])
        if len(cov.get("units", [])) != n or len(m) != n or any(len(row) != n for row in m):
            out.append(f"covariance: {n} parameters but units/matrix of other sizes")
    if "valid_points" in doc and "stable_points" in doc:
        if not doc["stable_points"] <= doc["valid_points"] <= doc["points"]:
            out.append("map summary: expected stable_points <= valid_points <= points")
    return out


def broken_variants(doc, schema):
    """(description, document) pairs that a schema able to fail must reject."""
    out = []
    d = copy.deepcopy(doc)
    d["format"] = d["format"].replace("vergence.", "vergence.x-") if "format" in d else "x"
    out.append(("format tag changed", d))
    required = [k for k in schema.get("required", []) if k != "format" and k in doc]
    if required:
        d = copy.deepcopy(doc)
        del d[required[0]]
        out.append((f"required '{required[0]}' removed", d))
        d = copy.deepcopy(doc)
        d[required[-1]] = {"not": "the right type"} if not isinstance(doc[required[-1]], dict) else "x"
        out.append((f"'{required[-1]}' of the wrong type", d))
    if schema.get("additionalProperties") is False or schema.get("unevaluatedProperties") is False:
        d = copy.deepcopy(doc)
        d["no_such_field"] = 1
        out.append(("unknown key added", d))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--binary", required=True, help="the vergence executable")
    ap.add_argument("--source-dir", default=str(pathlib.Path(__file__).resolve().parents[2]))
    ap.add_argument("--keep", help="write the outputs here (default: a temporary folder)")
    a = ap.parse_args()
    src = pathlib.Path(a.source_dir).resolve()
    schemas = load_schemas(src / "docs" / "schemas")
    formats_md = (src / "docs" / "formats.md").read_text()
    print(f"{len(schemas)} schemas in docs/schemas", flush=True)
    tags = check_schemas(schemas, src, formats_md)
    factory = make_validator_factory(schemas)

    with tempfile.TemporaryDirectory(prefix="vergence-schemas-") as tmp:
        out = pathlib.Path(a.keep or tmp).resolve()
        out.mkdir(parents=True, exist_ok=True)
        r = Runner(str(pathlib.Path(a.binary).resolve()), str(src), out)
        run_commands(r, src)

        seen, negative_done = {}, set()
        for label, path, expected in r.documents:
            if not path.is_file():
                fail(f"{label}: {path} was not written")
                continue
            try:
                doc = read_document(path)
            except ValueError as e:
                fail(f"{label}: {path} is not JSON ({e})")
                continue
            tag = doc.get("format") if isinstance(doc, dict) else None
            if tag != expected:
                fail(f"{label}: {path.name} has format {tag!r}, expected {expected!r}")
                continue
            name = tags.get(tag)
            if not name:
                fail(f"{label}: no schema for {tag}")
                continue
            errors = sorted(factory(schemas[name]).iter_errors(doc), key=lambda e: list(e.path))
            for e in errors[:5]:
                where = "/".join(str(p) for p in e.absolute_path)
                fail(f"{label}: {path.name} does not match {name} at /{where}: {e.message[:300]}")
            for msg in semantic_errors(doc):
                fail(f"{label}: {path.name}: {msg}")
            seen[tag] = seen.get(tag, 0) + 1
            if not errors and tag not in negative_done:
                negative_done.add(tag)
                for what, bad in broken_variants(doc, schemas[name]):
                    if factory(schemas[name]).is_valid(bad):
                        fail(f"{name} accepts a broken {label} document ({what})")
        for tag, name in sorted(tags.items()):
            if tag not in seen:
                fail(f"{name}: no real output of {tag} was validated")
            elif tag not in negative_done:
                fail(f"{name}: no valid document to break")
        print(f"validated {sum(seen.values())} documents of {len(seen)} formats: " +
              ", ".join(f"{t} x{n}" for t, n in sorted(seen.items())), flush=True)

    if failures:
        print(f"\n{len(failures)} failure(s)", file=sys.stderr)
        return 1
    print("all schemas valid, every output matches its schema, broken documents rejected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
