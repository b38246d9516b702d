"""Shared fixtures: scenario files written into a temporary folder."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

from systems.scenario import DEFAULT_SCENARIO


@pytest.fixture
def write_scenario(tmp_path: Path) -> Callable[..., Path]:
    """Writes YAML text (dedented) to tmp_path/<name>; `{default}` stands for the path of
    scenarios/default.yaml, for files that use it as their base."""

    def write(text: str, name: str = "scenario.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text).replace("{default}", str(DEFAULT_SCENARIO)))
        return path

    return write
