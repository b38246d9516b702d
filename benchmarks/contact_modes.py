"""Thesis Table 4.1: contact-mode enumeration times on Box-1/2/3, Quadruped, Arm-Box, Humanoid.

    python benchmarks/contact_modes.py [--zonotope-cap 60] [--budget 0.5] [--busy-core]

Each case is a model scene of `scenarios/contact_modes/` whose contacts Drake finds
(`planning.contact_modes.drake_rows`). Per case: d, contacts, cs-modes (convex hull,
Algorithm 4) and all modes by the partial arrangement (section 4.6.2) and by zonotopes
(Algorithm 5), each the median of repeated warm runs, next to the thesis' times (C++ on a
16-thread i7-7820X) and their ratios (thesis / ours: > 1 means faster here). The zonotope
method runs in a child process with a time cap; a case over the cap is reported as skipped.
``--busy-core`` keeps one more process spinning (a pure-Python loop, pinned to the other CPU while
this one is pinned to the first, where the OS allows) while the warm library calls
`enumerate_cs_modes(rows)` and `enumerate_modes(rows, method="partial")` are timed (the targets:
at least 2x faster than the thesis with the other core busy); the zonotope baseline runs without
it. The JSON records the option and the load averages before and after.
Writes `benchmarks/results/contact_modes.json`. Each case is a task of `systems.sweep`,
resumable from `benchmarks/results/contact_modes.jsonl`; one worker by default: timings taken
with more workers (or on Ray) share the machine and are not comparable.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import os
import platform
import signal
import statistics
import time
from pathlib import Path

from benchmarks.thesis_numbers import TABLE_4_1_MS
from planning.contact_modes import ContactRows, enumerate_cs_modes, enumerate_modes
from systems.contact_modes.scene_files import SCENES_DIR, load_scene, scene_rows
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results" / "contact_modes.json"

# Thesis Table 4.1 (ms): cs-modes (convex hull), ss-modes by zonotope, ss-modes by partial.
THESIS_MS = TABLE_4_1_MS
SCENES = {"Box-1": "box1", "Box-2": "box2", "Box-3": "box3", "Quadruped": "quadruped",
          "Arm-Box": "arm_box", "Humanoid": "humanoid"}


def median_times(fn, budget: float, min_runs: int = 5,
                 max_runs: int = 1000) -> tuple[float, float, object]:
    """Median wall time and median CPU time of this thread (s) of warm runs of ``fn`` (one
    warm-up run first), and its result. The CPU time leaves out the time the call spends
    descheduled while other processes run on its core; the wall time does not."""
    result = fn()
    walls, cpus = [], []
    start = time.perf_counter()
    while len(walls) < min_runs or (time.perf_counter() - start < budget and len(walls) < max_runs):
        c, t = time.thread_time(), time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t)
        cpus.append(time.thread_time() - c)
    return statistics.median(walls), statistics.median(cpus), result


def median_time(fn, budget: float, min_runs: int = 5, max_runs: int = 1000) -> tuple[float, object]:
    """Median wall time (s) of warm runs of ``fn`` (one warm-up run first) and its result."""
    wall, _, result = median_times(fn, budget, min_runs, max_runs)
    return wall, result


def _spin(cpus: set[int] | None) -> None:
    """A busy core: spin (on ``cpus``, when given) until terminated; SIGTERM ends it quietly."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if cpus:
        os.sched_setaffinity(0, cpus)
    while True:
        pass


@contextlib.contextmanager
def busy_core(enabled: bool):
    """Inside the block, keep one spinning child process alive (when ``enabled``). Where the
    platform allows it, the spinner is pinned to the last CPU and this process to the first,
    so "the other core" is the busy one; the original affinity is restored after."""
    if not enabled:
        yield
        return
    pin = hasattr(os, "sched_setaffinity") and len(os.sched_getaffinity(0)) >= 2
    mine = os.sched_getaffinity(0) if pin else None
    child = multiprocessing.get_context("fork").Process(
        target=_spin, args=({max(mine)} if pin else None,), daemon=True)
    child.start()
    try:
        if pin:
            os.sched_setaffinity(0, {min(mine)})
        time.sleep(0.2)  # let it reach the spin loop
        yield
    finally:
        child.terminate()
        child.join()
        if pin:
            os.sched_setaffinity(0, mine)


def _zonotope_child(rows: ContactRows, budget: float, queue) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a cap kill is no interruption of the sweep
    seconds, lattice = median_time(lambda: enumerate_modes(rows, method="zonotope"), budget,
                                   min_runs=3)
    queue.put((seconds, len(lattice)))


def zonotope_time(rows: ContactRows, cap: float, budget: float) -> tuple[float | None, int | None]:
    """(median seconds, mode count) of the zonotope method, or (None, None) past ``cap`` s."""
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_zonotope_child, args=(rows, budget, queue))
    child.start()
    child.join(cap)
    if child.is_alive():
        child.terminate()
        child.join()
        return None, None
    return queue.get(timeout=5)


def run_case(name: str, cap: float, budget: float, busy: bool = False) -> dict:
    """One row of the table: counts, median times (ms) and ratios thesis / ours. ``busy``: the
    two warm library calls of the targets are timed with one more process spinning."""
    path = SCENES_DIR / f"{SCENES[name]}.yaml"
    t = time.perf_counter()
    rows = scene_rows(load_scene(path), path).rows
    rows_ms = (time.perf_counter() - t) * 1e3
    with busy_core(busy):
        cs_s, cs_cpu, cs = median_times(lambda: enumerate_cs_modes(rows), budget)
        partial_s, partial_cpu, lat = median_times(
            lambda: enumerate_modes(rows, method="partial"), budget)
    zono_s, zono_n = zonotope_time(rows, cap, budget)
    thesis_cs, thesis_zono, thesis_partial = THESIS_MS[name]
    out = {"case": name, "scene": str(path.relative_to(SCENES_DIR.parent.parent)),
           "d": rows.dimension, "contacts": rows.n_contacts, "cs_modes": len(cs),
           "modes": len(lat), "busy_core": busy, "rows_ms": rows_ms, "cs_ms": cs_s * 1e3,
           "partial_ms": partial_s * 1e3, "cs_cpu_ms": cs_cpu * 1e3,
           "partial_cpu_ms": partial_cpu * 1e3,
           "thesis_ms": {"cs": thesis_cs, "zonotope": thesis_zono, "partial": thesis_partial}}
    out["ratio_cs"] = thesis_cs / out["cs_ms"]
    out["ratio_partial"] = thesis_partial / out["partial_ms"]
    out["ratio_cs_cpu"] = thesis_cs / out["cs_cpu_ms"]
    out["ratio_partial_cpu"] = thesis_partial / out["partial_cpu_ms"]
    if zono_s is None:
        out.update(zonotope_ms=None, ratio_zonotope=None,
                   note=f"zonotope skipped: over the {cap:g} s cap")
    else:
        out.update(zonotope_ms=zono_s * 1e3, ratio_zonotope=thesis_zono / (zono_s * 1e3))
        if zono_n != len(lat):
            out["note"] = f"zonotope found {zono_n} modes, partial {len(lat)}"
    return out


def trial(task: dict, stop=None) -> dict:
    """The sweep's trial: one task {case, zonotope_cap, budget, busy_core}."""
    return run_case(task["case"], task["zonotope_cap"], task["budget"], task["busy_core"])


def table(results: list[dict]) -> str:
    """The printed table: ours (wall ms, CPU ms) / thesis (ms) and the ratios thesis / ours."""
    head = (f"{'case':<10} {'d':>3} {'n':>3} {'cs':>4} {'modes':>6} | {'cs ms':>7} {'cpu':>6} "
            f"{'thesis':>6} {'x':>5} {'x cpu':>5} | {'partial':>8} {'cpu':>7} {'thesis':>6} "
            f"{'x':>5} {'x cpu':>5} | {'zonotope':>9} {'thesis':>9} {'x':>7}")
    lines = [head, "-" * len(head)]
    for r in results:
        th = r["thesis_ms"]
        zono = "skipped" if r["zonotope_ms"] is None else f"{r['zonotope_ms']:.2f}"
        zx = "-" if r["ratio_zonotope"] is None else f"{r['ratio_zonotope']:.1f}"
        lines.append(
            f"{r['case']:<10} {r['d']:>3} {r['contacts']:>3} {r['cs_modes']:>4} {r['modes']:>6} | "
            f"{r['cs_ms']:>7.3f} {r['cs_cpu_ms']:>6.3f} {th['cs']:>6.1f} {r['ratio_cs']:>5.2f} "
            f"{r['ratio_cs_cpu']:>5.2f} | {r['partial_ms']:>8.3f} {r['partial_cpu_ms']:>7.3f} "
            f"{th['partial']:>6.1f} {r['ratio_partial']:>5.2f} {r['ratio_partial_cpu']:>5.2f} | "
            f"{zono:>9} {th['zonotope']:>9.1f} {zx:>7}")
    return "\n".join(lines)


def targets(results: list[dict], factor: float = 2.0) -> str:
    """One line per method: the cases at least ``factor`` times faster than the thesis."""
    lines = []
    for key, label in (("ratio_cs", "cs-modes (wall)"), ("ratio_partial", "partial (wall)"),
                       ("ratio_cs_cpu", "cs-modes (CPU)"),
                       ("ratio_partial_cpu", "partial (CPU)")):
        short = [f"{r['case']} {r[key]:.2f}x" for r in results if r[key] < factor]
        worst = min(r[key] for r in results)
        verdict = "all cases" if not short else "short: " + ", ".join(short)
        lines.append(f"{label} >= {factor:g}x the thesis: {verdict} (lowest {worst:.2f}x)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--zonotope-cap", type=float, default=60.0,
                        help="seconds allowed to the zonotope method per case (default 60)")
    parser.add_argument("--budget", type=float, default=0.5,
                        help="seconds of repeated runs per timing (default 0.5)")
    parser.add_argument("--busy-core", action="store_true",
                        help="time the cs-mode and partial calls while one more process spins "
                             "(the other core busy)")
    parser.add_argument("--output", type=Path, default=None,
                        help="the summary JSON (default: RESULTS-DIR/contact_modes.json)")
    add_sweep_arguments(parser, timing=True)
    args = parser.parse_args(argv)
    tasks = [{"case": name, "zonotope_cap": args.zonotope_cap, "budget": args.budget,
              "busy_core": args.busy_core} for name in THESIS_MS]
    load_before = os.getloadavg()
    done = run_sweep("contact_modes", tasks, trial, args, timing=True, desc="Table 4.1",
                     unit="case")
    results = done.results
    print(table(results))
    print(targets(results))
    for r in results:
        if "note" in r:
            print(f"note: {r['case']}: {r['note']}")
    output = args.output or args.results_dir / RESULTS.name
    output.parent.mkdir(parents=True, exist_ok=True)
    meta = {"machine": platform.processor() or platform.machine(), "busy_core": args.busy_core,
            "load_average_before": load_before, "load_average": os.getloadavg(),
            "python": platform.python_version(),
            "timing": "median of warm runs (*_ms: wall clock, *_cpu_ms: CPU time of the thread)",
            "units": "ms",
            "ratio": "thesis time / our time (> 1: faster than the thesis)"}
    output.write_text(json.dumps({"meta": meta, "cases": results,
                                  "interrupted": done.interrupted}, indent=2) + "\n")
    print(f"wrote {output}")
    done.exit_if_interrupted()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
