"""Runs a rearrangement scenario closed loop and writes its run folder:

    runs/<time>-<scenario>/
        scenario.yaml     the fully resolved scenario
        metrics.json      success, objects at goal (true and measured), pushes, top contacts,
                          simulated and wall time, planning time
        pushes.csv        every planned push: time, block, start, direction, distance,
                          measured and predicted cost, retries, executed
        arrangement.png   the initial and final true states, with the goals
        cost.png          the measured cost-to-goal over time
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
from tqdm import tqdm

from planning.rearrangement.instance import make_instance
from systems import run_folder
from systems.problem_loader import load_problem
from systems.rearrangement_controller import ControllerState
from systems.rearrangement_diagram import RearrangementDiagram, build_rearrangement_diagram
from systems.rearrangement_plots import plot_arrangement, plot_cost
from systems.rearrangement_scenario import RearrangementScenario
from systems.run import RunResult
from systems.scenario import dump_scenario

log = logging.getLogger(__name__)

# Simulated seconds between progress updates and checks for the end of the run.
CHUNK = 0.5
# After the controller is done, the simulation runs this much longer (s).
SETTLE_TIME = 0.3
# Failed contact solves the run recovers from (see `_recover`) before it gives up.
MAX_RECOVERIES = 20


def run_rearrangement(scenario: RearrangementScenario, output_root: Path | str = "runs",
                      meshcat: Meshcat | None = None, replay: bool = True,
                      progress: bool = True) -> RunResult:
    """Builds, simulates and records `scenario`; returns the run folder and metrics."""
    folder = run_folder.make_run_folder(output_root, scenario.name or "rearrangement")
    instance = make_instance(load_problem(scenario.problem), scenario.trial)
    if replay and meshcat is None:
        meshcat = _meshcat(instance, scenario.length_unit)
    metrics = run_folder.record_run(
        folder, dump_scenario(scenario),
        lambda: _simulate(scenario, instance, folder, meshcat if replay else None, progress))
    return RunResult(folder, metrics)


def _meshcat(instance, unit: float) -> Meshcat:
    """A localhost Meshcat looking down at the workspace from the front."""
    lo, hi = instance.bounds * unit
    center, extent = (lo + hi) / 2, float(np.max(hi - lo))
    camera = (center[0], center[1] - 0.9 * extent, 0.9 * extent)
    return run_folder.local_meshcat(camera, (center[0], center[1], 0.0))


def _simulate(scenario: RearrangementScenario, instance, folder: Path,
              meshcat: Meshcat | None, progress: bool) -> dict:
    wall_start = time.perf_counter()
    built = build_rearrangement_diagram(scenario, instance, meshcat)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    root = simulator.get_mutable_context()
    built.initialize(root)
    if meshcat is not None:
        meshcat.StartRecording()
    log.info("running '%s' (%d blocks) for at most %.0f simulated s", scenario.name,
             instance.num_objects, scenario.simulation_duration)
    simulator.Initialize()
    failure, recoveries = _advance(simulator, built, scenario.simulation_duration, progress)
    wall = time.perf_counter() - wall_start
    state = built.controller.state(built.controller.GetMyContextFromRoot(root))
    final = built.station.true_block_poses(root)
    _write_pushes(folder / "pushes.csv", state)
    plot_arrangement(instance, instance.initial, final, folder / "arrangement.png")
    if state.records:
        plot_cost(np.array([r.time for r in state.records]),
                  np.array([r.measured_cost for r in state.records]),
                  np.array([r.predicted_cost for r in state.records]), folder / "cost.png")
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        (folder / "replay.html").write_text(meshcat.StaticHtml())
    metrics = _metrics(scenario, built, root, state, final, wall)
    metrics["solver_recoveries"] = [round(t, 3) for t in recoveries]
    if failure:
        metrics["stop_reason"] = failure
    return metrics


def _advance(simulator: Simulator, built: RearrangementDiagram, duration: float,
             progress: bool) -> tuple[str, list[float]]:
    """Simulates until `duration`, or a little past the controller being done. Returns why
    the simulation failed ("" if it did not) and the times of the failed contact solves it
    recovered from (SAP can fail, rarely, in a jam of many blocks: see `_recover`). After
    MAX_RECOVERIES, or on any other error, the run stops there, so that everything up to it
    is still written."""
    root = simulator.get_context()
    controller_context = built.controller.GetMyContextFromRoot(root)
    bar = tqdm(total=duration, disable=not progress, leave=False,
               bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} simulated s {postfix}")
    t = root.get_time()
    recoveries: list[float] = []
    try:
        while t < duration - 1e-9:
            t = min(duration, t + CHUNK)
            try:
                simulator.AdvanceTo(t)
            except RuntimeError as e:
                if "SAP" not in str(e) or len(recoveries) >= MAX_RECOVERIES:
                    raise
                recoveries.append(_recover(built, simulator, len(recoveries) + 1))
                continue
            state = built.controller.state(controller_context)
            bar.update(t - bar.n)
            bar.set_postfix_str(f"{state.pushes} pushes")
            if state.phase == "done":
                log.info("t = %.1f s: %s", t, state.reason)
                simulator.AdvanceTo(min(duration, t + SETTLE_TIME))
                break
    except RuntimeError as e:
        reason = (f"simulation failed at t = {root.get_time():.2f} s after "
                  f"{len(recoveries)} recoveries: {str(e).splitlines()[0]}")
        log.error("%s; writing the run up to there", reason)
        return reason, recoveries
    finally:
        bar.close()
    return "", recoveries


def _recover(built: RearrangementDiagram, simulator: Simulator, count: int) -> float:
    """The documented fallback for a failed SAP solve: every body is put at rest where it
    is (the blocks are quasi-static: their table damping stops them within a time step
    anyway) and the simulation goes on from the last step that converged. Returns the
    simulated time it goes on from."""
    root = simulator.get_mutable_context()
    plant = built.station.plant
    context = plant.GetMyMutableContextFromRoot(root)
    plant.SetVelocities(context, np.zeros(plant.num_velocities()))
    simulator.Initialize()  # the failed step leaves the context's time unlike the simulator's
    log.warning("t = %.2f s: the contact solver failed to converge; bodies put at rest and "
                "the simulation resumed (recovery %d of at most %d)", root.get_time(), count,
                MAX_RECOVERIES)
    return root.get_time()


def _write_pushes(path: Path, state: ControllerState) -> None:
    fields = ["time", "target", "start_x", "start_y", "direction_x", "direction_y",
              "distance", "measured_cost", "predicted_cost", "objects_at_goal", "retries",
              "executed", "plan_seconds"]
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(fields)
        for r in state.records:
            writer.writerow([f"{r.time:.3f}", r.target, *(f"{v:.5f}" for v in r.start),
                             *(f"{v:.4f}" for v in r.direction), f"{r.distance:.5f}",
                             f"{r.measured_cost:.6g}", f"{r.predicted_cost:.6g}",
                             r.objects_at_goal, r.retries, int(r.executed),
                             f"{r.plan_seconds:.4f}"])


def _metrics(scenario: RearrangementScenario, built: RearrangementDiagram, root,
             state: ControllerState, final: np.ndarray, wall: float) -> dict:
    instance = built.instance
    true = instance.objective.evaluate(final)
    controller_context = built.controller.GetMyContextFromRoot(root)
    measured_poses = built.controller.measured_poses(controller_context)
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
        "stop_reason": state.reason or "simulation_duration reached",
        "simulated_time": root.get_time(),
        "wall_time": wall,
        "planning_wall_time": float(sum(r.plan_seconds for r in state.records)),
        "pose_source": {"packets": sent, "dropped": dropped},
    }
