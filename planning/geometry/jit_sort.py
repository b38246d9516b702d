"""Compiled (numba) sorting of int64 keys for the contact-mode kernels.

A small stable merge sort instead of numba's np.argsort / np.unique: the same orders, and far
less code for every kernel that links it (numba re-optimises linked code at each level). Keys
and indices move together, so the merge reads memory in order.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _merge_pass(keys: np.ndarray, order: np.ndarray, out_keys: np.ndarray,
                out_order: np.ndarray, width: int) -> None:
    """Merge the sorted runs of length ``width`` pairwise into the out arrays (stable)."""
    n = keys.size
    for lo in range(0, n, 2 * width):
        mid, hi = min(lo + width, n), min(lo + 2 * width, n)
        i, j = lo, mid
        for t in range(lo, hi):
            if j < hi and (i >= mid or keys[j] < keys[i]):
                out_keys[t], out_order[t] = keys[j], order[j]
                j += 1
            else:
                out_keys[t], out_order[t] = keys[i], order[i]
                i += 1


@njit(cache=True)
def sort_pairs(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sorted copy of the int64 ``keys``, the stable permutation that sorts them)."""
    n = keys.size
    a_keys, a_order = keys.copy(), np.arange(n)
    b_keys, b_order = np.empty_like(a_keys), np.empty_like(a_order)
    width = 1
    while width < n:
        _merge_pass(a_keys, a_order, b_keys, b_order, width)
        a_keys, b_keys = b_keys, a_keys
        a_order, b_order = b_order, a_order
        width *= 2
    return a_keys, a_order


@njit(cache=True)
def argsort_stable(keys: np.ndarray) -> np.ndarray:
    """Indices sorting the int64 ``keys`` ascending, equal keys in their original order."""
    return sort_pairs(keys)[1]


@njit(cache=True)
def unique(values: np.ndarray) -> np.ndarray:
    """The distinct int64 ``values``, sorted (np.unique)."""
    ordered = sort_pairs(values)[0]
    out = np.empty(values.size, dtype=np.int64)
    count = 0
    for v in ordered:
        if count == 0 or out[count - 1] != v:
            out[count] = v
            count += 1
    return out[:count].copy()
