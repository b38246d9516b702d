"""The fast paths of the partial method against brute force and against their slow definitions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planning.contact_modes import ContactRows, brute_force_modes, enumerate_modes
from planning.geometry import build_arrangement, initial_arrangement, insert_hyperplane
from planning.geometry.arrangement import _orthant_pattern
from planning.geometry.matroid import group_components, row_span
from planning.geometry.signs import lexsort_rows, sign_keys
from tests.planning.contact_modes.contact_mode_scenes import (
    BOX1,
    box_rows,
    mode_set,
    realized_tokens,
)


def _check_against_brute_force(rows: ContactRows) -> None:
    lat = enumerate_modes(rows)
    assert mode_set(lat) == mode_set(brute_force_modes(rows))
    assert len(mode_set(lat)) == len(lat)
    for m in range(len(lat)):
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)
    code = np.concatenate([lat.separating[:, :, None].astype(np.int8), lat.tangent], axis=2)
    assert np.array_equal(lexsort_rows(code.reshape(len(lat), -1)), np.arange(len(lat)))


def _block_scene(seed: int, blocks: list[int], zero_contact: bool, gap: bool) -> ContactRows:
    """Contacts whose rows live in disjoint coordinate blocks (a direct sum), shuffled."""
    rng = np.random.default_rng(seed)
    d = sum(blocks)
    normal, tangent = [], []
    start = 0
    for size in blocks:
        for _ in range(2):
            nrow, trow = np.zeros(d), np.zeros((2, d))
            nrow[start : start + size] = rng.normal(size=size)
            trow[:, start : start + size] = rng.normal(size=(2, size))
            normal.append(nrow)
            tangent.append(trow)
        start += size
    if zero_contact:
        normal.append(np.zeros(d))
        tangent.append(np.zeros((2, d)))
    order = rng.permutation(len(normal))
    gaps = np.zeros(len(normal))
    if gap:
        gaps[order[0]] = 0.3
    return ContactRows(np.array(normal)[order], np.array(tangent)[order], gaps)


@pytest.mark.parametrize(("seed", "blocks", "zero_contact", "gap"), [
    (0, [2, 2], False, False), (1, [3, 2], True, False), (2, [2, 1, 2], False, True),
    (3, [3, 3], True, True),
])
def test_direct_sum_scenes_match_brute_force(seed, blocks, zero_contact, gap):
    _check_against_brute_force(_block_scene(seed, blocks, zero_contact, gap))


def test_single_component_with_gap_and_zero_rows_matches_brute_force():
    rows = box_rows(BOX1).subset([0, 1, 2])
    gap = ContactRows(rows.normal, rows.tangent, np.array([0.0, 0.2, 0.0]))
    _check_against_brute_force(gap)
    zero = ContactRows(np.vstack([rows.normal, np.zeros(6)]),
                       np.concatenate([rows.tangent, np.zeros((1, 2, 6))]))
    _check_against_brute_force(zero)


def test_group_components_of_direct_sum_with_loop():
    rows = np.array([[1.0, 0, 0], [1.0, 1.0, 0], [0, 0, 1.0], [0, 0, 0], [0, 1.0, 0]])
    span = row_span(rows, np.array([True, False, False, False, False]))
    assert span.rank == 3 and span.basis[0] == 0
    assert np.allclose(span.frame.T @ span.frame, np.eye(3))
    labels = group_components(span, np.array([0, 1, 2, 3, 1]), 4)
    assert labels[0] == labels[1] and len({labels[0], labels[2], labels[3]}) == 3


def test_sign_keys_sort_like_lexsort_rows():
    rng = np.random.default_rng(5)
    for m in (1, 12, 33, 34, 70):
        signs = rng.integers(-1, 2, size=(300, m)).astype(np.int8)
        order = np.lexsort(sign_keys(signs).T[::-1])
        assert np.array_equal(signs[order], signs[lexsort_rows(signs)])


def test_orthant_pattern_is_the_product():
    one = np.array([True, False, True, False])
    ref = list(itertools.product(*[(0, 1) if o else (-1, 0, 1) for o in one]))
    assert np.array_equal(_orthant_pattern(one), np.array(ref, dtype=np.int8))
    arr = initial_arrangement(np.eye(4), one)
    assert np.array_equal(arr.dims, np.count_nonzero(arr.signs, axis=1))


def test_insert_hyperplane_matches_build_arrangement():
    rows = np.random.default_rng(7).normal(size=(6, 3))
    arr = initial_arrangement(rows[:3], np.zeros(3, dtype=bool))
    for h in rows[3:]:
        arr = insert_hyperplane(arr, h)
    pts = arr.interior_points()
    assert np.array_equal(np.sign(np.round(pts @ rows.T, 12)).astype(np.int8), arr.signs)
    built = build_arrangement(rows, np.zeros(6, dtype=bool))
    assert {tuple(s) for s in arr.signs} == {tuple(s) for s in built.signs}
