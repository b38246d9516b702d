"""Fourier-series fits of the angular-velocity bounds against the deviation (section 2.5.3).

The planner's dynamics (2.29-2.30) use these smooth periodic fits, alpha-hat and beta-hat, instead
of recomputing bounds in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FourierSeries:
    """f(rho) = a0 + sum_k a_k cos(k rho) + b_k sin(k rho), k = 1..order."""

    a0: float
    a: np.ndarray
    b: np.ndarray

    @property
    def order(self) -> int:
        return len(self.a)

    def _k(self) -> np.ndarray:
        return np.arange(1, self.order + 1)

    def __call__(self, rho: float | np.ndarray) -> float | np.ndarray:
        r = np.asarray(rho, dtype=float)
        kr = np.multiply.outer(r, self._k())
        out = self.a0 + np.cos(kr) @ self.a + np.sin(kr) @ self.b
        return float(out) if out.ndim == 0 else out

    def derivative(self, rho: float | np.ndarray) -> float | np.ndarray:
        """d f / d rho (for the DDP's linearisation of 2.29-2.30)."""
        r = np.asarray(rho, dtype=float)
        k = self._k()
        kr = np.multiply.outer(r, k)
        out = np.cos(kr) @ (k * self.b) - np.sin(kr) @ (k * self.a)
        return float(out) if out.ndim == 0 else out


def fit_fourier(angles: np.ndarray, values: np.ndarray, order: int = 10) -> FourierSeries:
    """Least-squares Fourier fit of samples (e.g. the 201-angle sweep) of a periodic bound."""
    r = np.asarray(angles, dtype=float)
    k = np.arange(1, order + 1)
    kr = np.multiply.outer(r, k)
    design = np.hstack([np.ones((len(r), 1)), np.cos(kr), np.sin(kr)])
    if design.shape[0] < design.shape[1]:
        raise ValueError("need at least 2 * order + 1 samples")
    coef, *_ = np.linalg.lstsq(design, np.asarray(values, dtype=float), rcond=None)
    return FourierSeries(float(coef[0]), coef[1 : order + 1], coef[order + 1 :])
