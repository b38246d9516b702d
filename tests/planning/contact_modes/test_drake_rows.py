"""Contact rows from a Drake plant: equal to the hand-built rows, finite differences, locking."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planning.contact_modes import enumerate_cs_modes, enumerate_modes
from planning.contact_modes.drake_rows import contact_rows_from_plant, find_contacts
from systems.contact_modes.scene_files import SCENES_DIR, build_model_scene, load_scene
from tests.planning.contact_modes.contact_mode_scenes import BOX1, BOX2, BOX3, box_rows

# Drake's v of a free body is [w; v] (angular first); the hand-built twist is [v; w].
TWIST = [3, 4, 5, 0, 1, 2]


def plant_rows(name: str, **changes):
    path = SCENES_DIR / f"{name}.yaml"
    scene = load_scene(path)
    for key, value in changes.items():
        setattr(scene, key, value)
    _, plant, context = build_model_scene(scene, path)
    plant_context = plant.GetMyContextFromRoot(context)
    return plant, plant_context, contact_rows_from_plant(plant, plant_context, margin=scene.margin)


def _sorted_rows(normal, tangent):
    full = np.round(np.hstack([normal, tangent.reshape(len(normal), -1)]), 9)
    return full[np.lexsort(full.T[::-1])]


@pytest.mark.parametrize(("name", "faces", "n_cs", "n_modes"),
                         [("box1", BOX1, 10, 196), ("box2", BOX2, 46, 228),
                          ("box3", BOX3, 136, 136)])
def test_box_rows_equal_hand_built(name, faces, n_cs, n_modes):
    _, _, found = plant_rows(name)
    rows = found.rows
    hand = box_rows(faces)
    assert rows.n_contacts == hand.n_contacts and rows.dimension == 6
    assert np.all(rows.gap == 0)
    assert np.array_equal(_sorted_rows(rows.normal[:, TWIST], rows.tangent[:, :, TWIST]),
                          _sorted_rows(hand.normal, hand.tangent))
    assert len(enumerate_cs_modes(rows)) == n_cs
    assert len(enumerate_modes(rows)) == n_modes


def _body_points(plant, context, contacts):
    """Each contact's points in their bodies' frames (fixed on the bodies)."""
    out = []
    for c in contacts:
        pair = []
        for index, point in ((c.body_a, c.point_a), (c.body_b, c.point_b)):
            body = plant.get_body(_body_index(index))
            pair.append((body, plant.EvalBodyPoseInWorld(context, body).inverse() @ point))
        out.append(pair)
    return out


def _body_index(i: int):
    from pydrake.multibody.tree import BodyIndex

    return BodyIndex(i)


def _relative_positions(plant, context, pairs):
    out = []
    for (body_a, p_a), (body_b, p_b) in pairs:
        w_a = plant.EvalBodyPoseInWorld(context, body_a) @ p_a
        w_b = plant.EvalBodyPoseInWorld(context, body_b) @ p_b
        out.append(w_a - w_b)
    return np.array(out)


@pytest.mark.parametrize(("name", "dofs", "contacts"),
                         [("quadruped", 18, 4), ("arm_box", 13, 5), ("humanoid", 24, 4),
                          ("box3", 6, 12)])
def test_multibody_rows_match_finite_differences(name, dofs, contacts):
    plant, context, found = plant_rows(name)
    rows = found.rows
    assert (rows.dimension, rows.n_contacts) == (dofs, contacts)
    pairs = _body_points(plant, context, found.contacts)
    q0 = plant.GetPositions(context).copy()
    v = np.random.default_rng(1).normal(size=plant.num_velocities())
    qdot = plant.MapVelocityToQDot(context, v)
    eps = 1e-6
    ctx = plant.CreateDefaultContext()
    diffs = []
    for sign in (1, -1):
        plant.SetPositions(ctx, q0 + sign * eps * qdot)
        diffs.append(_relative_positions(plant, ctx, pairs))
    rel = (diffs[0] - diffs[1]) / (2 * eps)
    normals = np.array([c.normal for c in found.contacts])
    assert np.allclose(rows.normal @ v, np.sum(normals * rel, axis=1), atol=1e-6)
    tangent_fd = np.einsum("nki,ni->nk", _tangent_dirs(normals), rel)
    assert np.allclose(rows.tangent @ v, tangent_fd, atol=1e-6)


def _tangent_dirs(normals):
    from planning.contact_modes.rows import tangent_directions

    return tangent_directions(normals, 2)


def test_locked_free_body_gives_zero_rows():
    _, _, found = plant_rows("box1", locked_joints=["cube"])
    assert found.rows.n_contacts == 4
    assert not found.rows.normal.any() and not found.rows.tangent.any()
    lat = enumerate_modes(found.rows)
    assert lat.mode_list() == [["000"] * 4]


def test_locked_arm_leaves_only_the_box_columns():
    plant, _, free = plant_rows("arm_box")
    arm = [f"joint{j}" for j in range(1, 8)]
    _, _, locked = plant_rows("arm_box", locked_joints=arm)
    cols = [plant.GetJointByName(j).velocity_start() for j in arm]
    assert np.abs(free.rows.normal[:, cols]).max() > 0.1
    assert not locked.rows.normal[:, cols].any() and not locked.rows.tangent[:, :, cols].any()
    others = np.setdiff1d(np.arange(plant.num_velocities()), cols)
    assert np.allclose(locked.rows.normal[:, others], free.rows.normal[:, others])
    # The fingertip can no longer move: its contact is a fixed obstacle on the box.
    assert len(enumerate_modes(locked.rows)) < len(enumerate_modes(free.rows))


def test_gap_contacts_within_the_margin(tmp_path: Path):
    text = (SCENES_DIR / "box1.yaml").read_text().replace("[0, 0, 0]", "[0, 0, 0.002]")
    path = tmp_path / "lifted.yaml"
    path.write_text(text + "margin: 0.01\n")
    scene = load_scene(path)
    _, plant, context = build_model_scene(scene, path)
    plant_context = plant.GetMyContextFromRoot(context)
    contacts = find_contacts(plant, plant_context, margin=0.01)
    assert len(contacts) == 4
    assert np.allclose([c.gap for c in contacts], 0.002)
    assert find_contacts(plant, plant_context, margin=0.001) == []
    rows = contact_rows_from_plant(plant, plant_context, margin=0.01).rows
    hand = box_rows(BOX1)
    lifted = enumerate_modes(type(hand)(hand.normal, hand.tangent, np.full(4, 0.002)))
    assert len(enumerate_modes(rows)) == len(lifted)
