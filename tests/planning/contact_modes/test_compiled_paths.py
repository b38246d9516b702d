"""The compiled (numba) enumerations against the numpy pipelines they replace, and brute force.

- `jit_linalg.pivoted_qr` against LAPACK's dgeqp3 (`linalg.pivoted_qr`).
- `jit_arrangement.build_arrangement` against `arrangement.build_arrangement`: the same faces in
  the same order (incidence, dims, signs), rays equal to rounding.
- `enumerate_cs_modes` and `enumerate_modes(method="partial")` compiled against ``compiled=False``
  (the numpy reference): the same modes in the same order and dims; each compiled sample
  realises its mode. Samples may differ where the two QRs break a tie between equal pivots
  differently (another basis, another valid sample).
- The compiled merge and sort keys against np.lexsort; the compiled enumeration against the
  brute-force LP oracle on fuzzed scenes.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planning.contact_modes import (
    ContactRows,
    brute_force_modes,
    contact_rows_from_points,
    enumerate_cs_modes,
    enumerate_modes,
    jit_partial,
)
from planning.geometry import arrangement, jit_arrangement, jit_linalg, linalg
from planning.geometry.arrangement import choose_basis
from planning.geometry.signs import lexsort_rows
from tests.planning.contact_modes.contact_mode_scenes import (
    box_face_contacts,
    box_rows,
    mode_set,
    realized_tokens,
)

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
WALLS = st.lists(st.tuples(st.integers(0, 2), st.sampled_from([-1, 1])), min_size=1, max_size=3,
                 unique=True)


@SETTINGS
@given(st.integers(0, 2**31), st.integers(1, 7), st.integers(1, 10), st.booleans())
def test_pivoted_qr_matches_lapack(seed, d, m, integer):
    rng = np.random.default_rng(seed)
    r = int(rng.integers(1, min(d, m) + 1))
    a = rng.normal(size=(d, r)) @ rng.normal(size=(r, m))
    if integer:  # ties between column norms: pivots may differ, the span may not
        a = np.round(a)
    piv, q = jit_linalg.pivoted_qr(a, 1e-6)
    ref_piv, ref_q = linalg.pivoted_qr(a, 1e-6)
    assert piv.size == ref_piv.size
    assert np.allclose(q.T @ q, np.eye(piv.size), atol=1e-10)
    assert np.allclose(q @ q.T, ref_q @ ref_q.T, atol=1e-8)
    if piv.size:  # the chosen columns are independent and span the columns of a
        assert np.linalg.matrix_rank(a[:, piv], tol=1e-8) == piv.size
        assert np.allclose(q @ (q.T @ a), a, atol=1e-8)
    if not integer:
        assert np.array_equal(piv, ref_piv)


def _arrangement_rows(seed: int, d: int, contacts: int, degenerate: bool):
    """Rows, one-sided flags and scopes like a component's: normals (one-sided), their
    tangents (scoped by their normal), then extra rows for full rank."""
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(contacts, d))
    tangents = rng.normal(size=(2 * contacts, d))
    if degenerate:  # repeated and opposite directions: rows crossing no face, parallel rows
        tangents[1::2] = tangents[::2] * rng.choice([-1.0, 2.0], size=(contacts, 1))
        normals[-1] = normals[0]
    rows = np.vstack([normals, tangents, rng.normal(size=(d, d))])
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    m = rows.shape[0]
    scope = np.full(m, -1)
    scope[contacts : 3 * contacts] = np.arange(contacts).repeat(2)
    return rows, np.arange(m) < contacts, scope


@SETTINGS
@given(st.integers(0, 2**31), st.integers(2, 5), st.integers(1, 4), st.booleans())
def test_compiled_arrangement_matches_numpy_face_for_face(seed, d, contacts, degenerate):
    rows, one_sided, scope = _arrangement_rows(seed, d, contacts, degenerate)
    basis = choose_basis(rows, one_sided)
    ref = arrangement.build_arrangement(rows, one_sided, scope=scope, basis=basis)
    rays, inc, dims, signs = jit_arrangement.build_arrangement(rows, one_sided, 1e-9, scope,
                                                               basis)
    assert np.array_equal(jit_arrangement.incidence_matrix(inc, rays.shape[0]), ref.incidence)
    assert np.array_equal(dims, ref.dims)
    assert np.array_equal(signs, ref.signs)
    assert np.allclose(rays, ref.rays, atol=1e-12)


def test_compiled_arrangement_grows_past_one_word_of_rays():
    """16 two-sided planes in R^3: 2 rays per pair of planes, 240 rays (4 words)."""
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(16, 3))
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    one_sided, scope = np.zeros(16, dtype=bool), np.full(16, -1)
    basis = choose_basis(rows, one_sided)
    ref = arrangement.build_arrangement(rows, one_sided, scope=scope, basis=basis)
    rays, inc, dims, signs = jit_arrangement.build_arrangement(rows, one_sided, 1e-9, scope,
                                                               basis)
    assert rays.shape[0] == 240 and inc.shape[1] == 4
    assert np.array_equal(jit_arrangement.incidence_matrix(inc, rays.shape[0]), ref.incidence)
    assert np.array_equal(signs, ref.signs) and np.array_equal(dims, ref.dims)


def _assert_cs_paths_agree(rows: ContactRows) -> None:
    fast, ref = enumerate_cs_modes(rows), enumerate_cs_modes(rows, compiled=False)
    assert np.array_equal(fast.separating, ref.separating)
    assert np.array_equal(fast.dims, ref.dims)
    values = fast.samples @ rows.normal.T + rows.gap  # each sample realises its cs-mode
    scale = np.maximum(1.0, np.abs(fast.samples).max(axis=1, keepdims=True))
    tight = np.broadcast_to(np.abs(values) <= 1e-7 * scale, values.shape)
    assert np.array_equal(~tight, fast.separating)
    assert np.all(values[fast.separating] > 0)


def _assert_partial_paths_agree(rows: ContactRows) -> None:
    fast = enumerate_modes(rows)
    ref = enumerate_modes(rows, compiled=False)
    assert np.array_equal(fast.separating, ref.separating)
    assert np.array_equal(fast.tangent, ref.tangent)
    assert np.array_equal(fast.dims, ref.dims)
    for m in range(len(fast)):
        assert realized_tokens(rows, fast.samples[m]) == fast.tokens(m)


def _random_scene(seed: int, n: int, gaps: bool, zero: bool) -> ContactRows:
    rng = np.random.default_rng(seed)
    rows = contact_rows_from_points(rng.normal(size=(n, 3)), rng.normal(size=(n, 3)))
    normal, tangent = rows.normal, rows.tangent
    if zero:  # a contact whose rows all vanish (a loop of the matroid)
        normal = np.vstack([normal, np.zeros(6)])
        tangent = np.concatenate([tangent, np.zeros((1, 2, 6))])
    gap = np.where(rng.random(normal.shape[0]) < 0.4, rng.uniform(0.1, 1.0), 0.0) if gaps else None
    return ContactRows(normal, tangent, gap)


@SETTINGS
@given(st.integers(0, 2**31), st.integers(1, 4), st.booleans(), st.booleans())
def test_compiled_modes_match_numpy_on_random_scenes(seed, n, gaps, zero):
    rows = _random_scene(seed, n, gaps, zero)
    _assert_cs_paths_agree(rows)
    _assert_partial_paths_agree(rows)


@SETTINGS
@given(WALLS, st.integers(1, 2))
def test_compiled_modes_match_numpy_on_box_contacts(walls, k):
    """Boxes against up to three walls: coplanar contacts, ties between the QR pivots."""
    rows = box_rows(walls, k)
    _assert_cs_paths_agree(rows)
    _assert_partial_paths_agree(rows)


def _direct_sum(seed: int, blocks: int, shuffle: bool) -> ContactRows:
    """Independent bodies (one contact each, own coordinates): several matroid components."""
    rng = np.random.default_rng(seed)
    single = [contact_rows_from_points(rng.normal(size=(1, 3)), rng.normal(size=(1, 3)))
              for _ in range(blocks)]
    d = 6 * blocks
    normal, tangent = np.zeros((blocks, d)), np.zeros((blocks, 2, d))
    for b, rows in enumerate(single):
        normal[b, 6 * b : 6 * b + 6] = rows.normal[0]
        tangent[b, :, 6 * b : 6 * b + 6] = rows.tangent[0]
    order = rng.permutation(blocks) if shuffle else np.arange(blocks)
    # Contact pairs sharing a body keep a component of two contacts.
    normal = np.vstack([normal, normal[:1] + normal[-1:]])
    tangent = np.concatenate([tangent, tangent[:1] + tangent[-1:]])
    order = np.append(order, blocks)
    return ContactRows(normal[order], tangent[order])


@SETTINGS
@given(st.integers(0, 2**31), st.integers(1, 3), st.booleans())
def test_compiled_product_of_components_matches_numpy(seed, blocks, shuffle):
    rows = _direct_sum(seed, blocks, shuffle)
    _assert_cs_paths_agree(rows)
    _assert_partial_paths_agree(rows)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**31), st.integers(1, 3), st.booleans())
def test_compiled_modes_match_brute_force(seed, n, gap):
    rng = np.random.default_rng(seed)
    pts, nrm = box_face_contacts([(2, -1)])
    pick = rng.choice(4, size=n, replace=False)
    rows = contact_rows_from_points(pts[pick] + 0.1 * rng.normal(size=(n, 3)), nrm[pick],
                                    gaps=np.where(np.arange(n) == 0, 0.2 * gap, 0.0))
    lat = enumerate_modes(rows)
    assert mode_set(lat) == mode_set(brute_force_modes(rows))
    cs = enumerate_cs_modes(rows)
    assert np.array_equal(cs.separating, np.unique(lat.separating, axis=0))


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 90), st.integers(1, 300))
def test_compiled_merge_matches_lexsort(seed, width, pieces):
    """Both merge paths (one packed int64 key, several key words) against np.lexsort."""
    rng = np.random.default_rng(seed)
    distinct = rng.integers(-1, 2, size=(1 + pieces // 3, width)).astype(np.int8)
    code = distinct[rng.integers(0, distinct.shape[0], size=pieces)]
    dims = rng.integers(0, 12, size=pieces)
    order = np.lexsort((-dims, *code.T[::-1]))
    first = np.ones(pieces, dtype=bool)
    first[1:] = (code[order][1:] != code[order][:-1]).any(axis=1)
    assert np.array_equal(jit_partial.merge_pieces(code[:, None, :], dims), order[first])
    keys = jit_partial.sort_keys(code)
    assert np.array_equal(jit_partial.lex_order(keys, np.zeros(pieces, np.int64)),
                          lexsort_rows(code))


def test_the_warm_up_scene_reaches_the_kernels_and_counts_right():
    """`make install`'s warm-up (planning/contact_modes/warm_up.py) enumerates a two-component
    scene with a gap: its counts agree with the brute-force LP enumerator."""
    from planning.contact_modes import brute_force_cs_modes, brute_force_modes
    from planning.contact_modes.warm_up import compile_kernels, warm_up_rows

    rows = warm_up_rows()
    assert compile_kernels() == (len(brute_force_cs_modes(rows)), len(brute_force_modes(rows)))
