"""Angular-velocity bounds over a sweep of the deviation angle (the data behind Figure 2-3)."""

from __future__ import annotations

import math

import numpy as np

from planning.pulling.bounds import PullingBoundSolver
from planning.pulling.regions import Region


def contact_rotation(contact: np.ndarray, cop: np.ndarray, deviation: float) -> float:
    """Rotation psi taking object-frame offsets from the contact into the contact frame so that
    the centre of pressure sits at |cop - contact| (sin rho, -cos rho) (deviation rho, Fig. 2-1)."""
    d = np.asarray(cop, dtype=float) - np.asarray(contact, dtype=float)
    return deviation - 0.5 * math.pi - math.atan2(d[1], d[0])


def bound_sweep(
    region: Region, points: np.ndarray, contact: np.ndarray, cop: np.ndarray,
    deviations: np.ndarray, pressure_max: float | None = None, tol: float = 1e-7,
) -> np.ndarray:
    """(k, 2) rows [lower, upper] of the bounds at each deviation (Algorithm 1 per angle).

    `points`: support points of `region` in the object frame; `contact`, `cop` likewise. The
    rotation-centre chords come from the exact region (the authors' indeterminate-point rule).
    """
    contact = np.asarray(contact, dtype=float)
    solver = PullingBoundSolver(points - contact, np.asarray(cop) - contact, pressure_max)
    local = region.translated(-contact)
    out = np.empty((len(deviations), 2))
    hint = None
    for k, rho in enumerate(deviations):
        psi = contact_rotation(contact, cop, float(rho))
        chords = local.line_chords(np.array([math.cos(psi), -math.sin(psi)]))
        out[k] = solver.bounds(psi, chords, tol, hint)
        hint = (out[k, 0], out[k, 1]) if out[k, 0] != 0.0 else None
    return out
