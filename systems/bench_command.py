"""`primitives bench NAME [ARGS...]`: run a benchmark script of `benchmarks/`."""

from __future__ import annotations

import argparse
import runpy
import sys

from systems.paths import BENCHMARKS_DIR

HELP = "run a benchmark of benchmarks/ (prints a table, writes benchmarks/results/)"
DESCRIPTION = ("Run benchmarks/NAME.py with the arguments that follow it (the benchmarks take "
               "--executor local|ray, --workers N, --address ADDR, --fresh and --results-dir; "
               "see systems/sweep.py).")
NOT_BENCHMARKS = {"thesis_numbers"}
"""Modules of benchmarks/ that are not benchmarks."""


def benchmark_names() -> list[str]:
    """The benchmarks: the scripts of benchmarks/."""
    return sorted(p.stem for p in BENCHMARKS_DIR.glob("*.py")
                  if not p.stem.startswith("_") and p.stem not in NOT_BENCHMARKS)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the `bench` subcommand's arguments to ``parser``."""
    parser.add_argument("name", choices=benchmark_names(),
                        help="the benchmark")
    parser.add_argument("args", nargs=argparse.REMAINDER,
                        help="its arguments (see NAME --help)")


def run(args: argparse.Namespace) -> int:
    """Runs the benchmark in this process; its exit code."""
    script = BENCHMARKS_DIR / f"{args.name}.py"
    saved = sys.argv
    sys.argv = [str(script), *args.args]
    try:
        runpy.run_path(str(script), run_name="__main__")
    except SystemExit as e:  # argparse's --help and errors, the script's own exit code
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        sys.argv = saved
    return 0
