"""Tag images and their geometry.

A tag image is the family's code in a square of `cells` x `cells` cells: the data bits,
a black border of one cell and a white border of one cell (tag36h11: 6 + 2 + 2 = 10
cells, the black square 8). The images come from OpenCV's aruco dictionaries, whose
AprilTag markers are the AprilTag canonical images rotated by 180 degrees (so they are
rotated back here: a detector then reads the id at the yaw the tag is drawn at).
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np


@dc.dataclass(frozen=True)
class Family:
    name: str
    # Data bits on a side; the image has data + 4 cells (black and white border).
    data_cells: int
    # Number of codes in the family.
    size: int
    # OpenCV's aruco dictionary of the family.
    aruco: str

    @property
    def cells(self) -> int:
        """Cells on a side of the whole image (white border included)."""
        return self.data_cells + 4

    @property
    def black_fraction(self) -> float:
        """Edge of the black square (AprilTag's `tag_size`) over the whole image's edge."""
        return (self.data_cells + 2) / self.cells


FAMILIES = {
    "tag36h11": Family("tag36h11", 6, 587, "DICT_APRILTAG_36h11"),
    "tag25h9": Family("tag25h9", 5, 35, "DICT_APRILTAG_25h9"),
    "tag16h5": Family("tag16h5", 4, 30, "DICT_APRILTAG_16h5"),
}


def tag_image(family: str, tag_id: int, cell_pixels: int = 32) -> np.ndarray:
    """The uint8 image (0 black, 255 white) of tag `tag_id` of `family`, white border
    included, `cell_pixels` pixels a cell, upright as AprilTag draws it: its first row
    is the tag's top (the tag frame's -y side), its first column the tag's left (-x)."""
    import cv2

    f = FAMILIES[family]
    if not 0 <= tag_id < f.size:
        raise ValueError(f"{family} has ids 0..{f.size - 1}, got {tag_id}")
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, f.aruco))
    inner = cv2.aruco.generateImageMarker(dictionary, tag_id, (f.data_cells + 2) * cell_pixels,
                                          borderBits=1)
    image = cv2.copyMakeBorder(inner, cell_pixels, cell_pixels, cell_pixels, cell_pixels,
                               cv2.BORDER_CONSTANT, value=255)
    return cv2.rotate(image, cv2.ROTATE_180)


def write_tag_png(family: str, tag_id: int, folder: Path, cell_pixels: int = 32) -> Path:
    """Writes tag `tag_id`'s image to `folder/<family>_<id>.png` (for a render texture)."""
    import cv2

    path = Path(folder) / f"{family}_{tag_id:03d}.png"
    if not cv2.imwrite(str(path), tag_image(family, tag_id, cell_pixels)):
        raise OSError(f"cannot write {path}")
    return path


def corner_points(tag_size: float) -> np.ndarray:
    """(4, 2) corners of the black square in the tag frame (x right, y down, z into the
    tag), in the order AprilTag reports `corners`: (-s/2, s/2), (s/2, s/2), (s/2, -s/2),
    (-s/2, -s/2)."""
    h = tag_size / 2
    return np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
