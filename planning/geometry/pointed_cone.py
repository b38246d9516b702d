"""Faces of a full-dimensional pointed cone {z : C z >= 0} by double description, in bit masks.

The hull step of Algorithm 4 without Qhull: the facets of the polar cross-section are the cone's
extreme rays (eq. 4.12), found here by the double-description method (Motzkin et al.; Fukuda and
Prodon's combinatorial adjacency test). Each ray's tight rows are one int64 bit mask, so a cone
with up to 62 rows is handled with a few vectorised integer operations per inserted row. The
faces (the face lattice of section 4.5.1) are then built one dimension at a time from the apex
(every row tight) and the rays: the faces covering a face are the inclusion-minimal joins of it
with one more ray, whose tight set is the intersection of the two tight sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from planning.geometry.linalg import DEFAULT_TOL, inverse

MAX_ROWS = 62
"""Most rows a bit-mask cone takes (one int64 bit per row, the sign bit left free)."""


@dataclass(frozen=True)
class MaskFaces:
    """Faces of the cone: ``masks[j]`` the tight rows of face j as bits (bit i: row i),
    ``dims[j]`` its dimension, ``samples[j]`` a relative-interior point (the sum of its rays)."""

    masks: np.ndarray
    dims: np.ndarray
    samples: np.ndarray


def independent_rows(c: np.ndarray, tol: float) -> np.ndarray:
    """Indices of rank-many independent rows of ``c`` (pivoted QR of c^T, |R_jj| > ``tol``)."""
    qr, jpvt = scipy.linalg.lapack.dgeqp3(c.T)[:2]
    return jpvt[: int(np.count_nonzero(np.abs(qr.diagonal()) > tol))].astype(np.int64) - 1


def _initial_rays(c: np.ndarray, basis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rays of the simplicial cone of the basis rows: C_B z = e_j, tight on the other rows."""
    rays = inverse(c[basis]).T
    rays /= np.sqrt(np.einsum("ij,ij->i", rays, rays))[:, None]
    bits = np.left_shift(np.int64(1), basis)
    return rays, bits.sum() - bits


def _insert(rays: np.ndarray, masks: np.ndarray, h: np.ndarray, bit: int,
            tol: float) -> tuple[np.ndarray, np.ndarray]:
    """One double-description step: intersect the cone with h z >= 0 (``bit``: h's row bit).
    Rays on h gain the bit; a positive and a negative ray are adjacent when no third ray is
    tight on every row they share (Fukuda and Prodon's combinatorial test, exact when the rays
    are all the extreme rays of a pointed cone) and give one new ray on h."""
    v = rays @ h
    pos, neg = v > tol, v < -tol
    masks = masks | (~(pos | neg) * bit)
    if not neg.any():
        return rays, masks
    common = masks[:, None] & masks[None, :]
    pp, qq = (pos[:, None] & neg[None, :]).nonzero()
    common = common[pp, qq]
    adjacent = np.count_nonzero((masks[None, :] & common[:, None]) == common[:, None], 1) == 2
    pp, qq = pp[adjacent], qq[adjacent]
    new = v[pp, None] * rays[qq] - v[qq, None] * rays[pp]
    new /= np.sqrt(np.einsum("ij,ij->i", new, new))[:, None]
    keep = ~neg
    return (np.concatenate([rays[keep], new]),
            np.concatenate([masks[keep], common[adjacent] | bit]))


def _covers(level: np.ndarray, ray_masks: np.ndarray) -> np.ndarray:
    """Tight sets of the faces covering the faces ``level`` (one dimension up): the smallest
    faces holding a face and one more ray (tight set G & ray) that are inclusion-minimal (their
    tight sets inclusion-maximal), the dual of the Kaibel-Pfetsch step of section 4.5.1."""
    cand = level[:, None] & ray_masks[None, :]
    proper = cand != level[:, None]
    a, b = cand[:, :, None], cand[:, None, :]
    bigger = ((a & b) == a) & (a != b) & proper[:, None, :]  # cand b strictly holds cand a
    return np.unique(cand[proper & ~bigger.any(axis=2)])


def pointed_cone_faces(c: np.ndarray, tol: float = DEFAULT_TOL,
                       basis: np.ndarray | None = None) -> MaskFaces | None:
    """All faces of {z : C z >= 0} for unit rows C (n, r) of rank r (a pointed cone), n <=
    `MAX_ROWS`. Face dims run 0 (apex) to r. None when the cone has no interior point (some
    row is tight on every ray: an implicit equality) or the rows are not of full rank.
    ``basis``: r independent rows to start from (default: by pivoted QR)."""
    n, r = c.shape
    if n > MAX_ROWS:
        raise ValueError(f"at most {MAX_ROWS} rows, got {n}")
    basis = independent_rows(c, 1e3 * tol) if basis is None else basis
    if basis.size != r:
        return None
    rays, masks = _initial_rays(c, basis)
    rest = np.ones(n, dtype=bool)
    rest[basis] = False
    for i in rest.nonzero()[0].tolist():
        rays, masks = _insert(rays, masks, c[i], 1 << i, tol)
    if np.bitwise_and.reduce(masks) != 0:
        return None
    levels = [np.array([(1 << n) - 1], dtype=np.int64), masks]
    for _ in range(r - 2):  # dims 2 .. r - 1; the only face of dim r is the whole cone
        levels.append(_covers(levels[-1], masks))
    faces = np.concatenate(levels + [np.zeros(1, np.int64)] * (r > 1))
    sizes = [lv.size for lv in levels] + [1] * (r > 1)
    inc = ((faces[:, None] & masks[None, :]) == faces[:, None]).astype(np.float64)
    return MaskFaces(faces, np.repeat(np.arange(len(sizes)), sizes), inc @ rays)


def mask_bits(masks: np.ndarray, n: int) -> np.ndarray:
    """Bit masks (f,) as a bool matrix (f, n), column i the bit of row i."""
    return ((masks[:, None] >> np.arange(n, dtype=np.int64)[None, :]) & 1).astype(bool)
