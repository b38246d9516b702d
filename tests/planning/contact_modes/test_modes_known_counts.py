"""Known counts of the issue (thesis section 5.6.1 boxes) and agreement of all methods."""

from __future__ import annotations

import numpy as np
import pytest

from planning.contact_modes import brute_force_modes, enumerate_cs_modes, enumerate_modes
from tests.planning.contact_modes.contact_mode_scenes import (
    BETWEEN_WALLS,
    BOX1,
    BOX2,
    BOX3,
    box_on_box,
    box_rows,
    mode_set,
    realized_tokens,
)

CASES = [
    ("box1", BOX1, 10, 196),
    ("box2", BOX2, 46, 228),
    ("box3", BOX3, 136, 136),
    ("between_walls", BETWEEN_WALLS, 1, 51),
]


@pytest.mark.parametrize(("name", "faces", "n_cs", "n_modes"), CASES)
def test_known_counts(name, faces, n_cs, n_modes):
    rows = box_rows(faces)
    cs = enumerate_cs_modes(rows)
    lat = enumerate_modes(rows)
    assert len(cs) == n_cs
    assert len(lat) == n_modes
    assert np.array_equal(np.unique(cs.separating, axis=0), lat.cs_modes())


@pytest.mark.parametrize(("name", "faces", "n_cs", "n_modes"), CASES)
def test_methods_agree_and_samples_realise_modes(name, faces, n_cs, n_modes):
    rows = box_rows(faces)
    lat = enumerate_modes(rows)
    for method in ("partial-cs", "zonotope"):
        other = enumerate_modes(rows, method=method)
        assert mode_set(other) == mode_set(lat)
        assert np.array_equal(other.dims, lat.dims)
    for m in range(len(lat)):
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)
    cs = enumerate_cs_modes(rows)
    for j in range(len(cs)):
        assert [t == "+" for t in realized_tokens(rows, cs.samples[j])] == list(cs.separating[j])


@pytest.mark.parametrize("faces", [BOX1, BOX2, BOX3, BETWEEN_WALLS])
def test_brute_force_boxes(faces):
    rows = box_rows(faces)
    lat = enumerate_modes(rows)
    brute = brute_force_modes(rows)
    assert mode_set(brute) == mode_set(lat)
    dims = {tuple(brute.tokens(i)): brute.dims[i] for i in range(len(brute))}
    assert all(dims[tuple(lat.tokens(i))] == lat.dims[i] for i in range(len(lat)))


def test_box3_corner_is_not_190():
    """A public implementation reports 190 cs-modes here; every cs-mode is realised once."""
    rows = box_rows(BOX3)
    cs = enumerate_cs_modes(rows)
    assert len(cs) == 136
    for j in range(len(cs)):
        assert [t == "+" for t in realized_tokens(rows, cs.samples[j])] == list(cs.separating[j])


def test_box_on_box_stack():
    """Two free stacked cubes (d = 12): a direct sum, so modes = Box-1 modes squared."""
    rows = box_on_box()
    lat = enumerate_modes(rows)
    assert len(enumerate_cs_modes(rows)) == 100
    assert len(lat) == 196**2
    single = mode_set(enumerate_modes(box_rows(BOX1)))
    assert {m[:4] for m in mode_set(lat)} == single
    assert {m[4:] for m in mode_set(lat)} == single
    pick = np.random.default_rng(0).choice(len(lat), 400, replace=False)
    for m in pick:
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)
    assert mode_set(enumerate_modes(rows, method="partial-cs")) == mode_set(lat)


def test_box_on_box_brute_force_one_tangent_plane():
    rows = box_on_box(k=1)
    assert mode_set(brute_force_modes(rows)) == mode_set(enumerate_modes(rows))
