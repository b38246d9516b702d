"""EGM messages: builders and content validation, over abb-robot-client's generated
`egm_pb2` (schema `egm.proto`, package `abb.egm`, proto2). Facts used, from the schema and
abb_libegm (src/egm_base_interface.cpp, egm_common_auxiliary.cpp): joints are in degrees,
an `EgmRobot` must carry 6 finite feedback joints, the sensor answers the sender of each
message; a missing required field does not make the parse fail, and random bytes
sometimes parse, so every message's content is checked, not only its parse."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from abb_robot_client._egm_protobuf import egm_pb2
from google.protobuf.message import DecodeError

EgmRobot = egm_pb2.EgmRobot
EgmSensor = egm_pb2.EgmSensor
MSGTYPE_DATA = egm_pb2.EgmHeader.MSGTYPE_DATA
MSGTYPE_CORRECTION = egm_pb2.EgmHeader.MSGTYPE_CORRECTION
MOTORS_ON = egm_pb2.EgmMotorState.MOTORS_ON
MOTORS_OFF = egm_pb2.EgmMotorState.MOTORS_OFF
MCI_STOPPED = egm_pb2.EgmMCIState.MCI_STOPPED
MCI_RUNNING = egm_pb2.EgmMCIState.MCI_RUNNING
RAPID_STOPPED = egm_pb2.EgmRapidCtrlExecState.RAPID_STOPPED
RAPID_RUNNING = egm_pb2.EgmRapidCtrlExecState.RAPID_RUNNING
# Feedback joints beyond this (degrees) are not an IRB 140's (its widest axis is +-400).
MAX_ABS_JOINT_DEG = 720.0


@dc.dataclass(frozen=True)
class RobotState:
    """A validated EgmRobot: feedback joints (rad), states, header and clock."""

    seqno: int
    tm: int
    joints: np.ndarray
    motor: int
    mci: int
    rapid: int
    # feedBack.time in seconds (NaN when absent: RobotWare < 6.07).
    time: float


def parse_robot(data: bytes) -> tuple[RobotState | None, str]:
    """(state, '') of a valid EgmRobot datagram, else (None, why it was rejected)."""
    if not data:
        return None, "empty datagram"
    msg = EgmRobot()
    try:
        msg.ParseFromString(data)
    except (DecodeError, ValueError, RuntimeError) as e:
        return None, f"parse error ({type(e).__name__})"
    return validate_robot(msg)


def validate_robot(msg) -> tuple[RobotState | None, str]:
    """The content checks of an EgmRobot (see the module's docstring)."""
    if not msg.HasField("header") or not msg.header.HasField("seqno"):
        return None, "no header.seqno"
    if msg.header.HasField("mtype") and msg.header.mtype not in (MSGTYPE_DATA, 0):
        return None, f"header.mtype {msg.header.mtype}"
    if not msg.HasField("feedBack") or not msg.feedBack.HasField("joints"):
        return None, "no feedBack.joints"
    joints = list(msg.feedBack.joints.joints)
    if len(joints) != 6:
        return None, f"{len(joints)} feedback joints"
    q = np.array(joints, float)
    if not np.all(np.isfinite(q)) or np.any(np.abs(q) > MAX_ABS_JOINT_DEG):
        return None, "feedback joints not finite or out of range"
    for field in ("motorState", "mciState", "rapidExecState"):
        if not msg.HasField(field):
            return None, f"no {field}"
    t = math.nan
    if msg.feedBack.HasField("time"):
        t = msg.feedBack.time.sec + 1e-6 * msg.feedBack.time.usec
    return RobotState(
        seqno=int(msg.header.seqno), tm=int(msg.header.tm), joints=np.radians(q),
        motor=int(msg.motorState.state), mci=int(msg.mciState.state),
        rapid=int(msg.rapidExecState.state), time=t,
    ), ""


def sensor_message(seqno: int, tm_ms: int, q_rad: np.ndarray, v_rad: np.ndarray) -> bytes:
    """An EgmSensor joint target (degrees) and speed reference (degrees/s). Raises
    ValueError on a non-finite value: nothing non-finite is ever serialized."""
    q, v = np.degrees(np.asarray(q_rad, float)), np.degrees(np.asarray(v_rad, float))
    if q.shape != (6,) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise ValueError("a joint target must be 6 finite numbers")
    msg = EgmSensor()
    msg.header.seqno = seqno & 0xFFFFFFFF
    msg.header.tm = tm_ms & 0xFFFFFFFF
    msg.header.mtype = MSGTYPE_CORRECTION
    msg.planned.joints.joints.extend(q.tolist())
    msg.speedRef.joints.joints.extend(v.tolist())
    return msg.SerializeToString()


def parse_sensor(data: bytes) -> tuple[int, int, np.ndarray] | None:
    """(seqno, tm, joint target in degrees) of an EgmSensor datagram (the emulator's
    side), else None."""
    msg = EgmSensor()
    try:
        msg.ParseFromString(data)
    except (DecodeError, ValueError, RuntimeError):
        return None
    if not msg.HasField("planned") or len(msg.planned.joints.joints) != 6:
        return None
    q = np.array(msg.planned.joints.joints, float)
    if not np.all(np.isfinite(q)):
        return None
    return int(msg.header.seqno), int(msg.header.tm), q


def robot_message(seqno: int, tm_ms: int, q_rad: np.ndarray, planned_rad: np.ndarray,
                  wall: float, motor: int = MOTORS_ON, mci: int = MCI_RUNNING,
                  rapid: int = RAPID_RUNNING) -> bytes:
    """An EgmRobot as a controller sends it (the emulator's side)."""
    msg = EgmRobot()
    msg.header.seqno = seqno & 0xFFFFFFFF
    msg.header.tm = tm_ms & 0xFFFFFFFF
    msg.header.mtype = MSGTYPE_DATA
    msg.feedBack.joints.joints.extend(np.degrees(q_rad).tolist())
    msg.feedBack.time.sec = int(wall)
    msg.feedBack.time.usec = int((wall % 1.0) * 1e6)
    msg.planned.joints.joints.extend(np.degrees(planned_rad).tolist())
    msg.motorState.state = motor
    msg.mciState.state = mci
    msg.rapidExecState.state = rapid
    msg.mciConvergenceMet = True
    return msg.SerializeToString()
