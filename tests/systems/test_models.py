"""The shipped models parse offline, finalize, and match their specifications."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from systems.models import configure_parser, models_dir

MODEL_FILES = sorted(p for p in models_dir().rglob("*") if p.suffix in (".sdf", ".urdf"))


def load(url: str) -> tuple[MultibodyPlant, list]:
    plant = MultibodyPlant(time_step=0.001)
    instances = configure_parser(Parser(plant)).AddModelsFromUrl(url)
    return plant, instances


def test_models_exist():
    names = {p.name for p in MODEL_FILES}
    assert {"table.sdf", "abb_irb140.sdf", "acrylic_rectangle.sdf"} <= names


@pytest.mark.parametrize("path", MODEL_FILES, ids=lambda p: p.name)
def test_every_model_parses_and_finalizes(path: Path):
    url = f"package://primitives/{path.relative_to(models_dir()).as_posix()}"
    plant, instances = load(url)
    assert len(instances) == 1
    plant.Finalize()
    assert plant.num_bodies() > 1


def _generator():
    spec = importlib.util.spec_from_file_location("gen", models_dir() / "generate_models.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


def test_generated_files_are_up_to_date():
    gen = _generator()
    for path, text in gen.outputs().items():
        assert path.read_text() == text, f"{path.name} is stale: run models/generate_models.py"


# --- The ABB IRB 140, against its published kinematics (models/abb_irb140/kinematics.yaml).

KINEMATICS = yaml.safe_load((models_dir() / "abb_irb140" / "kinematics.yaml").read_text())


@pytest.fixture(scope="module")
def arm() -> MultibodyPlant:
    plant, _ = load("package://primitives/abb_irb140/abb_irb140.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.Finalize()
    return plant


def test_arm_joints_match_published_kinematics(arm: MultibodyPlant):
    context = arm.CreateDefaultContext()
    assert arm.num_positions() == 6 and arm.num_actuators() == 6
    for spec in KINEMATICS["joints"]:
        joint = arm.GetJointByName(spec["name"])
        X_PJ = joint.frame_on_parent().CalcPose(context, joint.parent_body().body_frame())
        np.testing.assert_allclose(X_PJ.translation(), spec["origin_xyz"], atol=1e-9)
        np.testing.assert_allclose(joint.revolute_axis(), spec["axis"], atol=1e-9)
        assert joint.position_lower_limits()[0] == pytest.approx(spec["lower"])
        assert joint.position_upper_limits()[0] == pytest.approx(spec["upper"])
        assert joint.velocity_upper_limits()[0] == pytest.approx(spec["velocity"])


def test_arm_reach_matches_opw_parameters(arm: MultibodyPlant):
    """At q = 0 the upper arm is vertical and the forearm horizontal: the flange lies at
    (a1 + c3 + c4, 0, c1 + c2) in the OPW parameters of the IRB 140."""
    opw = KINEMATICS["opw_parameters"]
    context = arm.CreateDefaultContext()
    p = arm.GetFrameByName("tool0").CalcPoseInWorld(context).translation()
    expected = [opw["a1"] + opw["c3"] + opw["c4"], opw["b"], opw["c1"] + opw["c2"]]
    np.testing.assert_allclose(p, expected, atol=1e-9)


def test_finger_points_down_when_wrist_bent(arm: MultibodyPlant):
    context = arm.CreateDefaultContext()
    arm.SetPositions(context, [0.3, 0.2, 0.3, 0.0, math.pi / 2 - 0.5, 0.0])
    X_tool = arm.GetFrameByName("tool0").CalcPoseInWorld(context)
    X_tip = arm.GetFrameByName("finger_tip").CalcPoseInWorld(context)
    np.testing.assert_allclose(X_tool.rotation().col(0), [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(X_tool.translation() - X_tip.translation(), [0, 0, 0.1], atol=1e-9)


def test_arm_has_sensible_inertias(arm: MultibodyPlant):
    context = arm.CreateDefaultContext()
    bodies = arm.GetBodyIndices(arm.GetModelInstanceByName("abb_irb140"))
    total = sum(arm.get_body(b).get_mass(context) for b in bodies)
    assert 60 < total < 120  # the IRB 140 weighs 98 kg.
    for i in range(1, 7):
        body = arm.GetBodyByName(f"link_{i}")
        assert body.CalcSpatialInertiaInBodyFrame(context).IsPhysicallyValid()


# --- The acrylic rectangle of section 2.6.2.

HOLES_MM = [(31.45, 19), (-31.45, 19), (-31.45, -19), (31.45, -19), (31.45, 0), (-31.45, 0),
            (0, 19), (0, -19)]


@pytest.fixture(scope="module")
def rectangle():
    plant, (instance,) = load("package://primitives/rectangle/acrylic_rectangle.sdf")
    plant.Finalize()
    return plant, instance


def test_rectangle_mass_and_holes(rectangle):
    plant, instance = rectangle
    context = plant.CreateDefaultContext()
    body = plant.GetBodyByName("rectangle")
    assert body.get_mass(context) == pytest.approx(0.064)
    holes = [plant.GetFrameByName(f"hole_{i}", instance).CalcPose(context, body.body_frame())
             .translation() for i in range(8)]
    np.testing.assert_allclose(np.array(holes)[:, :2] * 1000, HOLES_MM, atol=1e-9)


def test_rectangle_collision_pieces_leave_holes_open():
    """Points within 3 mm of a hole centre are outside every collision box; points of the
    plate farther than 3 mm * sqrt(2) from every hole are inside one (square holes)."""
    boxes = np.array(_generator().rectangle_boxes())
    xs = np.linspace(-0.0373, 0.0373, 151)
    ys = np.linspace(-0.0247, 0.0247, 101)
    px, py = (a.ravel() for a in np.meshgrid(xs, ys))
    inside = np.zeros(px.shape, bool)
    for cx, cy, sx, sy in boxes:
        inside |= (abs(px - cx) < sx / 2) & (abs(py - cy) < sy / 2)
    d = np.min([np.hypot(px - hx / 1000, py - hy / 1000) for hx, hy in HOLES_MM], axis=0)
    assert not inside[d < 0.0029].any()
    assert inside[d > 0.0043].all()
    area = float(np.sum(boxes[:, 2] * boxes[:, 3]))
    assert area == pytest.approx(0.07465 * 0.0496 - 8 * 0.006**2, rel=1e-9)


def test_block_and_fence_sizes():
    """The rearrangement station builds its blocks and fence from the problem (one source of
    truth, no SDF copies): Sorting-32's 25.4 mm blocks and its 3 x 19.05 mm fence."""
    from planning.rearrangement.instance import make_instance
    from systems.rearrangement.problem_files import load_problem
    from systems.rearrangement.scenario import RearrangementScenario
    from systems.rearrangement.station import build_rearrangement_station

    instance = make_instance(load_problem("sorting-32"), 0)
    station = build_rearrangement_station(RearrangementScenario(problem="sorting-32"), instance)
    plant = station.plant
    inspector = station.scene_graph.model_inspector()

    def box(body: str) -> list[float]:
        (geometry,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(body))
        shape = inspector.GetShape(geometry)
        return [shape.width(), shape.depth(), shape.height()]

    np.testing.assert_allclose(box("block_0"), [0.0254, 0.0254, 0.0254])
    depth, width, _ = box("fence")
    np.testing.assert_allclose([depth, width], instance.pusher_size)
    np.testing.assert_allclose(instance.pusher_size, [0.003, 0.01905], rtol=1e-6)


def test_parser_registers_package_once():
    plant = MultibodyPlant(0.0)
    parser = configure_parser(configure_parser(Parser(plant)))
    assert Path(parser.package_map().GetPath("primitives")) == models_dir()
