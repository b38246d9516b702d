"""The receding-horizon executor run closed loop against the planner's own Box2D model as the
world, with pose noise on what it measures and execution noise on what each push does.

This isolates the executor from the Drake world of `systems/rearrangement`: with no noise the
world does exactly what the plan predicts, so what the executor loses in Drake beyond these
runs is the Drake world's difference from Box2D (its fence, its contacts, its table), not the
planner. Execution noise is Gaussian on the x and y of every block the push moved (the Drake
world's per-push errors are larger in chains and heavier-tailed; see the README's Table 3.4).
"""

import dataclasses as dc

import numpy as np

from planning.rearrangement.actions import OFFSET_SPREAD
from planning.rearrangement.instance import Instance
from planning.rearrangement.planner import make_simulator
from planning.rearrangement.receding import receding_step

MOVED = 0.004
"""A block moved by a push (and so gets execution noise) if its centre moved more than this
many block sides (0.1 mm on Word-IcRa's 25.4 mm blocks)."""


@dc.dataclass(frozen=True)
class WorldNoise:
    """Noise of the Box2D world, in the problem's units (standard deviations)."""

    pose: float = 0.0  # of each measured x and y
    yaw: float = 0.0  # of each measured angle, rad
    execution: float = 0.0  # added to x and y of every block a push moved


@dc.dataclass(frozen=True)
class ClosedLoopTrace:
    """What happened, push by push: `states[k]` is the true state before push k (the last
    one the state the run ended in), `predicted[k]` the cost the plan predicted after push
    k, `cost[k]` and `at_goal[k]` the true cost and blocks at goal of `states[k]`."""

    states: np.ndarray  # (pushes + 1, n, 3)
    cost: np.ndarray  # (pushes + 1,)
    at_goal: np.ndarray  # (pushes + 1,)
    predicted: np.ndarray  # (pushes,)
    failed_plans: int  # plans in a row at the end that found no action lowering the cost

    @property
    def pushes(self) -> int:
        """Pushes executed."""
        return len(self.predicted)

    @property
    def success(self) -> bool:
        """Whether the run ended with every block at its goal."""
        return bool(self.at_goal[-1] == len(self.states[-1]))


def run_receding_in_box2d(instance: Instance, planning: Instance, noise: WorldNoise,
                          max_pushes: int, seed: int = 0, time_limit: float = 1.0,
                          rule: str = "final", max_failed_plans: int = 20,
                          dislodge: float = 0.0, offset_spread: float = OFFSET_SPREAD
                          ) -> ClosedLoopTrace:
    """Runs the receding executor (planning with `planning`, e.g. the controller's planning
    instance; `time_limit` CPU seconds per plan, `rule`, `dislodge` and `offset_spread` as
    receding_step's) from `instance.initial` against a Box2D world for at most `max_pushes`
    pushes, until the true state is at the goal (by `instance`'s objective) or
    `max_failed_plans` plans in a row find no action. Noise is drawn from `seed`; push k
    plans with seed (seed, k), as the controller does."""
    world = make_simulator(instance)
    rng = np.random.default_rng([seed, 1])
    moved_tolerance = MOVED * float(np.max(instance.sizes))
    state = np.array(instance.initial, dtype=float)
    states, evaluations = [state], [instance.objective.evaluate(state)]
    predicted, failed, remainder, k = [], 0, (), 0
    while (len(predicted) < max_pushes and failed < max_failed_plans
           and not evaluations[-1].success):
        decision = receding_step(planning, measure(state, noise, rng), remainder,
                                 seed=[seed, k], time_limit=time_limit, rule=rule,
                                 dislodge=dislodge, offset_spread=offset_spread)
        remainder, k = decision.remainder, k + 1
        if decision.step is None:
            failed += 1
            continue
        failed = 0
        action = decision.step.action
        world.set_state(state)
        after = world.push(np.asarray(action.start), np.asarray(action.direction),
                           action.distance).states[-1].copy()
        moved = np.linalg.norm(after[:, :2] - state[:, :2], axis=1) > moved_tolerance
        if noise.execution > 0:
            after[moved, :2] += rng.normal(0.0, noise.execution, (int(moved.sum()), 2))
        state = after
        states.append(state)
        evaluations.append(instance.objective.evaluate(state))
        predicted.append(decision.step.evaluation.cost)
    return ClosedLoopTrace(np.array(states), np.array([e.cost for e in evaluations]),
                           np.array([int(np.sum(e.at_goal)) for e in evaluations]),
                           np.array(predicted), failed)


def measure(state: np.ndarray, noise: WorldNoise, rng: np.random.Generator) -> np.ndarray:
    """`state` as a pose source with `noise` measures it."""
    measured = np.array(state, dtype=float)
    if noise.pose > 0:
        measured[:, :2] += rng.normal(0.0, noise.pose, (len(state), 2))
    if noise.yaw > 0:
        measured[:, 2] += rng.normal(0.0, noise.yaw, len(state))
    return measured
