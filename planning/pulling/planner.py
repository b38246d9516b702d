"""Planning convergent pulls to a target pose (thesis section 2.5.3): a Dubins CSC path
initialises the control-limited DDP of `ddp.py`, once per candidate contact point, and
the lowest-cost plan that stays in the workspace wins (section 2.6.2), among the plans
whose predicted final orientation band is narrow (a convergent plan, below).

Poses are planar (x, y, yaw) of the body frame in the world. A contact model holds the
contact point and the centre of pressure in the body frame and the Fourier fits of the
angular-velocity bounds at that contact (`fourier.py`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planning.pulling.ddp import BoundModel, PullCost, PullDynamics, optimize_pull
from planning.pulling.dubins import csc_paths, discretize


@dataclass(frozen=True)
class ContactModel:
    """What the planner knows about pulling a body at one contact point."""

    contact: np.ndarray  # (2,) contact point in the body frame
    cop: np.ndarray  # (2,) centre of pressure in the body frame
    upper: BoundModel  # alpha-hat(deviation)
    lower: BoundModel  # beta-hat(deviation)

    @property
    def cop_angle(self) -> float:
        """Angle, in the body frame, of the vector from the contact point to the cop."""
        d = np.asarray(self.cop, float) - np.asarray(self.contact, float)
        return math.atan2(d[1], d[0])

    def contact_in_world(self, pose: np.ndarray) -> np.ndarray:
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        px, py = self.contact
        return np.array([x + c * px - s * py, y + s * px + c * py])

    def pose_from_contact(self, point: np.ndarray, theta: float) -> np.ndarray:
        """The body pose whose contact lies at `point` with orientation theta (the world
        angle of contact -> cop)."""
        yaw = theta - self.cop_angle
        c, s = math.cos(yaw), math.sin(yaw)
        px, py = self.contact
        return np.array([point[0] - (c * px - s * py), point[1] - (s * px + c * py), yaw])


@dataclass(frozen=True)
class PlannerSettings:
    """Settings of the pulling planner (thesis weights in `PullCost`)."""

    segments: int = 20  # N straight pulls
    turning_radius: float = 0.1  # of the Dubins initialisation, metres
    max_step_factor: float = 1.5  # d_i <= factor * (Dubins length / N)
    iterations: int = 300
    initializations: int = 2  # DDP runs, from the shortest CSC paths (local minima)
    # When no plan from those starts is executable: DDP from the next shortest CSC paths
    # too, up to this many starts per contact (there are at most 4 CSC words).
    fallback_initializations: int = 4
    # Widest predicted final orientation band |u_N - l_N| (radians) of an executable plan;
    # None: any. By Proposition 2.6 the body ends somewhere in [l_N, u_N]; a plan has
    # converged when both bounds are within 1 degree of the target orientation (the
    # convergence criterion of section 2.6.1), so its band is at most 2 degrees wide.
    max_final_band: float | None = math.radians(2.0)
    cost: PullCost = PullCost()


@dataclass(frozen=True)
class PullPlan:
    """A planned pull at one contact point."""

    contact_index: int
    waypoints: np.ndarray  # (N+1, 2) the contact point's path in the world
    states: np.ndarray  # (N+1, 5) [x, y, u, l, h] along it
    cost: float
    in_workspace: bool

    @property
    def yaw_bounds(self) -> tuple[float, float]:
        """(lower, upper) bounds on the final theta, world angle of contact -> cop."""
        return float(self.states[-1, 3]), float(self.states[-1, 2])

    @property
    def length(self) -> float:
        return float(self.states[-1, 4])

    @property
    def final_band(self) -> float:
        """|u_N - l_N|, the width of the predicted final orientation band (radians). The
        discrete dynamics (2.29-2.30) may cross the bounds on long steps, hence the
        absolute value."""
        lower, upper = self.yaw_bounds
        return abs(upper - lower)


@dataclass(frozen=True)
class PullSelection:
    """The plan to execute, or None and why every candidate plan was rejected."""

    plan: PullPlan | None
    reason: str  # why `plan` is None ("" when there is a plan)
    candidates: list[PullPlan]  # every plan considered, over the contact points and starts


LEAVES_WORKSPACE = "leaves the workspace"
WIDE_BAND = "predicted final orientation band too wide"


def rejection(plan: PullPlan, settings: PlannerSettings) -> str:
    """Why `plan` must not be executed ("" if it may): it leaves the workspace (section
    2.6.2), or its predicted final orientation band is wider than
    `settings.max_final_band` (it has not converged, Proposition 2.6)."""
    if not plan.in_workspace:
        return LEAVES_WORKSPACE
    if settings.max_final_band is not None and not plan.final_band <= settings.max_final_band:
        return WIDE_BAND
    return ""


def _nearest_turn(angle: float, reference: float) -> float:
    """angle + 2 pi k closest to reference."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


def _optimize_from(model: ContactModel, path, theta0: float, theta_goal: float,
                   p0: np.ndarray, p1: np.ndarray, settings: PlannerSettings):
    """DDP from the pulls along one Dubins path; returns the DdpResult."""
    _, controls = discretize(path, settings.segments)
    controls[:, 1] = controls[:, 1] - controls[0, 1] + _nearest_turn(controls[0, 1],
                                                                       theta0 - math.pi)
    target_theta = _nearest_turn(theta_goal, controls[-1, 1] + math.pi)
    step = max(path.length / settings.segments, 1e-4)
    lower = np.array([0.0, -2.0 * math.pi])
    upper = np.array([settings.max_step_factor * step, 2.0 * math.pi])
    if np.any(controls[:, 1] < lower[1]) or np.any(controls[:, 1] > upper[1]):
        shift = 2.0 * math.pi * round(float(np.mean(controls[:, 1])) / (2.0 * math.pi))
        controls[:, 1] -= shift
        target_theta -= shift
        theta0 -= shift
    x0 = np.array([p0[0], p0[1], theta0, theta0, 0.0])
    target = np.array([p1[0], p1[1], target_theta, target_theta])
    return optimize_pull(PullDynamics(model.upper, model.lower), settings.cost, x0, controls,
                         target, lower, upper, settings.iterations)


def _inside(waypoints: np.ndarray, workspace: tuple[float, float, float, float] | None) -> bool:
    return workspace is None or bool(np.all(
        (waypoints[:, 0] >= workspace[0]) & (waypoints[:, 0] <= workspace[1])
        & (waypoints[:, 1] >= workspace[2]) & (waypoints[:, 1] <= workspace[3])))


def pull_candidates(
    model: ContactModel, start: np.ndarray, goal: np.ndarray,
    settings: PlannerSettings = PlannerSettings(), contact_index: int = 0,
    workspace: tuple[float, float, float, float] | None = None, first: int = 0,
    count: int | None = None,
) -> list[PullPlan]:
    """DDP plans at `model`'s contact taking the body from pose `start` to `goal`, one from
    each of the CSC paths `first` .. `first + count` (shortest first; count defaults to
    `settings.initializations`). `workspace` = (x_min, x_max, y_min, y_max) bounds the
    contact point's path."""
    theta0 = float(start[2]) + model.cop_angle
    theta_goal = float(goal[2]) + model.cop_angle
    p0, p1 = model.contact_in_world(start), model.contact_in_world(goal)
    count = max(1, settings.initializations) if count is None else count
    # At the stable configuration the cop trails the contact: heading = theta - pi.
    paths = csc_paths(np.append(p0, theta0 - math.pi), np.append(p1, theta_goal - math.pi),
                      settings.turning_radius)[first:first + count]
    plans = []
    for path in paths:
        result = _optimize_from(model, path, theta0, theta_goal, p0, p1, settings)
        waypoints = result.states[:, :2]
        plans.append(PullPlan(contact_index, waypoints, result.states, result.cost,
                              _inside(waypoints, workspace)))
    return plans


def _cheapest(plans: list[PullPlan], settings: PlannerSettings) -> PullPlan:
    """The cheapest executable plan, else the cheapest plan."""
    return min(plans, key=lambda p: (bool(rejection(p, settings)), p.cost))


def plan_pull(
    model: ContactModel, start: np.ndarray, goal: np.ndarray,
    settings: PlannerSettings = PlannerSettings(), contact_index: int = 0,
    workspace: tuple[float, float, float, float] | None = None,
) -> PullPlan:
    """The cheapest of `pull_candidates` (an executable one, if any is)."""
    return _cheapest(pull_candidates(model, start, goal, settings, contact_index, workspace),
                     settings)


def _why_none(plans: list[PullPlan], settings: PlannerSettings, names: list[str]) -> str:
    inside = [p for p in plans if p.in_workspace]
    if not inside:
        return f"every plan {LEAVES_WORKSPACE}"
    narrowest = min(inside, key=lambda p: p.final_band)
    return (f"every plan {LEAVES_WORKSPACE} or has its {WIDE_BAND} (the narrowest in the "
            f"workspace: {math.degrees(narrowest.final_band):.1f} deg at "
            f"{names[narrowest.contact_index]}; limit "
            f"{math.degrees(settings.max_final_band):.1f} deg)")


def select_pull(
    models: list[ContactModel], start: np.ndarray, goal: np.ndarray,
    settings: PlannerSettings = PlannerSettings(),
    workspace: tuple[float, float, float, float] | None = None,
    names: list[str] | None = None,
) -> PullSelection:
    """The lowest-cost executable plan (`rejection`) over the contact points, from the
    `settings.initializations` shortest CSC starts per contact; when none is executable,
    from the next starts too (up to `settings.fallback_initializations`). No plan: the
    trial is discarded (section 2.6.2), with the reason (naming contacts by `names`)."""
    names = names or [f"contact {i}" for i in range(len(models))]
    plans: list[PullPlan] = []
    first, count = 0, max(1, settings.initializations)
    while True:
        for i, m in enumerate(models):
            plans += pull_candidates(m, start, goal, settings, i, workspace, first, count)
        executable = [p for p in plans if not rejection(p, settings)]
        if executable:
            return PullSelection(min(executable, key=lambda p: p.cost), "", plans)
        first, count = first + count, settings.fallback_initializations - first - count
        if count <= 0:
            return PullSelection(None, _why_none(plans, settings, names), plans)


def plan_best_pull(
    models: list[ContactModel], start: np.ndarray, goal: np.ndarray,
    settings: PlannerSettings = PlannerSettings(),
    workspace: tuple[float, float, float, float] | None = None,
) -> PullPlan | None:
    """`select_pull`'s plan, or None when no plan is executable."""
    return select_pull(models, start, goal, settings, workspace).plan
