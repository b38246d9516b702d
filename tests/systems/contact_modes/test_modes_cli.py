"""`primitives modes`: JSON schema and counts, bad scene files, the Meshcat replay."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from systems.cli import main as primitives
from tests.replay import commands


def run_cli(argv: list[str], capsys) -> tuple[int, str, str]:
    code = primitives(["modes", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize(("scene", "d", "n", "n_cs", "n_modes"),
                         [("box1", 6, 4, 10, 196), ("box2", 6, 8, 46, 228),
                          ("box3", 6, 12, 136, 136), ("box1_points", 6, 4, 10, 196),
                          ("planar_box_rows", 3, 2, 4, 10)])
def test_json_schema_and_counts(scene, d, n, n_cs, n_modes, capsys):
    code, out, err = run_cli([scene, "--json"], capsys)
    assert code == 0 and err == ""
    data = json.loads(out)
    assert {"dimension", "contacts", "cs_modes", "modes", "mode_list", "seconds"} <= set(data)
    assert (data["dimension"], data["contacts"], data["cs_modes"], data["modes"]) == (
        d, n, n_cs, n_modes)
    assert len(data["mode_list"]) == n_modes
    assert all(len(m) == n for m in data["mode_list"])
    k = 1 if scene.startswith("planar") else 2
    assert {t for m in data["mode_list"] for t in m} <= {"+"} | {
        "0" + a + b for a in "+0-" for b in ("+0-" if k == 2 else [""])}
    assert set(data["seconds"]) >= {"load", "rows", "cs_modes", "modes"}


def test_methods_and_tangent_planes_agree(capsys):
    results = {}
    for method in ("partial", "zonotope", "brute-force"):
        code, out, _ = run_cli(["box1_points", "--json", "--method", method,
                                "--tangent-planes", "1"], capsys)
        assert code == 0
        results[method] = json.loads(out)
    modes = [sorted(map(tuple, r["mode_list"])) for r in results.values()]
    assert modes[0] == modes[1] == modes[2]
    assert all(len(t) <= 2 for m in modes[0] for t in m)


BAD_SCENES = {
    "unknown_field.yaml": "dimension: 3\ncontcts: []\n",
    "not_yaml.yaml": "contacts: [\n",
    "empty_kind.yaml": "dimension: 3\n",
    "two_kinds.yaml": ("normal_rows: [[1, 0, 0]]\n"
                       "contacts: [{point: [0, 0, 0], normal: [0, 0, 1]}]\n"),
    "short_point.yaml": "contacts: [{point: [0, 0], normal: [0, 0, 1]}]\n",
    "zero_normal.yaml": "contacts: [{point: [0, 0, 0], normal: [0, 0, 0]}]\n",
    "ragged.yaml": "normal_rows: [[1, 0, 0], [1, 0]]\n",
    "negative_gap.yaml": "contacts: [{point: [0, 0, 0], normal: [0, 0, 1], gap: -1}]\n",
    "bad_type.yaml": "dimension: three\ncontacts: []\n",
    "missing_model.yaml": "directives:\n- add_model: {name: x, file: nowhere.sdf}\n",
    "bad_joint.yaml": ("directives:\n- add_model: {name: cube, file: "
                       "package://primitives/contact_modes/cube.sdf}\nlocked_joints: [nope]\n"),
}


@pytest.mark.parametrize("name", sorted(BAD_SCENES))
def test_bad_scene_files_exit_2_with_one_line(name, tmp_path: Path, capsys):
    path = tmp_path / name
    path.write_text(BAD_SCENES[name])
    code, out, err = run_cli([str(path), "--json"], capsys)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and name in err


def test_missing_scene_file(capsys):
    code, _, err = run_cli(["no_such_scene.yaml"], capsys)
    assert code == 2 and err.startswith("error: no_such_scene.yaml") and err.count("\n") == 1


def test_show_writes_a_recorded_replay(tmp_path: Path, capsys):
    code, out, _ = run_cli(["box1", "--json", "--show", "--output-dir", str(tmp_path)], capsys)
    assert code == 0
    replay = Path(json.loads(out)["replay"])
    assert replay.name == "replay.html" and replay.parent.parent == tmp_path
    assert "-modes-box1" in replay.parent.name
    animations = [c for c in commands(replay.read_text()) if c.get("type") == "set_animation"]
    assert animations
    tracks = {(a["path"], t["name"]): t["keys"] for a in animations[0]["animations"]
              for t in a["clip"]["tracks"]}
    def keys(kind, track):
        return next(v for (path, name), v in tracks.items()
                    if path.endswith(f"/modes/c0/{kind}") and name == track)

    # Each mode moves the arrow of c0's state and sets the visibility of both arrows.
    assert len(keys("contacting", ".position")) + len(keys("separating", ".position")) == 196
    assert len(keys("contacting", ".visible")) == len(keys("separating", ".visible")) == 196
    assert any(k["value"] for k in keys("separating", ".visible"))


def test_primitives_console_command_runs_modes(capsys):
    from systems.cli import main

    assert main(["modes", "box1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["cs_modes"], out["modes"]) == (10, 196)
