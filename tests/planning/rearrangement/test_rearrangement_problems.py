"""The shipped problem files, the loader's errors and the `primitives rearrange` CLI."""

import json
import string
from pathlib import Path

import numpy as np
import pytest

from planning.rearrangement.instance import make_instance
from planning.rearrangement.packing import packing_factor
from planning.rearrangement.shapes import overlaps
from systems.cli import main as primitives
from systems.rearrangement.problem_files import PROBLEMS_DIR, ProblemError, load_problem

NAMES = (["singulate", "separate", "sorting-24", "sorting-100", "sorting-32", "word-icra"]
         + [f"character-{c}" for c in string.ascii_lowercase])


@pytest.mark.parametrize("name", NAMES)
def test_shipped_problem_loads_and_starts_without_overlaps(name):
    problem = load_problem(name)
    assert problem.name == name
    instance = make_instance(problem)
    poses, sizes = instance.initial, instance.sizes
    for i in range(len(poses)):
        assert not np.any(overlaps(poses[i], sizes[i], np.delete(poses, i, 0),
                                   np.delete(sizes, i, 0), clearance=-1e-6))
    lo, hi = instance.in_bounds
    assert np.all((poses[:, :2] >= lo) & (poses[:, :2] <= hi))


def test_thesis_numbers():
    counts = [make_instance(load_problem(f"character-{c}")).num_objects
              for c in string.ascii_lowercase]
    assert min(counts) >= 3 and max(counts) == 13
    expected = {"singulate": 0.41, "separate": 0.31, "sorting-24": 0.30, "sorting-100": 0.11,
                "sorting-32": 0.20, "word-icra": 0.20}
    for name, pf in expected.items():
        instance = make_instance(load_problem(name))
        region = instance.in_bounds[1] - instance.in_bounds[0]
        assert packing_factor(instance.sizes, region) == pytest.approx(pf, abs=0.006), name
    word = make_instance(load_problem("word-icra"))
    assert [word.classes.count(f"letter-{c}") for c in "IcRa"] == [9, 6, 10, 7]


def test_trials_differ_and_repeat():
    problem = load_problem("sorting-24")
    a, b = make_instance(problem, 0).initial, make_instance(problem, 1).initial
    assert not np.allclose(a, b)
    assert np.array_equal(a, make_instance(problem, 0).initial)


BAD = {
    "unknown field": ("objects: [{name: a, colour: red}]", "objects[0].colour"),
    "wrong type": ("workspace: {size: big}", "workspace.size"),
    "bad kind": ("objects: [{name: a}]\ngoals: [{kind: nearest, object_class: a, goals: "
                 "[[0, 0, 0]]}]", "goals[0].kind"),
    "uncovered": ("objects: [{name: a, count: 2}]\ngoals: [{object_class: a, count: 1, goals: "
                  "[[0, 0, 0]]}]", "goals: expected terms covering every object"),
    "goal count": ("objects: [{name: a, count: 3}]\ngoals: [{kind: assignment, object_class: "
                   "a, goals: [[0, 0, 0], [1, 1, 0]]}]", "goals[0].goals"),
    "velocity set": ("objects: [{name: a}]\ngoals: [{object_class: a, goals: [[0, 0, 0]]}]\n"
                     "planner: {velocity_set: diagonal}", "planner.velocity_set"),
    "not yaml": ("objects: [", "not valid YAML"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_problem_files_are_rejected_with_code_2(case, tmp_path: Path, capsys):
    text, field = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    message = str(info.value)
    assert str(path) in message and field in message and "\n" not in message
    assert primitives(["rearrange", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and field in err and "Traceback" not in err


def test_missing_problem_is_rejected(capsys):
    assert primitives(["rearrange", "no-such-problem"]) == 2
    assert "no-such-problem.yaml" in capsys.readouterr().err
    assert (PROBLEMS_DIR / "singulate.yaml").exists()


def test_cli_json_and_replay(tmp_path: Path, capsys, monkeypatch):
    code = primitives(["rearrange", "separate", "--time-limit", "20", "--seed", "1", "--json",
                       "--replay", "--output-dir", str(tmp_path)])
    info = json.loads(capsys.readouterr().out)
    assert code == (0 if info["success"] else 1)
    assert set(info) >= {"success", "objects_at_goal", "fraction_at_goal", "actions",
                         "seconds", "final_cost"}
    folder = Path(info["replay"])
    assert (folder / "start_end.png").stat().st_size > 1000
    assert (folder / "states.gif").exists()
    record = json.loads((folder / "plan.json").read_text())
    assert len(record["states"]) == info["actions"] + 1


def test_primitives_console_command_runs_rearrange(capsys):
    # ILS stops at the goal, so the wall-clock limit only matters on a loaded machine: 10 s
    # failed once beside five closed-loop trials on 2 cores.
    assert primitives(["-v", "rearrange", "separate", "--json", "--time-limit", "60"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["fraction_at_goal"] == 1.0
    assert primitives(["rearrange", "no-such-problem"]) == 2
