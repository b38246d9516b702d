"""Slow cross-check on a real object: the fast solver against Algorithm 1 on Drake + Clp."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planning.pulling.bounds import PullingBoundSolver
from planning.pulling.discretize import discretize
from planning.pulling.literal_algorithm1 import algorithm1_bounds
from planning.pulling.mit_pushing_dataset import contact_points, load_mit_objects
from planning.pulling.sweep import contact_rotation


@pytest.mark.slow
@pytest.mark.parametrize("name", ["rect3", "butter"])
def test_mit_object_matches_algorithm1(name):
    region = load_mit_objects()[name]
    contact = contact_points(region, 10)[3]
    cop = (2 / 3) * region.centroid + (1 / 3) * contact
    pts = discretize(region, 0.004)
    local = region.translated(-contact)
    for cap in (None, 2.0 / len(pts)):
        solver = PullingBoundSolver(pts - contact, cop - contact, cap)
        for rho in (0.3, 1.1):
            psi = contact_rotation(contact, cop, rho)
            rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
            segs = local.line_chords(np.array([math.cos(psi), -math.sin(psi)]))
            fast = solver.bounds(psi, segs)
            ref = algorithm1_bounds((pts - contact) @ rot.T, rot @ (cop - contact), cap,
                                    segments=segs)
            assert fast == pytest.approx(ref, rel=2e-4)
