"""What a run asks every device of a station, without naming any device type: a system
with `stop_reason(context) -> str` may end the run (a real driver that lost its robot),
and one with `status(context) -> dict` adds its record to metrics.json (`devices`)."""

from __future__ import annotations

from pydrake.systems.framework import Context, Diagram


def _devices(diagram: Diagram, method: str) -> list:
    return [s for s in diagram.GetSystems() if callable(getattr(s, method, None))]


def device_stop_reason(diagram: Diagram, root: Context) -> str:
    """The first device's reason to stop the run, '' if none has one."""
    for system in _devices(diagram, "stop_reason"):
        reason = system.stop_reason(system.GetMyContextFromRoot(root))
        if reason:
            return reason
    return ""


def device_status(diagram: Diagram, root: Context) -> dict:
    """System name -> its `status(context)` record."""
    return {s.get_name(): s.status(s.GetMyContextFromRoot(root))
            for s in _devices(diagram, "status")}


def close_devices(diagram: Diagram) -> None:
    """Lets every device with `close()` release what it holds (processes, sockets)."""
    for system in _devices(diagram, "close"):
        system.close()
