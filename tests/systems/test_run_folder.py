"""Run folders stay inside their output directory, whatever the scenario's name; an output
directory that cannot be made is bad input (exit 2), found before any work starts."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from systems.cli import main
from systems.errors import ScenarioError
from systems.run_folder import check_output_dir, make_run_folder, safe_name


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=40))
def test_any_name_gives_a_child_of_the_output_dir(tmp_path_factory, name):
    root = tmp_path_factory.mktemp("runs")
    folder = make_run_folder(root, name)
    assert folder.parent == root and folder.is_dir()
    assert safe_name(name) in folder.name


@pytest.mark.parametrize(("name", "expected"), [("../../x", "x"), ("a/b", "a-b"), ("..", "run"),
                                                ("/etc/passwd", "etc-passwd")])
def test_names_are_made_safe(name, expected):
    assert safe_name(name) == expected


def test_output_dir_that_is_a_file_is_bad_input(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ScenarioError, match="--output-dir"):
        check_output_dir(blocker / "runs")
    code = main(["modes", "box1", "--show", "--output-dir", str(blocker / "runs")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--output-dir" in err
    code = main(["run", "straight_pull", "--output-dir", str(blocker), "--no-replay"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--output-dir" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_rearrange_replay_goes_under_output_dir(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["rearrange", "separate", "--time-limit", "5", "--replay", "--json"]) in (0, 1)
    (folder,) = (tmp_path / "runs").iterdir()
    assert (folder / "states.gif").is_file() and folder.name.endswith("rearrange-separate")
    assert Path.cwd() == tmp_path
