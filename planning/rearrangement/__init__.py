"""Large-scale push rearrangement (thesis chapter 3): problem files, distance functions
(eqs. 3.2-3.4), object-centric action sampling, the steering function (eq. 3.1), epsilon-greedy
rollouts, annealing local search (Algorithm 3) and Iterated Local Search (Algorithm 2), on a
Box2D rollout simulator.

Entry points: `loader.load_problem`, `instance.make_instance`, `planner.plan`.
"""
