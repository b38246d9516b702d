"""`primitives run [SCENARIO]`: simulate a scenario and write its run folder.

The kind of scenario is told by its fields: one with `primitive_task:` (or whose base has
one) is a primitives scenario (`systems.primitives`), one with `problem:` a closed-loop
rearrangement scenario (`systems.rearrangement`), any other a pulling scenario
(`systems.pulling`). Each kind is loaded and checked before anything is built.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from systems.errors import ScenarioError
from systems.interruption import Interrupted
from systems.paths import DEFAULT_SCENARIO, SCENARIOS_DIR
from systems.run_folder import check_output_dir
from systems.scenario_files import find_file, has_field

HELP = "simulate a scenario and write its run folder"
DESCRIPTION = ("Simulate a scenario (a YAML file; see scenarios/ and the README) and write "
               "runs/<time>-<name>/ with scenario.yaml, metrics.json, replay.html and run.log. "
               "Exits with 2 and a one-line message when the scenario is malformed, with 130 "
               "or 143 after writing the run so far when interrupted (SIGINT, SIGTERM).")
SUMMARY_FIELDS = ("simulated_time", "wall_time", "task", "success", "objects_at_goal",
                  "travel_xy", "peak_tilt_deg", "final_tilt_deg", "solves",
                  "fraction_at_goal", "pushes", "top_contacts", "stop_reason")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the `run` subcommand's arguments to ``parser``."""
    parser.add_argument(
        "scenario", nargs="?", default=str(DEFAULT_SCENARIO),
        help="scenario file, or the name of one in scenarios/ (default: scenarios/default.yaml)")
    parser.add_argument("--output-dir", default="runs", type=Path,
                        help="folder under which the run folder is made (default: runs)")
    parser.add_argument("--duration", type=float, default=None,
                        help="override the scenario's simulation_duration (simulated seconds)")
    parser.add_argument("--no-replay", action="store_true",
                        help="do not start Meshcat nor write replay.html (faster)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def load(path: Path):
    """(scenario, run function) for the scenario file `path`, checked."""
    # Drake systems load only when needed.
    if has_field(path, "primitive_task"):
        from systems.primitives.run import run_primitives
        from systems.primitives.scenario import load_primitives_scenario

        return load_primitives_scenario(path), run_primitives
    if has_field(path, "problem"):
        from systems.rearrangement.run import run_rearrangement
        from systems.rearrangement.scenario import load_rearrangement_scenario

        return load_rearrangement_scenario(path), run_rearrangement
    from systems.pulling.run import run_scenario
    from systems.pulling.scenario import load_scenario

    return load_scenario(path), run_scenario


def run(args: argparse.Namespace) -> int:
    """Runs `primitives run`; 0 when the run is written (130/143 raised as Interrupted)."""
    path = find_file(args.scenario, SCENARIOS_DIR, "scenario file")
    scenario, run_scenario = load(path)
    check_output_dir(args.output_dir)
    if args.duration is not None:
        if not 0 < args.duration < math.inf:
            raise ScenarioError(f"--duration: expected a finite positive number of simulated "
                                f"seconds, got {args.duration}")
        scenario.simulation_duration = args.duration
    try:
        result = run_scenario(scenario, args.output_dir, replay=not args.no_replay,
                              progress=not args.quiet,
                              interruption=getattr(args, "interruption", None))
    except ScenarioError as e:
        message = str(e)
        raise ScenarioError(message if message.startswith(str(path)) else f"{path}: {message}"
                            ) from None
    summary = {k: result.metrics[k] for k in SUMMARY_FIELDS if k in result.metrics}
    print(json.dumps({"run_folder": str(result.folder), **summary}, indent=2))
    if result.signum:
        raise Interrupted(result.signum)
    return 0
