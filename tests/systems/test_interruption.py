"""SIGINT / SIGTERM: a run stops at its next step and writes what a finished run writes for
the time simulated so far; the command exits 130 / 143 with one line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from systems.paths import REPO, SCENARIOS_DIR


def start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen([sys.executable, "-m", "systems.cli", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def catches_sigterm(proc: subprocess.Popen) -> bool:
    """Whether the process has installed its handlers (systems.interruption installs SIGINT's
    and SIGTERM's together; Python itself catches only SIGINT): SigCgt of /proc/<pid>/status."""
    try:
        status = Path(f"/proc/{proc.pid}/status").read_text()
    except OSError:
        return False
    caught = next(line for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(int(caught.split()[1], 16) >> (signal.SIGTERM - 1) & 1)


def wait_for(predicate, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail("timed out waiting")
        time.sleep(0.1)


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_run_interrupted_while_simulating_writes_the_run(tmp_path, signum, code):
    out = tmp_path / "runs"
    proc = start(["run", str(SCENARIOS_DIR / "straight_pull.yaml"), "--output-dir", str(out),
                  "--duration", "60", "--quiet"], tmp_path)
    try:
        # The run folder is made once the Diagram is built, just before simulating.
        wait_for(lambda: out.is_dir() and any(out.iterdir()), 120)
        time.sleep(3.0)  # a few simulated seconds
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    lines = [line for line in stderr.splitlines() if line.startswith("primitives")]
    assert len(lines) == 1 and signal.Signals(signum).name in lines[0]
    (folder,) = out.iterdir()
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["stop_reason"] == "interrupted"
    assert 0 < metrics["simulated_time"] < 60
    trajectory = (folder / "trajectory.csv").read_text().splitlines()
    assert len(trajectory) > 2
    last_t = float(trajectory[-1].split(",")[0])
    assert last_t == pytest.approx(metrics["simulated_time"], abs=0.06)
    assert (folder / "replay.html").stat().st_size > 100_000
    assert "interrupted" in (folder / "run.log").read_text()
    assert json.loads(stdout)["stop_reason"] == "interrupted"


def test_rearrange_interrupted_while_planning_reports_its_best_plan(tmp_path):
    proc = start(["rearrange", "sorting-100", "--method", "ils", "--time-limit", "300",
                  "--json"], tmp_path)
    try:
        # imports, then planning (Sorting-100 takes about 20 s) once the handlers are in
        wait_for(lambda: catches_sigterm(proc), 120)
        time.sleep(2.0)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    info = json.loads(stdout)
    assert info["stop_reason"] == "interrupted" and info["seconds"] < 60


def test_benchmark_interrupted_keeps_its_finished_trials(tmp_path):
    output = tmp_path / "bounds.json"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen(
        [sys.executable, str(REPO / "benchmarks" / "pulling_bounds.py"), "--output",
         str(output), "--results-dir", str(tmp_path)], cwd=tmp_path, env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # some of the 130 cases are done: their result lines are written as they finish
        wait_for(lambda: any(f.read_text().strip() for f in tmp_path.glob("*.jsonl")), 300)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, stderr
    report = json.loads(output.read_text())
    assert report["interrupted"] is True
    assert 0 < sum(report["cases"].values()) < 130
