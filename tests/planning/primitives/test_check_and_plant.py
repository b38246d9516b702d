"""The independent forward check on Box-case primitives; from_plant equals from_points."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from planning.primitives import AmpPlanner, ContactSystem, mode_targets
from planning.primitives.cases3d import case
from planning.primitives.check import check_primitive, forward_step


def _sector(prim) -> bool:
    """Some environment contact slides inside a sector (two nonzero tangent signs): there
    5.36 lets friction anywhere on the polygon edge, the LCP's maximal dissipation (5.11)
    only at its vertex, so the forward check may legitimately disagree."""
    return any(len(t) == 3 and t[1] != "0" and t[2] != "0" for t in prim.realized_mode)


@pytest.mark.parametrize("name", [
    "box1_point_x",
    pytest.param("box2_point_z", marks=pytest.mark.xfail(strict=True, reason=(
        "open: forward LCP moves off V* by mu g h on some wall/ground sliding primitives"))),
    pytest.param("box1_palm_xx", marks=pytest.mark.xfail(strict=True, reason=(
        "open: forward LCP picks another solution on some palm pivoting primitives"))),
])
def test_forward_check_passes_on_optimal_primitives(name):
    planner = AmpPlanner(case(name))
    checked = 0
    for target in mode_targets(planner.lattice)[::15]:
        for prim in planner.plan(target, "full").primitives:
            if not prim.proper or _sector(prim):
                continue
            report = check_primitive(planner.system, prim)
            assert report.ok, (prim.mode, report.messages)
            checked += 1
    assert checked >= 10


def test_forward_check_rejects_a_wrong_velocity():
    """A box pushed at +X cannot move +x: the forward step does not keep that twist."""
    system = case("box1_point_x")
    v = np.array([1.0, 0, 0, 0, 0, 0])
    assert np.linalg.norm(forward_step(system, v) - v) > 1e-2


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
    assert got.kind == ("environment",) * 4 and np.allclose(got.friction, 0.3)
    target = [-0.6, 0.2, 0, 0, 0, 0.3]
    a = AmpPlanner(got).plan(target, "full").best
    b = AmpPlanner(ContactSystem.from_points(want.points[env], want.normals[env],
                                             "environment", 0.3)).plan(target, "full").best
    assert a.velocity_cost == pytest.approx(b.velocity_cost, abs=1e-9)
