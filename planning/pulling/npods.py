"""Random n-pods of section 2.6.1: one elliptical foot per angular sector of a circle.

Protocol facts of the authors' code (read, not copied): circle radius 0.1249 m, foot area
(0.01 +- 0.0025) * pi * r^2, semi-axes at most 0.03 m, contact at the centre of foot 1.
Here a foot centre is uniform (by area) in its sector of the disk, the aspect ratio and the
orientation uniform; feet that could touch are redrawn so that the feet stay disjoint.
"""

from __future__ import annotations

import math

import numpy as np

from planning.pulling.regions import Ellipse, Union

POD_RADIUS = 0.1249
MAX_SEMI_AXIS = 0.03


def _foot(sector: int, feet: int, rng: np.random.Generator, radius: float) -> Ellipse:
    angle = (sector + rng.uniform()) * 2.0 * math.pi / feet
    r = radius * math.sqrt(rng.uniform())
    area = (0.01 + rng.uniform(-0.0025, 0.0025)) * math.pi * radius**2
    ab = area / math.pi
    a = rng.uniform(ab / MAX_SEMI_AXIS, MAX_SEMI_AXIS)
    centre = r * np.array([math.cos(angle), math.sin(angle)])
    return Ellipse(centre, a, ab / a, rng.uniform(0.0, math.pi))


def random_npod(
    feet: int, rng: np.random.Generator, radius: float = POD_RADIUS
) -> tuple[Union, np.ndarray]:
    """A random n-pod and its contact point (the centre of foot 1)."""
    parts: list[Ellipse] = []
    sector = 0
    while sector < feet:
        foot = _foot(sector, feet, rng, radius)
        reach = max(foot.a, foot.b)
        if all(np.linalg.norm(foot.center - p.center) > reach + max(p.a, p.b) for p in parts):
            parts.append(foot)
            sector += 1
    return Union(tuple(parts)), parts[0].center.copy()
