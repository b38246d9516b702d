"""`WallSet`, the vectorised checks of the 2D planner, against the per-wall functions."""

import numpy as np

from planning.primitives.collision2d import Rect, WallSet, penetration, signed_distance


def test_wallset_matches_penetration_and_signed_distance():
    rng = np.random.default_rng(3)
    walls = [Rect(*rng.uniform(-2, 2, 2), *rng.uniform(0.2, 3, 2), rng.uniform(-3, 3))
             for _ in range(6)]
    walls.append(Rect(2.0, -0.5, 20.0, 1.0))  # an axis-aligned ground
    ws = WallSet(walls)
    signs = set()
    for _ in range(150):
        pose, size = rng.uniform([-2, -2, -4], [2, 2, 4]), rng.uniform(0.2, 2, 2)
        expected = [penetration(Rect.at(pose, size), w) for w in walls]
        signs.update(np.sign(expected))
        np.testing.assert_allclose(ws.penetrations(pose, size), expected, atol=1e-12)
        idx = sorted(rng.choice(len(walls), 3, replace=False))
        np.testing.assert_allclose(ws.penetrations(pose, size, idx),
                                   [expected[i] for i in idx], atol=1e-12)
        pts = rng.uniform(-3, 3, (int(rng.integers(1, 4)), 2))
        np.testing.assert_allclose(ws.distances(pts, idx),
                                   [signed_distance(pts, walls[i])[0] for i in idx],
                                   atol=1e-12)
    assert signs == {-1.0, 1.0}  # overlapping and separated pairs were both compared


def test_wallset_closed_forms():
    ws = WallSet([Rect(0.0, 0.0, 2.0, 1.0)])
    # a unit square at x = 1.4 overlaps the 2 x 1 wall by 0.1; at x = 2 it is 0.5 apart
    assert np.isclose(ws.penetrations((1.4, 0.0, 0.0), (1.0, 1.0))[0], 0.1)
    assert np.isclose(ws.penetrations((2.0, 0.0, 0.0), (1.0, 1.0))[0], -0.5)
    np.testing.assert_allclose(ws.distances([[2.0, 0.0], [0.0, 0.25], [2.0, 1.5]]),
                               [[1.0, -0.25, np.hypot(1.0, 1.0)]])


def test_wallset_clear_is_the_distance_threshold():
    rng = np.random.default_rng(8)
    walls = [Rect(*rng.uniform(-2, 2, 2), *rng.uniform(0.2, 3, 2), rng.uniform(-3, 3))
             for _ in range(5)]
    ws = WallSet(walls)
    answers = set()
    for _ in range(300):
        pts = rng.uniform(-3, 3, (2, 2))
        idx = list(rng.choice(5, 3, replace=False))
        tol = float(rng.uniform(0, 0.3))
        expected = bool(np.all(ws.distances(pts, idx) >= -tol))
        answers.add(expected)
        assert ws.clear([tuple(p) for p in pts], idx, tol) == expected
    assert answers == {True, False}
