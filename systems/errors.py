"""Errors a user can cause, and the exit codes of the `primitives` command."""

# Bad input: a scenario, problem or scene file, or a command-line value (one line on stderr).
EXIT_BAD_INPUT = 2
# A genuine internal error (one line on stderr; the traceback goes to the run's log).
EXIT_INTERNAL_ERROR = 1
# Interrupted by SIGINT / SIGTERM: 128 + the signal's number, as a shell reports it.
EXIT_SIGINT = 130
EXIT_SIGTERM = 143


class ScenarioError(ValueError):
    """A scenario, problem or scene file (or a command-line value) is malformed or
    inconsistent; the message is one line naming the file (when known), the line, the field
    and what was expected."""
