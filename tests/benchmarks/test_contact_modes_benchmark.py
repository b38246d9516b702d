"""The Table 4.1 benchmark's busy-core option and its 2x-target line."""

from __future__ import annotations

import multiprocessing
import os
import time

from benchmarks.contact_modes import busy_core, median_times, targets


def test_busy_core_keeps_one_spinning_child_inside_the_block():
    before = set(multiprocessing.active_children())
    cpus = os.sched_getaffinity(0)
    with busy_core(True):
        spinning = set(multiprocessing.active_children()) - before
        assert len(spinning) == 1 and all(p.is_alive() for p in spinning)
        if len(cpus) >= 2:  # this process on the first CPU, the spinner on the last
            assert os.sched_getaffinity(0) == {min(cpus)}
            assert os.sched_getaffinity(next(iter(spinning)).pid) == {max(cpus)}
    assert not any(p.is_alive() for p in spinning)
    assert os.sched_getaffinity(0) == cpus
    with busy_core(False):
        assert set(multiprocessing.active_children()) == before


def test_targets_names_the_cases_short_of_the_factor():
    results = [{"case": "A", "ratio_cs": 2.5, "ratio_partial": 1.5, "ratio_cs_cpu": 2.6,
                "ratio_partial_cpu": 2.1},
               {"case": "B", "ratio_cs": 3.0, "ratio_partial": 4.0, "ratio_cs_cpu": 1.9,
                "ratio_partial_cpu": 4.1}]
    cs, partial, cs_cpu, partial_cpu = targets(results).splitlines()
    assert cs == "cs-modes (wall) >= 2x the thesis: all cases (lowest 2.50x)"
    assert partial == "partial (wall) >= 2x the thesis: short: A 1.50x (lowest 1.50x)"
    assert cs_cpu == "cs-modes (CPU) >= 2x the thesis: short: B 1.90x (lowest 1.90x)"
    assert partial_cpu == "partial (CPU) >= 2x the thesis: all cases (lowest 2.10x)"


def test_median_times_separate_wall_from_cpu_time():
    wall, cpu, result = median_times(lambda: time.sleep(0.004) or "done", budget=0.0)
    assert result == "done"
    assert wall >= 0.004 and cpu < 0.002  # sleeping is wall time, not CPU time
