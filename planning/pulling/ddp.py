"""Control-limited DDP for convergent pulling trajectories (thesis section 2.5.3).

State x = [x, y, u, l, h]: the contact point, the upper and lower bounds on the body's
orientation, and the distance pulled; control [d, phi]: the distance and heading of one
straight pull. Dynamics (2.27-2.31), zero running cost and the Pseudo-Huber final cost
(2.32-2.33). The backward pass solves a box-constrained QP per step by projected Newton
(the control-limited DDP of Tassa, Mansard and Todorov, ICRA 2014).

The body's orientation theta is the world angle of the vector from the contact point to
the centre of pressure; its deviation from the stable pulling configuration is
theta - phi + pi (2.19).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

NX, NU = 5, 2


class BoundModel(Protocol):
    """A smooth periodic angular-velocity bound of the deviation (e.g. a FourierSeries)."""

    def __call__(self, rho: float) -> float: ...

    def derivative(self, rho: float) -> float: ...


@dataclass(frozen=True)
class PullCost:
    """The final cost (2.32): k . L_delta(x_N - x_F) + lambda h_N^2 (thesis weights)."""

    k: np.ndarray = field(default_factory=lambda: np.array([5000.0, 5000.0, 1000.0, 1000.0]))
    delta: np.ndarray = field(default_factory=lambda: np.array([0.01, 0.01, 0.02, 0.02]))
    distance_weight: float = 40.0  # lambda

    def value_and_derivatives(self, x: np.ndarray, target: np.ndarray):
        """Cost, gradient (5,) and Hessian (5, 5) at final state x; target = [x, y, w, w]."""
        a = x[:4] - target
        root = np.sqrt(a * a + self.delta**2)
        value = float(self.k @ (root - self.delta) + self.distance_weight * x[4] ** 2)
        grad = np.append(self.k * a / root, 2.0 * self.distance_weight * x[4])
        hess = np.diag(np.append(self.k * self.delta**2 / root**3, 2.0 * self.distance_weight))
        return value, grad, hess


@dataclass(frozen=True)
class PullDynamics:
    """The discrete dynamics (2.27-2.31) with bound models alpha-hat and beta-hat."""

    upper: BoundModel  # alpha-hat
    lower: BoundModel  # beta-hat

    def step(self, x: np.ndarray, c: np.ndarray) -> np.ndarray:
        d, phi = c
        return np.array([
            x[0] + d * math.cos(phi),
            x[1] + d * math.sin(phi),
            x[2] + d * self.upper(x[2] - phi + math.pi),
            x[3] + d * self.lower(x[3] - phi + math.pi),
            x[4] + d,
        ])

    def jacobians(self, x: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) = (d step / d x, d step / d c)."""
        d, phi = c
        ru, rl = x[2] - phi + math.pi, x[3] - phi + math.pi
        du, dl = self.upper.derivative(ru), self.lower.derivative(rl)
        A = np.eye(NX)
        A[2, 2] += d * du
        A[3, 3] += d * dl
        B = np.array([
            [math.cos(phi), -d * math.sin(phi)],
            [math.sin(phi), d * math.cos(phi)],
            [self.upper(ru), -d * du],
            [self.lower(rl), -d * dl],
            [1.0, 0.0],
        ])
        return A, B

    def rollout(self, x0: np.ndarray, controls: np.ndarray) -> np.ndarray:
        states = np.empty((len(controls) + 1, NX))
        states[0] = x0
        for i, c in enumerate(controls):
            states[i + 1] = self.step(states[i], c)
        return states


def box_qp(
    H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray, x0: np.ndarray,
    iterations: int = 100, tol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimises 0.5 x'Hx + g'x over lower <= x <= upper by projected Newton.
    Returns (x, free) where `free` marks the coordinates not held at a bound. H must be
    positive definite."""
    x = np.clip(x0, lower, upper)
    free = np.ones(len(x), bool)
    for _ in range(iterations):
        grad = H @ x + g
        clamped = ((x <= lower) & (grad > 0)) | ((x >= upper) & (grad < 0))
        free = ~clamped
        if not free.any():
            break
        step = np.zeros_like(x)
        step[free] = -np.linalg.solve(H[np.ix_(free, free)], grad[free])
        value = 0.5 * x @ H @ x + g @ x
        t, moved = 1.0, False
        while t > 1e-8:
            candidate = np.clip(x + t * step, lower, upper)
            if 0.5 * candidate @ H @ candidate + g @ candidate <= value + 0.1 * grad @ (
                candidate - x
            ):
                moved = True
                break
            t *= 0.5
        if not moved or np.max(np.abs(candidate - x)) < tol:
            x = candidate if moved else x
            break
        x = candidate
    grad = H @ x + g
    free = ~(((x <= lower) & (grad > 0)) | ((x >= upper) & (grad < 0)))
    return x, free


@dataclass
class DdpResult:
    """The optimised pulls and what they are predicted to do."""

    states: np.ndarray  # (N+1, 5)
    controls: np.ndarray  # (N, 2)
    cost: float
    costs: list[float]  # cost after each iteration (non-increasing)
    iterations: int
    converged: bool


def _backward(dyn, cost, states, controls, target, lower, upper, mu):
    _, Vx, Vxx = cost.value_and_derivatives(states[-1], target)
    N = len(controls)
    ks, Ks = np.zeros((N, NU)), np.zeros((N, NU, NX))
    expected = 0.0
    for i in reversed(range(N)):
        A, B = dyn.jacobians(states[i], controls[i])
        Qx, Qu = A.T @ Vx, B.T @ Vx
        Qxx, Qux = A.T @ Vxx @ A, B.T @ Vxx @ A
        Quu = B.T @ Vxx @ B + mu * np.eye(NU)
        du, free = box_qp(Quu, Qu, lower - controls[i], upper - controls[i], ks[i])
        K = np.zeros((NU, NX))
        if free.any():
            K[free] = -np.linalg.solve(Quu[np.ix_(free, free)], Qux[free])
        ks[i], Ks[i] = du, K
        expected += du @ Qu + 0.5 * du @ Quu @ du
        Vx = Qx + K.T @ Quu @ du + K.T @ Qu + Qux.T @ du
        Vxx = Qxx + K.T @ Quu @ K + K.T @ Qux + Qux.T @ K
        Vxx = 0.5 * (Vxx + Vxx.T)
    return ks, Ks, expected


def _forward(dyn, states, controls, ks, Ks, step, lower, upper):
    new_states = np.empty_like(states)
    new_controls = np.empty_like(controls)
    new_states[0] = states[0]
    for i in range(len(controls)):
        c = controls[i] + step * ks[i] + Ks[i] @ (new_states[i] - states[i])
        new_controls[i] = np.clip(c, lower, upper)
        new_states[i + 1] = dyn.step(new_states[i], new_controls[i])
    return new_states, new_controls


def optimize_pull(
    dyn: PullDynamics, cost: PullCost, x0: np.ndarray, controls: np.ndarray,
    target: np.ndarray, lower: np.ndarray, upper: np.ndarray,
    iterations: int = 300, tol: float = 1e-3, window: int = 10,
) -> DdpResult:
    """Control-limited DDP from the initial `controls` (N, 2) within [lower, upper]; stops
    after `iterations` or when `window` accepted steps improve the cost by under `tol`
    (relative)."""
    controls = np.clip(np.asarray(controls, float), lower, upper)
    states = dyn.rollout(np.asarray(x0, float), controls)
    value = cost.value_and_derivatives(states[-1], target)[0]
    costs, mu, converged, done = [value], 1e-6, False, 0
    while done < iterations:
        done += 1
        ks, Ks, expected = _backward(dyn, cost, states, controls, target, lower, upper, mu)
        accepted = False
        for step in (1.0, 0.5, 0.25, 0.1, 0.03, 0.01):
            trial_states, trial_controls = _forward(dyn, states, controls, ks, Ks, step,
                                                    lower, upper)
            trial = cost.value_and_derivatives(trial_states[-1], target)[0]
            if trial < value:
                accepted = True
                break
        if not accepted:
            mu *= 10.0
            if mu > 1e8:
                converged = True
                break
            continue
        states, controls, value = trial_states, trial_controls, trial
        costs.append(value)
        mu = max(mu / 4.0, 1e-9)
        # Converged when the last `window` accepted steps together gained under tol.
        recent = costs[-window - 1] - value if len(costs) > window else math.inf
        if recent < tol * max(1.0, abs(value)) or abs(expected) < 1e-12:
            converged = True
            break
    return DdpResult(states, controls, value, costs, done, converged)
