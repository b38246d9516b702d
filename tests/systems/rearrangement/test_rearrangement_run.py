"""Closed-loop push rearrangement in Drake (thesis 3.6.3-3.6.4): the world, the pusher and its
top-contact sensor, the controller's retry, and whole runs."""

import dataclasses as dc
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator

from planning.rearrangement.box2d_sim import Box2DPushSim
from planning.rearrangement.instance import make_instance
from planning.rearrangement.planner import next_step
from systems.cli import main
from systems.errors import ScenarioError
from systems.paths import SCENARIOS_DIR
from systems.rearrangement.controller import (
    ControllerState,
    Push,
    PushRecord,
    Speeds,
    average_frames,
    extend,
    heading,
    hold,
    planning_bounds,
    planning_instance,
    receding_rules,
)
from systems.rearrangement.diagram import build_rearrangement_diagram
from systems.rearrangement.problem_files import load_problem
from systems.rearrangement.run import TRACE_PERIOD, TruePoseTrace, run_rearrangement
from systems.rearrangement.scenario import PushExecution, load_rearrangement_scenario
from systems.scenario_files import has_field
from tests.replay import position_tracks

DATA = Path(__file__).parent / "data"
RUN_SCENARIO = DATA / "push_one_block_run.yaml"


def test_heading_uses_the_fences_front_back_symmetry():
    assert heading(np.array([1.0, 0.0]), 0.0) == pytest.approx(0.0)
    # Pushing along -x with the fence at yaw 0: turning by pi is not needed.
    assert heading(np.array([-1.0, 0.0]), 0.1) == pytest.approx(0.0, abs=1e-12)
    assert heading(np.array([0.0, 1.0]), 3.5) == pytest.approx(math.pi / 2 + math.pi)
    for yaw in np.linspace(-7, 7, 29):
        h = heading(np.array([0.6, -0.8]), yaw)
        assert abs(h - yaw) <= math.pi / 2 + 1e-9
        assert math.sin(2 * h) == pytest.approx(math.sin(2 * math.atan2(-0.8, 0.6)))


def test_motion_timing_follows_the_slowest_axis():
    speeds = Speeds(travel=0.2, vertical=0.1, yaw=2.0, push=0.05)
    m = extend(hold(np.zeros(4), 1.0), [np.array([0.2, 0.0, 0.0, 0.0]),
                                        np.array([0.2, 0.0, 0.05, 0.0]),
                                        np.array([0.2, 0.0, 0.05, 4.0])], speeds)
    assert m.times == pytest.approx([1.0, 2.0, 2.5, 4.5])
    assert m.at(1.5) == pytest.approx([0.1, 0, 0, 0])
    assert m.at(0.0) == pytest.approx(np.zeros(4))
    assert m.at(9.0) == pytest.approx([0.2, 0, 0.05, 4.0])
    push = extend(hold(np.zeros(4), 0.0), [np.array([0.1, 0, 0, 0])], speeds, push=True)
    assert push.end_time == pytest.approx(2.0)


def test_next_step_egreedy_is_seeded_and_stops_at_the_goal():
    instance = make_instance(load_problem(DATA / "push_one_block.yaml"))
    a = next_step(instance, instance.initial, "egreedy", seed=[3, 0])
    b = next_step(instance, instance.initial, "egreedy", seed=[3, 0])
    assert a is not None and b is not None
    assert a.action.start == pytest.approx(b.action.start)
    assert a.action.distance == b.action.distance
    assert not np.allclose(a.state, instance.initial)
    goal = instance.initial.copy()
    goal[0] = [0.03, 0.0, 0.0]
    assert next_step(instance, goal, "egreedy", seed=0) is None
    with pytest.raises(ValueError, match="unknown method"):
        next_step(instance, instance.initial, "annealing")


def test_next_step_ils_returns_the_first_action_of_an_improving_plan():
    instance = make_instance(load_problem(DATA / "push_one_block.yaml"))
    step = next_step(instance, instance.initial, "ils", seed=1, time_limit=0.5)
    assert step is not None
    assert step.action.target == 0  # the bystander is at its goal already


def test_shipped_closed_loop_scenarios_load():
    for name in ("sorting-32", "word-icra", "word-icra-ils"):
        path = SCENARIOS_DIR / f"{name}.yaml"
        assert has_field(path, "problem")
        scenario = load_rearrangement_scenario(path)
        assert Path(scenario.problem).name == f"{name.removesuffix('-ils')}.yaml"
        assert scenario.execution.method == ("ils" if name.endswith("ils") else "egreedy")
        assert scenario.plant_config.time_step == 0.02
        assert scenario.simulation_duration == 1800
    assert not has_field(SCENARIOS_DIR / "default.yaml", "problem")


@pytest.mark.parametrize("text, message", [
    ("problem: no-such-problem\n", "no such problem"),
    ("execution:\n  method: egreedy\n", "problem: expected"),
    ("problem: sorting-32\nexecution:\n  method: greedy\n", "execution.method"),
    ("problem: sorting-32\nexecution:\n  push_speed: 0\n", "execution.push_speed"),
    ("problem: sorting-32\nexecution:\n  push_sped: 0.1\n", "push_sped"),
    ("problem: sorting-32\nexecution:\n  overshoot_window: -1\n", "execution.overshoot_window"),
    ("problem: sorting-32\nexecution:\n  pose_frames: 0\n", "execution.pose_frames"),
    ("problem: sorting-32\nexecution:\n  confirm_frames: 0\n", "execution.confirm_frames"),
    ("problem: sorting-32\nexecution:\n  miss_penalty: -0.001\n", "execution.miss_penalty"),
    ("problem: sorting-32\nexecution:\n  goal_margin: -1\n", "execution.goal_margin"),
    ("problem: sorting-32\nexecution:\n  aim_margin: -1\n", "execution.aim_margin"),
    ("problem: sorting-32\nexecution:\n  stop_margin: -1\n", "execution.stop_margin"),
    ("problem: sorting-32\nexecution:\n  replan_steps: 0.5\n", "execution.replan_steps"),
    ("problem: sorting-32\nexecution:\n  plunge_speed: 0\n", "execution.plunge_speed"),
    ("problem: sorting-32\npusher_driver: {force_limit: -1}\n", "pusher_driver.force_limit"),
    ("problem: sorting-32\npusher_driver: !SimGantryDriver {fence_mass: 0}\n",
     "pusher_driver.fence_mass"),
])
def test_bad_rearrangement_scenarios_are_rejected(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message):
        load_rearrangement_scenario(path)


def test_cli_exits_2_on_a_bad_rearrangement_scenario(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("problem: sorting-32\nexecution:\n  max_retries: many\n")
    assert main(["run", str(path), "--no-replay", "--quiet"]) == 2
    assert "max_retries" in capsys.readouterr().err


def _diagram(scenario_changes: dict | None = None, time_step: float | None = None,
             position_noise: float | None = None, path: Path = RUN_SCENARIO):
    scenario = load_rearrangement_scenario(path)
    for key, value in (scenario_changes or {}).items():
        setattr(scenario.execution, key, value)
    if time_step is not None:
        scenario.plant_config.time_step = time_step
    if position_noise is not None:
        scenario.pose_source.position_noise = position_noise
    instance = make_instance(load_problem(scenario.problem))
    built = build_rearrangement_diagram(scenario, instance)
    simulator = Simulator(built.diagram)
    root = simulator.get_mutable_context()
    built.initialize(root)
    return scenario, instance, built, simulator, root


def _started(scenario_changes: dict | None = None, time_step: float | None = None,
             position_noise: float | None = None):
    """_diagram, initialized: (instance, built, simulator, root, controller, its context)."""
    _, instance, built, simulator, root = _diagram(scenario_changes, time_step, position_noise)
    simulator.Initialize()
    controller = built.controller
    return (instance, built, simulator, root, controller,
            controller.GetMyMutableContextFromRoot(root))


def _send_push(controller, context, start: np.ndarray) -> None:
    """Makes `controller` (at time 0) execute a 30 mm push along +x from `start`, as if it
    had planned it."""
    push = Push(start, np.array([1.0, 0.0]), 0.03, 0, 0.0)
    record = PushRecord(0.0, 0, tuple(start), (1.0, 0.0), 0.03, 0.0, 0.0, 0, 0, False, 0.0)
    state = dc.replace(controller.state(context), records=(record,), planned=1)
    context.get_mutable_abstract_state(0).set_value(controller.begin_push(state, push, 0.0))


FAST_DESCENT = {"touch_speed": 0.03, "plunge_speed": 0.25, "dwell": 0.05}
"""word-icra-receding.yaml's descent: faster past the blocks' tops and below them."""


@pytest.mark.parametrize("speeds", [{}, FAST_DESCENT])
def test_top_contact_is_sensed_and_the_push_retried_3mm_behind(speeds):
    """The fence is sent down onto the top of the red block (at x = -0.03, side 25.4 mm):
    the slide's deflection is sensed, and the push retried 3 mm further back each time until
    the fence clears the block's edge and the push goes through (thesis 3.6.3)."""
    instance, built, simulator, root, controller, context = _started(
        {"max_retries": 5, "max_pushes": 1, **speeds})
    block = instance.initial[0]
    start = np.array([block[0] - 0.004, block[1]])  # over the block's top, near its centre
    _send_push(controller, context, start)
    simulator.AdvanceTo(12.0)
    final = controller.state(context)
    executed = final.records[0]
    assert final.top_contacts >= 2
    assert executed.retries == final.top_contacts
    assert executed.executed
    assert executed.start[0] == pytest.approx(start[0] - 0.003 * executed.retries)
    # The same push end: each retry starts 3 mm further back and is 3 mm longer.
    assert executed.distance == pytest.approx(0.03 + 0.003 * executed.retries)
    moved = built.station.true_block_poses(root)[0, 0] - block[0]
    assert moved > 0.005


@pytest.mark.parametrize("speeds", [{}, FAST_DESCENT])
def test_top_contact_gives_up_after_max_retries(speeds):
    instance, built, simulator, root, controller, context = _started({"max_retries": 1,
                                                                      **speeds})
    block = instance.initial[0]
    start = np.array([block[0] + 0.006, block[1]])  # far from the edge it retreats to
    _send_push(controller, context, start)
    # Stop right after the second top contact: the push is given up, the fence lifted.
    t = 0.0
    while controller.state(context).top_contacts < 2 and t < 10.0:
        t += 0.1
        simulator.AdvanceTo(t)
    final = controller.state(context)
    assert final.top_contacts == 2
    assert final.phase == "wait"
    assert not final.records[0].executed
    # Landing on the block barely disturbs it (under a millimetre, a degree or so).
    after = built.station.true_block_poses(root)[0]
    assert after[:2] == pytest.approx(block[:2], abs=1e-3)
    assert after[2] == pytest.approx(block[2], abs=0.02)


@pytest.fixture(scope="module")
def closed_loop_run(tmp_path_factory):
    scenario = load_rearrangement_scenario(RUN_SCENARIO)
    return run_rearrangement(scenario, tmp_path_factory.mktemp("runs"), progress=False)


def test_closed_loop_run_reaches_the_goal_in_drake(closed_loop_run):
    metrics = closed_loop_run.metrics
    assert metrics["success"] and metrics["success_measured"]
    assert metrics["objects_at_goal"] == 2
    # "Measured" is what the controller ended the run on (it said every block is at goal).
    assert metrics["objects_at_goal_measured"] == 2
    assert 1 <= metrics["pushes"] <= 30
    assert metrics["stop_reason"] == "goal reached (measured)"
    folder = closed_loop_run.folder
    for name in ("scenario.yaml", "metrics.json", "pushes.csv", "arrangement.png",
                 "cost.png", "true_poses.npz", "at_goal.png", "replay.html", "run.log"):
        assert (folder / name).is_file(), name
    assert json.loads((folder / "metrics.json").read_text()) == metrics
    # The true-pose trace: every TRACE_PERIOD from the start, ending on the final poses.
    trace = np.load(folder / "true_poses.npz")
    times, poses, at_goal = trace["times"], trace["poses"], trace["at_goal"]
    assert times[0] == 0.0 and times[-1] == pytest.approx(metrics["simulated_time"])
    assert np.all(np.diff(times[:-1]) >= TRACE_PERIOD - 1e-9)
    assert poses.shape == (len(times), 2, 3) and at_goal.shape == (len(times), 2)
    assert poses[-1] == pytest.approx(np.array(metrics["final_poses"]), abs=1e-6)
    assert int(at_goal[-1].sum()) == metrics["objects_at_goal"]
    assert not at_goal[0].all()  # the run starts away from the goal
    rows = (folder / "pushes.csv").read_text().splitlines()
    assert len(rows) == 1 + metrics["planned_pushes"]
    again = load_rearrangement_scenario(folder / "scenario.yaml")  # the run can be redone
    assert again.problem == load_rearrangement_scenario(RUN_SCENARIO).problem


def test_the_true_pose_trace_samples_every_period_and_keeps_the_last_pose():
    trace = TruePoseTrace(period=2.0)
    for k in range(11):  # every 0.5 s, as the run's chunks
        trace.sample(0.5 * k, np.full((1, 3), float(k)))
    assert trace.times == [0.0, 2.0, 4.0]
    trace.sample(5.0, np.full((1, 3), 10.0), force=True)
    trace.sample(5.0, np.full((1, 3), 11.0), force=True)  # the same time: replaced
    assert trace.times == [0.0, 2.0, 4.0, 5.0]
    assert [float(p[0, 0]) for p in trace.poses] == [0.0, 4.0, 8.0, 11.0]


def test_closed_loop_replay_shows_the_block_moving(closed_loop_run):
    tracks = position_tracks((closed_loop_run.folder / "replay.html").read_text())
    mover = [keys for path, keys in tracks.items() if path.endswith("block_0/block_0")]
    assert mover, sorted(tracks)[:10]
    first, last = mover[0][0][1], mover[0][-1][1]
    assert last[0] - first[0] == pytest.approx(0.06, abs=0.012)


def test_a_solver_failure_stops_the_run_but_keeps_its_results(tmp_path, monkeypatch):
    """SAP can fail in a jam of many blocks; the run must still write what it has."""
    import systems.rearrangement.run as run_module

    class FailingSimulator(Simulator):
        def AdvanceTo(self, t):  # noqa: N802 - Drake's name.
            if t > 3.0:
                raise RuntimeError("The SAP solver failed to converge at simulation time = 3\n"
                                   "Reasons ...")
            return super().AdvanceTo(t)

    monkeypatch.setattr(run_module, "Simulator", FailingSimulator)
    scenario = load_rearrangement_scenario(RUN_SCENARIO)
    result = run_rearrangement(scenario, tmp_path, replay=False, progress=False)
    assert result.metrics["stop_reason"].startswith(
        "simulation failed at t = 3.00 s after 20 recoveries: The SAP")
    assert len(result.metrics["solver_recoveries"]) == 20
    assert result.metrics["planned_pushes"] >= 1
    assert not result.metrics["success"]
    for name in ("metrics.json", "pushes.csv", "arrangement.png", "run.log"):
        assert (result.folder / name).is_file(), name
    assert "simulation failed" in (result.folder / "run.log").read_text()


def test_closed_loop_benchmark_rows_and_merge(tmp_path, monkeypatch):
    from benchmarks import closed_loop as bench

    trials = [{"success": True, "fraction_at_goal": 1.0, "pushes": 10, "simulated_time": 30.0,
               "wall_time": 5.0},
              {"success": False, "fraction_at_goal": 0.5, "pushes": 30, "simulated_time": 90.0,
               "wall_time": 9.0}]
    row = bench.summarize("sorting-32", trials)
    assert row["successes"] == 1 and row["success_rate"] == 0.5
    assert row["success_stderr"] == pytest.approx(math.sqrt(0.25 / 2))
    assert row["fraction_at_goal"] == 0.75 and row["mean_pushes"] == 20
    output = tmp_path / "closed-loop.json"
    monkeypatch.setattr(bench, "OUTPUT", output)
    output.write_text(json.dumps({"rows": [{"problem": "word-icra", "trials": 3},
                                           {"problem": "sorting-32", "trials": 9}]}))
    merged = bench.merge([row])["rows"]
    assert [r["problem"] for r in merged] == ["sorting-32", "word-icra"]
    assert merged[0]["trials"] == 2 and merged[1]["trials"] == 3


def test_next_step_skips_pushes_shorter_than_min_distance():
    instance = make_instance(load_problem(DATA / "push_one_block.yaml"))
    for seed in range(10):
        step = next_step(instance, instance.initial, "egreedy", seed=seed, min_distance=0.02)
        assert step is None or step.action.distance >= 0.02


def test_a_single_solver_failure_is_recovered_from(tmp_path, monkeypatch):
    import systems.rearrangement.run as run_module

    class OnceFailingSimulator(Simulator):
        failed = False

        def AdvanceTo(self, t):  # noqa: N802 - Drake's name.
            if t > 3.0 and not self.failed:
                self.failed = True
                # As a real failed step does, leave the context's time changed.
                context = self.get_mutable_context()
                context.SetTime(context.get_time() + 0.01)
                raise RuntimeError("The SAP solver failed to converge at simulation time = 3")
            return super().AdvanceTo(t)

    monkeypatch.setattr(run_module, "Simulator", OnceFailingSimulator)
    scenario = load_rearrangement_scenario(RUN_SCENARIO)
    result = run_rearrangement(scenario, tmp_path, replay=False, progress=False)
    assert result.metrics["solver_recoveries"] == [pytest.approx(3.01)]
    assert result.metrics["success"]
    assert "put at rest" in (result.folder / "run.log").read_text()


def test_lost_pose_packets_delay_planning_until_fresh_poses_arrive(tmp_path):
    """With most packets lost, the controller waits for poses captured after each push (or
    plans from the last ones after `max_pose_age`, counted), and still reaches the goal."""
    scenario = load_rearrangement_scenario(RUN_SCENARIO)
    scenario.pose_source.dropout_probability = 0.97
    scenario.execution.max_pose_age = 0.3
    lossy = run_rearrangement(scenario, tmp_path, replay=False, progress=False).metrics
    assert lossy["pose_source"]["dropped"] > 0.9 * lossy["pose_source"]["packets"]
    assert lossy["stale_plans"] >= 1
    assert lossy["success"]


def test_planning_bounds_keep_every_word_icra_goal_reachable():
    instance = make_instance(load_problem("word-icra"))
    bounds = planning_bounds(instance, 0.01)
    half = float(np.max(instance.sizes)) / 2
    goals = np.concatenate([t.goals[:, :2] for t in instance.objective.terms])
    assert np.all(goals >= bounds[0] + half - 1e-12) and np.all(goals <= bounds[1] - half + 1e-12)
    # The full margin where there is room (above and below the word), less at its ends.
    assert bounds[:, 1] == pytest.approx(instance.in_bounds[:, 1] + [0.01, -0.01])
    shrink = (bounds - instance.in_bounds)[:, 0] * [1, -1]
    assert np.all((0.0 < shrink) & (shrink < 0.01))
    assert planning_bounds(instance, 0.0) == pytest.approx(instance.in_bounds)


def test_receding_scenario_loads():
    scenario = load_rearrangement_scenario(SCENARIOS_DIR / "word-icra-receding.yaml")
    assert scenario.execution.method == "receding"
    assert Path(scenario.problem).name == "word-icra.yaml"
    assert scenario.execution.overshoot_window == 30
    assert {k: getattr(scenario.execution, k) for k in FAST_DESCENT} == FAST_DESCENT


def test_a_cloned_context_shares_the_controller_state_until_one_changes_it():
    """Drake clones abstract states at every event; ControllerState's deep copy is the state
    itself (it is immutable), so a clone costs nothing, and a change in one context (a new
    state set by an event) leaves the other context's state as it was."""
    instance, built, simulator, root, controller, context = _started()
    block = instance.initial[0]
    _send_push(controller, context, np.array([block[0] - 0.05, block[1]]))
    before = controller.state(context)
    clone = root.Clone()
    assert controller.state(controller.GetMyContextFromRoot(clone)) is before
    simulator.AdvanceTo(3.0)
    assert controller.state(context) is not before
    assert controller.state(controller.GetMyContextFromRoot(clone)) is before
    assert before.phase == "approach" and before.records[0].executed is False


def test_the_fence_lifts_at_the_lift_speed_and_comes_down_at_the_vertical_speed():
    _, instance, built, _, _ = _diagram({"lift_speed": 0.25, "vertical_speed": 0.1})
    controller = built.controller
    low = np.array([0.0, -0.5, controller._z_push, 0.0])
    rise = controller._z_travel - controller._z_push
    lift = controller._lift(low, 2.0)
    assert lift.end_time - 2.0 == pytest.approx(rise / 0.25)
    push = Push(np.array([0.0, -0.5]), np.array([1.0, 0.0]), 0.03, 0, 0.0)
    approach = controller._approach_motion(hold(low, 0.0), push)
    assert approach.times[1] == pytest.approx(rise / 0.25)  # straight up, at the lift speed
    # Down from the travel height: the first part at the vertical speed.
    drop = approach.knots[3][2] - approach.knots[4][2]
    assert approach.times[4] - approach.times[3] == pytest.approx(drop / 0.1)


def test_the_fence_holds_at_the_push_end_for_push_dwell_before_lifting():
    instance, built, simulator, root, controller, context = _started({"push_dwell": 0.3})
    block = instance.initial[0]
    _send_push(controller, context, np.array([block[0] - 0.05, block[1]]))
    t = 0.0
    while controller.state(context).phase != "push" and t < 5.0:
        t += 0.02
        simulator.AdvanceTo(t)
    motion = controller.state(context).motion
    assert controller.state(context).phase == "push"
    assert motion.end_time - motion.times[-2] == pytest.approx(0.3)
    assert motion.knots[-1] == pytest.approx(motion.knots[-2])  # standing still at the end
    pushed = motion.knots[-2][:2] - motion.knots[0][:2]
    assert pushed == pytest.approx([0.03, 0.0], abs=1e-9)
    while controller.state(context).phase == "push":
        t += 0.02
        simulator.AdvanceTo(t)
    assert t >= motion.end_time - 1e-9  # it lifted only after the hold


@pytest.mark.parametrize("speeds", [{}, FAST_DESCENT])
@pytest.mark.parametrize("distance", [0.003, 0.01])
def test_a_face_on_push_moves_the_block_as_box2d_predicts_at_a_10ms_plant_step(distance,
                                                                               speeds):
    """Word-IcRa's world (10 ms plant step, 0.1 s hold at the push's end): a push square to
    a block's face moves it along the push about as far as Box2D predicts, without a
    sideways jump or a turn. At 20 ms the same 3 mm push moved
    it 5.4 mm along, 5 mm sideways and turned it 0.16 rad. The fast descent's braking
    above the blocks' tops and its plunge below them read as no top contact."""
    instance, built, simulator, root, controller, context = _started(
        {"push_dwell": 0.1, "max_pushes": 1, **speeds}, time_step=0.01)
    block = instance.initial[0]
    push = _face_on_push(instance, controller, context, instance.initial, distance)
    simulator.AdvanceTo(4.0)
    assert controller.state(context).phase == "done"
    assert controller.state(context).top_contacts == 0
    moved = built.station.true_block_poses(root)[0] - block
    d = push.direction
    along, sideways = moved[:2] @ d, moved[:2] @ np.array([-d[1], d[0]])
    predicted = (push.predicted - block[:2]) @ d
    # Drake's block coasts ~1 mm further than Box2D's once the fence stops (its table
    # friction is a viscous damping): the closed loop absorbs that, not a sideways jump.
    assert along == pytest.approx(predicted, abs=0.002)
    assert abs(sideways) < 0.0015 and abs(moved[2]) < 0.02


def _face_on_push(instance, controller, context, poses: np.ndarray, distance: float,
                  shortened: float = 0.0) -> Push:
    """Makes `controller` push block 0 (`poses`: the blocks' poses) face-on along its x axis
    by `distance` from 0.25 mm behind it, as if it had planned it; returns the push."""
    block = poses[0]
    d = np.array([math.cos(block[2]), math.sin(block[2])])
    start = block[:2] - (0.0127 + 0.0015 + 0.00025) * d  # fence 3 mm deep, block 25.4 mm
    box2d = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    box2d.set_state(poses)
    predicted = box2d.push(start, d, distance).states[-1][0][:2]
    push = Push(start, d, distance, 0, 0.0, origin=block[:2], predicted=predicted,
                shortened=shortened)
    record = PushRecord(0.0, 0, tuple(start), tuple(d), distance, 0.0, 0.0, 0, 0, False, 0.0,
                        shortened)
    s = controller.state(context)
    state = dc.replace(s, records=(*s.records, record), planned=s.planned + 1)
    context.get_mutable_abstract_state(0).set_value(
        controller.begin_push(state, push, context.get_time()))
    return push


def test_the_controller_measures_its_overshoot_and_the_next_push_stops_short_by_it():
    """In Drake (10 ms plant step) a face-on 10 mm push carries the block ~1 mm further than
    Box2D predicts; the controller measures that from the poses after the push, and the next
    push, shortened by it, lands within 0.3 mm of the prediction (pose noise off: one sample
    is the whole window here; in a run the median of 30 noisy samples is)."""
    instance, built, simulator, root, controller, context = _started(
        {"push_dwell": 0.1, "max_pushes": 1, "overshoot_window": 5}, time_step=0.01,
        position_noise=0.0)
    errors = []
    for _ in range(2):
        push = _face_on_push(instance, controller, context,
                             built.station.true_block_poses(root), 0.01,
                             controller.overshoot_correction(controller.state(context)))
        simulator.AdvanceTo(context.get_time() + 4.0)
        assert controller.state(context).phase == "done"
        moved = built.station.true_block_poses(root)[0][:2]
        errors.append(float((moved - push.predicted) @ push.direction))
    state = controller.state(context)
    assert len(state.overshoots) == 2
    assert state.overshoots[0] == pytest.approx(errors[0], abs=2e-4)
    assert errors[0] > 0.0008  # Drake's block coasts further than Box2D's
    assert state.records[1].shortened == pytest.approx(state.overshoots[0])
    assert abs(errors[1]) < 0.0003


def test_overshoot_samples_are_windowed_screened_and_their_median_clipped():
    _, _, built, _, _ = _diagram({"overshoot_window": 3})
    controller = built.controller
    unit = controller._unit
    d = np.array([0.0, 1.0])
    push = Push(np.zeros(2), d, 0.02, 1, 0.0, origin=np.array([0.0, 0.01]),
                predicted=np.array([0.0, 0.02]), shortened=0.0005)
    state = ControllerState()
    poses = np.zeros((2, 3))
    for went in [0.0215, 0.0222, 0.0201, 0.0230, 0.0400]:  # the last: 20 mm off, screened
        poses[1, :2] = [0.0004, went]
        state = controller._sample_overshoot(dc.replace(state, last_push=push), poses / unit)
        assert state.last_push is None
    # Each sample: how much further than predicted, plus the 0.5 mm the fence was shortened.
    assert state.overshoots == pytest.approx((0.0027, 0.0006, 0.0035))
    assert controller.overshoot_correction(state) == pytest.approx(0.0027)
    assert controller.overshoot_correction(dc.replace(state, overshoots=(-0.001,))) == 0.0
    assert controller.overshoot_correction(ControllerState()) == 0.0
    # A push whose target the plan barely moves gives no sample.
    still = dc.replace(push, predicted=np.array([0.0, 0.0102]))
    assert controller._sample_overshoot(ControllerState(last_push=still),
                                        poses / unit).overshoots == ()
    # Window 0: no samples, no correction.
    off = _diagram()[2].controller
    assert off._sample_overshoot(ControllerState(last_push=push), poses / unit).overshoots == ()
    assert off.overshoot_correction(state) == 0.0


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 4), st.lists(st.floats(-math.pi, math.pi), min_size=3, max_size=3),
       st.floats(0.0, 0.01))
def test_averaged_frames_cancel_offsets_that_sum_to_zero(blocks, yaws, jitter):
    """Frames p + e and p - e average to p, a yaw modulo 2 pi (across the +-pi seam too);
    a block whose packet was lost (its stamp repeated) is counted once."""
    rng = np.random.default_rng(blocks)
    true = np.column_stack([rng.uniform(-1, 1, (blocks, 2)), (yaws * 2)[:blocks]])
    e = np.column_stack([rng.normal(0, 1e-3, (blocks, 2)), np.full(blocks, jitter)])
    wrap = lambda p: np.column_stack([p[:, :2], np.angle(np.exp(1j * p[:, 2]))])  # noqa: E731
    stamps = np.arange(blocks, dtype=float)
    # Frame 3: block 0's packet is lost, so the port holds its frame-2 measurement.
    frames = ((stamps, wrap(true + e)), (stamps + 1, wrap(true - e)),
              (np.where(np.arange(blocks) == 0, stamps + 1, stamps + 2), wrap(true - e)))
    mean = average_frames(frames[:2])
    assert mean[:, :2] == pytest.approx(true[:, :2], abs=1e-12)
    assert np.angle(np.exp(1j * (mean[:, 2] - true[:, 2]))) == pytest.approx(0, abs=1e-9)
    # Frame 3: block 0 repeats frame 2 (counted once), the others are p - e once more.
    mean = average_frames(frames)
    assert mean[0, :2] == pytest.approx(true[0, :2], abs=1e-12)
    assert mean[1:, :2] == pytest.approx((true - e / 3)[1:, :2], abs=1e-12)


def test_the_controller_plans_from_the_average_of_pose_frames_captured_after_the_fence_stopped(
        monkeypatch):
    """pose_frames 6: the first plan waits for six distinct frames captured after the fence
    stopped (at t = 0 here), and the averaged poses are closer to the true ones than one
    frame's noise (0.5 mm)."""
    instance, built, simulator, root, controller, context = _started({"pose_frames": 6})
    returned = []
    fresh = controller._fresh_poses

    def spy(context, s, late):
        poses = fresh(context, s, late)
        if poses is not None:
            returned.append((context.get_time(), s.frames, poses,
                             built.station.true_block_poses(root)))
        return poses

    monkeypatch.setattr(controller, "_fresh_poses", spy)
    simulator.AdvanceTo(0.6)
    t, frames, poses, true = returned[0]
    assert t >= 0.2 - 1e-9 and len(frames) == 6  # the settle time, and six frames
    assert len({tuple(f[0]) for f in frames}) == 6 and all(np.all(f[0] >= 0) for f in frames)
    assert poses == pytest.approx(average_frames(frames))
    unit = controller._unit
    error = np.linalg.norm(poses[:, :2] * unit - true[:, :2], axis=1)
    single = np.linalg.norm(frames[-1][1][:, :2] * unit - true[:, :2], axis=1)
    assert np.sqrt(np.mean(error ** 2)) < 0.0004 and np.mean(error) < np.mean(single)
    assert controller.state(context).records[0].time == pytest.approx(t)


def test_the_planning_instance_aims_inside_the_tolerance_and_charges_misses():
    instance = make_instance(load_problem("word-icra"))
    bounds = planning_bounds(instance, 0.01)
    planned = planning_instance(instance, bounds, 0.001, 0.004)
    assert planned.in_bounds == pytest.approx(bounds)
    assert [t.tolerance for t in planned.objective.terms] == pytest.approx([0.002] * 4)
    assert all(t.penalty == 0.004 for t in planned.objective.terms)
    # Never below a tenth of the tolerance; the problem's objective is left as it was.
    floor = planning_instance(instance, bounds, 1.0, 0.0)
    assert [t.tolerance for t in floor.objective.terms] == pytest.approx([0.0003] * 4)
    assert [t.tolerance for t in instance.objective.terms] == pytest.approx([0.003] * 4)
    poses = instance.initial
    misses = int(np.sum(~planned.objective.evaluate(poses).at_goal))
    assert planned.objective.cost(poses) == pytest.approx(
        instance.objective.cost(poses) + 0.004 * misses)


def _one_block_files(tmp_path: Path, mover_x: float, execution: dict,
                     bystander_y: float = 0.06) -> Path:
    """push_one_block with the mover at (mover_x, 0) (its goal: (0.03, 0), within 10 mm) and
    the bystander at (0, bystander_y) (its goal: (0, 0.06)), and its run scenario with
    `execution`, in tmp_path; returns the scenario's path."""
    problem = (DATA / "push_one_block.yaml").read_text().replace(
        "poses: [[-0.03, 0.0, 0.2]]", f"poses: [[{mover_x}, 0.0, 0.0]]").replace(
        "poses: [[0.0, 0.06, 0.0]]", f"poses: [[0.0, {bystander_y}, 0.0]]")
    (tmp_path / "push_one_block.yaml").write_text(problem)
    lines = "".join(f"  {k}: {v}\n" for k, v in execution.items())
    scenario = tmp_path / "run.yaml"
    scenario.write_text("problem: push_one_block.yaml\nexecution:\n  method: egreedy\n"
                        f"  max_pushes: 30\n{lines}simulation_duration: 20\n")
    return scenario


def _mover_metrics(tmp_path: Path, execution: dict) -> dict:
    """The metrics of a run of _one_block_files with the mover 8 mm from its goal."""
    scenario = _one_block_files(tmp_path, 0.022, execution)
    return run_rearrangement(load_rearrangement_scenario(scenario), tmp_path, replay=False,
                             progress=False).metrics


def _first_record(path: Path = RUN_SCENARIO, changes: dict | None = None):
    """The controller's first push record of `path` (with `changes`), pose noise off, and
    the true block poses then."""
    _, _, built, simulator, root = _diagram(changes, path=path, position_noise=0.0)
    simulator.Initialize()
    simulator.AdvanceTo(0.5)
    record = built.controller.state(built.controller.GetMyContextFromRoot(root)).records[0]
    return record, built.station.true_block_poses(root)


def test_goal_margin_moves_the_measured_goal_inside_the_problems_tolerance(tmp_path):
    """The mover 8 mm from its goal is at goal by the problem's 10 mm: the run is done at
    once, no push, without a margin; with goal_margin 8 mm (the controller's tolerance
    2 mm) it is pushed in. With the mover 60 mm off (pose noise off), the first record
    counts blocks at goal by the problem's test and cost by the planner's: the mover's
    distance plus the miss penalty."""
    for margin, pushed in [(0.0, False), (0.008, True)]:
        metrics = _mover_metrics(tmp_path, {"goal_margin": margin})
        assert metrics["success"] and (metrics["pushes"] > 0) == pushed
        assert metrics["stop_reason"] == "goal reached (measured)"
        if pushed:
            assert metrics["final_distances"][0] < 0.003
    record, true = _first_record(changes={"goal_margin": 0.008, "miss_penalty": 0.05})
    assert record.objects_at_goal == 1  # the bystander, 0 mm from its goal
    distance = float(np.hypot(*(true[0, :2] - [0.03, 0.0])))
    assert record.measured_cost == pytest.approx(distance + 0.05, abs=1e-4)


def test_aim_margin_tightens_the_planners_goal_but_not_the_runs_end(tmp_path):
    """The mover 8 mm from its goal (tolerance 10 mm): with aim_margin 8 mm the run is still
    done at once, no push (it ends on the tolerance). With the bystander 25 mm off as well
    (pose noise off), the planner counts the mover as a miss too (its tolerance 2 mm): the
    first record's cost holds two miss penalties, one without the aim margin."""
    metrics = _mover_metrics(tmp_path, {"aim_margin": 0.008})
    assert metrics["success"] and metrics["pushes"] == 0
    for aim, misses in [(0.0, 1), (0.008, 2)]:
        path = _one_block_files(tmp_path, 0.022, {"aim_margin": aim, "miss_penalty": 0.05},
                                bystander_y=0.035)
        record, true = _first_record(path)
        distances = np.hypot(*(true[:, :2] - [[0.03, 0.0], [0.0, 0.06]]).T)
        assert record.objects_at_goal == 1  # the mover, by the problem's 10 mm
        assert record.measured_cost == pytest.approx(distances.sum() + 0.05 * misses, abs=1e-4)


def test_stop_margin_ends_the_run_further_inside_but_changes_no_plan_before(tmp_path):
    """The mover 8 mm from its goal (tolerance 10 mm) ends the run at once without a stop
    margin; with stop_margin 8 mm the controller plans to the 2 mm tolerance and pushes it
    in. With the mover 60 mm off (pose noise off), the first push is the same with and
    without the margin: the margin changes nothing before the first measured goal."""
    for margin, pushed in [(0.0, False), (0.008, True)]:
        metrics = _mover_metrics(tmp_path, {"stop_margin": margin})
        assert metrics["success"] and (metrics["pushes"] > 0) == pushed
        assert metrics["stop_reason"] == "goal reached (measured)"
        if pushed:
            assert metrics["final_distances"][0] < 0.002 + 0.0005
    first = [_first_record(_one_block_files(tmp_path, -0.03, {"stop_margin": m}))[0]
             for m in (0.0, 0.008)]
    assert dc.replace(first[0], plan_seconds=0.0) == dc.replace(first[1], plan_seconds=0.0)


def _done_time(scenario_path: Path, until: float = 3.0) -> tuple[float, ControllerState]:
    """Runs `scenario_path` until its controller is done (or `until`): the time, the state."""
    _, _, built, simulator, root = _diagram(path=scenario_path)
    simulator.Initialize()
    context = built.controller.GetMyContextFromRoot(root)
    t = 0.0
    while built.controller.state(context).phase != "done" and t < until:
        t += 0.02
        simulator.AdvanceTo(t)
    return t, built.controller.state(context)


def test_a_measured_goal_is_confirmed_by_the_average_of_confirm_frames(tmp_path):
    """The mover 2 mm from its goal (tolerance 10 mm): one frame ends the run at the settle
    time (0.2 s); with confirm_frames 10 the run ends once ten frames (30 Hz) agree."""
    one, _ = _done_time(_one_block_files(tmp_path, 0.028, {}))
    ten, state = _done_time(_one_block_files(tmp_path, 0.028, {"confirm_frames": 10}))
    assert one == pytest.approx(0.2, abs=0.03)
    assert 0.2 + 9 / 30 - 0.03 <= ten <= 0.2 + 12 / 30
    assert state.reason == "goal reached (measured)" and not state.records


def test_an_unconfirmed_goal_is_planned_from_the_average(tmp_path, monkeypatch):
    """If the frames' average puts a block off its goal (here: every block shifted 20 mm
    along x), the run goes on, planning from that average."""
    import systems.rearrangement.controller as controller_module

    average = controller_module.average_frames
    monkeypatch.setattr(controller_module, "average_frames",
                        lambda frames: average(frames) + [0.02, 0.0, 0.0])
    t, state = _done_time(_one_block_files(tmp_path, 0.028, {"confirm_frames": 10}), 1.0)
    assert state.phase != "done" and len(state.records) == 1
    assert not state.confirming
    # Both blocks shifted: the bystander 20 mm from its goal, the mover 18 mm.
    assert state.records[0].measured_cost == pytest.approx(0.038, abs=0.002)


def test_detours_until_switches_the_late_game_to_the_next_rule_with_a_fallback():
    execution = PushExecution(method="receding", receding_rule="final")
    assert receding_rules(execution, 31) == ("final", None)  # off by default
    execution.detours_until = 28
    assert receding_rules(execution, 27) == ("final", None)
    assert receding_rules(execution, 28) == ("next", "final")
    assert receding_rules(execution, 32) == ("next", "final")


def test_keep_placed_and_min_push_reach_the_receding_planner(tmp_path, monkeypatch):
    """execution.keep_placed (m) is handed to receding_step in object sides and
    receding_min_push (m) in problem units, and a plan the controller gets is executed."""
    import systems.rearrangement.controller as controller_module

    calls = []

    def spy(*args, **kwargs):
        calls.append((kwargs["keep_placed"], kwargs["min_distance"]))
        return receding_module.receding_step(*args, **kwargs)

    from planning.rearrangement import receding as receding_module
    monkeypatch.setattr(controller_module, "receding_step", spy)
    path = _one_block_files(tmp_path, -0.03, {"keep_placed": 0.0005,
                                              "receding_min_push": 0.002})
    path.write_text(path.read_text().replace("method: egreedy", "method: receding"))
    _, instance, built, simulator, root = _diagram(path=path)
    simulator.Initialize()
    simulator.AdvanceTo(0.5)
    assert calls and calls[0][0] == pytest.approx(0.0005 / float(np.max(instance.sizes)))
    assert calls[0][1] == pytest.approx(0.002)  # push_one_block is in metres
    # keep_placed_from: off until that many blocks are measured at goal (here 1 of 2 at most).
    calls.clear()
    text = path.read_text().replace("  keep_placed:", "  keep_placed_from: 2\n  keep_placed:")
    path.write_text(text)
    _, _, built, simulator, root = _diagram(path=path)
    simulator.Initialize()
    simulator.AdvanceTo(0.5)
    assert calls and calls[0][0] == 0.0
    assert built.controller.state(built.controller.GetMyContextFromRoot(root)).records
