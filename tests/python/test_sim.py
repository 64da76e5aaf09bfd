"""servo and validate from Python against the vergence command."""

import numpy as np

import vergence
from conftest import PAPER_RIG, without_timing


def test_servo_fast_matches_cli(cli):
    args = ["--estimate", PAPER_RIG, "--perturb", "inward=7.45", "--start", "0.01,-0.005,0.005",
            "--goal", "0,0,0", "--gain", 0.5, "--rate", 15.873, "--latency", 0.063, "--robot",
            "ideal", "--duration", 8, "--noise-px", 0.2, "--fault", "drop@3+0.5",
            "--fault", "move@5:1.y=0.01"]
    cli.run("servo", *args, "--json", "s.json", "--csv", "s.csv", "-q")
    est = vergence.Rig.load(PAPER_RIG)
    s = vergence.servo(est.perturb("inward=7.45"), est, start=(0.01, -0.005, 0.005),
                       goal=(0, 0, 0), gain=0.5, rate=15.873, latency=0.063, robot="ideal",
                       duration=8, noise_px=0.2, faults=["drop@3+0.5", "move@5:1.y=0.01"])
    assert without_timing(s["summary"]) == without_timing(cli.json("s.json"))
    ref = cli.csv("s.csv")
    np.testing.assert_array_equal(s["t"], ref["t"])
    np.testing.assert_array_equal(s["r"], np.stack([ref["x"], ref["y"], ref["z"]], -1))
    np.testing.assert_array_equal(s["r_hat"],
                                  np.stack([ref["x_hat"], ref["y_hat"], ref["z_hat"]], -1))
    np.testing.assert_array_equal(
        s["error_px"], np.stack([ref[f"e{c}_px"] for c in ("1x", "1y", "2x", "2y")], -1))
    np.testing.assert_array_equal(s["command"], np.stack([ref["ux"], ref["uy"], ref["uz"]], -1))
    np.testing.assert_array_equal(s["measured"], ref["measured"] == 1)
    assert not s["measured"].all()  # the drop fault lost frames
    assert s["summary"]["faults"][0]["frames_affected"] > 0


def test_servo_converges_at_exact_calibration():
    est = vergence.Rig.load(PAPER_RIG)
    s = vergence.servo(est, start=(0.02, 0.01, -0.01), goal=(0, 0, 0), gain=2, robot="ideal",
                       duration=6)
    assert s["summary"]["converged"]
    assert np.linalg.norm(s["r"][-1]) < 1e-3
    assert np.linalg.norm(s["r"][0] - (0.02, 0.01, -0.01)) < 1e-12


def test_servo_images_matches_cli(cli):
    cli.run("servo", "--images", "--estimate", PAPER_RIG, "--perturb", "inward=1", "--start",
            "0.02,0.01,0.01", "--goal", "0,0,0", "--duration", 1.5, "--json", "s.json", "--csv",
            "s.csv", "-q")
    est = vergence.Rig.load(PAPER_RIG)
    s = vergence.servo(est.perturb("inward=1"), est, mode="images", start=(0.02, 0.01, 0.01),
                       goal=(0, 0, 0), duration=1.5)
    assert without_timing(s["summary"]) == without_timing(cli.json("s.json"))
    assert s["summary"]["mode"] == "images"
    np.testing.assert_array_equal(s["r"][:, 0], cli.csv("s.csv")["x"])


def test_validate_matches_cli(cli):
    cli.run("validate", "--estimate", PAPER_RIG, "--perturb", "inward=7.45", "--plane", "xz",
            "--at", 0, "--x=-0.3:0.5:9", "--z=-0.2:0.2:5", "--period", 0.063, "--delay", 1,
            "--gain", 1, "--samples", 12, "--duration", 10, "--json", "v.json", "--csv", "v.csv",
            "--threads", 1, "-q")
    est = vergence.Rig.load(PAPER_RIG)
    v = vergence.validate(est.perturb("inward=7.45"), est, x="-0.3:0.5:9", y=0, z="-0.2:0.2:5",
                          samples=12, duration=10, threads=1)
    want, got = without_timing(cli.json("v.json")), without_timing(v["summary"])
    for key in ("points", "runs", "frames", "continuous", "sampled", "agreement"):
        assert got[key] == want[key], key
    ref = cli.csv("v.csv")
    np.testing.assert_allclose(v["r"][:, 0], ref["x"], rtol=1e-8, atol=1e-15)  # CSV: %.9g
    np.testing.assert_array_equal(v["sampled_stable"], ref["sampled_stable"] == 1)
    assert len(v["observed"]) == 12
