"""A rigid object with environment and manipulator point contacts (thesis section 5.3.3).

The object's twist is V = [v; w]: the world-frame velocity of the body-frame origin and the
angular velocity (d = 6). Contact i has a point p_i (world frame, relative to the body origin),
a unit normal n_i into the object and a 3 x 6 Jacobian J_i with v(p_i) = J_i V (for a point
fixed on the body J_i = [I, -[p_i]x]). Environment contacts define the mode lattice; manipulator
contacts are "following" (they move with the object at the contact point).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from planning.contact_modes import ContactRows
from planning.contact_modes.rows import tangent_directions
from planning.primitives.friction import friction_directions, generator_forces

if TYPE_CHECKING:
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.systems.framework import Context

KINDS = ("environment", "manipulator")


def point_jacobians(points: np.ndarray) -> np.ndarray:
    """(n, 3, 6) J_i = [I, -[p_i]x]: v(p_i) = v + w x p_i for V = [v; w]."""
    pts = np.asarray(points, float).reshape(-1, 3)
    jac = np.zeros((len(pts), 3, 6))
    jac[:, :, :3] = np.eye(3)
    x, y, z = pts.T
    zero = np.zeros_like(x)
    skew = np.stack([np.stack([zero, -z, y], 1), np.stack([z, zero, -x], 1),
                     np.stack([-y, x, zero], 1)], 1)
    jac[:, :, 3:] = -skew
    return jac


@dataclass(frozen=True)
class ContactSystem:
    """Object contacts in world frame: ``points`` (n, 3), ``normals`` (n, 3) into the object,
    ``friction`` (n,), ``force_max`` (n,) normal-force limit (inf = none), ``kind`` (n,) of
    'environment' | 'manipulator', ``gaps`` (n,) >= 0, ``jacobians`` (n, 3, 6); ``mass``,
    ``gravity`` (3,), ``com`` (3,) centre of mass relative to the body origin (world frame),
    ``inertia`` (3, 3) rotational inertia about the centre of mass (world frame; None: the solid
    unit cube's m/6 I). The quasi-static QP never uses the inertia; the forward check does."""

    points: np.ndarray
    normals: np.ndarray
    friction: np.ndarray
    force_max: np.ndarray
    kind: tuple[str, ...]
    gaps: np.ndarray
    jacobians: np.ndarray
    mass: float = 1.0
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tangent_planes: int = 2
    names: tuple[str, ...] = ()
    inertia: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = np.asarray(self.points).shape[0]
        if self.inertia is None:
            object.__setattr__(self, "inertia", np.eye(3) * self.mass / 6.0)
        inertia = np.asarray(self.inertia, float)
        if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T) or np.any(
                np.linalg.eigvalsh(inertia) <= 0):
            raise ValueError("inertia must be a symmetric positive definite 3 x 3 matrix")
        object.__setattr__(self, "inertia", inertia)
        if not self.mass > 0:
            raise ValueError("mass must be > 0")
        for name in ("friction", "force_max", "gaps"):
            if np.asarray(getattr(self, name)).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")
        if len(self.kind) != n or any(k not in KINDS for k in self.kind):
            raise ValueError(f"kind must be {n} entries of {KINDS}")
        if np.any(np.asarray(self.friction) < 0) or np.any(np.asarray(self.gaps) < 0):
            raise ValueError("friction and gaps must be >= 0")

    @classmethod
    def from_points(cls, points, normals, kind, friction, force_max=None, gaps=None,
                    mass: float = 1.0, gravity=(0.0, 0.0, -9.81), com=(0.0, 0.0, 0.0),
                    tangent_planes: int = 2, names=(), inertia=None) -> ContactSystem:
        """Point contacts fixed on the body (J_i = [I, -[p_i]x]); ``friction`` and
        ``force_max`` scalars or per contact (None: no limit); ``inertia`` about the centre
        of mass (None: solid unit cube, m/6 I)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        nrm = np.asarray(normals, float).reshape(-1, 3)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        n = len(pts)
        kinds = (kind,) * n if isinstance(kind, str) else tuple(kind)
        fmax = np.full(n, np.inf) if force_max is None else np.broadcast_to(
            np.asarray(force_max, float), (n,)).copy()
        return cls(pts, nrm, np.broadcast_to(np.asarray(friction, float), (n,)).copy(), fmax,
                   kinds, np.zeros(n) if gaps is None else np.asarray(gaps, float),
                   point_jacobians(pts), float(mass), np.asarray(gravity, float),
                   np.asarray(com, float), int(tangent_planes), tuple(names),
                   None if inertia is None else np.asarray(inertia, float))

    @classmethod
    def from_plant(cls, plant: MultibodyPlant, context: Context, body, manipulators=(),
                   friction: dict | None = None, force_max: dict | None = None,
                   margin: float = 1e-4, tangent_planes: int = 2) -> ContactSystem:
        """The contacts of ``body`` found by SceneGraph; see `planning.primitives.plant`."""
        from planning.primitives.plant import system_from_plant

        return system_from_plant(plant, context, body, manipulators, friction, force_max,
                                 margin, tangent_planes)

    @property
    def n_contacts(self) -> int:
        return int(np.asarray(self.points).shape[0])

    def indices(self, kind: str) -> np.ndarray:
        return np.array([i for i, k in enumerate(self.kind) if k == kind], dtype=np.int64)

    @property
    def environment(self) -> np.ndarray:
        return self.indices("environment")

    @property
    def manipulator(self) -> np.ndarray:
        return self.indices("manipulator")

    def tangents(self) -> np.ndarray:
        """(n, k, 3) tangent directions t_ij (eq. 4.3)."""
        return tangent_directions(self.normals, self.tangent_planes)

    def directions(self) -> np.ndarray:
        """(n, 2k, 3) friction directions d_il (eq. 5.10)."""
        return friction_directions(self.normals, self.tangents())

    def generators(self) -> np.ndarray:
        """(n, 2k, 6) wrench columns b_il = J_i^T (n_i + mu_i d_il) (eq. 5.31)."""
        forces = generator_forces(self.normals, self.directions(), self.friction)
        return np.einsum("nad,nla->nld", self.jacobians, forces)

    def gravity_wrench(self) -> np.ndarray:
        """(6,) [m g; c x m g]: the gravity wrench about the body origin."""
        f = self.mass * self.gravity
        return np.concatenate([f, np.cross(self.com, f)])

    def mass_matrix(self) -> np.ndarray:
        """(6, 6) spatial mass matrix for V = [v; w] at the body origin: kinetic energy
        1/2 V^T M V with the com velocity v - [c]x w, so M = [[m I, -m [c]x], [m [c]x,
        I_c - m [c]x^2]]."""
        c = np.asarray(self.com, float)
        cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        m = self.mass
        return np.block([[m * np.eye(3), -m * cx], [m * cx, self.inertia - m * cx @ cx]])

    def rows(self, contacts: np.ndarray | None = None) -> ContactRows:
        """Velocity rows N_i = n_i^T J_i, T_ij = t_ij^T J_i with gaps (eqs. 4.1-4.4)."""
        idx = self.environment if contacts is None else np.asarray(contacts, dtype=np.int64)
        normal = np.einsum("na,nad->nd", self.normals[idx], self.jacobians[idx])
        tangent = np.einsum("nka,nad->nkd", self.tangents()[idx], self.jacobians[idx])
        return ContactRows(normal, tangent.reshape(len(idx), self.tangent_planes, 6),
                           self.gaps[idx])
