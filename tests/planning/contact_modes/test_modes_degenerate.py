"""Degenerate inputs: parallel/duplicated/zero rows, perturbations, gaps, non-simplicial cones."""

from __future__ import annotations

import numpy as np
import pytest

from planning.contact_modes import (
    ContactRows,
    brute_force_modes,
    contact_rows_from_points,
    enumerate_cs_modes,
    enumerate_modes,
)
from tests.planning.contact_modes.contact_mode_scenes import (
    BOX1,
    BOX2,
    box_face_contacts,
    box_rows,
    mode_set,
    realized_tokens,
)

METHODS = ("partial", "partial-cs", "zonotope")


def _check(rows, brute=True):
    lat = enumerate_modes(rows)
    for m in range(len(lat)):
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)
    for method in METHODS[1:]:
        assert mode_set(enumerate_modes(rows, method=method)) == mode_set(lat)
    if brute:
        assert mode_set(brute_force_modes(rows)) == mode_set(lat)
    cs = enumerate_cs_modes(rows)
    assert np.array_equal(np.unique(cs.separating, axis=0), lat.cs_modes())
    return lat


def test_duplicated_contact():
    rows = box_rows(BOX1)
    dup = rows.stack(rows.subset([2]))
    lat = _check(dup, brute=False)
    assert len(lat) == 196
    assert all(m[4] == m[2] for m in lat.mode_list())


def test_all_zero_contact_rows():
    rows = box_rows(BOX1)
    zero = ContactRows(np.zeros((1, 6)), np.zeros((1, 2, 6)))
    lat = _check(rows.stack(zero), brute=False)
    assert len(lat) == 196
    assert all(m[4] == "000" for m in lat.mode_list())


def test_zero_normal_row_with_sliding_tangent():
    """A contact on a body that cannot move along the normal but can slide (2D, x = [vx])."""
    rows = ContactRows(np.array([[0.0], [1.0]]), np.array([[[1.0]], [[0.0]]]))
    lat = _check(rows)
    assert mode_set(lat) == {("0+", "+"), ("00", "00")}


@pytest.mark.parametrize("faces", [BOX1, BOX2])
def test_perturbation_1e12(faces):
    rows = box_rows(faces)
    rng = np.random.default_rng(1)
    noisy = ContactRows(rows.normal + 1e-12 * rng.normal(size=rows.normal.shape),
                        rows.tangent + 1e-12 * rng.normal(size=rows.tangent.shape))
    assert mode_set(enumerate_modes(noisy)) == mode_set(enumerate_modes(rows))
    assert len(enumerate_cs_modes(noisy)) == len(enumerate_cs_modes(rows))


def test_box_between_two_walls_always_contacting():
    rows = box_rows([(0, -1), (0, 1)])
    cs = enumerate_cs_modes(rows)
    assert len(cs) == 1 and not cs.separating.any()
    lat = _check(rows)
    assert len(lat) == 51


def test_non_simplicial_cone_2d_square():
    """2D box on the ground: the cross-section of the normal cone is a segment with 2 points."""
    pts = np.array([[-1.0, -1.0], [1.0, -1.0]])
    rows = contact_rows_from_points(pts, np.array([[0.0, 1.0], [0.0, 1.0]]), dimension=2)
    _check(rows)
    assert len(enumerate_cs_modes(rows)) == 4


def test_square_peg_3d_non_simplicial_facets():
    """Cube on the ground plus 4 side walls touching at mid-height edges: many coplanar rows."""
    pts, nrm = box_face_contacts([(2, -1), (0, -1), (0, 1), (1, -1), (1, 1)])
    rows = contact_rows_from_points(pts, nrm, tangent_planes=1)
    lat = _check(rows, brute=False)
    assert len(enumerate_cs_modes(rows)) == len(lat.cs_modes())


def test_gaps_lifting():
    pts, nrm = box_face_contacts(BOX2)
    gaps = np.array([0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.1])
    rows = contact_rows_from_points(pts, nrm, tangent_planes=1, gaps=gaps)
    lat = _check(rows)
    assert any(m[4] == "+" and m[0] == "+" for m in lat.mode_list())


def test_gap_only_contacts_2d():
    pts = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    nrm = np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    rows = contact_rows_from_points(pts, nrm, dimension=2, gaps=np.array([0.0, 0.2, 0.5]))
    _check(rows)


def test_single_contact_counts():
    rows = contact_rows_from_points(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))
    lat = _check(rows)
    assert len(lat) == 1 + 9
