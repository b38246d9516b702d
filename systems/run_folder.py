"""Run folders, shared by every capability: the folder (`runs/<time>-<name>/`), its log,
a localhost Meshcat and its replay, the simulate-and-record loop (progress bar, recovery
from a failed step, interruption) and the run's result.

A capability's `run_*` function builds its Diagram first (so that a bad value stops the run
before a folder exists), then `make_run_folder`, then `record_run` around its own
simulation, which calls `simulate` and writes its files and metrics.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import json
import logging
import os
import re
import signal
from collections.abc import Callable, Iterator
from datetime import datetime
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus
from tqdm import tqdm

from systems.errors import ScenarioError
from systems.interruption import Interruption

log = logging.getLogger(__name__)

INTERRUPTED = "interrupted"


@dc.dataclass
class RunResult:
    """Where a run wrote its files, and its metrics; `signum` is the signal that
    interrupted it (0: none)."""

    folder: Path
    metrics: dict
    signum: int = 0


def safe_name(name: str) -> str:
    """A run-folder name that stays inside its output directory: path separators, `..` and
    other characters outside [A-Za-z0-9._-] become `_`."""
    parts = [part for part in re.split(r"[/\\]+", name) if part not in ("", ".", "..")]
    cleaned = re.sub(r"[^A-Za-z0-9._-]", "_", "-".join(parts)).strip(".") or "run"
    return cleaned[:80]


def check_output_dir(root: Path | str) -> Path:
    """Creates the output directory `root` if needed; one that cannot be created or written
    is a ScenarioError (checked before any work starts)."""
    root = Path(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ScenarioError(f"--output-dir: cannot create '{root}' "
                            f"({e.strerror or type(e).__name__})") from None
    if not root.is_dir():
        raise ScenarioError(f"--output-dir: '{root}' is not a folder")
    if not os.access(root, os.W_OK | os.X_OK):
        raise ScenarioError(f"--output-dir: cannot write in '{root}'")
    return root


def make_run_folder(root: Path | str, name: str) -> Path:
    """A new folder `root/<time>-<name>`, never one that exists. An output directory that
    cannot be created is a ScenarioError."""
    root = check_output_dir(root)
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    name = safe_name(name)
    folder, suffix = root / f"{stamp}-{name}", 1
    while folder.exists():
        suffix += 1
        folder = root / f"{stamp}-{name}-{suffix}"
    try:
        folder.mkdir()
    except OSError as e:
        raise ScenarioError(f"--output-dir: cannot write in '{root}' ({e.strerror})") from None
    return folder


@contextlib.contextmanager
def run_log(folder: Path) -> Iterator[None]:
    """Copies INFO and above of every logger into `folder/run.log` while the block runs."""
    handler = logging.FileHandler(folder / "run.log")
    handler.setLevel(logging.INFO)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root_level = root.level
    root.setLevel(min(root_level, logging.INFO))  # NOTSET (0) already passes everything.
    root.addHandler(handler)
    try:
        yield
    finally:
        root.removeHandler(handler)
        root.setLevel(root_level)
        handler.close()


def record_run(folder: Path, scenario_yaml: str, simulate: Callable[[], dict]) -> dict:
    """Writes `folder/scenario.yaml`, runs `simulate` (which writes the rest and returns the
    metrics) and writes `folder/metrics.json`, all logged to `folder/run.log`; on an
    exception the log gets its traceback and what was written stays."""
    with run_log(folder):
        try:
            (folder / "scenario.yaml").write_text(scenario_yaml)
            metrics = simulate()
            (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
            log.info("wrote %s", folder)
        except Exception:
            log.exception("the run failed; what it wrote so far stays in %s", folder)
            raise
    return metrics


def local_meshcat(camera: tuple[float, float, float], target: tuple[float, float, float]
                  ) -> Meshcat:
    """A Meshcat server that listens on localhost only (Drake's default listens on every
    interface), its camera at `camera` looking at `target` (world frame, metres)."""
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    meshcat.SetCameraPose(np.array(camera), np.array(target))
    return meshcat


def write_replay(meshcat: Meshcat, folder: Path, recording: bool = True) -> Path:
    """Publishes Meshcat's recording (if `recording`) and writes `folder/replay.html`, a
    self-contained page that plays offline."""
    if recording:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    path = folder / "replay.html"
    path.write_text(meshcat.StaticHtml())
    return path


@dc.dataclass
class Advanced:
    """How `simulate` ended: `stop_reason` is empty when it reached its duration;
    `recoveries` are the simulated times of failed steps it went on from."""

    stop_reason: str = ""
    signum: int = 0
    recoveries: list[float] = dc.field(default_factory=list)


def simulate(
    simulator: Simulator, duration: float, chunk: float, *,
    interruption: Interruption | None = None, progress: bool = True,
    on_chunk: Callable[[float], str] | None = None,
    recover: Callable[[RuntimeError, int], bool] | None = None,
    postfix: Callable[[], str] | None = None, unit: str = "simulated s",
) -> Advanced:
    """Advances `simulator` to `duration` in chunks of `chunk` simulated seconds, with a
    progress bar. After each chunk `on_chunk(t)` may return a reason to stop. A failed
    step (RuntimeError) is passed to `recover(error, count)`, which returns whether the
    simulation goes on; otherwise the run stops there with the error as its reason. A SIGINT
    or SIGTERM stops it at the next step (`stop_reason` "interrupted")."""
    interruption = interruption or Interruption()
    simulator.set_monitor(lambda context: EventStatus.ReachedTermination(None, INTERRUPTED)
                          if interruption.requested else EventStatus.Succeeded())
    root = simulator.get_context()
    out = Advanced()
    bar = tqdm(total=duration, disable=not progress, leave=False,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} " + unit + " {postfix}")
    t = root.get_time()
    try:
        with interruption.deferred():
            while t < duration - 1e-9 and not out.stop_reason:
                t = min(duration, t + chunk)
                try:
                    simulator.AdvanceTo(t)
                except RuntimeError as e:
                    if recover is not None and recover(e, len(out.recoveries) + 1):
                        out.recoveries.append(root.get_time())
                        continue
                    out.stop_reason = (f"simulation failed at t = {root.get_time():.2f} s "
                                       f"after {len(out.recoveries)} recoveries: "
                                       f"{str(e).splitlines()[0]}")
                    log.error("%s; writing the run up to there", out.stop_reason)
                    break
                if interruption.requested:
                    out.stop_reason, out.signum = INTERRUPTED, interruption.signum
                    log.warning("t = %.2f s: interrupted by %s; writing the run up to here",
                                root.get_time(), signal.Signals(out.signum).name)
                    break
                bar.update(t - bar.n)
                if postfix is not None:
                    bar.set_postfix_str(postfix())
                out.stop_reason = on_chunk(t) if on_chunk is not None else ""
    finally:
        bar.close()
        simulator.clear_monitor()
    return out
