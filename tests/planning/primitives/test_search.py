"""Algorithms 8 and 9 against a brute force over all modes; OSQP against Clarabel."""

from __future__ import annotations

import numpy as np
import pytest

from planning.primitives import AmpPlanner, ModeQP, mode_targets
from planning.primitives.cases3d import case


@pytest.fixture(scope="module")
def box1_point_z():
    planner = AmpPlanner(case("box1_point_z"))
    brute = ModeQP(planner.system)  # a separate program
    return planner, brute


def _brute(brute: ModeQP, lattice, target) -> list:
    brute.set_target(target)
    return [brute.solve(lattice.tokens(m)) for m in range(len(lattice))]


def test_full_and_adjacent_against_brute_force(box1_point_z):
    planner, brute = box1_point_z
    targets = mode_targets(planner.lattice)[::12]
    for target in targets:
        every = _brute(brute, planner.lattice, target)
        best_proper = min(p.velocity_cost for p in every if p.proper)
        full = planner.plan(target, "full")
        assert full.best.velocity_cost == pytest.approx(best_proper, abs=1e-6)
        adjacent = planner.plan(target, "adjacent")
        a = adjacent.best
        assert a.velocity_cost >= best_proper - 1e-6
        u = planner.lattice.index(a.mode)
        assert a.velocity_cost == pytest.approx(every[u].velocity_cost, abs=1e-6)
        assert adjacent.qp_count < full.qp_count
        # Every mode either algorithm solved has the brute-force status and cost.
        for m, prim in adjacent.search.solved.items():
            assert prim.status == every[m].status
            if prim.status == "optimal":
                assert prim.velocity_cost == pytest.approx(every[m].velocity_cost, abs=1e-6)


def test_steepest_adjacent_stops_at_a_local_optimum(box1_point_z):
    """'adjacent_steepest': no immediate super-face of the final mode is feasible and cheaper."""
    planner, _ = box1_point_z
    for target in mode_targets(planner.lattice)[::20]:
        result = planner.plan(target, "adjacent_steepest").search
        costs = {m: p.velocity_cost for m, p in result.solved.items()}
        last = result.path[-1]
        steps = zip(result.path[:-1], result.path[1:], strict=True)
        assert all(costs[b] <= costs[a] + 1e-9 for a, b in steps)
        for v in planner.graph.supers[last]:
            assert costs[int(v)] > costs[last] - 1e-9 or not np.isfinite(costs[int(v)])


@pytest.mark.parametrize("name", ["box1_point_z", "box2_point_x"])
def test_improved_adjacent_climbs_and_its_skipped_super_faces_cannot_improve(name):
    """'adjacent': each climb strictly lowers the cost; at its end every immediate super-face
    it did not solve (skipped by the ray-potential test) has, by brute force, no lower cost."""
    planner = AmpPlanner(case(name))
    brute = ModeQP(planner.system)
    for target in mode_targets(planner.lattice)[::25]:
        result = planner.plan(target, "adjacent").search
        every = None
        for path in result.climbs:
            costs = [result.solved[m].velocity_cost for m in path]
            assert all(b < a for a, b in zip(costs[:-1], costs[1:], strict=True))
            skipped = [int(v) for v in planner.graph.supers[path[-1]]
                       if int(v) not in result.solved]
            if skipped and len(path) > 1:
                every = every or _brute(brute, planner.lattice, target)
                for v in skipped:
                    assert every[v].velocity_cost >= costs[-1] - 1e-6


def test_literal_algorithm_9_moves_only_up(box1_point_z):
    planner, _ = box1_point_z
    dims = planner.lattice.dims
    for target in mode_targets(planner.lattice)[::40]:
        path = planner.plan(target, "adjacent_literal").search.path
        assert all(dims[b] > dims[a] for a, b in zip(path[:-1], path[1:], strict=True))


def test_full_mode_solves_or_prunes_every_mode(box1_point_z):
    planner, brute = box1_point_z
    target = np.array([-0.6, 0.0, 0.0, 0.0, -0.8, 0.0])
    full = planner.plan(target, "full").search
    assert sorted(full.solved) == list(range(len(planner.lattice)))
    every = _brute(brute, planner.lattice, target)
    for m, prim in full.solved.items():
        assert prim.status == every[m].status  # pruned modes really are infeasible


@pytest.mark.parametrize("name", ["box1_point_x", "box2_palm_z"])
def test_osqp_and_clarabel_agree(name):
    system = case(name)
    osqp, clarabel = ModeQP(system, "osqp"), ModeQP(system, "clarabel")
    planner = AmpPlanner(system)
    target = mode_targets(planner.lattice)[7]
    osqp.set_target(target)
    clarabel.set_target(target)
    failed = 0
    for m in range(0, len(planner.lattice), 3):
        tokens = planner.lattice.tokens(m)
        a, b = osqp.solve(tokens), clarabel.solve(tokens)
        if b.status == "failed":  # Clarabel numerical errors on a few degenerate palm modes
            failed += 1
            continue
        assert a.status == b.status, tokens
        if a.status == "optimal":
            assert a.velocity_cost == pytest.approx(b.velocity_cost, abs=1e-6)
            np.testing.assert_allclose(a.object_velocity, b.object_velocity, atol=1e-4)
    assert failed <= len(planner.lattice) // 30


def test_velocity_costs_equal_the_qp_costs_of_feasible_modes(box1_point_z):
    """The velocity and force blocks are independent: a feasible mode's QP velocity cost is
    the projection of V_d on its closed velocity set (NNLS over its rays), and that projection
    is a lower bound for every mode; 'adjacent' orders and stops its candidates by it."""
    planner, _ = box1_point_z
    target = mode_targets(planner.lattice)[37]
    full = planner.plan(target, "full")
    modes = np.arange(len(planner.lattice))
    bound = planner.graph.velocity_costs(modes, target)
    for m, prim in full.search.solved.items():
        if prim.status == "optimal":
            assert prim.velocity_cost == pytest.approx(bound[m], abs=1e-6)


@pytest.mark.parametrize(("name", "index"), [("box2_point_x", 17), ("box2_palm_x", 66)])
def test_adjacent_finds_the_full_best_where_it_used_to_miss(name, index):
    """Box 2 + Point X target 17: the best proper primitive is an immediate sub-face of the
    cheapest improper optimum (step 6); Box 2 + Palm X target 66: a super-face of the
    cheapest feasible sub-face of V_d's mode (the restart below V_d)."""
    planner = AmpPlanner(case(name))
    target = mode_targets(planner.lattice)[index]
    full, adj = planner.plan(target, "full"), planner.plan(target, "adjacent")
    assert adj.best.velocity_cost == pytest.approx(full.best.velocity_cost, abs=1e-7)
    assert adj.qp_count < full.qp_count
