"""The 3D cases of thesis section 5.6.1 (Figure 5-2) as contact systems.

Box 1: unit cube (half size 0.5, body origin at its centre = centre of mass), mass 1, on the
ground: 4 bottom-corner contacts. Box 2: Box 1 plus a wall at -X: 4 corner contacts on the -X
face. Manipulators (thesis L1631): Point X / Z, a point finger at the centre of the +X / +Z face;
Palm X / Z, four point contacts at (±0.4, ±0.4) on that face; Palm XX, palms on +X and -X
(Box 1 only: Box 2's -X face is on the wall). Parameters the thesis does not state (primitives.md
section 3): mu_env = 0.3 (ground and wall), mu_manipulator = 0.8 (the thesis' 2D values,
section 5.6.3), gravity (0, 0, -9.81), k = 2 tangent planes, no normal-force limit
(force_max = inf). Each case equals its scene file scenarios/primitives/<name>.yaml.
"""

from __future__ import annotations

import numpy as np

from planning.primitives.system import ContactSystem

HALF = 0.5
MASS = 1.0
GRAVITY = (0.0, 0.0, -9.81)
MU_ENV = 0.3
MU_MANIPULATOR = 0.8
PALM_OFFSET = 0.4
BOXES = ("box1", "box2")
MANIPULATORS = ("point_x", "point_z", "palm_x", "palm_z", "palm_xx")
CASES = tuple(f"{b}_{m}" for b in BOXES for m in MANIPULATORS if (b, m) != ("box2", "palm_xx"))
TITLES = {"box1": "Box 1", "box2": "Box 2", "point_x": "Point X", "point_z": "Point Z",
          "palm_x": "Palm X", "palm_z": "Palm Z", "palm_xx": "Palm XX"}


def face_corners(axis: int, side: int, offset: float = HALF) -> tuple[np.ndarray, np.ndarray]:
    """Four points at (±offset, ±offset) on the cube face ``axis`` at coordinate side*HALF, and
    the inward normals (-side along the axis)."""
    others = [a for a in range(3) if a != axis]
    pts = []
    for s1 in (-1, 1):
        for s2 in (-1, 1):
            p = np.zeros(3)
            p[axis], p[others[0]], p[others[1]] = side * HALF, s1 * offset, s2 * offset
            pts.append(p)
    normal = np.zeros(3)
    normal[axis] = -side
    return np.array(pts), np.tile(normal, (4, 1))


def face_centre(axis: int, side: int) -> tuple[np.ndarray, np.ndarray]:
    p = np.zeros((1, 3))
    p[0, axis] = side * HALF
    n = np.zeros((1, 3))
    n[0, axis] = -side
    return p, n


def environment(box: str) -> tuple[np.ndarray, np.ndarray]:
    """Environment contacts: the ground (Box 1) plus the wall at -X (Box 2)."""
    faces = {"box1": [(2, -1)], "box2": [(2, -1), (0, -1)]}[box]
    parts = [face_corners(a, s) for a, s in faces]
    return np.vstack([p for p, _ in parts]), np.vstack([n for _, n in parts])


def manipulator(name: str) -> tuple[np.ndarray, np.ndarray]:
    """Manipulator contacts of Point X/Z, Palm X/Z, Palm XX."""
    faces = {"point_x": [(0, 1)], "point_z": [(2, 1)], "palm_x": [(0, 1)],
             "palm_z": [(2, 1)], "palm_xx": [(0, 1), (0, -1)]}[name]
    make = face_centre if name.startswith("point") else (
        lambda a, s: face_corners(a, s, PALM_OFFSET))
    parts = [make(a, s) for a, s in faces]
    return np.vstack([p for p, _ in parts]), np.vstack([n for _, n in parts])


def case(name: str) -> ContactSystem:
    """The contact system of a case such as 'box1_point_x' (see `CASES`)."""
    if name not in CASES:
        raise ValueError(f"unknown case {name!r}; one of {CASES}")
    box, man = name.split("_", 1)
    pe, ne = environment(box)
    pm, nm = manipulator(man)
    kind = ["environment"] * len(pe) + ["manipulator"] * len(pm)
    mu = [MU_ENV] * len(pe) + [MU_MANIPULATOR] * len(pm)
    return ContactSystem.from_points(np.vstack([pe, pm]), np.vstack([ne, nm]), kind, mu,
                                     mass=MASS, gravity=GRAVITY)


def title(name: str) -> str:
    """'Box 1 + Point X' for 'box1_point_x'."""
    box, man = name.split("_", 1)
    return f"{TITLES[box]} + {TITLES[man]}"
