"""The error type of bad scenario input."""


class ScenarioError(ValueError):
    """A scenario is malformed or inconsistent; the message is one line naming the file
    (when known) and the field."""
