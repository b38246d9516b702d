"""Face lattice of a polytope from its vertex-facet incidence (Kaibel and Pfetsch, section 4.5.1).

Faces are sets of points closed under intersection with facets: the faces covered by a face H
are the inclusion-maximal sets among H & F over facets F not containing H.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FaceLattice:
    """Faces of a polytope as point masks, from the whole polytope down to the empty face.

    ``points[j, i]``: point i lies on face j; ``dims[j]``: face dimension (-1 for the empty face);
    ``covers``: (k, 2) array of (lower, upper) face indices of the Hasse diagram.
    """

    points: np.ndarray
    dims: np.ndarray
    covers: np.ndarray

    def __len__(self) -> int:
        return int(self.dims.shape[0])


def _to_int(mask: np.ndarray) -> int:
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


def _to_masks(bits: list[int], n: int) -> np.ndarray:
    nbytes = max(1, (n + 7) // 8)
    raw = b"".join(b.to_bytes(nbytes, "little") for b in bits)
    arr = np.frombuffer(raw, dtype=np.uint8).reshape(len(bits), nbytes)
    return np.unpackbits(arr, axis=1, bitorder="little")[:, :n].astype(bool)


def _maximal(cands: set[int]) -> list[int]:
    return [c for c in cands if not any(c != o and c & o == c for o in cands)]


def face_lattice(incidence: np.ndarray, dimension: int) -> FaceLattice:
    """All faces of a ``dimension``-polytope with point-facet ``incidence`` (points x facets).

    Kaibel-Pfetsch closure: each face is the intersection of the facets containing it, so the
    faces one rank down from H are the maximal proper sets H & F. Runs in O(faces * facets).
    """
    inc = np.asarray(incidence, dtype=bool)
    if inc.ndim != 2:
        raise ValueError(f"incidence must be 2-D (points x facets), got shape {inc.shape}")
    n = inc.shape[0]
    facets = [_to_int(inc[:, f]) for f in range(inc.shape[1])]
    whole = (1 << n) - 1
    index: dict[int, int] = {whole: 0}
    dims, covers = [dimension], []
    level, d = ([whole] if n else []), dimension
    while level:
        below: list[int] = []
        for h in level:
            cands = {h & f for f in facets} - {h, 0}
            for c in _maximal(cands):
                if c not in index:
                    index[c] = len(dims)
                    dims.append(d - 1)
                    below.append(c)
                covers.append((index[c], index[h]))
            if not cands:
                covers.append((-1, index[h]))
        level, d = below, d - 1
    empty = len(dims)
    dims.append(-1)
    cov = np.array([(empty if lo < 0 else lo, hi) for lo, hi in covers], dtype=np.int64)
    points = _to_masks(list(index.keys()) + [0], n)
    return FaceLattice(points, np.array(dims, dtype=np.int64), cov.reshape(-1, 2))
