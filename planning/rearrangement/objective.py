"""The cost-to-goal of a state: a sum of goal terms (eqs. 3.2 and 3.4) and the goal test."""

import dataclasses as dc

import numpy as np

from planning.rearrangement.distance import linear_assignment, weighted_distances

EUCLIDEAN = "euclidean"
ASSIGNMENT = "assignment"


@dc.dataclass(frozen=True)
class Term:
    """One goal term over a set of objects.

    `euclidean` (eq. 3.2): object objects[i] goes to goals[i]. `assignment` (eqs. 3.3-3.4): the
    objects are identical and go to the goals in the permutation of least total distance.
    """

    kind: str
    objects: np.ndarray  # (k,) object indices
    goals: np.ndarray  # (k, 3) goal poses
    weights: np.ndarray  # (3,) weights of x, y, theta
    tolerance: float  # an object is at its goal when its distance is at most this
    # Added to the cost for each object farther than `tolerance` from its goal (0: the
    # thesis' Dist(x)). Closed-loop execution only: it makes the planner count blocks at
    # goal as well as distances (systems/rearrangement, execution.miss_penalty).
    penalty: float = 0.0


@dc.dataclass(frozen=True)
class Evaluation:
    """The cost of one state and, per object, its distance, assigned goal and goal test."""

    cost: float
    distances: np.ndarray  # (n,)
    goals: np.ndarray  # (n, 3) each object's goal (its assigned one for assignment terms)
    at_goal: np.ndarray  # (n,) bool: distance <= tolerance (thesis 3.4.1, ||p - g|| <= delta)

    @property
    def success(self) -> bool:
        """Terminal(x): every object is at its goal."""
        return bool(np.all(self.at_goal))


@dc.dataclass(frozen=True)
class Objective:
    """Dist(x) = the sum of the terms' distances (eq. 3.4 sums assignment terms over classes),
    plus each term's `penalty` per object not at its goal (0 in the thesis)."""

    terms: tuple[Term, ...]
    symmetry: np.ndarray  # (n,) radial symmetries of the objects

    def evaluate(self, poses: np.ndarray) -> Evaluation:
        """Cost, per-object distances, goals and goal test of the state `poses` (n x 3)."""
        n = len(self.symmetry)
        distances, goals = np.zeros(n), np.zeros((n, 3))
        tolerance, penalty = np.full(n, np.inf), np.zeros(n)
        for term in self.terms:
            p, m = poses[term.objects], self.symmetry[term.objects]
            if term.kind == ASSIGNMENT:
                assigned, d = linear_assignment(p, term.goals, term.weights, m)
                goals[term.objects] = term.goals[assigned]
            else:
                d = weighted_distances(p, term.goals, term.weights, m)
                goals[term.objects] = term.goals
            distances[term.objects] = d
            tolerance[term.objects] = term.tolerance
            penalty[term.objects] = term.penalty
        at_goal = distances <= tolerance
        cost = float(distances.sum() + penalty[~at_goal].sum())
        return Evaluation(cost, distances, goals, at_goal)

    def cost(self, poses: np.ndarray) -> float:
        """Dist(x) of one state."""
        return self.evaluate(poses).cost

    def costs(self, states: np.ndarray) -> np.ndarray:
        """Dist(x) of each state of a (k, n, 3) trajectory, for the steering function. Within
        one trajectory, identical objects keep the assignment that is optimal for its first
        state: that cost is exact at the first state and never below the exact one elsewhere,
        so a state chosen by it is never worse than the first. (An exact assignment per state
        would cost one Jonker-Volgenant solve per recorded step.) A term's miss penalty is
        counted under the same assignment; the rollout evaluates the chosen state exactly."""
        states = np.asarray(states)
        goals = self.evaluate(states[0]).goals
        total = np.zeros(len(states))
        for t in self.terms:
            d = weighted_distances(states[:, t.objects], goals[t.objects], t.weights,
                                   self.symmetry[t.objects])
            total += d.sum(axis=1)
            if t.penalty:
                total += t.penalty * np.count_nonzero(d > t.tolerance, axis=1)
        return total
