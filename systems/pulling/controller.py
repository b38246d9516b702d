"""A Cartesian pulling controller: it lowers the finger into a hole of the tracked body,
pulls the hole along a path on the table and raises the finger (thesis section 2.6.2).

The controller plans once, from the mean of the first `pose_samples` distinct pose
measurements of the body (the body lies still until the finger reaches it, so averaging only
removes the measurement noise, which would otherwise shift the whole pull by one noise
sample): a path planner (a straight line, or the convergent-pull planner of `planned_pull.py`) maps
the measured pose to the hole and the path it is pulled along. The output, the desired
pose of the finger tip, feeds Drake's differential inverse kinematics, whose joint
positions drive the arm through `abb.position`.
"""

import dataclasses as dc
import math
from collections.abc import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, LeafSystem, State

from hardware.pose_source import PoseMeasurement
from planning.value_checks import COUNT, FINITE, NON_NEGATIVE, POSITIVE, vector


@dc.dataclass
class FingerMotion:
    """How the finger moves, whatever the path (the fields every pulling task shares)."""

    # The tracked body to pull (a body of the plant and of the pose source).
    body: str = "rectangle"
    # Finger speed while pulling, m/s (the thesis pulls at 25 mm/s).
    speed: float = 0.025
    # Height of the flange (tool0) in the world while moving above the table, metres
    # (0.470 m in the thesis' robot base frame).
    safe_height: float = 0.470
    # Height of the flange while the finger is in the hole, metres (0.435 m there).
    contact_height: float = 0.435
    # Finger speed when moving between holes above the table, m/s.
    approach_speed: float = 0.10
    # Finger speed when lowering into and rising out of the hole, m/s.
    vertical_speed: float = 0.02
    # The earliest time at which the controller plans, seconds (it also waits for a pose).
    start_time: float = 0.1
    # The goal pose of the body, [x, y, yaw_deg], against which the run reports its error
    # (the planned pull plans to it); empty for none.
    goal: list[float] = dc.field(default_factory=list)
    # The plan is made from the mean of this many distinct pose measurements (distinct
    # capture stamps) received from start_time on; 1: from the first one.
    pose_samples: int = 1

    __checks__ = {"speed": POSITIVE, "safe_height": FINITE, "contact_height": FINITE,
                  "approach_speed": POSITIVE, "vertical_speed": POSITIVE,
                  "start_time": NON_NEGATIVE, "goal": vector(0, 3), "pose_samples": COUNT}


@dc.dataclass
class StraightPull(FingerMotion):
    """Pull a body along a straight line through one of its holes."""

    # The frame of the body's model that marks the hole the finger goes into.
    hole: str = "hole_0"
    # Pull direction in the table plane, degrees from the world x axis.
    direction_deg: float = 90.0
    # How far the finger travels while pulling, metres.
    distance: float = 0.15

    __checks__ = {"distance": POSITIVE}


def check_finger_motion(task: FingerMotion) -> None:
    """Raises ValueError, naming the field, if `task` cannot be executed."""
    names = ["speed", "approach_speed", "vertical_speed"]
    names += ["distance"] if isinstance(task, StraightPull) else []
    for name in names:
        if not getattr(task, name) > 0:
            raise ValueError(f"task.{name}: expected a positive number, got {getattr(task, name)}")
    if task.contact_height >= task.safe_height:
        raise ValueError(
            f"task.contact_height: expected below safe_height ({task.safe_height}), "
            f"got {task.contact_height}"
        )
    if not (isinstance(task.pose_samples, int) and task.pose_samples >= 1):
        raise ValueError(f"task.pose_samples: expected an integer >= 1, got {task.pose_samples}")
    if len(task.goal) not in (0, 3):
        raise ValueError(f"task.goal: expected [x, y, yaw_deg] or [], got {task.goal}")


@dc.dataclass(frozen=True)
class PullPath:
    """Which hole to pull and the path, in the world, that the hole is pulled along."""

    hole: str  # name of the hole's frame
    p_BH: np.ndarray  # (3,) the hole in the body frame
    points: np.ndarray  # (k, 2) the path, from the hole's measured position
    # What the path planner predicts or says about the path (goes into the metrics).
    notes: dict = dc.field(default_factory=dict)
    # Predicted [lower, upper] bounds on the body's yaw at each point (k, 2), radians, or
    # None when the planner predicts none.
    yaw_bounds: np.ndarray | None = None


@dc.dataclass(frozen=True)
class NoPath:
    """The path planner found no path (e.g. every plan leaves the workspace)."""

    reason: str


PathPlanner = Callable[[RigidTransform], PullPath | NoPath]
"""Maps the measured pose X_WB of the body to the path to pull."""


def straight_path(task: StraightPull, p_BH: np.ndarray) -> PathPlanner:
    """The path planner of a straight pull."""
    direction = np.array([math.cos(math.radians(task.direction_deg)),
                          math.sin(math.radians(task.direction_deg))])

    def plan(X_WB: RigidTransform) -> PullPath:
        start = (X_WB @ p_BH)[:2]
        return PullPath(task.hole, np.asarray(p_BH), np.array([start,
                                                                start + task.distance * direction]))

    return plan


@dc.dataclass(frozen=True)
class CartesianPlan:
    """A piecewise-linear path of the finger tip: waypoints and the times to reach them."""

    times: np.ndarray  # (n,) seconds, increasing
    points: np.ndarray  # (n, 3) tip positions in the world
    phases: tuple[str, ...]  # name of the segment that ends at each waypoint (n - 1)
    path: PullPath  # the pull this plan executes

    def position(self, t: float) -> np.ndarray:
        """The tip position at time t (held before the first and after the last time)."""
        return np.array([np.interp(t, self.times, self.points[:, i]) for i in range(3)])

    @property
    def end_time(self) -> float:
        return float(self.times[-1])

    @property
    def pull_window(self) -> tuple[float, float]:
        """(start, end) times of the pulling phase."""
        pulling = [i for i, p in enumerate(self.phases) if p == "pull"]
        return float(self.times[pulling[0]]), float(self.times[pulling[-1] + 1])


# The finger points straight down: tool0's x axis (the flange normal) is -z of the world.
FINGER_DOWN = RotationMatrix.MakeYRotation(math.pi / 2)


def plan_tip_motion(
    task: FingerMotion, t0: float, tip_now: np.ndarray, path: PullPath, tip_drop: float
) -> CartesianPlan:
    """Waypoints: above the hole at the safe height, down into the hole, along the path,
    and up again. `tip_drop` is how far the tip lies below the flange."""
    check_finger_motion(task)
    safe_z, contact_z = task.safe_height - tip_drop, task.contact_height - tip_drop
    pull = [[*p, contact_z] for p in path.points]
    points = np.array([tip_now, [*path.points[0], safe_z], *pull, [*path.points[-1], safe_z]])
    phases = ("approach", "lower", *["pull"] * (len(pull) - 1), "raise")
    speed = {"approach": task.approach_speed, "lower": task.vertical_speed,
             "pull": task.speed, "raise": task.vertical_speed}
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    durations = lengths / np.array([speed[p] for p in phases])
    durations[[0, 1, -1]] = np.maximum(durations[[0, 1, -1]], 0.05)
    times = t0 + np.concatenate([[0.0], np.cumsum(durations)])
    return CartesianPlan(times, points, phases, path)


def mean_pose(poses: list[RigidTransform]) -> RigidTransform:
    """The mean of nearby poses of a body lying on the table: mean translation, and the
    first pose's rotation turned about the world z axis by the mean yaw offset."""
    R0 = poses[0].rotation()
    yaws = []
    for X in poses:
        R = (X.rotation() @ R0.inverse()).matrix()
        yaws.append(math.atan2(R[1, 0], R[0, 0]))
    p = np.mean([X.translation() for X in poses], axis=0)
    return RigidTransform(RotationMatrix.MakeZRotation(float(np.mean(yaws))) @ R0, p)


class PullController(LeafSystem):
    """Inputs `pose_measured` (PoseMeasurement of the body) and `abb.position_measured`;
    output `X_WE_desired`, the desired pose of the finger tip. State: the plan (abstract:
    None, a CartesianPlan or NoPath), made in a periodic event once `task.pose_samples`
    distinct poses have arrived, and those poses (abstract: a tuple of PoseMeasurement)."""

    def __init__(
        self, task: FingerMotion, path_planner: PathPlanner, robot: MultibodyPlant,
        tip_frame_name: str, period: float = 0.01,
    ):
        super().__init__()
        self._task, self._path_planner, self._robot = task, path_planner, robot
        self._robot_context = robot.CreateDefaultContext()
        self._tip = robot.GetFrameByName(tip_frame_name)
        X_tool_tip = robot.GetFrameByName("tool0").CalcPose(self._robot_context, self._tip)
        # With the finger down, the tip lies this far below the flange.
        self._tip_drop = float(np.linalg.norm(X_tool_tip.inverse().translation()))
        self.DeclareAbstractInputPort("pose_measured", AbstractValue.Make(PoseMeasurement()))
        self.DeclareVectorInputPort("abb.position_measured", robot.num_positions())
        self._plan = self.DeclareAbstractState(AbstractValue.Make(None))
        self._samples = self.DeclareAbstractState(AbstractValue.Make(()))
        self.DeclareAbstractOutputPort(
            "X_WE_desired",
            alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=self._calc_desired,
        )
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=period, offset_sec=0.0, update=self._maybe_plan
        )

    def _tip_position(self, context: Context) -> np.ndarray:
        q = self.GetInputPort("abb.position_measured").Eval(context)
        self._robot.SetPositions(self._robot_context, q)
        return self._tip.CalcPoseInWorld(self._robot_context).translation()

    def _maybe_plan(self, context: Context, state: State) -> None:
        if self.plan(context) is not None or context.get_time() < self._task.start_time:
            return
        measurement = self.GetInputPort("pose_measured").Eval(context)
        if not measurement.valid:
            return
        samples = context.get_abstract_state(self._samples).get_value()
        if not samples or measurement.stamp != samples[-1].stamp:
            samples = (*samples, measurement)
            state.get_mutable_abstract_state(self._samples).set_value(samples)
        if len(samples) < self._task.pose_samples:
            return
        path = self._path_planner(mean_pose([m.pose for m in samples]))
        if isinstance(path, PullPath):
            path = plan_tip_motion(
                self._task, context.get_time(), self._tip_position(context), path,
                self._tip_drop,
            )
        state.get_mutable_abstract_state(self._plan).set_value(path)

    def _calc_desired(self, context: Context, output: AbstractValue) -> None:
        plan = self.plan(context)
        if isinstance(plan, CartesianPlan):
            p = plan.position(context.get_time())
        else:
            p = self._tip_position(context)
        output.set_value(RigidTransform(FINGER_DOWN, p))

    def plan(self, context: Context) -> "CartesianPlan | NoPath | None":
        """The plan held in `context`: None before it is made, NoPath if none was found."""
        return context.get_abstract_state(self._plan).get_value()
