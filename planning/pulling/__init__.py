"""Robotic pulling with exact convergence bounds (thesis chapter 2).

Bounds: `angular_velocity_bounds` (Algorithm 1, 2.25-2.26), `PullingBoundSolver` (the same for an
orientation sweep), `rotation_centre`; shapes and discretisation in `regions`, `discretize`, `mit`,
`npods`, `peshkin`; `convergence` (2.17-2.21) and `fourier` (section 2.5.3). Planning
(section 2.5.3): `dubins` (CSC initialisation), `ddp` (control-limited DDP, 2.27-2.33) and
`planner` (`plan_pull`, `plan_best_pull` over contact points). The Drake + Clp
reference of Algorithm 1 lives in `reference` (imported on demand: it loads pydrake).
"""

from planning.pulling.bounds import PullingBoundSolver, angular_velocity_bounds
from planning.pulling.convergence import distance_to_convergence, integrate_orientation_bounds
from planning.pulling.fourier import FourierSeries, fit_fourier
from planning.pulling.moments import rotation_centre, unit_moments
from planning.pulling.planner import ContactModel, PlannerSettings, plan_best_pull, plan_pull

__all__ = [
    "ContactModel",
    "FourierSeries",
    "PlannerSettings",
    "PullingBoundSolver",
    "angular_velocity_bounds",
    "distance_to_convergence",
    "fit_fourier",
    "integrate_orientation_bounds",
    "plan_best_pull",
    "plan_pull",
    "rotation_centre",
    "unit_moments",
]
