"""The sweep executor: the same results on every executor, resumable lines that hold every
trial exactly once after a SIGKILL, `--fresh`, and a cut partial line."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from systems.paths import REPO
from systems.sweep import ResultLines, add_sweep_arguments, run_sweep


def toy_trial(task: dict, stop=None) -> dict:
    """Deterministic: its own seed, no shared random state, no clock."""
    rng = np.random.default_rng([task["seed"], task["k"]])
    a = rng.normal(size=(20, 20))
    return {"k": task["k"], "eig": float(np.max(np.abs(np.linalg.eigvals(a @ a.T)))),
            "draw": rng.uniform(size=3)}  # an array: stored as a list


def bounds_trial(task: dict, stop=None):
    """The real Table 2.1 trial (planning on numpy, deterministic)."""
    from benchmarks import pulling_bounds

    return pulling_bounds.trial(task, stop)


def _args(tmp: Path, *extra: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_sweep_arguments(parser)
    return parser.parse_args(["--results-dir", str(tmp), *extra])


TASKS = [{"seed": 7, "k": k} for k in range(6)]


def test_in_process_and_pool_give_the_same_results(tmp_path: Path):
    one = run_sweep("toy", TASKS, toy_trial, _args(tmp_path / "a"))
    two = run_sweep("toy", TASKS, toy_trial, _args(tmp_path / "b", "--workers", "2"))
    assert one.results == two.results and len(one.results) == 6
    assert [r["k"] for r in two.results] == list(range(6))  # task order, not finish order
    assert isinstance(one.results[0]["draw"], list)


def test_resume_skips_the_stored_tasks_and_fresh_starts_over(tmp_path: Path):
    first = run_sweep("toy", TASKS[:3], toy_trial, _args(tmp_path))
    again = run_sweep("toy", TASKS, toy_trial, _args(tmp_path))
    assert (first.ran, again.skipped, again.ran) == (3, 3, 3)
    assert again.results[:3] == first.results
    lines = (tmp_path / "toy.jsonl").read_text().splitlines()
    assert len(lines) == 6
    other = run_sweep("toy", TASKS, toy_trial, _args(tmp_path), params={"budget": 2})
    assert other.ran == 6  # other parameters: other keys
    fresh = run_sweep("toy", TASKS, toy_trial, _args(tmp_path, "--fresh"))
    assert fresh.ran == 6 and fresh.results == again.results
    keys = [json.loads(line)["key"] for line in (tmp_path / "toy.jsonl").read_text().splitlines()]
    assert len(keys) == len(set(keys)) == 12


def test_a_partial_last_line_is_cut(tmp_path: Path):
    run_sweep("toy", TASKS[:2], toy_trial, _args(tmp_path))
    path = tmp_path / "toy.jsonl"
    path.write_bytes(path.read_bytes() + b'{"key": "half a li')
    lines = ResultLines(path)
    assert len(lines.read()) == 2
    lines.close()
    assert path.read_bytes().endswith(b"\n")
    assert run_sweep("toy", TASKS[:3], toy_trial, _args(tmp_path)).ran == 1


def test_two_sweeps_do_not_write_one_file(tmp_path: Path):
    lines = ResultLines(tmp_path / "toy.jsonl")
    try:
        with pytest.raises(RuntimeError, match="another sweep"):
            run_sweep("toy", TASKS, toy_trial, _args(tmp_path))
    finally:
        lines.close()


@pytest.mark.slow
def test_local_and_ray_give_identical_results(tmp_path: Path):
    pytest.importorskip("ray")
    bounds = [{"set": "MIT", "name": "-", "case": i, "seed": 0, "quick": True,
               "full_sweep": False} for i in (0, 5)]
    local = run_sweep("toy", TASKS, toy_trial, _args(tmp_path / "local"))
    local_b = run_sweep("bounds", bounds, bounds_trial, _args(tmp_path / "local"))
    ray_args = _args(tmp_path / "ray", "--executor", "ray", "--workers", "2")
    ray = run_sweep("toy", TASKS, toy_trial, ray_args)
    ray_b = run_sweep("bounds", bounds, bounds_trial, ray_args)
    assert ray.results == local.results  # bit for bit: floats compared exactly
    assert ray_b.results == local_b.results and len(ray_b.results) == 2
    import ray as ray_module

    assert not ray_module.is_initialized()
    line = json.loads((tmp_path / "ray" / "toy.jsonl").read_text().splitlines()[0])
    assert line["executor"] == "ray" and line["machine"]["cpus"]


def _bench(results: Path, *extra: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, "-m", "systems.cli", "bench", "rearrangement", "--problems",
         "singulate", "separate", "--trials", "4", "--results-dir", str(results), *extra],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True)


def _lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()] if path.exists() else []


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["local", "ray"])
def test_a_sweep_killed_midway_resumes_with_every_trial_once(tmp_path: Path, executor: str):
    if executor == "ray":
        pytest.importorskip("ray")
    path = tmp_path / "rearrangement.jsonl"
    proc = _bench(tmp_path, "--executor", executor, "--workers", "2")
    try:
        deadline = time.monotonic() + 180
        while len(_lines(path)) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, mid-way
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    before = len(_lines(path))
    assert 2 <= before < 8, "the sweep was not killed mid-way"
    again = _bench(tmp_path, "--executor", executor, "--workers", "2")
    _, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    lines = _lines(path)
    tasks = sorted((x["task"]["problem"], x["task"]["trial"]) for x in lines)
    assert tasks == sorted((p, k) for p in ("singulate", "separate") for k in range(4))
    assert len({x["key"] for x in lines}) == 8
    summary = json.loads((tmp_path / "rearrangement-ils.json").read_text())
    assert [r["trials"] for r in summary["rows"]] == [4, 4]


@pytest.mark.slow
def test_sigint_keeps_what_finished_and_exits_130(tmp_path: Path):
    path = tmp_path / "rearrangement.jsonl"
    proc = _bench(tmp_path, "--workers", "2")
    try:
        deadline = time.monotonic() + 180
        while len(_lines(path)) < 1 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode in (130, 0), stderr  # 0: it had finished
    assert "Traceback" not in stderr
    done = _lines(path)
    assert len({x["key"] for x in done}) == len(done) >= 1
    if proc.returncode == 130:
        assert "rerun the same command to resume" in stderr
