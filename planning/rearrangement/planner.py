"""The planner's entry point: plan one instance with ILS or epsilon-greedy rollouts."""

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from planning.rearrangement.box2d_sim import Box2DPushSim
from planning.rearrangement.instance import Instance
from planning.rearrangement.rollout import PushSimulator
from planning.rearrangement.search import (
    Plan,
    SearchContext,
    egreedy_step,
    epsilon_greedy_rollouts,
    iterated_local_search,
)
from planning.rearrangement.steering import Step

METHODS = {"ils": iterated_local_search, "egreedy": epsilon_greedy_rollouts}


def make_simulator(instance: Instance) -> Box2DPushSim:
    """The Box2D rollout simulator of `instance`'s blocks and pusher."""
    return Box2DPushSim(instance.sizes, tuple(instance.pusher_size))


def plan(instance: Instance, method: str | None = None, seed: int = 0,
         time_limit: float | None = None, sim: PushSimulator | None = None,
         should_stop: Callable[[], bool] | None = None) -> Plan:
    """Plans pushes from `instance.initial` to its goal with `method` ("ils", Algorithm 2, or
    "egreedy"; default the problem's) within `time_limit` seconds (default the problem's),
    with random numbers from `seed`. `should_stop`, polled with the deadline, ends the
    search early (the best plan so far is returned)."""
    method = method or instance.params.method
    limit = instance.params.time_limit if time_limit is None else time_limit
    sim = sim or make_simulator(instance)
    ctx = SearchContext(instance, sim, np.random.default_rng(seed), time.perf_counter() + limit)
    if should_stop is not None:
        ctx.should_stop = should_stop
    return METHODS[method](ctx, instance.initial)


def next_step(instance: Instance, poses: np.ndarray, method: str | None = None,
              seed: int | Sequence[int] = 0, time_limit: float = 1.0,
              sim: PushSimulator | None = None, attempts: int = 50,
              min_distance: float = 0.0) -> Step | None:
    """The one action that closed-loop execution runs next from measured `poses` (thesis 3.6.4:
    "executes just one action from a policy, then [...] updates the estimated task state, and
    replans"), with its predicted outcome. "egreedy": one action of pi_epsilon (up to
    `attempts` samples until one changes the state, a random one after STUCK_SAMPLES
    no-ops); "ils": the first action of an ILS plan of `time_limit` seconds. Egreedy skips
    actions whose push, as steered, is shorter than `min_distance` (a push below the
    execution's accuracy changes nothing real). None when no action helps (or the state is
    already at the goal)."""
    method = method or instance.params.method
    sim = sim or make_simulator(instance)
    rng = np.random.default_rng(seed)
    poses = np.asarray(poses, dtype=float)
    if method == "ils":
        ctx = SearchContext(instance, sim, rng, time.perf_counter() + time_limit)
        steps = iterated_local_search(ctx, poses).steps
        return steps[0] if steps else None
    if method != "egreedy":
        raise ValueError(f"unknown method '{method}'; expected 'ils' or 'egreedy'")
    evaluation = instance.objective.evaluate(poses)
    if evaluation.success:
        return None
    ctx = SearchContext(instance, sim, rng, math.inf)
    epsilon = 1.0 - instance.params.greedy_probability
    return egreedy_step(ctx, poses, evaluation, epsilon, ctx.scene, min_distance=min_distance,
                        attempts=attempts)
