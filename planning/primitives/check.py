"""Independent checks of a primitive: residuals and a forward LCP step (section 5.3.3).

Nothing here reads the QP: contact rows, friction directions and the LCP are rebuilt from the
raw points, normals, friction coefficients, mass and gravity of the `ContactSystem`.

Residuals: force balance sum f_i + m g = 0 and its moment (5.31); each force inside its
polyhedral cone (5.10); separating environment contacts carry no force, sliding ones carry
saturated friction that does not oppose... i.e. with f_t · v_t <= 0 (5.11-5.13); realised mode.

Forward step: the manipulator contacts move as V* implies (u_i = v*(p_i)); the velocity-impulse
LCP of Stewart and Trinkle (5.18-5.22) with impulses p = h lambda, initial twist V0 = V* and a
small h is solved by Drake's MobyLcpSolver (Lemke). A consistent quasi-static primitive is a
fixed point (V = V*); an inconsistent one accelerates away, by about h times its unbalanced
force. The mass matrix is diag(m I, I_c) with the solid-cube inertia m/6 I about the origin (an
assumption: `ContactSystem` carries no inertia; any positive definite choice has the same
fixed points).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import MathematicalProgram, MobyLcpSolver

from planning.contact_modes import contact_rows_from_points
from planning.primitives.system import ContactSystem

FORWARD_H = 1e-2
MODE_TOL = 1e-6


@dataclass
class CheckReport:
    """Outcome of `check_primitive`: ``ok`` and the measured errors."""

    ok: bool
    balance: float
    cone: float
    complementarity: float
    velocity_error: float
    forward_mode: list[str]
    realized_mode: list[str]
    messages: list[str] = field(default_factory=list)


def _directions(normals: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Tangent rows t_j (eq. 4.3) and friction directions ±(n x t_j), own construction."""
    from planning.contact_modes.rows import tangent_directions

    t = tangent_directions(normals, k)
    rays = np.cross(normals[:, None, :], t)
    return t, np.stack([rays, -rays], axis=2).reshape(len(normals), -1, 3)


def _lever(p: np.ndarray) -> np.ndarray:
    """(n, 6, 3): the wrench [f; p x f] of a force f at p is lever @ f."""
    out = np.zeros((len(p), 6, 3))
    out[:, :3, :] = np.eye(3)
    for i, q in enumerate(p):
        out[i, 3:, :] = [[0, -q[2], q[1]], [q[2], 0, -q[0]], [-q[1], q[0], 0]]
    return out


def residuals(system: ContactSystem, v: np.ndarray, f_env: np.ndarray, f_man: np.ndarray
              ) -> tuple[float, float, float]:
    """(balance, cone, complementarity) residuals of V* and the contact forces (newtons)."""
    env, man = system.environment, system.manipulator
    forces = np.zeros((system.n_contacts, 3))
    forces[env], forces[man] = f_env, f_man
    g = system.mass * system.gravity
    wrench = np.einsum("nij,nj->i", _lever(system.points), forces)
    wrench += np.concatenate([g, np.cross(system.com, g)])
    _, dirs = _directions(system.normals, system.tangent_planes)
    cone = 0.0
    for i, f in enumerate(forces):
        fn = f @ system.normals[i]
        ft = dirs[i] @ (f - fn * system.normals[i])  # components along each d
        # polyhedral cone with ±t_x, ±t_y (k = 2): |f_x| + |f_y| <= mu f_n (L1 diamond).
        excess = np.sum(np.abs(ft[::2])) - system.friction[i] * fn
        cone = max(cone, -fn, excess if system.tangent_planes == 2 else 0.0)
    rows = contact_rows_from_points(system.points[env], system.normals[env],
                                    tangent_planes=system.tangent_planes, gaps=system.gaps[env])
    comp = 0.0
    sep = rows.normal @ v + rows.gap
    vel = (system.points[env] * 0 + v[:3]) + np.cross(v[3:], system.points[env])
    for e, i in enumerate(env):
        fn = forces[i] @ system.normals[i]
        comp = max(comp, abs(fn * sep[e]))
        vt = vel[e] - (vel[e] @ system.normals[i]) * system.normals[i]
        ft = forces[i] - fn * system.normals[i]
        if np.linalg.norm(vt) > MODE_TOL:
            dissipation = max(0.0, ft @ vt)  # friction must not push along the sliding
            saturation = abs(np.sum(np.abs(dirs[i] @ ft)[::2]) - system.friction[i] * fn)
            comp = max(comp, dissipation, saturation)
    return float(np.linalg.norm(wrench)), float(cone), float(comp)


def forward_step(system: ContactSystem, v_star: np.ndarray, h: float = FORWARD_H
                 ) -> np.ndarray | None:
    """The twist after one velocity-impulse LCP step from V0 = V*, manipulators following V*
    (eqs. 5.18-5.22, Lemke); None when the LCP solver fails."""
    n, k = system.n_contacts, system.tangent_planes
    nd = 2 * k
    _, dirs = _directions(system.normals, k)
    lever = _lever(system.points)  # wrench of a unit force, and transpose: point velocity
    wn = np.einsum("nij,nj->in", lever, system.normals)  # (6, n)
    wf = np.einsum("nij,nlj->inl", lever, dirs).reshape(6, n * nd)
    inertia = np.eye(6) * system.mass
    inertia[3:, 3:] *= 1.0 / 6.0
    a = np.linalg.inv(inertia)
    g = system.mass * system.gravity
    b0 = v_star + h * a @ np.concatenate([g, np.cross(system.com, g)])
    u = np.zeros((n, 3))  # velocities of the other bodies at the contacts
    man = system.manipulator
    u[man] = v_star[:3] + np.cross(v_star[3:], system.points[man])
    c_n = np.einsum("na,na->n", system.normals, u) - system.gaps / h
    c_f = np.einsum("nla,na->nl", dirs, u).ravel()
    e = np.kron(np.eye(n), np.ones((nd, 1)))
    m = np.block([[wn.T @ a @ wn, wn.T @ a @ wf, np.zeros((n, n))],
                  [wf.T @ a @ wn, wf.T @ a @ wf, e],
                  [np.diag(system.friction), -e.T, np.zeros((n, n))]])
    q = np.concatenate([wn.T @ b0 - c_n, wf.T @ b0 - c_f, np.zeros(n)])
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(len(q), "z")
    prog.AddLinearComplementarityConstraint(m, q, z)
    result = MobyLcpSolver().Solve(prog)
    if not result.is_success():
        return None
    zs = result.GetSolution(z)
    return b0 + a @ (wn @ zs[:n] + wf @ zs[n:n + n * nd])


def mode_of(system: ContactSystem, v: np.ndarray, tol: float = MODE_TOL) -> list[str]:
    """Environment mode tokens of the twist v (own rows, tolerance ``tol``)."""
    env = system.environment
    rows = contact_rows_from_points(system.points[env], system.normals[env],
                                    tangent_planes=system.tangent_planes, gaps=system.gaps[env])
    out = []
    for nv, tv in zip(rows.normal @ v + rows.gap, rows.tangent @ v, strict=True):
        out.append("+" if nv > tol else "0" + "".join(
            "+" if t > tol else "-" if t < -tol else "0" for t in tv))
    return out


def check_primitive(system: ContactSystem, prim, h: float = FORWARD_H, force_tol: float = 1e-5,
                    velocity_tol: float | None = None) -> CheckReport:
    """Residual and forward checks of an optimal primitive (see module docstring).

    ``velocity_tol`` defaults to 1e-3 h |g|: an unbalanced force under 0.1% of the weight.
    """
    v = np.asarray(prim.object_velocity, float)
    scale = system.mass * np.linalg.norm(system.gravity)
    bal, cone, comp = residuals(system, v, prim.environment_forces, prim.manipulator_forces)
    vf = forward_step(system, v, h)
    tol_v = 1e-3 * h * np.linalg.norm(system.gravity) if velocity_tol is None else velocity_tol
    err = np.inf if vf is None else float(np.linalg.norm(vf - v))
    fmode = [] if vf is None else mode_of(system, vf)
    msgs = []
    for name, val in (("balance", bal), ("cone", cone), ("complementarity", comp)):
        if val > force_tol * max(1.0, scale):
            msgs.append(f"{name} residual {val:.3g}")
    if err > tol_v:
        msgs.append(f"forward velocity error {err:.3g} > {tol_v:.3g}")
    if fmode != list(prim.realized_mode):
        msgs.append(f"forward mode {fmode} != realised {prim.realized_mode}")
    return CheckReport(not msgs, bal, cone, comp, err, fmode, list(prim.realized_mode), msgs)
