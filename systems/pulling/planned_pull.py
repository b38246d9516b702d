"""The planned pull: the pulling experiment of thesis section 2.6.2.

At build time the angular-velocity bounds of the body are computed at every candidate hole
for the chosen pressure class (at least `contact_fraction` of the support in contact,
U = 1 / (fraction N) in (2.26)) and fitted with Fourier series. When the first pose
measurement arrives, the controller's path planner runs the DDP planner from that pose to
the goal at every hole and pulls along the cheapest plan that stays in the workspace and
whose predicted final orientation band is at most `max_final_band_deg` wide (when none is,
from more Dubins starts; then the run records why there is no path).
"""

import dataclasses as dc
import logging
import math

import numpy as np
from pydrake.math import RigidTransform

from hardware.pose_source import planar_pose
from planning.pulling.convergence import deviation_grid
from planning.pulling.discretize import discretize
from planning.pulling.fourier import fit_fourier
from planning.pulling.planner import ContactModel, PlannerSettings, select_pull
from planning.pulling.regions import Polygon
from planning.pulling.sweep import bound_sweep
from planning.value_checks import (
    COUNT,
    FRACTION,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    at_least,
    vector,
)
from systems.pulling.controller import FingerMotion, NoPath, PathPlanner, PullPath

log = logging.getLogger(__name__)


@dc.dataclass
class PlannedPull(FingerMotion):
    """Pull a body to `goal` along a convergent path (DDP on the orientation bounds),
    through the best of several holes."""

    # The candidate holes (frames of the body's model).
    holes: list[str] = dc.field(default_factory=lambda: [f"hole_{i}" for i in range(8)])
    # The pressure class of the bounds: at least this fraction of the support region is in
    # contact (the thesis' hardware used 0.25); 0 for the exact class (any distribution).
    contact_fraction: float = 0.25
    # Grid step of the support points, metres.
    grid_step: float = 0.004
    # Deviation angles at which the bounds are computed before fitting, over [-pi, pi].
    deviations: int = 201
    # Order of the Fourier fits of the bounds (alpha-hat, beta-hat of 2.29-2.30).
    fourier_order: int = 10
    # Where the hole may go: [x_min, x_max, y_min, y_max] in the world, metres (the
    # thesis' workspace of pull targets).
    workspace: list[float] = dc.field(default_factory=lambda: [0.39, 0.70, -0.076, 0.35])
    # Number of straight pulls N of the planner.
    segments: int = 20
    # Turning radius of the Dubins initialisation, metres.
    turning_radius: float = 0.1
    # DDP iterations at most.
    iterations: int = 300
    # DDP runs per hole, from the shortest Dubins CSC paths (guards against local minima).
    initializations: int = 2
    # DDP starts per hole at most when no plan from the first ones is executable.
    fallback_initializations: int = 4
    # Widest predicted final orientation band of an executable plan, degrees (Proposition
    # 2.6: the body ends in it; 2 = both bounds within the 1 degree convergence criterion of
    # section 2.6.1); 0 for no limit.
    max_final_band_deg: float = 2.0

    __checks__ = {"goal": vector(3), "contact_fraction": FRACTION, "grid_step": POSITIVE,
                  "deviations": at_least(3), "fourier_order": NON_NEGATIVE_INT,
                  "workspace": vector(4), "segments": COUNT, "turning_radius": POSITIVE,
                  "iterations": NON_NEGATIVE_INT, "initializations": COUNT,
                  "fallback_initializations": COUNT, "max_final_band_deg": NON_NEGATIVE}


def check_planned_pull(task: PlannedPull) -> None:
    """Raises ValueError, naming the field, if the planner cannot run."""
    if len(task.goal) != 3:
        raise ValueError(f"task.goal: expected [x, y, yaw_deg] (a planned pull needs a goal), "
                         f"got {task.goal}")
    if not task.holes:
        raise ValueError("task.holes: expected at least one hole, got []")
    if not 0.0 <= task.contact_fraction <= 1.0:
        raise ValueError(f"task.contact_fraction: expected in [0, 1], got {task.contact_fraction}")
    if len(task.workspace) != 4:
        raise ValueError(f"task.workspace: expected [x_min, x_max, y_min, y_max], "
                         f"got {task.workspace}")
    x_min, x_max, y_min, y_max = task.workspace
    if not (x_min < x_max and y_min < y_max):
        raise ValueError(f"task.workspace: expected [x_min, x_max, y_min, y_max] with "
                         f"x_min < x_max and y_min < y_max, got {task.workspace}")
    if not (x_min <= task.goal[0] <= x_max and y_min <= task.goal[1] <= y_max):
        raise ValueError(f"task.goal: expected a goal inside task.workspace {task.workspace}, "
                         f"got {task.goal}")
    for name in ("grid_step", "turning_radius"):
        if not getattr(task, name) > 0:
            raise ValueError(f"task.{name}: expected a positive number, got {getattr(task, name)}")
    if not task.max_final_band_deg >= 0:
        raise ValueError(f"task.max_final_band_deg: expected a number >= 0 (0: no limit), "
                         f"got {task.max_final_band_deg}")
    if task.segments < 1:
        raise ValueError(f"task.segments: expected at least 1, got {task.segments}")
    if task.deviations < 2 * task.fourier_order + 1:
        raise ValueError(f"task.deviations: expected at least 2 * fourier_order + 1 = "
                         f"{2 * task.fourier_order + 1} samples, got {task.deviations}")


def footprint_polygon(lower: np.ndarray, upper: np.ndarray) -> Polygon:
    """The support region: the bounding rectangle of the body's bottom face."""
    return Polygon(np.array([upper, [lower[0], upper[1]], lower, [upper[0], lower[1]]]))


def fit_contact_models(
    task: PlannedPull, region: Polygon, holes_in_body: list[np.ndarray], cop: np.ndarray
) -> list[ContactModel]:
    """Bounds at each hole for the task's pressure class, fitted with Fourier series."""
    points = discretize(region, task.grid_step)
    pressure_max = 1.0 / (task.contact_fraction * len(points)) if task.contact_fraction else None
    angles = deviation_grid(task.deviations)
    models = []
    for p_BH in holes_in_body:
        sweep = bound_sweep(region, points, p_BH[:2], cop, angles, pressure_max)
        lower = fit_fourier(angles, sweep[:, 0], task.fourier_order)
        upper = fit_fourier(angles, sweep[:, 1], task.fourier_order)
        models.append(ContactModel(np.asarray(p_BH[:2]), np.asarray(cop), upper, lower))
    return models


def planned_path(
    task: PlannedPull, models: list[ContactModel], holes_in_body: list[np.ndarray]
) -> PathPlanner:
    """The path planner of a planned pull, over precomputed contact models."""
    band = math.radians(task.max_final_band_deg) if task.max_final_band_deg > 0 else None
    settings = PlannerSettings(task.segments, task.turning_radius, iterations=task.iterations,
                               initializations=task.initializations,
                               fallback_initializations=task.fallback_initializations,
                               max_final_band=band)
    goal = np.array([task.goal[0], task.goal[1], math.radians(task.goal[2])])

    def plan(X_WB: RigidTransform) -> PullPath | NoPath:
        start = np.array(planar_pose(X_WB))
        selection = select_pull(models, start, goal, settings, tuple(task.workspace),
                                task.holes)
        best = selection.plan
        if best is None:
            log.warning("no executable plan over %d candidates: %s", len(selection.candidates),
                        selection.reason)
            return NoPath(selection.reason)
        model = models[best.contact_index]
        lower, upper = (math.degrees(t - model.cop_angle) for t in best.yaw_bounds)
        turns = 360.0 * round((0.5 * (lower + upper) - task.goal[2]) / 360.0)
        lower, upper = lower - turns, upper - turns  # the same angles, near the goal's
        log.info("planned pull at %s: cost %.2f, %.3f m", task.holes[best.contact_index],
                 best.cost, best.length)
        notes = {"plan_cost": best.cost, "predicted_yaw_bounds_deg": [lower, upper],
                 "predicted_band_deg": math.degrees(best.final_band),
                 "plans_considered": len(selection.candidates)}
        yaw_bounds = best.states[:, [3, 2]] - model.cop_angle
        return PullPath(task.holes[best.contact_index], holes_in_body[best.contact_index],
                        best.waypoints, notes, yaw_bounds)

    return plan
