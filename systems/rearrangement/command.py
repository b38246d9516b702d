"""`primitives rearrange PROBLEM.yaml [--method ils|egreedy] [--time-limit S] [--seed N]
[--json] [--replay]`: plans a push rearrangement (thesis chapter 3) and reports the result.

A problem named without a path is looked up in scenarios/rearrangement/ (e.g. `sorting-24`).
A bad problem file exits with code 2 and one line on stderr. `--replay` writes a PNG of the
initial and final predicted states and an animated GIF of all of them into a run folder.
"""

import argparse
import json
import math
from pathlib import Path

import numpy as np

from planning.rearrangement.instance import Instance, make_instance
from planning.rearrangement.planner import plan
from planning.rearrangement.search import Plan
from systems.errors import ScenarioError
from systems.interruption import Interrupted, Interruption
from systems.rearrangement.plots import draw_state
from systems.rearrangement.problem_files import load_problem
from systems.run_folder import check_output_dir, make_run_folder

HELP = "plan push rearrangement for a problem (thesis ch. 3)"
DESCRIPTION = ("Plan a push rearrangement (thesis ch. 3) for a problem file, or a name in "
               "scenarios/rearrangement/. Exits 0 when the plan reaches the goal, 1 when not, "
               "2 on a bad problem file or argument.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the `rearrange` subcommand's arguments to ``parser``."""
    parser.add_argument("problem", help="problem file, or a name in scenarios/rearrangement/")
    parser.add_argument("--method", choices=("ils", "egreedy"), default=None,
                        help="planner (default: the problem's)")
    parser.add_argument("--time-limit", type=float, default=None, metavar="S",
                        help="planning time limit in seconds (default: the problem's)")
    parser.add_argument("--seed", type=int, default=0, metavar="N",
                        help="seed of the planner and of the initial state's trial")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--replay", action="store_true",
                        help="write a PNG and a GIF of the predicted states into a run folder")
    parser.add_argument("--output-dir", type=Path, default=Path("runs"),
                        help="folder for the --replay run folder (default: runs)")


def summary(result: Plan) -> dict:
    """The `--json` fields: success, objects_at_goal, fraction_at_goal, actions, seconds,
    final_cost."""
    final = result.final
    return {"success": result.success, "objects_at_goal": int(np.sum(final.at_goal)),
            "fraction_at_goal": float(np.mean(final.at_goal)), "actions": len(result.steps),
            "seconds": round(result.seconds, 3), "final_cost": float(final.cost)}


def run(args: argparse.Namespace) -> int:
    """Runs `primitives rearrange`; returns the exit code (0 planned, 1 goal not reached).
    A bad argument or problem file raises ScenarioError (exit 2). A SIGINT/SIGTERM ends the
    search at its next step; the best plan so far is reported (and its replay written)."""
    if args.time_limit is not None and not (0 < args.time_limit < math.inf):
        raise ScenarioError(f"--time-limit: expected a finite positive number of seconds, "
                            f"got {args.time_limit}")
    if args.seed < 0:
        raise ScenarioError(f"--seed: expected a seed >= 0, got {args.seed}")
    problem = load_problem(args.problem)
    if args.replay:
        check_output_dir(args.output_dir)
    try:
        instance = make_instance(problem, args.seed)
    except ValueError as e:
        raise ScenarioError(f"{args.problem}: {e}") from None
    interruption = getattr(args, "interruption", None) or Interruption()
    with interruption.deferred():
        result = plan(instance, args.method, seed=args.seed, time_limit=args.time_limit,
                      should_stop=lambda: interruption.requested)
    info = summary(result)
    if interruption.requested:
        info["stop_reason"] = "interrupted"
    if args.replay:
        info["replay"] = str(write_replay(instance, result, args.output_dir))
    if args.json:
        print(json.dumps(info))
    else:
        print(f"{instance.name}: {'solved' if info['success'] else 'not solved'}, "
              f"{info['objects_at_goal']}/{instance.num_objects} objects at goal, "
              f"{info['actions']} actions, {info['seconds']:.1f} s, "
              f"final cost {info['final_cost']:.3f}")
        if "replay" in info:
            print(f"replay: {info['replay']}")
    if interruption.requested:
        raise Interrupted(interruption.signum)
    return 0 if info["success"] else 1


def write_replay(instance: Instance, result: Plan, runs_dir: Path = Path("runs"),
                 max_frames: int = 120) -> Path:
    """Writes start_end.png (initial and final predicted states), states.gif (at most
    `max_frames` of the predicted states) and plan.json into a new run folder."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import animation
    from matplotlib import pyplot as plt

    folder = make_run_folder(runs_dir, f"rearrange-{instance.name}")
    states = result.states
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for ax, state, title in zip(axes, (states[0], states[-1]), ("initial", "final"), strict=True):
        draw_state(ax, instance, state, title)
    fig.savefig(folder / "start_end.png", dpi=100)
    plt.close(fig)
    frames = np.unique(np.linspace(0, len(states) - 1, min(max_frames, len(states))).astype(int))
    fig, ax = plt.subplots(figsize=(5, 5))
    anim = animation.FuncAnimation(
        fig, lambda k: draw_state(ax, instance, states[k], f"action {k}"), frames=frames)
    anim.save(folder / "states.gif", writer=animation.PillowWriter(fps=8))
    plt.close(fig)
    (folder / "plan.json").write_text(json.dumps(plan_record(result), indent=1))
    return folder


def plan_record(result: Plan) -> dict:
    """The plan as JSON-able lists: actions (start, direction, distance, greedy, target),
    predicted states and the cost trace."""
    actions = [{"start": s.action.start.tolist(), "direction": s.action.direction.tolist(),
                "distance": s.action.distance, "greedy": s.action.greedy,
                "target": s.action.target} for s in result.steps]
    return {"summary": summary(result), "actions": actions,
            "states": result.states.tolist(), "trace": [list(t) for t in result.trace]}


