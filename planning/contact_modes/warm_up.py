"""Compiles the numba kernels of the contact-mode enumeration ahead of their first use.

numba compiles `@njit(cache=True)` kernels on first call (about 50 s for all of them) and
caches them next to their sources; `make install` calls `compile_kernels` once so that the
first enumeration a user runs loads them from the cache instead (about 0.5 s).
"""

import numpy as np

from planning.contact_modes.enumerate import enumerate_cs_modes, enumerate_modes
from planning.contact_modes.rows import ContactRows


def warm_up_rows() -> ContactRows:
    """A small scene that reaches every compiled kernel: two independent contacts (two
    matroid components, so the product of their modes is taken), one with a gap (the
    lifting of section 4.7), two tangent directions each."""
    eye = np.eye(6)
    normal = np.array([eye[0], eye[1]])
    tangent = np.array([[eye[2], eye[4]], [eye[3], eye[5]]])
    return ContactRows(normal, tangent, np.array([0.0, 0.5]))


def compile_kernels() -> tuple[int, int]:
    """Runs the compiled cs-mode and partial enumerations once on `warm_up_rows` (compiling
    or loading every kernel); returns (cs-modes, modes) of that scene."""
    rows = warm_up_rows()
    no_gap = ContactRows(rows.normal, rows.tangent)
    enumerate_cs_modes(no_gap)
    enumerate_modes(no_gap, method="partial")
    return len(enumerate_cs_modes(rows)), len(enumerate_modes(rows, method="partial"))


if __name__ == "__main__":
    compile_kernels()
