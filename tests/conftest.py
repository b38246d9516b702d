"""Shared fixtures: scenario files written into a temporary folder."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from systems.paths import DEFAULT_SCENARIO, SCENARIOS_DIR


@pytest.fixture
def write_scenario(tmp_path: Path) -> Callable[..., Path]:
    """Writes YAML text (dedented) to tmp_path/<name>; `{default}` and `{straight}` stand
    for the paths of scenarios/default.yaml and straight_pull.yaml, for base files."""

    def write(text: str, name: str = "scenario.yaml") -> Path:
        path = tmp_path / name
        text = textwrap.dedent(text).replace("{default}", str(DEFAULT_SCENARIO))
        path.write_text(text.replace("{straight}", str(SCENARIOS_DIR / "straight_pull.yaml")))
        return path

    return write
