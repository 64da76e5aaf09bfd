"""calibrate from Python (a log file and NumPy arrays) against `vergence calibrate`."""

import csv

import numpy as np
import pytest

import vergence
from conftest import CALIBRATION, REAL, without_timing


def read_motions(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    col = {h: np.array([float(r[i]) if r[i] != "" else np.nan for r in body])
           for i, h in enumerate(header)}
    return col


# The same library call, but a solve inside a long-lived process may differ from the CLI's in
# the last bits (seen: 1e-13 relative in a covariance entry on the second call in one
# process, never between CLI runs, which are bit-identical): compare to a few ulps' worth.
SAME = dict(rtol=1e-9, atol=1e-18)


def same_rig(a, b):
    assert len(a) == len(b)
    for ca, cb in zip(a.cameras, b.cameras):
        np.testing.assert_allclose(ca.R, cb.R, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ca.c, cb.c, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(ca.K, cb.K)


def test_log_file_matches_cli(calibrated):
    r = vergence.calibrate(log=str(CALIBRATION / "paper_log.csv"),
                           init=str(CALIBRATION / "paper_nominal.json"))
    cli_rig = vergence.Rig.load(calibrated.path("cal.json"))
    same_rig(r["rig"], cli_rig)
    doc = calibrated.json("cal.json")
    assert r["parameters"] == doc["covariance"]["parameters"]
    assert r["units"] == doc["covariance"]["units"]
    np.testing.assert_allclose(r["covariance"], np.array(doc["covariance"]["matrix"]), **SAME)
    want = without_timing(calibrated.json("report.json"))
    got = without_timing(r["report"])
    assert got["warnings"] == want["warnings"]
    for got_cam, want_cam in zip(got["cameras"], want["cameras"]):
        assert got_cam["samples_used"] == want_cam["samples_used"]
        assert got_cam["samples_rejected"] == want_cam["samples_rejected"]
        assert got_cam["rms_px"] == pytest.approx(want_cam["rms_px"], rel=1e-9)
        np.testing.assert_allclose(got_cam["c"], want_cam["c"], rtol=1e-12)
    # The covariance is a covariance: symmetric, positive definite.
    np.testing.assert_allclose(r["covariance"], r["covariance"].T, rtol=0, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(r["covariance"]) > 0)


def test_real_recording_from_arrays_matches_cli(cli):
    """The real recording (data/real): three cameras, orientations, the tool offset."""
    cli.run("calibrate", "--log", REAL / "motions.csv", "--init", REAL / "intrinsics.json",
            "-o", "real.json", "--report", "real_report.json", "-q")
    m = read_motions(REAL / "motions.csv")
    positions = np.stack([m["x"], m["y"], m["z"]], -1)
    orientations = np.stack([m["qw"], m["qx"], m["qy"], m["qz"]], -1)
    pixels = np.stack([m[f"{a}{i}"] for i in (1, 2, 3) for a in ("u", "v")], -1)
    init = vergence.Rig.load(str(REAL / "intrinsics.json"), require_extrinsics=False)
    r = vergence.calibrate(positions, orientations, pixels, init=init)
    same_rig(r["rig"], vergence.Rig.load(cli.path("real.json")))
    np.testing.assert_allclose(r["covariance"],
                               np.array(cli.json("real.json")["covariance"]["matrix"]), **SAME)
    rep = r["report"]
    np.testing.assert_allclose([c["rms_px"] for c in rep["cameras"]],
                               [c["rms_px"] for c in cli.json("real_report.json")["cameras"]],
                               rtol=1e-9)
    assert all(c["rms_px"] < 1 for c in rep["cameras"])  # the data's own check
    assert "tool.x" in r["parameters"]


def test_several_points_from_arrays_match_the_points_file(cli):
    cli.run("calibrate", "--log", REAL / "motions.csv", "--points", REAL / "observations.csv",
            "--init", REAL / "intrinsics.json", "-o", "pts.json", "-q")
    m = read_motions(REAL / "motions.csv")
    obs = np.loadtxt(REAL / "observations.csv", delimiter=",", skiprows=1)
    r = vergence.calibrate(np.stack([m["x"], m["y"], m["z"]], -1),
                           np.stack([m["qw"], m["qx"], m["qy"], m["qz"]], -1), obs,
                           init=str(REAL / "intrinsics.json"))
    same_rig(r["rig"], vergence.Rig.load(cli.path("pts.json")))
    tools = np.array(r["rig_document"]["tool_points"])
    assert tools.shape == (4, 3)
    side = np.linalg.norm(tools - np.roll(tools, 1, axis=0), axis=1)
    assert np.all(np.abs(side - 0.04) < 0.01)  # the marker is a square of about 4 cm


def test_bad_arrays_raise_input_error():
    with pytest.raises(vergence.InputError, match="positions"):
        vergence.calibrate(np.zeros((5, 2)), None, np.zeros((5, 4)))
    with pytest.raises(vergence.InputError, match="unit norm"):
        vergence.calibrate(np.zeros((3, 3)), np.ones((3, 4)), np.zeros((3, 2)))
