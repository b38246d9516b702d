"""The Table 4.1 models: DoFs and contacts, methods agree, samples realise their modes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmarks import contact_modes as bench
from planning.contact_modes import brute_force_modes, enumerate_modes
from systems.contact_modes.scene_files import SCENES_DIR, load_scene, scene_rows
from tests.planning.contact_modes.contact_mode_scenes import mode_set, realized_tokens


def rows_of(name: str, k: int | None = None):
    path = SCENES_DIR / f"{name}.yaml"
    return scene_rows(load_scene(path), path, k).rows


@pytest.mark.parametrize(("name", "d", "n", "n_modes"),
                         [("quadruped", 18, 4, 10_000), ("arm_box", 13, 5, 1960),
                          ("humanoid", 24, 4, 2116)])
def test_models_and_methods(name, d, n, n_modes):
    rows = rows_of(name)
    assert (rows.dimension, rows.n_contacts) == (d, n)
    assert np.all(rows.gap == 0)
    lat = enumerate_modes(rows)
    assert len(lat) == n_modes
    assert mode_set(enumerate_modes(rows, method="zonotope")) == mode_set(lat)
    pick = np.random.default_rng(0).choice(len(lat), min(len(lat), 300), replace=False)
    for m in pick:
        assert realized_tokens(rows, lat.samples[m]) == lat.tokens(m)


def test_humanoid_one_tangent_plane_brute_force():
    rows = rows_of("humanoid", k=1)
    assert mode_set(brute_force_modes(rows)) == mode_set(enumerate_modes(rows))


def test_benchmark_case_and_table(tmp_path):
    result = bench.run_case("Box-1", cap=30.0, budget=0.01)
    assert (result["d"], result["contacts"], result["cs_modes"], result["modes"]) == (6, 4, 10, 196)
    assert result["zonotope_ms"] is not None and result["ratio_partial"] > 0
    assert "Box-1" in bench.table([result])
    json.dumps(result)
