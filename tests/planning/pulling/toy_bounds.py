"""Angular-velocity bound models with closed forms, for the planner's tests."""

from __future__ import annotations

import math


class Tractrix:
    """d theta / ds of a point cop dragged at distance r behind the contact: the exact
    kinematics of a towed point (a tractrix), -sin(rho) / r."""

    def __init__(self, r: float):
        self.r = r

    def __call__(self, rho: float) -> float:
        return -math.sin(rho) / self.r

    def derivative(self, rho: float) -> float:
        return -math.cos(rho) / self.r


class Spread(Tractrix):
    """A tractrix rate -sin(rho) / r widened by sign * c (1 - cos rho): with sign +1 an upper
    and -1 a lower bound (alpha >= beta everywhere, both 0 at the stable rho = 0)."""

    def __init__(self, r: float, c: float, sign: int):
        super().__init__(r)
        self.c = sign * c

    def __call__(self, rho: float) -> float:
        return super().__call__(rho) + self.c * (1.0 - math.cos(rho))

    def derivative(self, rho: float) -> float:
        return super().derivative(rho) + self.c * math.sin(rho)
