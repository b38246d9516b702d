"""Errors of real devices that a user can fix (a robot that does not answer, a port in use):
the `primitives` command reports them like bad input, one line and exit code 2."""


class DeviceError(ValueError):
    """A device cannot start; the message is one line saying what was waited for where."""
