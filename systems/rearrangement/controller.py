"""Closed-loop push rearrangement (thesis 3.6.3-3.6.4): plan one push from the measured block
poses, execute it with the fence, read the poses again, replan.

`PushRearrangementController` is a LeafSystem with the station's port names: inputs
`block_<i>.pose_measured` and `pusher.deflection`, output `pusher.position`. Its state (one
abstract value, changed only in its periodic event) is a small state machine:

    wait     the fence is up; once it has settled, read the poses and plan one push
    approach lift, travel above the blocks, turn, go down behind the pre-push pose; a slide
             deflection on the way down is a top contact: lift, move `retry_offset` back
             along the push and try again (at most `max_retries` times)
    push     move along the push direction for the planned distance, less the overshoot
             measured on the last pushes (`overshoot_window`), hold, then lift -> wait
    done     the goal is reached (as measured), or the run gave up (see `reason`)
"""

from __future__ import annotations

import dataclasses as dc
import logging
import math
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, State

from hardware.pose_source import PoseMeasurement, planar_pose
from planning.rearrangement.instance import Instance
from planning.rearrangement.planner import make_simulator, next_step
from planning.rearrangement.receding import receding_step
from planning.rearrangement.steering import Step
from systems.errors import ScenarioError
from systems.rearrangement.scenario import PushExecution

log = logging.getLogger(__name__)

# The fence passes the blocks' tops slowly from this far above them to this far below, m.
TOUCH_MARGIN = 0.003
# Knots of an approach motion from the start of its slow part (the fence TOUCH_MARGIN above
# the blocks' tops) to its end; the slow part ends one knot before the end.
DESCENT_KNOTS = 3
# Overshoot samples (how much further than predicted a pushed block went, m) beyond this
# magnitude are not the fence's overshoot but a push gone differently (a block caught, a
# chain that slipped); the correction itself is kept within [0, MAX_OVERSHOOT].
MAX_OVERSHOOT = 0.005
# A push whose target the plan moves less than this along the push gives no sample, m.
MIN_SAMPLED_PUSH = 0.0005


@dc.dataclass(frozen=True)
class Motion:
    """A piecewise-linear pusher trajectory: pose q = (x, y, z, yaw) at each knot time."""

    times: np.ndarray  # (k,) increasing
    knots: np.ndarray  # (k, 4)

    @property
    def end_time(self) -> float:
        """When the last knot is reached."""
        return float(self.times[-1])

    @property
    def end(self) -> np.ndarray:
        """The last knot."""
        return self.knots[-1]

    def at(self, t: float) -> np.ndarray:
        """q at time `t` (held before the first and after the last knot)."""
        return np.array([np.interp(t, self.times, self.knots[:, i]) for i in range(4)])


@dc.dataclass(frozen=True)
class Speeds:
    """Speeds of the fence's moves (m/s, rad/s)."""

    travel: float
    vertical: float
    yaw: float
    push: float


def heading(direction: np.ndarray, yaw_now: float) -> float:
    """The fence's yaw for pushing along `direction`: the fence is symmetric front to back,
    so of the angles equivalent modulo pi, the one nearest `yaw_now`."""
    angle = math.atan2(direction[1], direction[0])
    return angle + math.pi * round((yaw_now - angle) / math.pi)


def extend(motion: Motion, targets: list[np.ndarray], speeds: Speeds, push: bool = False
           ) -> Motion:
    """`motion` followed by straight moves through `targets`, each timed by its slowest
    axis (a push runs at the push speed)."""
    times, knots = list(motion.times), list(motion.knots)
    for target in targets:
        delta = np.abs(np.asarray(target) - knots[-1])
        planar = speeds.push if push else speeds.travel
        duration = max(math.hypot(delta[0], delta[1]) / planar, delta[2] / speeds.vertical,
                       delta[3] / speeds.yaw, 1e-3)
        times.append(times[-1] + duration)
        knots.append(np.asarray(target, dtype=float))
    return Motion(np.array(times), np.array(knots))


def dwell(motion: Motion, seconds: float) -> Motion:
    """`motion` followed by standing still at its end for `seconds`."""
    return Motion(np.append(motion.times, motion.end_time + seconds),
                  np.vstack([motion.knots, motion.end]))


def hold(q: np.ndarray, t: float) -> Motion:
    """Standing still at `q` from time `t`."""
    return Motion(np.array([t]), np.array([q], dtype=float))


def average_frames(frames: tuple[tuple[np.ndarray, np.ndarray], ...]) -> np.ndarray:
    """(n, 3) poses: per block, the mean of its distinct measurements among `frames` (a
    block whose packet was lost repeats its stamp and is counted once); a yaw is averaged as
    offsets from the block's first measured yaw (its noise is far below pi)."""
    stamps = np.array([f[0] for f in frames])  # (k, n)
    poses = np.array([f[1] for f in frames])  # (k, n, 3)
    new = np.ones(stamps.shape, dtype=bool)
    new[1:] = stamps[1:] != stamps[:-1]
    weights = new / new.sum(axis=0)
    offsets = poses.copy()
    offsets[..., 2] = np.remainder(poses[..., 2] - poses[0, :, 2] + np.pi, 2 * np.pi) - np.pi
    mean = np.einsum("kn,knj->nj", weights, offsets)
    mean[:, 2] += poses[0, :, 2]
    return mean


def planning_bounds(instance: Instance, margin: float) -> np.ndarray:
    """The in-bounds area the controller plans in: `instance.in_bounds` shrunk by `margin` on
    each side, but never so far that a goal's centre leaves the area the planner keeps object
    centres in (half the largest block inside it, `SearchContext.centre_bounds`). Word-IcRa's
    outer letter cells are 16 mm from the in-bounds edge: a full 10 mm margin would have put
    3 of its 32 goals where no push may carry a block."""
    half = float(np.max(instance.sizes)) / 2.0
    goals = np.concatenate([t.goals[:, :2] for t in instance.objective.terms])
    low = np.minimum(margin, goals.min(axis=0) - half - instance.in_bounds[0])
    high = np.minimum(margin, instance.in_bounds[1] - half - goals.max(axis=0))
    return instance.in_bounds + np.array([np.maximum(low, 0.0), -np.maximum(high, 0.0)])


def planning_instance(instance: Instance, in_bounds: np.ndarray, margin: float,
                      penalty: float) -> Instance:
    """The instance the controller plans with: `in_bounds` (planning_bounds), each goal
    term's tolerance less `margin` (never below a tenth of it) and its miss `penalty`."""
    terms = tuple(dc.replace(t, tolerance=max(t.tolerance - margin, 0.1 * t.tolerance),
                             penalty=penalty) for t in instance.objective.terms)
    objective = dc.replace(instance.objective, terms=terms)
    return dc.replace(instance, in_bounds=in_bounds, objective=objective)


def receding_rules(execution: PushExecution, at_goal: int) -> tuple[str, str | None]:
    """The receding executor's rule and fallback rule with `at_goal` blocks measured at
    goal: `receding_rule` alone, or, from `detours_until` blocks on (the late game), "next"
    (no detours) falling back to `receding_rule`."""
    if execution.detours_until and at_goal >= execution.detours_until:
        return "next", execution.receding_rule
    return execution.receding_rule, None


@dc.dataclass(frozen=True)
class Push:
    """One push in metres: the fence's centre moves from `start` along `direction`."""

    start: np.ndarray  # (2,)
    direction: np.ndarray  # (2,) unit
    distance: float
    target: int
    predicted_cost: float
    # The target's centre when the push was planned (measured) and after it (predicted), m.
    origin: np.ndarray | None = None
    predicted: np.ndarray | None = None
    # The fence stops this much short of `distance` (the measured overshoot, see
    # PushExecution.overshoot_window), m.
    shortened: float = 0.0

    @property
    def end(self) -> np.ndarray:
        """Where the fence's centre stops."""
        return self.start + (self.distance - self.shortened) * self.direction


@dc.dataclass(frozen=True)
class PushRecord:
    """What happened to one planned push (for metrics and pushes.csv)."""

    time: float  # simulated time when it was planned
    target: int
    start: tuple[float, float]
    direction: tuple[float, float]
    distance: float
    # The planner's cost-to-goal (with execution.miss_penalty, if set) of the measured
    # poses it was planned from, and after the push as predicted.
    measured_cost: float
    predicted_cost: float
    objects_at_goal: int  # measured, before the push, by the problem's tolerances
    retries: int  # top contacts on its way down
    executed: bool  # false if it was given up after max_retries top contacts
    plan_seconds: float  # wall time of planning
    shortened: float = 0.0  # the fence stopped this much short of `distance` (overshoot)


@dc.dataclass(frozen=True)
class ControllerState:
    """The controller's state machine (see the module docstring)."""

    phase: str = "wait"
    motion: Motion | None = None
    push: Push | None = None
    retries: int = 0
    planned: int = 0  # plans made so far (push k plans with seed (seed, k))
    failed_plans: int = 0  # consecutive plans that found no useful push
    top_contacts: int = 0
    stale_plans: int = 0  # plans made from poses captured before the last push ended
    records: tuple[PushRecord, ...] = ()
    reason: str = ""  # why the run is done
    # method "receding": the current ILS plan's steps after the push being executed, in
    # problem units, with their predicted states (the next plan's warm start).
    remainder: tuple[Step, ...] = ()
    # The last executed push, until the poses after it are read (an overshoot sample).
    last_push: Push | None = None
    # How much further than predicted the pushed blocks went, m (the latest last).
    overshoots: tuple[float, ...] = ()
    # Pose frames captured since the fence stopped (execution.pose_frames > 1): each the
    # blocks' capture stamps (n,) and measured poses (n, 3) in problem units.
    frames: tuple[tuple[np.ndarray, np.ndarray], ...] = ()
    # The measured poses said every block is at goal; the average of
    # execution.confirm_frames frames decides.
    confirming: bool = False
    # The measured poses (n, 3, problem units) of the controller's last decision: the
    # poses it last planned from, or confirmed the goal on (None before the first).
    decided_on: np.ndarray | None = None

    @property
    def pushes(self) -> int:
        """Pushes executed."""
        return sum(r.executed for r in self.records)

    def __deepcopy__(self, memo: dict) -> ControllerState:
        """The state itself: it is immutable (frozen, its tuples hold frozen records whose
        arrays are never written), and the controller changes it only by setting a new one.
        Drake clones an abstract state (a deep copy) at every event, 50 times a simulated
        second; copying the growing push records made that 65 % of a 30-minute Word-IcRa
        run's time (py-spy, receding executor, at t = 1600 s)."""
        return self


class PushRearrangementController(LeafSystem):
    """Plans and executes pushes one at a time from the measured poses (module docstring)."""

    def __init__(self, instance: Instance, execution: PushExecution, blocks: list[str],
                 block_height: float, fence_height: float, length_unit: float,
                 start_xy: np.ndarray):
        super().__init__()
        shrunk = planning_bounds(instance, execution.band_margin / length_unit)
        if np.any(shrunk[1] <= shrunk[0]):
            raise ScenarioError(f"execution.band_margin {execution.band_margin} leaves no room "
                             "inside the out-of-bounds band")
        self._goal = instance.objective
        # The run ends on the tolerances less goal_margin; the planner aims aim_margin further.
        self._finish = planning_instance(instance, shrunk, execution.goal_margin / length_unit,
                                         0.0).objective
        self._instance = planning_instance(
            instance, shrunk, (execution.goal_margin + execution.aim_margin) / length_unit,
            execution.miss_penalty / length_unit)
        # The stop test and the planner once its own goal holds: stop_margin further in.
        stop = (execution.goal_margin + execution.stop_margin) / length_unit
        self._stop = planning_instance(instance, shrunk, stop, 0.0).objective
        self._end_game = planning_instance(instance, shrunk, stop + execution.aim_margin
                                           / length_unit, execution.miss_penalty / length_unit)
        self._execution = execution
        self._unit = length_unit
        self._sim = make_simulator(instance)  # scratch: set_state() resets it before each use
        self._z_push = block_height / 2
        # execution.keep_placed and keep_clear in object sides (SearchContext).
        side = length_unit * float(np.max(instance.sizes))
        self._keep_placed = execution.keep_placed / side
        self._keep_clear = execution.keep_clear / side
        self._z_travel = block_height + execution.clearance + fence_height / 2
        # The fence's centre heights between which it passes the blocks' tops slowly.
        top = block_height + fence_height / 2
        self._touch_band = (top + TOUCH_MARGIN, top - TOUCH_MARGIN)
        e = execution
        self._speeds = Speeds(e.travel_speed, e.vertical_speed, e.yaw_speed, e.push_speed)
        self._lift_speeds = dc.replace(self._speeds, vertical=e.lift_speed)
        self._pose_ports = [
            self.DeclareAbstractInputPort(f"{name}.pose_measured",
                                          AbstractValue.Make(PoseMeasurement()))
            for name in blocks]
        self._deflection = self.DeclareVectorInputPort("pusher.deflection", 1)
        # Where the fence starts: at travel height above `start_xy` (metres), heading +x.
        self.initial_position = np.array([*start_xy, self._z_travel, 0.0])
        start = ControllerState(motion=hold(self.initial_position, 0.0))
        self._state = self.DeclareAbstractState(AbstractValue.Make(start))
        self.DeclareVectorOutputPort("pusher.position", 4, self._output,
                                     prerequisites_of_calc={self.all_state_ticket(),
                                                            self.time_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=e.control_period,
                                                    offset_sec=0.0, update=self._update)

    def state(self, context: Context) -> ControllerState:
        """The controller's state in `context` (its own context)."""
        return context.get_abstract_state(self._state).get_value()

    def _output(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.state(context).motion.at(context.get_time()))

    def _update(self, context: Context, state: State) -> None:
        s, t = self.state(context), context.get_time()
        handler = {"wait": self._wait, "approach": self._approach, "push": self._pushing,
                   "done": lambda context, s, t: s}[s.phase]
        new = handler(context, s, t)
        if new is not s:
            state.get_mutable_abstract_state(self._state).set_value(new)

    def measured_poses(self, context: Context, since: float = -math.inf
                       ) -> np.ndarray | None:
        """(n, 3) measured block poses in problem units; None until every block has a
        measurement captured at `since` or later."""
        stamps, poses = self._frame(context)
        return poses if np.all(stamps >= since) else None  # NaN (no packet yet) fails too

    def _frame(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        """The pose ports' current values: capture stamps (n,), NaN before a block's first
        packet, and poses (n, 3) in problem units."""
        measurements = [port.Eval(context) for port in self._pose_ports]
        poses = np.array([planar_pose(m.pose) for m in measurements])
        poses[:, :2] /= self._unit
        return np.array([m.stamp for m in measurements]), poses

    def _wait(self, context: Context, s: ControllerState, t: float) -> ControllerState:
        e = self._execution
        s = self._collect_frame(context, s)
        settled = s.motion.end_time + e.settle_time
        if t < settled - 1e-9:
            return s
        # Poses captured after the fence stopped (`pose_frames` of them averaged); if
        # packets are lost for longer than `max_pose_age`, fewer frames, or failing those
        # the last poses received, are used (the latter counted as a stale plan).
        late = t >= settled + e.max_pose_age
        poses = self._fresh_poses(context, s, late)
        stale = poses is None and late
        if stale:
            poses = self.measured_poses(context)
        if poses is None:
            return s
        s = dc.replace(s, frames=(), decided_on=poses)
        if stale:
            log.warning("t = %.2f: planning from poses older than the last push", t)
            s = dc.replace(s, stale_plans=s.stale_plans + 1)
        else:
            s = self._sample_overshoot(s, poses)
        # Done when the tolerances less goal_margin and stop_margin hold, on the average of
        # confirm_frames frames once one frame is within them less goal_margin alone (the
        # planner's own goal test is tighter by aim_margin).
        if self._finish.evaluate(poses).success:
            if e.confirm_frames > 1 and not s.confirming and not stale:
                return dc.replace(s, confirming=True)
            if self._stop.evaluate(poses).success:
                return dc.replace(s, phase="done", reason="goal reached (measured)")
        s = dc.replace(s, confirming=False)
        instance = self._instance
        evaluation = instance.objective.evaluate(poses)
        if evaluation.success:  # the planner's goal holds, the stop test does not
            instance = self._end_game
            evaluation = instance.objective.evaluate(poses)
        at_goal = self._goal.evaluate(poses).at_goal
        if s.pushes >= self._execution.max_pushes:
            return dc.replace(s, phase="done", reason="max_pushes reached")
        return self._plan(s, t, poses, evaluation, int(np.sum(at_goal)), instance)

    def _collect_frame(self, context: Context, s: ControllerState) -> ControllerState:
        """`s` with the pose ports' current frame added to its frames if it is new and was
        captured after the fence stopped (only with `pose_frames` > 1, or confirming)."""
        if self._execution.pose_frames == 1 and not s.confirming:
            return s
        stamps, poses = self._frame(context)
        if not np.all(stamps >= s.motion.end_time):  # NaN (no packet yet) fails too
            return s
        if s.frames and np.array_equal(stamps, s.frames[-1][0]):
            return s
        return dc.replace(s, frames=(*s.frames, (stamps, poses)))

    def _fresh_poses(self, context: Context, s: ControllerState, late: bool
                     ) -> np.ndarray | None:
        """The poses to plan from, captured after the fence stopped: the latest frame, or
        the average of `pose_frames` frames (`confirm_frames` when confirming; of fewer
        when `late`); None if there are none yet."""
        e = self._execution
        needed = e.confirm_frames if s.confirming else e.pose_frames
        if needed == 1:
            return self.measured_poses(context, since=s.motion.end_time)
        if len(s.frames) >= needed or (late and s.frames):
            return average_frames(s.frames)
        return None

    def _plan(self, s: ControllerState, t: float, poses: np.ndarray, evaluation,
              at_goal: int, instance: Instance) -> ControllerState:
        e = self._execution
        wall = time.perf_counter()
        if e.method == "receding":
            rule, fallback = receding_rules(e, at_goal)
            decision = receding_step(instance, poses, s.remainder,
                                     seed=[e.seed, s.planned], time_limit=e.replan_time_limit,
                                     step_budget=e.replan_steps,
                                     sim=self._sim, rule=rule, fallback_rule=fallback,
                                     keep_placed=self._keep_placed if at_goal
                                     >= e.keep_placed_from else 0.0,
                                     min_distance=e.receding_min_push / self._unit,
                                     keep_clear=self._keep_clear, dislodge=e.dislodge,
                                     offset_spread=e.offset_spread)
            step, s = decision.step, dc.replace(s, remainder=decision.remainder)
        else:
            step = next_step(instance, poses, e.method or None, seed=[e.seed, s.planned],
                             time_limit=e.replan_time_limit, sim=self._sim,
                             min_distance=e.min_push / self._unit)
        seconds = time.perf_counter() - wall
        if step is None:
            failed = s.failed_plans + 1
            if failed >= e.max_failed_plans:
                return dc.replace(s, phase="done", planned=s.planned + 1,
                                  reason=f"no useful push in {failed} plans")
            return dc.replace(s, planned=s.planned + 1, failed_plans=failed)
        a = step.action
        distance = a.distance * self._unit
        push = Push(np.asarray(a.start) * self._unit, np.asarray(a.direction), distance,
                    a.target, step.evaluation.cost, origin=poses[a.target, :2] * self._unit,
                    predicted=step.state[a.target, :2] * self._unit,
                    shortened=min(self.overshoot_correction(s), distance))
        record = PushRecord(t, a.target, tuple(push.start), tuple(push.direction),
                            push.distance, evaluation.cost, push.predicted_cost,
                            at_goal, 0, False, seconds,
                            push.shortened)
        log.debug("t = %.2f: push %d on block %d (cost %.4g -> %.4g predicted)", t,
                  s.planned, a.target, evaluation.cost, push.predicted_cost)
        return self.begin_push(dc.replace(s, planned=s.planned + 1, failed_plans=0,
                                          records=(*s.records, record)), push, t)

    def overshoot_correction(self, s: ControllerState) -> float:
        """How much short of its planned distance the fence stops, m: the median of the
        overshoot samples (the last `overshoot_window`; 0 if the window is 0 or empty)."""
        if self._execution.overshoot_window == 0 or not s.overshoots:
            return 0.0
        return float(np.clip(np.median(s.overshoots), 0.0, MAX_OVERSHOOT))

    def _sample_overshoot(self, s: ControllerState, poses: np.ndarray) -> ControllerState:
        """`s` with the last push's overshoot sample from the `poses` measured after it: how
        much further along the push its target went than the plan predicted, plus what the
        fence was shortened by (so a sample measures the fence's travel, not the correction)."""
        push = s.last_push
        if push is None:
            return s
        s = dc.replace(s, last_push=None)
        if (self._execution.overshoot_window == 0 or push.predicted is None
                or (push.predicted - push.origin) @ push.direction < MIN_SAMPLED_PUSH):
            return s
        measured = poses[push.target, :2] * self._unit
        sample = float((measured - push.predicted) @ push.direction) + push.shortened
        if abs(sample) > MAX_OVERSHOOT:
            return s
        return dc.replace(s, overshoots=(*s.overshoots, sample)[-self._execution.overshoot_window:])

    def begin_push(self, s: ControllerState, push: Push, t: float) -> ControllerState:
        """State `s` changed to start executing `push` at time `t` from where the fence is
        (the last record of `s` is the push's)."""
        motion = self._approach_motion(hold(s.motion.at(t), t), push)
        return dc.replace(s, phase="approach", motion=motion, push=push, retries=0)

    def _approach_motion(self, motion: Motion, push: Push) -> Motion:
        """Up to the travel height, over the pre-push pose, turned, down to push height."""
        q = motion.end
        yaw = heading(push.direction, q[3])
        x, y = push.start
        up = [q[0], q[1], max(q[2], self._z_travel), q[3]]
        above = np.array([x, y, self._z_travel, yaw])
        motion = extend(motion, [np.array(up)], self._lift_speeds)
        motion = dwell(extend(motion, [above], self._speeds), self._execution.dwell)
        # Down to just above the blocks' tops, slowly past them (where a top contact
        # happens, so that the fence lands gently), then down to push height.
        touch = [np.array([x, y, z, yaw]) for z in self._touch_band]
        motion = extend(motion, [touch[0]], self._speeds)
        motion = extend(motion, [touch[1]], dc.replace(self._speeds,
                                                       vertical=self._execution.touch_speed))
        return extend(motion, [np.array([x, y, self._z_push, yaw])],
                      dc.replace(self._speeds, vertical=self._execution.plunge_speed))

    def _approach(self, context: Context, s: ControllerState, t: float) -> ControllerState:
        # The slide is watched only while the fence passes the blocks' tops slowly (a top
        # contact can only happen there: below them it is beside the blocks): the fast moves
        # before and after deflect it by the fence's inertia alone.
        times = s.motion.times
        passing = len(times) > DESCENT_KNOTS and times[-DESCENT_KNOTS] <= t <= times[-2]
        if passing and (self._deflection.Eval(context)[0]
                           > self._execution.top_contact_threshold):
            return self._top_contact(s, t)
        if t < s.motion.end_time:
            return s
        end = np.array([*s.push.end, self._z_push, s.motion.end[3]])
        motion = extend(hold(s.motion.end, t), [end], self._speeds, push=True)
        return dc.replace(s, phase="push", motion=dwell(motion, self._execution.push_dwell))

    def _top_contact(self, s: ControllerState, t: float) -> ControllerState:
        """Thesis 3.6.3: "On top-contact, the pusher was repositioned 3 mm behind and the
        action retried"; after `max_retries` the push is given up and the controller
        replans."""
        e = self._execution
        lifted = self._lift(s.motion.at(t), t)
        contacts = s.top_contacts + 1
        if s.retries >= e.max_retries:
            log.info("t = %.2f: push on block %d given up after %d top contacts", t,
                     s.push.target, s.retries + 1)
            return dc.replace(s, phase="wait", motion=lifted, push=None,
                              top_contacts=contacts)
        # The same end: the push starts further back and is that much longer.
        push = dc.replace(s.push, start=s.push.start - e.retry_offset * s.push.direction,
                          distance=s.push.distance + e.retry_offset)
        records = (*s.records[:-1], dc.replace(s.records[-1], retries=s.retries + 1,
                                               start=tuple(push.start),
                                               distance=push.distance))
        return dc.replace(s, motion=self._approach_motion(lifted, push), push=push,
                          retries=s.retries + 1, top_contacts=contacts, records=records)

    def _pushing(self, context: Context, s: ControllerState, t: float) -> ControllerState:
        if t < s.motion.end_time:
            return s
        records = (*s.records[:-1], dc.replace(s.records[-1], executed=True))
        return dc.replace(s, phase="wait", motion=self._lift(s.motion.end, t), push=None,
                          records=records, last_push=s.push)

    def _lift(self, q: np.ndarray, t: float) -> Motion:
        """Straight up from `q` at time `t` to the travel height."""
        return extend(hold(q, t), [np.array([q[0], q[1], self._z_travel, q[3]])],
                      self._lift_speeds)
