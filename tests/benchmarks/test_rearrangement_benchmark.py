"""The rearrangement benchmark keeps the rows of problems it did not run."""

import json
from pathlib import Path

import pytest

from benchmarks import rearrangement as bench


def _row(problem: str, rate: float) -> dict:
    return {"problem": problem, "trials": 10, "success_rate": rate, "success_stderr": 0.0,
            "fraction_at_goal": rate, "time_limit": 20.0, "mean_seconds": 1.0}


def test_merge_replaces_only_the_rows_run():
    old = [_row("singulate", 1.0), _row("character", 0.5), _row("sorting-24", 0.9)]
    merged = bench.merge_rows(old, [_row("character", 0.97), _row("character-a", 1.0)])
    assert [r["problem"] for r in merged] == ["singulate", "character", "sorting-24",
                                             "character-a"]
    assert merged[1]["success_rate"] == 0.97
    assert merged[0] == old[0] and merged[2] == old[2]


def test_partial_run_keeps_the_other_rows(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    out = tmp_path / "rearrangement-ils.json"
    out.write_text(json.dumps({"rows": [_row("singulate", 1.0), _row("separate", 1.0)]}))
    monkeypatch.setattr(bench, "RESULTS", tmp_path)
    monkeypatch.setattr(bench, "run_trial", lambda name, method, trial: (True, 1.0, 0.5, 20.0))
    assert bench.main(["--problems", "separate", "character", "--trials", "2"]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["problem"] for r in rows] == ["singulate", "separate", "character"]
    assert rows[0] == _row("singulate", 1.0)
    assert rows[1]["trials"] == 2 and rows[2]["success_rate"] == 1.0
    assert set(rows[2]) >= {"problem", "trials", "success_rate", "success_stderr",
                            "fraction_at_goal", "time_limit"}


def test_unreadable_results_are_ignored(tmp_path: Path):
    bad = tmp_path / "bad.json"
    bad.write_text("not json")
    assert bench.read_rows(bad) == []
    assert bench.read_rows(tmp_path / "missing.json") == []
