"""Lift and Flip executed in Drake's vertical plane (`systems.primitives.execute2d`): the
world holds the rectangle where the planner's statics say it can be held and drops it where
they say it cannot (Drake's gravity and contact as the oracle), a short piece of a plan is
tracked, and the vertical world is laid out in Drake's x-z plane."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from planning.primitives.rrt import Node, PathPoint, PlanResult, Rrt
from systems.primitives.execute2d import build_world, execute, plan_problem, schedule
from systems.primitives.problem2d_files import PROBLEMS_DIR
from systems.primitives.scenario2d import load_execute2d_scenario

LIFT_RUN = PROBLEMS_DIR / "lift-and-flip-run.yaml"
# Seed 0's plan (~1 s): a lift about the ground corner (2.5, 0) with one finger under the
# bottom edge and one on the top edge; path pose 25 is tilted by -0.8 rad, held by the
# fingers on the corner (measured: held within 0.001 / 0.001 rad); pose 12 at -0.37 rad.
TILTED = 25
DROPPED = 12


@pytest.fixture(scope="module")
def lift():
    scenario = load_execute2d_scenario(LIFT_RUN)
    scenario.settle_time = 0.5
    problem, plan = plan_problem(scenario)
    assert plan.success
    return scenario, problem, plan


def _piece(plan: PlanResult, path: list[PathPoint]) -> PlanResult:
    return PlanResult(True, plan.seconds, plan.nodes, plan.qps, path, path[-1].pose)


def test_a_lift_is_tracked_and_the_tilted_rectangle_held(lift):
    """The plan's first 25 steps (a lift to -0.8 rad about the ground corner) at the
    scenario's speed, then the fingers hold: Drake stays near the plan's pose at the same
    time, and the rectangle ends at the plan's pose and at rest under gravity (the contacts
    carry m g), where the planner's statics say the fingers can hold it."""
    scenario, problem, plan = lift
    piece = plan.path[:TILTED + 1]
    held = piece[-1]
    assert abs(held.pose[2]) > 0.5
    near = list(range(len(problem.walls)))
    assert Rrt(problem).stable(Node(held.pose, held.fingers, -1, []), held.fingers, near)
    ex = execute(problem, _piece(plan, piece), scenario)
    assert ex.outcome.stop_reason == ""
    assert ex.max_deviation < 0.02, ex.max_deviation
    assert ex.error_from_plan[0] < 0.01 and ex.error_from_plan[1] < 0.01, ex.error_from_plan
    assert np.abs(ex.object_states[-1, 3:]).max() < 1e-3  # at rest


def test_a_tilted_rectangle_without_fingers_falls(lift):
    """Lifted to -0.4 rad, then the fingers leave (a finger change the planner forbids there:
    its statics say the rectangle cannot stand on its corner alone): in Drake it falls flat."""
    scenario, problem, plan = lift
    piece = plan.path[:DROPPED + 1]
    held = piece[-1]
    assert abs(held.pose[2]) > 0.3
    near = list(range(len(problem.walls)))
    assert not Rrt(problem).stable(Node(held.pose, held.fingers, -1, []), (), near)
    dropped = [*piece, PathPoint(held.pose.copy(), (), np.zeros((0, 2)))]
    ex = execute(problem, _piece(plan, dropped), scenario)
    assert abs(ex.final_pose[2]) < 0.02 and abs(ex.final_pose[1] - 0.25) < 0.01, ex.final_pose


def test_the_vertical_world_is_the_x_z_plane(lift):
    """Gravity along world -z, the rectangle's planar joint in x-z: released above the ground
    with no fingers, it falls straight down (in the plan's y) and lands flat at y = h/2."""
    scenario, problem, plan = lift
    start = plan.path[0].pose + [0.0, 0.3, 0.0]
    world = build_world(problem, _piece(plan, [PathPoint(start, (), np.zeros((0, 2)))]),
                        scenario)
    simulator = Simulator(world.diagram)
    plant = world.plant
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    body = plant.GetBodyByName("object")
    plant.SetPositions(context, plant.GetModelInstanceByName("object"), start)
    z0 = plant.EvalBodyPoseInWorld(context, body).translation()
    np.testing.assert_allclose(z0, [start[0], 0.0, start[1]], atol=1e-12)
    simulator.AdvanceTo(0.1)  # free fall: 1/2 g t^2
    z1 = plant.EvalBodyPoseInWorld(context, body).translation()
    assert z0[2] - z1[2] == pytest.approx(0.5 * problem.gravity * 0.1 ** 2, rel=0.02)
    assert abs(z1[0] - z0[0]) < 1e-9 and abs(z1[1]) < 1e-9
    simulator.AdvanceTo(1.0)
    q = plant.GetPositions(context, plant.GetModelInstanceByName("object"))
    assert q[1] == pytest.approx(problem.size[1] / 2, abs=0.005) and abs(q[2]) < 1e-3


def test_a_finger_change_keeps_the_finger_that_stays(lift):
    """At a change of one of two fingers, the other holds its contact (the plan changes
    fingers only where the object is stable with the ones that stay): its target does not
    move while the changed finger backs off, lifts out of the plane and comes down."""
    scenario, problem, plan = lift
    pose = plan.path[0].pose
    old, new = ((0, 0.3), (2, 0.5)), ((0, 0.3), (2, 0.7))
    path = [PathPoint(pose, old, np.zeros((2, 2))), PathPoint(pose, new, np.zeros((2, 2)))]
    sched = schedule(problem, _piece(plan, path), scenario)
    change = sched.times > sched.times[2]  # after the rest and the first approach
    kept, moved = sched.fingers[change, 0], sched.fingers[change, 1]
    np.testing.assert_allclose(kept, np.broadcast_to(kept[0], kept.shape))
    assert moved[:, 2].max() == pytest.approx(scenario.finger.lift_height)
    assert np.isfinite(sched.normals[change, 0]).all()  # in contact throughout
    assert np.isnan(sched.normals[change][:-1, 1]).all()  # the changed finger is not
