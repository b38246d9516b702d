"""The MIT Pushing Dataset object shapes (Yu et al. 2016), shipped in `data/mit_objects.yaml`."""

from __future__ import annotations

from importlib import resources

import numpy as np
import yaml

from planning.pulling.regions import Ellipse, Polygon, Region


def load_mit_objects() -> dict[str, Region]:
    """Name -> support region in the dataset's object frame (metres); ellipses give semi-axes."""
    text = resources.files("planning.pulling").joinpath("data/mit_objects.yaml").read_text()
    objects: dict[str, Region] = {}
    for name, spec in yaml.safe_load(text)["objects"].items():
        if "polygon" in spec:
            objects[name] = Polygon(np.array(spec["polygon"], dtype=float))
        else:
            a, b = spec["ellipse"]
            objects[name] = Ellipse(np.zeros(2), float(a), float(b))
    return objects


def contact_points(region: Region, count: int = 10) -> np.ndarray:
    """`count` contact points evenly spaced by arc length on the boundary (section 2.6.1)."""
    return region.boundary_points(count)
