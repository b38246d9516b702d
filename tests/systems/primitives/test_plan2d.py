"""`primitives plan2d`: JSON output, replay, bad problem files and options."""

import json
from pathlib import Path

import numpy as np
import pytest

from systems.cli import main
from systems.primitives.problem2d_files import PROBLEMS_DIR, load_problem


def run(capsys, *argv):
    code = main(["plan2d", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_plan_of_lift_and_flip(capsys, tmp_path):
    code, out, _ = run(capsys, "lift-and-flip", "--seed", "0", "--json", "--replay",
                       "--output-dir", str(tmp_path))
    assert code == 0
    plan = json.loads(out)
    for key in ("problem", "seed", "success", "seconds", "nodes", "qps", "start", "goal",
                "goal_tolerance", "object", "walls", "force_max", "path"):
        assert key in plan
    assert plan["success"] and plan["seed"] == 0 and plan["force_max"] == 4.5
    assert plan["object"]["size"] == [1.0, 0.5] and len(plan["walls"]) == 1
    poses = np.array([p["pose"] for p in plan["path"]])
    assert np.all(np.hypot(*np.diff(poses[:, :2], axis=0).T) <= 0.1)
    assert np.all(np.abs(np.diff(poses[:, 2])) <= 0.05)
    assert plan["max_penetration"] <= 0.01
    for p in plan["path"]:
        assert len(p["mode"]) == len(p["env_contacts"])
        assert len(p["fingers"]) == len(p["finger_forces"]) in (0, 2)
        for f in p["finger_forces"]:  # within the 4.5 N limit along the normal and more
            assert np.linalg.norm(f) <= 4.5 * np.hypot(1, 0.5) + 1e-6
    assert Path(plan["replay"]).is_file() and Path(plan["png"]).is_file()
    assert Path(plan["replay"]).parent.parent == tmp_path


def test_time_limit_failure_exits_1(capsys):
    code, out, _ = run(capsys, "maze", "--seed", "2", "--time-limit", "0.3")
    assert code == 1 and "did not reach" in out


@pytest.mark.parametrize("argv,message", [
    (["nowhere"], "no such problem"),
    (["maze", "--seed", "-1"], "--seed"),
    (["maze", "--time-limit", "0"], "--time-limit"),
])
def test_bad_options_exit_2(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def write(tmp_path, text, base="narrow-passage.yaml"):
    path = tmp_path / "p.yaml"
    path.write_text((PROBLEMS_DIR / base).read_text() + text)
    return path


@pytest.mark.parametrize("extra,field,expected", [
    ("colour: red\n", "colour", "unknown field"),
    ("size: [1.0]\n", "size", "a list of 2 numbers"),
    ("environment_friction: -0.3\n", "environment_friction", "a number >= 0"),
    ("kind: sideways\n", "kind", "one of 'top-down', 'vertical'"),
    ("walls:\n- [0, 0, 1, 1]\n", "walls[0]", "a list of 5 numbers"),
    ("walls:\n- [0, 0, -1, 1, 0]\n", "walls[0]", "positive size"),
    ("bounds: [1, 0, 0, 1]\n", "bounds", "xmin < xmax"),
    ("finger_sides: [inside]\n", "finger_sides", "sides"),
    ("fingers: 0\n", "fingers", "an integer >= 1"),
    ("rrt:\n  goal_bias: 2\n", "rrt.goal_bias", "[0, 1]"),
])
def test_bad_problem_files(capsys, tmp_path, extra, field, expected):
    path = write(tmp_path, extra)
    code, _, err = run(capsys, str(path))
    assert code == 2, err
    line = err.strip()
    assert len(line.splitlines()) == 1 and f"{path}:" in line and field in line
    assert expected in line


def test_missing_start_and_bad_yaml(capsys, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("kind: top-down\nwalls: []\ngoal: [0, 0, 0]\nbounds: [0, 1, 0, 1]\n")
    code, _, err = run(capsys, str(path))
    assert code == 2 and "start: expected a value" in err
    path.write_text("kind: [\n")
    code, _, err = run(capsys, str(path))
    assert code == 2 and "not valid YAML" in err


def test_problem_files_state_the_thesis_values():
    maze = load_problem(PROBLEMS_DIR / "maze.yaml", seed=5)
    assert (maze.finger_mu, maze.env_mu, maze.limit_surface) == (0.8, 0.3, (1.0, 1.0, 0.2))
    assert len(maze.walls) == 16 and maze.size == (1.0, 1.0)
    narrow = load_problem(PROBLEMS_DIR / "narrow-passage.yaml")
    assert narrow.size == (3.5, 2.0)
    gap = narrow.walls[1].cx - narrow.walls[1].w / 2 - (narrow.walls[0].cx + narrow.walls[0].w / 2)
    assert gap == pytest.approx(3.0)
    flip = load_problem(PROBLEMS_DIR / "lift-and-flip.yaml")
    assert (flip.kind, flip.force_max, flip.finger_mu, flip.env_mu, flip.mass) == (
        "vertical", 4.5, 0.5, 1.0, 1.0)
    assert 2 * flip.force_max < flip.mass * flip.gravity
