"""`primitives run` of the primitives scenarios: box-push and box-tip run end to end in
Drake physics and reach their goals, the controller re-solves every period, and bad
scenario files exit 2 with one line and no run folder."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from systems.cli import main as primitives
from systems.paths import SCENARIOS_DIR
from systems.primitives.run import run_primitives
from systems.primitives.scenario import load_primitives_scenario
from tests.replay import position_tracks

SCENARIOS = SCENARIOS_DIR / "primitives"


def test_box_push_slides_the_box(tmp_path: Path, capsys):
    code = primitives(["run", str(SCENARIOS / "box-push.yaml"), "--output-dir", str(tmp_path),
                       "--quiet"])
    assert code == 0
    folder = Path(json.loads(capsys.readouterr().out)["run_folder"])
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["success"], metrics["goal_checks"]
    assert metrics["travel"][0] >= 0.1 and abs(metrics["yaw_change_deg"]) < 5.0
    tracking = metrics["twist_tracking"]
    assert tracking["mean_achieved"][0] == pytest.approx(0.05, abs=0.005)
    # The shooting method: one solve per controller period.
    assert abs(metrics["solves"] - 3.5 / 0.05) <= 2
    assert metrics["planners_built"] <= 3  # the box only slides: one contact geometry
    assert any(mode.startswith("0") and "000" not in mode for mode in metrics["modes_chosen"])
    for name in ("scenario.yaml", "primitives.csv", "twist.png", "replay.html", "run.log"):
        assert (folder / name).is_file(), name
    with (folder / "primitives.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == metrics["solves"]
    assert {"t", "target_vx", "achieved_vx", "mode"} <= set(rows[0])
    tracks = position_tracks((folder / "replay.html").read_text())
    box = next(keys for path, keys in tracks.items() if path.endswith("/box/box"))
    assert np.array(box[-1][1])[0] - np.array(box[0][1])[0] > 0.1


def test_box_tip_tips_to_30_degrees_and_back(tmp_path: Path):
    scenario = load_primitives_scenario(SCENARIOS / "box-tip.yaml")
    result = run_primitives(scenario, tmp_path, replay=False, progress=False)
    m = result.metrics
    assert m["success"], m["goal_checks"]
    assert abs(m["peak_tilt_deg"] - 30.0) <= 5.0
    assert m["final_tilt_deg"] < 2.0 and m["final_speed"] < 0.01
    assert m["travel_xy"] < 0.01  # the edge sticks on the high-friction table
    assert abs(m["solves"] - 4.5 / 0.05) <= 2
    # Tipping: two corners in contact, the two others separating ('+').
    assert any(mode.startswith("+ +") or mode.count(" ") == 1 for mode in m["modes_chosen"])


def test_controller_period_sets_the_solve_count(tmp_path: Path):
    scenario = load_primitives_scenario(SCENARIOS / "box-push.yaml")
    scenario.simulation_duration, scenario.controller_period = 0.6, 0.02
    m = run_primitives(scenario, tmp_path, replay=False, progress=False).metrics
    assert abs(m["solves"] - 0.6 / 0.02) <= 2 and m["expected_solves"] == 31


BAD = {
    "nan_size.yaml": ("box: {size: [0.1, .nan, 0.1]}\n", "box.size"),
    "short_size.yaml": ("box: {size: [0.1, 0.1]}\n", "box.size"),
    "negative_mass.yaml": ("box: {mass: -1}\n", "box.mass"),
    "bad_algorithm.yaml": ("primitive_task: {algorithm: best}\n", "primitive_task.algorithm"),
    "zero_period.yaml": ("controller_period: 0\n", "controller_period"),
    "no_segments.yaml": ("primitive_task: {segments: []}\n", "primitive_task.segments"),
    "bad_segment.yaml": ("primitive_task:\n  segments:\n  - {duration: -1}\n",
                         "primitive_task.segments[0].duration"),
    "bad_bodies.yaml": ("pose_source: {bodies: [cube]}\n", "pose_source.bodies"),
    "unknown.yaml": ("primitive_task: {speed: 1}\n", "primitive_task.speed"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_scenario_exits_2_without_a_run_folder(name, tmp_path: Path, capsys):
    text, field = BAD[name]
    path = tmp_path / name
    path.write_text(f"base: {SCENARIOS / 'box-push.yaml'}\n{text}")
    runs = tmp_path / "runs"
    code = primitives(["run", str(path), "--output-dir", str(runs), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert str(path) in err and field in err, err
    assert not runs.exists() or not any(runs.iterdir())
