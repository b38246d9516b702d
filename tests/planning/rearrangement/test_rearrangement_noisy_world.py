"""The receding executor closed loop against Box2D as the world
(planning/rearrangement/noisy_world.py) and its benchmark."""

import json
from pathlib import Path

import numpy as np
import pytest

from benchmarks import receding_box2d as bench
from planning.rearrangement.noisy_world import (
    MOVED,
    WorldNoise,
    measure,
    run_receding_in_box2d,
)
from tests.planning.rearrangement.test_rearrangement_receding import THREE_BLOCKS, instance_of


def test_without_noise_the_world_does_what_the_plan_predicts(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    trace = run_receding_in_box2d(instance, instance, WorldNoise(), 40, seed=1, time_limit=0.3)
    assert trace.success and 1 <= trace.pushes < 40
    # Box2D is deterministic: each push's true outcome is its prediction.
    assert trace.cost[1:] == pytest.approx(trace.predicted, abs=1e-9)
    assert trace.at_goal[-1] == 3 and trace.cost[-1] == pytest.approx(
        instance.objective.cost(trace.states[-1]))


def test_execution_noise_moves_only_the_blocks_a_push_moved(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    noise = WorldNoise(execution=0.3)
    trace = run_receding_in_box2d(instance, instance, noise, 12, seed=2, time_limit=0.2)
    assert trace.pushes >= 3
    tolerance = MOVED * float(np.max(instance.sizes))
    for before, after in zip(trace.states[:-1], trace.states[1:], strict=True):
        moved = np.linalg.norm(after[:, :2] - before[:, :2], axis=1) > tolerance
        assert moved.any()  # every executed push moved its target at least
        # A block the push did not move gets no noise: it is where it was, up to Box2D's
        # single-precision round trip (the noise is 0.3).
        assert np.allclose(after[~moved], before[~moved], atol=1e-5)
    # The noise is real: the outcomes are not the predictions.
    assert not np.allclose(trace.cost[1:], trace.predicted, atol=1e-6)


def test_the_noise_is_seeded(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    noise = WorldNoise(pose=0.05, yaw=0.01, execution=0.2)
    rng = [np.random.default_rng([7, 1]) for _ in range(2)]
    a, b = (measure(instance.initial, noise, r) for r in rng)
    assert np.array_equal(a, b) and not np.array_equal(a, instance.initial)
    assert np.array_equal(measure(instance.initial, WorldNoise(), rng[0]), instance.initial)


def test_the_run_stops_after_max_pushes_or_failed_plans(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    trace = run_receding_in_box2d(instance, instance, WorldNoise(), 2, seed=1, time_limit=0.2)
    assert trace.pushes == 2 and len(trace.states) == 3
    stuck = run_receding_in_box2d(instance, instance, WorldNoise(), 10, seed=1,
                                  time_limit=1e-9, max_failed_plans=2)
    assert stuck.pushes == 0 and stuck.failed_plans == 2 and not stuck.success


def test_benchmark_rows_and_merge(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    calls = []

    def fake(problem, trial, execution_noise, pushes, time_limit=1.0):
        calls.append((problem, trial, execution_noise, pushes))
        solved = execution_noise == 0
        return {"trial": trial, "success": solved, "pushes": 700 + trial if solved else pushes,
                "objects_at_goal": 32 if solved else 30,
                "fraction_at_goal": 1.0 if solved else 30 / 32, "final_cost": 0.0,
                "at_goal_after": {}, "failed_plans": 0, "wall_time": 1.0}

    monkeypatch.setattr(bench, "run_trial", fake)
    out = tmp_path / bench.OUTPUT_NAME
    out.write_text(json.dumps({"rows": [{"problem": "word-icra", "execution_noise": 0.002,
                                         "kept": True}]}))
    assert bench.main(["--trials", "2", "--pushes", "900", "--results-dir",
                       str(tmp_path)]) == 0
    assert sorted(calls) == sorted(("word-icra", k, e, 900) for e in (0.0, 0.001) for k in (0, 1))
    rows = json.loads(out.read_text())["rows"]
    assert [r["execution_noise"] for r in rows] == [0.0, 0.001, 0.002]
    assert rows[0]["successes"] == 2 and rows[0]["mean_pushes_to_solve"] == 700.5
    assert rows[1]["successes"] == 0 and rows[1]["mean_pushes_to_solve"] is None
    assert rows[1]["fraction_at_goal"] == pytest.approx(30 / 32)
    assert rows[2] == {"problem": "word-icra", "execution_noise": 0.002, "kept": True}


@pytest.mark.parametrize("args", [["--pushes", "0"], ["--problem", "no-such-problem"]])
def test_benchmark_rejects_bad_arguments_before_any_trial(tmp_path, capsys, args):
    with pytest.raises(SystemExit) as e:
        bench.main([*args, "--results-dir", str(tmp_path)])
    assert e.value.code == 2
    assert args[0] in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # no results written
