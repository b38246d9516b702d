"""Benchmark sweeps: trials as independent tasks on an executor, with resumable results.

A benchmark describes each trial as a *task*, a small JSON mapping (problem, method, seed,
trial index, ...) that says everything the trial depends on, and a module-level *trial
function* `trial(task, stop) -> result` (a JSON-able result; `stop` is an `Interruption`
that a simulating trial passes on, or None). `run_sweep` hands the tasks to an executor:

- `--executor local` (the default): in this process with `--workers 1` (the default), else a
  pool of `--workers N` forked processes;
- `--executor ray [--address ADDR]`: Ray tasks (`ray.init(address=ADDR)`; without an address
  a local Ray of `--workers` CPUs), `cpus_per_task` CPUs each (1 unless the benchmark says
  otherwise), results streamed back as they finish.

Each finished trial is appended at once, as one JSON line, to
`<results-dir>/<benchmark>.jsonl` (default `benchmarks/results/`), keyed by its task, the
project version and the hash of the benchmark's `params` (the options that change every
trial's result). A rerun of the same command skips the tasks already there, so a killed
sweep loses at most the trials in flight and never writes a trial twice; `--fresh` drops the
lines of this command's tasks first. The results come back in task order (those of earlier
runs too, read from the lines), so the summary JSON the benchmark writes from them is the
same whichever executor ran them. A trial without a wall-clock limit gives the same result
bit for bit on every executor: trials carry their own seeds and share no random state.
SIGINT / SIGTERM end the sweep, keep what finished and `exit_if_interrupted` exits 130 / 143.

Converting a benchmark (the whole change; `benchmarks/rearrangement.py` is the example):

    from systems.sweep import add_sweep_arguments, run_sweep

    def trial(task: dict, stop=None):              # module level: pickled to the workers
        return run_case(task["case"], task["seed"])  # everything from the task

    parser = argparse.ArgumentParser(...)
    add_sweep_arguments(parser)                      # --executor --workers --address ...
    args = parser.parse_args(argv)
    tasks = [{"case": c, "seed": args.seed} for c in CASES]
    done = run_sweep("my_benchmark", tasks, trial, args, params={"budget": args.budget})
    rows = summarise(done.results)                   # as before (results in task order)
    ...write the summary JSON as before...
    done.exit_if_interrupted()

For `benchmarks/primitives_3d.py` (still a plain loop) that is: `def trial(task, stop=None):
return run_case(task["case"], task["limit"])`; `tasks = [{"case": c, "limit": args.limit} for c
in args.cases]`; `done = run_sweep("primitives_3d", tasks, trial, args, timing=True)`; `rows,
times = [r for r, _ in done.results], [t for _, t in done.results]`; the rest unchanged
(`--output` defaulting to `args.results_dir / "primitives_3d.json"`). A new benchmark such as
`apriltag` follows the same four steps.

What the trial needs besides its task (a loaded model, a built scene) it builds itself,
cached per process (`functools.cache`), never from a global random state. A timing benchmark
passes `timing=True` (a warning when more than one worker shares the machine) and a trial
that needs more CPUs `cpus_per_task=N`.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses as dc
import datetime as dt
import fcntl
import hashlib
import json
import logging
import multiprocessing
import os
import platform
import signal
import socket
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from systems.interruption import Interrupted, Interruption, exit_code
from systems.paths import BENCHMARKS_DIR, REPO

log = logging.getLogger(__name__)
RESULTS_DIR = BENCHMARKS_DIR / "results"
EXECUTORS = ("local", "ray")
Trial = Callable[[dict, Interruption | None], Any]


def project_version() -> str:
    """The project's version (pyproject.toml), part of every result's key."""
    try:
        for line in (REPO / "pyproject.toml").read_text().splitlines():
            if line.startswith("version"):
                return line.split("=", 1)[1].strip().strip('"')
    except OSError:
        pass
    return "unknown"


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=_jsonable)


def _jsonable(value: Any) -> Any:
    """numpy scalars and arrays (and tuples inside them) as plain JSON."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON-able: {type(value).__name__}")


def params_hash(params: dict) -> str:
    return hashlib.sha256(_canonical(params).encode()).hexdigest()[:12]


def task_key(benchmark: str, task: dict, params: dict, version: str) -> str:
    """The key of one trial's line: its benchmark, task, parameters and project version."""
    text = _canonical({"benchmark": benchmark, "task": task, "params": params_hash(params),
                       "version": version})
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def machine() -> dict:
    """Where a trial ran (recorded in its line; the report shows it)."""
    return {"host": socket.gethostname(), "cpus": os.cpu_count(),
            "processor": platform.processor() or platform.machine(),
            "python": platform.python_version()}


def add_sweep_arguments(parser: argparse.ArgumentParser, *, workers: int = 1,
                        timing: bool = False, results_dir: Path = RESULTS_DIR) -> None:
    """The executor options every benchmark takes."""
    group = parser.add_argument_group("executor")
    group.add_argument("--executor", choices=EXECUTORS, default="local",
                       help="where the trials run (default: local)")
    note = " (a timing benchmark: timings with more workers are not comparable)" if timing else ""
    group.add_argument("--workers", type=int, default=workers,
                       help=f"local processes, or CPUs of a local Ray (default {workers}){note}")
    group.add_argument("--address", default=None,
                       help="Ray cluster address (e.g. HEAD:6379 or 'auto'); default: start a "
                            "local Ray of --workers CPUs")
    group.add_argument("--ray-upload", action="store_true",
                       help="ship this checkout to the Ray workers (runtime_env working_dir) "
                            "instead of expecting it at the same path on every node")
    group.add_argument("--fresh", action="store_true",
                       help="forget the stored results of these tasks and run them all again")
    group.add_argument("--results-dir", type=Path, default=results_dir,
                       help="folder of the result lines (.jsonl) and summaries "
                            "(default: benchmarks/results)")


@dc.dataclass
class Sweep:
    """The results of the finished trials in task order (resumed ones included), the
    interrupting signal, and how many trials this run computed and skipped."""

    tasks: list[dict]
    results: list[Any]
    finished: list[dict]
    ran: int = 0
    skipped: int = 0
    signum: int = 0
    lines: Path | None = None
    skipped_seconds: float = 0.0
    """The trial seconds of the results read back (add them to a run's wall time)."""

    @property
    def interrupted(self) -> bool:
        return self.signum != 0

    @property
    def pairs(self) -> list[tuple[dict, Any]]:
        """(task, result) of every finished task, in task order."""
        return list(zip(self.finished, self.results, strict=True))

    def exit_if_interrupted(self) -> None:
        """Exits with 130 (SIGINT) or 143 (SIGTERM) after an interruption."""
        if self.signum:
            print(f"interrupted by {signal.Signals(self.signum).name}: {len(self.results)} of "
                  f"{len(self.tasks)} trials done (in {self.lines}); rerun the same command to "
                  "resume", file=sys.stderr)
            sys.exit(exit_code(self.signum))


class ResultLines:
    """`<benchmark>.jsonl`: one line per finished trial, appended and flushed at once. A
    partial last line (a writer killed mid-write) is cut off when the file is opened; an
    exclusive lock keeps two sweeps from writing the same file."""

    def __init__(self, path: Path):
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(path, "a+b")  # noqa: SIM115 - held open for the sweep
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._file.close()
            raise RuntimeError(f"another sweep is writing {path}") from None
        self._cut_partial_line()

    def _cut_partial_line(self) -> None:
        self._file.seek(0)
        data = self._file.read()
        if data and not data.endswith(b"\n"):
            self._file.truncate(data.rfind(b"\n") + 1)

    def read(self) -> list[dict]:
        self._file.seek(0)
        out = []
        for raw in self._file.read().splitlines():
            try:
                line = json.loads(raw)
            except ValueError:
                continue
            if isinstance(line, dict) and "key" in line:
                out.append(line)
        return out

    def drop(self, keys: set[str]) -> int:
        """Removes the lines of `keys` (`--fresh`); how many were removed."""
        lines = self.read()
        kept = [line for line in lines if line["key"] not in keys]
        self._file.seek(0)
        self._file.truncate()
        self._file.write(b"".join(_canonical(line).encode() + b"\n" for line in kept))
        self._flush()
        return len(lines) - len(kept)

    def append(self, line: dict) -> None:
        self._file.seek(0, os.SEEK_END)
        self._file.write(_canonical(line).encode() + b"\n")
        self._flush()

    def _flush(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()


def _timed(trial: Trial, task: dict, stop: Interruption | None) -> tuple[Any, float]:
    t = time.perf_counter()
    result = trial(task, stop)
    return result, time.perf_counter() - t


def _worker_init() -> None:
    """Pool workers leave SIGINT to the sweep (which stops them); SIGTERM ends them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _pool_trial(trial: Trial, task: dict) -> tuple[Any, float]:
    return _timed(trial, task, None)


def _local(trial: Trial, todo: list[tuple[int, dict]], workers: int,
           stop: Interruption):
    """Yields (index, result, seconds) as trials finish: in this process, or a fork pool."""
    if workers <= 1:
        for i, task in todo:
            result, seconds = _timed(trial, task, stop)
            if stop.requested:  # the trial ended early: not a finished trial
                return
            yield i, result, seconds
        return
    pool = cf.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                  initializer=_worker_init)
    try:
        futures = {pool.submit(_pool_trial, trial, task): i for i, task in todo}
        for future in cf.as_completed(futures):
            result, seconds = future.result()
            yield futures[future], result, seconds
    finally:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.kill()
        pool.shutdown(wait=True, cancel_futures=True)


def _ray_runtime_env(upload: bool) -> dict:
    if upload:
        return {"working_dir": str(REPO),
                "excludes": [".git", ".venv", "runs", "report", "*.jsonl", "__pycache__",
                             "notebooks"]}
    path = os.pathsep.join([str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])])
    return {"env_vars": {"PYTHONPATH": path}}


_REAPER = """
import os, signal, sys, time
driver, procs = int(sys.argv[1]), [a.split(":") for a in sys.argv[2:]]
def alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except OSError:
        return False
while alive(driver):
    time.sleep(0.5)
time.sleep(3.0)
for pid, start in procs:
    try:
        with open(f"/proc/{pid}/stat") as f:
            same = f.read().rsplit(")", 1)[1].split()[19] == start
        if same:
            os.kill(int(pid), signal.SIGKILL)
    except (OSError, IndexError):
        pass
"""


def _descendants(root: int) -> list[str]:
    """"pid:start time" of every process below `root` (Linux /proc)."""
    children: dict[int, list[tuple[int, str]]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        children.setdefault(int(fields[1]), []).append((int(entry.name), fields[19]))
    out, stack = [], [root]
    while stack:
        for pid, start in children.get(stack.pop(), []):
            out.append(f"{pid}:{start}")
            stack.append(pid)
    return out


def _start_reaper() -> None:
    """A local Ray's processes outlive a driver killed by SIGKILL (its agents linger): a
    watchdog in its own session kills them a few seconds after the driver is gone."""
    if not Path("/proc/self/stat").exists():
        return
    import subprocess

    subprocess.Popen([sys.executable, "-c", _REAPER, str(os.getpid()),
                      *_descendants(os.getpid())], start_new_session=True,
                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)


def _ray(trial: Trial, todo: list[tuple[int, dict]], args: argparse.Namespace,
         cpus_per_task: float):
    """Yields (index, result, seconds) as Ray tasks finish."""
    try:
        import ray
    except ImportError:
        raise RuntimeError("--executor ray needs Ray: pip install -e '.[cluster]'") from None
    started = not ray.is_initialized()
    if started:
        options: dict = {"runtime_env": _ray_runtime_env(args.ray_upload),
                         "include_dashboard": False, "log_to_driver": False}
        if args.address:
            ray.init(address=args.address, **options)
        else:
            ray.init(num_cpus=max(1, args.workers), **options)
            _start_reaper()
    remote = ray.remote(num_cpus=cpus_per_task, max_retries=0)(_pool_trial)
    pending = {}
    try:
        trial_ref = ray.put(trial)
        pending = {remote.remote(trial_ref, task): i for i, task in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                i = pending.pop(ref)
                result, seconds = ray.get(ref)
                yield i, result, seconds
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def run_sweep(benchmark: str, tasks: Sequence[dict], trial: Trial,
              args: argparse.Namespace, *, params: dict | None = None,
              cpus_per_task: float = 1, timing: bool = False, desc: str = "",
              unit: str = "trial", label: Callable[[dict], str] | None = None) -> Sweep:
    """Runs the tasks not yet in `<args.results_dir>/<benchmark>.jsonl` on `args.executor`,
    appending each result as it finishes; returns every finished task's result in task
    order. `params`: the options that change the results (part of every key)."""
    tasks = [dict(t) for t in tasks]
    params = dict(params or {})
    version = project_version()
    keys = [task_key(benchmark, t, params, version) for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError(f"{benchmark}: two tasks are the same")
    executor = getattr(args, "executor", "local")
    workers = getattr(args, "workers", 1)
    if timing and (workers > 1 or executor == "ray"):
        log.warning("%s times its trials: with %s the timings are not comparable with "
                    "one worker's", benchmark, f"{workers} workers" if executor == "local"
                    else "Ray")
    lines = ResultLines(Path(getattr(args, "results_dir", RESULTS_DIR)) / f"{benchmark}.jsonl")
    try:
        if getattr(args, "fresh", False):
            dropped = lines.drop(set(keys))
            if dropped:
                log.info("--fresh: dropped %d stored results of %s", dropped, benchmark)
        stored = {line["key"]: line for line in lines.read()}
        results: dict[int, Any] = {i: stored[k]["result"] for i, k in enumerate(keys)
                                   if k in stored}
        skipped = len(results)
        skipped_seconds = float(sum(stored[k].get("seconds", 0.0) for k in keys if k in stored))
        if skipped:
            log.info("%s: %d of %d trials already in %s, skipped", benchmark, skipped,
                     len(tasks), lines.path)
        todo = [(i, t) for i, t in enumerate(tasks) if i not in results]
        where = machine()
        signum = 0
        with Interruption() as stop, tqdm(total=len(tasks), initial=skipped, unit=unit,
                                          desc=desc or benchmark) as bar:
            stream = (_ray(trial, todo, args, cpus_per_task) if executor == "ray"
                      else _local(trial, todo, workers, stop))
            try:
                for i, result, seconds in stream:
                    line = {"key": keys[i], "benchmark": benchmark, "task": tasks[i],
                            "params": params, "params_hash": params_hash(params),
                            "version": version, "executor": executor, "seconds": seconds,
                            "finished": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
                            "machine": where, "result": result}
                    text = _canonical(line)  # the stored result is what is returned
                    stop._deferred += 1  # a signal here must not cut the line in two
                    try:
                        lines.append(json.loads(text))
                        results[i] = json.loads(text)["result"]
                    finally:
                        stop._deferred -= 1
                    if label is not None:
                        bar.set_description(label(tasks[i]))
                    bar.update()
                    if stop.requested:
                        break
            except Interrupted:
                pass
            except cf.process.BrokenProcessPool:
                if not stop.requested:
                    raise
            finally:
                stream.close()
            signum = stop.signum
        if signum:
            log.warning("interrupted: %d of %d trials finished", len(results), len(tasks))
    finally:
        lines.close()
    order = sorted(results)
    return Sweep(tasks=tasks, results=[results[i] for i in order],
                 finished=[tasks[i] for i in order], ran=len(results) - skipped,
                 skipped=skipped, signum=signum, lines=lines.path,
                 skipped_seconds=skipped_seconds)


def stored_lines(path: Path) -> list[dict]:
    """The readable lines of a results file (for the report); none if it is missing."""
    try:
        raw = path.read_bytes().splitlines()
    except OSError:
        return []
    out = []
    for text in raw:
        try:
            line = json.loads(text)
        except ValueError:
            continue
        if isinstance(line, dict) and "key" in line:
            out.append(line)
    return out
