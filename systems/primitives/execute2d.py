"""Open-loop execution of a 2D plan (`primitives plan2d`) in Drake, and its run folder:

    runs/<time>-<scenario>/
        scenario.yaml     the fully resolved scenario
        metrics.json      the plan's summary, the executed final pose and its errors from the
                          plan's last pose and from the goal, whether Drake meets the goal
                          tolerance, the largest deviation from the plan, stop_reason
        trajectory.csv    per publish period: t, the object's pose in Drake and the plan's,
                          each finger's commanded and measured position
        plan.json         the plan (`primitives plan2d --json`)
        replay.html       Meshcat's self-contained replay
        run.log           the log of the run

The world (top-down problems): the object is a box of the problem's size on a
PlanarJoint (x, y, theta in the world's x-y plane) whose viscous damping
D = damping * A^-1 stands in for the limit surface: the planner's Problem 5.4 is
A^-1 v = sum b lambda, i.e. a force f on the object moves it at v = A f / damping, exactly
the planner's (linear) force-motion map. The walls are rigid boxes welded to the world, each
finger a rigid sphere on an x-y-z gantry of three prismatic joints whose PD actuators track
the planned finger positions over time (position and velocity targets). Contact is
hydroelastic (compliant object, rigid walls and fingers) with Drake's pair friction
2 a b / (a + b) set to the problem's finger and wall friction. The fingers do not collide with
the walls: in the plan a finger is a point that may touch a wall; a finger change backs off,
lifts over the object, moves and comes down on the new contact (a finger whose placement does
not change holds its contact meanwhile).

The vertical plane (Lift and Flip): the plan's x-y plane is the world's x-z plane
(`plane_rotation`), gravity along -z; the object (the problem's mass) on a PlanarJoint in that
plane with no limit surface, the ground a rigid box, the fingers' gantry axes the plan's x, y
and out of the plane, weightless (gravity off for the gantry) and each axis' actuator limited
to `finger.force_limit` (at most force_max sqrt(1 + mu^2), the largest force in the plan's
finger cones). The fingers do not collide with the ground (a planned finger may touch it).
"""

from __future__ import annotations

import csv
import json
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    ProximityProperties,
    Rgba,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PlanarJoint,
    PrismaticJoint,
    SpatialInertia,
)
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource, VectorLogSink
from pydrake.trajectories import PiecewisePolynomial

from planning.primitives.rrt import PlanResult, Rrt, finger_world
from planning.primitives.scenes2d import Problem2D, goal_reached, pose_error, wrap
from systems import run_folder
from systems.interruption import Interruption
from systems.primitives.problem2d_files import load_problem
from systems.primitives.scenario2d import Execute2DScenario
from systems.run_folder import RunResult
from systems.scenario_files import dump_scenario

log = logging.getLogger(__name__)

CHUNK = 0.5  # simulated seconds between progress updates
MAX_RECOVERIES = 20  # failed SAP solves a run goes on from
OBJECT = "object"
FINGERS = "fingers"
OBJECT_COLOR = (0.6, 0.6, 0.6, 1.0)
WALL_COLOR = (0.25, 0.25, 0.3, 1.0)
FINGER_COLOR = (0.1, 0.3, 0.95, 1.0)


def pair_friction(finger_mu: float, env_mu: float) -> tuple[float, float, float]:
    """(object, finger, wall) surface friction whose Drake pairs 2 a b / (a + b) are the
    problem's finger/object and wall/object friction."""
    o = max(finger_mu, env_mu)
    if o == 0:
        return 0.0, 0.0, 0.0
    other = lambda mu: mu * o / (2 * o - mu)  # noqa: E731 - 2 o x / (o + x) = mu
    return o, other(finger_mu), other(env_mu)


@dataclass
class Schedule:
    """The plan in time: knot times, finger centre targets (n_knots, n_fingers, 3), the
    plan's object pose at each knot and each finger's planned inward contact normal during
    the interval that ends at the knot ((n_knots, n_fingers, 2), NaN when not in contact)."""

    times: np.ndarray
    fingers: np.ndarray
    poses: np.ndarray
    plan_end: float  # when the plan's last step ends
    normals: np.ndarray | None = None

    def normals_at(self, t: float) -> np.ndarray:
        """(n_fingers, 2) planned contact normals at time t (NaN: not in contact)."""
        k = int(np.clip(np.searchsorted(self.times, t, side="left"), 0, len(self.times) - 1))
        return self.normals[k]

    def pose_at(self, t: float) -> np.ndarray:
        """The plan's object pose at time t (linear, angles unwrapped)."""
        unwrapped = self.poses.copy()
        unwrapped[:, 2] = np.unwrap(unwrapped[:, 2])
        return np.array([np.interp(t, self.times, unwrapped[:, i]) for i in range(3)])


def schedule(problem: Problem2D, plan: PlanResult, scenario: Execute2DScenario) -> Schedule:
    """Times the plan at `scenario.speed` and inserts the finger changes' transit moves."""
    f, n = scenario.finger, problem.fingers
    half_diag = 0.5 * math.hypot(*problem.size)
    lift = f.lift_height

    def centres(pt):
        """(n, 3) finger centre targets of a path point, and (n, 2) normals; a finger the
        point does not use is None."""
        pts, nrm = finger_world(problem.size, pt.pose, pt.fingers)
        out, normals = [None] * n, [None] * n
        for i in range(len(pts)):
            out[i] = np.array([*(pts[i] - nrm[i] * (f.radius - f.preload)), 0.0])
            normals[i] = np.array([*nrm[i], 0.0])
        return out, normals

    path = plan.path
    first, first_n = centres(path[0])
    home = np.array([*path[0].pose[:2], lift])
    current = [(c - f.clearance * m) if c is not None else home + [0.0, 0.0, 0.0]
               for c, m in zip(first, first_n, strict=True)]
    times, knots, poses = [0.0], [np.array(current)], [np.asarray(path[0].pose, float)]
    free = np.full((n, 2), np.nan)
    normals = [free]

    def add(dt, targets, pose, contact_normals=free):
        times.append(times[-1] + max(dt, 1e-3))
        knots.append(np.array(targets))
        poses.append(np.asarray(pose, float))
        normals.append(contact_normals)

    def in_contact(m):
        return np.array([free[0] if x is None else x[:2] for x in m])

    add(0.2, current, path[0].pose)  # rest at the start
    prev_c, prev_n = first, first_n
    # approach the first contacts
    targets = [c if c is not None else cur for c, cur in zip(first, current, strict=True)]
    add(f.clearance / f.transit_speed + 0.1, targets, path[0].pose)
    for k in range(1, len(path)):
        c, m = centres(path[k])
        same = tuple(path[k].fingers) == tuple(path[k - 1].fingers)
        if not same:  # transit: back off, lift, move over, lower, approach
            legs = [[], [], [], [], []]
            before, after = path[k - 1].fingers, path[k].fingers
            # a finger whose placement does not change holds its contact (Lift and Flip: the
            # plan changes fingers where the object is stable with the ones that stay)
            stays = [i < min(len(before), len(after)) and before[i] == after[i]
                     for i in range(n)]
            held = in_contact([prev_n[i] if stays[i] else None for i in range(n)])
            for i in range(n):
                if stays[i]:
                    for leg in legs:
                        leg.append(prev_c[i])
                    continue
                a = prev_c[i] if prev_c[i] is not None else knots[-1][i]
                back = a - f.clearance * prev_n[i] if prev_c[i] is not None else a
                if c[i] is None:
                    b = np.array([*path[k].pose[:2], lift])
                    down = b
                    final = b
                else:
                    final = c[i]
                    down = c[i] - f.clearance * m[i]
                    b = np.array([down[0], down[1], lift])
                up = np.array([back[0], back[1], lift])
                for leg, p in zip(legs, (back, up, b, down, final), strict=True):
                    leg.append(p)
            for leg in legs:
                dist = max(np.linalg.norm(p - q) for p, q in zip(leg, knots[-1], strict=True))
                add(dist / f.transit_speed + 0.05, leg, path[k - 1].pose, held)
        d = np.asarray(path[k].pose, float) - np.asarray(path[k - 1].pose, float)
        targets = [c[i] if c[i] is not None else knots[-1][i] for i in range(n)]
        finger_move = max(np.linalg.norm(p - q) for p, q in zip(targets, knots[-1], strict=True))
        dist = max(math.hypot(d[0], d[1]), abs(wrap(d[2])) * half_diag, finger_move)
        add(dist / scenario.speed, targets, path[k].pose, in_contact(m))
        prev_c, prev_n = c, m
    return Schedule(np.array(times), np.array(knots), np.array(poses), times[-1],
                    np.array(normals))


def _proximity(mu: float, dissipation: float, compliant: float | None, size: float
               ) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(dissipation=dissipation, friction=CoulombFriction(mu, mu),
                       properties=props)
    if compliant is None:
        AddRigidHydroelasticProperties(resolution_hint=size, properties=props)
    else:
        AddCompliantHydroelasticProperties(resolution_hint=size, hydroelastic_modulus=compliant,
                                           properties=props)
    return props


@dataclass
class World2D:
    diagram: object
    plant: object
    object_log: object
    finger_log: object
    force_log: object  # the gantry actuators' forces (plan x, y, out per finger)
    schedule: Schedule


def build_world(problem: Problem2D, plan: PlanResult, scenario: Execute2DScenario,
                meshcat: Meshcat | None = None) -> World2D:
    """The Drake Diagram executing `plan` (see the module's docstring)."""
    o, f = scenario.object, scenario.finger
    mu_o, mu_f, mu_w = pair_friction(problem.finger_mu, problem.env_mu)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    vertical = problem.kind == "vertical"
    r_wp = plane_rotation(problem.kind)
    # top-down: no gravity (the table carries the weight; the limit surface is the damping);
    # vertical: gravity along the plan's -y (world -z).
    g = r_wp.multiply(np.array([0.0, -problem.gravity, 0.0])) if vertical else np.zeros(3)
    plant.mutable_gravity_field().set_gravity_vector(g)
    w, h = problem.size
    model = plant.AddModelInstance(OBJECT)
    body = plant.AddRigidBody(OBJECT, model, SpatialInertia.SolidBoxWithMass(
        o.mass, w, h, o.thickness))
    # top-down: D = damping * A^-1 (the limit surface); vertical: `damping` on x, y, theta.
    damping = (np.full(3, o.damping) if vertical
               else o.damping / np.asarray(problem.limit_surface, float))
    plane = plant.AddFrame(FixedOffsetFrame("plan_plane", plant.world_frame(),
                                            RigidTransform(r_wp)))
    plant.AddJoint(PlanarJoint(f"{OBJECT}_planar", plane, body.body_frame(), damping))
    shape = Box(w, h, o.thickness)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, "object_collision",
                                    _proximity(mu_o, o.dissipation, o.hydroelastic_modulus,
                                               min(w, h) / 4))
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "object_visual",
                                 np.array(OBJECT_COLOR))
    walls = []
    for i, r in enumerate(problem.walls):
        pose = RigidTransform(r_wp.multiply(RotationMatrix.MakeZRotation(r.theta)),
                              r_wp.multiply(np.array([r.cx, r.cy, 0.0])))
        box = Box(r.w, r.h, o.thickness)
        walls.append(plant.RegisterCollisionGeometry(
            plant.world_body(), pose, box, f"wall{i}_collision",
            _proximity(mu_w, o.dissipation, None, min(r.w, r.h))))
        plant.RegisterVisualGeometry(plant.world_body(), pose, box, f"wall{i}_visual",
                                     np.array(WALL_COLOR))
    gantry = plant.AddModelInstance(FINGERS)
    spheres = []
    for i in range(problem.fingers):
        parent = plant.world_frame()
        carriage = None
        for axis_name, axis in zip("xyz", r_wp.matrix().T, strict=True):  # plan x, y, out
            name = f"finger{i}_{axis_name}"
            carriage = plant.AddRigidBody(f"{name}_carriage", gantry,
                                          SpatialInertia.SolidSphereWithMass(
                                              f.carriage_mass, f.radius))
            joint = plant.AddJoint(PrismaticJoint(name, parent, carriage.body_frame(), axis))
            plant.AddJointActuator(name, joint, f.force_limit).set_controller_gains(
                PdControllerGains(p=f.kp, d=f.kd))
            parent = carriage.body_frame()
        sphere = Sphere(f.radius)
        spheres.append(plant.RegisterCollisionGeometry(
            carriage, RigidTransform(), sphere, f"finger{i}_collision",
            _proximity(mu_f, o.dissipation, None, f.radius)))
        plant.RegisterVisualGeometry(carriage, RigidTransform(), sphere, f"finger{i}_visual",
                                     np.array(FINGER_COLOR))
    if vertical:  # the gantry carries its own weight: its actuators push the object only
        plant.set_gravity_enabled(gantry, False)
    plant.Finalize()
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(spheres), GeometrySet(walls)))
    order = [plant.GetJointByName(f"finger{i}_{a}", gantry).position_start()
             for i in range(problem.fingers) for a in "xyz"]
    assert order == sorted(order), order  # the gantry's positions in the order added
    sched = schedule(problem, plan, scenario)
    values = sched.fingers.reshape(len(sched.times), -1).T
    trajectory = PiecewisePolynomial.FirstOrderHold(sched.times, values)
    source = builder.AddNamedSystem("finger_plan", TrajectorySource(trajectory, 1, True))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(gantry))
    object_log = builder.AddNamedSystem("object_log", VectorLogSink(6, scenario.publish_period))
    builder.Connect(plant.get_state_output_port(model), object_log.get_input_port())
    nq = 3 * problem.fingers
    finger_log = builder.AddNamedSystem("finger_log",
                                        VectorLogSink(2 * nq, scenario.publish_period))
    builder.Connect(plant.get_state_output_port(gantry), finger_log.get_input_port())
    force_log = builder.AddNamedSystem("finger_force_log",
                                       VectorLogSink(nq, scenario.publish_period))
    builder.Connect(plant.get_net_actuation_output_port(gantry), force_log.get_input_port())
    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(
                                           publish_period=scenario.publish_period))
        goal = problem.goal
        meshcat.SetObject("goal", Cylinder(problem.goal_tolerance[0], 0.02),
                          Rgba(0.9, 0.1, 0.1, 0.6))
        meshcat.SetTransform("goal", RigidTransform(r_wp, r_wp.multiply(
            np.array([goal[0], goal[1], o.thickness / 2]))))
    diagram = builder.Build()
    return World2D(diagram, plant, object_log, finger_log, force_log, sched)


def plane_rotation(kind: str) -> RotationMatrix:
    """R_WP from the plan's frame (x, y, out of plane) to Drake's world: identity top-down;
    vertical: the plan's x-y plane is the world's x-z plane (plan y = world z, up), so the
    plan's (x, y, out) is the world's (x, -out, y) and its angle turns about -y."""
    return RotationMatrix.MakeXRotation(math.pi / 2) if kind == "vertical" else RotationMatrix()


def plan_problem(scenario: Execute2DScenario, interruption: Interruption | None = None
                 ) -> tuple[Problem2D, PlanResult]:
    spec = scenario.plan2d
    problem = load_problem(spec.problem, spec.seed, spec.time_limit)
    rrt = Rrt(problem)
    if interruption is not None:
        with interruption.deferred():
            plan = rrt.plan(stop=lambda: interruption.requested)
    else:
        plan = rrt.plan()
    return problem, plan


@dataclass
class Execution:
    """What executing a plan gave: the object's final pose and the errors."""

    final_pose: np.ndarray
    error_from_plan: tuple[float, float]  # (position, |angle|) from the plan's last pose
    error_from_goal: tuple[float, float]
    goal_met: bool
    max_deviation: float  # largest position distance from the plan's pose along the run
    simulated_time: float
    times: np.ndarray
    object_states: np.ndarray  # (n, 6) [x, y, theta, vx, vy, w]
    finger_states: np.ndarray
    outcome: run_folder.Advanced
    # Largest normal force of any finger, N: its gantry actuators' force (the carriages are
    # light and, in the vertical plane, weightless) along the plan's contact normal.
    max_finger_normal_force: float = 0.0


def execute(problem: Problem2D, plan: PlanResult, scenario: Execute2DScenario,
            meshcat: Meshcat | None = None, progress: bool = False,
            interruption: Interruption | None = None) -> Execution:
    """Simulates `plan` open loop (see the module docstring) and measures the result."""
    world = build_world(problem, plan, scenario, meshcat)
    simulator = Simulator(world.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    plant_context = world.plant.GetMyMutableContextFromRoot(root)
    model = world.plant.GetModelInstanceByName(OBJECT)
    world.plant.SetPositions(plant_context, model, np.asarray(plan.path[0].pose, float))
    gantry = world.plant.GetModelInstanceByName(FINGERS)
    world.plant.SetPositions(plant_context, gantry, world.schedule.fingers[0].reshape(-1))
    duration = min(scenario.simulation_duration, world.schedule.plan_end + scenario.settle_time)
    if meshcat is not None:
        meshcat.StartRecording()
    simulator.Initialize()

    def recover(error: RuntimeError, count: int) -> bool:
        """A failed SAP solve: every body at rest where it is (the object is damping-
        dominated, quasi-static: it stops within a step anyway) and on from the last step
        that converged; more than MAX_RECOVERIES stop the run."""
        if "SAP" not in str(error) or count > MAX_RECOVERIES:
            return False
        world.plant.SetVelocities(plant_context, np.zeros(world.plant.num_velocities()))
        simulator.Initialize()
        log.warning("t = %.2f s: the contact solver failed to converge; bodies put at rest "
                    "(recovery %d of at most %d)", root.get_time(), count, MAX_RECOVERIES)
        return True

    outcome = run_folder.simulate(simulator, duration, CHUNK, interruption=interruption,
                                  progress=progress, recover=recover)
    final = world.plant.GetPositions(plant_context, model).copy()
    logged = world.object_log.FindLog(root)
    times, states = logged.sample_times(), logged.data().T
    fingers = world.finger_log.FindLog(root).data().T
    forces = world.force_log.FindLog(root).data().T.reshape(-1, problem.fingers, 3)
    normal = np.array([np.einsum("ij,ij->i", f[:, :2], world.schedule.normals_at(t))
                       for t, f in zip(times, forces, strict=True)]).reshape(-1)
    max_normal = float(np.nanmax(normal, initial=0.0)) if len(normal) else 0.0
    plan_end = np.asarray(plan.path[-1].pose, float)
    d = final - plan_end
    dev = max((float(np.hypot(*(s[:2] - world.schedule.pose_at(t)[:2])))
               for t, s in zip(times, states, strict=True)), default=0.0)
    return Execution(final, (float(np.hypot(d[0], d[1])), float(abs(wrap(d[2])))),
                     pose_error(problem, final), bool(goal_reached(problem, final)), dev,
                     root.get_time(), times, states, fingers, outcome, max_normal)


def execution_metrics(problem: Problem2D, plan: PlanResult, ex: Execution) -> dict:
    plan_err = pose_error(problem, plan.final_pose)
    return {
        "plan": {"problem": problem.name, "seed": problem.seed, "success": plan.success,
                 "seconds": plan.seconds, "nodes": plan.nodes, "qps": plan.qps,
                 "path_poses": len(plan.path),
                 "finger_changes": sum(tuple(a.fingers) != tuple(b.fingers)
                                       for a, b in zip(plan.path[:-1], plan.path[1:], strict=True)),
                 "final_pose": [float(x) for x in plan.final_pose],
                 "final_error": [plan_err[0], plan_err[1]]},
        "goal": [float(x) for x in problem.goal],
        "goal_tolerance": [float(x) for x in problem.goal_tolerance],
        "final_pose": [float(x) for x in ex.final_pose],
        "final_error_from_plan": list(ex.error_from_plan),
        "final_error_from_goal": list(ex.error_from_goal),
        "drake_goal_met": ex.goal_met,
        "max_deviation_from_plan": ex.max_deviation,
        "success": bool(plan.success and ex.goal_met),
        "simulated_time": ex.simulated_time,
        "stop_reason": ex.outcome.stop_reason or "plan executed",
        "solver_recoveries": len(ex.outcome.recoveries),
        "max_finger_normal_force": ex.max_finger_normal_force,
    }


def run_execute2d(scenario: Execute2DScenario, output_root: Path | str = "runs",
                  meshcat: Meshcat | None = None, replay: bool = True, progress: bool = True,
                  interruption: Interruption | None = None) -> RunResult:
    """Plans, executes and records `scenario`; returns the run folder and metrics."""
    wall_start = time.perf_counter()
    problem, plan = plan_problem(scenario, interruption)
    if interruption is not None and interruption.requested:
        log.warning("interrupted while planning; executing the best path so far")
    if replay and meshcat is None:
        cx, cy = np.mean(np.array(problem.bounds).reshape(2, 2), axis=1)
        span = max(problem.bounds[1] - problem.bounds[0], problem.bounds[3] - problem.bounds[2])
        camera, target = ((cx, -1.2 * span, cy), (cx, 0.0, cy)) if problem.kind == "vertical" \
            else ((cx, cy - 0.01, 1.2 * span), (cx, cy, 0.0))
        meshcat = run_folder.local_meshcat(camera, target)
    folder = run_folder.make_run_folder(output_root, scenario.name or "execute2d")
    outcome = run_folder.Advanced()

    def simulate() -> dict:
        nonlocal outcome
        from systems.primitives.plan2d_command import plan_json

        (folder / "plan.json").write_text(json.dumps(plan_json(problem, plan),
                                                     allow_nan=False) + "\n")
        ex = execute(problem, plan, scenario, meshcat if replay else None, progress,
                     interruption)
        outcome = ex.outcome
        _write_csv(folder / "trajectory.csv", ex, build_schedule_for_csv(problem, plan,
                                                                         scenario))
        if replay:
            run_folder.write_replay(meshcat, folder)
        metrics = {"scenario": scenario.name, "task": "plan2d-execute",
                   **execution_metrics(problem, plan, ex),
                   "wall_time": time.perf_counter() - wall_start}
        log.info("final error from the plan %.3f / %.3f rad, from the goal %.3f / %.3f rad",
                 *ex.error_from_plan, *ex.error_from_goal)
        return metrics

    metrics = run_folder.record_run(folder, dump_scenario(scenario), simulate)
    return RunResult(folder, metrics, outcome.signum)


def build_schedule_for_csv(problem, plan, scenario) -> Schedule:
    return schedule(problem, plan, scenario)


def _write_csv(path: Path, ex: Execution, sched: Schedule) -> None:
    n = ex.finger_states.shape[1] // 6 if len(ex.finger_states) else 0
    nq = 3 * n
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["t", "x", "y", "theta", "plan_x", "plan_y", "plan_theta",
                         *(f"finger{i}_{a}_{kind}" for i in range(n) for kind in
                           ("command", "measured") for a in "xyz")])
        for k, (t, s) in enumerate(zip(ex.times, ex.object_states, strict=True)):
            plan = sched.pose_at(t)
            cmd = np.array([np.interp(t, sched.times, sched.fingers[:, i // 3, i % 3])
                            for i in range(nq)])
            meas = ex.finger_states[k, :nq] if k < len(ex.finger_states) else np.full(nq, np.nan)
            row = [f"{t:.3f}", *(f"{x:.5f}" for x in (*s[:3], *plan))]
            for i in range(n):
                row += [f"{x:.5f}" for x in cmd[3 * i:3 * i + 3]]
                row += [f"{x:.5f}" for x in meas[3 * i:3 * i + 3]]
            writer.writerow(row)
