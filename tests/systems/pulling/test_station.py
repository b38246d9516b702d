"""The station Diagram: contract port names, the simulated arm driver and OptiTrack, and
Meshcat bound to localhost."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from hardware.pose_source import SimOptiTrack, SimulatedOptiTrack
from systems.paths import SCENARIOS_DIR
from systems.pulling.run import local_meshcat
from systems.pulling.scenario import load_scenario
from systems.pulling.station import build_station


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(SCENARIOS_DIR / "straight_pull.yaml")


def test_station_exports_the_contract_ports(scenario):
    station = build_station(scenario)
    d = station.diagram
    inputs = {d.get_input_port(i).get_name() for i in range(d.num_input_ports())}
    outputs = {d.get_output_port(i).get_name() for i in range(d.num_output_ports())}
    assert inputs == {"abb.position"}
    assert {"abb.position_measured", "abb.state_estimated", "rectangle.pose_measured"} <= outputs
    assert d.GetInputPort("abb.position").size() == 6
    assert d.GetOutputPort("abb.state_estimated").size() == 12


def test_sim_arm_tracks_commanded_joint_positions(scenario):
    builder = DiagramBuilder()
    station = build_station(scenario)
    builder.AddSystem(station.diagram)
    context = station.plant.CreateDefaultContext()
    q0 = station.plant.GetPositions(context, station.arm)
    q_cmd = q0 + np.array([0.10, -0.05, 0.08, 0.2, -0.1, 0.3])
    source = builder.AddSystem(ConstantVectorSource(q_cmd))
    builder.Connect(source.get_output_port(), station.diagram.GetInputPort("abb.position"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(1.5)
    station_context = station.diagram.GetMyContextFromRoot(simulator.get_context())
    q = station.diagram.GetOutputPort("abb.position_measured").Eval(station_context)
    x = station.diagram.GetOutputPort("abb.state_estimated").Eval(station_context)
    np.testing.assert_allclose(q, q_cmd, atol=1e-3)
    np.testing.assert_allclose(x[:6], q)
    np.testing.assert_allclose(x[6:], 0.0, atol=1e-2)


class _MovingBody(LeafSystem):
    """body_poses of a plant whose body 1 moves along x at 1 m/s and turns at 1 rad/s."""

    def __init__(self, num_bodies: int):
        super().__init__()
        self._n = num_bodies
        self.DeclareAbstractOutputPort(
            "body_poses", lambda: AbstractValue.Make([RigidTransform()] * num_bodies), self._calc
        )

    def _calc(self, context, output):
        t = context.get_time()
        poses = [RigidTransform()] * self._n
        poses[1] = RigidTransform(RotationMatrix.MakeZRotation(t), [t, 0.0, 0.0])
        output.set_value(poses)


def _plant_with_box() -> MultibodyPlant:
    plant = MultibodyPlant(0.0)
    plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    return plant


def _record(config: SimOptiTrack, duration: float, step: float, offset: float = 0.0) -> list:
    plant = _plant_with_box()
    builder = DiagramBuilder()
    truth = builder.AddSystem(_MovingBody(plant.num_bodies()))
    source = builder.AddSystem(SimulatedOptiTrack(plant, config))
    builder.Connect(truth.get_output_port(), source.get_input_port())
    simulator = Simulator(builder.Build())
    context = source.GetMyContextFromRoot(simulator.get_context())
    port = source.GetOutputPort("box.pose_measured")
    samples = []
    for t in np.arange(step, duration, step) + offset:
        simulator.AdvanceTo(t)
        samples.append((t, port.Eval(context)))
    return samples, source.packet_counts(context)


def test_optitrack_latency_and_rate():
    config = SimOptiTrack(bodies=["box"], rate_hz=100.0, latency=0.03, position_noise=0.0,
                          yaw_noise=0.0)
    samples, _ = _record(config, 1.0, 0.0125, offset=0.003)  # never read at a tick
    for t, m in samples:
        newest_tick = math.floor(t * 100) / 100
        if newest_tick < 0.03 - 1e-9:
            assert not m.valid
            continue
        # The newest delivered packet was captured 30 ms (3 samples) before that tick.
        assert m.valid
        assert m.stamp == pytest.approx(newest_tick - 0.03)
        np.testing.assert_allclose(m.pose.translation(), [m.stamp, 0, 0], atol=1e-12)


def test_optitrack_noise_statistics():
    config = SimOptiTrack(bodies=["box"], rate_hz=200.0, latency=0.0, position_noise=0.002,
                          yaw_noise=0.01, seed=3)
    samples, _ = _record(config, 10.0, 0.005)
    err = np.array([m.pose.translation()[:2] - [m.stamp, 0] for _, m in samples if m.valid])
    yaw = np.array([
        math.remainder(math.atan2(m.pose.rotation().matrix()[1, 0],
                                  m.pose.rotation().matrix()[0, 0]) - m.stamp, 2 * math.pi)
        for _, m in samples if m.valid])
    assert len(err) > 1900
    np.testing.assert_allclose(err.std(axis=0), 0.002, rtol=0.1)
    np.testing.assert_allclose(err.mean(axis=0), 0.0, atol=3e-4)
    assert yaw.std() == pytest.approx(0.01, rel=0.1)


def test_optitrack_dropouts_hold_last_pose():
    config = SimOptiTrack(bodies=["box"], rate_hz=100.0, latency=0.0, position_noise=0.0,
                          yaw_noise=0.0, dropout_probability=0.3, seed=1)
    samples, (sent, dropped) = _record(config, 5.0, 0.01, offset=0.003)
    assert dropped / sent == pytest.approx(0.3, abs=0.05)
    stamps = np.array([m.stamp for _, m in samples])
    times = np.array([t for t, _ in samples])
    held = times - stamps > 0.005
    assert 0.2 < held.mean() < 0.4  # a dropped packet leaves the previous one in place


def test_optitrack_is_reproducible():
    config = SimOptiTrack(bodies=["box"], dropout_probability=0.1, seed=7)
    a, _ = _record(config, 0.5, 0.01)
    b, _ = _record(config, 0.5, 0.01)
    c, _ = _record(dataclasses.replace(config, seed=8), 0.5, 0.01)
    xs = [[m.pose.translation()[0] for _, m in s if m.valid] for s in (a, b, c)]
    assert xs[0] == xs[1] and xs[0] != xs[2]


def test_meshcat_listens_on_localhost_only():
    meshcat = local_meshcat()
    port = meshcat.port()
    assert meshcat.web_url().startswith("http://localhost:")
    listening = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as f:
            for line in f.readlines()[1:]:
                local, state = line.split()[1], line.split()[3]
                address, port_hex = local.split(":")
                if state == "0A" and int(port_hex, 16) == port:  # 0A = LISTEN
                    listening.append(address)
    assert listening, f"nothing listens on port {port}"
    loopback = {"0100007F", "00000000000000000000000001000000"}
    assert set(listening) <= loopback, listening


def test_optitrack_context_clones_are_independent():
    """Drake clones abstract state at every event; the source's state is shared, not copied,
    so advancing one context must leave a clone of it untouched."""
    plant = _plant_with_box()
    builder = DiagramBuilder()
    truth = builder.AddSystem(_MovingBody(plant.num_bodies()))
    source = builder.AddSystem(SimulatedOptiTrack(plant, SimOptiTrack(
        bodies=["box"], rate_hz=100.0, latency=0.02, dropout_probability=0.2, seed=4)))
    builder.Connect(truth.get_output_port(), source.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.2)
    port = source.GetOutputPort("box.pose_measured")
    clone = simulator.get_context().Clone()
    held = port.Eval(source.GetMyContextFromRoot(clone))
    counts = source.packet_counts(source.GetMyContextFromRoot(clone))
    simulator.AdvanceTo(0.5)
    mine = source.GetMyContextFromRoot(simulator.get_context())
    assert port.Eval(source.GetMyContextFromRoot(clone)).stamp == held.stamp
    assert source.packet_counts(source.GetMyContextFromRoot(clone)) == counts
    replay = Simulator(diagram, clone)
    replay.AdvanceTo(0.5)
    again = source.GetMyContextFromRoot(replay.get_context())
    assert port.Eval(again).stamp == port.Eval(mine).stamp > held.stamp
    np.testing.assert_array_equal(port.Eval(again).pose.GetAsMatrix4(),
                                  port.Eval(mine).pose.GetAsMatrix4())
    assert source.packet_counts(again) == source.packet_counts(mine) != counts
