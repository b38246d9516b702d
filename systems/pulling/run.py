"""Runs a scenario and writes its run folder:

    runs/<time>-<scenario>/
        scenario.yaml   the fully resolved scenario
        metrics.json    final poses, errors to the goal, pose-source counts, wall time
        trajectory.csv  true planar poses of the tracked bodies and the finger tip over time
        pull.png        the pulled path and the body's poses (bounds.png: a planned pull's
                        angular-velocity bounds)
        replay.html     Meshcat's self-contained replay of the whole run
        run.log         the log of the run
"""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from hardware.arm_driver import SimAbbDriver
from hardware.pose_source import SimOptiTrack, planar_pose
from planning.pulling.planner import ContactModel
from systems import run_folder
from systems.devices import close_devices, device_status, device_stop_reason
from systems.interruption import Interruption
from systems.pulling.controller import CartesianPlan, NoPath
from systems.pulling.diagram import TIP_FRAME, PullingDiagram, build_pulling_diagram
from systems.pulling.plots import plot_bounds, plot_pull
from systems.pulling.scenario import PullingScenario
from systems.pulling.support_pads import bottom_face
from systems.run_folder import RunResult

log = logging.getLogger(__name__)

# After the task's plan ends, the simulation runs this much longer (s), to settle.
SETTLE_TIME = 0.5
# Simulated seconds between progress updates, trajectory samples and checks for the end of
# the task.
CHUNK = 0.05


# Where the replay's camera looks from and at (world frame, metres): the table from the
# front right, the arm on the left.
CAMERA_POSITION = (1.0, -0.4, 0.75)
CAMERA_TARGET = (0.52, 0.12, 0.34)


def local_meshcat() -> Meshcat:
    """A Meshcat on localhost with the camera on the work table."""
    return run_folder.local_meshcat(CAMERA_POSITION, CAMERA_TARGET)


def run_scenario(
    scenario: PullingScenario,
    output_root: Path | str = "runs",
    meshcat: Meshcat | None = None,
    replay: bool = True,
    progress: bool = True,
    contact_models: list[ContactModel] | None = None,
    interruption: Interruption | None = None,
) -> RunResult:
    """Builds, simulates and records `scenario`; returns the run folder and metrics.
    The Diagram is built (and the scenario's values checked against the models) before the
    run folder is made. A replay needs Meshcat: one listening on localhost is made if none
    is given. `contact_models`: precomputed planner models of a planned pull (see
    `systems.pulling.diagram.planned_pull_models`). A SIGINT/SIGTERM caught by
    `interruption` ends the simulation at its next step; the run is written up to there."""
    if replay and meshcat is None:
        meshcat = local_meshcat()
    wall_start = time.perf_counter()
    built = build_pulling_diagram(scenario, meshcat if replay else None, contact_models)
    try:
        return run_folder.record_simulation(
            scenario, output_root, "scenario",
            lambda folder: _simulate(scenario, built, folder, meshcat if replay else None,
                                     progress, interruption, wall_start))
    finally:
        close_devices(built.station.diagram)


def _simulate(scenario: PullingScenario, built: PullingDiagram, folder: Path,
              meshcat: Meshcat | None, progress: bool, interruption: Interruption | None,
              wall_start: float) -> tuple[run_folder.Advanced, dict]:
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    built.initialize(root)
    initial = _true_poses(built, root)
    if meshcat is not None:
        meshcat.StartRecording()
    log.info("simulating '%s' for at most %.1f s", scenario.name, scenario.simulation_duration)
    simulator.Initialize()
    trajectory = [_sample(built, root)]
    outcome = run_folder.simulate(
        simulator, scenario.simulation_duration, CHUNK, interruption=interruption,
        progress=progress, on_chunk=lambda t: _task_state(built, root, trajectory))
    log.info("stopped at t = %.2f s: %s", root.get_time(),
             outcome.stop_reason or "simulation_duration reached")
    wall = time.perf_counter() - wall_start
    _write_trajectory(folder / "trajectory.csv", built, trajectory)
    _plot(scenario, built, root, np.array(trajectory), folder)
    if meshcat is not None:
        run_folder.write_replay(meshcat, folder)
    metrics = _metrics(scenario, built, root, initial, wall)
    metrics["stop_reason"] = outcome.stop_reason or "simulation_duration reached"
    return outcome, metrics


def _task_state(built: PullingDiagram, root, trajectory: list) -> str:
    """Records a trajectory sample; a reason to stop once the task is over."""
    trajectory.append(_sample(built, root))
    if reason := device_stop_reason(built.station.diagram, root):
        log.error("t = %.2f s: %s", root.get_time(), reason)
        return reason
    plan = built.controller.plan(built.controller.GetMyContextFromRoot(root))
    if isinstance(plan, NoPath):
        log.warning("no path: %s", plan.reason)
        return "no path"
    if isinstance(plan, CartesianPlan) and root.get_time() >= plan.end_time + SETTLE_TIME:
        return "task done"
    return ""


def _sample(built: PullingDiagram, root) -> list[float]:
    """[t, (x, y, yaw) of each tracked body, finger tip x, y, z]."""
    plant = built.station.plant
    context = plant.GetMyContextFromRoot(root)
    row = [root.get_time()]
    for pose in _true_poses(built, root).values():
        row.extend(planar_pose(pose))
    tip = plant.GetFrameByName(TIP_FRAME, built.station.arm).CalcPoseInWorld(context)
    return row + list(tip.translation())


def _plot(scenario: PullingScenario, built: PullingDiagram, root, trajectory: np.ndarray,
          folder: Path) -> None:
    """pull.png (and bounds.png for a planned pull) of the pulled body."""
    plan = built.controller.plan(built.controller.GetMyContextFromRoot(root))
    if not isinstance(plan, CartesianPlan):
        return
    task = scenario.task
    column = 1 + 3 * built.station.pose_source_bodies.index(task.body)
    lower, upper, _ = bottom_face(built.station.plant, built.station.scene_graph, task.body)
    model = None
    if built.contact_models is not None:
        model = built.contact_models[task.holes.index(plan.path.hole)]
        plot_bounds(model, plan.path.hole, folder / "bounds.png")
    plot_pull(trajectory[:, column:column + 3], plan.path.points, (lower, upper), model,
              plan.path.yaw_bounds, task.goal, folder / "pull.png")


def _write_trajectory(path: Path, built: PullingDiagram, samples: list[list[float]]) -> None:
    names = ["t"]
    for body in built.station.pose_source_bodies:
        names += [f"{body}.x", f"{body}.y", f"{body}.yaw"]
    names += ["finger_tip.x", "finger_tip.y", "finger_tip.z"]
    np.savetxt(path, np.array(samples), delimiter=",", header=",".join(names), comments="",
               fmt="%.9g")


def _true_poses(built: PullingDiagram, root) -> dict[str, RigidTransform]:
    plant = built.station.plant
    context = plant.GetMyContextFromRoot(root)
    bodies = built.station.pose_source_bodies
    return {name: plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(name)) for name in bodies}


def _pose_dict(X: RigidTransform) -> dict:
    x, y, yaw = planar_pose(X)
    return {"x": x, "y": y, "z": float(X.translation()[2]), "yaw_deg": math.degrees(yaw)}


def _metrics(scenario: PullingScenario, built: PullingDiagram, root, initial: dict,
             wall: float) -> dict:
    final = _true_poses(built, root)
    station_context = built.station.diagram.GetMyContextFromRoot(root)
    # With real devices the plant is only a picture: the bodies' true poses are unknown, and
    # the task is judged on the last measured poses instead.
    simulated = (isinstance(scenario.arm_driver, SimAbbDriver)
                 and isinstance(scenario.pose_source, SimOptiTrack))
    bodies = {}
    for name in list(final):
        measured = built.station.diagram.GetOutputPort(f"{name}.pose_measured").Eval(
            station_context
        )
        if not simulated and measured.valid:
            final[name] = measured.pose
        bodies[name] = {
            "initial_pose": _pose_dict(initial[name]),
            "final_pose": _pose_dict(final[name]) if simulated or measured.valid else None,
            "final_pose_measured": _pose_dict(measured.pose) if measured.valid else None,
        }
    sent, dropped = built.station.pose_source.packet_counts(
        built.station.pose_source.GetMyContextFromRoot(root)
    )
    return {
        "scenario": scenario.name,
        "pose_basis": "true (simulated world)" if simulated else
                      "measured (real or emulated devices: the plant is only a picture)",
        "simulated_time": root.get_time(),
        "wall_time": wall,
        "bodies": bodies,
        "task": _task_metrics(scenario, built, root, initial, final),
        "pose_source": {"packets": sent, "dropped": dropped},
        "devices": device_status(built.station.diagram, root),
    }


def _task_metrics(scenario, built: PullingDiagram, root, initial: dict, final: dict) -> dict:
    task = scenario.task
    plan = built.controller.plan(built.controller.GetMyContextFromRoot(root))
    # A run stopped before its plan was made (a device stop) did not complete the task.
    result = {"type": type(task).__name__, "planned": isinstance(plan, CartesianPlan),
              "completed": False}
    if isinstance(plan, NoPath):
        result["reason"] = plan.reason
    if isinstance(plan, CartesianPlan):
        path = plan.path
        chord = path.points[-1] - path.points[0]
        direction = chord / max(np.linalg.norm(chord), 1e-12)
        moved = final[task.body].translation()[:2] - initial[task.body].translation()[:2]
        hole_moved = (final[task.body] @ path.p_BH)[:2] - (initial[task.body] @ path.p_BH)[:2]
        result.update({
            "completed": root.get_time() >= plan.end_time,
            "hole": path.hole,
            "path_length": float(np.sum(np.linalg.norm(np.diff(path.points, axis=0), axis=1))),
            "hole_displacement_along_pull": float(hole_moved @ direction),
            "body_displacement_along_pull": float(moved @ direction),
            "body_displacement_across_pull": float(
                direction[0] * moved[1] - direction[1] * moved[0]),
            **path.notes,
        })
    if task.goal:
        result.update(_goal_error(final[task.body], task.goal))
    return result


def _goal_error(X_WB: RigidTransform, goal: list[float]) -> dict:
    x, y, yaw = planar_pose(X_WB)
    gx, gy, gyaw = goal
    return {
        "goal": {"x": gx, "y": gy, "yaw_deg": gyaw},
        "goal_error": {
            "position_m": math.hypot(x - gx, y - gy),
            "orientation_deg": abs(math.remainder(math.degrees(yaw) - gyaw, 360.0)),
        },
    }
