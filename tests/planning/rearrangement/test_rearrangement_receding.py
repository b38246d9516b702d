"""The receding-horizon ILS executor (planning/rearrangement/receding.py) and the
epsilon-greedy policy's escape from a local minimum (search.egreedy_step)."""

import dataclasses as dc
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from planning.rearrangement import receding, search
from planning.rearrangement.actions import OFFSET_SPREAD, Action, Scene
from planning.rearrangement.box2d_sim import Box2DPushSim
from planning.rearrangement.instance import make_instance
from planning.rearrangement.receding import receding_step, replay, start_is_free
from planning.rearrangement.shapes import separations
from systems.rearrangement.problem_files import load_problem

THREE_BLOCKS = """
name: three-blocks
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: block, count: 3, poses: [[-8, 3, 0.2], [5, -4, 0], [0, 9, 0.1]]}
goals:
  - kind: assignment
    object_class: block
    goals: [[6, 6, 0], [-6, -6, 0], [0, -12, 0]]
    weights: [1, 1, 0]
    tolerance: 0.5
planner: {time_limit: 20}
"""
# One block half a block inside the in-bounds edge, its goal nearer the edge than that: no
# push may carry a centre there (thesis 3.6.1), so no greedy action changes anything.
STUCK = """
name: stuck
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: block, count: 1, poses: [[0, -16, 0]]}
goals:
  - {kind: euclidean, object_class: block, goals: [[0, -17.9, 0]], weights: [1, 1, 0],
     tolerance: 0.1}
planner: {random_distance: 4}
"""


def instance_of(tmp_path: Path, text: str):
    path = tmp_path / "problem.yaml"
    path.write_text(text)
    return make_instance(load_problem(path))


def execute(world: Box2DPushSim, poses: np.ndarray, action: Action) -> np.ndarray:
    """The "measured" world: a second Box2D simulator runs the action as planned."""
    world.set_state(poses)
    return world.push(action.start, action.direction, action.distance).states[-1]


def test_receding_executor_only_lowers_the_predicted_cost_and_ends_at_the_goal(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    world = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    poses, remainder, executed, warm = instance.initial.copy(), (), 0, 0
    for k in range(60):
        measured = instance.objective.cost(poses)
        decision = receding_step(instance, poses, remainder, seed=[1, k], time_limit=0.3)
        if decision.step is None:
            break
        assert decision.step.evaluation.cost < measured
        assert decision.predicted_final_cost <= decision.step.evaluation.cost
        poses = execute(world, poses, decision.step.action)
        # Box2D is deterministic: the world does what the plan predicted.
        assert poses == pytest.approx(decision.step.state, abs=1e-9)
        remainder, executed, warm = decision.remainder, executed + 1, warm + decision.warm_steps
    assert instance.objective.evaluate(poses).success
    assert 1 <= executed < 60
    assert warm > 0  # later pushes came from the kept plan


def test_final_rule_executes_the_kept_plan_as_planned(tmp_path):
    instance = instance_of(tmp_path, THREE_BLOCKS)
    first = receding_step(instance, instance.initial, seed=2, time_limit=0.5, rule="final")
    assert first.step is not None and first.remainder
    assert first.predicted_final_cost < instance.objective.cost(instance.initial)
    # From the predicted state, the warm start replays the remainder exactly.
    ctx = search.SearchContext(instance, Box2DPushSim(instance.sizes, (0.5, 3.0)),
                               np.random.default_rng(0), math.inf)
    state = first.step.state
    steps = replay(ctx, state, instance.objective.evaluate(state),
                   tuple(s.action for s in first.remainder))
    assert steps and steps[-1].evaluation.cost <= first.predicted_final_cost + 1e-9
    with pytest.raises(ValueError, match="rule"):
        receding_step(instance, instance.initial, rule="always")


def test_replay_drops_actions_whose_pre_push_pose_is_taken():
    scene = Scene(np.array([[4.0, 4.0]]), np.array([0.5, 3.0]), np.array([[-20, -20], [20, 20]]),
                  "nesw")
    push = Action(np.array([-2.5, 0.0]), np.array([1.0, 0.0]), 5.0, True, 0)
    assert start_is_free(scene, np.zeros((1, 3)), push)
    assert not start_is_free(scene, np.array([[-3.0, 0.0, 0.0]]), push)
    assert not start_is_free(scene, np.array([[-2.5, 3.0, 0.3]]), push)  # a corner overlaps
    assert start_is_free(scene, np.array([[-2.5, 3.8, 0.0]]), push)


def test_egreedy_escapes_a_local_minimum_with_a_random_action(tmp_path):
    instance = instance_of(tmp_path, STUCK)
    ctx = search.SearchContext(instance, Box2DPushSim(instance.sizes, (0.5, 3.0)),
                               np.random.default_rng(0), math.inf)
    evaluation = instance.objective.evaluate(instance.initial)
    greedy_only = [search.policy_step(ctx, instance.initial, evaluation, 0.0, ctx.scene)
                   for _ in range(20)]
    assert all(s is None for s in greedy_only)  # a local minimum of the greedy policy
    step = search.egreedy_step(ctx, instance.initial, evaluation, 0.0, ctx.scene, patience=5,
                               attempts=50)
    assert step is not None and not step.action.greedy
    assert search.egreedy_step(ctx, instance.initial, evaluation, 0.0, ctx.scene,
                               patience=100, attempts=20) is None


def test_the_planning_budget_is_measured_on_the_planning_clock(tmp_path, monkeypatch):
    """The ILS budget is CPU time of the planning thread (receding.PLANNING_CLOCK), not wall
    time: with a clock that advances one second per reading, a budget of 2.5 s ends each
    attempt after a few readings even though almost no wall time has passed."""
    from planning.rearrangement import receding

    readings = []

    def clock() -> float:
        readings.append(None)
        return float(len(readings))

    monkeypatch.setattr(receding, "PLANNING_CLOCK", clock)
    instance = instance_of(tmp_path, THREE_BLOCKS)
    receding_step(instance, instance.initial, seed=0, time_limit=2.5, attempts=2)
    assert 0 < len(readings) <= 2 * (1 + 4)  # per attempt: the deadline, then <= 4 checks


def test_a_step_budget_makes_a_decision_a_function_of_its_inputs(monkeypatch):
    """With step_budget, a decision does not depend on how much CPU time the search got:
    with the CPU clock made to race (a second per reading, which would end a time budget at
    once) two calls from the same state and seed plan the same pushes, and each attempt
    stops within one rollout of its budget (Box2DPushSim.steps_taken)."""
    readings = []
    monkeypatch.setattr(receding, "PLANNING_CLOCK",
                        lambda: float(readings.append(None) or len(readings)))
    instance = make_instance(load_problem("word-icra"))  # not solved within the budget
    decisions, used = [], []
    for _ in range(2):
        sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
        decisions.append(receding_step(instance, instance.initial, seed=3, sim=sim,
                                       attempts=1, step_budget=3000, rule="final"))
        used.append(sim.steps_taken)
    assert not readings  # the CPU clock is never read
    first, second = decisions
    assert first.step is not None and len(first.remainder) == len(second.remainder)
    for a, b in zip((first.step, *first.remainder), (second.step, *second.remainder),
                    strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(dc.astuple(a.action),
                                                         dc.astuple(b.action), strict=True))
        assert np.array_equal(a.state, b.state)
    # One rollout past the budget at most: the longest push, in steps of 0.1 internal units
    # (the block side is 4), and its first step.
    params, scale = instance.params, 4.0 / float(np.max(instance.sizes))
    longest = math.ceil(max(params.greedy_distance, params.random_distance) * scale / 0.1) + 1
    assert used[0] == used[1] and 3000 <= used[0] <= 3000 + longest
    with pytest.raises(ValueError, match="counts its steps"):
        receding_step(instance, instance.initial, sim=SimpleNamespace(), step_budget=10)


def test_box2d_counts_the_steps_of_its_pushes():
    sim = Box2DPushSim(np.array([[4.0, 4.0]]), (0.5, 3.0))
    sim.set_state(np.zeros((1, 3)))
    assert sim.steps_taken == 0
    sim.push(np.array([-3.0, 0.0]), np.array([1.0, 0.0]), 2.0)  # 20 steps of 0.1
    sim.push(np.array([-3.0, 0.0]), np.array([1.0, 0.0]), 0.5)
    assert sim.steps_taken == (20 + 1) + (5 + 1)


def test_free_start_moves_a_taken_pre_push_pose_back_like_the_top_contact_retry():
    from planning.rearrangement.receding import RETRY_SHIFT, free_start

    scene = Scene(np.array([[4.0, 4.0], [4.0, 4.0]]), np.array([0.5, 3.0]),
                  np.array([[-20, -20], [20, 20]]), "nesw")
    push = Action(np.array([-2.5, 0.0]), np.array([1.0, 0.0]), 5.0, True, 0)
    poses = np.array([[0.0, 0.0, 0.0], [-6.0, 0.0, 0.0]])
    assert free_start(scene, poses, push) is push  # already free: unchanged
    # The target 0.4 units nearer the pusher (a measurement a little off): the pusher overlaps
    # it by 0.15 and moves back just clear of it, the push ending where it did.
    nearer = poses.copy()
    nearer[0, 0] = -0.4
    moved = free_start(scene, nearer, push)
    assert moved is not None and start_is_free(scene, nearer, moved)
    back = push.start[0] - moved.start[0]
    assert 0.0 < back <= RETRY_SHIFT * 4.0 and moved.start[1] == push.start[1]
    assert moved.distance == pytest.approx(push.distance + back)
    assert moved.start[0] == pytest.approx(-0.4 - 2.0 - 0.25, abs=5e-3)
    # A pose buried deeper than the retry shift is not moved.
    deeper = poses.copy()
    deeper[0, 0] = -1.0
    assert free_start(scene, deeper, push) is None


def test_the_plan_beyond_the_horizon_is_kept_only_while_the_world_tracks_it(tmp_path):
    from planning.rearrangement.receding import tracks

    instance = instance_of(tmp_path, THREE_BLOCKS)
    first = receding_step(instance, instance.initial, seed=3, time_limit=0.5, rule="final")
    assert len(first.remainder) >= 3
    state = first.step.state
    # From the predicted state the re-simulated horizon is the prediction: all of it kept.
    kept = receding_step(instance, state, first.remainder, seed=4, time_limit=0.01,
                         rule="final", horizon=1)
    assert kept.warm_steps == len(first.remainder)
    # A block moved by twice the tolerance before the horizon's end: the tail is dropped.
    moved = state.copy()
    moved[:, 0] += 1.0  # every block 1 unit off, the goal tolerance being 0.5
    dropped = receding_step(instance, moved, first.remainder, seed=4, time_limit=0.01,
                            rule="final", horizon=1)
    assert dropped.warm_steps <= 1
    # tracks(): positions by distance, angles modulo the symmetry (square: a quarter turn).
    turned = state.copy()
    turned[0, 2] += math.pi / 2
    assert list(instance.symmetry) == [4, 4, 4]  # squares
    assert tracks(instance, turned, state, 0.1)
    turned[0, 2] -= 0.1  # 0.1 rad at the half diagonal (2.83): 0.28 units of arc
    assert tracks(instance, turned, state, 0.3) and not tracks(instance, turned, state, 0.25)
    assert not tracks(instance, moved, state, 0.5) and tracks(instance, state, state, 1e-9)


def plan_of(costs: list[float]) -> list[SimpleNamespace]:
    """A stand-in ILS plan whose steps have these predicted costs."""
    return [SimpleNamespace(action=k, state=None, evaluation=SimpleNamespace(cost=c))
            for k, c in enumerate(costs)]


@pytest.mark.parametrize("plans, rule, fallback, expected", [
    ([[2.0, 0.5]], "final", None, (0, 0.5)),  # a detour, then the goal: final executes it
    ([[2.0, 0.5]] * 3, "next", None, None),  # ... next does not
    ([[2.0, 0.5]] * 3, "next", "final", (0, 0.5)),  # ... unless it falls back to final
    ([[2.0, 0.5], [0.9, 0.8]], "next", "final", (0, 0.8)),  # a plan that starts lower wins
    ([[2.0, 1.5]] * 3, "next", "final", None),  # nothing lowers the cost
])
def test_the_rule_and_its_fallback_decide_which_plan_is_executed(tmp_path, monkeypatch, plans,
                                                                  rule, fallback, expected):
    # The measured state's cost is 1.0 (a stand-in objective); plans are the attempts' ILS.
    instance = instance_of(tmp_path, THREE_BLOCKS)
    attempts = iter(plans)
    monkeypatch.setattr(receding, "iterated_local_search",
                        lambda ctx, poses, kept: SimpleNamespace(steps=plan_of(next(attempts))))
    objective = SimpleNamespace(evaluate=lambda poses: SimpleNamespace(cost=1.0, success=False),
                                terms=instance.objective.terms)
    instance = dc.replace(instance, objective=objective)
    decision = receding_step(instance, instance.initial, seed=0, time_limit=0.01, rule=rule,
                             fallback_rule=fallback, attempts=len(plans))
    if expected is None:
        assert decision.step is None and decision.predicted_final_cost == 1.0
    else:
        assert (decision.step.action, decision.predicted_final_cost) == expected


# A block at its goal right between another block and that one's goal.
IN_THE_WAY = """
name: in-the-way
workspace: {size: [40, 40], margin: 2}
objects:
  - {name: mover, count: 1, poses: [[-8, 0, 0]]}
  - {name: placed, count: 1, poses: [[0, 0, 0]]}
goals:
  - {kind: euclidean, object_class: mover, goals: [[8, 0, 0]], weights: [1, 1, 0],
     tolerance: 0.5}
  - {kind: euclidean, object_class: placed, goals: [[0, 0, 0]], weights: [1, 1, 0],
     tolerance: 0.5}
planner: {time_limit: 20}
"""


def placed_moves(instance, plan_steps, initial) -> list[float]:
    """Per step, the largest move of a block that was at its goal before it (its target
    excepted), measured on the plan's own predicted states."""
    states = [initial] + [s.state for s in plan_steps]
    before = [instance.objective.evaluate(initial)] + [s.evaluation for s in plan_steps]
    out = []
    for k, step in enumerate(plan_steps):
        mask = before[k].at_goal.copy()
        mask[step.action.target] = False
        moved = np.linalg.norm(states[k + 1][:, :2] - states[k][:, :2], axis=1)
        out.append(float(moved[mask].max(initial=0.0)))
    return out


@pytest.mark.parametrize("seed", [0, 1])
def test_keep_placed_plans_go_around_a_placed_block(tmp_path, seed):
    instance = instance_of(tmp_path, IN_THE_WAY)
    sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    tolerance = 0.01 * 4.0
    ctx = search.SearchContext(instance, sim, np.random.default_rng(seed), math.inf,
                               keep_placed=0.01)
    ctx.deadline = ctx.clock() + 4.0
    plan = search.iterated_local_search(ctx, instance.initial)
    assert plan.steps and plan.final.cost < plan.initial_evaluation.cost
    assert max(placed_moves(instance, plan.steps, instance.initial)) <= tolerance + 1e-9
    # The receding executor's next action keeps it too (its kept plans are cut the same way).
    decision = receding_step(instance, instance.initial, seed=seed, time_limit=1.0, sim=sim,
                             rule="final", keep_placed=0.01)
    assert decision.step is not None
    moved = execute(sim, instance.initial, decision.step.action)
    assert np.linalg.norm(moved[1, :2] - instance.initial[1, :2]) <= tolerance + 1e-9


def test_min_distance_keeps_short_pushes_out_of_the_plans(tmp_path):
    # The mover 0.3 from its goal beyond tolerance 0.2: without a minimum, the plan's first
    # push is a short nudge; with min_distance 1.5 no push of any plan is that short, and
    # re-simulating a short action drops it.
    instance = instance_of(tmp_path, IN_THE_WAY.replace("[[-8, 0, 0]]", "[[7.7, 0, 0]]")
                           .replace("tolerance: 0.5}\n  - {kind", "tolerance: 0.2}\n  - {kind"))
    sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    free = receding_step(instance, instance.initial, seed=0, time_limit=0.5, sim=sim)
    assert free.step is not None and free.step.action.distance < 1.5
    ctx = search.SearchContext(instance, sim, np.random.default_rng(0), math.inf,
                               min_distance=1.5)
    ctx.deadline = ctx.clock() + 1.0
    plan = search.iterated_local_search(ctx, instance.initial)
    assert all(s.action.distance >= 1.5 for s in plan.steps)
    steps, dropped = receding.resimulate(ctx, instance.initial, (free.step.action,))
    assert not steps and dropped == 1
    kept = receding_step(instance, instance.initial, seed=0, time_limit=0.5, sim=sim,
                         min_distance=1.5)
    assert kept.step is None or kept.step.action.distance >= 1.5


def test_keep_clear_plans_never_press_a_block_against_a_placed_one(tmp_path):
    instance = instance_of(tmp_path, IN_THE_WAY)
    sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    sizes = instance.sizes
    for seed in (0, 1):
        ctx = search.SearchContext(instance, sim, np.random.default_rng(seed), math.inf,
                                   keep_placed=0.01, keep_clear=0.1)
        ctx.deadline = ctx.clock() + 3.0
        plan = search.iterated_local_search(ctx, instance.initial)
        assert plan.steps and plan.final.cost < plan.initial_evaluation.cost
        states = plan.states
        before = [instance.objective.evaluate(instance.initial)]
        before += [s.evaluation for s in plan.steps]
        for k in range(len(plan.steps)):
            if not before[k].at_goal[1]:
                continue
            gap = separations(states[k + 1][0], states[k + 1][1], sizes[0], sizes[1])
            start = separations(states[k][0], states[k][1], sizes[0], sizes[1])
            assert gap >= min(0.4, start - 0.04) - 1e-9


def test_receding_plans_with_the_sampling_options_it_is_given(tmp_path, monkeypatch):
    instance = instance_of(tmp_path, IN_THE_WAY.replace("[[-8, 0, 0]]", "[[-5.5, 0, 0]]"))
    sim = Box2DPushSim(instance.sizes, tuple(instance.pusher_size))
    real, seen = search.local_search, []

    def spy(ctx, poses, evaluation):
        seen.append((ctx.dislodge, ctx.scene.offset_spread))
        return real(ctx, poses, evaluation)

    monkeypatch.setattr(search, "local_search", spy)
    for options, expected in (({}, (0.0, OFFSET_SPREAD)),
                              ({"dislodge": 0.3, "offset_spread": 0.2}, (0.3, 0.2))):
        seen.clear()
        receding_step(instance, instance.initial, seed=0, time_limit=0.2, sim=sim,
                      rule="final", **options)
        assert seen and set(seen) == {expected}
