"""The planners: epsilon-greedy policy rollouts, annealing local search (Algorithm 3) and
Iterated Local Search (Algorithm 2), thesis section 3.4.

On epsilon. Section 3.4.1 defines epsilon as the probability of a random action, and the
annealing schedule of Algorithm 3 (epsilon = 1 / (1 + exp(1 / rho)), rho = rho_0 / i) falls from
1/2 towards 0 so that random actions are frequent early in a local search, as the text says.
The epsilon values of the epsilon-greedy experiments (section 3.6.2: 0.85, 0.999, 0.999, 0.85,
0.75; 0.9999 for Word-IcRa, whose "long sequences of small corrections" need mostly greedy
actions, section 3.7.2) only make sense as the probability of a greedy action, so problem files
call that value `greedy_probability`. Algorithm 3 starts i at 1 (rho_0 / 0 is undefined).

ILS accepts a local search's sequence only if it lowers the cost-to-goal (Algorithm 2); it
accepts the sequence up to its lowest-cost state, which is the part that lowers it most.
"""

import dataclasses as dc
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from planning.rearrangement.actions import OFFSET_SPREAD, Scene, sample_action
from planning.rearrangement.instance import Instance
from planning.rearrangement.objective import Evaluation
from planning.rearrangement.rollout import PushSimulator
from planning.rearrangement.shapes import separations
from planning.rearrangement.steering import Placed, Step, rollout


@dc.dataclass
class SearchContext:
    """What every search function needs: the problem, the simulator, randomness, a deadline."""

    instance: Instance
    sim: PushSimulator
    rng: np.random.Generator
    deadline: float
    clock: Callable[[], float] = time.perf_counter
    # Polled with the deadline: returns True to end the search early (an interrupted run).
    should_stop: Callable[[], bool] = lambda: False
    # Closed-loop execution only (0: off, the thesis): pushes may not move an object that is
    # at its goal (other than their target) by more than this many object sides; a push is
    # cut before it would (steering.Placed). Measured in Drake (README): Box2D itself
    # predicted most of the moves that knocked placed blocks out in the late game, and each
    # push that touches a block carries ~1 mm that Box2D does not predict.
    keep_placed: float = 0.0
    # With keep_placed: nor may a push bring a block it moves nearer than this to a block at
    # its goal (object sides; steering.Placed). 0: off. A block pushed against a placed
    # neighbour is jammed: the fence cannot get between them to push it back.
    keep_clear: float = 0.0
    # Closed-loop execution only (0: off, the thesis): a push whose pusher travels less than
    # this (problem units), as steered, changes nothing. Measured in Drake (README): planned
    # from the pose source's noisy poses, a 0.6 mm push moved its block in 3-4 % of the
    # cases, a 1-2 mm one in 38-51 % (the fence stops ~1 mm short to cancel the longer
    # pushes' coasting).
    min_distance: float = 0.0
    # Closed-loop execution only (0: off, the thesis): the probability that a random action
    # is sampled on a block at its goal that walls in one that is not (within WALL_GAP of
    # it) instead of on a block not at its goal. The thesis samples actions only on blocks
    # not at goal (3.4.1), so a block trapped in a letter's counter-space (the c's, closed
    # by the R's left column; the hole of the R or the a) can leave only if a push on
    # another free block happens to open the pocket, as in the thesis' Word-IcRa failures
    # (3.6.4) and the end-game states measured here. Measured (README): in a Box2D world it
    # opened such a pocket; in the Drake end games it lost more placed blocks than it freed.
    dislodge: float = 0.0
    # Closed-loop execution only (default: the planner's own actions.OFFSET_SPREAD): the
    # fraction of the largest sideways offset within which the pusher's offset from its
    # target's centre is sampled. Measured in Drake (README): pushes 8-20 mm off the centre
    # turned their block twice as much as Box2D predicts (0.072 against 0.033 rad), pushes
    # within 4 mm of it 0.010 against 0.006.
    offset_spread: float = OFFSET_SPREAD

    def placed(self, evaluation: Evaluation, target: int | None = None) -> Placed | None:
        """The objects a push from a state of `evaluation` may not move (keep_placed): those
        at goal but the push's `target`; None if keep_placed is off."""
        if not self.keep_placed:
            return None
        mask = evaluation.at_goal.copy()
        if target is not None:
            mask[target] = False
        sizes, side = self.instance.sizes, float(np.max(self.instance.sizes))
        return Placed(mask, sizes, self.keep_placed * side, self.keep_clear * side)

    @property
    def scene(self) -> Scene:
        """The objects and workspace, for action sampling."""
        i = self.instance
        return Scene(i.sizes, i.pusher_size, i.bounds, i.params.velocity_set,
                     offset_spread=self.offset_spread)

    @property
    def centre_bounds(self) -> np.ndarray:
        """[[xmin, ymin], [xmax, ymax]] that the objects' centres must stay in during a push:
        the in-bounds area less half the largest object side, so that the objects' bodies stay
        in the in-bounds area (whose size the thesis' packing factors refer to, 3.6.1) and the
        virtual out-of-bounds band is left to the pusher, which can then always get behind an
        object at the edge or in a corner ("to give the robot enough space to push blocks out
        from edges and corners"). With the centres allowed up to the edge itself, a block in a
        corner could not be pushed out at all (its far side on the workspace's edge) and froze
        Sorting-24 trials."""
        half = float(np.max(self.instance.sizes)) / 2.0
        return self.instance.in_bounds + np.array([[half, half], [-half, -half]])

    def out_of_time(self) -> bool:
        """Whether the deadline has passed (or the caller asks the search to stop)."""
        return self.clock() >= self.deadline or self.should_stop()


@dc.dataclass(frozen=True)
class Plan:
    """A planner's result: the actions, the predicted states and the cost over time."""

    steps: tuple[Step, ...]  # the executed actions and the states they lead to
    initial: np.ndarray  # (n, 3) the start state
    initial_evaluation: Evaluation
    trace: tuple[tuple[float, float, float], ...]  # (seconds, cost, fraction at goal)
    seconds: float

    @property
    def final(self) -> Evaluation:
        """The evaluation of the last predicted state."""
        return self.steps[-1].evaluation if self.steps else self.initial_evaluation

    @property
    def states(self) -> np.ndarray:
        """(k + 1, n, 3) predicted states, the start state first."""
        return np.array([self.initial] + [s.state for s in self.steps])

    @property
    def success(self) -> bool:
        """Whether the last predicted state is at the goal."""
        return self.final.success


STUCK_SAMPLES = 20
"""Word-IcRa's `stuck_samples` (problem files; 0, the default, keeps the thesis' policy).
Greedy samples in a row that change nothing after which pi_epsilon takes a random action.
Section 3.4.1 draws a random action with probability epsilon per sample, and a greedy sample
that the steering function stops at once is a no-op that costs the robot nothing, so the
thesis' policy, sampling until something happens, takes a random action about once per
1 / epsilon no-op samples: in a local minimum (no greedy action helps) that is every time.
With Word-IcRa's epsilon = 1 - 0.9999 that takes ~10^4 rollouts per escape, ~4 minutes of
our Python Box2D, so a local minimum froze the search (10 of 32 blocks at goal after 10 s
and 11 after 120 s, seed 0). This reaches the same escape after STUCK_SAMPLES no-ops (18
of 32 after 60 s). On Character it made the failed trials worse (egreedy, 4 trials: 40 %
and 40 % at goal instead of 80 % and 60 %; the same successes), so it is Word-IcRa's only."""


WALL_GAP = 0.5
"""A block at its goal walls in one that is not if the gap between them is less than this
many block sides (dislodge): the 4.6 mm gaps of Word-IcRa's letters and the 10.6 mm between
them, not the blocks a cell further away."""


def walls(poses: np.ndarray, sizes: np.ndarray, at_goal: np.ndarray, gap: float
          ) -> np.ndarray:
    """Indices of the objects at goal whose gap (shapes.separations) to some object not at
    goal is less than `gap`."""
    placed, free = np.flatnonzero(at_goal), np.flatnonzero(~at_goal)
    if len(placed) == 0 or len(free) == 0:
        return placed[:0]
    p, f = placed[:, None], free[None, :]
    gaps = separations(poses[p], poses[f], sizes[p], sizes[f])
    return placed[np.any(gaps < gap, axis=1)]


def annealing_epsilon(i: int, temperature: float) -> float:
    """Algorithm 3, lines 5-6: rho = rho_0 / i, epsilon = 1 / (1 + exp(1 / rho))."""
    return 1.0 / (1.0 + math.exp(min(i / temperature, 700.0)))


def policy_step(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation, epsilon: float,
                scene: Scene, greedy: bool | None = None) -> Step | None:
    """pi_epsilon(x) (thesis 3.4.1): with probability epsilon a random action of length d_r,
    otherwise a greedy one of at most d_g stopped by the steering function, on an object not at
    its goal (`greedy` given: that kind). None when the sampled action does not change the
    state (or is shorter than ctx.min_distance)."""
    free = np.flatnonzero(~evaluation.at_goal)
    if len(free) == 0:
        return None
    if greedy is None:
        greedy = bool(ctx.rng.random() >= epsilon)
    params = ctx.instance.params
    distance = params.greedy_distance if greedy else params.random_distance
    target = int(ctx.rng.choice(free))
    if not greedy and ctx.dislodge and ctx.rng.random() < ctx.dislodge:
        sizes = ctx.instance.sizes
        wall = walls(poses, sizes, evaluation.at_goal, WALL_GAP * float(np.max(sizes)))
        target = int(ctx.rng.choice(wall)) if len(wall) else target
    action = sample_action(scene, poses, target, evaluation.goals[target], greedy, distance,
                           ctx.rng)
    if action is None:
        return None
    step = rollout(ctx.sim, ctx.instance.objective, poses, action, ctx.centre_bounds,
                   ctx.placed(evaluation, target))
    return step if step is None or step.action.distance >= ctx.min_distance else None


def egreedy_step(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation,
                 epsilon: float, scene: Scene, patience: int | None = None,
                 min_distance: float = 0.0, attempts: float = math.inf) -> Step | None:
    """The next executed action of pi_epsilon from `poses`: samples until one changes the
    state and moves the pusher at least `min_distance`, at most `attempts`
    samples. After `patience` (default the problem's `stuck_samples`; 0: never) samples in
    a row that change nothing, the next action is a random one (STUCK_SAMPLES). None if no
    sample worked."""
    if patience is None:
        patience = ctx.instance.params.stuck_samples
    patience = patience or math.inf
    failed, tried = 0, 0
    while tried < attempts and not ctx.out_of_time():
        tried += 1
        forced = False if failed >= patience else None
        step = policy_step(ctx, poses, evaluation, epsilon, scene, forced)
        if step is not None and step.action.distance >= min_distance:
            return step
        failed += 1
    return None


def local_search(ctx: SearchContext, poses: np.ndarray, evaluation: Evaluation
                 ) -> list[Step]:
    """Algorithm 3: up to N_search annealing epsilon-greedy actions from `poses`, stopping at a
    terminal state or the deadline."""
    params, scene = ctx.instance.params, ctx.scene
    steps: list[Step] = []
    for i in range(1, params.search_length + 1):
        if ctx.out_of_time():
            break
        step = policy_step(ctx, poses, evaluation, annealing_epsilon(i, params.temperature),
                           scene)
        if step is None:
            continue
        steps.append(step)
        poses, evaluation = step.state, step.evaluation
        if evaluation.success:
            break
    return steps


def best_prefix(steps: list[Step]) -> int:
    """Number of leading steps that reach the lowest cost of `steps` (the earliest lowest)."""
    costs = [s.evaluation.cost for s in steps]
    return int(np.argmin(costs)) + 1


def _trace_point(ctx: SearchContext, start: float, evaluation: Evaluation
                 ) -> tuple[float, float, float]:
    return (ctx.clock() - start, evaluation.cost, float(np.mean(evaluation.at_goal)))


def iterated_local_search(ctx: SearchContext, poses: np.ndarray,
                          warm_start: Sequence[Step] = ()) -> Plan:
    """Algorithm 2: repeats local searches from the current state, keeping a search's sequence
    (up to its best state) only if it lowers the cost-to-goal, until the goal or the deadline.
    `warm_start`, steps from `poses` (T of Algorithm 2 before the first iteration), is kept
    and extended."""
    start, first = ctx.clock(), np.asarray(poses)
    initial = evaluation = ctx.instance.objective.evaluate(poses)
    steps: list[Step] = list(warm_start)
    if steps:
        poses, evaluation = steps[-1].state, steps[-1].evaluation
    trace = [_trace_point(ctx, start, evaluation)]
    while not evaluation.success and not ctx.out_of_time():
        candidate = local_search(ctx, poses, evaluation)
        if not candidate:
            continue
        keep = best_prefix(candidate)
        if candidate[keep - 1].evaluation.cost < evaluation.cost:
            steps.extend(candidate[:keep])
            poses, evaluation = steps[-1].state, steps[-1].evaluation
            trace.append(_trace_point(ctx, start, evaluation))
    return Plan(tuple(steps), first, initial, tuple(trace), ctx.clock() - start)


def epsilon_greedy_rollouts(ctx: SearchContext, poses: np.ndarray) -> Plan:
    """epsilon-greedy policy rollouts (thesis 3.3.3 and 3.4.1): actions of pi_epsilon with a
    fixed epsilon = 1 - greedy_probability, until the goal or the deadline."""
    start, first = ctx.clock(), np.asarray(poses)
    initial = evaluation = ctx.instance.objective.evaluate(poses)
    epsilon, scene = 1.0 - ctx.instance.params.greedy_probability, ctx.scene
    steps: list[Step] = []
    trace = [_trace_point(ctx, start, evaluation)]
    while not evaluation.success and not ctx.out_of_time():
        step = egreedy_step(ctx, poses, evaluation, epsilon, scene)
        if step is None:
            continue
        steps.append(step)
        poses, evaluation = step.state, step.evaluation
        trace.append(_trace_point(ctx, start, evaluation))
    return Plan(tuple(steps), first, initial, tuple(trace), ctx.clock() - start)
