"""The benchmarks of the thesis' tables: each module a script (`primitives bench NAME`) whose
trials run through `systems.sweep`; `thesis_numbers` holds the thesis' numbers they and the
report (`primitives report`) compare against."""
