"""Scenes and helpers shared by the contact-mode tests."""

from __future__ import annotations

import numpy as np

from planning.contact_modes import ContactRows, ModeLattice, contact_rows_from_points


def box_face_contacts(faces, h: float = 0.5):
    """Corner points and inward normals of a cube (half size h) touching walls on ``faces``.

    ``faces`` lists (axis, side): side -1 is the face at coordinate -h (e.g. (2, -1) = ground).
    """
    pts, nrm = [], []
    for axis, side in faces:
        others = [a for a in range(3) if a != axis]
        for s1 in (-1, 1):
            for s2 in (-1, 1):
                p = np.zeros(3)
                p[axis], p[others[0]], p[others[1]] = side * h, s1 * h, s2 * h
                n = np.zeros(3)
                n[axis] = -side
                pts.append(p)
                nrm.append(n)
    return np.array(pts), np.array(nrm)


def box_rows(faces, k: int = 2) -> ContactRows:
    pts, nrm = box_face_contacts(faces)
    return contact_rows_from_points(pts, nrm, tangent_planes=k)


BOX1 = [(2, -1)]
BOX2 = [(2, -1), (0, -1)]
BOX3 = [(2, -1), (0, -1), (1, -1)]
BETWEEN_WALLS = [(0, -1), (0, 1)]


def box_on_box(h: float = 0.5, k: int = 2) -> ContactRows:
    """Two free cubes stacked on the ground, d = 12, x = [v1, w1, v2, w2] at the centres.

    4 ground contacts under the bottom cube and 4 shared contacts at the corners of the top cube's
    bottom face (normal +z into the top cube, relative velocity top minus bottom).
    """
    o1, o2 = np.zeros(3), np.array([0.0, 0.0, 2 * h])
    ground = contact_rows_from_points(*box_face_contacts([(2, -1)], h), tangent_planes=k)
    pts = np.array([[sx * h, sy * h, h] for sx in (-1, 1) for sy in (-1, 1)])
    n = np.array([0.0, 0.0, 1.0])
    top = contact_rows_from_points(pts - o2, np.tile(n, (4, 1)), tangent_planes=k)
    bot = contact_rows_from_points(pts - o1, np.tile(n, (4, 1)), tangent_planes=k)
    z6 = np.zeros((4, 6))
    normal = np.vstack([np.hstack([ground.normal, z6]), np.hstack([-bot.normal, top.normal])])
    tz = np.zeros((4, k, 6))
    tangent = np.concatenate([
        np.concatenate([ground.tangent, tz], axis=2),
        np.concatenate([-bot.tangent, top.tangent], axis=2),
    ])
    return ContactRows(normal, tangent)


def realized_tokens(rows: ContactRows, x: np.ndarray, tol: float = 1e-7) -> list[str]:
    """Mode tokens of the velocity x (normal velocity N x + gap, tangent signs if touching)."""
    scale = max(1.0, float(np.abs(x).max()))
    normal = rows.normal @ x + rows.gap
    tangent = rows.tangent @ x
    out = []
    for i in range(rows.n_contacts):
        if normal[i] > tol * scale:
            out.append("+")
            continue
        assert abs(normal[i]) <= tol * scale, f"penetrating contact {i}: {normal[i]}"
        chars = ["+" if t > tol * scale else "-" if t < -tol * scale else "0" for t in tangent[i]]
        out.append("0" + "".join(chars))
    return out


def mode_set(lattice: ModeLattice) -> set[tuple[str, ...]]:
    return {tuple(m) for m in lattice.mode_list()}


def rotation(seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q
