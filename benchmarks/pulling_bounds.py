"""Table 2.1 of the thesis: distance-to-convergence of the angular-velocity bounds.

    python benchmarks/pulling_bounds.py [--quick] [--full-sweep] [--seed S]

Protocol (section 2.6.1 and the authors' published code, see the project's facts file): the bounds
sampled at the deviations linspace(-pi, pi, 201);
from 90 degrees, d rho / ds = bound(rho) (linear interpolation of the samples) is integrated until
rho is within 1 degree of stable. Only the samples in [0, pi/2] enter that integral, so by default
only those 51 are computed (--full-sweep computes all 201; the distances are identical).
Sets: the 11 MIT objects, 10 contact points evenly spaced by arc length on each boundary (grid step
4 mm; centre of pressure 2/3 centroid + 1/3 contact; the thesis' MIT row omitted `butter`, so the
10-object row is the comparable one), and 30 random bipods, tripods and quadrapods each (the
authors' final sampler, `planning.pulling.npods`; 2 mm; contact at the centre of foot 1; centre
of pressure the pod's centre of mass, as in the authors' generateObjectDataSet.m); Peshkin: the
smallest disk about the centre of pressure enclosing the object, 5 mm. Exact-50: U = 2 / N.
Statistics: one distance per case, mean and sample standard deviation, nothing dropped.
Writes benchmarks/results/pulling_bounds.json (metres). Each case is a task of `systems.sweep`
({set, name, case index, seed, quick}: the worker rebuilds the case list, cached, and takes its
case), resumable from benchmarks/results/pulling_bounds.jsonl; deterministic (no time limit).
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import time
from pathlib import Path

import numpy as np

from benchmarks.thesis_numbers import TABLE_2_1
from planning.pulling.convergence import deviation_grid, distance_to_convergence
from planning.pulling.discretize import discretize
from planning.pulling.mit_pushing_dataset import contact_points, load_mit_objects
from planning.pulling.npods import random_npod
from planning.pulling.peshkin import peshkin_points
from planning.pulling.regions import Region
from planning.pulling.sweep import bound_sweep
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results" / "pulling_bounds.json"
BOUNDS = ("exact", "exact-50", "peshkin")
# Thesis Table 2.1: {(set, bound): ((upper mean, std), (lower mean, std))}.
THESIS = TABLE_2_1
NPOD_PROTOCOL = "authors-final-sampler, centre of pressure = centre of mass"
Case = tuple[str, str, Region, np.ndarray, np.ndarray, float]


def case_distances(region: Region, contact: np.ndarray, cop: np.ndarray, step: float,
                   deviations: np.ndarray) -> dict[str, tuple[float, float]]:
    """{bound: (upper distance, lower distance)} for one object, contact and centre of pressure."""
    points = discretize(region, step)
    disk, disk_points = peshkin_points(region, cop, 0.005)
    runs = {
        "exact": (region, points, None),
        "exact-50": (region, points, 2.0 / len(points)),
        "peshkin": (disk, disk_points, None),
    }
    out = {}
    for name, (reg, pts, cap) in runs.items():
        try:
            b = bound_sweep(reg, pts, contact, cop, deviations, cap)
        except ValueError:  # centre of pressure out of the class's reach (e.g. U at a vertex)
            continue
        out[name] = (distance_to_convergence(deviations, b[:, 1]),
                     distance_to_convergence(deviations, b[:, 0]))
    return out


def build_cases(quick: bool, seed: int) -> list[Case]:
    """(set, object name, region, contact, centre of pressure, step) for every case."""
    cases = []
    for name, region in load_mit_objects().items():
        contacts = contact_points(region, 10)
        for c in contacts[:2] if quick else contacts:
            # MIT: pressed down 30% at the contact (authors' generateObjectDataSet.m)
            cop = (2.0 / 3.0) * region.centroid + (1.0 / 3.0) * c
            cases.append(("MIT", name, region, c, cop, 0.004))
    rng = np.random.default_rng(seed)
    for feet, label in ((2, "Bipod"), (3, "Tripod"), (4, "Quadrapod")):
        for k in range(3 if quick else 30):
            region, contact = random_npod(feet, rng)
            # n-pods: the centre of pressure is the pod's centre of mass (same source)
            cases.append((label, f"{label.lower()}{k}", region, contact, region.centroid, 0.002))
    return cases


@functools.cache
def _cases(quick: bool, seed: int) -> list[Case]:
    return build_cases(quick, seed)


@functools.cache
def _deviations(full_sweep: bool) -> np.ndarray:
    grid = deviation_grid(201)
    return grid if full_sweep else grid[(grid >= -1e-12) & (grid <= math.pi / 2 + 1e-12)]


def trial(task: dict, stop=None) -> tuple[str, str, dict]:
    """The sweep's trial: (set, name#index, {bound: (upper, lower)}) of one case."""
    label, name, region, contact, cop, step = _cases(task["quick"], task["seed"])[task["case"]]
    return (label, f"{name}#{task['case']}",
            case_distances(region, contact, cop, step, _deviations(task["full_sweep"])))


def _stats(values: list[float]) -> list[float]:
    """Mean and sample standard deviation (N - 1, MATLAB's std as in analyzeObjectBounds.m)."""
    return [float(np.mean(values)), float(np.std(values, ddof=1))]


def summarise(results: list[tuple[str, str, dict]], sets: list[str], keep=None) -> list[dict]:
    """Rows {set, bound, upper: [mean, std], lower: [mean, std]} over the cases of each set."""
    rows = []
    for label in sets:
        res = [r for s, n, r in results if s == label and (keep is None or keep(n))]
        for bound in BOUNDS:
            ok = [r[bound] for r in res if bound in r]
            rows.append({
                "set": label, "bound": bound,
                "upper": _stats([d[0] for d in ok]),
                "lower": _stats([d[1] for d in ok]),
            })
    return rows


def print_table(rows: list[dict]) -> None:
    print(f"{'set':<10} {'bound':<9} {'upper (measured | thesis)':<34} lower (measured | thesis)")
    for row in rows:
        ref = THESIS.get((row["set"], row["bound"]))
        cells = []
        for k, key in enumerate(("upper", "lower")):
            m, s = row[key]
            t = f"{ref[k][0]:.3f} +- {ref[k][1]:.3f}" if ref else "-"
            gap = f" ({100 * (m - ref[k][0]) / ref[k][0]:+.0f}%)" if ref else ""
            cells.append(f"{m:.3f} +- {s:.3f} | {t}{gap}")
        print(f"{row['set']:<10} {row['bound']:<9} {cells[0]:<34} {cells[1]}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 contacts per MIT object, 3 pods")
    parser.add_argument("--full-sweep", action="store_true", help="compute all 201 deviations")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random n-pods")
    parser.add_argument("--output", type=Path, default=None,
                        help="the summary JSON (default: RESULTS-DIR/pulling_bounds.json)")
    add_sweep_arguments(parser)
    args = parser.parse_args()
    start = time.perf_counter()
    tasks = [{"set": c[0], "name": c[1], "case": i, "seed": args.seed, "quick": args.quick,
              "full_sweep": args.full_sweep}
             for i, c in enumerate(_cases(args.quick, args.seed))]
    # the n-pod protocol is part of every key: lines of the earlier pods are not reused
    done = run_sweep("pulling_bounds", tasks, trial, args, params={"npods": NPOD_PROTOCOL},
                     desc="Table 2.1", unit="case")
    results = done.results
    seconds = time.perf_counter() - start + done.skipped_seconds
    # the thesis' MIT row: 10 objects (no butter); all 11 objects as an extra row
    rows = summarise(results, ["MIT"], keep=lambda n: not n.startswith("butter"))
    rows += summarise(results, ["Bipod", "Tripod", "Quadrapod"])
    extra = summarise(results, ["MIT"])
    print_table(rows)
    print("extra row, all 11 MIT objects (butter included):")
    print_table(extra)
    print(f"total {seconds:.1f} s")
    counts = {label: sum(1 for s, _, _ in results if s == label)
              for label in ("MIT", "Bipod", "Tripod", "Quadrapod")}
    unreachable = [f"{n} ({b})" for _, n, r in results for b in BOUNDS if b not in r]
    print(f"centre of pressure unreachable by the class, left out: {unreachable}")
    report = {"rows": rows, "seconds": seconds, "extra_rows": {"MIT-11 (with butter)": extra},
              "cases": counts, "unreachable": unreachable, "quick": args.quick,
              "interrupted": done.interrupted}
    output = args.output or args.results_dir / RESULTS.name
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(json.dumps(report, indent=2) + "\n")
    done.exit_if_interrupted()


if __name__ == "__main__":
    main()
