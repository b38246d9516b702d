"""Independent checks of a primitive: residuals and a hybrid force-velocity LCP step (5.3.3).

Nothing here reads the QP: contact rows, friction directions and the LCP are rebuilt from the
raw points, normals, friction coefficients, mass, inertia and gravity of the `ContactSystem`;
of the primitive only V*, its realised mode and its contact forces are read.

Residuals: force balance sum f_i + m g = 0 and its moment (5.31); each force inside its
polyhedral cone (5.10); separating environment contacts carry no force; sliding ones carry
saturated friction with f_t . v_t <= 0 (5.11-5.13); the realised mode.

Forward step, hybrid force-velocity control (Hou and Mason's follow-up of the thesis). A
velocity-controlled following finger is indeterminate at velocity level: prescribed to move
with V*, its normal gap rate is 0 and complementarity (5.20) admits ANY normal impulse >= 0,
the finger's quasi-static force included but also 0 (then the floor's friction decelerates a
sliding box by mu g h, the failure seen with purely velocity-controlled fingers). The
quasi-static primitive *chooses* the finger's normal force, so the check must be told it:
each manipulator contact's normal direction is force controlled at the primitive's normal
force F_n (a known impulse h F_n n_i), its tangential directions velocity controlled, moving
as V* implies at the contact (u_i = v*(p_i)). The finger's friction is an LCP unknown in the
polyhedral cone of the known normal impulse (0 <= sigma _|_ mu h F_n - e^T lambda_f >= 0), so
the finger may slip relative to the object. Environment contacts are the velocity-impulse LCP
of Stewart and Trinkle (5.18-5.22) with impulses p = h lambda, V0 = V*, small h, M the
system's spatial mass matrix; Drake's MobyLcpSolver (Lemke) solves it. A consistent
quasi-static primitive is a fixed point (V = V*); an inconsistent one accelerates away by
about h times its unbalanced force.

Failure classes (`CheckReport.failure_class`):
- 'sector_sliding': rule 5.36 vs maximal dissipation. An environment contact slides inside an
  open sector of the friction polygon (two tangent signs nonzero) and the primitive's friction
  there is not at the polygon vertex most opposite to its sliding velocity: rule 5.36 lets the
  two generators of the sector carry friction anywhere on the polygon edge, while maximal
  dissipation (5.11, the LCP 5.21) puts it at the vertex (the whole edge only on the
  diagonal). The class is given only when the LCP with those contacts' forces prescribed (as
  known impulses) reproduces V* and the mode, so the sector rule is the only disagreement.
- 'improper': the primitive's forces follow the law of a mode it does not realise.
- 'unexplained': any other failure.

Solver tolerance: the QP's generator multipliers are >= 0 only to ~1e-7, so a palm point that
carries no force may come out at -1e-7 N. `check_primitive` reads manipulator normal forces
within ``force_tol`` below 0 as 0 N (a contact that does not push), not as a finger that pulls;
told -1e-7 N, the LP has no solution (a pulling contact is rejected), which was the cause of
every former 'unexplained' failure (Box 2 + Palm X / Z).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import MathematicalProgram, MobyLcpSolver

from planning.contact_modes import contact_rows_from_points
from planning.primitives.system import ContactSystem

FORWARD_H = 1e-2
MODE_TOL = 1e-6
DISSIPATION_TOL = 1e-6  # relative: vertices within this of the maximal dissipation tie
FAILURE_CLASSES = ("sector_sliding", "improper", "unexplained")


@dataclass
class CheckReport:
    """Outcome of `check_primitive`: ``ok``, the measured errors and, on failure, its class."""

    ok: bool
    balance: float
    cone: float
    complementarity: float
    velocity_error: float
    forward_mode: list[str]
    realized_mode: list[str]
    messages: list[str] = field(default_factory=list)
    failure_class: str | None = None  # None when ok; one of FAILURE_CLASSES
    sector_contacts: list[int] = field(default_factory=list)  # off-vertex sector sliding
    forward: str = "reproduced"  # 'reproduced' | 'nonunique' | 'sector' | 'inconsistent'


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


def _point_velocity(v: np.ndarray, points: np.ndarray) -> np.ndarray:
    return v[:3] + np.cross(v[3:], points)


def _all_forces(system: ContactSystem, f_env, f_man) -> np.ndarray:
    forces = np.zeros((system.n_contacts, 3))
    forces[system.environment] = np.asarray(f_env, float).reshape(-1, 3)
    forces[system.manipulator] = np.asarray(f_man, float).reshape(-1, 3)
    return forces


def residuals(system: ContactSystem, v: np.ndarray, f_env: np.ndarray, f_man: np.ndarray
              ) -> tuple[float, float, float]:
    """(balance, cone, complementarity) residuals of V* and the contact forces (newtons)."""
    env = system.environment
    forces = _all_forces(system, f_env, f_man)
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
    vel = _point_velocity(v, system.points[env])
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


def off_vertex_sector_contacts(system: ContactSystem, v: np.ndarray, f_env: np.ndarray,
                               tol: float = 1e-6) -> list[int]:
    """Environment contacts (system indices) sliding inside an open sector whose friction is
    not in mu f_n conv{d_l : d_l maximises -v_t . d_l} (maximal dissipation, 5.11)."""
    env = system.environment
    t, dirs = _directions(system.normals, system.tangent_planes)
    forces = np.zeros((system.n_contacts, 3))
    forces[env] = np.asarray(f_env, float).reshape(-1, 3)
    vel = _point_velocity(v, system.points)
    out = []
    for i in env:
        n = system.normals[i]
        if vel[i] @ n > MODE_TOL:
            continue  # separating
        vt = vel[i] - (vel[i] @ n) * n
        signs = np.where(np.abs(t[i] @ vt) > MODE_TOL, 1, 0)
        if np.count_nonzero(signs) < 2:
            continue  # sticking or sliding on a ray: 5.36 and 5.11 agree
        diss = -(dirs[i] @ vt)
        best = diss >= diss.max() - DISSIPATION_TOL * max(1.0, abs(diss.max()))
        fn = forces[i] @ n
        ft = forces[i] - fn * n
        comp = dirs[i] @ ft  # components along each d (d_l pairs are ±)
        # friction on the vertices `best` only: no component along a non-best direction
        # that is also active on the opposing edge (for the k = 2 diamond: along each axis
        # the component must be zero unless that axis' opposing vertex is a best one).
        bad = False
        for axis in range(len(dirs[i]) // 2):
            plus, minus = 2 * axis, 2 * axis + 1
            c = comp[plus]  # = -comp[minus]
            if c > tol * max(1.0, fn) and not best[plus]:
                bad = True
            if c < -tol * max(1.0, fn) and not best[minus]:
                bad = True
        if bad:
            out.append(int(i))
    return out


def forward_step(system: ContactSystem, v_star: np.ndarray, h: float = FORWARD_H,
                 manipulator_normal: np.ndarray | None = None,
                 prescribed: dict[int, np.ndarray] | None = None) -> np.ndarray | None:
    """The twist after one velocity-impulse LCP step from V0 = V* (eqs. 5.18-5.22, Lemke);
    None when the LCP solver fails.

    ``manipulator_normal`` (n_m,) normal forces (N) of the manipulator contacts: hybrid
    force-velocity control, normal force controlled at these values, tangential motion
    following V* (module docstring). None: purely velocity-controlled following manipulators
    (normal and tangential), whose normal impulses are then indeterminate LCP unknowns.
    ``prescribed`` maps environment contact indices to known forces (N), applied as impulses
    and removed from the LCP.
    """
    n_all, k = system.n_contacts, system.tangent_planes
    nd = 2 * k
    prescribed = prescribed or {}
    _, dirs_all = _directions(system.normals, k)
    lever_all = _lever(system.points)
    man = [int(i) for i in system.manipulator]
    hybrid = manipulator_normal is not None
    known = np.zeros((n_all, 3))  # known forces on the object
    if hybrid:
        fn_m = np.asarray(manipulator_normal, float).reshape(len(man))
        for j, i in enumerate(man):
            known[i] = fn_m[j] * system.normals[i]
    for i, f in prescribed.items():
        known[int(i)] = np.asarray(f, float)
    # LCP contacts: with a normal unknown (unilateral) and with friction unknowns.
    unilateral = [int(i) for i in system.environment if int(i) not in prescribed]
    if not hybrid:
        unilateral += man
    frictional = unilateral + (man if hybrid else [])
    nu, nf = len(unilateral), len(frictional)
    a = np.linalg.inv(system.mass_matrix())
    g = system.mass * system.gravity
    w_known = np.einsum("nij,nj->i", lever_all, known)
    b0 = v_star + h * a @ (np.concatenate([g, np.cross(system.com, g)]) + w_known)
    u = np.zeros((n_all, 3))  # velocities of the other bodies at the contacts
    u[man] = _point_velocity(v_star, system.points[man])
    wn = np.einsum("nij,nj->in", lever_all[unilateral], system.normals[unilateral])  # (6, nu)
    wf = np.einsum("nij,nlj->inl", lever_all[frictional], dirs_all[frictional]).reshape(
        6, nf * nd)
    c_n = np.einsum("na,na->n", system.normals[unilateral], u[unilateral]) - (
        system.gaps[unilateral] / h)
    c_f = np.einsum("nla,na->nl", dirs_all[frictional], u[frictional]).ravel()
    e = np.kron(np.eye(nf), np.ones((nd, 1)))  # (nf nd, nf)
    mu = system.friction[frictional]
    u_mat = np.zeros((nf, nu))  # mu lambda_n for LCP normals
    q_sigma = np.zeros(nf)
    for r, i in enumerate(frictional):
        if i in unilateral:
            u_mat[r, unilateral.index(i)] = mu[r]
        else:  # hybrid manipulator: known normal impulse h F_n
            q_sigma[r] = mu[r] * h * max(0.0, known[i] @ system.normals[i])
    m = np.block([[wn.T @ a @ wn, wn.T @ a @ wf, np.zeros((nu, nf))],
                  [wf.T @ a @ wn, wf.T @ a @ wf, e],
                  [u_mat, -e.T, np.zeros((nf, nf))]])
    q = np.concatenate([wn.T @ b0 - c_n, wf.T @ b0 - c_f, q_sigma])
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(len(q), "z")
    prog.AddLinearComplementarityConstraint(m, q, z)
    result = MobyLcpSolver().Solve(prog)
    if not result.is_success():
        return None
    zs = result.GetSolution(z)
    return b0 + a @ (wn @ zs[:nu] + wf @ zs[nu:nu + nf * nd])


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


def manipulator_normal_forces(system: ContactSystem, f_man: np.ndarray) -> np.ndarray:
    """(n_m,) normal components f_i . n_i of the manipulator forces."""
    f = np.asarray(f_man, float).reshape(-1, 3)
    return np.einsum("na,na->n", f, system.normals[system.manipulator])


def consistent_forces(system: ContactSystem, v: np.ndarray, manipulator_normal: np.ndarray,
                      sector_rule: bool = False) -> bool:
    """True when V* is a solution of the forward LCP (5.18-5.22, hybrid manipulators) with
    V = V0 = V*: some contact forces balance gravity exactly (M(V - V0) = 0) and satisfy every
    complementarity condition at V*. With V known these are linear (an LP, solved by Clp):
    separating contacts carry nothing; contacting ones lambda_n >= 0; sticking ones friction
    in the polyhedral cone; sliding ones saturated friction on the generators maximising
    -v_t . d_l (5.11-5.13: sigma = max_l -v_t . d_l > 0) or, with ``sector_rule``, on the
    generators of rule 5.36 (both sector generators inside an open sector). Hybrid manipulator
    contacts: normal force fixed at ``manipulator_normal``, tangential relative velocity 0, so
    friction anywhere in the cone of that normal force.
    """
    from pydrake.solvers import Solve

    n_all, k = system.n_contacts, system.tangent_planes
    nd = 2 * k
    t, dirs = _directions(system.normals, k)
    lever = _lever(system.points)
    vel = _point_velocity(v, system.points)
    prog = MathematicalProgram()
    g = system.mass * system.gravity
    wrench = np.concatenate([g, np.cross(system.com, g)]).astype(object)
    man = [int(i) for i in system.manipulator]
    fn_m = np.asarray(manipulator_normal, float).reshape(len(man))
    for i in range(n_all):
        n = system.normals[i]
        lam_f = prog.NewContinuousVariables(nd, f"f{i}")
        prog.AddBoundingBoxConstraint(0.0, np.inf, lam_f)
        mu = system.friction[i]
        if i in man:
            fn = float(fn_m[man.index(i)])
            if fn < -1e-9:
                return False
            prog.AddLinearConstraint(np.ones((1, nd)), -np.inf, mu * max(fn, 0.0), lam_f)
            wrench = wrench + lever[i] @ (fn * n) + lever[i] @ (dirs[i].T @ lam_f)
            continue
        if vel[i] @ n + system.gaps[i] > MODE_TOL:  # separating: no force
            prog.AddBoundingBoxConstraint(0.0, 0.0, lam_f)
            continue
        lam_n = prog.NewContinuousVariables(1, f"n{i}")[0]
        prog.AddBoundingBoxConstraint(0.0, np.inf, lam_n)
        vt = vel[i] - (vel[i] @ n) * n
        if np.linalg.norm(vt) <= MODE_TOL:  # sticking: inside the cone
            prog.AddLinearConstraint(mu * lam_n - np.sum(lam_f) >= 0)
        else:  # sliding: saturated, on the maximally dissipating generators
            diss = -(dirs[i] @ vt)
            active = diss >= diss.max() - DISSIPATION_TOL * max(1.0, abs(diss.max()))
            if sector_rule:
                tv = t[i] @ vt
                s = np.where(np.abs(tv) > MODE_TOL, np.sign(tv), 0)
                sd = np.where(np.abs(t[i] @ dirs[i].T) <= 1e-9, 0, np.sign(t[i] @ dirs[i].T))
                ok = np.where(s[:, None] == 0, sd == 0, (sd == 0) | (sd == -s[:, None]))
                active = active | np.all(ok, axis=0)
            for l_ in np.flatnonzero(~active):
                prog.AddBoundingBoxConstraint(0.0, 0.0, lam_f[l_])
            prog.AddLinearEqualityConstraint(mu * lam_n - np.sum(lam_f) == 0)
        wrench = wrench + lever[i] @ (lam_n * n) + lever[i] @ (dirs[i].T @ lam_f)
    for r in range(6):
        prog.AddLinearEqualityConstraint(wrench[r] == 0)
    return bool(Solve(prog).is_success())


def check_primitive(system: ContactSystem, prim, h: float = FORWARD_H, force_tol: float = 1e-5,
                    velocity_tol: float | None = None,
                    manipulator_normal: np.ndarray | None = None) -> CheckReport:
    """Residual and hybrid forward checks of an optimal primitive (module docstring).

    Passing: the residuals hold, and either Lemke's solution of the forward LCP from V0 = V*
    reproduces V* and its mode (``forward = 'reproduced'``) or it finds another solution
    while V* is also one (`consistent_forces`; ``forward = 'nonunique'``: the frictional LCP
    has existence, not uniqueness, and these primitives sit where a pivot and a slide, or a
    pressing finger at its friction limit, are both consistent). Failing: 'sector_sliding'
    when V* is a solution only under rule 5.36's sector forces; 'improper' when the primitive
    is improper (its forces follow the law of a mode it does not realise); else 'unexplained'.
    ``velocity_tol`` defaults to 1e-3 h |g|: an unbalanced force under 0.1% of the weight.
    ``manipulator_normal`` overrides the primitive's manipulator normal forces (to test that
    a wrong finger force is rejected).
    """
    v = np.asarray(prim.object_velocity, float)
    scale = system.mass * np.linalg.norm(system.gravity)
    bal, cone, comp = residuals(system, v, prim.environment_forces, prim.manipulator_forces)
    own = manipulator_normal is None
    if own:
        # The QP's forces carry its solver tolerance: a finger normal force of -1e-7 N
        # (OSQP/Clarabel, generators lambda >= 0 only to ~1e-7) is a contact that pushes
        # with 0 N, not a finger that pulls. Normal forces within the force tolerance below 0
        # are set to 0 before the LCP and LP are told them; larger negative ones stay (and are
        # rejected by `consistent_forces`).
        fn = manipulator_normal_forces(system, prim.manipulator_forces)
        fn = np.where(fn >= -force_tol * max(1.0, scale), np.maximum(fn, 0.0), fn)
    else:
        fn = np.asarray(manipulator_normal, float)
    tol_v = 1e-3 * h * np.linalg.norm(system.gravity) if velocity_tol is None else velocity_tol
    vf = forward_step(system, v, h, fn)
    err = np.inf if vf is None else float(np.linalg.norm(vf - v))
    fmode = [] if vf is None else mode_of(system, vf)
    msgs = []
    if own:  # the primitive's own forces (a wrong override is judged by the LCP alone)
        for name, val in (("balance", bal), ("cone", cone), ("complementarity", comp)):
            if val > force_tol * max(1.0, scale):
                msgs.append(f"{name} residual {val:.3g}")
    own_mode = mode_of(system, v)
    if own_mode != list(prim.realized_mode):
        msgs.append(f"V* has mode {own_mode}, the primitive claims {prim.realized_mode}")
    sector = off_vertex_sector_contacts(system, v, prim.environment_forces)
    forward, failure = "reproduced", None
    if err > tol_v or fmode != list(prim.realized_mode):
        lemke = f"Lemke: velocity error {err:.3g} (tol {tol_v:.3g}), mode {fmode}"
        if consistent_forces(system, v, fn):
            forward = "nonunique"
        elif consistent_forces(system, v, fn, sector_rule=True):
            forward = "sector"
            msgs.append(f"{lemke}; V* needs rule 5.36 sector friction (not maximal "
                        f"dissipation) at contacts {sector}")
        else:
            forward = "inconsistent"
            msgs.append(f"{lemke}; V* is no solution of the forward LCP")
    if msgs:
        failure = ("improper" if not getattr(prim, "proper", True) else
                   "sector_sliding" if forward == "sector" and not [
                       m for m in msgs if "residual" in m] else "unexplained")
    report = CheckReport(not msgs, bal, cone, comp, err, fmode, list(prim.realized_mode), msgs,
                         failure, sector)
    report.forward = forward
    return report
