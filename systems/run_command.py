"""`primitives run [SCENARIO]`: simulate a scenario and write its run folder.

The kind of scenario is told by its fields: one with `primitive_task:` (or whose base has
one) is a primitives scenario (`systems.primitives`), one with `plan2d:` a 2D plan executed in
Drake (`systems.primitives.execute2d`), a 2D problem file (`kind:`) the same with the shipped
run settings for it, one with `problem:` a closed-loop
rearrangement scenario (`systems.rearrangement`), any other a pulling scenario
(`systems.pulling`). Each kind is loaded and checked before anything is built.
"""

from __future__ import annotations

import argparse
import importlib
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
                  "fraction_at_goal", "pushes", "top_contacts", "final_error_from_plan",
                  "final_error_from_goal", "drake_goal_met", "stop_reason")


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


KINDS = (
    # (marker field, loader "module:function", runner "module:function"); the first kind
    # whose marker the file (or its base chain) sets wins; None marks the default kind.
    ("primitive_task", "systems.primitives.scenario:load_primitives_scenario",
     "systems.primitives.run:run_primitives"),
    ("plan2d", "systems.primitives.scenario2d:load_execute2d_scenario",
     "systems.primitives.execute2d:run_execute2d"),
    ("kind", "systems.primitives.scenario2d:load_problem_run",  # a 2D problem file itself
     "systems.primitives.execute2d:run_execute2d"),
    ("problem", "systems.rearrangement.scenario:load_rearrangement_scenario",
     "systems.rearrangement.run:run_rearrangement"),
    (None, "systems.pulling.scenario:load_scenario", "systems.pulling.run:run_scenario"),
)
"""The kinds of scenario `primitives run` knows."""


def _function(name: str):
    module, _, function = name.partition(":")
    return getattr(importlib.import_module(module), function)  # Drake loads only when needed


def load(path: Path):
    """(scenario, run function) for the scenario file `path`, checked."""
    for marker, loader, runner in KINDS:
        if marker is None or has_field(path, marker):
            return _function(loader)(path), _function(runner)
    raise AssertionError("KINDS has no default kind")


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
