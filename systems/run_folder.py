"""Run folders (runs/<time>-<name>/), their log file, and a Meshcat for replays."""

from __future__ import annotations

import contextlib
import json
import logging
from collections.abc import Callable, Iterator
from datetime import datetime
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatParams


def make_run_folder(root: Path | str, name: str) -> Path:
    """A new folder `root/<time>-<name>`, never one that exists."""
    root = Path(root)
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    folder, suffix = root / f"{stamp}-{name}", 1
    while folder.exists():
        suffix += 1
        folder = root / f"{stamp}-{name}-{suffix}"
    folder.mkdir(parents=True)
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
    exception the log says so and what was written stays."""
    log = logging.getLogger(__name__)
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
