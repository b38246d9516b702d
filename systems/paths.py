"""Where the repository's files live: scenarios, models, benchmarks, the default run folder."""

from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENARIOS_DIR = REPO / "scenarios"
MODELS_DIR = REPO / "models"
BENCHMARKS_DIR = REPO / "benchmarks"
DEFAULT_SCENARIO = SCENARIOS_DIR / "default.yaml"
