"""Writes the shipped rearrangement problem files (thesis 3.6.1 and 3.6.3) into this folder.

    python scenarios/rearrangement/generate.py

The files are committed; rerun this after changing the font or the parameters. Numbers are the
thesis' (chapter 3); choices the thesis leaves open are said in each file's header.
"""

from pathlib import Path

import numpy as np

from planning.rearrangement.font import CAPITALS, WORD_ICRA, glyph_goals, word_goals

HERE = Path(__file__).resolve().parent
QUADRANTS = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
COLORS = ["red", "blue", "yellow", "green"]
CHARACTER_PITCH = 5.0  # 4 x 4 blocks with gaps of 1, twice the pusher's depth
ICRA_PITCH, ICRA_SPACING = 0.030, 0.036  # metres: 25.4 mm blocks, 4.6 mm gaps


def _pose(p: np.ndarray | tuple) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in p) + "]"


def _poses(poses: np.ndarray, indent: str) -> str:
    return "".join(f"\n{indent}- {_pose(p)}" for p in poses)


def _planner(method: str, d_g: float, d_r: float, greedy: float, limit: float,
             stuck: int = 0) -> str:
    stuck_line = f"  stuck_samples: {stuck}\n" if stuck else ""
    return (f"planner:\n  method: {method}\n  velocity_set: nesw\n"
            f"  greedy_distance: {d_g:g}\n  random_distance: {d_r:g}\n"
            f"  greedy_probability: {greedy:g}\n  temperature: 1.7\n  search_length: 10\n"
            f"  time_limit: {limit:g}\n" + stuck_line)


def _group(name: str, color: str, count: int, size: float = 4.0) -> str:
    return (f"  - name: {name}\n    color: {color}\n    size: [{size:g}, {size:g}]\n"
            f"    symmetry: 4\n    count: {count}\n")


def _term(kind: str, cls: str, goals: np.ndarray, weights: str, tol: float, extra: str = ""
          ) -> str:
    return (f"  - kind: {kind}\n    object_class: {cls}\n{extra}    weights: {weights}\n"
            f"    tolerance: {tol:g}\n    goals:{_poses(goals, '      ')}\n")


def _sorting(name: str, count: int, size: float, half: float, d_g: float, d_r: float,
             greedy: float, limit: float) -> str:
    inner = size - 4.0
    groups = "".join(_group(c, c, count) for c in COLORS)
    terms = "".join(_term("euclidean", c, np.array([[q[0] * half, q[1] * half, 0.0]]),
                          "[1, 1, 0]", half) for c, q in zip(COLORS, QUADRANTS, strict=True))
    pf = 4 * count * 16 / inner**2
    return (f"# Sorting-{4 * count} (thesis 3.6.1): 4 colours of {count} blocks, each colour to "
            f"its quadrant centre\n# [+-{half:g}, +-{half:g}] within {half:g}; packing factor "
            f"{pf:.2f} of the {inner:g} x {inner:g} in-bounds area.\n"
            f"name: {name}\ndescription: Sort {4 * count} blocks by colour into the four "
            f"quadrants (thesis 3.6.1).\nworkspace:\n  size: [{size:g}, {size:g}]\n"
            f"  margin: 2\nobjects:\n{groups}initial:\n  kind: random\n  seed: 0\n"
            f"pusher:\n  size: [0.5, 3]\ngoals:\n{terms}"
            + _planner("ils", d_g, d_r, greedy, limit))


def singulate() -> str:
    """Singulate (thesis 3.6.1)."""
    corners = np.array([[9 * a, 9 * b, 0.0] for a, b in QUADRANTS])
    target = _term("euclidean", "block", np.zeros((1, 3)), "[1, 1, 0]", 0.5,
                   "    count: 1\n    nearest_to: [0, 0]\n")
    others = _term("assignment", "block", corners, "[1, 1, 0]", 9)
    return ("# Singulate (thesis 3.6.1): the block nearest the centre to [0, 0] within 0.5, the\n"
            "# 32 others assigned to the quadrant centres [+-9, +-9] (each taken by 8) within 9;\n"
            "# packing factor 33 * 16 / 36^2 = 0.41 of the in-bounds area.\n"
            "name: singulate\ndescription: Singulate the block nearest the centre from 32 others "
            "(thesis 3.6.1).\nworkspace:\n  size: [40, 40]\n  margin: 2\nobjects:\n"
            + _group("block", "gray", 33) + "initial:\n  kind: random\n  seed: 0\n"
            "pusher:\n  size: [0.5, 3]\ngoals:\n" + target + others
            + _planner("ils", 20, 8, 0.85, 20))


def separate() -> str:
    """Separate (thesis 3.6.1)."""
    grid = np.array([[15 - 7.5 * i, 15 - 7.5 * j, 0.0] for i in range(5) for j in range(5)])
    return ("# Separate (thesis 3.6.1): 25 blocks to the 5 x 5 grid [15 - 7.5 i, 15 - 7.5 j] by\n"
            "# linear assignment, within 0.1; the 0.5 x 0.5 pusher; packing factor 0.31.\n"
            "name: separate\ndescription: Separate 25 blocks into a 5 x 5 grid "
            "(thesis 3.6.1).\nworkspace:\n  size: [40, 40]\n  margin: 2\nobjects:\n"
            + _group("block", "gray", 25) + "initial:\n  kind: random\n  seed: 0\n"
            "pusher:\n  size: [0.5, 0.5]\ngoals:\n"
            + _term("assignment", "block", grid, "[1, 1, 0]", 0.1)
            + _planner("ils", 20, 4, 0.999, 20))


def character(letter: str) -> str:
    """Character `letter` (thesis 3.6.1), drawn with planning/rearrangement/font.py."""
    glyph = CAPITALS[letter]
    goals = glyph_goals(glyph, CHARACTER_PITCH, np.zeros(2))
    art = "".join(f"#   {row.replace('.', ' ').replace('#', 'o')}\n" for row in glyph)
    return (f"# Character {letter} (thesis 3.6.1): {len(goals)} blocks to the cells of the "
            f"letter (font:\n# planning/rearrangement/font.py, cell pitch {CHARACTER_PITCH:g}) "
            "by linear assignment,\n# weights [1, 1, 5], within 0.1.\n" + art +
            f"name: character-{letter.lower()}\ndescription: Arrange {len(goals)} blocks into "
            f"the letter {letter} (thesis 3.6.1).\nworkspace:\n  size: [40, 40]\n  margin: 2\n"
            "objects:\n" + _group("block", "gray", len(goals))
            + "initial:\n  kind: random\n  seed: 0\npusher:\n  size: [0.5, 3]\ngoals:\n"
            + _term("assignment", "block", goals, "[1, 1, 5]", 0.1)
            + _planner("ils", 20, 4, 0.999, 20))


PHYSICAL_WORKSPACE = ("workspace:\n  center: [0, -0.495]\n  size: [0.42, 0.31]\n"
                      "  margin: 0.02\n")
PHYSICAL_PUSHER = "pusher:\n  size: [0.003, 0.01905]\n"


def sorting_32() -> str:
    """Sorting-32 (thesis 3.6.3), in metres."""
    groups = "".join(_group(c, c, 8, 0.0254) for c in COLORS)
    terms = "".join(_term("euclidean", c, np.array([[0.095 * a, -0.495 + 0.0675 * b, 0.0]]),
                          "[1, 1, 0]", 0.06) for c, (a, b) in zip(COLORS, QUADRANTS, strict=True))
    return ("# Sorting-32 (thesis 3.6.3), metres: 4 colours of 8 blocks of 25.4 mm in the\n"
            "# 420 x 310 mm workspace (20 mm out-of-bounds band), each colour to its goal\n"
            "# [+-95 mm, -495 mm +-67.5 mm] within 60 mm; 19.05 mm fence (its 3 mm depth is\n"
            "# not in the thesis). 'Adversarially packed' start: the 32 blocks in a shuffled\n"
            "# 8 x 4 grid at 26 mm pitch in the middle. Packing factor 0.20.\n"
            "name: sorting-32\ndescription: Sort 32 blocks by colour, the physical problem "
            "(thesis 3.6.3).\n" + PHYSICAL_WORKSPACE + "objects:\n" + groups
            + "initial:\n  kind: grid\n  seed: 0\n  columns: 8\n  pitch: 0.026\n"
            + PHYSICAL_PUSHER + "goals:\n" + terms
            + _planner("egreedy", 0.1, 0.05, 0.75, 1800))


def word_icra() -> str:
    """Word-IcRa (thesis 3.6.3), in metres."""
    letters = [("I", "blue", 9), ("c", "yellow", 6), ("R", "red", 10), ("a", "green", 7)]
    goals = word_goals(WORD_ICRA, ICRA_PITCH, ICRA_SPACING, np.array([0.0, -0.495]))
    groups = "".join(_group(f"letter-{ch}", c, n, 0.0254) for ch, c, n in letters)
    terms = "".join(_term("assignment", f"letter-{ch}", g, "[1, 1, 0.03175]", 0.003)
                    for (ch, _, _), g in zip(letters, goals, strict=True))
    return ("# Word-IcRa (thesis 3.6.3), metres: 9 blue, 6 yellow, 10 red and 7 green blocks of\n"
            "# 25.4 mm into the letters I, c, R, a (font: planning/rearrangement/font.py, pitch\n"
            "# 30 mm) by linear assignment per letter, weights [1, 1, 31.75 mm], within 3 mm.\n"
            "# Random start (seed 0), packing factor 0.20.\n"
            "name: word-icra\ndescription: Arrange 32 blocks into the word IcRa, the physical "
            "problem (thesis 3.6.3).\n" + PHYSICAL_WORKSPACE + "objects:\n" + groups
            + "initial:\n  kind: random\n  seed: 0\n" + PHYSICAL_PUSHER + "goals:\n" + terms
            + _planner("egreedy", 0.1, 0.025, 0.9999, 1800, stuck=20))


def main() -> None:
    """Writes every problem file."""
    files = {"singulate": singulate(), "separate": separate(),
             "sorting-24": _sorting("sorting-24", 6, 40, 9, 20, 4, 0.85, 30),
             "sorting-100": _sorting("sorting-100", 25, 125, 30.25, 50, 25, 0.75, 600),
             "sorting-32": sorting_32(), "word-icra": word_icra()}
    files.update({f"character-{c.lower()}": character(c) for c in CAPITALS})
    for name, text in files.items():
        (HERE / f"{name}.yaml").write_text(text)
    print(f"wrote {len(files)} problem files to {HERE}")


if __name__ == "__main__":
    main()
