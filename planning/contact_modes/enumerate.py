"""Contact-mode enumeration: cs-modes by the convex-hull method, all modes by arrangements.

The rows are first split into the connected components of their vector matroid (a direct sum,
section 4.3.3): the modes of independent parts (the legs of a quadruped, an arm's fingertip)
are the products of the parts' modes. Gaps phi > 0 are handled by the lifting of section 4.7:
N' = [N, phi], T' = [T, 0] on y = (x, t), with t > 0 a separating pseudo-contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.contact_modes import jit_partial
from planning.contact_modes.lattice import ModeLattice
from planning.contact_modes.partial import partial_modes
from planning.contact_modes.rows import ContactRows
from planning.contact_modes.ss_modes import ss_modes
from planning.geometry.cone import cone_faces
from planning.geometry.jit_cone import OK, cs_faces
from planning.geometry.linalg import DEFAULT_TOL, row_space
from planning.geometry.matroid import matroid_components
from planning.geometry.signs import lexsort_rows

METHODS = ("partial", "partial-cs", "zonotope")


@dataclass(frozen=True)
class CsModes:
    """Contacting/separating modes: ``separating[m, i]``, a velocity ``samples[m]`` realising
    mode m and the dimension ``dims[m]`` of its velocity set (faces of H(N, phi), Thm 4.1)."""

    separating: np.ndarray
    samples: np.ndarray
    dims: np.ndarray

    def __len__(self) -> int:
        return int(self.separating.shape[0])


def lift(rows: ContactRows) -> tuple[np.ndarray, np.ndarray, bool]:
    """Homogenised rows (eq. 4.26): ([N, phi] plus the row of t, [T, 0]) when any gap > 0."""
    if not (rows.gap > 0).any():
        return rows.normal, rows.tangent, False
    n, k, d = rows.tangent.shape
    normal = np.vstack([np.column_stack([rows.normal, rows.gap]), np.eye(d + 1)[d]])
    tangent = np.concatenate([rows.tangent, np.zeros((n, k, 1))], axis=2)
    return normal, np.concatenate([tangent, np.zeros((1, k, d + 1))]), True


def _unlift(samples: np.ndarray, lifted: bool) -> np.ndarray:
    if not lifted:
        return samples
    return samples[:, :-1] / samples[:, -1:]


def enumerate_cs_modes(rows: ContactRows, tol: float = DEFAULT_TOL,
                       compiled: bool = True) -> CsModes:
    """Contacting/separating modes by the convex-hull method (Algorithm 4).

    ``compiled``: try the one-call compiled fast path (`jit_cone.cs_faces`) first; the numpy
    pipeline runs when it does not apply (and always with ``compiled=False``, the reference).
    """
    normal, _, lifted = lift(rows)
    if compiled:
        status, sep, samples, dims = cs_faces(np.ascontiguousarray(normal), rows.n_contacts,
                                              lifted, tol)
        if status == OK:
            return CsModes(sep, samples, dims)
    faces = cone_faces(normal, tol, covers=False)
    sep, samples, dims = ~faces.tight, faces.samples, faces.dims
    if lifted:
        keep = sep[:, -1]
        sep, samples, dims = sep[keep][:, : rows.n_contacts], samples[keep], dims[keep] - 1
    order = lexsort_rows(sep) if sep.shape[1] else np.arange(sep.shape[0])
    return CsModes(sep[order], _unlift(samples, lifted)[order], dims[order])


def _component(normal: np.ndarray, tangent: np.ndarray, method: str, homog: bool, tol: float):
    """Modes of one matroid component (its rows expressed on their row space), one cs-mode at
    a time (methods 'partial-cs' and 'zonotope')."""
    n, k, d = tangent.shape
    basis = row_space(np.vstack([normal, tangent.reshape(-1, d)]), d, tol)
    if basis.shape[1] == 0:
        z = np.zeros((1, n), dtype=bool)
        return z, np.zeros((1, n, k), np.int8), np.zeros((1, d)), np.zeros(1, np.int64)
    nr, tr = normal @ basis, tangent @ basis
    faces = cone_faces(nr, tol)
    seps, tans, xs, dims = [], [], [], []
    for j in range(len(faces)):
        tight = faces.tight[j]
        if homog and tight[-1]:
            continue
        if not tight.any():
            s, x, dm = np.zeros((1, 0, k), np.int8), faces.samples[j : j + 1], faces.dims[j : j + 1]
        else:
            s, x, dm = ss_modes(nr, tr, tight, method.removesuffix("-cs"), tol)
        tan = np.zeros((s.shape[0], n, k), dtype=np.int8)
        tan[:, tight] = s
        seps.append(np.tile(~tight, (s.shape[0], 1)))
        tans.append(tan)
        xs.append(x)
        dims.append(dm)
    return np.vstack(seps), np.concatenate(tans), np.vstack(xs) @ basis.T, np.concatenate(dims)


def _combine(parts, groups, normal, tangent):
    """Cartesian product of the components' modes; one sample solving all components at once."""
    n, k, d = tangent.shape
    sizes = [p[0].shape[0] for p in parts]
    grid = np.indices(sizes).reshape(len(parts), -1)
    total = grid.shape[1]
    sep = np.zeros((total, n), dtype=bool)
    tan = np.zeros((total, n, k), dtype=np.int8)
    dims = np.zeros(total, dtype=np.int64)
    if len(parts) == 1:
        sep[:, groups[0]], tan[:, groups[0]] = parts[0][0], parts[0][1]
        return sep, tan, parts[0][2], parts[0][3]
    stacked, values = [], []
    for (s, t, x, dm), idx, g in zip(parts, grid, groups, strict=True):
        sep[:, g], tan[:, g] = s[idx], t[idx]
        dims += dm[idx]
        a = np.vstack([normal[g], tangent[g].reshape(-1, d)])
        stacked.append(a)
        values.append((x @ a.T)[idx])
    samples = np.hstack(values) @ np.linalg.pinv(np.vstack(stacked)).T
    return sep, tan, samples, dims


def enumerate_modes(
    rows: ContactRows, method: str = "partial", tol: float = DEFAULT_TOL, compiled: bool = True
) -> ModeLattice:
    """All contact modes (cs-mode plus tangent signs of contacting contacts) of a scene.

    ``method='partial'``: one partial hyperplane arrangement for all cs-modes (section 4.6.2,
    tangent rows cut only where their contact touches); ``'partial-cs'``: Algorithm 6 once per
    cs-mode (cs-modes from Algorithm 4); ``'zonotope'``: Algorithm 5 once per cs-mode.
    ``compiled`` (method 'partial'): one compiled call (`jit_partial.partial_modes`) instead of
    the numpy pipeline of `partial.partial_modes` (the reference, same modes in the same order).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    normal, tangent, lifted = lift(rows)
    n = rows.n_contacts
    d = tangent.shape[2]
    if method == "partial" and compiled and n:
        sep, tan, samples, dims = jit_partial.partial_modes(
            np.ascontiguousarray(normal), np.ascontiguousarray(tangent), lifted, n, tol)
        return ModeLattice(sep, tan, samples, dims)
    if method == "partial":
        modes, rank_all = partial_modes(normal, tangent, lifted, tol)
        dims = modes.dims + d - rank_all - (1 if lifted else 0)
        sep = np.ascontiguousarray(modes.code[:, :n, 0] > 0)
        tan = np.ascontiguousarray(modes.code[:, :n, 1:])
        return ModeLattice(sep, tan, _unlift(modes.samples, lifted), dims)
    return _sorted(_per_cs_mode(normal, tangent, lifted, method, n, tol))


def _per_cs_mode(normal, tangent, lifted: bool, method: str, n: int, tol: float) -> ModeLattice:
    """Modes by one sliding/sticking enumeration per cs-mode and matroid component."""
    n_all, k, d = tangent.shape
    all_rows = np.vstack([normal, tangent.reshape(-1, d)])
    labels = matroid_components(all_rows, np.concatenate([np.arange(n_all),
                                np.repeat(np.arange(n_all), k)]), tol)[:n_all]
    groups = [np.flatnonzero(labels == c) for c in np.unique(labels)]
    parts = []
    for g in groups:
        homog = lifted and g[-1] == n_all - 1
        parts.append(_component(normal[g], tangent[g], method, homog, tol))
    sep, tan, samples, dims = _combine(parts, groups, normal, tangent)
    rank_all = row_space(all_rows, d, tol).shape[1]
    dims = dims + d - rank_all - (1 if lifted else 0)
    return ModeLattice(sep[:, :n], tan[:, :n], _unlift(samples, lifted), dims)


def _sorted(lat: ModeLattice) -> ModeLattice:
    code = np.concatenate([lat.separating[:, :, None].astype(np.int8), lat.tangent], axis=2)
    code = code.reshape(len(lat), -1)
    order = lexsort_rows(code) if code.shape[1] else np.arange(len(lat))
    return ModeLattice(lat.separating[order], lat.tangent[order], lat.samples[order],
                       lat.dims[order])
