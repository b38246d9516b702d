"""The receding-horizon executor with Box2D as the world (planning/rearrangement/noisy_world.py):
how many pushes it needs when the world is the planner's own model plus noise, to set beside
the Drake closed loop of Table 3.4 (benchmarks/closed_loop.py, ~1,100 pushes in 30 simulated
minutes on Word-IcRa).

    python benchmarks/receding_box2d.py [--problem word-icra] [--trials N]
                                        [--execution-noise MM ...] [--pushes N]

Trial k starts from the problem's trial k (as closed_loop.py does), plans with seed k and the
controller's planning instance (the out-of-bounds band 10 mm wider, as word-icra-receding.yaml
plans), measures the poses with the Drake world's pose noise (0.5 mm, 0.002 rad) and adds
Gaussian execution noise of each given size to every block a push moves. 1 CPU s of ILS per
push, rule "final". Writes benchmarks/results/receding-box2d.json (rows keyed by problem and
noise; other rows kept).
"""

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from benchmarks.thesis_numbers import TABLE_3_4
from planning.rearrangement.instance import make_instance
from planning.rearrangement.noisy_world import WorldNoise, run_receding_in_box2d
from systems.errors import ScenarioError
from systems.rearrangement.controller import planning_bounds, planning_instance
from systems.rearrangement.problem_files import load_problem
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results"
OUTPUT_NAME = "receding-box2d.json"
BAND_MARGIN = 0.01
"""m: word-icra-receding.yaml's execution.band_margin (the default)."""
POSE_NOISE, YAW_NOISE = 0.0005, 0.002
"""The simulated pose source's noise (hardware/pose_source.py defaults), m and rad."""
CHECKPOINTS = (300, 500, 700, 900, 1100)
"""Pushes after which the blocks at goal are reported."""


def run_trial(problem: str, trial: int, execution_noise: float, pushes: int,
              time_limit: float = 1.0) -> dict:
    """One run of the executor against Box2D (execution_noise in m)."""
    instance = make_instance(load_problem(problem), trial)
    planning = planning_instance(instance, planning_bounds(instance, BAND_MARGIN), 0.0, 0.0)
    start = time.perf_counter()
    trace = run_receding_in_box2d(instance, planning,
                                  WorldNoise(POSE_NOISE, YAW_NOISE, execution_noise), pushes,
                                  seed=trial, time_limit=time_limit)
    n = len(instance.initial)
    at = {str(c): int(trace.at_goal[min(c, trace.pushes)]) for c in CHECKPOINTS if c <= pushes}
    return {"trial": trial, "success": trace.success,
            "pushes": trace.pushes, "objects_at_goal": int(trace.at_goal[-1]),
            "fraction_at_goal": float(trace.at_goal[-1] / n), "final_cost": float(trace.cost[-1]),
            "at_goal_after": at, "failed_plans": trace.failed_plans,
            "wall_time": time.perf_counter() - start}


def trial(task: dict, stop=None) -> dict:
    """The sweep's trial: one task {problem, trial, execution_noise, pushes}."""
    return run_trial(task["problem"], task["trial"], task["execution_noise"], task["pushes"])


def summarize(problem: str, execution_noise: float, trials: list[dict]) -> dict:
    """One row: the trials of one problem at one execution noise."""
    solved = [t["pushes"] for t in trials if t["success"]]
    return {"problem": problem, "execution_noise": execution_noise,
            "pose_noise": POSE_NOISE, "yaw_noise": YAW_NOISE, "trials": len(trials),
            "successes": len(solved),
            "fraction_at_goal": float(np.mean([t["fraction_at_goal"] for t in trials])),
            "mean_pushes_to_solve": float(np.mean(solved)) if solved else None,
            "per_trial": trials}


def merge(rows: list[dict], output: Path) -> dict:
    """The rows of this run and the kept rows (other problem or noise) of `output`."""
    old = json.loads(output.read_text())["rows"] if output.is_file() else []
    keys = {(r["problem"], r["execution_noise"]) for r in rows}
    kept = [r for r in old if (r["problem"], r["execution_noise"]) not in keys]
    return {"rows": sorted(kept + rows, key=lambda r: (r["problem"], r["execution_noise"]))}


def print_table(rows: list[dict], pushes: int) -> None:
    """The rows, beside the thesis' hardware result for the problem."""
    print(f"{'problem':<12} {'exec noise mm':>13} {'trials':>6} {'solved':>7} "
          f"{'pushes to solve':>15} {f'at goal after {pushes}':>18} {'thesis':>12}")
    for r in rows:
        at_goal, successes = TABLE_3_4.get(r["problem"], (math.nan, 0))
        mean = r["mean_pushes_to_solve"]
        mean = "-" if mean is None else f"{mean:.0f}"
        print(f"{r['problem']:<12} {1000 * r['execution_noise']:>13.1f} {r['trials']:>6} "
              f"{r['successes']:>3} / {r['trials']:<2} {mean:>15} "
              f"{100 * r['fraction_at_goal']:>17.1f}% {at_goal:>6.2f}%, {successes}/5")


def main(argv: list[str] | None = None) -> int:
    """Runs the benchmark; writes the JSON and prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="word-icra")
    parser.add_argument("--trials", type=int, default=1)
    parser.add_argument("--first-trial", type=int, default=0)
    parser.add_argument("--execution-noise", type=float, nargs="+", default=[0.0, 1.0],
                        metavar="MM", help="execution noise levels, mm (default 0 1)")
    parser.add_argument("--pushes", type=int, default=1100,
                        help="pushes per run at most (default 1100: ~30 simulated minutes "
                             "of word-icra-receding.yaml)")
    add_sweep_arguments(parser, results_dir=RESULTS)
    args = parser.parse_args(argv)
    if args.trials < 1 or args.pushes < 1 or min(args.execution_noise) < 0:
        parser.error("--trials and --pushes must be positive, --execution-noise >= 0")
    try:
        load_problem(args.problem)
    except ScenarioError as e:
        parser.error(f"--problem: {e}")
    noises = [mm / 1000 for mm in args.execution_noise]
    tasks = [{"problem": args.problem, "trial": k, "execution_noise": e, "pushes": args.pushes}
             for e in noises for k in range(args.first_trial, args.first_trial + args.trials)]
    done = run_sweep("receding_box2d", tasks, trial, args,
                     label=lambda t: f"{t['problem']} trial {t['trial']} "
                                     f"{1000 * t['execution_noise']:.1f} mm")
    rows = [summarize(args.problem, e, [o for t, o in done.pairs if t["execution_noise"] == e])
            for e in noises if any(t["execution_noise"] == e for t, _ in done.pairs)]
    args.results_dir.mkdir(parents=True, exist_ok=True)
    out = args.results_dir / OUTPUT_NAME
    out.write_text(json.dumps(merge(rows, out), indent=1) + "\n")
    print_table(rows, args.pushes)
    print(f"\nwrote {out}")
    done.exit_if_interrupted()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
