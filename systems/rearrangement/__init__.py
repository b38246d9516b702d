"""Closed-loop push rearrangement (thesis chapter 3) in Drake: problem files, the block world
with the fence on a gantry, the replanning controller, the scenario file and the run; and
`primitives rearrange` (planning only)."""
