"""Full-mode (Algorithm 8) and adjacent-mode (Algorithm 9, literal and improved) searches.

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
    rays: np.ndarray = None  # (r,) the lattice's rays: modes one dimension above Zero(L)
    ray_units: np.ndarray = None  # (r, 6) their unit sample velocities
    rays_below: np.ndarray = None  # (modes, r) bool: ray j lies in the closure of mode m
    units: np.ndarray = None  # (modes, 6) unit sample velocities
    rows: object = None  # the environment ContactRows of the lattice
    _perp: np.ndarray | None = None  # projector onto the orthogonal complement of L
    _rays_perp: np.ndarray | None = None

    def mode_of(self, v: np.ndarray) -> int | None:
        """The lattice mode whose relative interior holds the twist v (None if not found)."""
        rows = self.rows
        normal = rows.normal @ v + rows.gap
        tangent = rows.tangent @ v
        tol = 1e-7 * max(1.0, float(np.linalg.norm(v)))
        tokens = ["+" if normal[i] > tol else "0" + "".join(
            "+" if t > tol else "-" if t < -tol else "0" for t in tangent[i])
            for i in range(len(normal))]
        try:
            return self.lattice.index(tokens)
        except ValueError:
            return None

    def potential(self, modes: np.ndarray, residual: np.ndarray) -> np.ndarray:
        """max over the rays rho <= v of r . x_rho for each mode v (central lattices).

        With every gap 0 the closed velocity set of a mode is the cone over its rays plus the
        lineality space L = Zero(L). At the projection V* of V_d on a sub-face, r = V_d - V*
        is orthogonal to L, so a mode v >= u whose rays all have r . x_rho <= 0 has r in its
        polar cone: V* is also v's projection and v cannot lower the velocity cost. A mode
        with a ray r . x_rho > 0 lowers it strictly (V* + t x_rho lies in v's closure), unless
        its force block is infeasible. This is the Lagrange-multiplier test of L1659: r is the
        combination of the released rows weighted by their multipliers.
        """
        scores = self.ray_units @ residual
        masked = np.where(self.rays_below[modes], scores[None, :], -np.inf)
        return masked.max(axis=1) if len(modes) else np.zeros(0)

    def velocity_costs(self, modes: np.ndarray, target: np.ndarray) -> np.ndarray:
        """min ||V - V_d||^2 over the closed velocity set of each mode (central lattices).

        The velocity and force blocks of Problem 5.3 are independent, so this is the QP's
        velocity cost whenever the mode's force block is feasible (and a lower bound in any
        case): the QP only decides feasibility. The closed set is the cone over the mode's
        rays plus the lineality space L = Zero(L); with V_d's part in L free, the projection
        is a non-negative least squares over the rays in L's orthogonal complement (a 6-row
        NNLS, microseconds).
        """
        from scipy.optimize import nnls

        if self._perp is None:
            rows = np.vstack([self.rows.normal, self.rows.tangent.reshape(-1, 6)])
            _, sv, vt = np.linalg.svd(rows)
            null = vt[int(np.sum(sv > 1e-9)):]
            self._perp = np.eye(6) - null.T @ null
            self._rays_perp = self.ray_units @ self._perp
        y = self._perp @ np.asarray(target, float)
        out = np.empty(len(modes))
        for j, m in enumerate(np.asarray(modes, dtype=np.int64)):
            b = self._rays_perp[self.rays_below[m]].T
            out[j] = (nnls(b, y)[1] ** 2) if b.shape[1] else float(y @ y)
        return out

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
        zero = zero_mode(lattice, qp.rows.gap)
        x = np.asarray(lattice.samples, float)
        norm = np.linalg.norm(x, axis=1, keepdims=True)
        units = np.where(norm > 1e-12, x / np.where(norm > 1e-12, norm, 1.0), 0.0)
        rays = np.flatnonzero(lattice.dims == lattice.dims[zero] + 1)
        below = np.array([lattice._below(m)[rays] for m in range(len(lattice))]).reshape(
            len(lattice), len(rays))
        return cls(lattice, zero, supers, active, prune, rays, units[rays], below, units,
                   qp.rows)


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
    climbs: list[list[int]] = field(default_factory=list)  # 'adjacent': path of each climb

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


def adjacent_mode(qp: ModeQP, graph: LatticeGraph, target: np.ndarray,
                  transparent: int = 1, probe: bool = True, first: bool = False,
                  restarts: int = 2, probe_down: bool = True, below: int = 1,
                  around_improper: int = 2, transparent_restarts: int | None = 0
                  ) -> SearchResult:
    """Algorithm 9, improved ('adjacent'): a multiplier-pruned ascent over the lattice.

    0. Probe (``probe``): solve V_d's own mode; if it is feasible and proper its cost is 0,
       the global optimum, and the search ends after 1 QP. Otherwise (``probe_down``) its
       immediate sub-faces are solved too (the nearest modes below V_d, thesis L1624).
    From Zero(L), at the optimum V*_u of mode u with residual r = V_d - V*_u:
    1. Candidates: the immediate super-faces v of u that can lower the velocity cost, i.e.
       with a ray of positive r . x_rho (`LatticeGraph.potential`; exact when every gap is 0,
       otherwise every super-face is a candidate). The others are skipped without a QP: they
       cannot do better than u (their projection is V*_u itself).
    2. Order: by the multiplier score r . x_v of the super-face's unit interior sample (the
       first-order cost decrease into v, the thesis' "Lagrange multipliers select the adjacent
       mode", L1659), best first; move to the cheapest feasible, strictly cheaper candidate
       (``first``: to the first one, first improvement, fewer QPs but more local optima).
    3. Transparency (``transparent`` levels, default 1): when every candidate is infeasible,
       look through the infeasible ones at their own immediate super-faces (candidates by
       the same test against r), so a rotating mode whose super-faces are all infeasible is
       not a dead end when a mode two levels up is feasible. Only on the climb from Zero(L)
       (``transparent_restarts``, default 0, for the later climbs: they rarely need it and it
       is their most expensive step).
    4. Stop when no candidate improves: a local optimum certified with no further QP.
    5. Restarts (``restarts``): climb again from the next-cheapest improving super-faces of
       Zero(L) (solved modes are shared), then (``below``) from the cheapest feasible
       immediate sub-face of V_d's mode not yet climbed, then solve the realised modes of
       improper optima (`_realise`).
    6. Around improper optima (``around_improper`` rounds, `_around_improper`): while the
       cheapest optimum is improper and cheaper than every proper one, solve its unsolved
       immediate sub- and super-faces that can beat the best proper primitive and climb
       from the cheapest proper one. The best is the cheapest proper primitive of every
       solved mode.
    Velocity costs before QPs (central lattices): the velocity and force blocks of Problem
    5.3 are independent, so a mode's velocity cost is its projection of V_d
    (`LatticeGraph.velocity_costs`, an NNLS over its rays) whenever it is feasible; the QP
    only decides feasibility. Candidates are solved cheapest first and stop at the first
    feasible one (steps 2, 5, 6): the same choice as solving them all, fewer QPs.
    """
    t0 = time.perf_counter()
    qp.set_target(target)
    solve = _Solver(qp, graph)
    central = graph.prune
    top = graph.mode_of(target) if probe else None
    if top is not None and solve(top).proper:
        # V_d's own mode is feasible and realises V_d: cost 0, the global optimum.
        result = _result("adjacent", solve, time.perf_counter() - t0)
        result.path, result.climbs = [top], [[top]]
        return result
    below_top: list[int] = []
    if top is not None and probe_down:
        # V_d's mode is infeasible: its immediate sub-faces are the modes nearest to V_d
        # from below (the top-down side of the lattice, thesis L1624). Central lattices: in
        # the order of their velocity cost, solved only when a restart needs one (step 5);
        # otherwise all solved now.
        below_top = [int(m) for m in graph.lattice.subfaces(top, immediate=True)]
        if central and below_top:
            bound = graph.velocity_costs(np.array(below_top), target)
            below_top = [below_top[j] for j in np.argsort(bound, kind="stable")]
        else:
            for m in below_top:
                solve(m)
            below_top.sort(key=lambda m: solve.solved[m].velocity_cost)
    climbs: list[list[int]] = []
    starts = [graph.zero]
    see = transparent if transparent_restarts is None else transparent_restarts
    for attempt in range(1 + restarts):  # Zero(L), then its other improving super-faces
        if attempt >= len(starts):
            break
        path = [starts[attempt]]
        _climb(solve, graph, target, starts[attempt], path, see if attempt else transparent,
               central, first)
        climbs.append(path)
        if attempt == 0:
            starts += _restarts(solve, graph, target, climbs[0], restarts)
    n_below = 0
    for m in below_top:  # the cheapest feasible sub-faces of V_d's mode not yet climbed
        if n_below >= below:
            break
        if any(m in c for c in climbs) or solve(m).status != "optimal":
            continue
        n_below += 1
        path = [m]
        _climb(solve, graph, target, m, path, see, central, first)
        climbs.append(path)
    _realise(solve, graph)
    for _ in range(around_improper):
        u = _around_improper(solve, graph, target)
        if u is None:
            break
        path = [u]
        _climb(solve, graph, target, u, path, see, central, first)
        climbs.append(path)
        _realise(solve, graph)
    result = _result("adjacent", solve, time.perf_counter() - t0)
    result.path, result.climbs = climbs[0], climbs
    return result


def _restarts(solve: _Solver, graph: LatticeGraph, target: np.ndarray, climbed: list[int],
              count: int) -> list[int]:
    """Up to ``count`` feasible super-faces of Zero(L) off the first climb that improve on
    Zero, cheapest first. Central lattices: in the order of their velocity cost (known
    without a QP), solving only until ``count`` are found; otherwise among the solved ones."""
    cost0 = solve(graph.zero).velocity_cost
    level1 = [int(v) for v in graph.supers[graph.zero] if int(v) not in climbed]
    if graph.prune and level1:
        bound = graph.velocity_costs(np.array(level1), target)
        out = []
        for j in np.argsort(bound, kind="stable"):
            if len(out) >= count or bound[j] >= cost0 - COST_TOL:
                break
            prim = solve(level1[j])
            if prim.status == "optimal" and prim.velocity_cost < cost0 - COST_TOL:
                out.append(level1[j])
        return out
    ranked = sorted((solve.solved[v].velocity_cost, v) for v in level1 if v in solve.solved
                    and solve.solved[v].velocity_cost < cost0 - COST_TOL)
    return [v for _, v in ranked][:count]


def _around_improper(solve: _Solver, graph: LatticeGraph, target: np.ndarray) -> int | None:
    """Step 6 of 'adjacent': the neighbours of the cheapest improper optimum.

    When the cheapest optimum so far is improper (mode v, its V* on a sub-face s whose own
    force block is infeasible) and cheaper than every proper one, the proper primitives of
    about that cost are v's neighbours: its immediate sub-faces (faces of v's closure, cost
    >= v's, one may hold the best proper primitive beside the infeasible s) and super-faces
    (their closures contain V*, so they cost <= v's). The unsolved ones that can beat the
    best proper primitive (by their velocity cost, known without a QP on central lattices)
    are solved; a new climb starts at the cheapest proper one of them (or at v when none
    is). None when there is nothing to do (the best is proper, or every neighbour of
    the cheaper improper optima was solved already).
    """
    opt = sorted((p.velocity_cost, not p.proper, m) for m, p in solve.solved.items()
                 if p.status == "optimal")
    if not opt or not opt[0][1]:
        return None
    best_proper = min((c for c, imp, _ in opt if not imp), default=np.inf)
    for cost, _imp, v in opt:
        if cost >= best_proper - COST_TOL:
            return None
        if solve.solved[v].proper:
            continue
        near = [int(m) for m in graph.lattice.subfaces(v, immediate=True)] + [
            int(m) for m in graph.supers[v]]
        new = np.array([m for m in near if m not in solve.solved], dtype=np.int64)
        if not len(new):
            continue
        if graph.prune:  # only those that can beat the best proper one, cheapest first
            bound = graph.velocity_costs(new, target)
            new = new[np.argsort(bound, kind="stable")][np.sort(bound) < best_proper - COST_TOL]
            if not len(new):
                continue
        found = [(solve(int(m)).velocity_cost, int(m)) for m in new]
        found = [(c, m) for c, m in found if solve.solved[m].proper]
        return min(found)[1] if found else v
    return None


def _climb(solve: _Solver, graph: LatticeGraph, target: np.ndarray, u: int, path: list[int],
           transparent: int, central: bool, first: bool) -> int:
    """Steps 1-4 of 'adjacent' from mode u; appends the visited modes to ``path``."""
    while True:
        prim_u = solve(u)
        cost_u = prim_u.velocity_cost
        residual = target - (prim_u.object_velocity if np.isfinite(cost_u) else 0.0)
        nxt = _first_improvement(solve, graph, graph.supers[u], residual, cost_u, central,
                                 first, target)
        frontier = [int(v) for v in graph.supers[u]]
        level = 0
        while nxt is None and level < transparent:
            level += 1
            dead = [v for v in frontier if v in solve.solved
                    and solve.solved[v].status != "optimal"]
            above = sorted({int(w) for v in dead for w in graph.supers[v]})
            if not above:
                break
            nxt = _first_improvement(solve, graph, np.array(above), residual, cost_u, central,
                                     first, target)
            frontier = above
        if nxt is None:
            return u
        u = nxt
        path.append(u)


def _realise(solve: _Solver, graph: LatticeGraph, limit: int = 3) -> None:
    """Solve the realised modes of the cheapest improper optima (step 5 of 'adjacent').

    An improper optimum of mode v lies on its sub-face s (the realised mode): s has the same
    velocity cost and, when its own force block is feasible, is the proper primitive of that
    solution. `SearchResult.best` prefers proper primitives, so s is solved (at most
    ``limit`` times, cheapest first) when it was not.
    """
    for _ in range(limit):
        opt = sorted((p.velocity_cost, m) for m, p in solve.solved.items()
                     if p.status == "optimal")
        todo = None
        for _cost, m in opt:
            prim = solve.solved[m]
            if prim.proper:
                break
            try:
                s = graph.lattice.index(prim.realized_mode)
            except ValueError:
                continue
            if s not in solve.solved:
                todo = s
                break
        if todo is None:
            return
        solve(todo)


def _first_improvement(solve: _Solver, graph: LatticeGraph, modes: np.ndarray,
                       residual: np.ndarray, cost_u: float, central: bool,
                       first: bool = True, target: np.ndarray | None = None) -> int | None:
    """The first mode of ``modes`` (candidates by potential, ordered by multiplier score)
    whose QP is feasible and cheaper than ``cost_u`` (``first`` False: the cheapest of all
    candidates); None when there is none.

    Central lattices with ``target``: each candidate's velocity cost is known before its QP
    (`LatticeGraph.velocity_costs`: the QP's cost when feasible), so candidates are solved
    cheapest first and, for the cheapest feasible one, the first feasible one is it: the
    remaining candidates are not solved (an exact saving, the same choice as solving all)."""
    modes = np.asarray(modes, dtype=np.int64)
    if not len(modes):
        return None
    if central and np.isfinite(cost_u):
        keep = graph.potential(modes, residual) > COST_TOL
        modes = modes[keep]
    score = graph.units[modes] @ residual
    if central and target is not None and len(modes):
        bound = graph.velocity_costs(modes, target)
        order = np.lexsort((-score, np.round(bound / COST_TOL)))
    else:
        bound = np.full(len(modes), -np.inf)
        order = np.argsort(-score, kind="stable")
    best, best_cost = None, cost_u - COST_TOL
    for j in order:
        v = modes[j]
        if bound[j] >= best_cost:
            break  # it and every later candidate cost at least best_cost
        prim = solve(int(v))
        if np.isfinite(prim.velocity_cost) and prim.velocity_cost < best_cost:
            if first:
                return int(v)
            best, best_cost = int(v), prim.velocity_cost
    return best


def adjacent_steepest(qp: ModeQP, graph: LatticeGraph, target: np.ndarray) -> SearchResult:
    """Algorithm 9 as steepest ascent ('adjacent_steepest'): from Zero(L), move to the cheapest
    immediate super-face whose cost is <= cost(u) (infeasible = +inf, never accepted); stop
    when u is unchanged. Every super-face of every visited mode is solved.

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
    result = _result("adjacent_steepest", solve, time.perf_counter() - t0)
    result.path = path
    return result


def adjacent_literal(qp: ModeQP, graph: LatticeGraph, target: np.ndarray) -> SearchResult:
    """Algorithm 9 read literally ('adjacent_literal', L1609-1622): u <- Zero(L); repeat: for
    every super-face v of u (in lattice order) solve it and set u <- v when Cost(v) <= Cost(u)
    (u changes inside the loop); stop when a pass leaves u unchanged. Two fixes the
    pseudo-code needs: Zero(L) is solved, and infeasible (+inf) is never accepted (read
    literally, inf <= inf would climb through infeasible modes). Equal-cost moves are taken as
    printed, but only strictly upward so the loop ends."""
    t0 = time.perf_counter()
    qp.set_target(target)
    solve = _Solver(qp, graph)
    u, path = graph.zero, [graph.zero]
    while True:
        prev = u
        for v in graph.supers[prev]:
            prim = solve(int(v))
            cost_u = solve(u).velocity_cost
            if np.isfinite(prim.velocity_cost) and prim.velocity_cost <= cost_u + COST_TOL and (
                    graph.lattice.dims[int(v)] > graph.lattice.dims[u]):
                u = int(v)
        if u == prev:
            break
        path.append(u)
    result = _result("adjacent_literal", solve, time.perf_counter() - t0)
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
