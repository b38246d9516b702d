"""The MIT Pushing Dataset object shapes (Yu et al. 2016) as support regions; the numbers
are in `planning.pulling.mit_shapes`."""

from __future__ import annotations

import numpy as np

from planning.pulling.mit_shapes import OBJECTS
from planning.pulling.regions import Ellipse, Polygon, Region


def load_mit_objects() -> dict[str, Region]:
    """Name -> support region in the dataset's object frame (metres); ellipses give semi-axes."""
    objects: dict[str, Region] = {}
    for name, spec in OBJECTS.items():
        if "polygon" in spec:
            objects[name] = Polygon(np.array(spec["polygon"], dtype=float))
        else:
            a, b = spec["ellipse"]
            objects[name] = Ellipse(np.zeros(2), float(a), float(b))
    return objects


def contact_points(region: Region, count: int = 10) -> np.ndarray:
    """`count` contact points evenly spaced by arc length on the boundary (section 2.6.1)."""
    return region.boundary_points(count)
