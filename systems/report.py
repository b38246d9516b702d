"""`primitives report [--output DIR]`: one page of every thesis table beside this project's
latest results (`benchmarks/results/`), with plots and links to the latest replays.

`DIR/index.html` (default `report/`) is self-contained: the plots are PNGs embedded as data
URIs and there is no script, so it plays offline. Each section gives the machine, date and
trial counts of its results, and says plainly which rows are missing or below the thesis.
The thesis' numbers come from `benchmarks.thesis_numbers` (the benchmarks' own source).
"""

from __future__ import annotations

import argparse
import base64
import datetime as dt
import html
import io
import json
import math
import os
import platform
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

from systems.paths import BENCHMARKS_DIR, REPO
from systems.sweep import stored_lines

HELP = "write one HTML page of every thesis table beside the latest benchmark results"
DESCRIPTION = ("Write DIR/index.html (default report/): the thesis' tables beside the results "
               "in benchmarks/results/, plots, machine / date / trial counts, and links to the "
               "latest replays under runs/. Plays offline.")
BELOW = "below the thesis"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--output", type=Path, default=Path("report"),
                        help="folder of index.html (default: report)")
    parser.add_argument("--results", type=Path, default=BENCHMARKS_DIR / "results",
                        help="the benchmarks' results folder (default: benchmarks/results)")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="run folders whose replays to link (default: runs)")
    parser.add_argument("--replays", type=int, default=10,
                        help="how many of the latest replays to link (default 10)")


def run(args: argparse.Namespace) -> int:
    path = build_report(args.results, args.output, args.runs, args.replays)
    print(f"wrote {path}")
    return 0


def _thesis():
    if str(REPO) not in sys.path:
        sys.path.insert(0, str(REPO))
    from benchmarks import thesis_numbers

    return thesis_numbers


# ---------------------------------------------------------------------------- the page parts

CSS = """
body { font-family: sans-serif; margin: 24px; color: #222; max-width: 1200px; }
h1 { font-size: 24px; } h2 { margin-top: 36px; border-bottom: 2px solid #888; }
table { border-collapse: collapse; margin: 8px 0 12px 0; font-size: 13px; }
th { background: #cfe0f5; padding: 4px 8px; border: 1px solid #9ab; text-align: left; }
td { padding: 3px 8px; border: 1px solid #ccc; text-align: right; }
td.l { text-align: left; }
tr.below td { background: #fbe3e4; }
tr.missing td { background: #eeeeee; color: #666; }
.note { color: #444; font-size: 13px; }
.missing-box { background: #eeeeee; border-left: 6px solid #999; padding: 8px 12px; }
.below-box { background: #fbe3e4; border-left: 6px solid #c33; padding: 8px 12px; }
.meta { font-size: 12px; color: #555; }
img.plot { max-width: 100%; border: 1px solid #ddd; margin: 6px 0; }
"""


def _e(value) -> str:
    return html.escape(str(value))


def _table(head: list[str], rows: list[tuple[list, str]]) -> str:
    """rows: (cells, css class); the first cell is left-aligned."""
    out = ["<table><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>"]
    for cells, cls in rows:
        tds = "".join(f'<td class="l">{_e(c)}</td>' if i == 0 else f"<td>{_e(c)}</td>"
                      for i, c in enumerate(cells))
        out.append(f'<tr class="{cls}">{tds}</tr>')
    return "\n".join(out) + "</table>"


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    import matplotlib.pyplot as plt

    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    return f'<img class="plot" alt="plot" src="data:image/png;base64,{data}">'


def _embed_file(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<img class="plot" alt="{_e(path.name)}" src="data:image/png;base64,{data}">'


def _pm(pair) -> str:
    return "-" if pair is None else f"{pair[0]:.3f} ± {pair[1]:.3f}"


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _git_date(path: Path) -> str | None:
    try:
        out = subprocess.run(["git", "log", "-1", "--format=%cI", "--", str(path)], cwd=REPO,
                             capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return out or None


def provenance(results: Path, summary: str, lines: str | None, meta: dict | None = None,
               trials: str = "") -> str:
    """Machine, date and trial counts of one benchmark's results."""
    path = results / summary
    stored = stored_lines(results / lines) if lines else []
    machines = sorted({f"{ln['machine'].get('host')} ({ln['machine'].get('cpus')} CPUs, "
                       f"{ln['machine'].get('processor')})" for ln in stored
                       if isinstance(ln.get("machine"), dict)})
    if machines:
        where = ", ".join(machines)
    elif meta and meta.get("machine"):
        where = str(meta["machine"])
    else:
        where = "not recorded (the README: this 2-core machine)"
    if stored:
        date = max(ln.get("finished", "") for ln in stored) + " (last trial)"
    else:
        date = _git_date(path) or dt.datetime.fromtimestamp(
            path.stat().st_mtime, dt.UTC).isoformat(timespec="seconds")
        date += " (file)"
    extra = f"; {len(stored)} trial lines in {lines}" if stored else ""
    return (f'<p class="meta">results: {_e(summary)}; machine: {_e(where)}; date: {_e(date)}; '
            f"trials: {_e(trials)}{_e(extra)}</p>")


def _missing(name: str, bench: str) -> str:
    return (f'<p class="missing-box">Missing: no results in {_e(name)}. Run '
            f"<code>primitives bench {_e(bench)}</code>.</p>")


def _verdict(below: list[str], missing: list[str], word: str = BELOW) -> str:
    parts = []
    if missing:
        parts.append(f'<p class="missing-box">Rows missing: {_e(", ".join(missing))}.</p>')
    if below:
        parts.append(f'<p class="below-box">Rows {word}: {_e(", ".join(below))}.</p>')
    if not parts:
        parts.append('<p class="note">Every row of the thesis is here and none is below it.</p>')
    return "\n".join(parts)


# ---------------------------------------------------------------------------- the sections

def section_2_1(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "pulling_bounds.json")
    head = "<h2>Table 2.1: distance to convergence of the pulling bounds</h2>"
    if not data:
        return head + _missing("pulling_bounds.json", "pulling_bounds"), ["Table 2.1"]
    rows = {(r["set"], r["bound"]): r for r in data.get("rows", [])}
    table, below, missing = [], [], []
    for key, ref in thesis.TABLE_2_1.items():
        r = rows.get(key)
        name = f"{key[0]} {key[1]}"
        if r is None:
            missing.append(name)
            table.append(([key[0], key[1], "-", _pm(ref[0]), "-", _pm(ref[1]), "-"], "missing"))
            continue
        gaps = [100 * (r[k][0] - ref[i][0]) / ref[i][0] for i, k in enumerate(("upper", "lower"))]
        off = max(abs(g) for g in gaps) > 10
        if off:
            below.append(name)
        table.append(([key[0], key[1], _pm(r["upper"]), _pm(ref[0]), _pm(r["lower"]),
                       _pm(ref[1]), " / ".join(f"{g:+.0f}%" for g in gaps)],
                      "below" if off else ""))
    cases = data.get("cases", {})
    body = [head, provenance(results, "pulling_bounds.json", "pulling_bounds.jsonl",
                             trials=", ".join(f"{k} {v} cases" for k, v in cases.items())
                             + (" (quick)" if data.get("quick") else "")),
            '<p class="note">Metres, mean ± std. A row is marked when a mean is more than 10% '
            "from the thesis' (this table reproduces a computation: farther is worse).</p>",
            _table(["set", "bound", "upper", "upper, thesis", "lower", "lower, thesis",
                    "gap upper / lower"], table),
            _verdict(below, missing, "more than 10% from the thesis"), _plot_2_3(rows, thesis)]
    return "\n".join(body), [f"Table 2.1 {m}" for m in missing]


def _plot_2_3(rows: dict, thesis) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    keys = [k for k in thesis.TABLE_2_1 if k in rows]
    if not keys:
        return ""
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), sharey=False)
    x = np.arange(len(keys))
    for ax, (i, side) in zip(axes, enumerate(("upper", "lower")), strict=True):
        ours = [rows[k][side] for k in keys]
        ref = [thesis.TABLE_2_1[k][i] for k in keys]
        ax.bar(x - 0.2, [o[0] for o in ours], 0.4, yerr=[o[1] for o in ours], label="ours",
               color="#1f77b4", capsize=2)
        ax.bar(x + 0.2, [r[0] for r in ref], 0.4, yerr=[r[1] for r in ref], label="thesis",
               color="#ff7f0e", capsize=2)
        ax.set_xticks(x, [f"{k[0]}\n{k[1]}" for k in keys], fontsize=7)
        ax.set_ylabel("distance to convergence (m)")
        ax.set_title(f"{side} bound (cf. thesis Figure 2-3)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return _png(fig)


def section_2_6_2(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "pulling_experiment.json")
    head = "<h2>Section 2.6.2: the robotic pulling experiment</h2>"
    if not data:
        return head + _missing("pulling_experiment.json", "pulling_experiment"), ["2.6.2"]
    ref = thesis.PULLING_EXPERIMENT
    table, below = [], []
    for key, label in (("position_error_mm", "position error (mm)"),
                       ("orientation_error_deg", "orientation error (deg)")):
        ours = data.get(key)
        worse = ours is None or ours[0] > ref[key][0]
        if worse:
            below.append(label)
        table.append(([label, "-" if ours is None else f"{ours[0]:.2f} ± {ours[1]:.2f}",
                       f"{ref[key][0]:.2f} ± {ref[key][1]:.2f}"], "below" if worse else ""))
    ours_d = data["discarded"] / max(1, data["trials"])
    worse = ours_d > ref["discarded"] / ref["trials"]
    if worse:
        below.append("discarded")
    table.append((["discarded", f"{data['discarded']} of {data['trials']}",
                   f"{ref['discarded']} of {ref['trials']}"], "below" if worse else ""))
    missing = [] if data["trials"] >= ref["trials"] else [
        f"{ref['trials'] - data['trials']} of the thesis' {ref['trials']} trials"]
    body = [head, provenance(results, "pulling_experiment.json", "pulling_experiment.jsonl",
                             trials=f"{data['trials']} (thesis {ref['trials']})"),
            '<p class="note">Errors of the true final pose, mean ± std; the thesis ran the ABB '
            "arm, this project the Drake world. Below: a larger mean error.</p>",
            _table(["", "ours", "thesis"], table), _verdict(below, missing),
            _plot_2_6(data.get("rows", []))]
    return "\n".join(body), []


def _plot_2_6(rows: list[dict]) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kept = [r for r in rows if not r.get("discarded")]
    if not kept:
        return ""
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.2))
    for r in rows:
        (x0, y0, _), (x1, y1, _) = r["start"], r["goal"]
        a.annotate("", (x1, y1), (x0, y0), arrowprops={
            "arrowstyle": "->", "color": "#999999" if r.get("discarded") else "#1f77b4",
            "lw": 0.8})
        a.plot([x0], [y0], ".", color="#2ca02c", ms=4)
    a.set_aspect("equal")
    a.autoscale()
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_title("pulls: start -> goal (grey: discarded; cf. thesis Figure 2-6)")
    b.scatter([r["position_error_mm"] for r in kept], [r["orientation_error_deg"] for r in kept],
              color="#1f77b4", s=14)
    b.set_xlabel("position error (mm)")
    b.set_ylabel("orientation error (deg)")
    b.set_title("final errors per trial")
    fig.tight_layout()
    return _png(fig)


def section_3_2_3_3(results: Path, thesis) -> tuple[str, list[str]]:
    body = ["<h2>Tables 3.2 (ILS) and 3.3 (epsilon-greedy): push rearrangement</h2>"]
    lost = []
    lines = stored_lines(results / "rearrangement.jsonl")
    for method, table_name in (("ils", "Table 3.2"), ("egreedy", "Table 3.3")):
        data = _read(results / f"rearrangement-{method}.json")
        body.append(f"<h3>{table_name}: {method}</h3>")
        if not data:
            body.append(_missing(f"rearrangement-{method}.json",
                                 f"rearrangement --method {method}"))
            lost.append(table_name)
            continue
        rows = {r["problem"]: r for r in data.get("rows", [])}
        table, below, missing = [], [], []
        for problem, ref in thesis.TABLES_3_2_3_3[method].items():
            r = rows.get(problem)
            if r is None:
                missing.append(problem)
                table.append(([problem, "-", "-", "-", f"{ref[0]:g}%", f"{ref[1]}% ± {ref[2]}%",
                               "-"], "missing"))
                continue
            worse = 100 * r["success_rate"] < ref[1]
            if worse:
                below.append(problem)
            table.append(([problem, f"{r['trials']} ({thesis.TABLES_3_2_3_3_TRIALS[problem]})",
                           f"{100 * r['fraction_at_goal']:.2f}%",
                           f"{100 * r['success_rate']:.0f}% ± {100 * r['success_stderr']:.0f}%",
                           f"{ref[0]:g}%", f"{ref[1]}% ± {ref[2]}%",
                           f"{r['mean_seconds']:.1f} / {r['time_limit']:g}"],
                          "below" if worse else ""))
        n = sum(r["trials"] for r in rows.values())
        body += [provenance(results, f"rearrangement-{method}.json", None,
                            trials=f"{n} over {len(rows)} problems"),
                 _table(["problem", "trials (thesis)", "at goal", "success", "thesis at goal",
                         "thesis success", "mean s / limit"], table),
                 _verdict(below, missing)]
    body.append('<p class="note">Below: a success rate under the thesis\'. Each trial plans '
                "within a wall-clock limit.</p>")
    body.append(_plot_rearrangement(results, lines))
    return "\n".join(body), lost


def _plot_rearrangement(results: Path, lines: list[dict]) -> str:
    """Success over time: the fraction of trials solved within t seconds, per problem."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8))
    drew = False
    for ax, method in zip(axes, ("ils", "egreedy"), strict=True):
        per: dict[str, list] = {}
        for ln in lines:
            if ln.get("task", {}).get("method") == method:
                per.setdefault(ln["task"]["problem"], []).append(ln["result"])
        data = _read(results / f"rearrangement-{method}.json") or {}
        if per:
            for problem, outs in per.items():
                t = np.sort([o[2] for o in outs if o[0]])
                ax.step(np.concatenate([[0], t]), np.arange(len(t) + 1) / len(outs),
                        where="post", label=f"{problem} ({len(outs)})")
            ax.set_xscale("symlog", linthresh=1)
            ax.set_xlabel("planning time (s)")
            note = "from the trial lines"
        elif data.get("rows"):
            for r in data["rows"]:
                ax.plot([0, r["mean_seconds"], r["time_limit"]],
                        [0, r["success_rate"], r["success_rate"]], marker="o",
                        label=r["problem"])
            ax.set_xscale("symlog", linthresh=1)
            ax.set_xlabel("time (s): mean planning time, then the limit")
            note = "summary only (no trial lines)"
        else:
            ax.text(0.5, 0.5, "no results", ha="center", transform=ax.transAxes)
            note = "missing"
        drew = drew or bool(per or data.get("rows"))
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("fraction of trials solved")
        ax.set_title(f"{method}: success over time ({note})", fontsize=10)
        if per or data.get("rows"):
            ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig) if drew else ""


def section_3_4(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "closed-loop.json")
    head = "<h2>Table 3.4: rearrangement closed loop</h2>"
    if not data:
        return head + _missing("closed-loop.json", "closed_loop"), ["Table 3.4"]
    rows = {r["problem"]: r for r in data.get("rows", [])}
    table, below, missing = [], [], []
    for problem in [*thesis.TABLE_3_4, *[p for p in rows if p not in thesis.TABLE_3_4]]:
        ref = thesis.TABLE_3_4.get(problem.removesuffix("-ils").removesuffix("-receding"))
        r = rows.get(problem)
        if r is None:
            missing.append(problem)
            table.append(([problem, "-", "-", "-", f"{ref[0]:g}%", f"{ref[1]} / 5", "-"],
                          "missing"))
            continue
        worse = ref is not None and (100 * r["fraction_at_goal"] < ref[0]
                                     or r["success_rate"] < ref[1] / thesis.TABLE_3_4_TRIALS)
        if worse:
            below.append(problem)
        table.append(([problem, r["trials"], f"{100 * r['fraction_at_goal']:.2f}%",
                       f"{r['successes']} / {r['trials']}",
                       "-" if ref is None else f"{ref[0]:g}%",
                       "-" if ref is None else f"{ref[1]} / {thesis.TABLE_3_4_TRIALS}",
                       f"{r['mean_pushes']:.0f}"], "below" if worse else ""))
    n = sum(r["trials"] for r in rows.values())
    body = [head, provenance(results, "closed-loop.json", "closed_loop.jsonl",
                             trials=f"{n} (thesis {thesis.TABLE_3_4_TRIALS} per problem)"),
            '<p class="note">Below: fewer objects at goal or a lower success rate than the '
            "thesis' hardware runs. word-icra-ils is this project's variant (no thesis row).</p>",
            _table(["problem", "trials", "at goal", "successes", "thesis at goal",
                    "thesis successes", "pushes"], table), _verdict(below, missing)]
    return "\n".join(body), []


def section_4_1(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "contact_modes.json")
    head = "<h2>Table 4.1: contact-mode enumeration</h2>"
    if not data:
        return head + _missing("contact_modes.json", "contact_modes"), ["Table 4.1"]
    cases = {c["case"]: c for c in data.get("cases", [])}
    table, below, missing = [], [], []

    def ms(v):
        return "skipped" if v is None else f"{v:.3f}"

    for name, (t_cs, t_zono, t_partial) in thesis.TABLE_4_1_MS.items():
        c = cases.get(name)
        if c is None:
            missing.append(name)
            table.append(([name, "-", "-", "-", "-", f"{t_cs}", "-", f"{t_partial}", "-",
                           f"{t_zono}"], "missing"))
            continue
        slow = [k for k in ("cs", "partial", "zonotope")
                if c.get(f"ratio_{k}") is not None and c[f"ratio_{k}"] < 1]
        if slow:
            below.append(f"{name} ({', '.join(slow)})")
        table.append(([name, c["d"], c["contacts"], c["cs_modes"], c["modes"],
                       f"{c['cs_ms']:.3f} ({t_cs})", f"{c['ratio_cs']:.2f}x",
                       f"{c['partial_ms']:.3f} ({t_partial})", f"{c['ratio_partial']:.2f}x",
                       f"{ms(c.get('zonotope_ms'))} ({t_zono})"], "below" if slow else ""))
    meta = data.get("meta", {})
    body = [head, provenance(results, "contact_modes.json", "contact_modes.jsonl", meta,
                             trials=f"{len(cases)} cases, {meta.get('timing', '')}"),
            '<p class="note">ms, ours (thesis: C++ on a 16-thread i7-7820X); ratio = thesis / '
            "ours (&gt; 1: faster here). Below: slower than the thesis in some column. Timings "
            "taken with more than one worker are not comparable.</p>".replace("&gt;", ">"),
            _table(["case", "d", "contacts", "cs-modes", "modes", "cs ms (thesis)", "cs x",
                    "partial ms (thesis)", "partial x", "zonotope ms (thesis)"], table),
            _verdict(below, missing), _plot_4_1(cases, thesis)]
    return "\n".join(body), []


def _plot_4_1(cases: dict, thesis) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = [n for n in thesis.TABLE_4_1_MS if n in cases]
    if not names:
        return ""
    fig, ax = plt.subplots(figsize=(10, 3.8))
    x = np.arange(len(names))
    for k, (key, color) in enumerate((("cs", "#1f77b4"), ("partial", "#2ca02c"),
                                      ("zonotope", "#d62728"))):
        vals = [cases[n].get(f"ratio_{key}") or math.nan for n in names]
        ax.bar(x + (k - 1) * 0.27, vals, 0.27, label=key, color=color)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")
    ax.set_xticks(x, names)
    ax.set_ylabel("thesis time / our time")
    ax.set_title("Table 4.1 ratios (> 1: faster than the thesis)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _png(fig)


def section_5_2(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "primitives_3d.json")
    head = "<h2>Figure 5-2: time to autogenerate manipulation primitives (3D Box cases)</h2>"
    if not data:
        return head + _missing("primitives_3d.json", "primitives_3d"), ["Figure 5-2"]
    ref = thesis.FIGURE_5_2
    table, below = [], []
    for r in data.get("rows", []):
        speedup = r["full_ms_median"] / r["adjacent_ms_median"]
        failures = r.get("forward_check_failures", [])
        worse = speedup < ref["speedup"] or r["same_best_cost"] < ref["same_best_cost"]
        if worse:
            below.append(r["case"])
        table.append(([r["case"], r["targets"], f"{r['full_ms_median']:.2f}",
                       f"{r['adjacent_ms_median']:.2f}", f"{speedup:.2f}x",
                       f"{r['full_qps_mean']:.1f}", f"{r['adjacent_qps_mean']:.1f}",
                       f"{100 * r['same_best_cost']:.1f}%",
                       len(failures) if isinstance(failures, list) else failures],
                      "below" if worse else ""))
    meta = data.get("meta", {})
    n = sum(r["targets"] for r in data.get("rows", []))
    body = [head, provenance(results, "primitives_3d.json", "primitives_3d.jsonl", meta,
                             trials=f"{n} targets over {len(table)} cases"),
            '<p class="note">ms per target (median). The thesis: the adjacent-mode search is '
            f"\"around {ref['speedup']:g}x faster\" than the full-mode search with \"no "
            "difference in optimal cost\". Below: a speed-up under 3x or a best cost that "
            "differs on some target.</p>",
            _table(["case", "targets", "full ms", "adjacent ms", "speed-up", "full QPs",
                    "adjacent QPs", "same best cost", "forward-check failures"], table),
            _verdict(below, []), _plot_5_2(data.get("rows", []))]
    png = results / "primitives_3d.png"
    if png.is_file():
        body += ['<p class="note">The benchmark\'s own box plot:</p>', _embed_file(png)]
    return "\n".join(body), []


def _plot_5_2(rows: list[dict]) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    if not rows:
        return ""
    fig, ax = plt.subplots(figsize=(10, 3.8))
    x = np.arange(len(rows))
    ax.bar(x - 0.2, [r["full_ms_median"] for r in rows], 0.4, label="full", color="#1f77b4")
    ax.bar(x + 0.2, [r["adjacent_ms_median"] for r in rows], 0.4, label="adjacent",
           color="#ff7f0e")
    ax.set_xticks(x, [r.get("title", r["case"]) for r in rows], rotation=30, fontsize=7,
                  ha="right")
    ax.set_ylabel("median ms per target")
    ax.set_title("Figure 5-2: full vs adjacent mode search")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _png(fig)


def section_5_6(results: Path, thesis) -> tuple[str, list[str]]:
    """Sections 5.6.3-5.6.5: Maze, Narrow Passage, Lift and Flip (planning in 2D)."""
    head = "<h2>Sections 5.6.3-5.6.5: Maze, Narrow Passage, Lift and Flip</h2>"
    data = _read(results / "primitives_2d.json")
    if not data:
        return head + _missing("primitives_2d.json", "primitives_2d"), ["5.6.3-5.6.5"]
    rows, flagged = [], []
    for r in data.get("rows", []):
        ref = r.get("thesis") or {}
        below = (ref.get("successes") is not None and ref.get("trials") == r["trials"]
                 and r["successes"] < ref["successes"])
        slower = any(ref.get(k) is not None and r.get(k) is not None and r[k] > ref[k]
                     for k in ("median_seconds", "mean_seconds"))
        if below or slower:
            flagged.append(f"5.6 {r['problem']}")
        thesis_cell = ", ".join(f"{k.replace('_seconds', ' s')} {v}" for k, v in ref.items())
        drake = r.get("drake") or r.get("drake_final_error")  # older files: the dict there
        drake_cell = ("not executed" if not isinstance(drake, dict) else
                      f"goal met {drake.get('goal_met')}/{drake.get('executed')}, median "
                      f"{drake.get('median_position_error_from_plan', math.nan):.2f} from the plan")
        rows.append(([r["problem"], r["trials"], r["successes"],
                      f"{r['median_seconds']:.2f}", f"{r['mean_seconds']:.2f}", thesis_cell,
                      drake_cell],
                     "below" if below or slower else ""))
    body = [head, provenance(results, "primitives_2d.json", "primitives_2d.jsonl", data),
            _table(["problem", "trials", "solved", "median s", "mean s", "thesis",
                    "Drake execution error"], rows),
            '<p class="note">The problems\' layouts and RRT parameters are this project\'s '
            "(the thesis gives none); every plan is executed open loop in Drake (Lift and "
            "Flip in the vertical x-z plane).</p>",
            _verdict(flagged, [])]
    return "\n".join(body), []


def section_hardware(results: Path, thesis) -> tuple[str, list[str]]:
    data = _read(results / "hardware_loop.json")
    head = "<h2>Hardware loop over the emulators (this project's; no thesis table)</h2>"
    if not data:
        return head + _missing("hardware_loop.json", "hardware_loop"), []
    rows = []
    for run in ("simulated", "hil", "hil_faults", "kill"):
        r = data.get(run) or {}
        err = r.get("pull_error_m")
        period = (r.get("bridge_send_period") or {}).get("p99_ms")
        rows.append(([run, "-" if err is None else f"{1000 * err:.2f}",
                      r.get("stop_reason", "-") or "-",
                      "-" if period is None else f"{period:.2f}"], ""))
    det = data.get("feedback_loss_detection_s")
    body = [head, provenance(results, "hardware_loop.json", "hardware_loop.jsonl",
                             {"machine": data.get("machine")}, trials="4 runs"),
            _table(["run", "pull error (mm)", "stop reason", "reply period p99 (ms)"], rows),
            f'<p class="note">feedback loss detected after '
            f"{'-' if det is None else f'{det:.3f} s'}.</p>"]
    return "\n".join(body), []


def section_replays(runs: Path, output: Path, count: int) -> str:
    head = "<h2>Replays of the latest runs</h2>"
    replays = sorted(runs.glob("*/replay.html"), key=lambda p: p.parent.name)[-count:]
    if not replays:
        return head + (f'<p class="missing-box">No replays under {_e(runs)} (a run writes '
                       "RUN/replay.html; <code>primitives run</code>).</p>")
    items = []
    for path in reversed(replays):
        link = os.path.relpath(path.resolve(), output.resolve())
        items.append(f'<li><a href="{_e(link)}">{_e(path.parent.name)}</a></li>')
    return head + f"<ul>{''.join(items)}</ul>"


SECTIONS: list[Callable[[Path, object], tuple[str, list[str]]]] = [
    section_2_1, section_2_6_2, section_3_2_3_3, section_3_4, section_4_1, section_5_2,
    section_5_6, section_hardware]


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO,
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def build_report(results: Path, output: Path, runs: Path = Path("runs"),
                 replays: int = 10) -> Path:
    """Writes `output/index.html` from the results folder (missing benchmarks said so)."""
    import matplotlib

    matplotlib.use("Agg")
    thesis = _thesis()
    parts, missing = [], []
    for section in SECTIONS:
        text, lost = section(results, thesis)
        parts.append(f"<section>{text}</section>")
        missing += lost
    now = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    summary = (f'<p class="missing-box">Missing or not yet supported: {_e(", ".join(missing))}.'
               "</p>" if missing else '<p class="note">Every table has results.</p>')
    page = (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">"
            f"<title>Robotic Manipulation Primitives: results against the thesis</title>"
            f"<style>{CSS}</style></head><body>"
            "<h1>Robotic Manipulation Primitives: results against the thesis</h1>"
            f'<p class="meta">built {_e(now)} on {_e(platform.node())} '
            f"({os.cpu_count()} CPUs) from {_e(results)} at commit {_e(_commit())}</p>"
            f"{summary}\n" + "\n".join(parts) + section_replays(runs, output, replays)
            + "</body></html>\n")
    output.mkdir(parents=True, exist_ok=True)
    path = output / "index.html"
    path.write_text(page)
    return path
