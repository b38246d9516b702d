"""Runs a rearrangement scenario closed loop and writes its run folder:

    runs/<time>-<scenario>/
        scenario.yaml     the fully resolved scenario
        metrics.json      success, objects at goal (true and measured), pushes, top contacts,
                          simulated and wall time, planning time, final poses and
                          distances to the goals
        pushes.csv        every planned push: time, block, start, direction, distance,
                          measured and predicted cost, retries, executed,
                          planning seconds, overshoot correction
        arrangement.png   the initial and final true states, with the goals
        cost.png          the measured cost-to-goal over time
        true_poses.npz    the true block poses every TRACE_PERIOD simulated s (and at the
                          end): `times` (k,), `poses` (k, n, 3), `at_goal` (k, n)
        at_goal.png       blocks at goal over time, true (from true_poses.npz) and as
                          the controller measured them before each push
        replay.html       Meshcat's self-contained replay of the whole run
        run.log           the log of the run
"""

from __future__ import annotations

import csv
import logging
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from planning.rearrangement.instance import make_instance
from planning.rearrangement.objective import Objective
from systems import run_folder
from systems.interruption import Interruption
from systems.rearrangement.controller import ControllerState
from systems.rearrangement.diagram import RearrangementDiagram, build_rearrangement_diagram
from systems.rearrangement.plots import plot_arrangement, plot_at_goal, plot_cost
from systems.rearrangement.problem_files import load_problem
from systems.rearrangement.scenario import RearrangementScenario
from systems.run_folder import RunResult

log = logging.getLogger(__name__)

# Simulated seconds between progress updates and checks for the end of the run.
CHUNK = 0.5
# After the controller is done, the simulation runs this much longer (s).
SETTLE_TIME = 0.3
# Failed contact solves the run recovers from (see `_recover`) before it gives up.
MAX_RECOVERIES = 20
# Simulated seconds between samples of the true block poses (true_poses.npz): a 30-minute
# run then keeps 900 samples, ~0.7 MB for 32 blocks.
TRACE_PERIOD = 2.0


class TruePoseTrace:
    """The true block poses sampled every `period` simulated seconds: what the controller
    cannot see (it plans from measured poses), kept so that a run shows when blocks truly
    reached or left their goals."""

    def __init__(self, period: float = TRACE_PERIOD):
        self.period = period
        self.times: list[float] = []
        self.poses: list[np.ndarray] = []

    def sample(self, t: float, poses: np.ndarray, force: bool = False) -> None:
        """Keeps `poses` at time `t` if `period` has passed since the last sample, or if
        `force` (a sample at the last sample's time then replaces it)."""
        last = self.times[-1] if self.times else -np.inf
        pose = np.array(poses, dtype=np.float32)
        if force and t <= last + 1e-9:
            self.poses[-1] = pose
        elif force or t >= last + self.period - 1e-9:
            self.times.append(float(t))
            self.poses.append(pose)

    def write(self, path: Path, objective: Objective) -> np.ndarray:
        """Writes times, poses and the per-block goal test to `path` (npz); returns the
        number of blocks at goal per sample."""
        poses = np.array(self.poses).reshape(len(self.times), -1, 3)
        at_goal = np.array([objective.evaluate(p.astype(float)).at_goal for p in poses],
                           dtype=bool).reshape(len(self.times), -1)
        np.savez_compressed(path, times=np.array(self.times), poses=poses, at_goal=at_goal)
        return at_goal.sum(axis=1)


def run_rearrangement(scenario: RearrangementScenario, output_root: Path | str = "runs",
                      meshcat: Meshcat | None = None, replay: bool = True,
                      progress: bool = True, interruption: Interruption | None = None
                      ) -> RunResult:
    """Builds, simulates and records `scenario`; returns the run folder and metrics. The
    Diagram is built before the run folder is made; a SIGINT/SIGTERM caught by
    `interruption` ends the simulation at its next step and the run is written up to there."""
    wall_start = time.perf_counter()
    instance = make_instance(load_problem(scenario.problem), scenario.trial)
    if replay and meshcat is None:
        meshcat = _meshcat(instance, scenario.length_unit)
    built = build_rearrangement_diagram(scenario, instance, meshcat if replay else None)
    return run_folder.record_simulation(
        scenario, output_root, "rearrangement",
        lambda folder: _simulate(scenario, built, folder, meshcat if replay else None,
                                 progress, interruption, wall_start))


def _meshcat(instance, unit: float) -> Meshcat:
    """A localhost Meshcat looking down at the workspace from the front."""
    lo, hi = instance.bounds * unit
    center, extent = (lo + hi) / 2, float(np.max(hi - lo))
    camera = (center[0], center[1] - 0.9 * extent, 0.9 * extent)
    return run_folder.local_meshcat(camera, (center[0], center[1], 0.0))


def _simulate(scenario: RearrangementScenario, built: RearrangementDiagram, folder: Path,
              meshcat: Meshcat | None, progress: bool, interruption: Interruption | None,
              wall_start: float) -> tuple[run_folder.Advanced, dict]:
    instance = built.instance
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    built.initialize(root)
    if meshcat is not None:
        meshcat.StartRecording()
    log.info("running '%s' (%d blocks) for at most %.0f simulated s", scenario.name,
             instance.num_objects, scenario.simulation_duration)
    simulator.Initialize()
    controller_context = built.controller.GetMyContextFromRoot(root)
    done_at: list[float] = []
    trace = TruePoseTrace()
    trace.sample(root.get_time(), built.station.true_block_poses(root))

    def on_chunk(t: float) -> str:
        trace.sample(t, built.station.true_block_poses(root))
        state = built.controller.state(controller_context)
        if state.phase == "done" and not done_at:
            log.info("t = %.1f s: %s", t, state.reason)
            done_at.append(t)
        return "controller done" if done_at and t >= done_at[0] + SETTLE_TIME - 1e-9 else ""

    outcome = run_folder.simulate(
        simulator, scenario.simulation_duration, CHUNK, interruption=interruption,
        progress=progress, on_chunk=on_chunk,
        recover=lambda e, count: _recover(built, simulator, e, count),
        postfix=lambda: f"{built.controller.state(controller_context).pushes} pushes")
    wall = time.perf_counter() - wall_start
    state = built.controller.state(controller_context)
    final = built.station.true_block_poses(root)
    trace.sample(root.get_time(), final, force=True)
    true_at_goal = trace.write(folder / "true_poses.npz", instance.objective)
    _write_pushes(folder / "pushes.csv", state)
    plot_arrangement(instance, instance.initial, final, folder / "arrangement.png")
    if state.records:
        plot_cost(np.array([r.time for r in state.records]),
                  np.array([r.measured_cost for r in state.records]),
                  np.array([r.predicted_cost for r in state.records]), folder / "cost.png")
    plot_at_goal(np.array(trace.times), true_at_goal,
                 np.array([r.time for r in state.records]),
                 np.array([r.objects_at_goal for r in state.records]), instance.num_objects,
                 folder / "at_goal.png")
    if meshcat is not None:
        run_folder.write_replay(meshcat, folder)
    metrics = _metrics(scenario, built, root, state, final, wall)
    metrics["solver_recoveries"] = [round(t, 3) for t in outcome.recoveries]
    if outcome.stop_reason and outcome.stop_reason != "controller done":
        metrics["stop_reason"] = outcome.stop_reason
    return outcome, metrics


def _recover(built: RearrangementDiagram, simulator: Simulator, error: RuntimeError,
             count: int) -> bool:
    """The documented fallback for a failed SAP solve: every body is put at rest where it
    is (the blocks are quasi-static: their table damping stops them within a time step
    anyway) and the simulation goes on from the last step that converged. Other errors, and
    more than MAX_RECOVERIES failures, stop the run."""
    if "SAP" not in str(error) or count > MAX_RECOVERIES:
        return False
    root = simulator.get_mutable_context()
    plant = built.station.plant
    context = plant.GetMyMutableContextFromRoot(root)
    plant.SetVelocities(context, np.zeros(plant.num_velocities()))
    simulator.Initialize()  # the failed step leaves the context's time unlike the simulator's
    log.warning("t = %.2f s: the contact solver failed to converge; bodies put at rest and "
                "the simulation resumed (recovery %d of at most %d)", root.get_time(), count,
                MAX_RECOVERIES)
    return True


def _write_pushes(path: Path, state: ControllerState) -> None:
    fields = ["time", "target", "start_x", "start_y", "direction_x", "direction_y",
              "distance", "measured_cost", "predicted_cost", "objects_at_goal", "retries",
              "executed", "plan_seconds", "shortened"]
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(fields)
        for r in state.records:
            writer.writerow([f"{r.time:.3f}", r.target, *(f"{v:.5f}" for v in r.start),
                             *(f"{v:.4f}" for v in r.direction), f"{r.distance:.5f}",
                             f"{r.measured_cost:.6g}", f"{r.predicted_cost:.6g}",
                             r.objects_at_goal, r.retries, int(r.executed),
                             f"{r.plan_seconds:.4f}", f"{r.shortened:.5f}"])


def _metrics(scenario: RearrangementScenario, built: RearrangementDiagram, root,
             state: ControllerState, final: np.ndarray, wall: float) -> dict:
    instance = built.instance
    true = instance.objective.evaluate(final)
    # "measured": the poses the controller last decided on (the frame, or the average of
    # frames, it planned from or ended the run on), not a later frame's fresh noise.
    measured_poses = state.decided_on
    measured = (instance.objective.evaluate(measured_poses)
                if measured_poses is not None else None)
    sent, dropped = built.station.pose_source.packet_counts(
        built.station.pose_source.GetMyContextFromRoot(root))
    return {
        "scenario": scenario.name,
        "problem": instance.name,
        "method": scenario.execution.method or instance.params.method,
        "success": bool(true.success),
        "objects_at_goal": int(np.sum(true.at_goal)),
        "fraction_at_goal": float(np.mean(true.at_goal)),
        "final_cost": float(true.cost),
        "success_measured": bool(measured.success) if measured else False,
        "objects_at_goal_measured": int(np.sum(measured.at_goal)) if measured else 0,
        "pushes": state.pushes,
        "planned_pushes": len(state.records),
        "given_up_pushes": sum(not r.executed for r in state.records),
        "top_contacts": state.top_contacts,
        "stale_plans": state.stale_plans,
        # The fence's overshoot the controller measured (execution.overshoot_window), m.
        "overshoot_correction": built.controller.overshoot_correction(state),
        "stop_reason": state.reason or "simulation_duration reached",
        "simulated_time": root.get_time(),
        "wall_time": wall,
        "planning_wall_time": float(sum(r.plan_seconds for r in state.records)),
        "pose_source": {"packets": sent, "dropped": dropped},
        # The true final poses (x, y, theta; m, rad) and each block's distance to its goal
        # (the weighted distance of its goal term, m; at goal when at most its tolerance).
        "final_poses": np.round(final, 6).tolist(),
        "final_distances": np.round(true.distances, 6).tolist(),
    }
