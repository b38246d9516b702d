"""NatNet packets (little-endian), written from the layout facts of NaturalPoint's NatNet SDK
4.1 Python sample (NatNetClient.py, `__unpack_*`; read, not copied) for NatNet 3.x and 4.x:

- header `uint16 message id`, `uint16 payload bytes`; ids: 0 connect, 1 server info,
  7 frame of data, 10 keep-alive;
- a frame: `int32 frame number`, then the sections marker sets, legacy other markers,
  rigid bodies, skeletons, (4.1+: assets), labeled markers, force plates and devices,
  each `int32 count` and, from 4.1, `int32 bytes` of the section;
- a rigid body: `int32 id`, `3 float32` position (m), `float32 qx, qy, qz, qw`,
  `float32 mean marker error` (m), `int16 params` (bit 0: tracking valid);
- the suffix: `uint32 timecode, timecode sub`, `double timestamp`, three `uint64`
  hi-res stamps (camera mid-exposure, data received, transmit), (4.1+: `uint32` precision
  seconds and fraction), `int16 params`, `int32` end of data;
- server info: name (256 bytes), app version and NatNet version (4 bytes each), then
  (3.0+) `uint64` hi-res clock frequency, `uint16` data port, `bool` multicast and 4 bytes
  of multicast address.

`parse_frame` never raises on bad bytes: it returns None and why (the caller counts it).
NatNet 2.x layouts are not supported (rigid bodies carried their markers then).
"""

from __future__ import annotations

import dataclasses as dc
import math
import struct

NAT_CONNECT, NAT_SERVERINFO, NAT_FRAMEOFDATA, NAT_KEEPALIVE = 0, 1, 7, 10
_RB = struct.Struct("<i3f4ffh")  # 38 bytes
_LABELED = struct.Struct("<i3ffhf")  # 26 bytes (3.0+)


@dc.dataclass(frozen=True)
class RigidBody:
    id: int
    position: tuple[float, float, float]
    quaternion_xyzw: tuple[float, float, float, float]
    mean_error: float
    tracking_valid: bool


@dc.dataclass(frozen=True)
class Frame:
    frame_number: int
    bodies: tuple[RigidBody, ...]
    timestamp: float = math.nan
    # Hi-res clock ticks (0: not given).
    stamp_exposure: int = 0
    stamp_received: int = 0
    stamp_transmit: int = 0


def header(message_id: int, payload: bytes) -> bytes:
    return struct.pack("<HH", message_id, len(payload)) + payload


def connect_request() -> bytes:
    """NAT_CONNECT as a unicast client sends it ('Ping' and the client's version)."""
    return header(NAT_CONNECT, b"Ping".ljust(256, b"\0") + bytes([4, 1, 0, 0]))


def keep_alive() -> bytes:
    return header(NAT_KEEPALIVE, b"")


def server_info(version: tuple[int, int], clock_frequency: int, data_port: int = 1511,
                name: str = "Motive") -> bytes:
    payload = (name.encode()[:255].ljust(256, b"\0") + bytes([3, 1, 0, 0])
               + bytes([version[0], version[1], 0, 0])
               + struct.pack("<QH?4B", clock_frequency, data_port, False, 0, 0, 0, 0))
    return header(NAT_SERVERINFO, payload)


def parse_server_info(payload: bytes) -> tuple[tuple[int, int], int] | None:
    """((major, minor) NatNet version, clock frequency or 0) of a server info payload."""
    if len(payload) < 264:
        return None
    version = (payload[260], payload[261])
    frequency = struct.unpack_from("<Q", payload, 264)[0] if len(payload) >= 272 else 0
    return version, frequency


def split(data: bytes) -> tuple[int, bytes] | None:
    """(message id, payload) of a packet whose header matches its length, else None."""
    if len(data) < 4:
        return None
    message_id, size = struct.unpack_from("<HH", data)
    if size > len(data) - 4:
        return None
    return message_id, data[4:4 + size]


def _sized(version: tuple[int, int]) -> bool:
    return version >= (4, 1)


def _section(count: int, body: bytes, version: tuple[int, int]) -> bytes:
    head = struct.pack("<i", count)
    return head + (struct.pack("<i", len(body)) if _sized(version) else b"") + body


def pack_frame(frame: Frame, version: tuple[int, int] = (4, 1)) -> bytes:
    """A NAT_FRAMEOFDATA packet with `frame`'s rigid bodies and empty other sections."""
    if version < (3, 0):
        raise ValueError("NatNet 2.x layouts are not supported")
    out = [struct.pack("<i", frame.frame_number)]
    out.append(_section(0, b"", version))  # marker sets
    out.append(_section(0, b"", version))  # legacy other markers
    bodies = b"".join(_RB.pack(b.id, *b.position, *b.quaternion_xyzw, b.mean_error,
                               1 if b.tracking_valid else 0) for b in frame.bodies)
    out.append(_section(len(frame.bodies), bodies, version))
    out.append(_section(0, b"", version))  # skeletons
    if _sized(version):
        out.append(_section(0, b"", version))  # assets
    out += [_section(0, b"", version)] * 3  # labeled markers, force plates, devices
    out.append(struct.pack("<IIdQQQ", 0, 0, frame.timestamp if math.isfinite(frame.timestamp)
                           else 0.0, frame.stamp_exposure, frame.stamp_received,
                           frame.stamp_transmit))
    if _sized(version):
        out.append(struct.pack("<II", 0, 0))
    out.append(struct.pack("<hi", 0, 0))
    return header(NAT_FRAMEOFDATA, b"".join(out))


class _Reader:
    def __init__(self, data: bytes):
        self.data, self.at = data, 0

    def take(self, fmt: str | struct.Struct):
        s = fmt if isinstance(fmt, struct.Struct) else struct.Struct(fmt)
        if self.at + s.size > len(self.data):
            raise ValueError("truncated")
        values = s.unpack_from(self.data, self.at)
        self.at += s.size
        return values

    def skip(self, n: int) -> None:
        if n < 0 or self.at + n > len(self.data):
            raise ValueError("bad section size")
        self.at += n

    def cstring(self) -> None:
        end = self.data.find(b"\0", self.at)
        if end < 0:
            raise ValueError("unterminated name")
        self.at = end + 1


def _count(r: _Reader, limit: int = 10000) -> int:
    (n,) = r.take("<i")
    if not 0 <= n <= limit:
        raise ValueError(f"count {n}")
    return n


def parse_frame(payload: bytes, version: tuple[int, int]) -> tuple[Frame | None, str]:
    """(frame, '') of a NAT_FRAMEOFDATA payload in `version`'s layout, else (None, why)."""
    try:
        return _parse_frame(payload, version), ""
    except (ValueError, struct.error) as e:
        return None, str(e) or type(e).__name__


def _parse_frame(payload: bytes, version: tuple[int, int]) -> Frame:
    if version < (3, 0):
        raise ValueError(f"NatNet {version[0]}.{version[1]} is not supported")
    sized = _sized(version)
    r = _Reader(payload)
    (frame_number,) = r.take("<i")

    def skip_sized() -> bool:
        if not sized:
            return False
        _count(r)
        (n,) = r.take("<i")
        r.skip(n)
        return True

    if not skip_sized():  # marker sets
        for _ in range(_count(r)):
            r.cstring()
            r.skip(12 * _count(r, 100000))
    if not skip_sized():  # legacy other markers
        r.skip(12 * _count(r, 100000))
    n = _count(r)
    if sized:
        r.take("<i")
    bodies = []
    for _ in range(n):
        rb_id, x, y, z, qx, qy, qz, qw, err, params = r.take(_RB)
        values = (x, y, z, qx, qy, qz, qw, err)
        if not all(math.isfinite(v) for v in values):
            raise ValueError("a rigid body with a non-finite value")
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if not 0.9 < norm < 1.1 or max(abs(x), abs(y), abs(z)) > 1000.0:
            raise ValueError("a rigid body with an invalid pose")
        bodies.append(RigidBody(rb_id, (x, y, z), (qx / norm, qy / norm, qz / norm, qw / norm),
                                err, bool(params & 1)))
    if not skip_sized():  # skeletons
        for _ in range(_count(r)):
            r.take("<i")
            r.skip(_RB.size * _count(r))
    if sized:
        skip_sized()  # assets
    if not skip_sized():  # labeled markers
        r.skip(_LABELED.size * _count(r, 100000))
    for _ in range(2):  # force plates, devices
        if not skip_sized():
            for _ in range(_count(r)):
                r.take("<i")
                for _ in range(_count(r, 1000)):
                    r.skip(4 * _count(r, 100000))
    _, _, timestamp, exposure, received, transmit = r.take("<IIdQQQ")
    if sized:
        r.take("<II")
    r.take("<hi")  # params, end of data
    return Frame(frame_number, tuple(bodies), timestamp, exposure, received, transmit)
