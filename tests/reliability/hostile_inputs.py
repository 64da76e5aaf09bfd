#!/usr/bin/env python3
"""Hostile and ordinary-but-unusual inputs against the real binary.

Every case writes its input files into a scratch folder, runs one `vergence` command there and
checks:
  - the exit code: 0 for files real tools write that must work (CRLF, a UTF-8 byte-order mark,
    trailing blank lines, spaces around header names, 1e-3 / +0.5, JSON with unknown keys),
    2 for every rejection;
  - on a rejection, that stderr names what it must (the file, the line or JSON path, the
    field) and that no output was created or changed: the case's first output exists before
    the run with known content and must keep it, the others must not appear, and the folder
    holds no new file (no temporary left behind);
  - on success, that the outputs were written.
With --write-report the table (input, command, exit code, message) replaces the section
between the hostile-table markers in reports/reliability.md. Exits 1 if any case misbehaves.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

# Subprocess limits are multiplied by this (ctest sets it: 10 in the sanitized builds, where the
# binary runs up to 25 times slower; tests/CMakeLists.txt).
TIMEOUT_SCALE = float(os.environ.get("VERGENCE_TEST_TIMEOUT_SCALE", "1"))

OLD = b"previous contents\n"


def read(src, rel):
    with open(os.path.join(src, rel), "rb") as f:
        return f.read()


def board_file(binary):
    """A 7x5 ChArUco board file (vergence.board/1) written by `vergence board`."""
    d = tempfile.mkdtemp(prefix="vergence_hostile_board_")
    try:
        subprocess.run([binary, "board", "--type", "charuco", "--size", "7x5", "--square",
                        "0.035", "-o", "board.json", "-q"], cwd=d, check=True,
                       capture_output=True, timeout=120 * TIMEOUT_SCALE)
        with open(os.path.join(d, "board.json"), "rb") as f:
            return f.read()
    finally:
        shutil.rmtree(d, ignore_errors=True)


def build_cases(src, binary):
    paper = read(src, "data/rigs/paper.json")
    nominal = read(src, "data/calibration/paper_nominal.json")
    log = read(src, "data/calibration/paper_log.csv")
    log_lines = log.decode().split("\n")
    header_at = next(i for i, l in enumerate(log_lines) if l.startswith("t,"))
    head, rows = log_lines[: header_at + 1], [l for l in log_lines[header_at + 1:] if l]

    def log_with(header=None, rows_=None, sep="\n", bom=False, tail=""):
        h = list(head)
        if header is not None:
            h[-1] = header
        text = sep.join(h + (rows if rows_ is None else rows_)) + sep + tail
        return (b"\xef\xbb\xbf" if bom else b"") + text.encode()

    def row_edit(i, k, value):
        r = list(rows)
        f = r[i].split(",")
        f[k] = value
        r[i] = ",".join(f)
        return log_with(rows_=r)

    def rig_edit(fn):
        import json
        doc = json.loads(paper)
        fn(doc)
        return json.dumps(doc, indent=1).encode()

    cases = []

    def case(what, args, files=None, exit=2, names=(), outputs=(), check=None):
        """check: on success, a function of (binary, folder) that returns the problems found in
        the outputs (a list of strings)."""
        cases.append(dict(what=what, args=args, files=files or {}, exit=exit, names=list(names),
                          outputs=list(outputs), check=check))

    cal = ["calibrate", "--log", "log.csv", "--init", "nominal.json", "-o", "cal.json", "-q"]
    calf = lambda content: {"log.csv": content, "nominal.json": nominal}
    # Motion logs (calibrate --log): must work.
    case("motions: CRLF line ends", cal, calf(log_with(sep="\r\n")), 0, outputs=["cal.json"])
    case("motions: UTF-8 byte-order mark", cal, calf(log_with(bom=True)), 0, outputs=["cal.json"])
    case("motions: trailing blank lines", cal, calf(log_with(tail="\n\n  \n\n")), 0,
         outputs=["cal.json"])
    case("motions: spaces around header names", cal,
         calf(log_with(header=" t , x ,y , z,u1 , v1,u2,v2 ")), 0, outputs=["cal.json"])
    case("motions: numbers 1e-3 and +0.5", cal,
         calf(log_with(rows_=[re.sub(r"^([^,]*),", r"+\1,", rows[0])] +
                       [rows[1].replace(rows[1].split(",")[1], "1e-3", 1)] + rows[2:])), 0,
         outputs=["cal.json"])
    case("motions: extra unknown column and '#' comments", cal,
         calf(log_with(header=head[-1] + ",note",
                       rows_=[r + ",x" for r in rows[:10]] + ["# a comment"] +
                       [r + ",y" for r in rows[10:]])), 0, outputs=["cal.json"])
    # Motion logs: rejected.
    case("motions: empty file", cal, calf(b""), names=["log.csv"], outputs=["cal.json"])
    case("motions: header only", cal, calf(log_with(rows_=[])), names=["log.csv"],
         outputs=["cal.json"])
    case("motions: a row with too few fields", cal,
         calf(log_with(rows_=rows[:3] + [",".join(rows[3].split(",")[:-2])] + rows[4:])),
         names=["log.csv:%d" % (header_at + 5)], outputs=["cal.json"])
    case("motions: a row with too many fields", cal,
         calf(log_with(rows_=rows[:3] + [rows[3] + ",1"] + rows[4:])),
         names=["log.csv:%d" % (header_at + 5)], outputs=["cal.json"])
    for bad, col in (("nan", 1), ("inf", 2), ("1e999", 3), ("-inf", 0), ("abc", 1)):
        name = "txyz"[col]
        case("motions: '%s' in column %s" % (bad, name), cal, calf(row_edit(2, col, bad)),
             names=["log.csv:%d" % (header_at + 4), "'%s'" % name], outputs=["cal.json"])
    case("motions: 'inf' as a pixel", cal, calf(row_edit(2, 4, "inf")),
         names=["log.csv:%d" % (header_at + 4), "'u1'"], outputs=["cal.json"])
    case("motions: duplicate column name", cal, calf(log_with(header="t,x,y,z,u1,v1,u2,x")),
         names=["log.csv", "duplicate", "'x'"], outputs=["cal.json"])
    case("motions: v2 column missing", cal,
         calf(log_with(header="t,x,y,z,u1,v1,u2,w", rows_=rows)),
         names=["log.csv", "v2"], outputs=["cal.json"])
    case("motions: quaternion far from unit norm", cal,
         calf(b"t,x,y,z,qw,qx,qy,qz,u1,v1,u2,v2\n0,0,0,0,2,0,0,0,1,1,1,1\n"),
         names=["log.csv:2", "q"], outputs=["cal.json"])
    case("motions: a directory given as the log", cal[:2] + ["."] + cal[3:],
         {"nominal.json": nominal}, names=["."], outputs=["cal.json"])
    case("motions: missing file", cal[:2] + ["absent.csv"] + cal[3:], {"nominal.json": nominal},
         names=["absent.csv"], outputs=["cal.json"])
    case("calibrate: output inside a missing folder",
         cal[:-2] + ["missing/dir/cal.json", "-q"], calf(log), names=["missing/dir"])
    case("calibrate: --cameras with a number beyond any int",
         ["calibrate", "--log", "log.csv", "-o", "cal.json", "--cameras", "99999999999", "-q"],
         calf(log), names=["--cameras", "99999999999"], outputs=["cal.json"])

    # The robot trajectory of the clock offset (calibrate --trajectory robot.csv): the log's own
    # poses at its stamps, an identity orientation.
    traj_rows = ["%s,%s,%s,%s,1,0,0,0" % tuple(r.split(",")[:4]) for r in rows]
    traj = lambda rs: ("t,x,y,z,qw,qx,qy,qz\n" + "\n".join(rs) + "\n").encode()
    calt = lambda content, tr, offset="estimate": (
        cal + ["--trajectory", "robot.csv", "--time-offset", offset],
        {"log.csv": content, "nominal.json": nominal, "robot.csv": tr})
    a, f = calt(log, traj(traj_rows[: len(traj_rows) // 2]))
    case("trajectory: does not cover the stamps ± --max-time-offset", a, f,
         names=["log.csv:%d" % (header_at + 2), "'t'", "robot.csv", "--max-time-offset"],
         outputs=["cal.json"])
    swapped = list(traj_rows)
    swapped[5], swapped[6] = swapped[6], swapped[5]
    a, f = calt(log, traj(swapped))
    case("trajectory: stamps out of order", a, f, names=["robot.csv:8", "'t'", "increase"],
         outputs=["cal.json"])
    a, f = calt(log, traj([r.rsplit(",", 1)[0] for r in traj_rows]).replace(b",qz", b""))
    case("trajectory: column qz missing", a, f, names=["robot.csv:1", "'qz'"],
         outputs=["cal.json"])
    back = list(rows)
    t5, t6 = back[5].split(",")[0], back[6].split(",")[0]
    back[5] = t6 + back[5][len(t5):]
    back[6] = t5 + back[6][len(t6):]
    a, f = calt(log_with(rows_=back), traj(traj_rows), "0.01")
    case("trajectory: the log's stamps out of order", a, f,
         names=["log.csv:%d" % (header_at + 8), "'t'", "increase"], outputs=["cal.json"])
    a, f = calt(log, traj(traj_rows), "20ms")
    case("calibrate: --time-offset neither estimate, none nor seconds", a, f,
         names=["--time-offset", "20ms"], outputs=["cal.json"])
    case("calibrate: --time-offset estimate without --trajectory",
         cal + ["--time-offset", "estimate"], calf(log), names=["--trajectory", "robot.csv"],
         outputs=["cal.json"])

    # Simulate-log plans (motions without pixels).
    plan = ["simulate-log", "--true", "rig.json", "--plan", "plan.csv", "--seed", "1", "-o",
            "out.csv"]
    case("plan: CRLF, BOM, spaces, +0.5 and 1e-3", plan,
         {"rig.json": paper,
          "plan.csv": b"\xef\xbb\xbf x , y , z \r\n0,+0.5,1e-3\r\n0.01,0,0\r\n\r\n"}, 0,
         outputs=["out.csv"])
    case("plan: 'nan' in z", plan, {"rig.json": paper, "plan.csv": b"x,y,z\n0,0,nan\n"},
         names=["plan.csv:2", "'z'"], outputs=["out.csv"])

    # Point observations (calibrate --points).
    pts = cal + ["--points", "obs.csv"]
    case("observations: camera index out of range", pts,
         dict(calf(log), **{"obs.csv": b"idx,cam,point_id,u,v\n0,7,0,1,2\n"}),
         names=["obs.csv:2", "cam"], outputs=["cal.json"])
    case("observations: header without point_id", pts,
         dict(calf(log), **{"obs.csv": b"idx,cam,u,v\n0,0,1,2\n"}),
         names=["obs.csv:1", "point_id"], outputs=["cal.json"])

    # Rigs (stability-map rig --estimate).
    rmap = ["stability-map", "rig", "--estimate", "rig.json", "--true", "rig.json", "--plane",
            "xy", "--at", "0",
            "--x=-0.3:0.3:5", "--y=-0.2:0.2:5", "--csv", "map.csv"]
    case("rig: JSON with unknown keys", rmap,
         {"rig.json": rig_edit(lambda d: d.update(vendor={"serial": 7}) or
                               d["cameras"][0].update(note="x"))}, 0, outputs=["map.csv"])
    case("rig: CRLF line ends and a byte-order mark", rmap,
         {"rig.json": b"\xef\xbb\xbf" + paper.replace(b"\n", b"\r\n")}, 0, outputs=["map.csv"])
    case("rig: empty file", rmap, {"rig.json": b""}, names=["rig.json"], outputs=["map.csv"])
    case("rig: not JSON", rmap, {"rig.json": b"format: vergence.rig/1\n"},
         names=["rig.json:1"], outputs=["map.csv"])
    case("rig: duplicate JSON key", rmap,
         {"rig.json": paper.replace(b'"units": "m",', b'"units": "m", "units": "m",')},
         names=["rig.json", "units", "duplicate"], outputs=["map.csv"])
    case("rig: 1e999 in a matrix", rmap,
         {"rig.json": paper.replace(b"961.5", b"1e999", 1)}, names=["rig.json"],
         outputs=["map.csv"])

    def flip(d):
        d["cameras"][0]["R"][2] = [-v for v in d["cameras"][0]["R"][2]]
    case("rig: rotation with det -1", rmap, {"rig.json": rig_edit(flip)},
         names=["rig.json", "cameras[0]", "R"], outputs=["map.csv"])

    def skew(d):
        d["cameras"][1]["R"][0][0] += 1e-5
    case("rig: rotation off orthonormal by 1e-5", rmap, {"rig.json": rig_edit(skew)},
         names=["rig.json", "cameras[1]", "R"], outputs=["map.csv"])

    def singular(d):
        d["cameras"][0]["K"][1] = [0, 0, 240]
    case("rig: singular intrinsics (fy = 0)", rmap, {"rig.json": rig_edit(singular)},
         names=["rig.json", "cameras[0]", "K"], outputs=["map.csv"])

    def negf(d):
        d["cameras"][1]["K"][0][0] = -961.5
    case("rig: negative focal length", rmap, {"rig.json": rig_edit(negf)},
         names=["rig.json", "cameras[1]", "K"], outputs=["map.csv"])

    def dupname(d):
        d["cameras"][1]["name"] = "left"
    case("rig: duplicate camera names", rmap, {"rig.json": rig_edit(dupname)},
         names=["rig.json", "left"], outputs=["map.csv"])

    def same_c(d):
        d["cameras"][1]["c"] = list(d["cameras"][0]["c"])
    case("rig: two cameras at the same centre", rmap, {"rig.json": rig_edit(same_c)},
         names=["rig.json", "cameras[1]"], outputs=["map.csv"])
    case("rig: wrong format version", rmap,
         {"rig.json": paper.replace(b"vergence.rig/1", b"vergence.rig/2")},
         names=["rig.json", "format"], outputs=["map.csv"])
    case("rig: R without c", rmap, {"rig.json": rig_edit(lambda d: d["cameras"][0].pop("c"))},
         names=["rig.json", "cameras[0]"], outputs=["map.csv"])
    case("rig: a string where a number belongs", rmap,
         {"rig.json": rig_edit(lambda d: d["cameras"][0]["c"].__setitem__(1, "0.1"))},
         names=["rig.json", "cameras[0].c[1]"], outputs=["map.csv"])
    case("rig: K of 2 rows", rmap, {"rig.json": rig_edit(lambda d: d["cameras"][0]["K"].pop())},
         names=["rig.json", "cameras[0].K"], outputs=["map.csv"])
    case("rig: 3 distortion coefficients", rmap,
         {"rig.json": rig_edit(lambda d: d["cameras"][1].update(distortion=[0.1, 0, 0]))},
         names=["rig.json", "cameras[1].distortion"], outputs=["map.csv"])
    case("rig: negative image size", rmap,
         {"rig.json": rig_edit(lambda d: d["cameras"][0].update(image_size=[-640, 480]))},
         names=["rig.json", "cameras[0].image_size"], outputs=["map.csv"])
    case("rig: a directory given as the rig", rmap[:3] + [".", "--true", "."] + rmap[6:], {},
         names=["."], outputs=["map.csv"])
    case("map: output inside a missing folder", rmap[:-1] + ["no/such/map.csv"],
         {"rig.json": paper}, names=["no/such"])

    # Covariance documents (stability-map rig --covariance).
    import json
    cal_doc = json.loads(read(src, "tests/fuzz/corpus/rig_json/calibrated_std_covariance.json"))

    def cov_edit(fn):
        d = json.loads(json.dumps(cal_doc))
        fn(d["covariance"])
        return json.dumps(d).encode()
    cmap = ["stability-map", "rig", "--estimate", "cal.json", "--covariance", "cov.json",
            "--samples", "5", "--plane", "xy", "--at", "0", "--x=-0.1:0.1:3", "--y=-0.1:0.1:3",
            "--csv", "p.csv"]
    calj = json.dumps(cal_doc).encode()
    case("covariance: as calibrate writes it, with unknown keys", cmap,
         {"cal.json": calj, "cov.json": cov_edit(lambda c: c.update(comment="ok"))}, 0,
         outputs=["p.csv"])

    def asym(c):
        c["matrix"][0][1] = c["matrix"][0][0] * 0.5 + 1e-3
    case("covariance: not symmetric", cmap, {"cal.json": calj, "cov.json": cov_edit(asym)},
         names=["cov.json", "covariance.matrix"], outputs=["p.csv"])

    def negdef(c):
        c["matrix"][0][0] = -abs(c["matrix"][0][0]) - 1e-3
    case("covariance: symmetric, not positive semi-definite", cmap,
         {"cal.json": calj, "cov.json": cov_edit(negdef)},
         names=["cov.json", "covariance"], outputs=["p.csv"])
    case("covariance: fewer rows than names", cmap,
         {"cal.json": calj, "cov.json": cov_edit(lambda c: c["matrix"].pop())},
         names=["cov.json", "covariance.matrix"], outputs=["p.csv"])

    def badname(c):
        c["parameters"][0] = "middle.rx"
    case("covariance: a name of no camera", cmap,
         {"cal.json": calj, "cov.json": cov_edit(badname)},
         names=["cov.json", "middle"], outputs=["p.csv"])
    case("covariance: no covariance object", cmap, {"cal.json": calj, "cov.json": paper},
         names=["cov.json", "covariance"], outputs=["p.csv"])

    # Accuracy maps (accuracy-map --covariance, --image-margin, --noise-px).
    amap = ["accuracy-map", "--estimate", "cal.json", "--covariance", "cov.json", "--plane",
            "xy", "--at", "0", "--x=-0.1:0.1:3", "--y=-0.1:0.1:3", "--csv", "a.csv"]
    case("accuracy: covariance as calibrate writes it", amap,
         {"cal.json": calj, "cov.json": calj}, 0, outputs=["a.csv"])
    case("accuracy: a covariance name of no camera", amap,
         {"cal.json": calj, "cov.json": cov_edit(badname)},
         names=["cov.json", "middle"], outputs=["a.csv"])
    case("accuracy: --noise-px nan", amap + ["--noise-px", "nan"],
         {"cal.json": calj, "cov.json": calj}, names=["--noise-px"], outputs=["a.csv"])
    case("accuracy: --image-margin wider than half the image", amap + ["--image-margin", "1e9"],
         {"cal.json": calj, "cov.json": calj}, names=["--image-margin", "image"],
         outputs=["a.csv"])
    case("map: --image-margin=-3", rmap + ["--image-margin=-3"], {"rig.json": paper},
         names=["--image-margin", ">= 0"], outputs=["map.csv"])

    # Grids (stability-map planar).
    def pmap(x="--x=-3:3:5", z="--z=0.05:6:5"):
        return ["stability-map", "planar", "--baseline", "2", "--theta", "15,-15", x, z,
                "--csv", "map.csv"]
    case("grid: --x=-3:3:5 --z 1e-3:+6:5", pmap(z="--z=1e-3:+6:5"), {}, 0, outputs=["map.csv"])
    for spec, want, bad in (("-3:3:0", "--x", "'0'"), ("-3:3:1", "--x", "N = 1"),
                            ("3:-3:5", "--x", "MIN must be less than MAX"),
                            ("nan:3:5", "--x MIN", "nan"), ("-3:inf:5", "--x MAX", "inf"),
                            ("-3:1e999:5", "--x MAX", "1e999"), ("-3:3:2.5", "--x", "2.5"),
                            ("-3:3", "--x", "MIN:MAX:N"), ("-3:3:five", "--x N", "five")):
        case("grid: --x=%s" % spec, pmap(x="--x=" + spec), {}, names=[want, bad],
             outputs=["map.csv"])
    case("grid: 200000 x 200000 points (more than memory)",
         pmap(x="--x=-3:3:200000", z="--z=0.05:6:200000"), {}, names=["bytes", "memory"],
         outputs=["map.csv"])
    case("list: --theta 15,nan", ["stability-map", "planar", "--baseline", "2", "--theta",
                                 "15,nan", "--x=-3:3:5", "--z=0.05:6:5", "--csv", "map.csv"],
         {}, names=["--theta", "nan"], outputs=["map.csv"])

    # Recorded runs (identify-loop --log): the generic layout t,u_x,u_y,u_z,r_x,r_y,r_z of a
    # robot that moves with its commands two frames late.
    def run_log(n=60, dt=0.05, u_scale=1.0, still=False, stamps=None, sep="\n", bom=False,
                header="t,u_x,u_y,u_z,r_x,r_y,r_z", edit=None):
        import math
        u = [(0.01 * u_scale * math.sin(0.3 * i), 0.01 * u_scale * math.cos(0.2 * i), 0.0)
             for i in range(n)]
        r, pos = [], [0.0, 0.0, 0.0]
        for i in range(n):
            r.append(tuple(pos))
            if i >= 2 and not still:
                pos = [pos[k] + dt * u[i - 2][k] for k in range(3)]
        t = stamps or [i * dt for i in range(n)]
        lines = [header] + ["%r,%r,%r,%r,%r,%r,%r" % ((t[i],) + u[i] + r[i]) for i in range(n)]
        if edit:
            lines = edit(lines)
        return (b"\xef\xbb\xbf" if bom else b"") + (sep.join(lines) + sep).encode()

    ident = ["identify-loop", "--log", "run.csv", "--json", "loop.json"]
    case("run log: CRLF line ends and a byte-order mark", ident,
         {"run.csv": run_log(sep="\r\n", bom=True)}, 0, outputs=["loop.json"])
    case("run log: too few frames", ident, {"run.csv": run_log(n=8)},
         names=["run.csv", "too few frames", "at least 20"], outputs=["loop.json"])
    case("run log: no excitation (every command zero)", ident,
         {"run.csv": run_log(u_scale=0.0)}, names=["run.csv", "every command is zero"],
         outputs=["loop.json"])
    case("run log: the robot never moved", ident, {"run.csv": run_log(still=True)},
         names=["run.csv", "does not follow the commands"], outputs=["loop.json"])
    stamps = [i * 0.05 for i in range(60)]
    stamps[30], stamps[31] = stamps[31], stamps[30]
    case("run log: time stamps out of order", ident, {"run.csv": run_log(stamps=stamps)},
         names=["run.csv:33", "out of order"], outputs=["loop.json"])
    uneven = [i * 0.05 + (0.02 if i >= 20 else 0.0) for i in range(60)]
    case("run log: a period that varies", ident, {"run.csv": run_log(stamps=uneven)},
         names=["run.csv:22", "--period-tolerance"], outputs=["loop.json"])
    case("run log: a command that is not a number", ident,
         {"run.csv": run_log(edit=lambda l: l[:5] + [l[5].replace(",", ",x", 1)] + l[6:])},
         names=["run.csv:6", "u_x"], outputs=["loop.json"])
    case("run log: no r_z column", ident, {"run.csv": run_log(header="t,u_x,u_y,u_z,r_x,r_y,q")},
         names=["run.csv:1", "r_z"], outputs=["loop.json"])

    # The identified loop (--loop loop.json) in an analysis: a document identify-loop wrote,
    # then hostile edits of it.
    import json as _json
    loop_doc = {"format": "vergence.loop/1", "period_s": 0.054, "servo_rate_hz": 0,
                "model": "delay", "fit": {"model": "delay", "delay": {"s": 0.063},
                                          "gain": {"value": 1.0}},
                "model_selection": {"richer_warranted": False}}

    def loop_json(**edits):
        d = _json.loads(_json.dumps(loop_doc))
        for path, value in edits.items():
            node = d
            keys = path.split("__")
            for k in keys[:-1]:
                node = node[k]
            node[keys[-1]] = value
        return _json.dumps(d).encode()

    gb = ["gain-bounds", "rig", "--estimate", "rig.json", "--perturb", "inward=2", "--point",
          "0,0,0", "--loop", "loop.json", "--json", "gain.json"]
    case("loop: a document identify-loop writes", gb, {"rig.json": paper, "loop.json": loop_json()},
         0, outputs=["gain.json"])
    case("loop: not JSON", gb, {"rig.json": paper, "loop.json": b"{\"format\": "},
         names=["loop.json"], outputs=["gain.json"])
    case("loop: another format", gb,
         {"rig.json": paper, "loop.json": loop_json(format="vergence.rig/1")},
         names=["loop.json", "format"], outputs=["gain.json"])
    case("loop: a negative delay", gb,
         {"rig.json": paper, "loop.json": loop_json(fit__delay__s=-0.01)},
         names=["loop.json", "fit.delay.s"], outputs=["gain.json"])
    case("loop: a richer fit without its model selection", gb,
         {"rig.json": paper, "loop.json": loop_json(fit__model="second-order",
                                                    model_selection={})},
         names=["loop.json", "richer_warranted"], outputs=["gain.json"])
    case("loop: with --period", gb + ["--period", "0.05"],
         {"rig.json": paper, "loop.json": loop_json()}, names=["--loop", "--period"],
         outputs=["gain.json"])

    # Perturbations.
    pert = lambda spec: rmap[:4] + ["--perturb", spec] + rmap[6:]
    case("perturb: left.roll=+0.5,inward=1e-3", pert("left.roll=+0.5,inward=1e-3"),
         {"rig.json": paper}, 0, outputs=["map.csv"])
    for spec, want in (("middle.yaw=1", "middle"), ("left.spin=1", "spin"),
                       ("left.yaw=nan", "left.yaw"), ("left.f=0", "f"),
                       ("99999999999999999999.yaw=1", "99999999999999999999"),
                       ("left.yaw", "left.yaw")):
        case("perturb: %s" % spec, pert(spec), {"rig.json": paper}, names=["--perturb", want],
             outputs=["map.csv"])

    # Margins.
    marg = lambda family, region, *extra: ["margin", "--planar", "2", "--family", family,
                                           "--region", region, "--json", "m.json", *extra]
    case("margin: region points CSV with BOM, CRLF, spaces", marg("inward", "points:pts.csv"),
         {"pts.csv": b"\xef\xbb\xbf x , z \r\n0,6\r\n+0.5,5\r\n\r\n"}, 0, outputs=["m.json"])
    case("margin: unknown family", marg("inwrad", "point:0,6"), {}, names=["inwrad", "inward"],
         outputs=["m.json"])
    case("margin: region box of 1e24 points",
         ["margin", "--estimate", "rig.json", "--family", "inward", "--region",
          "x=0:1:100000000,y=0:1:100000000,z=0:1:100000000", "--json", "m.json"],
         {"rig.json": paper}, names=["region", "1e+24"], outputs=["m.json"])
    case("margin: disc with 2 region samples", marg("inward", "disc:0,3,1", "--region-samples",
                                                    "2"), {}, names=["disc", "2 region samples"],
         outputs=["m.json"])
    case("margin: region points CSV with 'inf'", marg("inward", "points:pts.csv"),
         {"pts.csv": b"x,z\n0,6\n0,inf\n"}, names=["pts.csv:3", "z"], outputs=["m.json"])
    case("margin: region points file missing", marg("inward", "points:absent.csv"), {},
         names=["absent.csv"], outputs=["m.json"])

    # Servo faults.
    servo = lambda fault: ["servo", "--estimate", "rig.json", "--perturb", "inward=0", "--start", "0.01,0,0", "--goal",
                           "0,0,0", "--duration", "1", "--fault", fault, "--json", "s.json"]
    for spec, want in (("jolt@1:1.y=0.01", "jolt"), ("drop@1", "drop@1"),
                       ("drop@1+0.5:2", "P"), ("spike@1+0.5:-0.1", "spike"),
                       ("move@-1:1.y=0.01", "time"), ("move@1:left.spin=1", "spin")):
        case("servo: --fault %s" % spec, servo(spec), {"rig.json": paper},
             names=["fault", want], outputs=["s.json"])

    # Batch manifests.
    batch = ["batch", "m.json", "--out", "runs", "-q"]
    good = (b'{"experiments": [{"name": "a", "command": "compare-bounds", "params": '
            b'{"baseline": 2, "alpha": 10, "x": "-3:3:5", "z": "0.05:6:5"}}]}')
    case("manifest: CRLF and // comments", ["batch", "m.json", "--out", "runs", "-q"],
         {"m.json": b"// a comment\r\n" + good.replace(b", ", b",\r\n")}, 0,
         outputs=["runs/results.csv"])
    case("manifest: not JSON", batch, {"m.json": b"{experiments: []}"}, names=["m.json:1"])
    case("manifest: duplicate key", batch,
         {"m.json": good.replace(b'"alpha": 10', b'"alpha": 10, "alpha": 11')},
         names=["m.json", "experiments[0].params.alpha", "duplicate"])
    case("manifest: unknown command", batch,
         {"m.json": good.replace(b"compare-bounds", b"compare-bound")},
         names=["m.json", "experiments[0].command", "compare-bounds"])
    case("manifest: unknown top-level key", batch,
         {"m.json": good.replace(b'{"experiments"', b'{"experiment": 1, "experiments"')},
         names=["m.json", "experiment"])
    case("manifest: sweep expanding past 100000 runs", batch,
         {"m.json": good.replace(b'"baseline": 2, "alpha": 10, ', b'').replace(
             b'}}]}', b'}, "sweep": {"alpha": {"from": 1, "to": 1000, "step": 1}, '
                      b'"baseline": {"from": 1, "to": 1000, "step": 1}}}]}')},
         names=["m.json", "100000", "--max-runs"])
    case("manifest: ${var} never defined", batch,
         {"m.json": good.replace(b'"z": "0.05:6:5"', b'"z": "0.05:${top}:5"')},
         names=["m.json", "experiments[0].params.z", "top"])
    case("manifest: two experiments of one name", batch,
         {"m.json": good.replace(b']}', b', ' + good[17:-2] + b']}')},
         names=["m.json", "experiments[1].name"])
    case("manifest: an output option set as a parameter", batch,
         {"m.json": good.replace(b'"alpha": 10', b'"alpha": 10, "json": "x.json"')},
         names=["m.json", "experiments[0].params.json"])
    case("batch: --shard 4294967297/4294967298", batch + ["--shard", "4294967297/4294967298"],
         {"m.json": good}, names=["--shard"])
    # Recordings (import-recording): small MCAP files by @mcap/core
    # (tests/recording/make_hostile_recordings.py), cut and patched here; nothing may be left
    # of the output folder.
    base = read(src, "tests/reliability/recordings/base.mcap")

    def chunk(data):
        """The first Chunk record's offset (opcode 0x06) among the top-level records."""
        at = 8
        while data[at] != 0x06:
            at += 9 + int.from_bytes(data[at + 1:at + 9], "little")
        return at

    at = chunk(base)
    crc = bytearray(base)
    crc[at + 9 + 24] ^= 0xFF  # uncompressed_crc after start, end, uncompressed size
    comp = bytearray(base)
    name = comp.index(b"zstd", at)
    comp[name:name + 4] = b"brot"
    imp = ["import-recording", "rec.mcap", "-o", "out", "--base", "base", "--tool", "tool", "-q"]
    case("recording: MCAP cut off inside a chunk", imp, {"rec.mcap": base[:at + 200]},
         names=["rec.mcap", "cut off", "--allow-truncated"])
    case("recording: MCAP chunk CRC mismatch", imp, {"rec.mcap": bytes(crc)},
         names=["rec.mcap", "byte 49", "uncompressed_crc mismatch"])
    case("recording: MCAP chunk of an unknown compression", imp, {"rec.mcap": bytes(comp)},
         names=["rec.mcap", "brot"])
    case("recording: a camera topic the file lacks", imp + ["--camera", "c=/cam/imag"],
         {"rec.mcap": base}, names=["rec.mcap", "'/cam/imag'", "did you mean '/cam/image'"])
    case("recording: tool frame not reachable from the base",
         imp[:-2] + ["wheel", "-q"], {"rec.mcap": base},
         names=["rec.mcap", "'wheel' is not reachable", "connected to 'base': 'base', 'mount'"])
    case("recording: unknown image encoding", imp,
         {"rec.mcap": read(src, "tests/reliability/recordings/bad_encoding.mcap")},
         names=["rec.mcap", "/cam/image", "byte offset", "'mono9'", "did you mean 'mono8'"])
    case("recording: image stamps going backwards", imp,
         {"rec.mcap": read(src, "tests/reliability/recordings/backwards.mcap")},
         names=["rec.mcap", "/cam/image", "byte offset", "stamps go backwards"])
    case("recording: image folder with a bad poses.csv",
         ["import-recording", "rec", "-o", "out", "-q"],
         {"rec/poses.csv": b"t,x,y,z,qw,qx,qy,qz\n100,0,0,0,1,0,0,0\n101,0,0,zero,1,0,0,0\n",
          "rec/cam/100000000000.png": read(src, "data/real/images/pose00_cam0.jpg")},
         names=["rec/poses.csv:3:9", "column 'z'", "'zero'"])
    case("recording: a good MCAP imports", imp, {"rec.mcap": base}, 0,
         outputs=["out/import.json", "out/motions.csv", "out/intrinsics.json"])
    # Camera names with XML's markup characters, written as XML: the files parse (Python's
    # xml.etree.ElementTree, not vergence's reader), hold the names, and read back.
    marked = ['a&b<"c>', "d'e&amp;f"]

    def named(doc):
        for cam, name in zip(doc["cameras"], marked):
            cam["name"] = name

    def xml_keeps_names(out, attribute):
        def check(binary, d):
            import json
            import xml.etree.ElementTree as ET
            try:
                root = ET.parse(os.path.join(d, out)).getroot()
            except ET.ParseError as e:
                return ["%s is not XML that ElementTree reads: %s" % (out, e)]
            values = [e.get(attribute[1]) or "" for e in root.iter(attribute[0])]
            problems = ["no <%s %s> holds %r" % (attribute[0], attribute[1], n) for n in marked
                        if not any(n in v for v in values)]
            p = subprocess.run([binary, "convert", out, "back.json", "-q"], cwd=d,
                               capture_output=True, timeout=120 * TIMEOUT_SCALE)
            if p.returncode != 0:
                return problems + ["vergence does not read %s back: %s" % (
                    out, p.stderr.decode(errors="replace").strip())]
            back = [c["name"] for c in json.load(open(os.path.join(d, "back.json")))["cameras"]]
            if back != marked:
                problems.append("names read back from %s: %r" % (out, back))
            return problems
        return check

    for out, attribute in (("rig.urdf", ("link", "name")), ("rig.launch", ("node", "name"))):
        case("convert: camera names holding & < > \" ' to %s" % out,
             ["convert", "rig.json", out, "-q"], {"rig.json": rig_edit(named)}, 0,
             outputs=[out], check=xml_keeps_names(out, attribute))

    # Board files (calibrate --board, without robot poses: the board file is read first).
    import json
    board = board_file(binary)
    nobot = ["calibrate", "--board", "board.json", "--points", "pts.csv", "--no-robot", "--init",
             "paper.json", "-o", "cal.json", "-q"]
    # Four board points of one image in both cameras (ids of the board).
    one_image = b"idx,cam,point_id,u,v\n" + b"".join(
        b"0,%d,%d,%d,%d\n" % (c, j, 100 + 20 * j, 200 + c) for c in (0, 1) for j in range(4))

    def nobotf(board_bytes, points=one_image):
        return {"board.json": board_bytes, "pts.csv": points, "paper.json": paper}

    def board_edit(fn):
        doc = json.loads(board)
        fn(doc)
        return json.dumps(doc, indent=1).encode()
    case("board: empty file", nobot, nobotf(b""), names=["board.json"], outputs=["cal.json"])
    case("board: not JSON", nobot, nobotf(b"type: charuco\n"), names=["board.json:1"],
         outputs=["cal.json"])
    case("board: wrong format version", nobot,
         nobotf(board.replace(b"vergence.board/1", b"vergence.board/2")),
         names=["board.json", "format"], outputs=["cal.json"])

    def moved_point(d):
        d["points"][3]["xyz"][0] += 0.001
    case("board: a point 1 mm off the board's parameters", nobot,
         nobotf(board_edit(moved_point)), names=["board.json", "points"], outputs=["cal.json"])
    case("board: negative square", nobot,
         nobotf(board_edit(lambda d: d.update(square=-0.035))), names=["board.json", "square"],
         outputs=["cal.json"])
    case("board points: an id that is not the board's", nobot,
         nobotf(board, one_image + b"0,0,999,5,5\n"),
         names=["pts.csv:10", "999", "board.json", "0..23"], outputs=["cal.json"])
    case("board points: one image, intrinsics refined", nobot, nobotf(board),
         names=["pts.csv", "sees the board in only 1 pose", "--refine"], outputs=["cal.json"])
    case("calibrate --no-robot with a --log", nobot + ["--log", "log.csv"],
         dict(nobotf(board), **{"log.csv": log}), names=["--log", "--no-robot"],
         outputs=["cal.json"])

    # Kalibr target files (vergence board --from-kalibr).
    # Imported recording folders (track-markers --recording): the tables are read before any
    # image, so a folder without images shows what is refused.
    trk = ["track-markers", "--board", "board.json", "--recording", "rec", "-o", "log.csv",
           "--points", "pts.csv", "-q"]
    rec_motions = b"t,x,y,z,qw,qx,qy,qz\n0,0,0,1,1,0,0,0\n0.1,0.01,0,1,1,0,0,0\n"
    rec_import = b'{"format": "vergence.import/1", "cameras": [{"name": "left"}]}'

    def recf(import_json=rec_import, images=b"row,camera,t,file\n0,left,0,images/0.png\n"):
        return {"board.json": board, "rec/import.json": import_json,
                "rec/motions.csv": rec_motions, "rec/images.csv": images}
    case("recording folder: a camera listed twice in import.json", trk,
         recf(b'{"format": "vergence.import/1", "cameras": [{"name": "left"}, {"name": "left"}]}'),
         names=["import.json", "'left' is listed twice"], outputs=["pts.csv", "log.csv"])
    case("recording folder: an absolute image file", trk,
         recf(images=b"row,camera,t,file\n0,left,0,/etc/hostname\n"),
         names=["images.csv:2", "column 'file'", "relative"], outputs=["pts.csv", "log.csv"])
    case("recording folder: an image file outside the folder", trk,
         recf(images=b"row,camera,t,file\n0,left,0,images/../../x.png\n"),
         names=["images.csv:2", "'..'"], outputs=["pts.csv", "log.csv"])
    case("recording folder: a row past the end of motions.csv", trk,
         recf(images=b"row,camera,t,file\n2,left,0,images/0.png\n"),
         names=["images.csv:2", "column 'row'", "0..1"], outputs=["pts.csv", "log.csv"])
    kal = ["board", "--from-kalibr", "target.yaml", "-o", "board.json", "-q"]
    grid = (b"target_type: 'aprilgrid'\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\n"
            b"tagSpacing: 0.3\n")
    case("Kalibr target: aprilgrid", kal, {"target.yaml": grid}, 0, outputs=["board.json"])
    case("Kalibr target: CRLF line ends and a comment", kal,
         {"target.yaml": b"# printed A0\r\n" + grid.replace(b"\n", b"\r\n")}, 0,
         outputs=["board.json"])
    case("Kalibr target: empty file", kal, {"target.yaml": b""}, names=["target.yaml"],
         outputs=["board.json"])
    case("Kalibr target: unknown target_type", kal,
         {"target.yaml": grid.replace(b"aprilgrid", b"ringgrid")},
         names=["target.yaml", "target_type"], outputs=["board.json"])
    case("Kalibr target: tagSize missing", kal,
         {"target.yaml": grid.replace(b"tagSize: 0.088\n", b"")},
         names=["target.yaml", "tagSize"], outputs=["board.json"])
    case("Kalibr target: negative tagSize", kal,
         {"target.yaml": grid.replace(b"0.088", b"-0.088")}, names=["target.yaml", "tagSize"],
         outputs=["board.json"])
    case("Kalibr target: tagCols not a number", kal,
         {"target.yaml": grid.replace(b"tagCols: 6", b"tagCols: six")},
         names=["target.yaml", "tagCols"], outputs=["board.json"])
    return cases


def run_case(binary, c, keep_dir=None):
    d = tempfile.mkdtemp(prefix="vergence_hostile_")
    try:
        for name, content in c["files"].items():
            os.makedirs(os.path.dirname(os.path.join(d, name)), exist_ok=True)
            with open(os.path.join(d, name), "wb") as f:
                f.write(content)
        rejected = c["exit"] != 0
        outputs = c["outputs"]
        if rejected and outputs:
            os.makedirs(os.path.dirname(os.path.join(d, outputs[0])) or d, exist_ok=True)
            with open(os.path.join(d, outputs[0]), "wb") as f:
                f.write(OLD)
        before = set()
        for root, _, files in os.walk(d):
            before |= {os.path.relpath(os.path.join(root, f), d) for f in files}
        p = subprocess.run([binary] + c["args"], cwd=d, capture_output=True,
                           timeout=120 * TIMEOUT_SCALE)
        err = p.stderr.decode(errors="replace")
        problems = []
        if p.returncode != c["exit"]:
            problems.append("exit %d, expected %d" % (p.returncode, c["exit"]))
        after = set()
        for root, _, files in os.walk(d):
            after |= {os.path.relpath(os.path.join(root, f), d) for f in files}
        if rejected:
            if not err.strip():
                problems.append("no message")
            for n in c["names"]:
                if n not in err:
                    problems.append("message does not name %r" % n)
            if outputs:
                with open(os.path.join(d, outputs[0]), "rb") as f:
                    if f.read() != OLD:
                        problems.append("%s was changed" % outputs[0])
            new = sorted(after - before)
            if new:
                problems.append("files left behind: %s" % ", ".join(new))
        else:
            for o in outputs:
                if not os.path.isfile(os.path.join(d, o)):
                    problems.append("%s not written" % o)
            if c["check"] and not problems:
                problems += c["check"](binary, d)
        first = next((l for l in err.splitlines() if l.strip()), "")
        return p.returncode, first.replace(d + "/", "").replace(d, "."), problems
    finally:
        shutil.rmtree(d, ignore_errors=True)


def md_escape(s):
    return s.replace("|", "\\|").replace("`", "'")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--write-report", action="store_true",
                    help="rewrite the table in reports/reliability.md")
    a = ap.parse_args()
    a.binary = os.path.abspath(a.binary)
    cases = build_cases(a.source_dir, a.binary)
    rows, failures = [], 0
    for i, c in enumerate(cases, 1):
        code, message, problems = run_case(a.binary, c)
        status = "ok" if not problems else "FAIL: " + "; ".join(problems)
        if problems:
            failures += 1
            print("case %d (%s): %s\n  vergence %s\n  %s" % (i, c["what"], status,
                                                          " ".join(c["args"]), message))
        cmd = "vergence " + " ".join(c["args"])
        rows.append("| %d | %s | `%s` | %d | %s |" % (
            i, md_escape(c["what"]), md_escape(cmd if len(cmd) < 110 else cmd[:107] + "..."),
            code, md_escape(message if len(message) < 220 else message[:217] + "...")))
    print("%d cases, %d misbehave (%d must work, %d must be rejected)" % (
        len(cases), failures, sum(c["exit"] == 0 for c in cases),
        sum(c["exit"] != 0 for c in cases)))
    if a.write_report:
        path = os.path.join(a.source_dir, "reports/reliability.md")
        text = open(path).read()
        begin, end = "<!-- hostile-table:begin -->", "<!-- hostile-table:end -->"
        table = "\n".join([begin, "", "| # | input | command | exit | message (first line) |",
                           "|---|---|---|---|---|"] + rows + ["", end])
        if begin in text:
            text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: table, text,
                          flags=re.S)
        else:
            text = text.rstrip("\n") + "\n\n" + table + "\n"
        open(path, "w").write(text)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
