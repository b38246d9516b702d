"""Problem 5.3 on hand-derivable scenes: infeasibility, slide vs tip, walls, lifting."""

from __future__ import annotations

import numpy as np
import pytest

from planning.primitives import AmpPlanner, ContactSystem, ModeQP
from planning.primitives.cases3d import case, face_corners

SLIDE_X = ["00+"] * 4  # floor contacts sliding in -x (t_2 = -e_x, eq. 4.3)
TIP = ["000", "000", "+", "+"]  # pivot on the -x bottom edge, the +x corners lift


def pushed_box(height: float, mu: float) -> ContactSystem:
    """Unit cube on a floor (friction mu), a frictionless finger on +X at ``height`` above it."""
    pts, nrm = face_corners(2, -1)
    finger = np.array([[0.5, 0.0, height - 0.5]])
    return ContactSystem.from_points(np.vstack([pts, finger]), np.vstack([nrm, [[-1, 0, 0]]]),
                                     ["environment"] * 4 + ["manipulator"], [mu] * 4 + [0.0])


def test_a_mode_that_cannot_balance_gravity_is_infeasible_not_zero_velocity():
    qp = ModeQP(case("box1_point_x"))
    qp.set_target(np.array([0, 0, 1.0, 0, 0, 0]))
    prim = qp.solve(["+"] * 4)  # one finger cannot hold a lifted box (moment of its friction)
    assert prim.status == "infeasible" and not prim.proper
    assert np.all(np.isnan(prim.object_velocity)) and prim.velocity_cost == np.inf
    held = qp.solve(["000"] * 4)
    assert held.status == "optimal" and held.velocity_cost == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize(("height", "slides"), [(0.3, True), (0.9, False)])
def test_frictionless_finger_slides_low_and_tips_high(height, slides):
    """Box half-width a = 0.5, floor mu = 0.8, finger height H. Sliding in -x: the push is
    f = mu m g and the floor's centre of pressure sits at x = -mu H (moment about the body
    origin), inside the base iff H <= a/mu = 0.625. Tipping about the -x edge: moments about
    the edge give f H = m g a, and the floor must supply f <= mu m g, i.e. H >= a/mu."""
    qp = ModeQP(pushed_box(height, 0.8))
    qp.set_target(np.array([-1.0, 0, 0, 0, 0, 0]))
    slide, tip = qp.solve(SLIDE_X), qp.solve(TIP)
    assert (slide.status == "optimal") == slides
    assert (tip.status == "optimal") == (not slides)
    if slides:
        f = slide.manipulator_forces[0]
        np.testing.assert_allclose(f, [-0.8 * 9.81, 0, 0], atol=1e-4)
        np.testing.assert_allclose(slide.object_velocity, [-1, 0, 0, 0, 0, 0], atol=1e-6)
    else:
        f = tip.manipulator_forces[0]
        np.testing.assert_allclose(f, [-9.81 * 0.5 / height, 0, 0], atol=1e-4)
    best = AmpPlanner(qp.system).plan([-1.0, 0, 0, 0, 0, 0], "full").best
    assert (best.velocity_cost < 1e-9) == slides


def test_a_wall_blocks_every_primitive_moving_into_it():
    planner = AmpPlanner(case("box2_point_x"))
    wall = [i for i in planner.system.environment if planner.system.normals[i][0] > 0.5]
    rows = planner.system.rows(np.array(wall))
    for target in ([-1.0, 0, 0, 0, 0, 0], [-0.6, 0.0, 0.0, 0, 0.8, 0], [-0.7, 0.7, 0, 0, 0, 0.1]):
        result = planner.plan(np.array(target) / np.linalg.norm(target), "full")
        assert result.primitives
        for prim in result.primitives:
            assert np.all(rows.normal @ prim.object_velocity >= -1e-7)


def test_both_palms_lift_the_box_off_the_ground():
    result = AmpPlanner(case("box1_palm_xx")).plan([0, 0, 1.0, 0, 0, 0], "adjacent")
    best = result.best
    assert best.proper and best.mode == ["+"] * 4
    np.testing.assert_allclose(best.object_velocity, [0, 0, 1, 0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(best.manipulator_forces.sum(axis=0), [0, 0, 9.81], atol=1e-4)
    np.testing.assert_allclose(best.environment_forces, 0.0, atol=1e-6)
    single = AmpPlanner(case("box1_palm_x")).plan([0, 0, 1.0, 0, 0, 0], "full")
    assert all(p.realized_mode != ["+"] * 4 for p in single.primitives)
