"""Devices add themselves: the station asks each configured device to add itself and never
names a device type, and one `random_seed` seeds every stochastic device without a seed."""

from __future__ import annotations

import ast
import dataclasses as dc

import pytest

from hardware.arm_driver import SimAbbDriver
from systems.paths import REPO, SCENARIOS_DIR
from systems.pulling.scenario import load_scenario
from systems.pulling.station import build_station


@dc.dataclass
class RecordingAbbDriver(SimAbbDriver):
    """A stand-in for a new driver: the simulated one, recording that it was asked."""

    calls: list = dc.field(default_factory=list)

    def prepare(self, plant) -> None:
        self.calls.append("prepare")
        super().prepare(plant)

    def add_to(self, builder, plant):
        self.calls.append("add_to")
        return super().add_to(builder, plant)


def test_a_new_driver_is_added_without_editing_the_station():
    scenario = load_scenario(SCENARIOS_DIR / "straight_pull.yaml")
    driver = RecordingAbbDriver(**{f.name: getattr(scenario.arm_driver, f.name)
                                   for f in dc.fields(SimAbbDriver)})
    scenario.arm_driver = driver
    station = build_station(scenario)
    assert driver.calls == ["prepare", "add_to"]
    ports = {station.diagram.get_input_port(i).get_name()
             for i in range(station.diagram.num_input_ports())}
    assert ports == {"abb.position"}


@pytest.mark.parametrize("module", ["systems/pulling/station.py",
                                    "systems/rearrangement/station.py"])
def test_stations_name_no_device_implementation(module):
    names = {n.id for n in ast.walk(ast.parse((REPO / module).read_text()))
             if isinstance(n, ast.Name)}
    names |= {a.name for n in ast.walk(ast.parse((REPO / module).read_text()))
              if isinstance(n, ast.ImportFrom) for a in n.names}
    assert not {n for n in names if n.startswith("Sim")} - {"SimulatedOptiTrack"}


def test_random_seed_seeds_devices_without_their_own_seed():
    scenario = load_scenario(SCENARIOS_DIR / "straight_pull.yaml")
    scenario.pose_source.seed = None
    scenario.random_seed = 7
    assert build_station(scenario).pose_source._config.seed == 7  # noqa: SLF001
    scenario.pose_source.seed = 3
    assert build_station(scenario).pose_source._config.seed == 3  # noqa: SLF001


def pad_positions(scenario) -> list[tuple[float, float]]:
    station = build_station(scenario)
    inspector = station.scene_graph.model_inspector()
    body = station.plant.GetBodyByName("rectangle")
    out = []
    for g in station.plant.GetCollisionGeometriesForBody(body):
        if inspector.GetName(g).endswith(tuple(f"support_pad_{i}" for i in range(10))):
            out.append(tuple(inspector.GetPoseInFrame(g).translation()[:2]))
    return sorted(out)


def test_random_seed_places_support_pads():
    scenario = load_scenario(SCENARIOS_DIR / "default.yaml")
    scenario.support_pads = [dc.replace(scenario.support_pads[0], seed=None)]
    scenario.random_seed = 1
    by_random_seed_1 = pad_positions(scenario)
    scenario.random_seed = 2
    by_random_seed_2 = pad_positions(scenario)
    scenario.support_pads = [dc.replace(scenario.support_pads[0], seed=1)]
    by_own_seed_1 = pad_positions(scenario)
    assert len(by_random_seed_1) == 4
    assert by_random_seed_1 != by_random_seed_2
    assert by_random_seed_1 == by_own_seed_1
