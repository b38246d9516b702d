"""The `primitives` command: runs scenarios (and, as the project grows, benchmarks).

Everything it does is one import away: `systems.scenario.load_scenario` and
`systems.run.run_scenario`.
"""

from __future__ import annotations

import argparse
import json
import logging
import runpy
import sys
from pathlib import Path

from systems import modes_cli
from systems.scenario import (
    DEFAULT_SCENARIO,
    SCENARIOS_DIR,
    ScenarioError,
    has_field,
    load_scenario,
)

EXIT_BAD_INPUT = 2
BENCHMARKS_DIR = Path(__file__).resolve().parent.parent / "benchmarks"

log = logging.getLogger("primitives")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="primitives",
        description="Robotic manipulation primitives (thesis implementation on Drake).",
    )
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="log debug messages to the console"
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = commands.add_parser(
        "run",
        help="simulate a scenario and write its run folder",
        description=(
            "Simulate a scenario (a YAML file; see scenarios/ and the README) and write "
            "runs/<time>-<name>/ with scenario.yaml, metrics.json, replay.html and run.log. "
            "Exits with 2 and a one-line message when the scenario is malformed."
        ),
    )
    run.add_argument(
        "scenario",
        nargs="?",
        default=str(DEFAULT_SCENARIO),
        help="scenario file, or the name of one in scenarios/ (default: scenarios/default.yaml)",
    )
    run.add_argument(
        "--output-dir", default="runs", type=Path,
        help="folder under which the run folder is made (default: runs)",
    )
    run.add_argument(
        "--duration", type=float, default=None,
        help="override the scenario's simulation_duration (simulated seconds)",
    )
    run.add_argument(
        "--no-replay", action="store_true",
        help="do not start Meshcat nor write replay.html (faster)",
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    modes = commands.add_parser(
        "modes",
        help="enumerate the contact modes of a scene (thesis ch. 4)",
        description=(
            "Enumerate the cs-modes and ss-modes of a contact scene file (see "
            "scenarios/contact_modes/). Exits with 2 and a one-line message on a bad scene."
        ),
    )
    modes_cli.add_arguments(modes)
    commands.add_parser(
        "rearrange",
        help="plan push rearrangement for a problem (thesis ch. 3); see rearrange --help",
        add_help=False,
    )
    bench = commands.add_parser(
        "bench",
        help="run a benchmark of benchmarks/ (prints a table, writes benchmarks/results/)",
        description="Run benchmarks/NAME.py with the arguments that follow it.",
    )
    bench.add_argument("name", choices=sorted(p.stem for p in BENCHMARKS_DIR.glob("*.py")),
                       help="the benchmark")
    bench.add_argument("args", nargs=argparse.REMAINDER, help="its arguments (see NAME --help)")
    return parser


def resolve_scenario_path(name: str) -> Path:
    """A path as given, else `scenarios/<name>` or `scenarios/<name>.yaml`."""
    for candidate in (Path(name), SCENARIOS_DIR / name, SCENARIOS_DIR / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    raise ScenarioError(f"{name}: no such scenario file (nor in {SCENARIOS_DIR})")


def _run(args: argparse.Namespace) -> int:
    # Drake systems load only when needed.
    from systems.rearrangement_run import run_rearrangement
    from systems.rearrangement_scenario import load_rearrangement_scenario
    from systems.run import run_scenario

    path = resolve_scenario_path(args.scenario)
    rearrangement = has_field(path, "problem")
    scenario = (load_rearrangement_scenario if rearrangement else load_scenario)(path)
    if args.duration is not None:
        if args.duration <= 0:
            raise ScenarioError(f"--duration: expected a positive number, got {args.duration}")
        scenario.simulation_duration = args.duration
    run = run_rearrangement if rearrangement else run_scenario
    try:
        result = run(scenario, args.output_dir, replay=not args.no_replay,
                     progress=not args.quiet)
    except ScenarioError as e:
        raise ScenarioError(f"{path}: {e}") from None
    print(json.dumps({"run_folder": str(result.folder), **_summary(result.metrics)}, indent=2))
    return 0


SUMMARY_FIELDS = ("simulated_time", "wall_time", "task", "success", "objects_at_goal",
                  "fraction_at_goal", "pushes", "top_contacts", "stop_reason")


def _summary(metrics: dict) -> dict:
    return {k: metrics[k] for k in SUMMARY_FIELDS if k in metrics}


def _bench(args: argparse.Namespace) -> int:
    script = BENCHMARKS_DIR / f"{args.name}.py"
    saved = sys.argv
    sys.argv = [str(script), *args.args]
    try:
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as e:  # argparse's --help and errors
        return int(e.code or 0)
    finally:
        sys.argv = saved
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["rearrange"]:  # its own parser: primitives rearrange --help
        from systems import rearrange_cli

        return rearrange_cli.main(argv[1:])
    args = _parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "bench":
            return _bench(args)
        if args.command == "modes":
            return modes_cli.run(args)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
