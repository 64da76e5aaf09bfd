"""Maps, closed loop, bounds and margins from Python against the vergence command (same
inputs, identical numbers) and against independent NumPy references."""

import numpy as np
import pytest

import vergence
from conftest import PAPER_RIG, without_timing

REDUCTIONS = ["drop1", "drop2", "drop3", "drop4", "position", "full"]


def flat(a):
    return np.asarray(a).reshape(-1)


def eig_columns(csv, dim):
    return np.stack([csv[f"eig{k + 1}_re"] + 1j * csv[f"eig{k + 1}_im"] for k in range(dim)], -1)


def test_planar_map_matches_cli(cli):
    cli.run("stability-map", "planar", "--baseline", 2, "--theta", "12,-7", "--est-theta", "1,2",
            "--x=-3:3:61", "--z", "0.05:6:57", "--csv", "m.csv", "--json", "m.json", "-q")
    m = vergence.stability_map(vergence.Planar(2, (12, -7), est_theta_deg=(1, 2)),
                               x="-3:3:61", z="0.05:6:57", eigenvalues=True, threads=1)
    ref = cli.csv("m.csv")
    assert m["shape"] == (57, 1, 61)
    np.testing.assert_array_equal(flat(m["valid"]), ref["valid"] == 1)
    np.testing.assert_array_equal(flat(m["stable"]), ref["stable"] == 1)
    np.testing.assert_array_equal(m["eigenvalues"].reshape(-1, 2), eig_columns(ref, 2))
    np.testing.assert_array_equal(np.repeat(m["z"], 61), ref["z"])
    np.testing.assert_array_equal(np.tile(m["x"], 57), ref["x"])
    want = without_timing(cli.json("m.json"))
    got = without_timing(m["summary"])
    for key in ("points", "valid_points", "stable_points", "stable_fraction", "grid", "format"):
        assert got[key] == want[key], key


@pytest.mark.parametrize("reduction", REDUCTIONS)
def test_rig_plane_map_matches_cli(cli, reduction):
    cli.run("stability-map", "rig", "--estimate", PAPER_RIG, "--perturb", "inward=5,1.roll=2",
            "--projection", reduction, "--plane", "xy", "--at", 0.02, "--x=-0.3:0.6:31",
            "--y=-0.4:0.4:23", "--model", "sampled", "--gain", 2, "--delay", 2,
            "--csv", "m.csv", "--json", "m.json", "-q")
    est = vergence.Rig.load(PAPER_RIG)
    m = vergence.stability_map(est.perturb("inward=5,1.roll=2"), est, x="-0.3:0.6:31",
                               y=(-0.4, 0.4, 23), z=0.02, reduction=reduction, model="sampled",
                               gain=2, delay=2, threads=1)
    ref = cli.csv("m.csv")
    assert m["shape"] == (1, 23, 31)
    for col in ("valid", "stable", "disc_stable"):
        np.testing.assert_array_equal(flat(m[col]), ref[col] == 1, err_msg=col)
    np.testing.assert_array_equal(m["eigenvalues"].reshape(-1, 3), eig_columns(ref, 3))
    np.testing.assert_array_equal(flat(m["max_root_modulus"]), ref["max_root_modulus"])
    want, got = without_timing(cli.json("m.json")), without_timing(m["summary"])
    for key in ("points", "valid_points", "stable_points", "stable_fraction", "sampled", "grid"):
        assert got[key] == want[key], key
    # The perturbed rig is the CLI's --perturb result, number for number.
    assert got["inputs"]["truth"]["cameras"] == want["inputs"]["truth"]["cameras"]


def test_volume_map_matches_cli(cli):
    cli.run("stability-map", "rig", "--estimate", PAPER_RIG, "--perturb", "inward=7",
            "--volume", "--x=-0.2:0.2:9", "--y=-0.2:0.2:7", "--z=-0.2:0.2:5", "--csv", "v.csv",
            "-q")
    est = vergence.Rig.load(PAPER_RIG)
    m = vergence.stability_map(est.perturb("inward=7"), est, x="-0.2:0.2:9", y="-0.2:0.2:7",
                               z="-0.2:0.2:5")
    ref = cli.csv("v.csv")
    assert m["stable"].shape == (5, 7, 9)
    np.testing.assert_array_equal(flat(m["stable"]), ref["stable"] == 1)
    np.testing.assert_array_equal(flat(m["valid"]), ref["valid"] == 1)
    assert "eigenvalues" not in m  # only when asked


def test_probability_map_matches_cli(calibrated):
    cal = calibrated.path("cal.json")
    calibrated.run("stability-map", "rig", "--estimate", cal, "--covariance", cal, "--samples",
                   40, "--seed", 3, "--plane", "xz", "--at", 0, "--x=-0.2:0.2:15",
                   "--z=-0.2:0.2:11", "--model", "sampled", "--gain", 15.8, "--csv", "p.csv",
                   "--json", "p.json", "-q")
    est = vergence.Rig.load(cal)
    m = vergence.stability_map(est, x="-0.2:0.2:15", y=0, z="-0.2:0.2:11", covariance=cal,
                               samples=40, seed=3, model="sampled", gain=15.8)
    ref = calibrated.csv("p.csv")
    np.testing.assert_array_equal(flat(m["p_stable"]), ref["p_stable"])
    np.testing.assert_array_equal(flat(m["p_disc_stable"]), ref["p_disc_stable"])
    # Near the gain limit 1/T the draws disagree: probabilities strictly between 0 and 1.
    assert np.any((m["p_disc_stable"] > 0) & (m["p_disc_stable"] < 1))
    want = calibrated.json("p.json")["probability"]
    got = m["summary"]["probability"]
    assert got["mean_p_stable"] == want["mean_p_stable"]
    assert got["max_standard_error"] == want["max_standard_error"]
    # The same from a Covariance object.
    cov = vergence.Covariance.load(cal)
    m2 = vergence.stability_map(est, x="-0.2:0.2:15", y=0, z="-0.2:0.2:11", covariance=cov,
                                samples=40, seed=3)
    np.testing.assert_array_equal(m2["p_stable"], m["p_stable"])


@pytest.mark.parametrize("reduction", REDUCTIONS)
def test_exact_calibration_gives_identity(reduction):
    est = vergence.Rig.load(PAPER_RIG)
    rng = np.random.default_rng(4)
    for r in rng.uniform(-0.1, 0.1, size=(20, 3)):
        cl = vergence.closed_loop(est, est, r, reduction=reduction)
        assert cl["valid"]
        np.testing.assert_allclose(cl["M"], np.eye(3), atol=1e-9)
        np.testing.assert_allclose(cl["eigenvalues"], np.ones(3), atol=1e-9)
        np.testing.assert_allclose(cl["r_hat"], r, atol=1e-12)
    planar = vergence.Planar(2.0)
    for x, z in [(0.0, 1.0), (1.3, 2.5), (-2.0, 0.4)]:
        cl = vergence.closed_loop(planar, r=(x, 0, z))
        np.testing.assert_allclose(cl["M"], np.eye(2), atol=1e-12)


def test_closed_loop_matches_a_numpy_reference():
    """M = J(r; q) J(r_hat; q_hat)^-1 for drop4, built from vergence.g and vergence.J_g and
    NumPy's own solve and eigensolver."""
    est = vergence.Rig.load(PAPER_RIG)
    truth = est.perturb("inward=4,2.pitch=1,1.x=0.01")
    r = np.array([0.03, -0.02, 0.05])
    # The controller sees the true cameras through its own intrinsics.
    y = vergence.g(truth, r, normalising=est)
    r_hat = vergence.triangulate(est, y, drop_row=3)
    J = vergence.J_g(truth, r, normalising=est)[:3]
    J_hat = vergence.J_g(est, r_hat)[:3]
    M = np.linalg.solve(J_hat, J)  # similar to J J_hat^-1: same spectrum
    cl = vergence.closed_loop(truth, est, r)
    np.testing.assert_allclose(cl["r_hat"], r_hat, atol=1e-12)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(M)),
                               np.sort_complex(cl["eigenvalues"]), atol=1e-9)


def circle_stable(alpha, x, z):
    """Eq. 21 in units of the half-baseline: stable inside (z - cot 2a)^2 + x^2 < csc^2 2a."""
    return (z - 1 / np.tan(2 * alpha)) ** 2 + x ** 2 < 1 / np.sin(2 * alpha) ** 2


@pytest.mark.parametrize("alpha_deg", [10, 15])
def test_planar_map_is_the_eq21_circle(alpha_deg):
    """Baseline 2 (cameras at x = -1, 1), both rotated inward by alpha, exact estimate: the
    numeric map is the circle of eq. 21 except at grid points within a cell of it."""
    m = vergence.stability_map(vergence.Planar(2, (alpha_deg, -alpha_deg)), x="-3:3:241",
                               z="0.05:6:240")
    X, Z = np.meshgrid(m["x"], m["z"])
    a = np.radians(alpha_deg)
    analytic = circle_stable(a, X, Z)
    numeric = m["stable"][:, 0, :]
    disagree = numeric != analytic
    # Distance of the disagreeing points from the circle, against one cell diagonal.
    centre, radius = 1 / np.tan(2 * a), 1 / np.sin(2 * a)
    dist = np.abs(np.hypot(X, Z - centre) - radius)
    cell = np.hypot(6 / 240, 5.95 / 239)
    assert disagree.mean() < 1e-3
    assert np.all(dist[disagree] < cell)
    assert analytic.sum() > 1000  # the circle is inside the grid, not a trivial case


def test_compare_bounds_matches_cli(cli):
    cli.run("compare-bounds", "--baseline", 2, "--alpha", -12, "--x=-3:3:121", "--z",
            "0.05:6:100", "--json", "c.json")
    c = vergence.compare_bounds(2, -12, x="-3:3:121", z="0.05:6:100")
    assert without_timing(c["summary"]) == without_timing(cli.json("c.json"))
    assert c["summary"]["bound"] == "lines"
    assert c["analytic"].shape == (100, 1, 121)
    assert np.mean(c["analytic"] == c["stable"]) == c["summary"]["agreement"]


def test_gain_bounds_point_and_map_match_cli(cli):
    cli.run("gain-bounds", "planar", "--baseline", 2, "--theta", "0,0", "--point", "0,0,2",
            "--json", "p.json")
    p = vergence.gain_bounds(vergence.Planar(2), point=(0, 0, 2))
    assert p["summary"]["k_max"] == cli.json("p.json")["k_max"]
    assert p["summary"]["k_osc"] == cli.json("p.json")["k_osc"]
    assert p["k_max"] == pytest.approx(1 / 0.063, rel=1e-8)  # exact calibration: 1/T
    assert p["k_osc"] == pytest.approx(1 / (4 * 0.063), rel=1e-8)
    cli.run("gain-bounds", "rig", "--estimate", PAPER_RIG, "--perturb", "inward=6", "--plane",
            "xy", "--at", 0, "--x=-0.3:0.6:13", "--y=-0.4:0.4:9", "--delay", 2, "--csv",
            "g.csv", "--json", "g.json", "-q")
    est = vergence.Rig.load(PAPER_RIG)
    gm = vergence.gain_bounds(est.perturb("inward=6"), est, x="-0.3:0.6:13", y="-0.4:0.4:9",
                              z=0, delay=2)
    ref = cli.csv("g.csv")
    np.testing.assert_array_equal(flat(gm["k_max"]), ref["k_max"])
    np.testing.assert_array_equal(flat(gm["k_osc"]), ref["k_osc"])
    assert gm["summary"]["k_max_median"] == cli.json("g.json")["k_max_median"]


def test_margin_matches_cli(cli):
    cli.run("margin", "--planar", 2, "--region", "point:0,0,6", "--family", "inward",
            "--json", "m.json", "-q")
    m = vergence.margin(vergence.Planar(2), "inward", "point:0,0,6")
    want = without_timing(cli.json("m.json"))
    assert without_timing(m["summary"]) == want
    assert m["summary"]["largest_radius"] == pytest.approx(9.462, abs=1e-3)
    # An array region is the same region.
    m2 = vergence.margin(vergence.Planar(2), "inward", np.array([[0.0, 0.0, 6.0]]))
    assert m2["summary"]["largest_radius"] == m["summary"]["largest_radius"]
    cli.run("margin", "--estimate", PAPER_RIG, "--family", "rot=1deg", "--radius", 5,
            "--region", "x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1", "--region-samples", 2,
            "--evaluations", 100, "--local-evaluations", 30, "--json", "w.json", "-q")
    w = vergence.margin(vergence.Rig.load(PAPER_RIG), "rot=1deg",
                        "x=-0.1:0.1,y=-0.1:0.1,z=-0.1:0.1", region_samples=2, radius=5,
                        evaluations=100, local_evaluations=30)
    assert without_timing(w["summary"]) == without_timing(cli.json("w.json"))
    assert len(w["worst_scaled"]) == 6 and len(w["parameters"]) == 6


def test_points_map_agrees_with_the_grid_map():
    est = vergence.Rig.load(PAPER_RIG)
    truth = est.perturb("inward=8")
    grid = vergence.stability_map(truth, est, x="-0.3:0.6:41", y="-0.4:0.4:31", z=0.05,
                                  eigenvalues=True, model="sampled")
    X, Y = np.meshgrid(grid["x"], grid["y"])
    pts = np.stack([X.ravel(), Y.ravel(), np.full(X.size, 0.05)], -1)
    on = vergence.stability_map(truth, est, points=pts, eigenvalues=True, model="sampled")
    assert on["stable"].shape == (pts.shape[0],)
    assert on["summary"]["grid"] == {"points": pts.shape[0]}
    assert on["summary"]["valid_points"] == grid["summary"]["valid_points"]
    np.testing.assert_array_equal(on["valid"], flat(grid["valid"]))
    np.testing.assert_array_equal(on["eigenvalues"], grid["eigenvalues"].reshape(-1, 3))
    np.testing.assert_array_equal(on["disc_stable"], flat(grid["disc_stable"]))
    # Stability from the same closed form; the vectorised grid kernel may round differently
    # only right at the boundary.
    differ = on["stable"] != flat(grid["stable"])
    assert 0 < on["stable"].mean() < 1
    min_re = np.abs(on["eigenvalues"].real).min(axis=1)
    assert np.all(min_re[differ] < 1e-6)
    planar = vergence.Planar(2, (15, -15))
    pm = vergence.stability_map(planar, points=[[0.0, 0.0, 1.0], [0.0, 0.0, 5.0], [2.5, 0, 0.3]])
    np.testing.assert_array_equal(pm["stable"], [circle_stable(np.radians(15), x, z)
                                                 for x, z in [(0, 1), (0, 5), (2.5, 0.3)]])


def test_map_arrays_wrap_the_library_vectors():
    """No copies: the arrays are views of memory the result owns (a capsule), C-contiguous."""
    m = vergence.stability_map(vergence.Planar(2, (10, -10)), x="-3:3:50", z="0.05:6:40",
                               eigenvalues=True)
    for key in ("valid", "stable", "eigenvalues"):
        a = m[key]
        assert not a.flags["OWNDATA"] and a.base is not None, key
        assert a.flags["C_CONTIGUOUS"], key
    assert m["valid"].dtype == bool and m["eigenvalues"].dtype == np.complex128
    assert m["eigenvalues"].shape == (40, 1, 50, 2)


def test_two_cameras_of_a_larger_rig_match_cli(cli):
    """The real recording's three-camera rig, cameras picked by name (the CLI's --cameras)."""
    from conftest import REAL
    cli.run("calibrate", "--log", REAL / "motions.csv", "--init", REAL / "intrinsics.json",
            "-o", "real.json", "-q")
    cli.run("stability-map", "rig", "--estimate", "real.json", "--cameras", "cam1,cam2",
            "--perturb", "cam1.yaw=1,cam2.f=1.01", "--plane", "xy", "--at", 0.3,
            "--x=-0.5:1.5:41", "--y=-1:1:41", "--csv", "m.csv", "-q")
    rig = vergence.Rig.load(cli.path("real.json"))
    assert len(rig) == 3
    est = rig.select("cam1,cam2")
    m = vergence.stability_map(est.perturb("cam1.yaw=1,cam2.f=1.01"), est, x="-0.5:1.5:41",
                               y="-1:1:41", z=0.3, eigenvalues=True)
    m2 = vergence.stability_map(rig.perturb("cam1.yaw=1,cam2.f=1.01"), rig, cameras="cam1,cam2",
                                x="-0.5:1.5:41", y="-1:1:41", z=0.3)
    ref = cli.csv("m.csv")
    np.testing.assert_array_equal(flat(m["valid"]), ref["valid"] == 1)
    np.testing.assert_array_equal(flat(m["stable"]), ref["stable"] == 1)
    np.testing.assert_array_equal(m["eigenvalues"].reshape(-1, 3), eig_columns(ref, 3))
    np.testing.assert_array_equal(m2["stable"], m["stable"])
    assert 0 < m["stable"].mean() < 1
