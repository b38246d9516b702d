"""Contact-mode enumeration of thesis chapter 4 (pure numpy/scipy, no Drake)."""

from planning.contact_modes.brute_force import brute_force_cs_modes, brute_force_modes
from planning.contact_modes.enumerate import CsModes, enumerate_cs_modes, enumerate_modes, lift
from planning.contact_modes.lattice import ModeLattice
from planning.contact_modes.rows import ContactRows, contact_rows_from_points

__all__ = [
    "ContactRows",
    "CsModes",
    "ModeLattice",
    "brute_force_cs_modes",
    "brute_force_modes",
    "contact_rows_from_points",
    "enumerate_cs_modes",
    "enumerate_modes",
    "lift",
]
