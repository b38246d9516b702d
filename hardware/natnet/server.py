"""The Motive side of NatNet, for the emulator: a LeafSystem that answers NAT_CONNECT
requests on its command port with the server info and streams frames of the tracked bodies'
true poses (the `body_poses` input) to every client that connected, unicast, at `rate_hz`,
through the `natnet` faults. Poses are written in a Y-up Motive frame (Motive's default)
whose z-up version is the world (X_WM identity); rigid body ids are 1, 2, ... in the order
of `bodies`. Stamps are on a 10 MHz clock (CLOCK_MONOTONIC), mid-exposure `exposure_age`
before transmit."""

import math
import socket
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context, LeafSystem

from hardware.faults import Faults, Link, in_interval
from hardware.natnet import protocol as nn

CLOCK_FREQUENCY = 10_000_000


class NatNetServer(LeafSystem):
    def __init__(self, body_indices: list[int], port: int, faults: Faults, seed: int,
                 rate_hz: float = 120.0, version: tuple[int, int] = (4, 1),
                 exposure_age: float = 0.004, host: str = "127.0.0.1"):
        super().__init__()
        self._indices, self._version, self._age = body_indices, version, exposure_age
        self._faults = faults
        self._link = Link(faults.natnet, seed * 3 + 3)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind((host, port))
        self._sock.setblocking(False)
        self._clients: set = set()
        self._frame = 0
        self._t0 = time.monotonic()
        self._X_MS = RigidTransform(RotationMatrix.MakeXRotation(math.pi / 2),
                                    np.zeros(3)).inverse()  # world (z-up) -> Motive (y-up)
        self.counts = dict(frames=0, connects=0, keepalives=0, tracking_lost=0)
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclarePeriodicPublishEvent(1.0 / rate_hz, 0.0, self._publish)

    def close(self) -> None:
        self._sock.close()

    def _publish(self, context: Context) -> None:
        now = time.monotonic()
        t = now - self._t0
        while True:
            try:
                data, addr = self._sock.recvfrom(65536)
            except (BlockingIOError, OSError):
                break
            parts = nn.split(data)
            if parts and parts[0] == nn.NAT_CONNECT:
                self.counts["connects"] += 1
                self._clients.add(addr)
                self._sock.sendto(nn.server_info(self._version, CLOCK_FREQUENCY), addr)
            elif parts and parts[0] == nn.NAT_KEEPALIVE:
                self.counts["keepalives"] += 1
                self._clients.add(addr)
        if self._clients:
            poses = self.get_input_port().Eval(context)
            lost = in_interval(t, self._faults.natnet_tracking_lost)
            self.counts["tracking_lost"] += int(lost)
            bodies = []
            for k, index in enumerate(self._indices):
                X = self._X_MS @ poses[index]
                q = X.rotation().ToQuaternion()
                bodies.append(nn.RigidBody(k + 1, tuple(X.translation()),
                                           (q.x(), q.y(), q.z(), q.w()), 0.0002, not lost))
            self._frame += 1
            ticks = int(now * CLOCK_FREQUENCY)
            age = int(self._age * CLOCK_FREQUENCY)
            frame = nn.Frame(self._frame, tuple(bodies), t, ticks - age, ticks - age // 2, ticks)
            self._link.push(t, nn.pack_frame(frame, self._version))
            self.counts["frames"] += 1
        for data in self._link.due(t):
            for addr in self._clients:
                try:
                    self._sock.sendto(data, addr)
                except OSError:
                    pass
