"""Support pads give a body a random pressure distribution with its cop under its com."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from systems.errors import ScenarioError
from systems.paths import SCENARIOS_DIR
from systems.pulling.scenario import load_scenario
from systems.pulling.station import build_world
from systems.pulling.support_pads import SupportPads, pad_centres

HALF = np.array([0.07465, 0.0496]) / 2


def test_pads_fit_under_the_body_and_follow_the_seed():
    config = SupportPads(count=50, size=0.01, seed=4)
    centres = pad_centres(config, -HALF, HALF)
    assert np.all(np.abs(centres) <= HALF - 0.005 + 1e-12)
    np.testing.assert_array_equal(centres, pad_centres(config, -HALF, HALF))
    assert not np.array_equal(centres, pad_centres(SupportPads(count=50, seed=5), -HALF, HALF))
    with pytest.raises(ScenarioError, match="do not fit"):
        pad_centres(SupportPads(size=0.06), -HALF, HALF)


def test_pads_hold_the_centre_of_mass_inside_their_hull():
    from scipy.spatial import Delaunay

    for seed in range(20):
        centres = pad_centres(SupportPads(count=3, seed=seed), -HALF, HALF, com=np.zeros(2))
        assert Delaunay(centres).find_simplex(np.zeros(2)) >= 0


def test_body_rests_on_its_pads_with_cop_under_com():
    scenario = load_scenario(SCENARIOS_DIR / "straight_pull.yaml")
    scenario.support_pads = [SupportPads(count=3, size=0.008, seed=1)]
    builder = DiagramBuilder()
    plant, scene_graph, _ = build_world(scenario, builder)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.3)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    contacts = plant.get_contact_results_output_port().Eval(context)
    inspector = scene_graph.model_inspector()
    rectangle = plant.GetBodyByName("rectangle")
    forces, centroids = [], []
    for i in range(contacts.num_hydroelastic_contacts()):
        info = contacts.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        names = {inspector.GetName(surface.id_M()), inspector.GetName(surface.id_N())}
        if not any("support_pad" in n or "piece" in n for n in names):
            continue  # the finger, above the table, touches nothing
        assert any("support_pad" in n for n in names), names  # never the plate itself
        forces.append(abs(info.F_Ac_W().translational()[2]))
        centroids.append(surface.centroid()[:2])
    assert len(forces) == 3
    weight = 0.064 * 9.81
    assert sum(forces) == pytest.approx(weight, rel=0.02)
    cop = np.average(np.array(centroids), axis=0, weights=forces)
    com = plant.EvalBodyPoseInWorld(context, rectangle).translation()[:2]
    np.testing.assert_allclose(cop, com, atol=1e-3)
