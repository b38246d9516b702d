"""Full-mode (Algorithm 8) and adjacent-mode (Algorithm 9) search over the mode lattice.

Both return the solved primitives as the partially ordered list of section 5.1: optimal ones
deduplicated by realised solution (realised mode and V*), sorted by velocity cost, proper
primitives (realised mode = target mode) first at equal cost. Infeasible modes cost +inf.

Exact pruning (only when every environment gap is 0, so V = 0 satisfies every velocity block):
the force block of Problem 5.3 does not involve V, and its feasibility can only be lost when
generators are removed, so a mode whose active generators are a subset of those of a mode found
infeasible in the same search is infeasible without a QP (reported with ``pruned``).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from planning.contact_modes import ModeLattice
from planning.primitives.qp import ModeQP, Primitive

COST_TOL = 1e-9  # ties in cost comparisons (absolute, costs are O(1) for unit targets)


@dataclass
class LatticeGraph:
    """A lattice with its immediate super-faces, Zero(L) and active generator masks."""

    lattice: ModeLattice
    zero: int
    supers: list[np.ndarray]
    active: np.ndarray  # (modes, generators) bool
    prune: bool

    def cosine(self, m: int, target: np.ndarray) -> float:
        """Cosine between mode m's interior sample velocity and the target."""
        x = self.lattice.samples[m]
        norm = np.linalg.norm(x) * np.linalg.norm(target)
        return float(x @ target / norm) if norm > 0 else 0.0

    @classmethod
    def build(cls, lattice: ModeLattice, qp: ModeQP) -> LatticeGraph:
        supers = [lattice.superfaces(m, immediate=True) for m in range(len(lattice))]
        active = np.array([np.isinf(qp.bounds(lattice.tokens(m))[2])
                           for m in range(len(lattice))])
        prune = bool(np.all(qp.rows.gap == 0))
        return cls(lattice, zero_mode(lattice, qp.rows.gap), supers, active, prune)


def zero_mode(lattice: ModeLattice, gaps: np.ndarray) -> int:
    """Zero(L): the mode of V = 0 (touching contacts sticking, gap contacts separating)."""
    tokens = ["+" if g > 0 else "0" * (lattice.tangent_planes + 1) for g in gaps]
    try:
        return lattice.index(tokens)
    except ValueError:
        return int(np.argmin(lattice.dims))


@dataclass
class SearchResult:
    """Primitives (optimal, deduplicated, sorted), every solved mode, QP count and seconds."""

    algorithm: str
    primitives: list[Primitive]
    solved: dict[int, Primitive] = field(default_factory=dict)
    qp_count: int = 0
    seconds: float = 0.0
    path: list[int] = field(default_factory=list)  # modes visited by Algorithm 9

    @property
    def best(self) -> Primitive | None:
        """The cheapest proper primitive (realised mode = mode), else the cheapest one. An
        improper optimum lies on a sub-face with the forces of the mode's law: the infimum of
        the mode's proper primitives, which its own sub-face may not support."""
        proper = [p for p in self.primitives if p.proper]
        return proper[0] if proper else (self.primitives[0] if self.primitives else None)

    @property
    def best_cost(self) -> float:
        return self.best.velocity_cost if self.best else np.inf


class _Solver:
    """Solves lattice modes once each within one search, with exact pruning."""

    def __init__(self, qp: ModeQP, graph: LatticeGraph):
        self.qp, self.graph = qp, graph
        self.solved: dict[int, Primitive] = {}
        self.infeasible: list[np.ndarray] = []
        self.qp_count = 0

    def __call__(self, m: int) -> Primitive:
        if m in self.solved:
            return self.solved[m]
        mask = self.graph.active[m]
        if self.graph.prune and any(not np.any(mask & ~bad) for bad in self.infeasible):
            prim = _pruned(self.qp, self.graph.lattice.tokens(m))
        else:
            prim = self.qp.solve_index(self.graph.lattice, m)
            self.qp_count += 1
            if prim.status == "infeasible":
                self.infeasible.append(mask)
        self.solved[m] = prim
        return prim


def _pruned(qp: ModeQP, tokens: list[str]) -> Primitive:
    nan = np.full(6, np.nan)
    return Primitive(tokens, [], "infeasible", np.inf, np.inf, nan,
                     np.full((len(qp.man), 3), np.nan), np.full((len(qp.env), 3), np.nan), 0.0,
                     pruned=True)


def full_mode(qp: ModeQP, graph: LatticeGraph, target: np.ndarray) -> SearchResult:
    """Algorithm 8: breadth-first from Zero(L) over super-faces (visited set), then every mode
    not above Zero; one QP per mode (less the exactly pruned ones)."""
    t0 = time.perf_counter()
    qp.set_target(target)
    solve = _Solver(qp, graph)
    queue, seen = deque([graph.zero]), {graph.zero}
    while queue:
        u = queue.popleft()
        solve(u)
        for v in graph.supers[u]:
            if int(v) not in seen:
                seen.add(int(v))
                queue.append(int(v))
    for m in range(len(graph.lattice)):
        solve(m)
    return _result("full", solve, time.perf_counter() - t0)


def adjacent_mode(qp: ModeQP, graph: LatticeGraph, target: np.ndarray) -> SearchResult:
    """Algorithm 9 as steepest ascent: from Zero(L), move to the cheapest immediate super-face
    whose cost is <= cost(u) (infeasible = +inf, never accepted); stop when u is unchanged.

    Ties in cost (common: every mode whose cone is polar to V_d costs ||V_d||^2) are broken by
    the cosine between the mode's interior sample velocity and V_d, then by proper solutions.
    """
    t0 = time.perf_counter()
    qp.set_target(target)
    solve = _Solver(qp, graph)
    u, path = graph.zero, [graph.zero]
    while True:
        cost_u = solve(u).velocity_cost
        best, key_best = None, None
        for v in graph.supers[u]:
            prim = solve(int(v))
            if not np.isfinite(prim.velocity_cost) or prim.velocity_cost > cost_u + COST_TOL:
                continue
            key = (round(prim.velocity_cost / COST_TOL), -round(graph.cosine(v, target), 9),
                   not prim.proper, int(v))
            if key_best is None or key < key_best:
                best, key_best = int(v), key
        if best is None:
            break
        u = best
        path.append(u)
    result = _result("adjacent", solve, time.perf_counter() - t0)
    result.path = path
    return result


def _result(name: str, solve: _Solver, seconds: float) -> SearchResult:
    return SearchResult(name, ordered(list(solve.solved.values())), solve.solved,
                        solve.qp_count, seconds)


def ordered(prims: list[Primitive], tol: float = 1e-6) -> list[Primitive]:
    """Optimal primitives sorted by (velocity cost, improper), one per realised solution."""
    opt = [p for p in prims if p.status == "optimal"]
    opt.sort(key=lambda p: (round(p.velocity_cost / COST_TOL) * COST_TOL, not p.proper,
                            p.objective))
    out: list[Primitive] = []
    for p in opt:
        same = [i for i, q in enumerate(out) if q.realized_mode == p.realized_mode
                and np.allclose(q.object_velocity, p.object_velocity, atol=tol)]
        if not same:
            out.append(p)
        elif p.proper and not out[same[0]].proper:
            out[same[0]] = p  # the realised mode's own primitive represents the solution
    return out
