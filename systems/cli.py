"""The `primitives` command. Each subcommand is one module with `HELP`, `DESCRIPTION`,
`add_arguments(parser)` and `run(args) -> exit code`, registered in `COMMANDS`.

Exit codes: 0 done; 1 a plan that did not reach its goal, or an internal error (one line;
the traceback in the run's `run.log`, or on the console with `--verbose`); 2 bad input (one
line naming the file, the line, the field and what was expected); 130 / 143 interrupted by
SIGINT / SIGTERM (what was done so far is written).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from hardware.device_errors import DeviceError
from systems.errors import EXIT_BAD_INPUT, EXIT_INTERNAL_ERROR, ScenarioError
from systems.interruption import Interrupted, Interruption, exit_code

COMMANDS = {
    "run": "systems.run_command",
    "modes": "systems.contact_modes.command",
    "amp": "systems.primitives.command",
    "plan2d": "systems.primitives.plan2d_command",
    "rearrange": "systems.rearrangement.command",
    "bench": "systems.bench_command",
    "emulate": "systems.pulling.emulate_command",
    "report": "systems.report",
}
"""Subcommand name -> its module."""

log = logging.getLogger("primitives")


def _global_options(suppress: bool) -> argparse.ArgumentParser:
    """The options that work anywhere on the line (before or after the subcommand)."""
    parser = argparse.ArgumentParser(add_help=False)
    default = argparse.SUPPRESS if suppress else False
    parser.add_argument("-v", "--verbose", action="store_true", default=default,
                        help="log debug messages (and tracebacks) to the console")
    return parser


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one `error:` line and exit code 2."""

    def error(self, message: str):
        raise ScenarioError(f"{self.prog}: {message}")


def parser() -> argparse.ArgumentParser:
    """The `primitives` argument parser, with every subcommand of `COMMANDS`."""
    top = _Parser(prog="primitives", parents=[_global_options(False)],
                  description="Robotic manipulation primitives (thesis implementation on Drake).")
    commands = top.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                  parser_class=_Parser)
    for name, module_name in COMMANDS.items():
        module = importlib.import_module(module_name)
        sub = commands.add_parser(name, help=module.HELP, description=module.DESCRIPTION,
                                  parents=[_global_options(True)])
        module.add_arguments(sub)
        sub.set_defaults(module=module)
    return top


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = parser().parse_args(argv)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        with Interruption() as interruption:
            args.interruption = interruption
            return args.module.run(args)
    except (ScenarioError, DeviceError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Interrupted as e:
        print(f"primitives {args.command}: {e}", file=sys.stderr)
        return exit_code(e.signum)
    except Exception as e:  # noqa: BLE001 - one line, never a traceback (it is in run.log)
        log.debug("internal error", exc_info=True)
        first = str(e).splitlines()[0] if str(e) else ""
        print(f"internal error: {type(e).__name__}: {first}", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
