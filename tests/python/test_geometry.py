"""Rigs, cameras, rig parameters, g, J_g and triangulation."""

import json

import numpy as np
import pytest

import vergence
from conftest import PAPER_RIG


@pytest.fixture
def rig():
    return vergence.Rig.load(PAPER_RIG)


def test_rig_round_trip(rig, tmp_path):
    assert len(rig) == 2 and rig.names == [c.name for c in rig.cameras]
    cam = rig[0]
    assert cam.K.shape == (3, 3) and cam.R.shape == (3, 3) and cam.c.shape == (3,)
    np.testing.assert_allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-12)
    out = tmp_path / "copy.json"
    rig.save(str(out))
    again = vergence.Rig.load(str(out))
    for a, b in zip(rig.cameras, again.cameras):
        np.testing.assert_array_equal(a.R, b.R)
        np.testing.assert_array_equal(a.c, b.c)
        assert a.image_size == b.image_size
    assert json.loads(out.read_text())["format"] == "vergence.rig/1"
    assert vergence.Rig.from_json(rig.to_json()).to_json() == rig.to_json()


def test_unknown_keys_survive(tmp_path):
    doc = json.load(open(PAPER_RIG))
    doc["lab_note"] = {"kept": True}
    doc["cameras"][0]["serial"] = "A1"
    src = tmp_path / "in.json"
    src.write_text(json.dumps(doc))
    r = vergence.Rig.load(str(src))
    r.save(str(tmp_path / "out.json"))
    out = json.load(open(tmp_path / "out.json"))
    assert out["lab_note"] == {"kept": True} and out["cameras"][0]["serial"] == "A1"


def test_camera_changes_change_the_rig(rig):
    rig[0].c = rig[0].c + np.array([0.01, 0, 0])
    np.testing.assert_array_equal(rig.cameras[0].c, rig[0].c)
    assert rig[rig.names[1]].name == rig[1].name == rig[-1].name  # by name or index
    before = vergence.Rig.load(PAPER_RIG)
    assert rig[0].c[0] == pytest.approx(before[0].c[0] + 0.01)


def test_typed_parameters_are_the_perturbation_specs(rig):
    name = rig.names[0]
    p = rig.parameter(f"{name}.yaw", 2.0)
    assert p.kind == "yaw" and p.camera == 0
    assert p.value == pytest.approx(np.radians(2.0)) and p.user_value == pytest.approx(2.0)
    assert rig.parameter_name(p) == f"{name}.yaw"
    a = rig.apply([p, rig.parameter("2.x", 0.01)])
    b = rig.perturb(f"{name}.yaw=2,2.x=0.01")
    for ca, cb in zip(a.cameras, b.cameras):
        np.testing.assert_array_equal(ca.R, cb.R)
        np.testing.assert_array_equal(ca.c, cb.c)
    # yaw turns the body about its own y axis: R' = Rot_y(a)^T R
    a_rad = np.radians(2.0)
    rot_y = np.array([[np.cos(a_rad), 0, np.sin(a_rad)], [0, 1, 0],
                      [-np.sin(a_rad), 0, np.cos(a_rad)]])
    np.testing.assert_allclose(a[0].R, rot_y.T @ rig[0].R, atol=1e-14)
    names = [t["name"] for t in vergence.parameter_table()]
    assert {"yaw", "rx", "fx", "inward"} <= set(names)


def test_g_is_the_normalised_projection(rig):
    rng = np.random.default_rng(1)
    r = rng.uniform(-0.1, 0.1, size=(50, 3))
    y = vergence.g(rig, r)
    assert y.shape == (50, 4)
    for i, cam in enumerate(rig.cameras):
        p = (r - cam.c) @ cam.R.T  # R (r - c) per point
        np.testing.assert_allclose(y[:, 2 * i:2 * i + 2], p[:, :2] / p[:, 2:], rtol=1e-12)
    # Pixels: K applied to the normalised point (the paper rig has no distortion).
    if not rig[0].distortion:
        uv = rig[0].K @ np.array([y[0, 0], y[0, 1], 1.0])
        np.testing.assert_allclose(rig[0].project(r[0]), uv[:2], rtol=1e-12)


def test_jacobian_against_central_differences(rig):
    r = np.array([0.02, -0.03, 0.04])
    J = vergence.J_g(rig, r)
    h = 1e-6
    num = np.stack([(vergence.g(rig, r + h * e) - vergence.g(rig, r - h * e)) / (2 * h)
                    for e in np.eye(3)], -1)
    np.testing.assert_allclose(J, num, atol=1e-6)
    assert vergence.J_g(rig, np.stack([r, r])).shape == (2, 4, 3)


def test_triangulation_inverts_g(rig):
    r = np.array([0.05, 0.01, -0.02])
    y = vergence.g(rig, r)
    for drop in (-1, 0, 1, 2, 3):
        np.testing.assert_allclose(vergence.triangulate(rig, y, drop_row=drop), r, atol=1e-12)


def test_points_behind_a_camera_are_nan(rig):
    behind = rig[0].c - 1.0 * rig[0].R[2]  # 1 m behind camera 1
    assert np.isnan(vergence.g(rig, behind)).all()
    assert rig[0].project(behind) is None
