"""Algorithms of the thesis, as plain functions and dataclasses on numpy arrays.

No Systems, no I/O, no Meshcat: one subpackage per capability (`pulling`,
`rearrangement`, `contact_modes`, `primitives`) and shared `geometry`.
"""
