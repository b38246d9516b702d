"""Problem 5.4 (top-down) and its vertical variant against closed forms."""

import numpy as np
import pytest
from scipy.optimize import linprog, nnls

from planning.primitives.planar import (
    LIMIT_SURFACE,
    PlanarQP,
    PlanarSystem,
    QpPool,
    active_generators_2d,
    autogenerate,
    forces_feasible,
    generator_wrenches,
    statically_stable,
)

NONE = np.zeros((0, 2))


def pusher(point, normal, mu=0.8):
    return PlanarSystem(NONE, NONE, 0.3, [point], [normal], mu)


@pytest.mark.parametrize("point,normal", [((-0.5, 0.2), (1, 0)), ((0.1, -0.5), (0, 1)),
                                          ((0.5, 0.5), (-1, -1))])
@pytest.mark.parametrize("target", [(1, 0, 0), (0, 1, 0), (1, 0.3, -0.5), (-1, 0, 0),
                                    (0.2, -0.4, 2.0)])
def test_single_finger_matches_nonnegative_least_squares(point, normal, target):
    """A free block pushed by one finger: the reachable twists are the cone of A b+ and A b-;
    the one nearest the target solves min ||A B lam - v_d|| over lam >= 0."""
    system = pusher(point, normal)
    p = PlanarQP(system).solve([], target)
    assert p.status == "optimal"
    m = np.diag(LIMIT_SURFACE) @ system.generators()
    lam, _ = nnls(m, np.asarray(target, float))
    np.testing.assert_allclose(p.velocity, m @ lam, atol=2e-5)
    assert p.velocity_cost == pytest.approx(np.sum((m @ lam - target) ** 2), abs=1e-6)
    # the finger force is in its cone: f = sum lam (n +- mu t)
    f = p.finger_forces[0]
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    fn, ft = f @ n, abs(f @ np.array([-n[1], n[0]]))
    assert fn >= -1e-7 and ft <= 0.8 * fn + 1e-6


def test_generators_and_active_sets():
    b = generator_wrenches([[0.0, -0.5]], [[0.0, 1.0]], 0.5)[0]
    np.testing.assert_allclose(b[0], [-0.5, 1.0, -0.25])  # n + mu t, t = (-1, 0), p x f
    np.testing.assert_allclose(b[1], [0.5, 1.0, 0.25])
    assert active_generators_2d("0+").tolist() == [False, True]  # only n - mu t
    assert active_generators_2d("0-").tolist() == [True, False]
    assert active_generators_2d("00").all() and not active_generators_2d("+").any()


def test_no_contact_cannot_move_and_is_not_zero_velocity_when_infeasible():
    # a pusher whose cone points away from the target: optimal, but v = 0
    p = PlanarQP(pusher((-0.5, 0), (1, 0))).solve([], (-1, 0, 0))
    assert p.status == "optimal" and np.allclose(p.velocity, 0, atol=1e-6)
    # sticking against a wall while pushed into it is feasible; an inconsistent mode is not
    wall = PlanarSystem([[0.5, -0.5], [0.5, 0.5]], [[-1, 0], [-1, 0]], 0.3, [[-0.5, 0]],
                        [[1, 0]], 0.8)
    ok = PlanarQP(wall).solve(["00", "00"], (1, 0, 0))
    assert ok.status == "optimal" and np.allclose(ok.velocity, 0, atol=1e-6)
    lattice = wall.lattice()
    assert len(lattice) > 1
    # one edge sliding both ways: the closed inequalities leave only the sub-face v = 0,
    # reported as such (realised mode, not proper)
    sub = PlanarQP(wall).solve(["0+", "0-"], (0, 1, 0))
    assert sub.status == "optimal" and not sub.proper
    assert sub.realized_mode == ["00", "00"]


def test_sliding_along_a_wall():
    """Block against a wall on its right (+x), pushed up-right: slides up (+y) along it."""
    wall = PlanarSystem([[0.5, -0.5], [0.5, 0.5]], [[-1, 0], [-1, 0]], 0.3, [[0, -0.5]],
                        [[0, 1]], 0.8)
    prims, n = autogenerate(wall, (1, 1, 0))
    assert n == len(wall.lattice())
    best = prims[0]
    assert best.velocity[1] > 0.1 and abs(best.velocity[0]) < 1e-6
    # the wall pushes back along -x; its friction opposes the sliding (downward, -y)
    f = best.env_forces.sum(axis=0)
    assert f[0] < 0 and f[1] <= 1e-7


def vertical(env, env_n, fingers, finger_n, force_max=4.5):
    return PlanarSystem(env, env_n, 1.0, fingers, finger_n, 0.5, force_max, "vertical")


def test_two_fingers_alone_cannot_hold_the_rectangle():
    """2 x 4.5 N < 9.81 N: without the ground every mode is infeasible (status, not v = 0)."""
    grasp = vertical(NONE, NONE, [[0, -0.25], [0, 0.25]], [[0, 1], [0, -1]])
    for target in [(0, 1, 0), (0, 0, 0), (0, 0, 1)]:
        p = PlanarQP(grasp).solve([], target)
        assert p.status == "infeasible" and np.all(np.isnan(p.velocity))
    assert not statically_stable(grasp)
    # two fingers under it hold it with 5 N each, not with 4.5 N
    under = ([[-0.1, -0.25], [0.1, -0.25]], [[0, 1], [0, 1]])
    assert statically_stable(vertical(NONE, NONE, *under, force_max=5.0))
    assert not statically_stable(vertical(NONE, NONE, *under, force_max=4.5))


def test_vertical_pivot_about_a_ground_corner():
    """Fingers under the right end lift the rectangle about its left corner: the best
    primitive rotates about that corner with the right corner separating."""
    flat = vertical([[-0.5, -0.25], [0.5, -0.25]], [[0, 1], [0, 1]],
                    [[0.4, -0.25], [0.45, -0.25]], [[0, 1], [0, 1]])
    assert statically_stable(flat)
    prims, _ = autogenerate(flat, (0, 0, 1))
    best = prims[0]
    assert best.realized_mode == ["00", "+"]
    w = best.velocity[2]
    np.testing.assert_allclose(best.velocity[:2], w * np.array([-0.25, 0.5]), atol=1e-6)
    assert np.all(best.finger_forces[:, 1] <= 4.5 + 1e-6)
    # fingers near the pivot cannot make the torque m g 0.5 = 4.9 N m about it
    weak = vertical([[-0.5, -0.25], [0.5, -0.25]], [[0, 1], [0, 1]],
                    [[-0.4, -0.25], [-0.45, -0.25]], [[0, 1], [0, 1]])
    p = PlanarQP(weak).solve(["00", "+"], (0, 0, 1))
    assert p.status == "infeasible"


def random_state(rng, kind, n_env, n_fingers):
    """A rectangle-like contact state: points on a 1 x 0.5 box, random inward normals."""
    def points(n):
        side = rng.integers(4, size=n)
        s = rng.uniform(-1, 1, n)
        p = np.column_stack([np.where(side % 2, np.sign(side - 1.5) * 0.5, 0.5 * s),
                             np.where(side % 2, 0.25 * s, np.sign(side - 1.5) * 0.25)])
        return p, -p / np.linalg.norm(p, axis=1, keepdims=True) + rng.normal(0, 0.3, (n, 2))

    pe, ne = points(n_env)
    pf, nf = points(n_fingers)
    return PlanarSystem(pe, ne, 1.0, pf, nf, 0.5, 4.5 if kind == "vertical" else np.inf,
                        kind, env_push=rng.uniform(0, 0.05, n_env))


@pytest.mark.parametrize("kind", ["top-down", "vertical"])
def test_reused_program_solves_as_a_fresh_one(kind):
    """`QpPool`/`PlanarQP.update` (one program per shape, coefficients replaced) returns what
    a program built for the state returns, on random states, modes and targets."""
    rng = np.random.default_rng(11)
    pool = QpPool()
    statuses = set()
    for _ in range(25):
        system = random_state(rng, kind, int(rng.integers(0, 3)), int(rng.integers(1, 3)))
        target = rng.normal(size=3)
        modes = system.lattice().mode_list() if system.n_env else [[]]
        reused, fresh = pool.get(system), PlanarQP(system)
        for tokens in modes:
            a, b = reused.solve(tokens, target), fresh.solve(tokens, target)
            statuses.add(b.status)
            assert a.status == b.status
            if b.status == "optimal":
                np.testing.assert_allclose(a.velocity, b.velocity, atol=1e-6)
                np.testing.assert_allclose(a.finger_forces, b.finger_forces, atol=1e-5)
                assert a.realized_mode == b.realized_mode
        assert statically_stable(system, qp=pool.get(system)) == statically_stable(system)
    assert statuses >= {"optimal", "infeasible"}  # both kinds of answer were compared
    assert len(pool.qps) <= 9  # one program per (n_env, n_fingers) shape


def test_update_refuses_another_shape():
    rng = np.random.default_rng(0)
    qp = PlanarQP(random_state(rng, "vertical", 1, 2))
    with pytest.raises(ValueError, match="shape"):
        qp.update(random_state(rng, "vertical", 2, 2))


def balance_feasible(system) -> bool:
    """Independent oracle (an LP, scipy): forces in the contacts' cones, every environment
    generator active and each finger's normal force at most force_max, balance gravity."""
    b = system.generators()
    n_lam = b.shape[1]
    cap = np.zeros((system.n_fingers, n_lam))
    for i in range(system.n_fingers):
        cap[i, 2 * (system.n_env + i):2 * (system.n_env + i) + 2] = 1.0
    res = linprog(np.zeros(n_lam), A_ub=cap if system.n_fingers else None,
                  b_ub=np.full(system.n_fingers, system.force_max) if system.n_fingers
                  else None, A_eq=b, b_eq=-system.gravity_wrench(), bounds=(0, None))
    return res.status == 0


def test_forces_feasible_matches_an_lp_and_prunes_exactly():
    """`forces_feasible` against the LP oracle on random vertical states; where it is false,
    no mode of the state has a primitive (so dropping such a finger placement loses none)."""
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(40):
        system = random_state(rng, "vertical", int(rng.integers(0, 3)), 2)
        feasible = forces_feasible(system)
        seen.add(feasible)
        assert feasible == balance_feasible(system)
        if not feasible:
            prims, _ = autogenerate(system, rng.normal(size=3))
            assert prims == []
    assert seen == {True, False}


def test_forces_feasible_closed_forms():
    under = PlanarSystem([[0.0, -0.25]], [[0.0, 1.0]], 1.0, NONE, NONE, 0.5, 4.5, "vertical")
    assert forces_feasible(under)  # a contact right under the centre carries m g
    corner = PlanarSystem([[0.5, -0.25]], [[0.0, 1.0]], 1.0, NONE, NONE, 0.5, 4.5, "vertical")
    assert not forces_feasible(corner)  # off-centre: nothing balances the moment
    two = PlanarSystem([[-0.5, -0.25], [0.5, -0.25]], [[0, 1], [0, 1]], 1.0, NONE, NONE,
                       0.5, 4.5, "vertical", env_push=[0.3, 0.0])
    assert forces_feasible(two)  # a penetrating contact's push-out is no force
    assert not forces_feasible(PlanarSystem(NONE, NONE, 1.0, [[0, -0.25], [0, 0.25]],
                                            [[0, 1], [0, -1]], 0.5, 4.5, "vertical"))
