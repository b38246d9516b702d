"""The thesis' numbers, the one source for the benchmarks' tables and `primitives report`.

Each constant is a table or statement of the thesis "Robotic Manipulation Primitives" as the
benchmark that reproduces it compares against it (see the README's "Results against the
thesis" for the protocols).
"""

from __future__ import annotations

# Table 2.1 (line ~450 of the thesis text): distance to convergence (m) of the bounds,
# {(set, bound): ((upper mean, std), (lower mean, std))}. The MIT row is 10 objects.
TABLE_2_1 = {
    ("MIT", "exact"): ((0.670, 0.141), (0.172, 0.047)),
    ("MIT", "exact-50"): ((0.362, 0.073), (0.243, 0.053)),
    ("MIT", "peshkin"): ((1.354, 0.501), (0.162, 0.041)),
    ("Bipod", "exact"): ((0.762, 0.210), (0.516, 0.218)),
    ("Bipod", "exact-50"): ((0.692, 0.213), (0.574, 0.216)),
    ("Bipod", "peshkin"): ((0.899, 0.239), (0.273, 0.095)),
    ("Tripod", "exact"): ((0.765, 0.133), (0.522, 0.162)),
    ("Tripod", "exact-50"): ((0.688, 0.143), (0.576, 0.157)),
    ("Tripod", "peshkin"): ((1.180, 0.244), (0.340, 0.108)),
    ("Quadrapod", "exact"): ((0.880, 0.120), (0.417, 0.099)),
    ("Quadrapod", "exact-50"): ((0.749, 0.114), (0.489, 0.098)),
    ("Quadrapod", "peshkin"): ((1.207, 0.235), (0.329, 0.096)),
}

# Section 2.6.2, the ABB pulling experiment (hardware): errors (mean, std) and trial counts.
PULLING_EXPERIMENT = {"position_error_mm": (4.00, 3.02), "orientation_error_deg": (4.35, 3.14),
                      "trials": 80, "discarded": 4}

# Tables 3.2 (ILS) and 3.3 (epsilon-greedy): (% objects at goal, success %, +- %).
TABLES_3_2_3_3 = {
    "ils": {"singulate": (99.73, 95, 2), "separate": (100, 100, 0), "character": (99.42, 96, 2),
            "sorting-24": (99.66, 97, 2), "sorting-100": (100, 100, 0)},
    "egreedy": {"singulate": (99.81, 96, 2), "separate": (100, 100, 0),
                "character": (90.56, 54, 5), "sorting-24": (95.585, 89, 3),
                "sorting-100": (96.7, 60, 5)},
}
# The thesis' trial counts of Tables 3.2 and 3.3.
TABLES_3_2_3_3_TRIALS = {"singulate": 100, "separate": 100, "character": 100,
                         "sorting-24": 100, "sorting-100": 10}

# Table 3.4 (hardware, epsilon-greedy, 5 trials each): (% objects at goal, successes).
TABLE_3_4 = {"sorting-32": (100.0, 5), "word-icra": (98.75, 3)}
TABLE_3_4_TRIALS = 5

# Table 4.1 (ms, C++ on a 16-thread i7-7820X): cs-modes (convex hull), ss-modes by zonotope,
# ss-modes by the partial arrangement.
TABLE_4_1_MS = {
    "Box-1": (0.3, 18.5, 0.6),
    "Box-2": (0.7, 83.0, 4.8),
    "Box-3": (2.5, 191.8, 42.5),
    "Quadruped": (0.4, 106582.2, 26.0),
    "Arm-Box": (0.5, 629.1, 9.8),
    "Humanoid": (0.4, 107764.0, 37.4),
}

# Figure 5-2 / section 5.6.1 (L1635): the adjacent-mode search is "around 3x faster" than the
# full-mode search, with "no difference in optimal cost".
FIGURE_5_2 = {"speedup": 3.0, "same_best_cost": 1.0}

# Sections 5.6.3-5.6.5 (L1709-1730): Maze 27 of 31 solved, median 127.15 s over the
# successes; Narrow Passage 14.95 s (one run); Lift and Flip 30 of 30, mean 5.43 s.
PRIMITIVES_2D = {"maze": {"successes": 27, "trials": 31, "median_seconds": 127.15},
                 "narrow-passage": {"successes": 1, "trials": 1, "median_seconds": 14.95},
                 "lift-and-flip": {"successes": 30, "trials": 30, "mean_seconds": 5.43}}
