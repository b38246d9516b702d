"""The block font of the Character and Word-IcRa problems (thesis 3.6.1 and 3.6.3).

The thesis does not give its font. This one draws each letter on a grid of cells, one block
per filled cell: capitals are 3 cells wide and 5 tall (M and W 5 wide, N 4 wide, I a single
column), which gives 5 (I) to 13 (M, W) blocks per letter, within the thesis' "3 to 13". The
Word-IcRa glyphs are drawn to use exactly the thesis' 9 blue, 6 yellow, 10 red and 7 green
blocks (a serif I, a 2 x 4 c, the R of the capitals and a 4 x 3 a). Rows are listed top first;
'#' is a block.
"""

import numpy as np

CAPITALS: dict[str, tuple[str, ...]] = {
    "A": (".#.", "#.#", "###", "#.#", "#.#"),
    "B": ("##.", "#.#", "##.", "#.#", "##."),
    "C": (".##", "#..", "#..", "#..", ".##"),
    "D": ("##.", "#.#", "#.#", "#.#", "##."),
    "E": ("###", "#..", "##.", "#..", "###"),
    "F": ("###", "#..", "##.", "#..", "#.."),
    "G": (".##", "#..", "#.#", "#.#", ".##"),
    "H": ("#.#", "#.#", "###", "#.#", "#.#"),
    "I": ("#", "#", "#", "#", "#"),
    "J": ("..#", "..#", "..#", "#.#", ".#."),
    "K": ("#.#", "#.#", "##.", "#.#", "#.#"),
    "L": ("#..", "#..", "#..", "#..", "###"),
    "M": ("#...#", "##.##", "#.#.#", "#...#", "#...#"),
    "N": ("#..#", "##.#", "#.##", "#..#", "#..#"),
    "O": (".#.", "#.#", "#.#", "#.#", ".#."),
    "P": ("##.", "#.#", "##.", "#..", "#.."),
    "Q": (".#.", "#.#", "#.#", "##.", ".##"),
    "R": ("##.", "#.#", "##.", "#.#", "#.#"),
    "S": (".##", "#..", ".#.", "..#", "##."),
    "T": ("###", ".#.", ".#.", ".#.", ".#."),
    "U": ("#.#", "#.#", "#.#", "#.#", "###"),
    "V": ("#.#", "#.#", "#.#", "#.#", ".#."),
    "W": ("#...#", "#...#", "#.#.#", "##.##", "#...#"),
    "X": ("#.#", "#.#", ".#.", "#.#", "#.#"),
    "Y": ("#.#", "#.#", ".#.", ".#.", ".#."),
    "Z": ("###", "..#", ".#.", "#..", "###"),
}

WORD_ICRA: tuple[tuple[str, ...], ...] = (
    ("###", ".#.", ".#.", ".#.", "###"),  # I: 9 blocks
    ("##", "#.", "#.", "##"),  # c: 6 blocks
    CAPITALS["R"],  # R: 10 blocks
    (".##.", "#.#.", ".###"),  # a: 7 blocks
)


def glyph_cells(glyph: tuple[str, ...]) -> np.ndarray:
    """(k, 2) (column, row-from-bottom) of the filled cells of `glyph`, top row first."""
    height = len(glyph)
    return np.array([(c, height - 1 - r) for r, row in enumerate(glyph)
                     for c, ch in enumerate(row) if ch == "#"], dtype=float)


def glyph_goals(glyph: tuple[str, ...], pitch: float, center: np.ndarray) -> np.ndarray:
    """(k, 3) goal poses of the blocks of `glyph` with cell spacing `pitch`, the glyph's
    bounding box centred on `center`, blocks axis-aligned."""
    cells = glyph_cells(glyph)
    size = np.array([max(len(r) for r in glyph), len(glyph)], dtype=float)
    xy = (cells - (size - 1) / 2) * pitch + np.asarray(center, dtype=float)
    return np.column_stack([xy, np.zeros(len(xy))])


def word_goals(glyphs: tuple[tuple[str, ...], ...], pitch: float, spacing: float,
               center: np.ndarray) -> list[np.ndarray]:
    """Goal poses of each glyph of a word set on a common baseline, `spacing` between the
    centres of one glyph's last column and the next glyph's first, centred on `center`."""
    widths = [max(len(r) for r in g) for g in glyphs]
    lefts = np.cumsum([0.0] + [(w - 1) * pitch + spacing for w in widths[:-1]])
    span = lefts[-1] + (widths[-1] - 1) * pitch
    height = max(len(g) for g in glyphs)
    out = []
    for glyph, left in zip(glyphs, lefts, strict=True):
        xy = glyph_cells(glyph) * pitch + [left - span / 2, -(height - 1) * pitch / 2]
        out.append(np.column_stack([xy + np.asarray(center, float), np.zeros(len(xy))]))
    return out
