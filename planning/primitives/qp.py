"""The per-mode QP of Problem 5.3 (eqs. 5.29-5.36), one Drake program per scene.

Variables x = [V (6), lambda (one per generator of every contact)]; h = 1, q eliminated by
(5.30). Cost ||V - V_d||^2 + eps ||lambda||^2 (5.29, W = I). Constraints: the force balance
B^T lambda + w_g = 0 (5.31, gravity wrench w_g, the object unactuated: the manipulator acts only
through its contact forces); the environment velocity rows N V + phi = 0 / >= 0 (5.32, 5.33) and
T V = 0 / sign-multiplied >= 0 (5.34, 5.35); lambda >= 0 on active generators, = 0 on inactive
ones (5.36). Manipulator contacts are following: all generators active, sum_l lambda_l <=
force_max. Per mode only the bounds change. The velocity and force blocks are independent, so
eps moves only the forces, never V.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolutionResult,
    SolverOptions,
)

from planning.contact_modes import ModeLattice
from planning.primitives.friction import active_generators, token_signs
from planning.primitives.system import ContactSystem

SOLVERS = ("osqp", "clarabel")
REALIZED_TOL = 1e-7  # sign threshold of the realised mode
FORCE_EPS = 1e-3  # force regularisation (moves only lambda: the blocks are decoupled)


@dataclass(frozen=True)
class Primitive:
    """One solved mode. Infeasible or failed modes have NaN velocities/forces and inf cost."""

    mode: list[str]
    realized_mode: list[str]
    status: str  # 'optimal' | 'infeasible' | 'failed'
    velocity_cost: float  # ||V* - V_d||^2
    objective: float
    object_velocity: np.ndarray  # (6,) [v; w]
    manipulator_forces: np.ndarray  # (n_m, 3) world newtons on the object
    environment_forces: np.ndarray  # (n_e, 3)
    seconds: float
    pruned: bool = False  # infeasible by exact pruning, no QP solved (see search.py)

    @property
    def proper(self) -> bool:
        return self.status == "optimal" and self.realized_mode == self.mode

    def to_dict(self) -> dict:
        def arr(a):
            return [None if not np.isfinite(x) else float(x) for x in np.ravel(a)]

        return {"mode": self.mode, "realized_mode": self.realized_mode, "proper": self.proper,
                "status": self.status,
                "velocity_cost": float(self.velocity_cost) if np.isfinite(
                    self.velocity_cost) else None,
                "objective": float(self.objective) if np.isfinite(self.objective) else None,
                "object_velocity": arr(self.object_velocity),
                "manipulator_forces": np.reshape(arr(self.manipulator_forces), (-1, 3)).tolist(),
                "env_forces": np.reshape(arr(self.environment_forces), (-1, 3)).tolist(),
                "seconds": self.seconds, "pruned": self.pruned}


def solver_options(solver: str) -> tuple[object, SolverOptions]:
    """The solver and its options: OSQP with tight tolerances and polishing, or Clarabel."""
    opts = SolverOptions()
    if solver == "osqp":
        s = OsqpSolver()
        for key, val in (("eps_abs", 1e-8), ("eps_rel", 1e-8), ("polishing", 1),
                         ("max_iter", 1000), ("verbose", 0)):
            opts.SetOption(s.solver_id(), key, val)
        return s, opts
    if solver == "clarabel":
        return ClarabelSolver(), opts
    raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")


class ModeQP:
    """Problem 5.3 for one scene: `solve(tokens, target)` changes only bounds and the cost."""

    def __init__(self, system: ContactSystem, solver: str = "osqp", eps: float = FORCE_EPS):
        self.system = system
        self.env = system.environment
        self.man = system.manipulator
        self.rows = system.rows(self.env)
        self.k = system.tangent_planes
        self.n_d = 2 * self.k
        self.eps = eps
        self.solver, self.options = solver_options(solver)
        # OSQP cannot always certify infeasibility of degenerate modes within max_iter: such
        # modes are re-solved by Clarabel (interior point, with certificates).
        self.fallback = solver_options("clarabel") if solver == "osqp" else None
        self.fallback_count = 0
        self._build()
        self._cache: dict[int, tuple] = {}
        self._lattice: ModeLattice | None = None

    def _build(self) -> None:
        s, n, nd = self.system, self.system.n_contacts, self.n_d
        prog = MathematicalProgram()
        self.V = prog.NewContinuousVariables(6, "V")
        self.lam = prog.NewContinuousVariables(n * nd, "lam")
        a_vel = np.vstack([self.rows.normal, self.rows.tangent.reshape(-1, 6)])
        self.vel = prog.AddLinearConstraint(a_vel, -np.inf * np.ones(len(a_vel)),
                                            np.inf * np.ones(len(a_vel)), self.V)
        b = s.generators().reshape(n * nd, 6).T  # (6, n nd)
        prog.AddLinearEqualityConstraint(b, -s.gravity_wrench(), self.lam)  # (5.31)
        self.box = prog.AddBoundingBoxConstraint(np.zeros(n * nd), np.full(n * nd, np.inf),
                                                 self.lam)
        limited = [i for i in self.man if np.isfinite(s.force_max[i])]
        if limited:
            sel = np.zeros((len(limited), n * nd))
            for r, i in enumerate(limited):
                sel[r, i * nd:(i + 1) * nd] = 1.0
            prog.AddLinearConstraint(sel, np.zeros(len(limited)), s.force_max[limited],
                                     self.lam)
        self.q = 2.0 * np.diag(np.concatenate([np.ones(6), np.full(n * nd, self.eps)]))
        self.cost = prog.AddQuadraticCost(self.q, np.zeros(6 + n * nd), 0.0,
                                          np.concatenate([self.V, self.lam]), is_convex=True)
        self.prog = prog
        self._man_ub = np.zeros(n * nd)
        for i in self.man:
            self._man_ub[i * nd:(i + 1) * nd] = np.inf

    def bounds(self, tokens: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(velocity-row lower, upper bounds, generator upper bounds) of a mode (5.32-5.36)."""
        n_e, k, nd = len(self.env), self.k, self.n_d
        gap = self.rows.gap
        lo_n, hi_n = -gap.copy(), -gap.copy()
        lo_t, hi_t = np.zeros((n_e, k)), np.zeros((n_e, k))
        ub = self._man_ub.copy()
        tangents = self.system.tangents()
        directions = self.system.directions()
        for e, (i, tok) in enumerate(zip(self.env, tokens, strict=True)):
            sep, signs = token_signs(tok)
            if sep:
                hi_n[e], lo_t[e], hi_t[e] = np.inf, -np.inf, np.inf
            else:
                lo_t[e] = np.where(signs > 0, 0.0, np.where(signs < 0, -np.inf, 0.0))
                hi_t[e] = np.where(signs < 0, 0.0, np.where(signs > 0, np.inf, 0.0))
            mask = active_generators(tok, tangents[i], directions[i])
            ub[i * nd:(i + 1) * nd] = np.where(mask, np.inf, 0.0)
        return (np.concatenate([lo_n, lo_t.ravel()]), np.concatenate([hi_n, hi_t.ravel()]), ub)

    def set_target(self, target: np.ndarray) -> None:
        """V_d of the cost ||V - V_d||^2 (+ eps ||lambda||^2)."""
        self.target = np.asarray(target, float).reshape(6)
        b = np.concatenate([-2.0 * self.target, np.zeros(len(self.lam))])
        self.cost.evaluator().UpdateCoefficients(self.q, b, float(self.target @ self.target))

    def solve(self, tokens: list[str], bounds: tuple | None = None) -> Primitive:
        """Problem 5.3 for the mode ``tokens`` (environment contacts, lattice order)."""
        t0 = time.perf_counter()
        lo, hi, ub = self.bounds(tokens) if bounds is None else bounds
        self.vel.evaluator().set_bounds(lo, hi)
        self.box.evaluator().set_bounds(np.zeros(len(ub)), ub)
        result = self.solver.Solve(self.prog, None, self.options)
        if not result.is_success() and self.fallback is not None and (
                result.get_solution_result() != SolutionResult.kInfeasibleConstraints):
            self.fallback_count += 1
            result = self.fallback[0].Solve(self.prog, None, self.fallback[1])
        return self._primitive(list(tokens), result, time.perf_counter() - t0)

    def solve_index(self, lattice: ModeLattice, m: int) -> Primitive:
        """`solve` of lattice mode m, bounds cached per lattice."""
        if self._lattice is not lattice:
            self._lattice, self._cache = lattice, {}
        if m not in self._cache:
            tokens = lattice.tokens(m)
            self._cache[m] = (tokens, self.bounds(tokens))
        tokens, bounds = self._cache[m]
        return self.solve(tokens, bounds)

    def _primitive(self, tokens: list[str], result, seconds: float) -> Primitive:
        n_e, n_m = len(self.env), len(self.man)
        if not result.is_success():
            infeasible = result.get_solution_result() == SolutionResult.kInfeasibleConstraints
            nan = np.full(6, np.nan)
            return Primitive(tokens, [], "infeasible" if infeasible else "failed", np.inf,
                             np.inf, nan, np.full((n_m, 3), np.nan), np.full((n_e, 3), np.nan),
                             seconds)
        v = np.asarray(result.GetSolution(self.V))
        lam = np.asarray(result.GetSolution(self.lam)).reshape(self.system.n_contacts, -1)
        forces = contact_forces(self.system, lam)
        return Primitive(tokens, realized_mode(self.rows, v), "optimal",
                         float(np.sum((v - self.target) ** 2)), float(result.get_optimal_cost()),
                         v, forces[self.man], forces[self.env], seconds)


def contact_forces(system: ContactSystem, lam: np.ndarray) -> np.ndarray:
    """(n, 3) forces on the object sum_l lambda_il (n_i + mu_i d_il)."""
    gens = system.normals[:, None, :] + system.friction[:, None, None] * system.directions()
    return np.einsum("nl,nla->na", lam, gens)


def realized_mode(rows, v: np.ndarray, tol: float = REALIZED_TOL) -> list[str]:
    """Mode tokens of the velocity v: '+' when N v + phi > tol, else '0' + tangent signs."""
    normal = rows.normal @ v + rows.gap
    tangent = rows.tangent @ v
    out = []
    for i in range(len(normal)):
        if normal[i] > tol:
            out.append("+")
        else:
            out.append("0" + "".join("+" if t > tol else "-" if t < -tol else "0"
                                     for t in tangent[i]))
    return out
