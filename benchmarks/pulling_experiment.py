"""The robotic pulling experiment of thesis section 2.6.2, in simulation.

    python benchmarks/pulling_experiment.py [--trials N] [--seed S] [--only K,...]

Each trial pulls the acrylic rectangle from a random start pose to a random goal pose (both
in the thesis' workspace of pull targets) with the planned pull of
`scenarios/default.yaml`: bounds for the 25%-in-contact class (U = 4/N), the DDP planner
over the eight holes, the ABB arm at 25 mm/s, the simulated OptiTrack. The rectangle stands
on four random 16 mm pads (28% of its area): a true pressure distribution unknown to the
planner. Only plans that stay in the workspace and whose predicted final orientation band is
at most 2 degrees wide are executed; trials without one are discarded, counted and
recorded with the planner's reason (the thesis discarded 4 of 80). Writes
benchmarks/results/pulling_experiment.json. Trials are tasks of `systems.sweep` ({trial,
seed}; each worker loads the scenario and its contact models once), resumable from
benchmarks/results/pulling_experiment.jsonl.
"""

from __future__ import annotations

import argparse
import copy
import functools
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.thesis_numbers import PULLING_EXPERIMENT
from systems.paths import SCENARIOS_DIR
from systems.pulling.diagram import planned_pull_models
from systems.pulling.run import run_scenario
from systems.pulling.scenario import PullingScenario, load_scenario, set_free_body_pose
from systems.pulling.station import build_station
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results" / "pulling_experiment.json"
SCENARIO = SCENARIOS_DIR / "default.yaml"
THESIS = PULLING_EXPERIMENT
# Body positions are drawn this far inside the workspace, so that the holes are inside too.
MARGIN = 0.045


def random_pose(rng: np.random.Generator, workspace: list[float]) -> np.ndarray:
    x0, x1, y0, y1 = workspace
    return np.array([rng.uniform(x0 + MARGIN, x1 - MARGIN), rng.uniform(y0 + MARGIN, y1 - MARGIN),
                     rng.uniform(-math.pi, math.pi)])


def run_trial(base: PullingScenario, models, trial: int, seed: int, folder: Path,
              interruption=None) -> dict:
    """One trial; returns its errors, or that it was discarded."""
    rng = np.random.default_rng([seed, trial])
    scenario = copy.deepcopy(base)
    scenario.name = f"trial_{trial}"
    workspace = scenario.task.workspace
    start, goal = random_pose(rng, workspace), random_pose(rng, workspace)
    set_free_body_pose(scenario, "rectangle", *start)
    scenario.task.goal = [goal[0], goal[1], math.degrees(goal[2])]
    scenario.support_pads[0].seed = int(rng.integers(2**31))
    scenario.pose_source.seed = int(rng.integers(2**31))
    scenario.simulation_duration = 120.0
    metrics = run_scenario(scenario, folder, replay=False, progress=False,
                           contact_models=models, interruption=interruption).metrics
    task = metrics["task"]
    row = {"trial": trial, "start": start.tolist(), "goal": goal.tolist(),
           "discarded": not task["planned"]}
    if not task["planned"]:
        row["reason"] = task.get("reason", metrics["stop_reason"])
    else:
        row.update(position_error_mm=1000 * task["goal_error"]["position_m"],
                   orientation_error_deg=task["goal_error"]["orientation_deg"],
                   hole=task["hole"], path_length=task["path_length"],
                   completed=task["completed"],
                   predicted_yaw_bounds_deg=task["predicted_yaw_bounds_deg"],
                   predicted_band_deg=task["predicted_band_deg"],
                   plans_considered=task["plans_considered"])
    return row


@functools.cache
def _setup() -> tuple[PullingScenario, object]:
    """The scenario and its planned-pull contact models, once per process."""
    scenario = load_scenario(SCENARIO)
    return scenario, planned_pull_models(scenario.task, build_station(scenario))


def trial(task: dict, stop=None) -> dict:
    """The sweep's trial: one task {trial, seed}."""
    scenario, models = _setup()
    with tempfile.TemporaryDirectory() as tmp:
        return run_trial(scenario, models, task["trial"], task["seed"], Path(tmp), stop)


def summarise(rows: list[dict], seconds: float) -> dict:
    kept = [r for r in rows if not r["discarded"]]
    out = {"trials": len(rows), "discarded": len(rows) - len(kept), "seconds": seconds}
    for key in ("position_error_mm", "orientation_error_deg"):
        values = np.array([r[key] for r in kept])
        out[key] = [float(values.mean()), float(values.std())] if len(values) else None
    out["discarded_trials"] = {r["trial"]: r.get("reason", "") for r in rows if r["discarded"]}
    out["rows"] = rows
    return out


def print_table(result: dict) -> None:
    print(f"\nPulling experiment: {result['trials']} trials, {result['discarded']} discarded "
          f"(thesis: {THESIS['trials']}, {THESIS['discarded']}), {result['seconds']:.0f} s")
    print(f"{'metric':<24}{'measured':>20}{'thesis':>20}")
    for key in ("position_error_mm", "orientation_error_deg"):
        ours = result[key]
        text = f"{ours[0]:.2f} +- {ours[1]:.2f}" if ours else "n/a"
        thesis = f"{THESIS[key][0]:.2f} +- {THESIS[key][1]:.2f}"
        print(f"{key:<24}{text:>20}{thesis:>20}")
    for number, reason in result.get("discarded_trials", {}).items():
        print(f"discarded trial {number}: {reason}")


def _trial_numbers(text: str) -> list[int]:
    """'3,42' -> [3, 42] (argparse type of --only)."""
    try:
        numbers = [int(k) for k in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers like 3,42, got '{text}'") from None
    if min(numbers) < 0 or len(set(numbers)) != len(numbers):
        raise argparse.ArgumentTypeError(f"expected distinct trial numbers >= 0, got '{text}'")
    return numbers


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=80, help="number of trials (thesis: 80)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the start and goal poses")
    parser.add_argument("--only", type=_trial_numbers, default=None, metavar="K,...",
                        help="run only these trials of the --trials (e.g. 42 to reproduce "
                             "one); a later full run reuses them")
    parser.add_argument("--output", type=Path, default=None,
                        help="the summary JSON (default: RESULTS-DIR/pulling_experiment.json)")
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    if args.only and max(args.only) >= args.trials:
        parser.error(f"--only: expected trial numbers below --trials {args.trials}, "
                     f"got {max(args.only)}")
    numbers = args.only or range(args.trials)
    tasks = [{"trial": k, "seed": args.seed} for k in numbers]
    done = run_sweep("pulling_experiment", tasks, trial, args)
    result = summarise(done.results, time.perf_counter() - started + done.skipped_seconds)
    result["interrupted"] = done.interrupted
    output = args.output or args.results_dir / RESULTS.name
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(json.dumps(result, indent=2) + "\n")
    print_table(result)
    done.exit_if_interrupted()
    return result


if __name__ == "__main__":
    main()
