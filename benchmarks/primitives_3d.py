"""Thesis Figure 5-2: time to autogenerate manipulation primitives on the 3D Box cases.

    python benchmarks/primitives_3d.py [--cases box1_point_x ...] [--limit N]

For each case of `planning.primitives.cases3d` (9 cases): one target per mode of the box's
environment lattice (196 for Box 1, 228 for Box 2; its interior sample, unit norm in [v; w]),
solved by the full-mode search (Algorithm 8, 'full') and the improved adjacent-mode search
(Algorithm 9, 'adjacent': target probe, ray-potential pruning, multiplier order, transparency,
restarts; `planning.primitives.search`); for reference also the previous steepest ascent
('adjacent_steepest') and the thesis pseudo-code read literally ('adjacent_literal'). Per case:
median and 90th-percentile ms per target, mean QP count, the fraction of targets where the best
costs agree with full (1e-6 relative, 1e-9 absolute; every difference listed), and the best
primitives of full and adjacent checked by the independent hybrid force-velocity forward check
(`planning.primitives.check`): every failure listed with its class (sector_sliding = rule 5.36
vs maximal dissipation, improper, unexplained), passes counted as 'reproduced' (Lemke's
solution is V*) or 'nonunique' (Lemke found another solution, V* is one too). Thesis
statements (section 5.6.1, L1635): adjacent is "around
3x faster" than full, with "no difference in optimal cost". Writes
benchmarks/results/primitives_3d.json and primitives_3d.png (box plot like Figure 5-2).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

import numpy as np
from tqdm import tqdm

from planning.primitives import AmpPlanner, mode_targets
from planning.primitives.cases3d import CASES, case, title
from planning.primitives.check import FAILURE_CLASSES, check_primitive
from systems.sweep import add_sweep_arguments, run_sweep

RESULTS = Path(__file__).resolve().parent / "results"
ALGS = ("full", "adjacent", "adjacent_steepest", "adjacent_literal")


def same_cost(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b)) + 1e-9


def run_case(name: str, limit: int | None) -> tuple[dict, dict]:
    planner = AmpPlanner(case(name))
    targets = mode_targets(planner.lattice)
    if limit:
        targets = targets[np.linspace(0, len(targets) - 1, limit).astype(int)]
    ms = {alg: [] for alg in ALGS}
    qps = {alg: [] for alg in ALGS}
    same = {alg: 0 for alg in ALGS}
    diffs, failures = {alg: [] for alg in ALGS}, []
    passes = {"reproduced": 0, "nonunique": 0}
    for i, target in enumerate(tqdm(targets, desc=title(name), leave=False)):
        best = {}
        for alg in ALGS:
            result = planner.plan(target, alg)
            ms[alg].append(result.search.seconds * 1e3)
            qps[alg].append(result.qp_count)
            best[alg] = result.best
        a = best["full"].velocity_cost
        for alg in ALGS:
            b = best[alg].velocity_cost
            if same_cost(a, b):
                same[alg] += 1
            else:
                diffs[alg].append({"target": i, "full": a, alg: b,
                                   "full_mode": best["full"].mode,
                                   f"{alg}_mode": best[alg].mode})
        for alg in ("full", "adjacent"):
            prim = best[alg]
            report = check_primitive(planner.system, prim)
            if report.ok:
                passes[report.forward] += 1
            else:
                failures.append({"target": i, "algorithm": alg, "mode": prim.mode,
                                 "realized_mode": prim.realized_mode,
                                 "proper": prim.proper, "class": report.failure_class,
                                 "messages": report.messages})
    row = {"case": name, "title": title(name), "targets": len(targets),
           "forward_check_passes": passes,
           "forward_check_failures_by_class": {
               c: sum(f["class"] == c for f in failures) for c in FAILURE_CLASSES},
           "forward_check_failures": failures}
    for alg in ALGS:
        row[f"{alg}_ms_median"] = float(np.median(ms[alg]))
        row[f"{alg}_ms_p90"] = float(np.percentile(ms[alg], 90))
        row[f"{alg}_qps_mean"] = float(np.mean(qps[alg]))
        if alg != "full":
            row[f"{alg}_speedup"] = row["full_ms_median"] / row[f"{alg}_ms_median"]
            row[f"{alg}_same_best_cost"] = same[alg] / len(targets)
            row[f"{alg}_cost_differences"] = diffs[alg]
    row["speedup"] = row["adjacent_speedup"]
    row["same_best_cost"] = row["adjacent_same_best_cost"]
    row["cost_differences"] = row["adjacent_cost_differences"]
    return row, ms


def table(rows: list[dict]) -> str:
    head = (f"{'case':<18} {'n':>4} | {'full ms':>8} {'p90':>7} {'QPs':>6} | {'adj ms':>7} "
            f"{'p90':>6} {'QPs':>5} | {'speedup':>7} {'same':>6} | {'fwd fail s/i/u':>14} | "
            f"{'steep x':>7} {'same':>6} | {'lit x':>6} {'same':>6}")
    lines = [head, "-" * len(head), "thesis: adjacent ~3x faster, no difference in cost"]
    for r in rows:
        lines.append(
            f"{r['title']:<18} {r['targets']:>4} | {r['full_ms_median']:>8.2f} "
            f"{r['full_ms_p90']:>7.2f} {r['full_qps_mean']:>6.1f} | "
            f"{r['adjacent_ms_median']:>7.2f} {r['adjacent_ms_p90']:>6.2f} "
            f"{r['adjacent_qps_mean']:>5.1f} | "
            f"{r['speedup']:>7.2f} {100 * r['same_best_cost']:>5.1f}% | "
            f"{'/'.join(str(v) for v in r['forward_check_failures_by_class'].values()):>14} | "
            f"{r['adjacent_steepest_speedup']:>7.2f} "
            f"{100 * r['adjacent_steepest_same_best_cost']:>5.1f}% | "
            f"{r['adjacent_literal_speedup']:>6.2f} "
            f"{100 * r['adjacent_literal_same_best_cost']:>5.1f}%")
    return "\n".join(lines)


def plot(rows: list[dict], times: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.5))
    data, labels = [], []
    for r, t in zip(rows, times, strict=True):
        data += [t["full"], t["adjacent"]]
        labels += [f"{r['title']}\nfull", f"{r['title']}\nadjacent"]
    ax.boxplot(data, showfliers=False)
    ax.set_xticks(range(1, len(labels) + 1), labels, rotation=90, fontsize=7)
    ax.set_ylabel("ms per target")
    ax.set_title("Time to enumerate manipulation primitives (cf. thesis Figure 5-2)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def trial(task: dict, stop=None) -> tuple[dict, dict]:
    """One case of Figure 5-2 (a sweep task: {case, limit})."""
    return run_case(task["case"], task["limit"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=CASES)
    parser.add_argument("--limit", type=int, default=None, help="targets per case")
    parser.add_argument("--output", type=Path, default=None,
                        help="summary JSON (default: RESULTS-DIR/primitives_3d.json)")
    add_sweep_arguments(parser, timing=True)
    args = parser.parse_args(argv)
    args.output = args.output or Path(args.results_dir) / "primitives_3d.json"
    tasks = [{"case": name, "limit": args.limit} for name in args.cases]
    done = run_sweep("primitives_3d", tasks, trial, args, timing=True, unit="case")
    rows, times = [r for r, _ in done.results], [t for _, t in done.results]
    print(table(rows))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    plot(rows, times, args.output.with_suffix(".png"))
    meta = {"machine": platform.processor() or platform.machine(),
            "load_average": os.getloadavg(), "python": platform.python_version(),
            "units": "ms per target", "solver": "osqp (Clarabel fallback on failure)",
            "algorithms": {
                "full": "Algorithm 8, every mode (exact pruning by infeasible generator sets)",
                "adjacent": "improved Algorithm 9: target probe, ray-potential pruning of "
                            "super-faces (multiplier test), candidates solved in the order of "
                            "their velocity cost (NNLS projection, exact when feasible) up to "
                            "the first feasible one, 1 level of transparency on the climb from "
                            "Zero, 2 restarts from Zero's super-faces, 1 from the cheapest "
                            "feasible sub-face of V_d's mode, realised modes of improper "
                            "optima, neighbours of the cheapest improper optimum",
                "adjacent_steepest": "steepest ascent over every super-face (reference)",
                "adjacent_literal": "thesis pseudo-code L1609-1622 read literally"},
            "limit": args.limit}
    args.output.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    print(f"wrote {args.output}")
    done.exit_if_interrupted()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
