"""Runs a primitives scenario closed loop and writes its run folder:

    runs/<time>-<scenario>/
        scenario.yaml     the fully resolved scenario
        metrics.json      success (the task's goal), target versus achieved twist (RMS and
                          mean errors while the target moves), modes chosen (counts), solves
                          and planners built, final pose, travel, peak and final tilt
        primitives.csv    per controller period: t, target twist, achieved (true) twist,
                          planned V*, measured twist estimate, mode, status, QPs
        twist.png         target versus achieved twist over time, and the mode chosen
        replay.html       Meshcat's self-contained replay of the run
        run.log           the log of the run
"""

from __future__ import annotations

import csv
import logging
import math
import time
from collections import Counter
from pathlib import Path

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from systems import run_folder
from systems.interruption import Interruption
from systems.primitives.controller import ControllerState, task_duration
from systems.primitives.diagram import PrimitivesDiagram, build_primitives_diagram
from systems.primitives.scenario import PrimitivesScenario
from systems.run_folder import RunResult
from systems.scenario_files import dump_scenario

log = logging.getLogger(__name__)

CHUNK = 0.25  # simulated seconds between progress updates
AXES = ("vx", "vy", "vz", "wx", "wy", "wz")


def run_primitives(scenario: PrimitivesScenario, output_root: Path | str = "runs",
                   meshcat: Meshcat | None = None, replay: bool = True, progress: bool = True,
                   interruption: Interruption | None = None) -> RunResult:
    """Builds, simulates and records `scenario`; returns the run folder and metrics. The
    Diagram is built before the run folder is made."""
    wall_start = time.perf_counter()
    if replay and meshcat is None:
        target = scenario.box.initial_pose.GetDeterministicValue().translation()
        meshcat = run_folder.local_meshcat(tuple(target + [0.25, -0.45, 0.3]), tuple(target))
    built = build_primitives_diagram(scenario, meshcat if replay else None)
    folder = run_folder.make_run_folder(output_root, scenario.name or "primitives")
    outcome = run_folder.Advanced()

    def simulate() -> dict:
        nonlocal outcome
        outcome, metrics = _simulate(scenario, built, folder, meshcat if replay else None,
                                     progress, interruption, wall_start)
        return metrics

    metrics = run_folder.record_run(folder, dump_scenario(scenario), simulate)
    return RunResult(folder, metrics, outcome.signum)


def _simulate(scenario: PrimitivesScenario, built: PrimitivesDiagram, folder: Path,
              meshcat: Meshcat | None, progress: bool, interruption: Interruption | None,
              wall_start: float) -> tuple[run_folder.Advanced, dict]:
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    built.initialize(root, scenario)
    if meshcat is not None:
        meshcat.StartRecording()
    log.info("running '%s' for %.1f simulated s (controller period %.3f s)", scenario.name,
             scenario.simulation_duration, scenario.controller_period)
    simulator.Initialize()
    controller_context = built.controller.GetMyContextFromRoot(root)
    outcome = run_folder.simulate(
        simulator, scenario.simulation_duration, CHUNK, interruption=interruption,
        progress=progress,
        postfix=lambda: f"{built.controller.state(controller_context).solves} solves")
    state = built.controller.state(controller_context)
    log_data = built.box_log.FindLog(root)
    times, data = log_data.sample_times(), log_data.data().T
    rows = _rows(state, times, data)
    _write_csv(folder / "primitives.csv", rows)
    if rows:
        _plot(folder / "twist.png", rows, scenario.name)
    if meshcat is not None:
        run_folder.write_replay(meshcat, folder)
    metrics = _metrics(scenario, state, rows, times, data, root.get_time(),
                       time.perf_counter() - wall_start)
    if outcome.stop_reason:
        metrics["stop_reason"] = outcome.stop_reason
    return outcome, metrics


def _pose(q: np.ndarray) -> RigidTransform:
    """X_WB of a free body's positions [quaternion (w, x, y, z); translation]."""
    quat = np.asarray(q[:4], float)
    return RigidTransform(Quaternion(quat / np.linalg.norm(quat)), q[4:7])


def tilt_deg(pose: RigidTransform) -> float:
    """Angle between the box's z axis and the vertical, degrees."""
    return math.degrees(math.acos(float(np.clip(pose.rotation().matrix()[2, 2], -1.0, 1.0))))


def _rows(state: ControllerState, times: np.ndarray, data: np.ndarray) -> list[dict]:
    """One row per solve: the true twist [v; w] interpolated from the box's log."""
    true = np.column_stack([data[:, 10:13], data[:, 7:10]]) if len(data) else np.zeros((0, 6))
    rows = []
    for r in state.records:
        achieved = (np.array([np.interp(r.time, times, true[:, i]) for i in range(6)])
                    if len(times) else np.full(6, np.nan))
        rows.append({"t": r.time, "target": r.target, "achieved": achieved,
                     "planned": r.velocity, "measured": r.measured, "mode": r.mode,
                     "status": r.status, "qp_count": r.qp_count, "seconds": r.seconds})
    return rows


def _write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["t", *(f"target_{a}" for a in AXES), *(f"achieved_{a}" for a in AXES),
                         *(f"planned_{a}" for a in AXES), *(f"measured_{a}" for a in AXES),
                         "mode", "status", "qp_count", "solve_seconds"])
        for r in rows:
            writer.writerow([f"{r['t']:.3f}", *(f"{x:.6g}" for key in
                                                ("target", "achieved", "planned", "measured")
                                                for x in r[key]),
                             r["mode"], r["status"], r["qp_count"], f"{r['seconds']:.4f}"])


def _plot(path: Path, rows: list[dict], name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array([r["t"] for r in rows])
    target = np.array([r["target"] for r in rows])
    achieved = np.array([r["achieved"] for r in rows])
    modes = [r["mode"] for r in rows]
    names = list(dict.fromkeys(modes))
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for ax, cols, unit in ((axes[0], range(3), "m/s"), (axes[1], range(3, 6), "rad/s")):
        for i, color in zip(cols, ("C0", "C1", "C2"), strict=True):
            ax.plot(t, target[:, i], "--", color=color, label=f"target {AXES[i]}")
            ax.plot(t, achieved[:, i], "-", color=color, label=f"achieved {AXES[i]}")
        ax.set_ylabel(unit)
        ax.legend(fontsize=7, ncol=3)
    axes[2].step(t, [names.index(m) for m in modes], where="post")
    axes[2].set_yticks(range(len(names)), names, fontsize=6)
    axes[2].set_xlabel("t (s)")
    axes[2].set_ylabel("mode")
    fig.suptitle(f"{name}: target vs achieved twist (eq. 5.29's V_d vs the box's)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _metrics(scenario: PrimitivesScenario, state: ControllerState, rows: list[dict],
             times: np.ndarray, data: np.ndarray, sim_time: float, wall: float) -> dict:
    initial = scenario.box.initial_pose.GetDeterministicValue()
    final = _pose(data[-1, :7]) if len(data) else initial
    tilts = [tilt_deg(_pose(q)) for q in data[:, :7]] if len(data) else [0.0]
    travel = final.translation() - initial.translation()
    yaw = math.degrees(RollPitchYaw(final.rotation()).yaw_angle()
                       - RollPitchYaw(initial.rotation()).yaw_angle())
    speed = float(np.linalg.norm(data[-1, 10:13])) if len(data) else 0.0
    moving = [r for r in rows if np.linalg.norm(r["target"]) > 1e-9]
    err = np.array([r["achieved"] - r["target"] for r in moving]) if moving else np.zeros((0, 6))
    goal = scenario.primitive_task.goal
    checks = {
        "travel": float(np.hypot(*travel[:2])) >= goal.min_travel,
        "yaw": abs(yaw) <= goal.max_yaw_deg,
        "peak_tilt": goal.peak_tilt_deg == 0 or abs(max(tilts) - goal.peak_tilt_deg)
        <= goal.peak_tilt_tolerance_deg,
        "final_tilt": tilts[-1] <= goal.max_final_tilt_deg,
        "final_speed": speed <= goal.max_final_speed,
    }
    expected = math.floor(sim_time / scenario.controller_period + 1e-9) + 1
    return {
        "scenario": scenario.name,
        "task": "primitives",
        "success": all(checks.values()),
        "goal_checks": checks,
        "travel": [float(x) for x in travel],
        "travel_xy": float(np.hypot(*travel[:2])),
        "final_pose": {"xyz": [float(x) for x in final.translation()],
                       "rpy_deg": [math.degrees(a) for a in
                                   RollPitchYaw(final.rotation()).vector()]},
        "yaw_change_deg": yaw,
        "peak_tilt_deg": float(max(tilts)),
        "final_tilt_deg": float(tilts[-1]),
        "final_speed": speed,
        "twist_tracking": {
            "periods_with_motion": len(moving),
            "rms_error_v": float(np.sqrt(np.mean(np.sum(err[:, :3] ** 2, 1)))) if moving
            else 0.0,
            "rms_error_w": float(np.sqrt(np.mean(np.sum(err[:, 3:] ** 2, 1)))) if moving
            else 0.0,
            "mean_target": [float(x) for x in np.mean([r["target"] for r in moving], 0)]
            if moving else [0.0] * 6,
            "mean_achieved": [float(x) for x in np.mean([r["achieved"] for r in moving], 0)]
            if moving else [0.0] * 6,
        },
        "modes_chosen": dict(Counter(r["mode"] for r in rows).most_common()),
        "solves": state.solves,
        "expected_solves": expected,
        "planners_built": state.planners_built,
        "qp_count": int(sum(r["qp_count"] for r in rows)),
        "solve_wall_time": float(sum(r["seconds"] for r in rows)),
        "task_duration": task_duration(scenario.primitive_task),
        "simulated_time": sim_time,
        "wall_time": wall,
    }
