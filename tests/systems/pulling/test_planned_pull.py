"""The planned pull (thesis section 2.6.2): DDP over the holes, executed by the arm."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from systems.cli import main
from systems.pulling.controller import NoPath, PullPath
from systems.pulling.planned_pull import PlannedPull, check_planned_pull, planned_path


@pytest.fixture(scope="module")
def planned_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("planned")
    scenario = folder / "planned.yaml"
    from systems.paths import DEFAULT_SCENARIO

    scenario.write_text(
        f"base: {DEFAULT_SCENARIO}\nname: planned\n"
        "task: !PlannedPull\n  goal: [0.50, 0.14, 60.0]\n  holes: [hole_0, hole_2, hole_4]\n"
        "  deviations: 101\n"
    )
    assert main(["run", str(scenario), "--output-dir", str(folder / "runs"), "--quiet"]) == 0
    (run,) = (folder / "runs").iterdir()
    return run


@pytest.mark.slow
def test_planned_pull_reaches_the_goal(planned_run):
    task = json.loads((planned_run / "metrics.json").read_text())["task"]
    assert task["planned"] and task["completed"]
    assert task["hole"] in ("hole_0", "hole_2", "hole_4")
    # The thesis' hardware reached 4.00 +- 3.02 mm and 4.35 +- 3.14 degrees.
    assert task["goal_error"]["position_m"] < 0.008
    assert task["goal_error"]["orientation_deg"] < 8.0
    lower, upper = task["predicted_yaw_bounds_deg"]
    assert lower <= upper and abs(math.remainder(0.5 * (lower + upper) - 60.0, 360)) < 10.0


@pytest.mark.slow
def test_planned_pull_writes_its_plots(planned_run):
    for name in ("pull.png", "bounds.png"):
        assert (planned_run / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_plans_leaving_the_workspace_are_discarded(write_scenario, tmp_path, capsys):
    path = write_scenario(
        "base: {default}\ntask: !PlannedPull\n  goal: [0.5, 0.14, 60.0]\n  holes: [hole_0]\n"
        "  deviations: 61\n  workspace: [0.495, 0.505, 0.0, 0.2]\n"
    )
    assert main(["run", str(path), "--output-dir", str(tmp_path), "--no-replay", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["task"]["planned"] is False
    assert "leaves the workspace" in summary["task"]["reason"]
    assert summary["simulated_time"] < 1.0


def _uneven_models():
    """Two holes whose toy bounds converge only on long pulls (band [l, u] of width > 0)."""
    from planning.pulling.planner import ContactModel
    from tests.planning.pulling.toy_bounds import Spread

    holes = [np.array([0.03, 0.02, 0.0]), np.array([-0.03, -0.02, 0.0])]
    models = [ContactModel(h[:2], np.zeros(2), Spread(0.03, 4.0, 1), Spread(0.03, 4.0, -1))
              for h in holes]
    return models, holes


@pytest.mark.parametrize("limit_deg", [1e-7, 10.0])
def test_a_plan_with_a_wide_predicted_band_is_not_executed(limit_deg):
    models, holes = _uneven_models()
    task = PlannedPull(goal=[0.6, 0.2, 45.0], holes=["hole_a", "hole_b"], iterations=25,
                       max_final_band_deg=limit_deg)
    X_WB = RigidTransform(RotationMatrix.MakeZRotation(0.3), [0.5, 0.05, 0.3])
    path = planned_path(task, models, holes)(X_WB)
    if limit_deg == 1e-7:  # no plan is that narrow: no path, and the reason says why
        assert isinstance(path, NoPath)
        assert "band too wide" in path.reason and "deg at hole_" in path.reason
        return
    assert isinstance(path, PullPath)
    lower, upper = path.notes["predicted_yaw_bounds_deg"]
    assert path.notes["predicted_band_deg"] == pytest.approx(abs(upper - lower))
    assert path.notes["predicted_band_deg"] <= limit_deg
    assert path.notes["plans_considered"] >= 2 * len(models)


@pytest.mark.parametrize("value", [-1.0, math.nan])
def test_a_negative_band_limit_is_refused(value):
    with pytest.raises(ValueError, match="task.max_final_band_deg"):
        check_planned_pull(PlannedPull(goal=[0.6, 0.2, 45.0], max_final_band_deg=value))
