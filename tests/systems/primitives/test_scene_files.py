"""Primitive scene files: the 9 thesis cases equal `planning.primitives.cases3d`, model
scenes, and bad files give one line naming the file, the line and the field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planning.primitives import cases3d
from systems.errors import ScenarioError
from systems.primitives.scene_files import SCENES_DIR, load_scene, resolve_scene_path

FIELDS = ("points", "normals", "friction", "force_max", "gaps", "jacobians", "gravity", "com")


@pytest.mark.parametrize("name", cases3d.CASES)
def test_scene_file_equals_cases3d(name):
    loaded = load_scene(SCENES_DIR / f"{name}.yaml").system
    expected = cases3d.case(name)
    for field in FIELDS:
        np.testing.assert_allclose(getattr(loaded, field), getattr(expected, field),
                                   atol=1e-12, err_msg=f"{name}: {field}")
    assert loaded.kind == expected.kind
    assert (loaded.mass, loaded.tangent_planes) == (expected.mass, expected.tangent_planes)
    np.testing.assert_allclose(loaded.generators(), expected.generators(), atol=1e-12)


def test_model_scene_finds_the_cube_corners(tmp_path: Path):
    path = tmp_path / "cube.yaml"
    path.write_text(
        "body: cube\n"
        "directives:\n"
        "- add_model: {name: cube, file: package://primitives/contact_modes/cube.sdf,\n"
        "              default_free_body_pose: {cube: {translation: [0, 0, 0]}}}\n"
        "- add_model: {name: ground, file: package://primitives/contact_modes/slab.sdf}\n"
        "- add_weld: {parent: world, child: ground::slab, X_PC: {translation: [0, 0, -1.0]}}\n")
    system = load_scene(path).system
    assert system.kind == ("environment",) * 4
    np.testing.assert_allclose(np.sort(system.points[:, 2]), [-0.5] * 4, atol=1e-9)
    np.testing.assert_allclose(system.normals, np.tile([0, 0, 1.0], (4, 1)), atol=1e-9)


def test_run_scenarios_are_not_scenes():
    with pytest.raises(ScenarioError, match="primitive_task: this is a run scenario"):
        load_scene(resolve_scene_path("box-push"))


CONTACT = "{point: [0, 0, -0.5], normal: [0, 0, 1], kind: environment, friction: 0.3}"
BAD = {
    "unknown_field.yaml": (f"contacts: [{CONTACT}]\nmas: 1\n", "mas"),
    "nan_mass.yaml": (f"mass: .nan\ncontacts: [{CONTACT}]\n", "mass"),
    "negative_mass.yaml": (f"mass: -1\ncontacts: [{CONTACT}]\n", "mass"),
    "short_gravity.yaml": (f"gravity: [0, -9.81]\ncontacts: [{CONTACT}]\n", "gravity"),
    "bad_kind.yaml": ("contacts: [{point: [0, 0, 0], normal: [0, 0, 1], kind: finger}]\n",
                      "contacts[0].kind"),
    "zero_normal.yaml": ("contacts: [{point: [0, 0, 0], normal: [0, 0, 0]}]\n",
                         "contacts[0].normal"),
    "negative_friction.yaml": ("contacts: [{point: [0, 0, 0], normal: [0, 0, 1], "
                               "friction: -0.1}]\n", "contacts[0].friction"),
    "zero_force_max.yaml": ("contacts: [{point: [0, 0, 0], normal: [0, 0, 1], "
                            "force_max: 0}]\n", "contacts[0].force_max"),
    "inf_point.yaml": ("contacts: [{point: [0, .inf, 0], normal: [0, 0, 1]}]\n",
                       "contacts[0].point"),
    "no_environment.yaml": ("contacts: [{point: [0, 0, 0], normal: [0, 0, 1], "
                            "kind: manipulator}]\n", "contacts"),
    "empty_kind.yaml": ("mass: 1.0\n", "contacts"),
    "two_d.yaml": (f"dimension: 2\ncontacts: [{CONTACT}]\n", "dimension"),
    "not_yaml.yaml": ("contacts: [\n", "not valid YAML"),
    "no_body.yaml": ("directives:\n- add_model: {name: cube, file: "
                     "package://primitives/contact_modes/cube.sdf}\n", "body"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_scene_file_is_one_line(name, tmp_path: Path):
    text, field = BAD[name]
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scene(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path)) and field in message, message
