"""Fast exact operations on sign-vector rows (entries in {-1, 0, 1, 2}): packing, unique, sort."""

from __future__ import annotations

import functools

import numpy as np


def pack_signs(signs: np.ndarray) -> np.ndarray:
    """Pack rows of small integers (-1..2) into uint64 words, 2 bits each, first entry most
    significant, so that comparing word rows lexicographically compares the sign rows."""
    s = np.asarray(signs).reshape(signs.shape[0], -1).astype(np.uint64) + np.uint64(1)
    m = s.shape[1]
    words = max(1, -(-m // 32))
    pad = np.zeros((s.shape[0], words * 32 - m), dtype=np.uint64)
    s = np.hstack([s, pad]).reshape(s.shape[0], words, 32)
    shifts = np.uint64(2) * np.arange(31, -1, -1, dtype=np.uint64)
    return np.bitwise_or.reduce(s << shifts, axis=2)


_BOOL_KEY_BITS = 52
"""Most columns of a bool row packed into one exact float64 key (2^52 < 2^53)."""


def lexsort_rows(signs: np.ndarray) -> np.ndarray:
    """Permutation sorting the sign rows lexicographically (stable)."""
    if signs.dtype == bool and 0 < signs.shape[1] <= _BOOL_KEY_BITS:
        # One binary number per row, first column most significant: exact in float64.
        weights = np.ldexp(1.0, np.arange(signs.shape[1] - 1, -1, -1))
        return np.argsort(signs @ weights, kind="stable")
    words = pack_signs(signs)
    return np.lexsort(words.T[::-1]) if words.shape[1] > 1 else np.argsort(words[:, 0],
                                                                              kind="stable")


def unique_rows(signs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(first index of each distinct row, inverse labels), like np.unique(axis=0) but faster."""
    words = pack_signs(signs)
    if words.shape[1] == 1:
        _, first, inverse = np.unique(words[:, 0], return_index=True, return_inverse=True)
        return first, inverse.ravel()
    _, first, inverse = np.unique(words, axis=0, return_index=True, return_inverse=True)
    return first, inverse.ravel()


# Balanced-ternary digits per float64 key word: 3^33 / 2 < 2^53, so sums are exact.
_DIGITS_PER_KEY = 33


@functools.lru_cache(maxsize=256)
def key_weights(m: int) -> np.ndarray:
    """(m, w) weights turning rows of m signs in {-1, 0, 1} into w exact float keys (an
    input-independent table for each m, computed once and read-only).

    Entry j goes to word j // 33 with weight 3^(32 - j % 33): a balanced-ternary number, so
    comparing key rows lexicographically compares the sign rows lexicographically.
    """
    words = max(1, -(-m // _DIGITS_PER_KEY))
    j = np.arange(m)
    out = np.zeros((m, words))
    out[j, j // _DIGITS_PER_KEY] = 3.0 ** (_DIGITS_PER_KEY - 1 - j % _DIGITS_PER_KEY)
    out.setflags(write=False)  # a shared table, one per m
    return out


def sign_keys(signs: np.ndarray) -> np.ndarray:
    """(f, w) float keys of sign rows (entries in {-1, 0, 1}; any trailing shape is flattened)."""
    flat = signs.reshape(signs.shape[0], -1)
    return flat @ key_weights(flat.shape[1])
