"""`primitives amp`: the JSON schema and values, --mode, infeasible modes, bad input (exit 2,
one line, no traceback) and the --show replay."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from systems.cli import main as primitives
from tests.replay import position_tracks

P_KEYS = {"mode", "realized_mode", "status", "velocity_cost", "object_velocity",
          "manipulator_forces", "environment_forces"}


def amp(argv: list[str], capsys) -> tuple[int, str, str]:
    code = primitives(["amp", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def check_primitive(p: dict, n_man: int, n_env: int) -> None:
    assert P_KEYS <= set(p)
    assert p["status"] in ("optimal", "infeasible", "failed")
    assert len(p["object_velocity"]) == 6
    assert len(p["manipulator_forces"]) == n_man and len(p["environment_forces"]) == n_env
    assert all(len(f) == 3 for f in p["manipulator_forces"] + p["environment_forces"])
    assert len(p["mode"]) == n_env


@pytest.mark.parametrize("algorithm", ["full", "adjacent"])
def test_point_x_pushes_the_box_sliding(algorithm, capsys):
    # Box 1 + Point X: the finger on the +X face pushes along -x; the best primitive slides
    # the box on all four corners at the target velocity.
    code, out, err = amp(["box1_point_x", "--target", "-1", "0", "0", "0", "0", "0",
                          "--json", "--algorithm", algorithm], capsys)
    assert code == 0 and err == ""
    data = json.loads(out)
    assert {"dimension", "contacts", "modes", "algorithm", "target", "qp_count", "seconds",
            "best", "primitives"} <= set(data)
    assert (data["dimension"], data["contacts"], data["modes"]) == (3, 5, 196)
    assert data["algorithm"] == algorithm and data["target"] == [-1, 0, 0, 0, 0, 0]
    assert set(data["seconds"]) == {"enumerate", "qp", "total"}
    assert data["qp_count"] >= 1
    best = data["best"]
    check_primitive(best, 1, 4)
    assert best["status"] == "optimal" and best["mode"] == best["realized_mode"]
    assert all(t[0] == "0" and t != "000" for t in best["mode"])  # every corner sliding
    np.testing.assert_allclose(best["object_velocity"], [-1, 0, 0, 0, 0, 0], atol=1e-4)
    assert best["velocity_cost"] < 1e-6
    fx, fy, fz = best["manipulator_forces"][0]
    assert fx < 0  # the finger pushes along -x (world frame, newtons)
    total = np.sum(best["environment_forces"], 0) + best["manipulator_forces"][0]
    np.testing.assert_allclose(total, [0, 0, 9.81], atol=1e-4)  # balances gravity (5.31)
    assert data["primitives"][0] == best
    for p in data["primitives"]:
        check_primitive(p, 1, 4)
    costs = [p["velocity_cost"] for p in data["primitives"]]
    assert costs == sorted(costs)


def test_mode_solves_one_mode(capsys):
    code, out, _ = amp(["box1_point_x", "--target", "-1", "0", "0", "0", "0", "0", "--json",
                        "--mode", "000", "000", "000", "000"], capsys)
    assert code == 0
    data = json.loads(out)
    assert data["qp_count"] == 1 and data["algorithm"] == "mode"
    assert len(data["primitives"]) == 1
    p = data["primitives"][0]
    assert p["mode"] == ["000"] * 4 and p["status"] == "optimal"
    np.testing.assert_allclose(p["object_velocity"], np.zeros(6), atol=1e-6)  # sticking
    assert p["velocity_cost"] == pytest.approx(1.0, abs=1e-6)


def test_infeasible_mode_is_reported_with_nulls(capsys):
    # All four corners separating: nothing holds the box up against gravity.
    code, out, _ = amp(["box1_point_x", "--target", "-1", "0", "0", "0", "0", "0", "--json",
                        "--mode", "+", "+", "+", "+"], capsys)
    assert code == 0
    assert "NaN" not in out and "Infinity" not in out
    data = json.loads(out)
    p = data["primitives"][0]
    assert p["status"] == "infeasible" and data["best"] is None
    assert p["velocity_cost"] is None and p["object_velocity"] == [None] * 6


def test_human_table(capsys):
    code, out, _ = amp(["box1_point_x", "--target", "-1", "0", "0", "0", "0", "0"], capsys)
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("box1_point_x: 5 contacts, 196 modes")
    assert "00+ 00+ 00+ 00+" in lines[2] or "optimal" in lines[2]


BAD_ARGS = {
    "nan_target": ["box1_point_x", "--target", "nan", "0", "0", "0", "0", "0"],
    "inf_target": ["box1_point_x", "--target", "inf", "0", "0", "0", "0", "0"],
    "short_target": ["box1_point_x", "--target", "1", "0", "0"],
    "word_target": ["box1_point_x", "--target", "a", "0", "0", "0", "0", "0"],
    "mode_count": ["box1_point_x", "--target", "1", "0", "0", "0", "0", "0", "--mode", "000"],
    "mode_token": ["box1_point_x", "--target", "1", "0", "0", "0", "0", "0", "--mode",
                   "000", "000", "0x0", "000"],
    "algorithm": ["box1_point_x", "--target", "1", "0", "0", "0", "0", "0", "--algorithm",
                  "best"],
    "solver": ["box1_point_x", "--target", "1", "0", "0", "0", "0", "0", "--solver", "gurobi"],
    "no_scene": ["no_such_scene", "--target", "1", "0", "0", "0", "0", "0"],
    "run_scenario": ["box-push", "--target", "1", "0", "0", "0", "0", "0"],
}


@pytest.mark.parametrize("name", sorted(BAD_ARGS))
def test_bad_input_exits_2_with_one_line(name, capsys):
    code, out, err = amp(BAD_ARGS[name], capsys)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    if name.startswith("mode"):
        assert "--mode" in err
    if name.endswith("target") and name != "short_target" and name != "word_target":
        assert "--target" in err


def test_bad_scene_file_exits_2(tmp_path: Path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("mass: .nan\ncontacts: [{point: [0, 0, 0], normal: [0, 0, 1]}]\n")
    code, out, err = amp([str(path), "--target", "1", "0", "0", "0", "0", "0", "--json"],
                         capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"{path}:1: mass:" in err


def test_show_writes_a_replay_with_the_box_moving(tmp_path: Path, capsys):
    code, out, _ = amp(["box1_point_x", "--target", "-1", "0", "0", "0", "0", "0", "--json",
                        "--show", "--output-dir", str(tmp_path)], capsys)
    assert code == 0
    replay = Path(json.loads(out)["replay"])
    assert replay.is_file() and replay.parent.parent == tmp_path
    tracks = position_tracks(replay.read_text())
    box = next(keys for path, keys in tracks.items() if path.endswith("amp/box"))
    first = np.array(box[0][1])
    moved = max(np.linalg.norm(np.array(v) - first) for _, v in box)
    assert moved > 0.5  # the best primitive slides the unit cube ~1 m in its second
    assert any("forces/manipulator_0" in p for p in tracks)
