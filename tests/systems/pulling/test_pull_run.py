"""End to end: `primitives run` on a short pull, and the controller's plan."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from systems.cli import main
from systems.paths import SCENARIOS_DIR
from systems.pulling.controller import StraightPull, plan_tip_motion, straight_path
from systems.pulling.scenario import load_scenario
from tests.replay import position_tracks

PULL = 0.06


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """One short run of the straight pull (6 cm), shared by the tests below."""
    folder = tmp_path_factory.mktemp("short")
    scenario = folder / "short.yaml"
    base = SCENARIOS_DIR / "straight_pull.yaml"
    scenario.write_text(f"base: {base}\nname: short\ntask:\n  distance: {PULL}\n"
                        "  goal: [0.52, 0.10, 40.0]\n")
    assert main(["run", str(scenario), "--output-dir", str(folder / "runs"), "--quiet"]) == 0
    (run,) = (folder / "runs").iterdir()
    return run


def test_run_folder_has_every_file(short_run):
    assert short_run.name.endswith("-short")
    for name in ("scenario.yaml", "metrics.json", "replay.html", "run.log", "trajectory.csv"):
        assert (short_run / name).stat().st_size > 0, name
    trajectory = np.genfromtxt(short_run / "trajectory.csv", delimiter=",", names=True)
    assert trajectory.dtype.names[:4] == ("t", "rectanglex", "rectangley", "rectangleyaw")
    assert np.all(np.diff(trajectory["t"]) > 0)
    assert trajectory["finger_tipz"].min() < 0.3325 + 0.005  # the tip went into the hole
    assert load_scenario(short_run / "scenario.yaml").task.distance == PULL
    assert "simulating 'short'" in (short_run / "run.log").read_text()


def test_pull_moves_the_rectangle_by_the_commanded_distance(short_run):
    metrics = json.loads((short_run / "metrics.json").read_text())
    task = metrics["task"]
    assert task["planned"] and task["completed"]
    # The finger drags the hole's edge: the hole travels the pull minus the clearance
    # between the finger and the hole (under 3 mm), never more.
    assert PULL - 0.004 < task["hole_displacement_along_pull"] < PULL + 0.001
    assert task["hole"] == "hole_0" and task["path_length"] == pytest.approx(PULL)
    assert task["body_displacement_along_pull"] > 0.5 * PULL
    final = metrics["bodies"]["rectangle"]["final_pose"]
    assert final["z"] == pytest.approx(0.335675, abs=5e-4)  # still lying on the table
    # Pulled by a corner hole, the plate turns its centre of pressure behind the finger
    # (thesis Prop. 2.1): counter-clockwise for hole_0 at (+31.45, +19) mm pulled along +y.
    assert final["yaw_deg"] > 5.0
    measured = metrics["bodies"]["rectangle"]["final_pose_measured"]
    assert math.hypot(measured["x"] - final["x"], measured["y"] - final["y"]) < 0.003
    error = task["goal_error"]
    assert error["position_m"] == pytest.approx(
        math.hypot(final["x"] - 0.52, final["y"] - 0.10))
    assert error["orientation_deg"] == pytest.approx(abs(final["yaw_deg"] - 40.0))
    assert metrics["pose_source"]["packets"] > 0 and metrics["wall_time"] > 0


def test_replay_contains_the_recorded_animation(short_run):
    tracks = position_tracks((short_run / "replay.html").read_text())
    (rectangle,) = [path for path in tracks if path == "/drake/illustration/rectangle/rectangle"]
    keys = tracks[rectangle]
    assert len(keys) > 100
    metrics = json.loads((short_run / "metrics.json").read_text())
    final = metrics["bodies"]["rectangle"]["final_pose"]
    np.testing.assert_allclose(keys[0][1][:2], [0.50, 0.05], atol=1e-4)
    np.testing.assert_allclose(keys[-1][1][:2], [final["x"], final["y"]], atol=2e-3)
    assert "/drake/illustration/abb_irb140/link_6" in tracks


def test_plan_waypoints_and_speeds():
    task = StraightPull(direction_deg=30.0, distance=0.1, speed=0.025)
    from pydrake.math import RigidTransform

    path = straight_path(task, np.array([0.01, 0.02, 0.0]))(RigidTransform([0.59, 0.08, 0.3]))
    plan = plan_tip_motion(task, 1.0, np.array([0.5, 0.0, 0.4]), path, 0.1)
    assert plan.phases == ("approach", "lower", "pull", "raise")
    assert plan.pull_window == (plan.times[2], plan.times[3])
    np.testing.assert_allclose(plan.points[1], [0.6, 0.1, 0.370])
    np.testing.assert_allclose(plan.points[2], [0.6, 0.1, 0.335])
    d = 0.1 * np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    np.testing.assert_allclose(plan.points[3], [0.6 + d[0], 0.1 + d[1], 0.335])
    assert plan.times[0] == 1.0
    assert plan.times[3] - plan.times[2] == pytest.approx(0.1 / 0.025)
    np.testing.assert_allclose(plan.position(plan.times[2] + 2.0)[:2], [0.6, 0.1] + d / 2)
    np.testing.assert_allclose(plan.position(100.0), plan.points[-1])


def test_plan_pose_is_the_mean_of_the_samples():
    from pydrake.math import RigidTransform, RotationMatrix

    from systems.pulling.controller import check_finger_motion, mean_pose

    poses = [RigidTransform(RotationMatrix.MakeZRotation(0.3 + e), [0.5 + e, 0.05 - e, 0.33])
             for e in (-0.002, 0.0, 0.002, 0.004)]
    X = mean_pose(poses)
    np.testing.assert_allclose(X.translation(), [0.501, 0.049, 0.33], atol=1e-12)
    np.testing.assert_allclose(X.rotation().matrix(),
                               RotationMatrix.MakeZRotation(0.301).matrix(), atol=1e-12)
    with pytest.raises(ValueError, match="task.pose_samples"):
        check_finger_motion(StraightPull(pose_samples=0))
