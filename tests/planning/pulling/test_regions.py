"""Support regions, the authors' discretisation and the MIT shapes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planning.pulling.discretize import discretize, lattice_points
from planning.pulling.mit_pushing_dataset import contact_points, load_mit_objects
from planning.pulling.peshkin import peshkin_points
from planning.pulling.regions import Ellipse, Polygon, disk

SQUARE = Polygon(np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]))


def test_polygon_measures():
    assert SQUARE.area == pytest.approx(0.01)
    assert SQUARE.perimeter == pytest.approx(0.4)
    assert SQUARE.centroid == pytest.approx([0.05, 0.05])
    tri = Polygon(np.array([[0.0, 0.0], [0.0, 0.3], [0.6, 0.0]]))  # clockwise
    assert tri.area == pytest.approx(0.09) and tri.centroid == pytest.approx([0.2, 0.1])


def test_contains_and_chords_of_a_non_convex_polygon():
    u = Polygon(np.array([[0, 0], [3, 0], [3, 2], [2, 2], [2, 1], [1, 1], [1, 2], [0, 2.0]]))
    assert list(u.contains(np.array([[0.5, 1.5], [1.5, 1.5], [2.5, 1.5], [1.5, 0.5]]))) == [
        True, False, True, True]
    chords = u.translated(np.array([-1.5, -1.5])).line_chords(np.array([1.0, 0.0]))
    assert np.array(chords) == pytest.approx(np.array([[-1.5, -0.5], [0.5, 1.5]]))


def test_ellipse_measures_and_chords():
    e = Ellipse(np.array([0.1, 0.0]), 0.05, 0.02, 0.3)
    h = ((0.05 - 0.02) / (0.05 + 0.02)) ** 2
    ramanujan = math.pi * 0.07 * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))
    assert e.perimeter == pytest.approx(ramanujan, rel=1e-6)
    assert e.area == pytest.approx(math.pi * 0.001)
    (a, b), = disk(np.array([0.1, 0.0]), 0.05).line_chords(np.array([1.0, 0.0]))
    assert (a, b) == pytest.approx((0.05, 0.15))
    pts = e.boundary_points(200)
    gaps = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    assert gaps.std() / gaps.mean() < 1e-3  # evenly spaced by arc length


def test_discretisation_protocol():
    step = 0.004
    pts = discretize(SQUARE, step)
    lat = lattice_points(SQUARE, step)
    assert len(pts) - len(lat) == math.ceil(0.4 / step)
    assert np.allclose(lat / step, np.round(lat / step))
    assert SQUARE.contains(lat).all()
    b = SQUARE.boundary_points(4)
    assert b == pytest.approx(SQUARE.vertices)


def test_mit_objects_load_from_the_package():
    objects = load_mit_objects()
    assert len(objects) == 11 and "butter" in objects
    butter = objects["butter"]
    assert butter.area > 0 and butter.contains(butter.centroid[None])[0]
    for region in objects.values():
        c = contact_points(region, 10)
        assert c.shape == (10, 2)
        cop = (2 / 3) * region.centroid + (1 / 3) * c[0]
        assert region.contains(cop[None])[0]


def test_peshkin_disk_encloses_the_object():
    region = load_mit_objects()["tri3"]
    cop = region.centroid
    d, pts = peshkin_points(region, cop, 0.005)
    assert d.center == pytest.approx(cop)
    assert np.linalg.norm(region.vertices - cop, axis=1).max() == pytest.approx(d.a)
    assert np.linalg.norm(pts - cop, axis=1).max() <= d.a + 1e-12
