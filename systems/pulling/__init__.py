"""Pulling (thesis chapter 2) as Drake Systems: the ABB station with its pose source, the
pulling controller and the planned pull, the scenario file and the run."""
