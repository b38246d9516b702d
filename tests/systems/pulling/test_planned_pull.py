"""The planned pull (thesis section 2.6.2): DDP over the holes, executed by the arm."""

from __future__ import annotations

import json
import math

import pytest

from systems.cli import main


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
        "  deviations: 61\n  workspace: [0.0, 0.1, 0.0, 0.1]\n"
    )
    assert main(["run", str(path), "--output-dir", str(tmp_path), "--no-replay", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["task"]["planned"] is False
    assert "leaves the workspace" in summary["task"]["reason"]
    assert summary["simulated_time"] < 1.0
