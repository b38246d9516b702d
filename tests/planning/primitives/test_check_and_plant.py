"""The independent hybrid forward check on Box-case primitives; from_plant equals from_points."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from planning.primitives import AmpPlanner, ContactSystem, mode_targets
from planning.primitives.cases3d import CASES, case
from planning.primitives.check import (
    check_primitive,
    consistent_forces,
    forward_step,
    manipulator_normal_forces,
)

MU_F, MU_FLOOR, G = 0.8, 0.3, 9.81


@pytest.mark.parametrize("name", CASES)
def test_forward_check_passes_on_optimal_primitives(name):
    """Every proper optimal primitive of a sample of targets passes the hybrid forward check,
    or fails it only by class 'sector_sliding' (rule 5.36 vs maximal dissipation: V* is an
    LCP solution only with friction inside a sector edge, and no force at the maximally
    dissipating vertex balances it)."""
    planner = AmpPlanner(case(name))
    checked = sector = 0
    for target in mode_targets(planner.lattice)[::45]:
        for prim in planner.plan(target, "full").primitives:
            if not prim.proper:
                continue
            report = check_primitive(planner.system, prim)
            checked += 1
            if not report.ok:
                assert report.failure_class == "sector_sliding", (prim.mode, report.messages)
                assert report.forward == "sector"
                fn = np.maximum(manipulator_normal_forces(planner.system,
                                                          prim.manipulator_forces), 0.0)
                assert not consistent_forces(planner.system, prim.object_velocity, fn)
                sector += 1
    assert checked >= 10 and sector < checked


@pytest.mark.parametrize(("name", "index", "forward"), [
    ("box2_palm_x", 14, "sector"), ("box2_palm_z", 63, "nonunique")])
def test_solver_tolerance_finger_force_is_zero_not_pulling(name, index, forward):
    """The formerly 'unexplained' Box 2 palm failures: one palm point of the QP's optimum has
    normal force -1e-7 N (solver tolerance). Told to the LP as a pulling finger, V* had no
    consistent forces; read as 0 N, Palm X's target 14 is sector sliding and Palm Z's target
    63 a nonunique pass."""
    planner = AmpPlanner(case(name))
    prim = planner.plan(mode_targets(planner.lattice)[index], "full").best
    fn = manipulator_normal_forces(planner.system, prim.manipulator_forces)
    assert -1e-5 < fn.min() < 0.0
    assert not consistent_forces(planner.system, prim.object_velocity, fn, sector_rule=True)
    report = check_primitive(planner.system, prim)
    assert report.forward == forward
    assert report.failure_class in (None, "sector_sliding")
    assert report.ok == (forward == "nonunique")


def test_forward_check_rejects_a_wrong_velocity():
    """A box pushed at +X cannot move +x: the forward step does not keep that twist."""
    system = case("box1_point_x")
    v = np.array([1.0, 0, 0, 0, 0, 0])
    assert np.linalg.norm(forward_step(system, v, manipulator_normal=[1.0]) - v) > 1e-2


def test_hybrid_check_rejects_a_wrong_velocity_or_finger_force():
    """Box 1 + Point X pushed straight at -x slides: the floor carries m g - f_z (the finger's
    friction f_z may lift), so the push is f_x = -mu_floor (m g - f_z). The check accepts it,
    and rejects the same primitive with a rotated twist or a finger normal force F outside
    the interval where the finger's friction (|f_z| <= mu_f F) can still balance the floor:
    mu_floor (m g - mu_f F) <= F <= mu_floor (m g + mu_f F), i.e. F in [2.373, 3.872] N (too
    weak: the floor stops the box; too strong: it accelerates)."""
    planner = AmpPlanner(case("box1_point_x"))
    prim = planner.plan([-1.0, 0, 0, 0, 0, 0], "full").best
    np.testing.assert_allclose(prim.object_velocity, [-1, 0, 0, 0, 0, 0], atol=1e-6)
    f = prim.manipulator_forces[0]
    assert f[0] == pytest.approx(-MU_FLOOR * (G - f[2]), abs=1e-4)
    assert check_primitive(planner.system, prim).ok
    lo, hi = MU_FLOOR * G / (1 + MU_FLOOR * MU_F), MU_FLOOR * G / (1 - MU_FLOOR * MU_F)
    assert lo - 1e-6 <= -f[0] <= hi + 1e-6
    for fn in (0.9 * lo, 1.1 * hi):
        report = check_primitive(planner.system, prim, manipulator_normal=[fn])
        assert not report.ok and report.failure_class == "unexplained"
    wrong = dataclasses.replace(prim, object_velocity=np.array([-1.0, 0, 0, 0, 0, 0.4]))
    assert not check_primitive(planner.system, wrong).ok


@pytest.mark.parametrize("fn", [4.0, 8.0])
def test_point_z_finger_drags_the_box_only_above_the_friction_threshold(fn):
    """Point Z: a finger on top presses with F_n and moves tangentially at v (+x). The floor
    carries m g + F_n, so sliding on it costs mu_floor (m g + F_n); the finger's friction is at
    most mu_f F_n. The box keeps the finger's velocity iff mu_f F_n >= mu_floor (m g + F_n),
    i.e. F_n >= F* = mu_floor m g / (mu_f - mu_floor) = 0.3 * 9.81 / 0.5 = 5.886 N. Below F*
    the finger slips and one step of h decelerates the box by h (mu_floor (m g + F_n) -
    mu_f F_n) / m. The moment of the two frictions (lever 1) is carried by the floor's normal
    forces (at most (m g + F_n) a, a = 0.5), so the box does not tip. A purely velocity-
    controlled finger leaves F_n indeterminate and Lemke returns F_n = 0: deceleration
    mu_floor g h, the old check's unexplained failures."""
    system = case("box1_point_z")
    h, v = 0.01, np.array([0.5, 0, 0, 0, 0, 0])
    out = forward_step(system, v, h, manipulator_normal=[fn])
    threshold = MU_FLOOR * G / (MU_F - MU_FLOOR)
    drop = 0.0 if MU_F * fn >= MU_FLOOR * (G + fn) else h * (MU_FLOOR * (G + fn) - MU_F * fn)
    assert (fn >= threshold) == (drop == 0.0)
    np.testing.assert_allclose(out, v - [drop, 0, 0, 0, 0, 0], atol=1e-9)
    free = forward_step(system, v, h, manipulator_normal=None)  # velocity-controlled finger
    assert free[0] == pytest.approx(0.5 - MU_FLOOR * G * h, abs=1e-9)
    # The QP's drag primitive presses at least F* (it is the least-force solution: = F*).
    prim = AmpPlanner(system).plan([1.0, 0, 0, 0, 0, 0], "full").best
    np.testing.assert_allclose(prim.object_velocity, [1, 0, 0, 0, 0, 0], atol=1e-6)
    assert -prim.manipulator_forces[0][2] == pytest.approx(threshold, rel=1e-4)
    assert check_primitive(system, prim).ok


def test_explicit_inertia_and_mass_matrix():
    system = case("box1_point_x")
    np.testing.assert_allclose(system.inertia, np.eye(3) / 6.0)
    shifted = ContactSystem.from_points(system.points, system.normals, system.kind,
                                        system.friction, mass=2.0, com=(0.1, 0, 0))
    m = shifted.mass_matrix()
    w = np.array([0, 0, 1.0])  # spin about z at the origin: the com moves at w x c
    v_c = np.cross(w, [0.1, 0, 0])
    energy = 0.5 * 2.0 * v_c @ v_c + 0.5 * w @ shifted.inertia @ w
    twist = np.concatenate([np.zeros(3), w])
    assert 0.5 * twist @ m @ twist == pytest.approx(energy)
    with pytest.raises(ValueError):
        ContactSystem.from_points(system.points, system.normals, system.kind,
                                  system.friction, inertia=-np.eye(3))


def _plant_box(pose):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    inertia = SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidBox(1, 1, 1))
    cube = plant.AddRigidBody("cube", inertia)
    friction = CoulombFriction(0.3, 0.3)
    plant.RegisterCollisionGeometry(cube, RigidTransform(), Box(1, 1, 1), "cube", friction)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -1.0]),
                                    Box(10, 10, 1), "ground", friction)  # not a HalfSpace
    plant.Finalize()
    diagram = builder.Build()
    context = plant.GetMyContextFromRoot(diagram.CreateDefaultContext())
    plant.SetFreeBodyPose(context, cube, RigidTransform(pose))
    return plant, context, diagram


def test_from_plant_equals_from_points():
    plant, context, _diagram = _plant_box([0.3, -0.2, 0.0])
    got = ContactSystem.from_plant(plant, context, "cube")
    want = case("box1_point_x")
    env = want.environment
    order = np.lexsort(got.points.T[::-1])
    ref = np.lexsort(want.points[env].T[::-1])
    np.testing.assert_allclose(got.points[order], want.points[env][ref], atol=1e-12)
    np.testing.assert_allclose(got.normals[order], want.normals[env][ref], atol=1e-12)
    np.testing.assert_allclose(got.jacobians[order], want.jacobians[env][ref], atol=1e-12)
    np.testing.assert_allclose(got.gravity_wrench(), want.gravity_wrench(), atol=1e-12)
    np.testing.assert_allclose(got.inertia, want.inertia, atol=1e-12)
    assert got.kind == ("environment",) * 4 and np.allclose(got.friction, 0.3)
    target = [-0.6, 0.2, 0, 0, 0, 0.3]
    a = AmpPlanner(got).plan(target, "full").best
    b = AmpPlanner(ContactSystem.from_points(want.points[env], want.normals[env],
                                             "environment", 0.3)).plan(target, "full").best
    assert a.velocity_cost == pytest.approx(b.velocity_cost, abs=1e-9)
