"""Random n-pods of section 2.6.1: one elliptical foot per angular sector of a circle.

Protocol of the authors' final sampler (robotic_pulling, matlab/+data/randomPod.m of 2017-01-30,
driven by experiments/bounds/generateObjectDataSet.m of 2017-01-31; read for facts, not copied):
- circle radius r_max = 0.1249 m, the largest circumradius of the MIT objects about their
  centres of mass; foot k lies in the sector [k, k + 1] * 2 pi / n;
- the foot centre uniform by area in its sector, the orientation uniform;
- semi-axis a (along the orientation) at most the shortest distance from the centre to the
  sector's boundary along that axis, and at most 0.03 m; b likewise along the other axis;
- foot area pi a b in [(p - s), (p + s)] pi r_max^2, p = 0.01, s = 0.0025: (a, b) is the first
  of 100 uniform draws in [a_min, a_max] x [b_min, b_max] inside that band (else redraw the foot);
- an acceptance step with probability h_area / c_area (the band's area in the axis box over the
  area of the largest chord box), else redraw the foot;
- the centre of mass (the centre of pressure of Table 2.1) the area-weighted mean of the foot
  centres; the contact point the centre of foot 1.
The feet here are exact ellipses (the authors' are 25-vertex polygons, 1.1% less area). Feet
that would overlap (the axis bounds do not keep a turned ellipse inside its sector) are redrawn:
the support regions assume disjoint parts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planning.pulling.regions import Ellipse, Union

POD_RADIUS = 0.1249
MAX_SEMI_AXIS = 0.03
AREA_MEAN = 0.01
AREA_SPREAD = 0.0025
AXIS_DRAWS = 100


@dataclass(frozen=True)
class Sector:
    """The sector of angles [lo, hi] of the disk of radius `radius` about the origin (convex:
    hi - lo <= pi, i.e. at least 2 feet)."""

    lo: float
    hi: float
    radius: float

    def exit_distance(self, point: np.ndarray, direction: np.ndarray) -> float:
        """Distance from an inside point along a unit direction to the sector's boundary."""
        (px, py), (dx, dy) = point, direction
        pu = px * dx + py * dy
        best = -pu + math.sqrt(max(pu * pu - px * px - py * py + self.radius**2, 0.0))
        for angle in (self.lo, self.hi):  # the radial edges q * e, q in [0, 1]
            ex, ey = self.radius * math.cos(angle), self.radius * math.sin(angle)
            det = ex * dy - ey * dx  # point + s * direction = q * e, by Cramer's rule
            if abs(det) < 1e-15:
                continue
            s, q = (px * ey - py * ex) / det, (px * dy - py * dx) / det
            if s > 0.0 and 0.0 <= q <= 1.0:
                best = min(best, s)
        return best

    def axis_bound(self, point: np.ndarray, direction: np.ndarray) -> float:
        """Shortest distance to the boundary along the line through point (both ways)."""
        return min(self.exit_distance(point, direction), self.exit_distance(point, -direction))

    def max_chord(self) -> float:
        """The authors' c_max: half the larger of the corner-to-corner chord and the radius."""
        corner = 2.0 * self.radius * math.sin(0.5 * min(self.hi - self.lo, math.pi))
        return 0.5 * max(corner, self.radius)


def _band_area(a_min: float, a_max: float, b_max: float, f_l: float, f_u: float) -> float:
    """Area between b = f_l / (pi a) and min(b_max, f_u / (pi a)) over [a_min, a_max]."""
    lower = f_l / math.pi * math.log(a_max / a_min)
    upper = (a_max - a_min) * b_max
    a_int = f_u / (math.pi * b_max)
    if a_int <= a_max:
        upper += -(a_max - a_int) * b_max + f_u / math.pi * math.log(a_max / a_int)
    return upper - lower


def _try_foot(sector: Sector, rng: np.random.Generator) -> Ellipse | None:
    """One draw of the foot in `sector`, or None when the draw is rejected."""
    r = sector.radius * math.sqrt(rng.uniform())
    t = sector.lo + rng.uniform() * (sector.hi - sector.lo)
    centre = r * np.array([math.cos(t), math.sin(t)])
    theta = rng.uniform() * 2.0 * math.pi
    u = np.array([math.cos(theta), math.sin(theta)])
    v = np.array([-u[1], u[0]])
    a_max = min(sector.axis_bound(centre, u), MAX_SEMI_AXIS)
    b_max = min(sector.axis_bound(centre, v), MAX_SEMI_AXIS)
    disk_area = math.pi * sector.radius**2
    f_l, f_u = (AREA_MEAN - AREA_SPREAD) * disk_area, (AREA_MEAN + AREA_SPREAD) * disk_area
    a_min, b_min = f_l / (math.pi * b_max), f_l / (math.pi * a_max)
    if a_min > a_max or b_min > b_max:
        return None
    a_s = rng.uniform(size=AXIS_DRAWS) * (a_max - a_min) + a_min
    b_s = rng.uniform(size=AXIS_DRAWS) * (b_max - b_min) + b_min
    area = math.pi * a_s * b_s
    hits = np.flatnonzero((f_l <= area) & (area <= f_u))
    if len(hits) == 0:
        return None
    c_max = sector.max_chord()
    c_area = (c_max - f_u / (math.pi * c_max)) ** 2
    if rng.uniform() < 1.0 - _band_area(a_min, a_max, b_max, f_l, f_u) / c_area:
        return None
    k = hits[0]
    return Ellipse(centre, float(a_s[k]), float(b_s[k]), theta)


def _overlaps(foot: Ellipse, feet: list[Ellipse]) -> bool:
    ring = foot.boundary_points(64)
    return any(g.contains(ring).any() or foot.contains(g.boundary_points(64)).any()
               for g in feet)


def random_npod(
    feet: int, rng: np.random.Generator, radius: float = POD_RADIUS
) -> tuple[Union, np.ndarray]:
    """A random n-pod and its contact point (the centre of foot 1).

    The pod's centre of pressure in Table 2.1 is its centre of mass, `pod.centroid` (the
    area-weighted mean of the foot centres).
    """
    if feet < 2:
        raise ValueError("an n-pod needs at least 2 feet")
    parts: list[Ellipse] = []
    for k in range(feet):
        sector = Sector(k * 2.0 * math.pi / feet, (k + 1) * 2.0 * math.pi / feet, radius)
        while True:
            foot = _try_foot(sector, rng)
            if foot is not None and not _overlaps(foot, parts):
                break
        parts.append(foot)
    return Union(tuple(parts)), parts[0].center.copy()
