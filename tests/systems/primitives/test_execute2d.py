"""Open-loop Drake execution of 2D plans (`systems.primitives.execute2d`): an easy maze plan
executed in Drake ends near the plan's last pose and within the goal tolerance; `primitives
run` of a 2D run scenario writes its run folder; bad run scenarios exit 2 with one line."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from planning.primitives.rrt import PathPoint, PlanResult, finger_world, integrate
from planning.primitives.scenes2d import maze_problem
from systems.cli import main as primitives
from systems.primitives.execute2d import execute, pair_friction, plan_problem, schedule
from systems.primitives.problem2d_files import PROBLEMS_DIR
from systems.primitives.scenario2d import Execute2DScenario, load_execute2d_scenario

MAZE_RUN = PROBLEMS_DIR / "maze-run.yaml"
# Maze seed 0 plans in ~3 s (a 372-pose path, 13 finger changes) and executes 45 simulated
# seconds in ~4 s; measured final error from the plan's last pose 0.024 / 0.014 rad (preload 0.01).
FINAL_POSITION_BOUND = 0.1
FINAL_ANGLE_BOUND = 0.1


def test_pair_friction_gives_the_problem_friction():
    o, f, w = pair_friction(0.8, 0.3)
    assert 2 * o * f / (o + f) == pytest.approx(0.8)
    assert 2 * o * w / (o + w) == pytest.approx(0.3)


@pytest.mark.parametrize("force", [(0.3, 1.0), (0.75, 1.0)])
def test_free_pushing_matches_the_limit_surface(force):
    """No walls: a push at a fixed body point with a fixed body-frame force, integrated with
    the planner's model v = A f, ends in Drake (the planar joint's damping D = c A^-1) within
    0.05 of the model's pose after 7.5 units of travel (measured 0.02 / 0.002 rad)."""
    problem = maze_problem(0).with_(walls=(), start=np.zeros(3), goal=np.array([0, 2.0, 0]))
    a, fingers, pose = np.array([1.0, 1.0, 0.2]), ((0, 0.25),), np.zeros(3)
    path = [PathPoint(pose.copy(), fingers, np.zeros((1, 2)))]
    for _ in range(150):
        p, _ = finger_world(problem.size, pose, fingers)
        c, s = np.cos(pose[2]), np.sin(pose[2])
        f = np.array([[c, -s], [s, c]]) @ np.array(force)
        r = p[0] - pose[:2]
        v = a * np.array([f[0], f[1], r[0] * f[1] - r[1] * f[0]])
        pose = integrate(pose, v / np.linalg.norm(v[:2]), 0.05)
        path.append(PathPoint(pose.copy(), fingers, np.zeros((1, 2))))
    ex = execute(problem, PlanResult(True, 0.0, 0, 0, path, pose), Execute2DScenario())
    assert ex.error_from_plan[0] < 0.05 and ex.error_from_plan[1] < 0.01, ex.error_from_plan


def test_easy_maze_plan_executes_in_drake():
    scenario = load_execute2d_scenario(MAZE_RUN)
    problem, plan = plan_problem(scenario)
    assert plan.success
    sched = schedule(problem, plan, scenario)
    assert np.all(np.diff(sched.times) > 0)
    ex = execute(problem, plan, scenario)
    assert ex.outcome.stop_reason == ""
    assert ex.error_from_plan[0] < FINAL_POSITION_BOUND, ex.error_from_plan
    assert ex.error_from_plan[1] < FINAL_ANGLE_BOUND, ex.error_from_plan
    assert ex.goal_met, ex.error_from_goal
    assert ex.max_deviation < 0.2


@pytest.mark.parametrize("run_file", [MAZE_RUN, PROBLEMS_DIR / "lift-and-flip-run.yaml"])
def test_run_writes_the_run_folder(tmp_path: Path, capsys, run_file):
    code = primitives(["run", str(run_file), "--duration", "2.0", "--output-dir",
                       str(tmp_path), "--quiet"])
    assert code == 0
    folder = Path(json.loads(capsys.readouterr().out)["run_folder"])
    for name in ("scenario.yaml", "metrics.json", "trajectory.csv", "plan.json", "replay.html",
                 "run.log"):
        assert (folder / name).is_file(), name
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["simulated_time"] == pytest.approx(2.0, abs=0.01)
    assert metrics["plan"]["success"] and metrics["stop_reason"] == "plan executed"
    assert len(metrics["final_error_from_plan"]) == 2 and "drake_goal_met" in metrics
    with (folder / "trajectory.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert {"t", "x", "y", "theta", "plan_x", "finger0_x_command", "finger0_x_measured"
            } <= set(rows[0])
    assert float(rows[-1]["t"]) == pytest.approx(2.0, abs=0.03)


@pytest.mark.parametrize("text, expected", [
    ("plan2d:\n  problem: lift-and-flip\n", "object.mass: expected the problem's mass 1.0"),
    ("plan2d:\n  problem: lift-and-flip\nobject:\n  mass: 1.0\nfinger:\n  force_limit: 9\n",
     "finger.force_limit: expected at most force_max * sqrt(1 + finger_mu^2) = 5.031"),
    ("plan2d:\n  problem: maze\nobject:\n  damping: 0\n",
     "object.damping: expected a positive number for a top-down problem"),
    ("plan2d:\n  problem: nowhere\n", "plan2d.problem: nowhere: no such problem"),
    ("plan2d:\n  problem: maze\nspeed: -1\n", "speed: expected a positive number"),
    ("plan2d:\n  problem: maze\nfinger:\n  preload: 0.5\n", "finger.preload: expected less"),
    ("plan2d:\n  problem: maze\n  seed: -3\n", "plan2d.seed: expected a seed >= 0"),
])
def test_bad_run_scenario_exits_2_with_one_line(tmp_path: Path, capsys, text, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    code = primitives(["run", str(path), "--output-dir", str(tmp_path / "runs"), "--quiet"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expected in err, err
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


@pytest.mark.parametrize("problem, run_file", [
    ("maze.yaml", "maze-run.yaml"), ("narrow-passage.yaml", "narrow-passage-run.yaml"),
    ("lift-and-flip.yaml", "lift-and-flip-run.yaml")])
def test_a_problem_file_runs_with_its_shipped_run_settings(problem, run_file):
    """`primitives run scenarios/primitives2d/maze.yaml` plans the problem file itself and
    executes it with the run scenario shipped for it (same world, same timing)."""
    from systems.run_command import load

    scenario, runner = load(PROBLEMS_DIR / problem)
    assert runner.__name__ == "run_execute2d"
    shipped = load_execute2d_scenario(PROBLEMS_DIR / run_file)
    assert Path(scenario.plan2d.problem) == (PROBLEMS_DIR / problem).resolve()
    assert (scenario.plan2d.seed, scenario.speed, scenario.object, scenario.finger) == (
        shipped.plan2d.seed, shipped.speed, shipped.object, shipped.finger)


def test_a_bad_problem_file_run_exits_2_naming_it(tmp_path: Path, capsys):
    text = (PROBLEMS_DIR / "maze.yaml").read_text().replace("fingers: 1", "fingers: 0")
    path = tmp_path / "my-maze.yaml"
    path.write_text(text)
    code = primitives(["run", str(path), "--output-dir", str(tmp_path / "runs"), "--quiet"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "my-maze.yaml" in err and "fingers" in err, err
    assert not (tmp_path / "runs").exists()
