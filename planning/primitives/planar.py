"""Planar manipulation primitives: thesis Problem 5.4 (top-down, eqs. 5.37-5.39) and its
vertical variant (Lift and Flip, section 5.6.5), one Drake program per contact state.

The object's twist is v = [vx, vy, w]: the world-frame velocity of its centre and its angular
velocity. Contact i has a point p_i (world frame, relative to the centre), a unit normal n_i
into the object and the tangent t_i = (-n_y, n_x) of `contact_rows_from_points(dimension=2)`;
its rows are N_i = [n_i, p_i x n_i], T_i = [t_i, p_i x t_i]. Friction in generator form (5.10,
5.36 with k = 1): the two generators b_i+- = [f, p_i x f] for f = n_i +- mu_i t_i, magnitudes
lambda >= 0; the normal force is their sum.

Top-down (Problem 5.4): quasi-static pushing on an ellipsoidal limit surface. The thesis prints
`f_g = A v + ...` (5.38) but says A "maps frictional forces to velocities"; as the reference
notes (and as DMP2D `mechanics.py` L423 codes it) the balance is A^-1 v = sum_i b_i lambda_i,
with A = diag(1, 1, 0.2). Vertical: gravity instead of the limit surface,
sum_i b_i lambda_i + [0, -m g, 0] = 0 (the centre of mass at the centre).

Environment contacts are constrained by their mode token (the 2D lattice of
`planning.contact_modes.enumerate_modes`): '+' separating, N v >= 0 and no force; '00' sticking,
N v = 0, T v = 0, both generators; '0+' sliding with T v > 0, N v = 0, only n - mu t (the
friction opposes the sliding); '0-' only n + mu t. Finger contacts are "following" (they move
with the object at the contact point): both generators active, no velocity row, normal force at
most force_max. Every solve has a status: 'optimal', 'infeasible' or 'failed'; an infeasible mode
is never a zero velocity.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.solvers import MathematicalProgram, SolutionResult

from planning.contact_modes import ModeLattice, contact_rows_from_points, enumerate_modes
from planning.primitives.qp import solver_options

LIMIT_SURFACE = (1.0, 1.0, 0.2)  # A = diag(1, 1, 0.2), thesis sections 5.6.3-5.6.4
FORCE_EPS = 1e-6  # ||lambda||^2 regularisation: small, it couples to v through A^-1 v = B lam
REALIZED_TOL = 1e-6  # sign threshold of the realised mode
KINDS = ("top-down", "vertical")


def cross2(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    p, f = np.atleast_2d(p), np.atleast_2d(f)
    return p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]


def tangents(normals: np.ndarray) -> np.ndarray:
    n = np.atleast_2d(normals)
    return np.column_stack([-n[:, 1], n[:, 0]])


def generator_wrenches(points, normals, mu) -> np.ndarray:
    """(n, 2, 3) wrenches [f, p x f] of the generators f = n + mu t and n - mu t."""
    p = np.asarray(points, float).reshape(-1, 2)
    n = np.asarray(normals, float).reshape(-1, 2)
    mu = np.asarray(mu, float)
    mu = mu.reshape(-1, 1) if mu.ndim else mu
    mt = mu * np.column_stack([-n[:, 1], n[:, 0]])  # mu t
    out = np.empty((len(p), 2, 3))
    for g, f in enumerate((n + mt, n - mt)):
        out[:, g, :2] = f
        out[:, g, 2] = p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]
    return out


def active_generators_2d(token: str) -> np.ndarray:
    """Mask of (n + mu t, n - mu t) active in a 2D mode token (eq. 5.36 with k = 1)."""
    return {"+": np.array([False, False]), "00": np.array([True, True]),
            "0+": np.array([False, True]), "0-": np.array([True, False])}[token]


@dataclass(frozen=True)
class PlanarSystem:
    """One contact state of the object. Points are world-frame offsets from the object's
    centre; normals point into the object. ``kind`` 'top-down' (limit surface ``limit_surface``
    = diag of A) or 'vertical' (``mass``, ``gravity`` along -y)."""

    env_points: np.ndarray
    env_normals: np.ndarray
    env_mu: float
    finger_points: np.ndarray
    finger_normals: np.ndarray
    finger_mu: float
    force_max: float = np.inf
    kind: str = "top-down"
    limit_surface: tuple = LIMIT_SURFACE
    mass: float = 1.0
    gravity: float = 9.81
    weights: tuple = (1.0, 1.0, 1.0)  # W of ||v - v_d||_W^2
    # Normal velocity N_i v each touching environment contact must have (>= 0): a rollout
    # sets it to push a slightly penetrating contact back out (default: zeros, the thesis').
    env_push: np.ndarray | None = None
    _lattice: list = field(default_factory=list, compare=False, repr=False)
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")
        for name in ("env_points", "env_normals", "finger_points", "finger_normals"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float).reshape(-1, 2))
        push = np.zeros(len(self.env_points)) if self.env_push is None else self.env_push
        object.__setattr__(self, "env_push", np.asarray(push, float).reshape(-1))
        for name in ("env_normals", "finger_normals"):
            a = getattr(self, name)
            if len(a):
                object.__setattr__(self, name, a / np.linalg.norm(a, axis=1, keepdims=True))

    @property
    def n_env(self) -> int:
        return len(self.env_points)

    @property
    def n_fingers(self) -> int:
        return len(self.finger_points)

    def rows(self):
        """`ContactRows` (d = 3) of the environment contacts, gaps 0 (touching)."""
        if "rows" not in self._cache:
            self._cache["rows"] = contact_rows_from_points(self.env_points, self.env_normals,
                                                           dimension=2)
        return self._cache["rows"]

    def lattice(self) -> ModeLattice:
        """The environment contacts' mode lattice (computed once)."""
        if not self._lattice:
            self._lattice.append(enumerate_modes(self.rows()))
        return self._lattice[0]

    def generators(self) -> np.ndarray:
        """(3, 2 (n_env + n_fingers)) columns b: environment contacts first (computed once)."""
        if "generators" not in self._cache:
            env = generator_wrenches(self.env_points, self.env_normals, self.env_mu)
            fin = generator_wrenches(self.finger_points, self.finger_normals, self.finger_mu)
            self._cache["generators"] = np.vstack([env.reshape(-1, 3), fin.reshape(-1, 3)]).T
        return self._cache["generators"]

    def gravity_wrench(self) -> np.ndarray:
        return np.array([0.0, -self.mass * self.gravity, 0.0])


@dataclass(frozen=True)
class Primitive2D:
    """One solved mode: twist, forces (world frame, on the object) and status."""

    mode: list[str]
    realized_mode: list[str]
    status: str  # 'optimal' | 'infeasible' | 'failed'
    velocity_cost: float  # ||v* - v_d||_W^2 (inf unless optimal)
    velocity: np.ndarray  # (3,) [vx, vy, w]; NaN unless optimal
    finger_forces: np.ndarray  # (n_fingers, 2)
    env_forces: np.ndarray  # (n_env, 2)
    seconds: float

    @property
    def proper(self) -> bool:
        return self.status == "optimal" and self.realized_mode == self.mode


def velocity_rows(system: PlanarSystem) -> np.ndarray:
    """(3 n_env, 3): the environment contacts' normal rows, then their tangent rows."""
    rows = system.rows()
    return np.vstack([rows.normal, rows.tangent.reshape(-1, 3)])


def qp_shape(system: PlanarSystem) -> tuple:
    """What fixes the structure of a contact state's program (everything but coefficients):
    one `PlanarQP` serves every state of the same shape through `PlanarQP.update`."""
    return (system.kind, system.n_env, system.n_fingers, bool(np.isfinite(system.force_max)),
            tuple(system.limit_surface), tuple(system.weights))


class QpPool:
    """One `PlanarQP` per `qp_shape`, reused (updated) for every contact state of that shape:
    a planner solves thousands of small programs and building each costs more than solving
    it."""

    def __init__(self, solver: str = "osqp"):
        self.solver = solver
        self.qps: dict[tuple, PlanarQP] = {}

    def get(self, system: PlanarSystem) -> PlanarQP:
        key = qp_shape(system)
        qp = self.qps.get(key)
        if qp is None:
            qp = self.qps[key] = PlanarQP(system, self.solver)
            return qp
        return qp.update(system)


class PlanarQP:
    """Problem 5.4 (or its vertical variant) for one contact state; `solve(tokens, target)`
    changes only the bounds and the cost of one Drake program."""

    def __init__(self, system: PlanarSystem, solver: str = "osqp", eps: float = FORCE_EPS):
        self.solver, self.options = solver_options(solver)
        self.fallback = solver_options("clarabel") if solver == "osqp" else None
        s = system
        n_lam = 2 * (s.n_env + s.n_fingers)
        prog = MathematicalProgram()
        self.v = prog.NewContinuousVariables(3, "v")
        self.lam = prog.NewContinuousVariables(n_lam, "lam")
        self.key = qp_shape(system)
        b = s.generators()
        if s.kind == "top-down":  # A^-1 v - B lam = 0
            self.a_inv = np.diag(1.0 / np.asarray(s.limit_surface, float))
            self.balance = prog.AddLinearEqualityConstraint(
                np.hstack([self.a_inv, -b]), np.zeros(3), np.concatenate([self.v, self.lam]))
        else:  # B lam + w_g = 0
            self.balance = prog.AddLinearEqualityConstraint(b, -s.gravity_wrench(), self.lam)
        self.vel = None
        if s.n_env:
            a_vel = velocity_rows(s)
            self.vel = prog.AddLinearConstraint(a_vel, np.full(len(a_vel), -np.inf),
                                                np.full(len(a_vel), np.inf), self.v)
        self.box = prog.AddBoundingBoxConstraint(np.zeros(n_lam), np.full(n_lam, np.inf),
                                                 self.lam)
        self.cap = None
        if s.n_fingers and np.isfinite(s.force_max):
            sel = np.zeros((s.n_fingers, n_lam))
            for i in range(s.n_fingers):
                sel[i, 2 * (s.n_env + i):2 * (s.n_env + i) + 2] = 1.0
            self.cap = prog.AddLinearConstraint(sel, np.zeros(s.n_fingers),
                                                np.full(s.n_fingers, s.force_max), self.lam)
        w = np.asarray(s.weights, float)
        self.w = w
        self.q = 2.0 * np.diag(np.concatenate([w, np.full(n_lam, eps)]))
        self.cost = prog.AddQuadraticCost(self.q, np.zeros(3 + n_lam), 0.0,
                                          np.concatenate([self.v, self.lam]), is_convex=True)
        self.prog = prog
        self.n_lam = n_lam
        self.system = system
        self.target = np.zeros(3)
        self.qp_count = 0

    def update(self, system: PlanarSystem) -> PlanarQP:
        """The same program for another contact state of the same shape (`qp_shape`): only
        the coefficients of the force balance, the velocity rows and the finger cap change,
        so the program solved is the one `PlanarQP(system)` would build."""
        if qp_shape(system) != self.key:
            raise ValueError(f"contact state shape {qp_shape(system)} != {self.key}")
        if system is self.system:
            return self
        b = system.generators()
        if system.kind == "top-down":
            self.balance.evaluator().UpdateCoefficients(np.hstack([self.a_inv, -b]),
                                                        np.zeros(3))
        else:
            self.balance.evaluator().UpdateCoefficients(b, -system.gravity_wrench())
        if self.vel is not None:
            a_vel = velocity_rows(system)
            inf = np.full(len(a_vel), np.inf)
            self.vel.evaluator().UpdateCoefficients(a_vel, -inf, inf)
        if self.cap is not None:
            self.cap.evaluator().set_bounds(np.zeros(system.n_fingers),
                                            np.full(system.n_fingers, system.force_max))
        self.system = system
        return self

    def set_target(self, target) -> None:
        """v_d of the cost ||v - v_d||_W^2 (+ eps ||lambda||^2)."""
        self.target = np.asarray(target, float).reshape(3)
        b = np.concatenate([-2.0 * self.w * self.target, np.zeros(self.n_lam)])
        self.cost.evaluator().UpdateCoefficients(self.q, b,
                                                 float(self.target @ (self.w * self.target)))

    def bounds(self, tokens: list[str]):
        s = self.system
        lo_n, hi_n = s.env_push.copy(), s.env_push.copy()
        lo_t, hi_t = np.zeros(s.n_env), np.zeros(s.n_env)
        ub = np.full(self.n_lam, np.inf)
        if len(tokens) != s.n_env:
            raise ValueError(f"expected {s.n_env} mode tokens, got {len(tokens)}")
        for i, tok in enumerate(tokens):
            if tok == "+":
                hi_n[i], lo_t[i], hi_t[i] = np.inf, -np.inf, np.inf
            elif tok == "0+":
                hi_t[i] = np.inf
            elif tok == "0-":
                lo_t[i] = -np.inf
            elif tok != "00":
                raise ValueError(f"bad 2D mode token {tok!r}")
            ub[2 * i:2 * i + 2] = np.where(active_generators_2d(tok), np.inf, 0.0)
        return np.concatenate([lo_n, lo_t]), np.concatenate([hi_n, hi_t]), ub

    def solve(self, tokens: list[str], target=None) -> Primitive2D:
        """Problem 5.4 in the environment mode ``tokens`` (one per environment contact)."""
        t0 = time.perf_counter()
        if target is not None:
            self.set_target(target)
        lo, hi, ub = self.bounds(list(tokens))
        if self.vel is not None:
            self.vel.evaluator().set_bounds(lo, hi)
        self.box.evaluator().set_bounds(np.zeros(self.n_lam), ub)
        self.qp_count += 1
        result = self.solver.Solve(self.prog, None, self.options)
        if not result.is_success() and self.fallback is not None and (
                result.get_solution_result() != SolutionResult.kInfeasibleConstraints):
            result = self.fallback[0].Solve(self.prog, None, self.fallback[1])
        return self._primitive(list(tokens), result, time.perf_counter() - t0)

    def _primitive(self, tokens, result, seconds) -> Primitive2D:
        s = self.system
        if not result.is_success():
            infeasible = result.get_solution_result() in (
                SolutionResult.kInfeasibleConstraints, SolutionResult.kInfeasibleOrUnbounded)
            return Primitive2D(tokens, [], "infeasible" if infeasible else "failed", np.inf,
                               np.full(3, np.nan), np.full((s.n_fingers, 2), np.nan),
                               np.full((s.n_env, 2), np.nan), seconds)
        v = np.asarray(result.GetSolution(self.v))
        lam = np.asarray(result.GetSolution(self.lam)).reshape(-1, 2)
        forces = contact_forces(np.vstack([s.env_normals, s.finger_normals]),
                                np.concatenate([np.full(s.n_env, s.env_mu),
                                                np.full(s.n_fingers, s.finger_mu)]), lam)
        err = v - self.target
        return Primitive2D(tokens, realized_mode(s, v), "optimal", float(err @ (self.w * err)),
                           v, forces[s.n_env:], forces[:s.n_env], seconds)


def contact_forces(normals: np.ndarray, mu: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """(n, 2) forces sum_g lambda_g (n +- mu t)."""
    t = tangents(normals) if len(normals) else np.zeros((0, 2))
    return (lam[:, 0:1] + lam[:, 1:2]) * normals + mu[:, None] * (lam[:, 0:1] - lam[:, 1:2]) * t


def realized_mode(system: PlanarSystem, v: np.ndarray, tol: float = REALIZED_TOL) -> list[str]:
    """Mode tokens of the twist v at the environment contacts."""
    if not system.n_env:
        return []
    rows = system.rows()
    normal, tangent = rows.normal @ v - system.env_push, rows.tangent[:, 0, :] @ v
    return ["+" if nv > tol else "0" + ("+" if tv > tol else "-" if tv < -tol else "0")
            for nv, tv in zip(normal, tangent, strict=True)]


def autogenerate(system: PlanarSystem, target, solver: str = "osqp",
                 qp: PlanarQP | None = None, modes: list | None = None
                 ) -> tuple[list[Primitive2D], int]:
    """The optimal primitives of every environment mode for the target twist, deduplicated
    by realised mode and sorted by velocity cost (Algorithm 8 over the 2D lattice), and the
    number of QPs solved. ``modes``: the lattice's mode list when the caller has it already
    (the same environment contacts), else `system.lattice()`'s."""
    qp = qp or PlanarQP(system, solver)
    qp.set_target(target)
    if modes is None:
        modes = system.lattice().mode_list() if system.n_env else [[]]
    seen: dict[tuple, Primitive2D] = {}
    for tokens in modes:
        p = qp.solve(tokens)
        if p.status != "optimal":
            continue
        key = tuple(p.realized_mode)
        if key not in seen or p.velocity_cost < seen[key].velocity_cost - 1e-12:
            seen[key] = p
    return sorted(seen.values(), key=lambda p: p.velocity_cost), len(modes)


def statically_stable(system: PlanarSystem, solver: str = "osqp",
                      qp: PlanarQP | None = None) -> bool:
    """Whether the object can stay still: top-down always (no motion without a push); vertical
    when contact forces in their cones (every environment contact sticking, fingers within
    force_max) balance gravity. ``qp``: a program of the system's shape to reuse."""
    if system.kind == "top-down":
        return True
    qp = PlanarQP(system, solver) if qp is None else qp.update(system)
    p = qp.solve(["00"] * system.n_env, np.zeros(3))
    return p.status == "optimal"


def forces_feasible(system: PlanarSystem, solver: str = "osqp",
                    qp: PlanarQP | None = None) -> bool:
    """Vertical: whether contact forces in their cones, every environment generator active and
    fingers within force_max, can balance gravity (B lam + w_g = 0). The forces do not depend
    on the twist, and every mode's active generators are a subset of these, so when this is
    false no mode of the state has a primitive: a finger placement can be dropped before its
    modes are solved. Top-down: always true (v = 0, lam = 0)."""
    if system.kind == "top-down":
        return True
    still = replace(system, env_push=np.zeros(system.n_env), _lattice=[], _cache={})
    return statically_stable(still, solver, qp)  # v = 0 meets every '00' velocity row
