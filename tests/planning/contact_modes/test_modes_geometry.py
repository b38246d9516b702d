"""Unit tests of planning.geometry against closed-form answers."""

from __future__ import annotations

import itertools
from math import comb

import numpy as np
import pytest

from planning.geometry import (
    build_arrangement,
    cone_faces,
    cone_relative_interior,
    convex_hull_facets,
    face_lattice,
    interior_point,
    matroid_components,
    null_space,
    polar_dual,
    preprocess,
    row_space,
    zonotope_faces,
    zonotope_vertices,
)

CUBE = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


def _f_vector(lattice):
    return [int(np.sum(lattice.dims == k)) for k in range(-1, int(lattice.dims.max()) + 1)]


def test_cube_hull_is_non_simplicial():
    hull = convex_hull_facets(CUBE)
    assert hull.incidence.shape == (8, 6)
    assert np.all(hull.incidence.sum(axis=0) == 4)
    lattice = face_lattice(hull.incidence, hull.dimension)
    assert _f_vector(lattice) == [1, 8, 12, 6, 1]
    assert len(lattice.covers) == 8 + 24 + 24 + 6


def test_hull_of_planar_points_in_3d_and_duplicates():
    square = np.array([[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1], [1, 1, 1], [0.5, 0.5, 1]])
    hull = convex_hull_facets(square)
    assert hull.dimension == 2 and hull.incidence.shape[1] == 4
    lattice = face_lattice(hull.incidence, 2)
    assert _f_vector(lattice) == [1, 4, 4, 1]
    assert not hull.incidence[5].any() and np.array_equal(hull.incidence[3], hull.incidence[4])


def test_hull_1d_and_0d():
    assert convex_hull_facets(np.array([[0.0, 0], [1, 1], [2, 2]])).incidence.sum() == 2
    assert convex_hull_facets(np.ones((3, 2))).incidence.shape == (3, 0)


def test_interior_point_lp_4_18():
    a = np.vstack([np.eye(2), -np.eye(2)])
    r, c = interior_point(a, np.ones(4))
    assert c == pytest.approx(1.0) and np.allclose(r, 0.0)
    with pytest.raises(ValueError):
        interior_point(np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]))


def test_cone_relative_interior_finds_implicit_equalities():
    a = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, 1.0, 1.0]])
    r, implicit = cone_relative_interior(a)
    assert implicit.tolist() == [True, True, False, False]
    assert np.all(a[2:] @ r >= 1 - 1e-9) and abs(r[0]) < 1e-9


def test_polar_dual_of_square():
    a = np.vstack([np.eye(2), -np.eye(2)])
    assert np.allclose(polar_dual(a, np.ones(4), np.zeros(2)), a)


def test_null_and_row_space():
    a = np.array([[1.0, 1.0, 0.0], [2.0, 2.0, 0.0]])
    k = null_space(a)
    assert k.shape == (3, 2) and np.allclose(a @ k, 0)
    assert row_space(a).shape == (3, 1)


def test_preprocess_zero_parallel_rank():
    rows = np.array([[1.0, 0, 0], [0, 0, 0], [-2.0, 0, 0], [0, 1.0, 0], [0, 3.0, 0]])
    pre = preprocess(rows)
    assert pre.reduced.shape == (2, 2)
    assert pre.representative.tolist() == [0, -1, 0, 1, 1]
    assert pre.orientation.tolist() == [1, 0, -1, 1, 1]


def test_matroid_components_direct_sum():
    rows = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [1.0, 1.0, 0, 0], [0, 0, 1.0, 0],
                     [0, 0, 0, 1.0], [0, 0, 0, 0]])
    labels = matroid_components(rows)
    assert labels[0] == labels[1] == labels[2]
    assert len({labels[0], labels[3], labels[4], labels[5]}) == 4
    merged = matroid_components(rows, groups=np.array([0, 0, 0, 1, 1, 2]))
    assert merged[3] == merged[4]


def _generic_face_count(m: int, d: int) -> int:
    """Faces of a generic central arrangement of m >= d hyperplanes in R^d (Zaslavsky)."""
    def regions(mm: int, dd: int) -> int:
        return 2 * sum(comb(mm - 1, i) for i in range(dd))
    return 1 + sum(comb(m, c) * regions(m - c, d - c) for c in range(d))


@pytest.mark.parametrize(("m", "d"), [(3, 3), (5, 3), (6, 4), (7, 3)])
def test_arrangement_and_zonotope_generic_counts(m, d):
    rows = np.random.default_rng(m * d).normal(size=(m, d))
    arr = build_arrangement(rows, np.zeros(m, dtype=bool))
    assert len(arr.dims) == _generic_face_count(m, d)
    signs = {tuple(s) for s in arr.signs}
    assert len(signs) == len(arr.dims)
    pts = arr.interior_points()
    assert np.array_equal(np.sign(np.round(pts @ rows.T, 12)).astype(np.int8), arr.signs)
    zsigns, zpts, zdims = zonotope_faces(rows)
    assert {tuple(s) for s in zsigns} == signs
    verts, vsigns = zonotope_vertices(rows)
    assert np.allclose(vsigns @ rows, verts)


def test_partial_arrangement_is_cone_faces():
    """With only one-sided rows the partial arrangement is the face lattice of the cone."""
    a = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0], [1.0, -1.0, 1.0]])
    arr = build_arrangement(a, np.ones(5, dtype=bool))
    faces = cone_faces(a)
    assert {tuple(s == 0) for s in arr.signs} == {tuple(t) for t in faces.tight}


def test_cone_faces_square_pyramid():
    """A cone over a square (non-simplicial): 1 + 4 + 4 + 1 faces."""
    a = np.array([[1.0, 0, 1], [-1.0, 0, 1], [0, 1.0, 1], [0, -1.0, 1]])
    faces = cone_faces(a)
    assert sorted(faces.dims.tolist()) == [0, 1, 1, 1, 1, 2, 2, 2, 2, 3]
    for tight, x in zip(faces.tight, faces.samples, strict=True):
        v = a @ x
        assert np.all(np.abs(v[tight]) < 1e-9) and np.all(v[~tight] > 1e-9)


def test_bad_input_raises():
    with pytest.raises(ValueError, match="NaN"):
        cone_faces(np.array([[np.nan, 1.0]]))
    with pytest.raises(ValueError, match="2-D"):
        convex_hull_facets(np.ones(3))
