"""Scenario files: typed loading, base files, and one-line errors with exit code 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

from hardware.arm_driver import SimAbbDriver
from hardware.pose_source import SimOptiTrack
from systems.cli import main
from systems.errors import ScenarioError
from systems.paths import DEFAULT_SCENARIO, SCENARIOS_DIR
from systems.pulling.controller import StraightPull
from systems.pulling.planned_pull import PlannedPull
from systems.pulling.scenario import PullingScenario, load_scenario
from systems.scenario_files import dump_scenario


def test_default_scenario_is_the_planned_pull():
    scenario = load_scenario(DEFAULT_SCENARIO)
    assert scenario.name == "default"
    assert isinstance(scenario.task, PlannedPull)
    assert scenario.task.contact_fraction == 0.25 and len(scenario.task.holes) == 8
    assert scenario.support_pads and scenario.support_pads[0].count == 4


def test_straight_scenario_loads_typed():
    scenario = load_scenario(STRAIGHT)
    assert isinstance(scenario, PullingScenario)
    assert scenario.name == "straight_pull"
    assert isinstance(scenario.task, StraightPull)
    assert isinstance(scenario.arm_driver, SimAbbDriver)
    assert isinstance(scenario.pose_source, SimOptiTrack)
    assert scenario.plant_config.time_step == pytest.approx(0.002)
    assert scenario.task.speed == pytest.approx(0.025)  # the thesis' 25 mm/s
    assert [d.add_model.name for d in scenario.directives if d.add_model] == [
        "abb_irb140", "table", "rectangle"]


@pytest.mark.parametrize("name", ["default.yaml", "straight_pull.yaml"])
def test_resolved_scenario_round_trips(tmp_path, name):
    scenario = load_scenario(SCENARIOS_DIR / name)
    path = tmp_path / "resolved.yaml"
    path.write_text(dump_scenario(scenario))
    assert dump_scenario(load_scenario(path)) == dump_scenario(scenario)


def test_base_file_fields_are_overridden(write_scenario):
    path = write_scenario(
        """
        base: {straight}
        name: shorter
        task:
          distance: 0.05
        pose_source:
          rate_hz: 240.0
        plant_config:
          time_step: 0.001
        """
    )
    scenario = load_scenario(path)
    default = load_scenario(STRAIGHT)
    assert scenario.name == "shorter"
    assert scenario.task.distance == 0.05
    assert scenario.task.speed == default.task.speed  # merged, not replaced
    assert scenario.pose_source.rate_hz == 240.0
    assert scenario.pose_source.bodies == ["rectangle"]
    assert scenario.plant_config.time_step == 0.001
    assert scenario.plant_config.discrete_contact_approximation == "sap"
    assert len(scenario.directives) == len(default.directives)


def test_name_defaults_to_file_stem(write_scenario):
    path = write_scenario("base: {straight}\nname: ''\n", name="my_pull.yaml")
    assert load_scenario(path).name == "my_pull"


STRAIGHT = SCENARIOS_DIR / "straight_pull.yaml"

BAD = [
    # (yaml, the field named in the message, what the message says is expected)
    ("base: {straight}\ntask:\n  distnce: 0.1\n", "task.distnce", "unknown field"),
    ("base: {straight}\ntask:\n  distance: far\n", "task.distance", "expected a float"),
    ("base: {straight}\npose_source:\n  bodies: rectangle\n", "pose_source.bodies",
     "expected a list"),
    ("base: {straight}\nsimulation_duration: [1, 2]\n", "simulation_duration",
     "expected a float"),
    ("base: {straight}\narm_driver: !UrDriver {}\n", "arm_driver",
     "unknown type tag !UrDriver; expected one of: !SimAbbDriver"),
    ("base: {straight}\npose_source: !Vicon {}\n", "pose_source", "expected one of: !SimOptiTrack"),
    ("base: {straight}\nplant_config:\n  time_stp: 0.001\n", "plant_config.time_stp",
     "unknown field"),
    ("directives:\n- add_model: {name: x, file: package://primitives/nope.sdf}\n",
     "directives[0].add_model.file", "no such model file"),
    ("directives:\n- add_model: {name: x, file: package://drake_models/x.sdf}\n",
     "directives[0].add_model.file", "unknown package 'drake_models'"),
    ("directives:\n- add_modl: {name: x}\n", "directives[0].add_modl", "unknown field"),
    ("base: missing.yaml\n", "base", "no such scenario file"),
    ("task: [unclosed\n", "", "not valid YAML"),
]


@pytest.mark.parametrize("text,field,expected", BAD, ids=[b[1] or "yaml" for b in BAD])
def test_bad_scenario_exits_2_with_one_line(write_scenario, capsys, text, field, expected):
    path = write_scenario(text)
    assert main(["run", str(path), "--no-replay", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert str(path) in err and field in err and expected in err, err
    with pytest.raises(ScenarioError):
        load_scenario(path)


BUILD_ERRORS = [
    ("task:\n  body: cube\n", "task.body", "not tracked by the pose source"),
    ("task:\n  hole: hole_9\n", "task.hole", "no frame named 'hole_9'"),
    ("task:\n  speed: 0.0\n", "task.speed", "expected a positive number"),
    ("task:\n  goal: [1.0]\n", "task.goal", "expected [x, y, yaw_deg]"),
    ("task: !PlannedPull {goal: []}\n", "task.goal", "a planned pull needs [x, y, yaw_deg]"),
    ("task: !PlannedPull {goal: [0.5, 0.1, 0], holes: [hole_0, nope]}\n", "task.hole",
     "no frame named 'nope'"),
    ("task: !Push {}\n", "task", "expected one of: !StraightPull, !PlannedPull"),
    ("pose_source:\n  bodies: [rectangle, ghost]\n", "pose_source.bodies[1]",
     "no body named 'ghost'"),
    ("arm_driver:\n  model_name: kuka\n", "arm_driver.model_name", "no model named 'kuka'"),
]


@pytest.mark.parametrize("text,field,expected", BUILD_ERRORS, ids=[b[1] for b in BUILD_ERRORS])
def test_inconsistent_scenario_exits_2(write_scenario, capsys, tmp_path, text, field, expected):
    path = write_scenario("base: {straight}\n" + text)
    code = main(["run", str(path), "--no-replay", "--quiet", "--output-dir", str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and field in err, err
    assert expected in err, err


def test_console_script_prints_no_traceback(write_scenario):
    path = write_scenario("base: {straight}\narm_driver: !EgmDriver {}\n")
    result = subprocess.run(
        [sys.executable, "-m", "systems.cli", "run", str(path)],
        capture_output=True, text=True, timeout=60,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith("error: ") and "arm_driver" in result.stderr


def test_missing_scenario_file_exits_2(capsys):
    assert main(["run", "no/such/scenario.yaml"]) == 2
    assert "no such scenario file" in capsys.readouterr().err


def test_scenario_found_by_name():
    from systems.scenario_files import find_file

    assert find_file("default", SCENARIOS_DIR, "scenario file") == SCENARIOS_DIR / "default.yaml"


def test_device_tags_and_exponent_floats_are_accepted(write_scenario):
    path = write_scenario(
        """
        base: {straight}
        arm_driver: !SimAbbDriver {model_name: abb_irb140, kp: 3.0e4}
        pose_source: !SimOptiTrack {bodies: [rectangle], rate_hz: 100}
        """
    )
    scenario = load_scenario(path)
    assert scenario.arm_driver.kp == 30000.0
    assert scenario.pose_source.rate_hz == 100.0
    assert scenario.pose_source.latency == pytest.approx(0.01)  # merged from the base


def test_base_chain_loop_is_reported(write_scenario, capsys):
    write_scenario("base: b.yaml\n", name="a.yaml")
    b = write_scenario("base: a.yaml\n", name="b.yaml")
    assert main(["run", str(b), "--no-replay"]) == 2
    assert "loops back" in capsys.readouterr().err


def test_bench_command_runs_a_benchmark_script(capsys):
    assert main(["bench", "pulling_bounds", "--help"]) == 0
    assert "Table 2.1" in capsys.readouterr().out
    assert main(["bench", "no_such_benchmark"]) == 2
    assert "invalid choice" in capsys.readouterr().err
