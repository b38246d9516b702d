"""EGM and NatNet packets: round trips, content validation and fuzzing (the receivers
never crash on any bytes: they count them)."""

import math
import struct

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hardware.egm import protocol as egm
from hardware.natnet import protocol as nn

Q = np.array([0.0, 0.3, 0.2, 0.0, 1.07, 0.0])


def test_egm_round_trip_and_validation():
    state, why = egm.parse_robot(egm.robot_message(7, 28, Q, Q, 12.5))
    assert why == "" and state.seqno == 7 and np.allclose(state.joints, Q)
    assert (state.motor, state.mci, state.rapid) == (egm.MOTORS_ON, egm.MCI_RUNNING,
                                                     egm.RAPID_RUNNING)
    assert math.isclose(state.time, 12.5, abs_tol=1e-6)
    s, tm, deg = egm.parse_sensor(egm.sensor_message(3, 40, Q, np.zeros(6)))
    assert (s, tm) == (3, 40) and np.allclose(np.radians(deg), Q)
    assert egm.parse_robot(b"")[0] is None
    msg = egm.EgmRobot()
    msg.header.seqno = 1
    msg.feedBack.joints.joints.extend([0.0] * 5)
    assert egm.parse_robot(msg.SerializeToString())[1] == "5 feedback joints"
    msg.feedBack.joints.joints.append(float("nan"))
    assert egm.parse_robot(msg.SerializeToString())[0] is None


def test_egm_never_serializes_non_finite():
    for bad in (np.full(6, np.nan), np.array([0, 0, 0, np.inf, 0, 0.0]), np.zeros(5)):
        try:
            egm.sensor_message(1, 1, bad, np.zeros(6))
        except ValueError:
            continue
        raise AssertionError("a non-finite target was serialized")


@settings(max_examples=2000, deadline=None)
@given(st.binary(max_size=400))
def test_egm_fuzzed_bytes_never_crash(data):
    state, why = egm.parse_robot(data)
    assert (state is None) == bool(why)
    if state is not None:
        assert state.joints.shape == (6,) and np.all(np.isfinite(state.joints))
    egm.parse_sensor(data)


@settings(max_examples=500, deadline=None)
@given(st.binary(min_size=1, max_size=60), st.integers(0, 300))
def test_egm_mutated_messages_never_crash(noise, at):
    good = bytearray(egm.robot_message(5, 20, Q, Q, 1.0))
    at = at % len(good)
    good[at:at + len(noise)] = noise
    egm.parse_robot(bytes(good))


def frame(valid=True, n=2):
    bodies = tuple(nn.RigidBody(i + 1, (0.1 * i, 0.2, 0.3), (0.0, 0.0, 0.0, 1.0), 0.0001,
                                valid) for i in range(n))
    return nn.Frame(42, bodies, 1.5, 1000, 1500, 2000)


def test_natnet_round_trip_3x_and_4x():
    for version in ((3, 0), (3, 1), (4, 0), (4, 1)):
        mid, payload = nn.split(nn.pack_frame(frame(), version))
        assert mid == nn.NAT_FRAMEOFDATA
        parsed, why = nn.parse_frame(payload, version)
        assert why == "" and parsed.frame_number == 42, version
        assert [b.id for b in parsed.bodies] == [1, 2]
        assert np.allclose(parsed.bodies[1].position, (0.1, 0.2, 0.3), atol=1e-6)
        assert parsed.stamp_transmit == 2000 and parsed.stamp_exposure == 1000
    _, payload = nn.split(nn.pack_frame(frame(valid=False), (4, 1)))
    assert not nn.parse_frame(payload, (4, 1))[0].bodies[0].tracking_valid
    _, info = nn.split(nn.server_info((4, 1), 10_000_000))
    assert nn.parse_server_info(info) == ((4, 1), 10_000_000)


def test_natnet_rejects_bad_poses_and_truncation():
    data = nn.pack_frame(frame(), (4, 1))
    for cut in range(4, len(data) - 1):
        assert nn.parse_frame(data[4:cut], (4, 1))[0] is None
    bad = nn.Frame(1, (nn.RigidBody(1, (math.nan, 0, 0), (0, 0, 0, 1), 0, True),))
    assert nn.parse_frame(nn.pack_frame(bad)[4:], (4, 1))[0] is None
    assert nn.split(struct.pack("<HH", 7, 100) + b"x") is None


@settings(max_examples=2000, deadline=None)
@given(st.binary(max_size=300), st.sampled_from([(3, 0), (3, 1), (4, 0), (4, 1)]))
def test_natnet_fuzzed_bytes_never_crash(data, version):
    parts = nn.split(data)
    if parts is not None:
        nn.parse_frame(parts[1], version)
        nn.parse_server_info(parts[1])
    nn.parse_frame(data, version)


@settings(max_examples=500, deadline=None)
@given(st.binary(min_size=1, max_size=40), st.integers(0, 400))
def test_natnet_mutated_frames_never_crash(noise, at):
    good = bytearray(nn.pack_frame(frame(), (4, 1)))
    at = at % len(good)
    good[at:at + len(noise)] = noise
    parts = nn.split(bytes(good))
    if parts:
        parsed, _ = nn.parse_frame(parts[1], (4, 1))
        if parsed is not None:
            for b in parsed.bodies:
                assert all(math.isfinite(v) for v in (*b.position, *b.quaternion_xyzw))
