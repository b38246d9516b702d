"""Generators and active sets (eqs. 5.10, 5.36) against hand-built cases."""

from __future__ import annotations

import itertools

import numpy as np

from planning.contact_modes.rows import tangent_directions
from planning.primitives.friction import (
    active_generators,
    friction_directions,
    generator_forces,
    in_friction_cone,
)

EZ = np.array([[0.0, 0.0, 1.0]])


def test_directions_of_a_floor_contact_are_plus_minus_x_and_y():
    t = tangent_directions(EZ, 2)  # t_1 = e_y, t_2 = -e_x (eq. 4.3 with t_x = e_x)
    np.testing.assert_allclose(t[0], [[0, 1, 0], [-1, 0, 0]], atol=1e-12)
    d = friction_directions(EZ, t)[0]
    np.testing.assert_allclose(d, [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]], atol=1e-12)
    g = generator_forces(EZ, d[None], np.array([0.5]))[0]
    np.testing.assert_allclose(g[:, 2], 1.0)  # unit normal part: normal force = sum lambda
    np.testing.assert_allclose(np.linalg.norm(g[:, :2], axis=1), 0.5)


def test_active_sets_are_the_generators_opposing_the_sliding_velocity():
    """Closed form for k = 2: with v = s_1 t_1 + s_2 t_2, generator d is active iff d·v < 0
    (sector: 2, ray: 1); sticking: all; separating: none."""
    t = tangent_directions(EZ, 2)[0]
    d = friction_directions(EZ, t[None])[0]
    ch = {1: "+", 0: "0", -1: "-"}
    for s in itertools.product((-1, 0, 1), repeat=2):
        mask = active_generators("0" + "".join(ch[x] for x in s), t, d)
        v = s[0] * t[0] + s[1] * t[1]
        expected = np.ones(4, bool) if not any(s) else d @ v < -1e-12
        assert np.array_equal(mask, expected), s
        assert mask.sum() == (4 if not any(s) else 2 if all(s) else 1)
    assert not active_generators("+", t, d).any()


def test_hand_built_ray_token():
    """'0+0' on the floor: sliding along t_1 = +y, so friction -mu e_y only."""
    t = tangent_directions(EZ, 2)[0]
    d = friction_directions(EZ, t[None])[0]
    np.testing.assert_allclose(d[active_generators("0+0", t, d)], [[0, -1, 0]], atol=1e-12)


def test_cone_checks():
    n = EZ[0]
    d = friction_directions(EZ, tangent_directions(EZ, 2))[0]
    assert in_friction_cone(np.array([0.3, 0.0, 1.0]), n, 0.3)
    assert not in_friction_cone(np.array([0.31, 0.0, 1.0]), n, 0.3)
    # the polyhedral diamond |fx| + |fy| <= mu fn is inside the circle
    assert in_friction_cone(np.array([0.2, 0.2, 1.0]), n, 0.3)
    assert not in_friction_cone(np.array([0.2, 0.2, 1.0]), n, 0.3, directions=d)
    assert in_friction_cone(np.array([0.15, -0.15, 1.0]), n, 0.3, directions=d)
    assert not in_friction_cone(np.array([0.0, 0.0, -1.0]), n, 0.3)
