"""Receding-horizon execution of ILS plans (beyond the thesis).

The thesis ran only epsilon-greedy on hardware, because "executing an open-loop sequence of
actions quickly leads to divergent states" (3.6.4). This executor keeps the current ILS plan
(Algorithm 2) and, before every push, (1) re-simulates the remainder of the previous plan from
the measured state (greedy actions re-steered, eq. 3.1; a pre-push pose that an object now
overlaps moved back, as the thesis' top-contact retry does; actions whose pre-push pose is
still taken, or that change nothing, dropped) up to a horizon, (2) keeps the plan's steps
beyond the horizon as they were predicted if the re-simulated state at the horizon is where
the plan expected it (every block within the tracking tolerance), and otherwise keeps the
re-simulated part up to its lowest-cost state, (3) continues ILS from the end of what it kept
for a short time (the warm start: the plan's frontier moves on, as in Algorithm 2), and (4)
executes the plan's next action only if the plan predicts a lower cost than now (after the
action, or at the plan's end); otherwise it re-plans from the measured state without the
warm start, a few times, and reports no action.

Re-simulating the plan is what the pose noise breaks: the planner puts the pusher 0.01 block
sides from the objects (actions.GAP), so a measurement a fraction of a millimetre off made a
planned pre-push pose overlap a block and the action was dropped (6-11 of 20 with 0.5 mm
noise on Word-IcRa). A taken pre-push pose is now moved back along the push, at most as far
as the thesis' top-contact retry (free_start); with that, the executor in a Box2D world
with 0.5 mm pose noise (Word-IcRa trial 0, 1 CPU s per push) reached cost 0.86 after 300
pushes, against 1.52 without it and 0.93 for open-loop ILS after 300 actions. The kept tail
mattered less: it was kept before 17 of those 300 pushes.
"""

import dataclasses as dc
import math
import time
from collections.abc import Callable

import numpy as np

from planning.rearrangement.actions import (
    OFFSET_SPREAD,
    Action,
    Scene,
    blocking_intervals,
    free_backoff,
)
from planning.rearrangement.instance import Instance
from planning.rearrangement.objective import Evaluation
from planning.rearrangement.planner import make_simulator
from planning.rearrangement.rollout import PushSimulator
from planning.rearrangement.search import SearchContext, best_prefix, iterated_local_search
from planning.rearrangement.steering import Step, rollout


@dc.dataclass(frozen=True)
class RecedingDecision:
    """What the executor does next: `step` (None: no action lowers the predicted cost) and
    the plan's remaining steps after it, the next call's warm start."""

    step: Step | None
    remainder: tuple[Step, ...]  # with the states the plan predicts
    predicted_final_cost: float  # the plan's cost at its end (the current cost if no plan)
    warm_steps: int  # actions of the previous plan that were kept


def start_is_free(scene: Scene, poses: np.ndarray, action: Action) -> bool:
    """Whether the pusher at the action's pre-push pose overlaps no object (thesis 3.4.1)."""
    intervals = blocking_intervals(np.asarray(action.start), np.asarray(action.direction),
                                   np.asarray(scene.pusher_size), poses, scene.sizes)
    return not bool(np.any((intervals[:, 0] < 0.0) & (intervals[:, 1] > 0.0)))


RETRY_SHIFT = 0.12
"""Largest shift, in block sides, of a re-simulated action's pre-push pose back along its
direction when an object now overlaps it: the thesis' top-contact retry (3 mm behind on
25.4 mm blocks, 3.6.3). The planner places the pusher 0.01 block sides from the objects
(actions.GAP), so a measurement a fraction of a millimetre off makes a planned pose overlap:
without the shift, re-simulating 20 Word-IcRa actions from poses with 0.5 mm noise dropped
6-11 of them."""


def free_start(scene: Scene, poses: np.ndarray, action: Action) -> Action | None:
    """The action with its pre-push pose moved back along its direction (at most
    RETRY_SHIFT block sides) to the nearest pose that overlaps no object, its push lengthened
    by the same; None if there is none that near."""
    if start_is_free(scene, poses, action):
        return action
    start, direction = np.asarray(action.start), np.asarray(action.direction)
    size = float(np.max(scene.sizes))
    # free_backoff clears every object but its `target`; len(poses) names none of them.
    back = free_backoff(start, direction, np.asarray(scene.pusher_size), poses, scene.sizes,
                        len(poses), 0.0, 1e-3 * size)
    if back > RETRY_SHIFT * size:
        return None
    return dc.replace(action, start=start - back * direction, distance=action.distance + back)


def resimulate(ctx: SearchContext, poses: np.ndarray, actions: tuple[Action, ...]
               ) -> tuple[list[Step], int]:
    """The actions re-simulated one after another from `poses` (pre-push poses moved back
    where an object now overlaps them, free_start), dropping those whose pre-push pose is
    still taken or that change nothing (or are now shorter than ctx.min_distance); also the
    number dropped."""
    steps: list[Step] = []
    scene, dropped = ctx.scene, 0
    evaluation = ctx.instance.objective.evaluate(poses) if ctx.keep_placed else None
    for action in actions:
        moved = free_start(scene, poses, action)
        step = (rollout(ctx.sim, ctx.instance.objective, poses, moved, ctx.centre_bounds,
                        ctx.placed(evaluation, action.target) if evaluation is not None else None)
                if moved is not None else None)
        if step is None or step.action.distance < ctx.min_distance:
            dropped += 1
            continue
        steps.append(step)
        poses, evaluation = step.state, step.evaluation
    return steps, dropped


def lowering_prefix(steps: list[Step], evaluation: Evaluation) -> list[Step]:
    """`steps` cut at their lowest cost; empty unless that cost is below `evaluation.cost`."""
    if not steps:
        return []
    keep = best_prefix(steps)
    return steps[:keep] if steps[keep - 1].evaluation.cost < evaluation.cost else []


def replay(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation,
           actions: tuple[Action, ...]) -> list[Step]:
    """The actions re-simulated from `poses` (resimulate), cut at their lowest cost; empty
    unless that cost is below `evaluation.cost`."""
    return lowering_prefix(resimulate(ctx, poses, actions)[0], evaluation)


def tracks(instance: Instance, state: np.ndarray, predicted: np.ndarray,
           tolerance: float) -> bool:
    """Whether every object of `state` is within `tolerance` of its pose in `predicted`:
    positions by distance, angles (modulo the object's symmetry) as arc length at the
    object's half diagonal."""
    offset = np.linalg.norm(state[:, :2] - predicted[:, :2], axis=1)
    period = 2.0 * np.pi / instance.symmetry
    turn = np.abs((state[:, 2] - predicted[:, 2] + period / 2) % period - period / 2)
    arc = turn * np.linalg.norm(instance.sizes, axis=1) / 2.0
    return bool(np.all(offset < tolerance) and np.all(arc < tolerance))


def warm_start(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation,
               remainder: tuple[Step, ...], horizon: int, tolerance: float) -> list[Step]:
    """Steps (1)-(2) of the module docstring: the previous plan re-simulated up to `horizon`
    from the measured `poses`, followed by its predicted tail if the re-simulation tracks the
    prediction."""
    head, tail = remainder[:horizon], remainder[horizon:]
    steps, dropped = resimulate(ctx, poses, tuple(s.action for s in head))
    if tail and steps and dropped == 0 and tracks(ctx.instance, steps[-1].state,
                                                   head[-1].state, tolerance):
        return steps + list(tail)
    return lowering_prefix(steps, evaluation)


PLANNING_CLOCK = time.thread_time
"""The clock of the ILS budget: CPU seconds of the planning thread, so that a push gets the
same search whatever else runs on the machine (a wall-clock budget gave a trial on a shared
machine 30-50 % of the search it asked for). A `step_budget` replaces it by a count of the
simulator's Box2D steps, which makes a plan the same on any machine."""
HORIZON = 20
"""Actions of the previous plan's remainder that are re-simulated from the measured state
before every push (the rest is kept as predicted, or dropped): replaying a whole Word-IcRa
plan (~700 actions) before every push would cost ~15 s."""
RULES = ("next", "final")
"""When the plan's next action is executed: "next", if the predicted cost after it is below
the current cost; "final", if the plan's predicted cost at its end is."""


def receding_step(instance: Instance, poses: np.ndarray, remainder: tuple[Step, ...] = (),
                  seed: int | list[int] = 0, time_limit: float = 1.0,
                  sim: PushSimulator | None = None, attempts: int = 3, rule: str = "next",
                  horizon: int = HORIZON, tolerance: float | None = None,
                  fallback_rule: str | None = None, keep_placed: float = 0.0,
                  min_distance: float = 0.0, keep_clear: float = 0.0,
                  dislodge: float = 0.0, offset_spread: float = OFFSET_SPREAD,
                  step_budget: int = 0) -> RecedingDecision:
    """The next action of the receding-horizon ILS executor from measured `poses` (module
    docstring), with `remainder` the previous plan's unexecuted steps (the first `horizon`
    of them re-simulated; the rest kept if the re-simulation tracks the plan within
    `tolerance`, default the smallest goal tolerance), `time_limit` CPU seconds of ILS per
    attempt, at most `attempts` plans, and `rule` (RULES) deciding whether the next action is
    executed; if no plan satisfies `rule`, the first that satisfies `fallback_rule` (if
    given) is executed instead. With `keep_placed` (SearchContext.keep_placed) the plans may
    not move blocks at goal (nor, with `keep_clear`, push blocks against them); if none of
    the `attempts` finds an action, one more plan may.
    No plan has a push shorter than `min_distance` (SearchContext.min_distance); `dislodge`
    and `offset_spread` are SearchContext's. With `step_budget` > 0 each attempt's ILS gets
    that many of the simulator's Box2D steps (`sim.steps_taken`) instead of `time_limit`:
    a decision is then a function of its inputs alone (the CPU time a search gets varies
    with the machine, and over a 30-minute run that changed which blocks ended at goal)."""
    for name in (rule, fallback_rule or rule):
        if name not in RULES:
            raise ValueError(f"unknown rule '{name}'; expected one of {RULES}")
    sim = sim or make_simulator(instance)
    rng = np.random.default_rng(seed)
    poses = np.asarray(poses, dtype=float)
    evaluation = instance.objective.evaluate(poses)
    if evaluation.success:
        return RecedingDecision(None, (), evaluation.cost, 0)
    if tolerance is None:
        tolerance = min_goal_tolerance(instance)
    warm = warm_start(SearchContext(instance, sim, rng, math.inf, keep_placed=keep_placed,
                                    min_distance=min_distance, keep_clear=keep_clear),
                      poses, evaluation, tuple(remainder), horizon, tolerance)
    clock, budget = planning_clock(sim, time_limit, step_budget)
    fallback = None
    for attempt, keep in enumerate([keep_placed] * attempts + ([0.0] if keep_placed else [])):
        kept = warm if attempt == 0 else []
        ctx = SearchContext(instance, sim, rng, clock() + budget,
                            clock=clock, keep_placed=keep, min_distance=min_distance,
                            keep_clear=keep_clear if keep else 0.0, dislodge=dislodge,
                            offset_spread=offset_spread)
        steps = iterated_local_search(ctx, poses, kept).steps
        decision = RecedingDecision(steps[0], tuple(steps[1:]), steps[-1].evaluation.cost,
                                    len(kept)) if steps else None
        if decision and satisfies(steps, rule, evaluation.cost):
            return decision
        if (fallback is None and fallback_rule and decision
                and satisfies(steps, fallback_rule, evaluation.cost)):
            fallback = decision
    return fallback or RecedingDecision(None, (), evaluation.cost, 0)


def planning_clock(sim: PushSimulator, time_limit: float, step_budget: int
                   ) -> tuple[Callable[[], float], float]:
    """The clock of an attempt's ILS and its budget on it: the simulator's Box2D steps and
    `step_budget` if that is positive, else PLANNING_CLOCK and `time_limit`."""
    if step_budget <= 0:
        return PLANNING_CLOCK, time_limit
    if not hasattr(sim, "steps_taken"):
        raise ValueError("a step budget needs a simulator that counts its steps")
    return (lambda: float(sim.steps_taken)), float(step_budget)


def satisfies(steps: list[Step], rule: str, cost: float) -> bool:
    """Whether a plan's next action may be executed under `rule` (RULES) from a state of
    `cost`: "next", if the plan's cost after it is lower; "final", if its cost at its end is."""
    return steps[0 if rule == "next" else -1].evaluation.cost < cost


def min_goal_tolerance(instance: Instance) -> float:
    """The smallest goal tolerance of the problem's terms (delta of thesis 3.4.1)."""
    return float(min(term.tolerance for term in instance.objective.terms))
