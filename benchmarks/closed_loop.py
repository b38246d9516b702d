"""Table 3.4 of the thesis: the physical problems Sorting-32 and Word-IcRa executed closed loop
(section 3.6.4), here in the Drake world of `scenarios/<name>.yaml` instead of on the ABB arm.

    python benchmarks/closed_loop.py [--problems sorting-32 word-icra ...] [--trials N]
                                     [--first-trial K]

Trial k runs the scenario with the problem's trial k (its random start: seed + k) and the
planner's seed k, for at most the scenario's 30 simulated minutes, without a replay. A trial
succeeds when every block is at its goal (true poses). Writes
benchmarks/results/closed-loop.json, replacing only the rows of the problems run. Trials are
tasks of `systems.sweep` ({problem, trial}), resumable from benchmarks/results/closed_loop.jsonl;
each is a 30-minute simulation (word-icra-receding plans for a budget of Box2D steps per
push, so a trial is reproducible and does not depend on the load; ILS replanning has a
wall-clock budget).
"""

import argparse
import json
import logging
import math
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.thesis_numbers import TABLE_3_4
from systems.paths import SCENARIOS_DIR
from systems.rearrangement.run import run_rearrangement
from systems.rearrangement.scenario import load_rearrangement_scenario
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results"
OUTPUT = RESULTS / "closed-loop.json"
PROBLEMS = ("sorting-32", "word-icra", "word-icra-ils", "word-icra-receding")
"""Scenarios of scenarios/; word-icra-ils replans with ILS where the thesis used
epsilon-greedy, word-icra-receding runs the receding-horizon ILS executor."""
# Thesis Table 3.4 (hardware, epsilon-greedy, 5 trials each): (% objects at goal, successes).
THESIS = TABLE_3_4
TRIAL_FIELDS = ("success", "objects_at_goal", "fraction_at_goal", "pushes", "top_contacts",
                "given_up_pushes", "stop_reason", "simulated_time", "wall_time",
                "planning_wall_time", "final_cost", "final_distances")


def run_trial(name: str, trial: int, root: Path, interruption=None) -> dict:
    """The metrics of trial `trial` of scenario `name`."""
    scenario = load_rearrangement_scenario(SCENARIOS_DIR / f"{name}.yaml")
    scenario.trial = trial
    scenario.execution.seed = trial
    result = run_rearrangement(scenario, root, replay=False, progress=False,
                               interruption=interruption)
    return {k: result.metrics[k] for k in TRIAL_FIELDS}


def trial(task: dict, stop=None) -> dict:
    """The sweep's trial: one task {problem, trial}, its run folder a temporary one."""
    logging.getLogger().setLevel(logging.WARNING)
    with tempfile.TemporaryDirectory() as runs:
        return run_trial(task["problem"], task["trial"], Path(runs), stop)


def summarize(name: str, trials: list[dict]) -> dict:
    """One row of the output JSON."""
    n = len(trials)
    rate = sum(t["success"] for t in trials) / n
    return {
        "problem": name, "trials": n, "successes": sum(t["success"] for t in trials),
        "success_rate": rate, "success_stderr": math.sqrt(rate * (1 - rate) / n),
        "fraction_at_goal": float(np.mean([t["fraction_at_goal"] for t in trials])),
        "mean_pushes": float(np.mean([t["pushes"] for t in trials])),
        "mean_simulated_time": float(np.mean([t["simulated_time"] for t in trials])),
        "mean_wall_time": float(np.mean([t["wall_time"] for t in trials])),
        "per_trial": trials,
    }


def merge(rows: list[dict], output: Path | None = None) -> dict:
    """The output JSON: the rows of this run, and the kept rows of other problems in
    `output` (default OUTPUT)."""
    output = OUTPUT if output is None else output
    old = json.loads(output.read_text())["rows"] if output.is_file() else []
    names = {r["problem"] for r in rows}
    kept = [r for r in old if r["problem"] not in names]
    order = {p: i for i, p in enumerate(PROBLEMS)}
    return {"rows": sorted(kept + rows, key=lambda r: order.get(r["problem"], 99))}


def thesis_row(name: str) -> str:
    """The thesis' row of scenario `name` (its ILS variants compare with Word-IcRa's)."""
    return name.removesuffix("-ils").removesuffix("-receding")


def print_table(rows: list[dict]) -> None:
    print(f"{'problem':<12} {'trials':>6} {'at goal':>8} {'successes':>10} "
          f"{'thesis at goal':>15} {'thesis':>7} {'pushes':>7} {'sim s':>7} {'wall s':>7}")
    for r in rows:
        at_goal, successes = THESIS.get(thesis_row(r["problem"]), (math.nan, 0))
        print(f"{r['problem']:<12} {r['trials']:>6} {100 * r['fraction_at_goal']:>7.2f}% "
              f"{r['successes']:>4} / {r['trials']:<3} {at_goal:>14.2f}% {successes:>3} / 5 "
              f"{r['mean_pushes']:>7.0f} {r['mean_simulated_time']:>7.0f} "
              f"{r['mean_wall_time']:>7.0f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", nargs="+", default=list(PROBLEMS), choices=PROBLEMS)
    parser.add_argument("--trials", type=int, default=1, help="trials per problem (thesis: 5)")
    parser.add_argument("--first-trial", type=int, default=0,
                        help="index of the first trial (run trials k..k+N-1, e.g. on two "
                             "machines; the summary covers the trials of this run's results)")
    add_sweep_arguments(parser, results_dir=RESULTS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    indices = range(args.first_trial, args.first_trial + args.trials)
    tasks = [{"problem": name, "trial": k} for name in args.problems for k in indices]
    done = run_sweep("closed_loop", tasks, trial, args, label=lambda task: task["problem"])
    rows = []
    for name in args.problems:
        trials = [r for t, r in done.pairs if t["problem"] == name]
        if trials:
            rows.append(summarize(name, trials))
    output = args.results_dir / OUTPUT.name
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(json.dumps(merge(rows, output), indent=1) + "\n")
    print_table(rows)
    print(f"wrote {output}")
    done.exit_if_interrupted()


if __name__ == "__main__":
    main()
