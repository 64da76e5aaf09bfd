"""Errors: vergence.InputError (a ValueError) with the CLI's message."""

import json

import pytest

import vergence
from conftest import PAPER_RIG


def test_input_error_is_a_value_error():
    assert issubclass(vergence.InputError, ValueError)
    assert issubclass(vergence.InternalError, RuntimeError)


def test_missing_file_message_is_the_cli_message(cli, tmp_path):
    missing = str(tmp_path / "nope.json")
    want = cli.error("stability-map", "rig", "--estimate", missing, "--perturb", "inward=1",
                     "--plane", "xy", "--at", 0, "--x=-0.1:0.1:3", "--y=-0.1:0.1:3")
    with pytest.raises(vergence.InputError) as e:
        vergence.Rig.load(missing)
    assert str(e.value) == want


def test_malformed_rig_message_is_the_cli_message(cli, tmp_path):
    doc = json.load(open(PAPER_RIG))
    doc["cameras"][1]["R"][0][0] = "one"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    want = cli.error("servo", "--estimate", bad, "--perturb", "inward=1", "--start", "0,0,0",
                     "--goal", "0,0,0")
    with pytest.raises(vergence.InputError) as e:
        vergence.Rig.load(str(bad))
    assert str(e.value) == want
    assert "bad.json" in want


def test_bad_perturbation_spec_has_the_library_message(cli):
    # The CLI names its flag in front of the library's message.
    want = cli.error("stability-map", "rig", "--estimate", PAPER_RIG, "--perturb", "left.yaww=1",
                     "--plane", "xy", "--at", 0, "--x=-0.1:0.1:3", "--y=-0.1:0.1:3")
    with pytest.raises(vergence.InputError) as e:
        vergence.Rig.load(PAPER_RIG).perturb("left.yaww=1")
    assert want == "--perturb: " + str(e.value)


def test_bad_arguments():
    est = vergence.Rig.load(PAPER_RIG)
    with pytest.raises(vergence.InputError, match="MIN:MAX:N"):
        vergence.stability_map(est, x="1:2", y=0, z="0:1:3")
    with pytest.raises(vergence.InputError, match="model"):
        vergence.stability_map(est, x="0:1:3", y=0, z=0, model="sampeld")
    with pytest.raises(vergence.InputError):
        vergence.stability_map(est, x="0:1:3", y=0, z=0, reduction="drop9")
    with pytest.raises(vergence.InputError, match="y"):
        vergence.stability_map(vergence.Planar(2), x="0:1:3", y=0, z="1:2:3")
    with pytest.raises(vergence.InputError, match="two cameras|exactly two"):
        vergence.stability_map(vergence.Rig([est[0]]), x="0:1:3", y=0, z=0)
    with pytest.raises(vergence.InputError):
        vergence.servo(est, start=(0, 0, 0), goal=(0, 0, 0), faults=["explode@1"])


def test_a_parameter_error_names_the_keyword_argument(cli):
    # The library names the parameter; the command renders it as its flag, Python as the
    # keyword argument that set it.
    est = vergence.Rig.load(PAPER_RIG)
    want = cli.error("servo", "--estimate", PAPER_RIG, "--perturb", "inward=1", "--start",
                     "0.01,0,0", "--goal", "0,0,0", "--duration", "-1")
    assert want.startswith("--duration: ")
    with pytest.raises(vergence.InputError) as e:
        vergence.servo(est.perturb("inward=1"), est, start=(0.01, 0, 0), goal=(0, 0, 0),
                       duration=-1)
    assert str(e.value) == "duration=: " + want[len("--duration: "):]


def test_a_pose_only_truth_against_an_estimate_with_intrinsics_is_refused(cli, tmp_path):
    # As the commands refuse it: pixels against normalised coordinates. Every function that
    # takes a truth and an estimate gets the pair from the library's SelectTruthAndEstimate,
    # which the commands use too.
    doc = json.load(open(PAPER_RIG))
    for cam in doc["cameras"]:
        del cam["K"]
    poses = tmp_path / "poses.json"
    poses.write_text(json.dumps(doc))
    want = cli.error("stability-map", "rig", "--estimate", PAPER_RIG, "--true", poses,
                     "--plane", "xy", "--at", 0, "--x=-0.1:0.1:3", "--y=-0.1:0.1:3")
    assert "has intrinsics in " + PAPER_RIG + " but none in " + str(poses) in want
    est = vergence.Rig.load(PAPER_RIG)
    truth = vergence.Rig.load(str(poses))
    for call in (lambda: vergence.stability_map(truth, est, x="-0.1:0.1:3", y="-0.1:0.1:3", z=0),
                 lambda: vergence.closed_loop(truth, est, (0, 0, 0.5)),
                 lambda: vergence.gain_bounds(truth, est, point=(0, 0, 0.5)),
                 lambda: vergence.servo(truth, est, start=(0.01, 0, 0), goal=(0, 0, 0)),
                 lambda: vergence.validate(truth, est, x="-0.1:0.1:3", y="-0.1:0.1:3", z=0)):
        with pytest.raises(vergence.InputError) as e:
            call()
        assert "camera 1 ('" + est[0].name + "') has intrinsics in the estimate" in str(e.value)
        assert "but none in the true rig (" + str(poses) + ")" in str(e.value)
    # Alike, the pair is accepted.
    vergence.stability_map(est.perturb("inward=1"), est, x="-0.1:0.1:3", y="-0.1:0.1:3", z=0.5)
