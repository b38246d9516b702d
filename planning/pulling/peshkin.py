"""The Peshkin bound [91]: exact bounds of the smallest disk centred at the centre of pressure
that encloses the object (thesis section 2.6.1)."""

from __future__ import annotations

import numpy as np

from planning.pulling.discretize import discretize
from planning.pulling.regions import Ellipse, Region, disk


def peshkin_disk(region: Region, cop: np.ndarray) -> Ellipse:
    """Smallest disk centred at cop enclosing the region."""
    return disk(np.asarray(cop, dtype=float), region.max_distance(cop))


def peshkin_points(region: Region, cop: np.ndarray, step: float) -> tuple[Ellipse, np.ndarray]:
    """The disk and its support points (lattice multiples of step about the disk centre)."""
    d = peshkin_disk(region, cop)
    return d, discretize(disk(np.zeros(2), d.a), step) + d.center
