"""Tables 3.2 and 3.3 of the thesis: ILS and epsilon-greedy rollouts on the five simulated
rearrangement problems (section 3.6.2).

    python benchmarks/rearrangement.py [--method ils|egreedy] [--problems NAME ...] [--trials N]

Each trial plans from a fresh random start (the problem's seed + the trial index; the planner's
seed is the trial index) within the problem's time limit (20, 20, 20, 30, 600 s). "character"
cycles through the letters A-Z (trial k plans letter k mod 26); any problem file's name may be
given as well. A trial succeeds when every object is at its goal. Writes
benchmarks/results/rearrangement-<method>.json, replacing only the rows of the problems run
(the other problems' rows are kept); single process (two gave no gain here).
"""

import argparse
import json
import math
import string
import time
from pathlib import Path

import numpy as np

from benchmarks.thesis_numbers import TABLES_3_2_3_3
from planning.rearrangement.instance import make_instance
from planning.rearrangement.planner import plan
from systems.rearrangement.problem_files import load_problem
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results"
PROBLEMS = ("singulate", "separate", "character", "sorting-24", "sorting-100")
DEFAULT_TRIALS = {"singulate": 5, "separate": 5, "character": 5, "sorting-24": 5,
                  "sorting-100": 1}
"""Small enough for ~20 minutes per method; the thesis ran 100, 100, 100, 100 and 10."""
# Thesis Tables 3.2 (ILS) and 3.3 (epsilon-greedy): (% objects at goal, success %, +- %).
THESIS = TABLES_3_2_3_3


def trial_problem(name: str, trial: int) -> str:
    """The problem file a trial of benchmark row `name` plans."""
    if name == "character":
        return f"character-{string.ascii_lowercase[trial % 26]}"
    return name


def run_trial(name: str, method: str, trial: int) -> tuple[bool, float, float, float]:
    """(success, fraction at goal, seconds, time limit) of one trial."""
    problem = load_problem(trial_problem(name, trial))
    instance = make_instance(problem, trial)
    result = plan(instance, method, seed=trial)
    return (result.success, float(np.mean(result.final.at_goal)), result.seconds,
            problem.planner.time_limit)


def trial(task: dict, stop=None) -> tuple[bool, float, float, float]:
    """The sweep's trial function: one task {problem, method, trial}."""
    return run_trial(task["problem"], task["method"], task["trial"])


def summarize(name: str, outcomes: list[tuple[bool, float, float, float]]) -> dict:
    """One row of the output JSON."""
    n = len(outcomes)
    p = sum(o[0] for o in outcomes) / n
    return {"problem": name, "trials": n, "success_rate": p,
            "success_stderr": math.sqrt(p * (1 - p) / n),
            "fraction_at_goal": float(np.mean([o[1] for o in outcomes])),
            "time_limit": outcomes[0][3],
            "mean_seconds": float(np.mean([o[2] for o in outcomes]))}


def read_rows(path: Path) -> list[dict]:
    """The rows of an earlier results file; none if it is missing or unreadable."""
    try:
        rows = json.loads(path.read_text())["rows"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    return [r for r in rows if isinstance(r, dict) and "problem" in r]


def merge_rows(old: list[dict], new: list[dict]) -> list[dict]:
    """`old` with the rows of the problems in `new` replaced (a run of some problems keeps the
    other problems' rows), in the order of PROBLEMS, then any other problems as they came."""
    merged = {r["problem"]: r for r in old}
    merged.update({r["problem"]: r for r in new})
    order = [p for p in PROBLEMS if p in merged] + [p for p in merged if p not in PROBLEMS]
    return [merged[p] for p in order]


def print_table(method: str, rows: list[dict]) -> None:
    """The measured rows beside the thesis' table."""
    table = "3.2" if method == "ils" else "3.3"
    print(f"\n{method}: measured vs thesis Table {table}")
    print(f"{'problem':<13} {'trials':>6} {'at goal':>8} {'success':>14} {'mean s':>7}   "
          f"{'thesis at goal':>14} {'thesis success':>15}")
    for r in rows:
        ref = THESIS[method].get(r["problem"])
        ours = f"{100 * r['success_rate']:.0f}% +- {100 * r['success_stderr']:.0f}%"
        theirs = ("-", "-") if ref is None else (f"{ref[0]:g}%", f"{ref[1]}% +- {ref[2]}%")
        print(f"{r['problem']:<13} {r['trials']:>6} {100 * r['fraction_at_goal']:>7.2f}% "
              f"{ours:>14} {r['mean_seconds']:>7.1f}   {theirs[0]:>14} {theirs[1]:>15}")


def main(argv: list[str] | None = None) -> int:
    """Runs the benchmark; writes the JSON and prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", choices=("ils", "egreedy"), default="ils")
    parser.add_argument("--problems", nargs="+", default=list(PROBLEMS), metavar="NAME")
    parser.add_argument("--trials", type=int, default=None,
                        help=f"trials per problem (default: {DEFAULT_TRIALS})")
    add_sweep_arguments(parser, results_dir=RESULTS)
    args = parser.parse_args(argv)
    counts = {p: args.trials or DEFAULT_TRIALS.get(p, 5) for p in args.problems}
    outcomes: dict[str, list] = {p: [] for p in args.problems}
    start = time.perf_counter()
    tasks = [{"problem": name, "method": args.method, "trial": k}
             for name in args.problems for k in range(counts[name])]
    done = run_sweep("rearrangement", tasks, trial, args,
                     label=lambda task: trial_problem(task["problem"], task["trial"]))
    for task, outcome in done.pairs:
        outcomes[task["problem"]].append(outcome)
    rows = [summarize(p, outcomes[p]) for p in args.problems if outcomes[p]]
    args.results_dir.mkdir(parents=True, exist_ok=True)
    out = args.results_dir / f"rearrangement-{args.method}.json"
    out.write_text(json.dumps({"rows": merge_rows(read_rows(out), rows)}, indent=2) + "\n")
    print_table(args.method, rows)
    print(f"\nwrote {out} ({time.perf_counter() - start:.0f} s)")
    done.exit_if_interrupted()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
