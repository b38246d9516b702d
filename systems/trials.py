"""Independent trials with a progress bar that keep what they finished when interrupted:
what the benchmarks run. A SIGINT or SIGTERM ends the sweep after (or inside) the trial in
flight; the results of the finished trials are returned for the benchmark to write, and
`exit_if_interrupted` then exits with 130 / 143."""

from __future__ import annotations

import dataclasses as dc
import logging
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Generic, TypeVar

from tqdm import tqdm

from systems.interruption import Interrupted, Interruption, exit_code

T = TypeVar("T")
R = TypeVar("R")
log = logging.getLogger(__name__)


@dc.dataclass
class Trials(Generic[R]):
    """The results of the trials that finished, in order, and the interrupting signal."""

    results: list[R]
    signum: int = 0

    @property
    def interrupted(self) -> bool:
        return self.signum != 0

    def exit_if_interrupted(self) -> None:
        """Exits with 130 (SIGINT) or 143 (SIGTERM) after an interruption."""
        if self.signum:
            print(f"interrupted by {signal.Signals(self.signum).name} after "
                  f"{len(self.results)} trials; their results are written", file=sys.stderr)
            sys.exit(exit_code(self.signum))


def run_trials(tasks: Sequence[T], trial: Callable[[T, Interruption], R], *, desc: str = "",
               unit: str = "trial", label: Callable[[T], str] | None = None) -> Trials[R]:
    """`trial(task, interruption)` for each task, with a progress bar. A trial that
    simulates passes `interruption` on (its simulation then ends at its next step); a trial
    that was interrupted is not counted as finished."""
    done: list[R] = []
    with Interruption() as interruption, tqdm(total=len(tasks), desc=desc, unit=unit) as bar:
        for task in tasks:
            if label is not None:
                bar.set_description(label(task))
            try:
                result = trial(task, interruption)
            except Interrupted:
                break
            if interruption.requested:
                break
            done.append(result)
            bar.update()
    if interruption.requested:
        log.warning("interrupted: %d of %d trials finished", len(done), len(tasks))
    return Trials(done, interruption.signum)
