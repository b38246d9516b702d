"""Physics cross-check (thesis Theorem 2.2, Proposition 2.6): a rectangle pulled in Drake,
standing on random pads (a random true pressure distribution with its centre of pressure
under the centre of mass), keeps its orientation inside the integrated exact bounds while
it turns towards the stable configuration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planning.pulling.convergence import deviation_grid, integrate_orientation_bounds, wrap_angle
from planning.pulling.discretize import discretize
from planning.pulling.regions import Polygon
from planning.pulling.sweep import bound_sweep
from systems.paths import SCENARIOS_DIR
from systems.pulling.run import run_scenario
from systems.pulling.scenario import load_scenario
from systems.pulling.support_pads import SupportPads

HALF = np.array([0.07465, 0.0496]) / 2
HOLE = np.array([0.03145, 0.019])  # hole_0
COP = np.zeros(2)  # under the centre of mass, whatever the pads


@pytest.fixture(scope="module")
def exact_bounds():
    region = Polygon(np.array([HALF, [-HALF[0], HALF[1]], -HALF, [HALF[0], -HALF[1]]]))
    angles = deviation_grid()
    sweep = bound_sweep(region, discretize(region, 0.004), HOLE, COP, angles)

    def interpolant(column):
        return lambda rho: float(np.interp(wrap_angle(rho), angles, sweep[:, column]))

    return interpolant(1), interpolant(0)  # upper, lower


def _pulled_trajectory(tmp_path, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Hole positions (k, 2) and theta (k,) while the hole moves."""
    scenario = load_scenario(SCENARIOS_DIR / "straight_pull.yaml")
    scenario.name = f"crosscheck-{seed}"
    scenario.task.distance = 0.12
    scenario.support_pads = [SupportPads(count=3, size=0.008, seed=seed)]
    scenario.pose_source.dropout_probability = 0.0
    result = run_scenario(scenario, tmp_path, replay=False, progress=False)
    data = np.genfromtxt(result.folder / "trajectory.csv", delimiter=",", names=True)
    x, y, yaw = data["rectanglex"], data["rectangley"], data["rectangleyaw"]
    c, s = np.cos(yaw), np.sin(yaw)
    holes = np.column_stack([x + c * HOLE[0] - s * HOLE[1], y + s * HOLE[0] + c * HOLE[1]])
    theta = np.unwrap(yaw) + math.atan2(*(COP - HOLE)[::-1])
    moving = np.linalg.norm(holes - holes[0], axis=1) > 0.001
    first = int(np.argmax(moving)) - 1
    last = int(np.nonzero(np.linalg.norm(np.diff(holes, axis=0), axis=1) > 1e-5)[0][-1]) + 1
    return holes[first:last + 1], theta[first:last + 1]


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 11])
def test_pulled_rectangle_stays_inside_the_integrated_bounds(tmp_path, exact_bounds, seed):
    upper, lower = exact_bounds
    holes, theta = _pulled_trajectory(tmp_path, seed)
    steps = np.diff(holes, axis=0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    lengths = np.linalg.norm(steps, axis=1)
    assert lengths.sum() > 0.10
    bounds = integrate_orientation_bounds(upper, lower, theta[0], headings, lengths)
    tol = math.radians(2.0)  # the finger bears on the hole's edge, not its centre
    assert np.all(theta <= bounds[:, 0] + tol), np.degrees(theta - bounds[:, 0]).max()
    assert np.all(theta >= bounds[:, 1] - tol), np.degrees(bounds[:, 1] - theta).max()
    # Converging (Theorem 2.2): the deviation from the stable configuration shrinks.
    deviation = np.abs([wrap_angle(t - h + math.pi) for t, h in zip(theta[1:], headings,
                                                                   strict=True)])
    assert deviation[-1] < 0.5 * deviation[0]
