"""The planner's entry point: plan one instance with ILS or epsilon-greedy rollouts."""

import time

import numpy as np

from planning.rearrangement.box2d_sim import Box2DPushSim
from planning.rearrangement.instance import Instance
from planning.rearrangement.rollout import PushSimulator
from planning.rearrangement.search import (
    Plan,
    SearchContext,
    epsilon_greedy_rollouts,
    iterated_local_search,
)

METHODS = {"ils": iterated_local_search, "egreedy": epsilon_greedy_rollouts}


def make_simulator(instance: Instance) -> Box2DPushSim:
    """The Box2D rollout simulator of `instance`'s blocks and pusher."""
    return Box2DPushSim(instance.sizes, tuple(instance.pusher_size))


def plan(instance: Instance, method: str | None = None, seed: int = 0,
         time_limit: float | None = None, sim: PushSimulator | None = None) -> Plan:
    """Plans pushes from `instance.initial` to its goal with `method` ("ils", Algorithm 2, or
    "egreedy"; default the problem's) within `time_limit` seconds (default the problem's),
    with random numbers from `seed`."""
    method = method or instance.params.method
    limit = instance.params.time_limit if time_limit is None else time_limit
    sim = sim or make_simulator(instance)
    ctx = SearchContext(instance, sim, np.random.default_rng(seed), time.perf_counter() + limit)
    return METHODS[method](ctx, instance.initial)
