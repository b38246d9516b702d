"""Drake LeafSystems that wrap planners and controllers, and the Diagram builders that
assemble a scenario; `systems.cli` is the `primitives` command."""
