"""SIGINT and SIGTERM as a request to stop, not a traceback.

While a run simulates, a signal only sets a flag: the simulator's monitor ends the
simulation at its next step and the run writes everything it would write at its end. Outside
that (building a Diagram, planning before the first step), a signal raises `Interrupted`,
which the command turns into one line and exit code 130 (SIGINT) or 143 (SIGTERM).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):  # noqa: N818 - a KeyboardInterrupt, not an error
    """A SIGINT or SIGTERM arrived where the work cannot stop cleanly at a step."""

    def __init__(self, signum: int):
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum


class Interruption:
    """Catches SIGINT and SIGTERM while installed (`with Interruption() as stop:`);
    `signum` is the first signal received (0: none)."""

    def __init__(self) -> None:
        self.signum = 0
        self._deferred = 0
        self._saved: dict[int, object] = {}

    def __enter__(self) -> Interruption:
        if threading.current_thread() is threading.main_thread():
            for s in SIGNALS:
                self._saved[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self._saved.items():
            signal.signal(s, handler)
        self._saved.clear()

    def _handle(self, signum: int, frame) -> None:
        self.signum = self.signum or signum
        if not self._deferred:
            raise Interrupted(signum)

    @property
    def requested(self) -> bool:
        """Whether a signal has arrived."""
        return self.signum != 0

    @contextlib.contextmanager
    def deferred(self) -> Iterator[None]:
        """Within this block a signal only sets `signum` (the work polls `requested`); a
        signal that arrived before the block raises at its start."""
        if self.signum:
            raise Interrupted(self.signum)
        self._deferred += 1
        try:
            yield
        finally:
            self._deferred -= 1


def exit_code(signum: int) -> int:
    """128 + the signal's number, as a shell reports a process ended by it."""
    return 128 + int(signum)
