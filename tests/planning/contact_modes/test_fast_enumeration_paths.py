"""The speed paths of the cs-mode and partial enumerations against independent definitions.

- The bit-mask double description of `cone_faces(covers=False)` against the Qhull + Kaibel-
  Pfetsch pipeline of Algorithm 4 (`cone_faces()`), on random, box-like and degenerate cones.
- The batched two-sided cuts of `build_arrangement` against one `insert_hyperplane` per row, in
  order, each within its scope (the definition of the partial arrangement).
- The one-key merge of `merge_pieces` against a lexicographic sort of (code, -dim).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planning.contact_modes.partial import merge_pieces
from planning.geometry import build_arrangement, initial_arrangement, insert_hyperplane
from planning.geometry.arrangement import choose_basis
from planning.geometry.cone import cone_faces
from tests.planning.contact_modes.contact_mode_scenes import box_rows

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _face_set(faces) -> dict[tuple[bool, ...], int]:
    out = {tuple(t.tolist()): int(d) for t, d in zip(faces.tight, faces.dims, strict=True)}
    assert len(out) == len(faces)  # no face twice
    return out


def _assert_same_faces(a: np.ndarray) -> None:
    fast, reference = cone_faces(a, covers=False), cone_faces(a)
    assert _face_set(fast) == _face_set(reference)
    unit = a / np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-300)
    values = fast.samples @ unit.T  # each sample realises its face: tight rows 0, others > 0
    zero_rows = np.linalg.norm(a, axis=1) <= 1e-9
    assert np.all(np.abs(values[fast.tight]) < 1e-7)
    assert np.all(values[~fast.tight & ~zero_rows[None, :]] > 1e-9)


def _cone_rows(seed: int, kind: str) -> np.ndarray:
    rng = np.random.default_rng(seed)
    d = int(rng.integers(2, 7))
    if kind == "generic":
        return rng.normal(size=(int(rng.integers(d + 1, 3 * d + 2)), d))
    if kind == "low_rank":  # rows in a random r-dimensional subspace: a lineality space
        r = int(rng.integers(2, d + 1))
        return rng.normal(size=(int(rng.integers(r + 1, 3 * r + 2)), r)) @ rng.normal(size=(r, d))
    if kind == "duplicates":  # repeated and positively scaled rows
        a = rng.normal(size=(int(rng.integers(d + 1, 2 * d + 2)), d))
        return np.vstack([a, 2.5 * a[: 1 + a.shape[0] // 2]])
    # "implicit": a row and its negative make an implicit equality (general path fallback)
    a = rng.normal(size=(int(rng.integers(d, 2 * d + 1)), d))
    return np.vstack([a, -a[:1]])


@SETTINGS
@given(st.integers(0, 10_000), st.sampled_from(["generic", "low_rank", "duplicates", "implicit"]))
def test_double_description_matches_qhull_lattice(seed, kind):
    _assert_same_faces(_cone_rows(seed, kind))


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, 2), st.sampled_from([-1, 1])), min_size=1, max_size=4,
                unique=True))
def test_double_description_on_box_contact_cones(faces):
    """Normals of a unit box touching up to four walls (coplanar, degenerate contact sets)."""
    _assert_same_faces(box_rows(faces).normal)


def test_double_description_handles_zero_and_opposite_rows():
    a = box_rows([(2, -1)]).normal
    _assert_same_faces(np.vstack([a, np.zeros(6)]))
    _assert_same_faces(np.vstack([a, -a[:1]]))


def _sequential(rows: np.ndarray, one_sided: np.ndarray, scope: np.ndarray, tol: float = 1e-9):
    """The partial arrangement by its definition: one insert_hyperplane per non-basis row, in the
    order of `build_arrangement` (one-sided rows first), each within its scope. Returns the
    basis, the arrangement and its sign columns reordered to the order of ``rows``."""
    basis = choose_basis(rows, one_sided, tol)
    arr = initial_arrangement(rows[basis], one_sided[basis])
    rest = np.setdiff1d(np.arange(rows.shape[0]), basis)
    inserted = np.concatenate([rest[one_sided[rest]], rest[~one_sided[rest]]])
    for i in inserted:
        j = scope[i]
        region = None
        if j >= 0:
            region = (arr.incidence @ ((arr.rays @ rows[j]) > tol)) < 0.5
        arr = insert_hyperplane(arr, rows[i], bool(one_sided[i]), tol, region)
    columns = np.concatenate([basis, inserted])  # insert_hyperplane appends one column a row
    return basis, arr, arr.signs[:, np.argsort(columns)]


@SETTINGS
@given(st.integers(0, 10_000), st.integers(2, 5), st.integers(1, 3), st.booleans())
def test_batched_two_sided_cuts_match_sequential_insertion(seed, d, contacts, degenerate):
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(contacts, d))
    tangents = rng.normal(size=(2 * contacts, d))
    if degenerate:  # repeated tangent directions: rows that cross no face
        tangents[1::2] = tangents[::2] * rng.choice([-1.0, 2.0], size=(contacts, 1))
    rows = np.vstack([normals, tangents, rng.normal(size=(d, d))])  # full column rank
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    m = rows.shape[0]
    one_sided = np.arange(m) < contacts
    scope = np.full(m, -1)
    scope[contacts : 3 * contacts] = np.arange(contacts).repeat(2)
    basis, reference, ref_signs = _sequential(rows, one_sided, scope)
    built = build_arrangement(rows, one_sided, scope=scope, basis=basis)
    got = sorted((tuple(s.tolist()), int(dm)) for s, dm in zip(built.signs, built.dims,
                                                                strict=True))
    want = sorted((tuple(s.tolist()), int(dm)) for s, dm in zip(ref_signs, reference.dims,
                                                                 strict=True))
    assert got == want


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 40), st.integers(1, 500))
def test_one_key_merge_matches_lexicographic_sort(seed, digits, pieces):
    rng = np.random.default_rng(seed)
    weights = 3.0 ** np.arange(min(digits, 33) - 1, -1, -1)
    keys = (rng.integers(-1, 2, size=(pieces, weights.size)) @ weights)[:, None]
    keys = keys[rng.integers(0, pieces, size=pieces)]  # repeated codes, as split pieces
    dims = rng.integers(0, 25, size=pieces)
    order = np.lexsort((-dims, keys[:, 0]))
    first = np.ones(pieces, dtype=bool)
    first[1:] = keys[order][1:, 0] != keys[order][:-1, 0]
    assert np.array_equal(merge_pieces(keys, dims), order[first])
