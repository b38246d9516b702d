"""Random scenes (hypothesis) against the brute-force LP oracle, and invariance checks."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from planning.contact_modes import (
    ContactRows,
    brute_force_modes,
    contact_rows_from_points,
    enumerate_cs_modes,
    enumerate_modes,
)
from tests.planning.contact_modes.contact_mode_scenes import (
    BOX2,
    box_face_contacts,
    mode_set,
    realized_tokens,
    rotation,
)

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
GRID = st.sampled_from([-1.0, 0.0, 1.0])
AXES = [np.eye(3)[i] * s for i in range(3) for s in (1, -1)]


def _assert_matches_brute_force(rows: ContactRows) -> None:
    lat = enumerate_modes(rows)
    oracle = mode_set(brute_force_modes(rows))
    if mode_set(lat) != oracle:  # modes thinner than the LPs' 1e-6 resolution: look closer
        oracle = mode_set(brute_force_modes(rows, bound=1e9))
    assert mode_set(lat) == oracle
    assert np.array_equal(np.unique(enumerate_cs_modes(rows).separating, axis=0), lat.cs_modes())
    for m in range(len(lat)):
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.integers(1, 3), k=st.integers(1, 2))
def test_random_generic_3d(seed, n, k):
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(n, 3))
    rows = contact_rows_from_points(rng.normal(size=(n, 3)), normals, tangent_planes=k)
    _assert_matches_brute_force(rows)


@SETTINGS
@given(points=st.lists(st.tuples(GRID, GRID, GRID), min_size=1, max_size=4),
       axes=st.lists(st.integers(0, 5), min_size=4, max_size=4))
def test_random_degenerate_3d_grid(points, axes):
    """Lattice points with axis normals: parallel rows, coplanar contacts, shared normals."""
    pts = np.array(points, dtype=float)
    nrm = np.array([AXES[a] for a in axes[: len(pts)]])
    _assert_matches_brute_force(contact_rows_from_points(pts, nrm, tangent_planes=1))


@SETTINGS
@given(seed=st.integers(0, 2**31), n=st.integers(1, 5), degenerate=st.booleans())
def test_random_2d(seed, n, degenerate):
    rng = np.random.default_rng(seed)
    pts = rng.integers(-1, 2, size=(n, 2)).astype(float) if degenerate else rng.normal(size=(n, 2))
    angles = rng.integers(0, 4, size=n) * np.pi / 2 if degenerate else rng.uniform(0, 7, size=n)
    nrm = np.column_stack([np.cos(angles), np.sin(angles)])
    gaps = np.where(rng.random(n) < 0.3, rng.uniform(0.0, 1.0, n), 0.0)
    _assert_matches_brute_force(contact_rows_from_points(pts, nrm, dimension=2, gaps=gaps))


@SETTINGS
@given(seed=st.integers(0, 2**31))
@example(seed=1899)  # two modes with a 9e-7 margin: found at bound 1e9, not at 1e6
def test_random_rows_with_gaps_and_low_rank(seed):
    """Raw rows: d = 4 but rank 3, one gap, one contact duplicated with a scaled copy."""
    rng = np.random.default_rng(seed)
    basis = rng.normal(size=(3, 4))
    normal = rng.normal(size=(3, 3)) @ basis
    tangent = (rng.normal(size=(3, 1, 3)) @ basis)
    normal = np.vstack([normal, 2.0 * normal[0]])
    tangent = np.concatenate([tangent, -tangent[:1]])
    gap = np.array([0.0, 0.3 * rng.random(), 0.0, 0.0])
    _assert_matches_brute_force(ContactRows(normal, tangent, gap))


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_rotation_invariance(seed):
    pts, nrm = box_face_contacts(BOX2)
    tx = np.where(np.abs(nrm[:, :1]) > 0.5, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    base = enumerate_modes(contact_rows_from_points(pts, nrm, tx))
    q = rotation(seed)
    rotated = enumerate_modes(contact_rows_from_points(pts @ q.T, nrm @ q.T, tx @ q.T))
    assert mode_set(rotated) == mode_set(base)
    assert len(base) == 228


@settings(max_examples=8, deadline=None)
@given(perm=st.permutations(list(range(8))))
def test_permutation_invariance(perm):
    pts, nrm = box_face_contacts(BOX2)
    rows = contact_rows_from_points(pts, nrm)
    base = enumerate_modes(rows)
    permuted = enumerate_modes(rows.subset(np.array(perm)))
    assert mode_set(permuted) == {tuple(m[p] for p in perm) for m in mode_set(base)}
    cs = enumerate_cs_modes(rows.subset(np.array(perm)))
    assert len(cs) == 46
