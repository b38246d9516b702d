"""Receding-horizon execution of ILS plans (beyond the thesis).

The thesis ran only epsilon-greedy on hardware, because "executing an open-loop sequence of
actions quickly leads to divergent states" (3.6.4). This executor keeps the current ILS plan
(Algorithm 2) and, before every push, (1) re-simulates the remainder of the previous plan from
the measured state (greedy actions re-steered, eq. 3.1; actions whose pre-push pose is no
longer free, or that change nothing, dropped), keeping it up to its lowest-cost state, (2)
continues ILS from there for a short time (the warm start), and (3) executes the plan's next
action only if the plan predicts a lower cost after it than now; otherwise it re-plans from
the measured state without the warm start, a few times, and reports no action. Every executed
action therefore lowers the predicted cost-to-goal.
"""

import dataclasses as dc
import math
import time

import numpy as np

from planning.rearrangement.actions import Action, Scene, blocking_intervals
from planning.rearrangement.instance import Instance
from planning.rearrangement.objective import Evaluation
from planning.rearrangement.planner import make_simulator
from planning.rearrangement.rollout import PushSimulator
from planning.rearrangement.search import SearchContext, best_prefix, iterated_local_search
from planning.rearrangement.steering import Step, rollout


@dc.dataclass(frozen=True)
class RecedingDecision:
    """What the executor does next: `step` (None: no action lowers the predicted cost) and
    the plan's remaining actions after it, the next call's warm start."""

    step: Step | None
    remainder: tuple[Action, ...]
    predicted_final_cost: float  # the plan's cost at its end (the current cost if no plan)
    warm_steps: int  # actions of the previous plan that were kept


def start_is_free(scene: Scene, poses: np.ndarray, action: Action) -> bool:
    """Whether the pusher at the action's pre-push pose overlaps no object (thesis 3.4.1)."""
    intervals = blocking_intervals(np.asarray(action.start), np.asarray(action.direction),
                                   np.asarray(scene.pusher_size), poses, scene.sizes)
    return not bool(np.any((intervals[:, 0] < 0.0) & (intervals[:, 1] > 0.0)))


def replay(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation,
           actions: tuple[Action, ...]) -> list[Step]:
    """The actions re-simulated one after another from `poses` (dropped where the pre-push
    pose is taken or nothing changes), cut at their lowest cost; empty unless that cost is
    below `evaluation.cost`."""
    steps: list[Step] = []
    scene = ctx.scene
    for action in actions:
        if not start_is_free(scene, poses, action):
            continue
        step = rollout(ctx.sim, ctx.instance.objective, poses, action, ctx.centre_bounds)
        if step is None:
            continue
        steps.append(step)
        poses = step.state
    if not steps:
        return []
    keep = best_prefix(steps)
    return steps[:keep] if steps[keep - 1].evaluation.cost < evaluation.cost else []


PLANNING_CLOCK = time.thread_time
"""The clock of the ILS budget: CPU seconds of the planning thread, so that a push gets the
same search whatever else runs on the machine (a wall-clock budget gave a trial on a shared
machine 30-50 % of the search it asked for)."""
HORIZON = 20
"""Actions of the previous plan's remainder that are re-simulated and kept (the rest is
dropped and re-planned): replaying a whole Word-IcRa plan (~700 actions) before every push
would cost ~15 s."""
RULES = ("next", "final")
"""When the plan's next action is executed: "next", if the predicted cost after it is below
the current cost; "final", if the plan's predicted cost at its end is."""


def receding_step(instance: Instance, poses: np.ndarray, remainder: tuple[Action, ...] = (),
                  seed: int | list[int] = 0, time_limit: float = 1.0,
                  sim: PushSimulator | None = None, attempts: int = 3, rule: str = "next",
                  horizon: int = HORIZON) -> RecedingDecision:
    """The next action of the receding-horizon ILS executor from measured `poses` (module
    docstring), with `remainder` the previous plan's unexecuted actions (the first `horizon`
    of them re-simulated as the warm start), `time_limit` CPU seconds of ILS per attempt, at most
    `attempts` plans, and `rule` (RULES) deciding whether the next action is executed."""
    if rule not in RULES:
        raise ValueError(f"unknown rule '{rule}'; expected one of {RULES}")
    sim = sim or make_simulator(instance)
    rng = np.random.default_rng(seed)
    poses = np.asarray(poses, dtype=float)
    evaluation = instance.objective.evaluate(poses)
    if evaluation.success:
        return RecedingDecision(None, (), evaluation.cost, 0)
    warm = replay(SearchContext(instance, sim, rng, math.inf), poses, evaluation,
                  tuple(remainder[:horizon]))
    for attempt in range(attempts):
        kept = warm if attempt == 0 else []
        ctx = SearchContext(instance, sim, rng, PLANNING_CLOCK() + time_limit,
                            clock=PLANNING_CLOCK)
        steps = iterated_local_search(ctx, poses, kept).steps
        if steps and steps[0 if rule == "next" else -1].evaluation.cost < evaluation.cost:
            rest = tuple(s.action for s in steps[1:])
            return RecedingDecision(steps[0], rest, steps[-1].evaluation.cost, len(kept))
    return RecedingDecision(None, (), evaluation.cost, 0)
