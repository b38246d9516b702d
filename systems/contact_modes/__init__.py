"""Contact-mode enumeration (thesis chapter 4) from scene files: `primitives modes`, its
scene files (points, raw rows or Drake models) and the Meshcat replay of the modes."""
