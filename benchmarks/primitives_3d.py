"""Thesis Figure 5-2: time to autogenerate manipulation primitives on the 3D Box cases.

    python benchmarks/primitives_3d.py [--cases box1_point_x ...] [--limit N]

For each case of `planning.primitives.cases3d` (9 cases): one target per mode of the box's
environment lattice (196 for Box 1, 228 for Box 2; its interior sample, unit norm in [v; w]),
solved by the full-mode (Algorithm 8) and adjacent-mode (Algorithm 9) searches. Per case: median
and 90th-percentile ms per target, mean QP count, the fraction of targets where both best costs
agree (1e-6 relative, 1e-9 absolute), and best primitives failing the independent forward check
(`planning.primitives.check`). Thesis statements (section 5.6.1, L1635): adjacent is "around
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
from planning.primitives.check import check_primitive

RESULTS = Path(__file__).resolve().parent / "results"


def same_cost(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b)) + 1e-9


def run_case(name: str, limit: int | None) -> tuple[dict, dict]:
    planner = AmpPlanner(case(name))
    targets = mode_targets(planner.lattice)
    if limit:
        targets = targets[np.linspace(0, len(targets) - 1, limit).astype(int)]
    ms = {"full": [], "adjacent": []}
    qps = {"full": [], "adjacent": []}
    same, diffs, failures = 0, [], []
    for i, target in enumerate(tqdm(targets, desc=title(name), leave=False)):
        best = {}
        for alg in ("full", "adjacent"):
            result = planner.plan(target, alg)
            ms[alg].append(result.search.seconds * 1e3)
            qps[alg].append(result.qp_count)
            best[alg] = result.best
        a, b = best["full"].velocity_cost, best["adjacent"].velocity_cost
        if same_cost(a, b):
            same += 1
        else:
            diffs.append({"target": i, "full": a, "adjacent": b, "full_mode": best["full"].mode,
                          "adjacent_mode": best["adjacent"].mode})
        for alg, prim in best.items():
            report = check_primitive(planner.system, prim)
            if not report.ok:
                failures.append({"target": i, "algorithm": alg, "mode": prim.mode,
                                 "messages": report.messages})
    row = {"case": name, "title": title(name), "targets": len(targets),
           "full_ms_median": float(np.median(ms["full"])),
           "full_ms_p90": float(np.percentile(ms["full"], 90)),
           "adjacent_ms_median": float(np.median(ms["adjacent"])),
           "adjacent_ms_p90": float(np.percentile(ms["adjacent"], 90)),
           "full_qps_mean": float(np.mean(qps["full"])),
           "adjacent_qps_mean": float(np.mean(qps["adjacent"])),
           "same_best_cost": same / len(targets), "cost_differences": diffs,
           "forward_check_failures": failures}
    return row, ms


def table(rows: list[dict]) -> str:
    head = (f"{'case':<18} {'n':>4} | {'full ms':>8} {'p90':>7} {'QPs':>6} | {'adj ms':>7} "
            f"{'p90':>6} {'QPs':>5} | {'speedup':>7} {'same':>6} {'fwd fail':>8}")
    lines = [head, "-" * len(head), "thesis: adjacent ~3x faster, no difference in cost"]
    for r in rows:
        lines.append(
            f"{r['title']:<18} {r['targets']:>4} | {r['full_ms_median']:>8.2f} "
            f"{r['full_ms_p90']:>7.2f} {r['full_qps_mean']:>6.1f} | "
            f"{r['adjacent_ms_median']:>7.2f} {r['adjacent_ms_p90']:>6.2f} "
            f"{r['adjacent_qps_mean']:>5.1f} | "
            f"{r['full_ms_median'] / r['adjacent_ms_median']:>7.2f} "
            f"{100 * r['same_best_cost']:>5.1f}% {len(r['forward_check_failures']):>8}")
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=CASES)
    parser.add_argument("--limit", type=int, default=None, help="targets per case")
    parser.add_argument("--output", type=Path, default=RESULTS / "primitives_3d.json")
    args = parser.parse_args(argv)
    rows, times = [], []
    for name in tqdm(args.cases, desc="Figure 5-2", unit="case"):
        row, ms = run_case(name, args.limit)
        rows.append(row)
        times.append(ms)
    print(table(rows))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    plot(rows, times, args.output.with_suffix(".png"))
    meta = {"machine": platform.processor() or platform.machine(),
            "load_average": os.getloadavg(), "python": platform.python_version(),
            "units": "ms per target", "solver": "osqp (Clarabel fallback on failure)"}
    args.output.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2) + "\n")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
