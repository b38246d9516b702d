"""`NatNetOptiTrack`: OptiTrack Motive over NatNet (unicast), behind the simulated pose
source's ports (`<body>.pose_measured`, `packet_counts(context)`).

The client binds a UDP socket, sends NAT_CONNECT to `server:command_port` and receives the
server info and the frames (message 7) on that same socket (unicast: Motive streams to the
address the connect request came from); it sends a keep-alive every second and a new
connect request after a second without frames. A periodic update drains the socket: frames
with a frame number not above the last are dropped (`stale`), malformed packets counted
(`malformed`, never a crash), bodies not tracked (`tracking_invalid`) or whose mean marker
error exceeds `max_mean_error` (`high_error`) keep their last pose. Poses map from Motive
to the world by `up_axis` (Motive streams Y-up by default) then `X_WM`; each keeps its
age: stamp = t_context - (wall_now - wall_capture), where wall_capture is the receive
time less the frame's transmit - mid-exposure latency on Motive's hi-res clock.
"""

import dataclasses as dc
import math
import socket
import time

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder, LeafSystem, State

from hardware.clock import context_stamp
from hardware.device_errors import DeviceError
from hardware.natnet import protocol as nn
from planning.value_checks import POSITIVE, Check, one_of

PORT = Check("a port in 1..65535", lambda v: 0 < v < 65536)
LOCAL_PORT = Check("a port in 0..65535 (0: any)", lambda v: 0 <= v < 65536)


@dc.dataclass
class NatNetOptiTrack:
    """OptiTrack Motive streaming rigid bodies over NatNet 3.x/4.x, unicast."""

    # Motive's address and command port (Motive: Streaming > Local Interface, Command Port).
    server: str = "127.0.0.1"
    command_port: int = 1510
    # The client's address and port (0: any free port).
    local_address: str = "127.0.0.1"
    local_port: int = 0
    # Tracked bodies: plant body name -> Motive rigid body (streaming) id.
    bodies: dict[str, int] = dc.field(default_factory=lambda: {"rectangle": 1})
    # Motive's up axis ("y": Motive's default, "z").
    up_axis: str = "y"
    # Pose of Motive's (z-up) frame in the world.
    X_WM: Transform = dc.field(default_factory=Transform)
    # Poses whose mean marker error exceeds this (m) are withheld.
    max_mean_error: float = 0.002
    # The NatNet version whose layout frames have until the server info says otherwise.
    natnet_version: list[int] = dc.field(default_factory=lambda: [4, 1])
    # How often the socket is drained, Hz.
    poll_rate_hz: float = 240.0
    # Seconds to wait at start for the first frame with every body (else exit 2).
    startup_timeout: float = 5.0

    __checks__ = {"command_port": PORT, "local_port": LOCAL_PORT, "up_axis": one_of("y", "z"),
                  "max_mean_error": POSITIVE, "poll_rate_hz": POSITIVE,
                  "startup_timeout": POSITIVE}

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant, bodies: list[str],
               random_seed: int) -> "NatNetPoseSource":
        """Connects to Motive, waits for the first frame, adds the pose source."""
        missing = [b for b in bodies if b not in self.bodies]
        if missing:
            raise DeviceError(f"pose_source.bodies: no Motive rigid body id for {missing}")
        if tuple(self.natnet_version) < (3, 0) or len(self.natnet_version) != 2:
            raise DeviceError(f"pose_source.natnet_version: expected [3 or 4, minor], got "
                                f"{self.natnet_version}")
        source = builder.AddNamedSystem("pose_source", NatNetPoseSource(self, list(bodies)))
        source.start()
        return source


def motive_to_world(config: NatNetOptiTrack) -> RigidTransform:
    """X_W(Motive as streamed): X_WM then, for a Y-up Motive, RotX(90 deg)."""
    X_WM = config.X_WM.GetDeterministicValue()
    up = RotationMatrix.MakeXRotation(math.pi / 2) if config.up_axis == "y" else RotationMatrix()
    return X_WM @ RigidTransform(up, np.zeros(3))


class NatNetPoseSource(LeafSystem):
    def __init__(self, config: NatNetOptiTrack, bodies: list[str]):
        from hardware.pose_source import PoseMeasurement  # it imports this module

        super().__init__()
        self._config, self._names = config, bodies
        self._ids = [int(config.bodies[b]) for b in bodies]
        self._X_WS = motive_to_world(config)
        self._version = tuple(config.natnet_version)
        self._frequency = 0
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.bind((config.local_address, config.local_port))
        self._sock.setblocking(False)
        self._server = (config.server, config.command_port)
        self._last_keepalive = self._last_frame_wall = -math.inf
        self._last_connect = -math.inf
        self._pending: list[tuple[float, nn.Frame]] = []
        self._last_number = None
        self._counts = dict(received=0, frames=0, malformed=0, stale=0, lost=0,
                            tracking_invalid=0, high_error=0, unknown=0)
        self._state = self.DeclareAbstractState(AbstractValue.Make(
            {"last": [PoseMeasurement()] * len(bodies), "counts": dict(self._counts)}))
        for i, name in enumerate(bodies):
            self.DeclareAbstractOutputPort(
                f"{name}.pose_measured", lambda: AbstractValue.Make(PoseMeasurement()),
                lambda context, out, i=i: out.set_value(
                    context.get_abstract_state(self._state).get_value()["last"][i]),
                prerequisites_of_calc={self.abstract_state_ticket(self._state)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / config.poll_rate_hz, 0.0, self._update)

    def start(self) -> None:
        deadline = time.monotonic() + self._config.startup_timeout
        seen: set[int] = set()
        while time.monotonic() < deadline:
            self._pump(time.monotonic())
            for _, frame in self._pending:
                seen |= {b.id for b in frame.bodies}
            if set(self._ids) <= seen:
                return
            time.sleep(0.005)
        self.close()
        got = (f"; got {self._counts['frames']} frames with rigid bodies {sorted(seen)}"
               if self._counts["frames"] else "")
        raise DeviceError(
            f"pose_source: no NatNet frame with rigid bodies {sorted(self._ids)} from "
            f"{self._server[0]}:{self._server[1]} (unicast) within "
            f"{self._config.startup_timeout:g} s{got} (is Motive streaming, unicast, with these "
            "streaming ids?)")

    def close(self) -> None:
        self._sock.close()

    def _send(self, data: bytes) -> None:
        try:
            self._sock.sendto(data, self._server)
        except OSError:
            pass

    def _pump(self, now: float) -> None:
        """Keep-alive, reconnect, and every datagram waiting, as pending frames."""
        if self._sock.fileno() < 0:
            return
        if now - self._last_frame_wall > 1.0 and now - self._last_connect > 1.0:
            self._send(nn.connect_request())
            self._last_connect = now
        elif now - self._last_keepalive > 1.0:
            self._send(nn.keep_alive())
            self._last_keepalive = now
        while True:
            try:
                data = self._sock.recv(65536)
            except (BlockingIOError, OSError):
                return
            wall = time.monotonic()
            self._counts["received"] += 1
            parts = nn.split(data)
            if parts is None:
                self._counts["malformed"] += 1
                continue
            message_id, payload = parts
            if message_id == nn.NAT_SERVERINFO:
                info = nn.parse_server_info(payload)
                if info is None or info[0] < (3, 0):
                    self._counts["malformed"] += 1
                else:
                    self._version, self._frequency = info
                continue
            if message_id != nn.NAT_FRAMEOFDATA:
                self._counts["unknown"] += 1
                continue
            frame, _ = nn.parse_frame(payload, self._version)
            if frame is None:
                self._counts["malformed"] += 1
                continue
            self._last_frame_wall = wall
            age = 0.0
            if self._frequency and frame.stamp_transmit >= frame.stamp_exposure > 0:
                age = (frame.stamp_transmit - frame.stamp_exposure) / self._frequency
                age = age if age < 1.0 else 0.0
            self._pending.append((wall - age, frame))

    def _update(self, context: Context, state: State) -> None:
        from hardware.pose_source import PoseMeasurement

        now = time.monotonic()
        self._pump(now)
        old = context.get_abstract_state(self._state).get_value()
        last = list(old["last"])
        t = context.get_time()
        for capture, frame in self._pending:
            if self._last_number is not None and frame.frame_number <= self._last_number:
                self._counts["stale"] += 1
                continue
            if self._last_number is not None:
                self._counts["lost"] += max(0, frame.frame_number - self._last_number - 1)
            self._last_number = frame.frame_number
            self._counts["frames"] += 1
            by_id = {b.id: b for b in frame.bodies}
            for i, rb_id in enumerate(self._ids):
                body = by_id.get(rb_id)
                if body is None:
                    continue
                if not body.tracking_valid:
                    self._counts["tracking_invalid"] += 1
                    continue
                if body.mean_error > self._config.max_mean_error:
                    self._counts["high_error"] += 1
                    continue
                qx, qy, qz, qw = body.quaternion_xyzw
                X_SB = RigidTransform(Quaternion(w=qw, x=qx, y=qy, z=qz), list(body.position))
                last[i] = PoseMeasurement(self._X_WS @ X_SB, context_stamp(t, capture, now))
        self._pending.clear()
        state.get_mutable_abstract_state(self._state).set_value(
            {"last": last, "counts": dict(self._counts)})

    def packet_counts(self, context: Context) -> tuple[int, int]:
        """(datagrams received, datagrams or frames not used: malformed, stale, lost)."""
        c = context.get_abstract_state(self._state).get_value()["counts"]
        return c["received"], c["malformed"] + c["stale"] + c["lost"]

    def status(self, context: Context) -> dict:
        return dict(context.get_abstract_state(self._state).get_value()["counts"],
                    natnet_version=list(self._version))
