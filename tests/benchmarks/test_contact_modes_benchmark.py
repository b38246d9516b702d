"""The Table 4.1 benchmark's busy-core option and its 2x-target line."""

from __future__ import annotations

import multiprocessing

from benchmarks.contact_modes import busy_core, targets


def test_busy_core_keeps_one_spinning_child_inside_the_block():
    before = set(multiprocessing.active_children())
    with busy_core(True):
        spinning = set(multiprocessing.active_children()) - before
        assert len(spinning) == 1 and all(p.is_alive() for p in spinning)
    assert not any(p.is_alive() for p in spinning)
    with busy_core(False):
        assert set(multiprocessing.active_children()) == before


def test_targets_names_the_cases_short_of_the_factor():
    results = [{"case": "A", "ratio_cs": 2.5, "ratio_partial": 1.5},
               {"case": "B", "ratio_cs": 3.0, "ratio_partial": 4.0}]
    cs, partial = targets(results).splitlines()
    assert cs == "cs-modes >= 2x the thesis: all cases (lowest 2.50x)"
    assert partial == "partial >= 2x the thesis: short: A 1.50x (lowest 1.50x)"
