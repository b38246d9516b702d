"""`AprilTagCamera`: blocks tracked by AprilTags on their bottom faces, seen by a camera under
a transparent table (thesis 3.6.3), behind the pose source's ports (`<body>.pose_measured`,
`packet_counts(context)`).

Simulated (`source` empty): a tag texture is put under each tracked body (a thin box with a
perception role only, so Meshcat does not draw it), a Drake `RgbdSensor` with its own
headless `RenderEngineVtk` looks up from `X_WC`, and the system renders a frame every
1 / `rate_hz` s and sends it to the detector process. The frame's poses are published
`latency` later (rounded up to whole frames, at least one): the update waits for them if
the detector is late, so a run is reproducible whatever the machine's speed, and the
detector works on one frame while the simulation advances to the next. Each measurement's
stamp is its frame's capture time.

Real (`source` a device: `/dev/video0`, `0`, or anything `cv2.VideoCapture` opens): the
detector process opens the device and captures and detects at most `rate_hz` frames a
second; a periodic update drains its results without blocking, each stamped with its age
(`stamp = t_context - (wall_now - wall_capture)`, `hardware.clock`). A device that does not
open is a `DeviceError`: one line and exit 2, before any run folder exists.

Poses: X_WB = X_WC X_CT X_TB, where X_CT comes from the tag's corners intersected with the
tag's known plane (`method: plane`) or from AprilTag's own pose (`method: pnp`); see
`hardware.apriltag.estimate`. Block i carries tag id i unless `tag_ids` says otherwise.

Drake's `yaml_load_typed` needs real type objects: no `from __future__ import annotations`.
"""

import atexit
import dataclasses as dc
import math
import os
import queue
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import weakref
from multiprocessing.connection import Connection
from pathlib import Path

import numpy as np
from pydrake.common.schema import Transform
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Box,
    GeometryInstance,
    PerceptionProperties,
    RenderEngineVtkParams,
    Rgba,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder, LeafSystem, State

from hardware.apriltag.tags import FAMILIES
from hardware.clock import context_stamp
from hardware.device_errors import DeviceError
from planning.value_checks import (
    COUNT,
    NON_NEGATIVE,
    NON_NEGATIVE_INT,
    POSITIVE,
    SEED,
    Check,
    one_of,
    vector,
)

# Thickness of the tag's box and its gap below the body's bottom face, m.
TAG_THICKNESS = 1e-4
TAG_GAP = 1e-4
# Seconds the simulated camera's update waits for a late frame's detections before it
# gives up on the detector process.
WORKER_TIMEOUT = 30.0

FRACTION_OPEN = Check("a number in (0, 1]", lambda v: 0 < v <= 1)
DECIMATE = Check("a number >= 1", lambda v: v >= 1)


@dc.dataclass
class AprilTagCamera:
    """A camera under the table reading a tag on each tracked body's bottom face."""

    # Empty: a simulated camera (Drake RgbdSensor). Else the real camera OpenCV opens: a
    # device path (/dev/video0) or index ("0"); `camera_intrinsics` then required.
    source: str = ""
    # Tracked bodies; empty: those the station asks for (every block).
    bodies: list[str] = dc.field(default_factory=list)
    # Pose of the camera (OpenCV frame: x right, y down, z along the view) in the world:
    # the default is 0.5 m below the world origin looking straight up.
    X_WC: Transform = dc.field(default_factory=lambda: Transform(translation=[0, 0, -0.5]))
    # Image size, pixels (a real camera is asked for this size and must deliver it).
    width: int = 1280
    height: int = 720
    # Focal length of the simulated camera, pixels (fx = fy; principal point at the image
    # centre). 900 px at 1280 px is a 71 degree horizontal field of view.
    focal_length: float = 900.0
    # A real camera's calibration [fx, fy, cx, cy] (OpenCV's convention, pixels) and its
    # OpenCV distortion coefficients [k1, k2, p1, p2(, k3, ...)]; empty: `focal_length` and
    # the image centre, no distortion.
    camera_intrinsics: list[float] = dc.field(default_factory=list)
    distortion: list[float] = dc.field(default_factory=list)
    # Frames per second captured and detected.
    rate_hz: float = 10.0
    # Simulated camera: capture to publication, s (rounded up to whole frames, >= 1).
    latency: float = 0.1
    # AprilTag family of the tags.
    family: str = "tag36h11"
    # Edge of the whole tag image (its white border included) over the body's smaller side:
    # 1 covers the bottom face (tag36h11: the black square is then 0.8 of the side).
    tag_fraction: float = 1.0
    # Tag id of each body; a body not named: its index in the tracked list (block_i -> i).
    tag_ids: dict[str, int] = dc.field(default_factory=dict)
    # pupil-apriltags' detector settings (quad_decimate 2 halves the image for the quad
    # search; the corners are refined at full resolution).
    quad_decimate: float = 2.0
    nthreads: int = 1
    decode_sharpening: float = 0.25
    # Detections with more corrected bits than this are ignored.
    max_hamming: int = 0
    # "plane": corners intersected with the tag's known plane; "pnp": AprilTag's pose.
    method: str = "plane"
    # Plane fits whose rms corner residual exceeds this fraction of the tag are ignored.
    max_residual: float = 0.05
    # Simulated camera realism: Gaussian blur (sigma, pixels), Gaussian noise (grey levels
    # of 255) and rendering at `supersample` times the size, averaged down (anti-aliasing).
    blur: float = 0.8
    noise: float = 2.0
    supersample: int = 1
    # Seed of the simulated noise; unset: the scenario's `random_seed`.
    seed: int | None = None
    # Seconds to wait for the detector process (and a real camera's first frame).
    startup_timeout: float = 20.0

    __checks__ = {"width": COUNT, "height": COUNT, "focal_length": POSITIVE,
                  "camera_intrinsics": vector(0, 4, item=POSITIVE),
                  "distortion": vector(0, 4, 5, 8, 12, 14), "rate_hz": POSITIVE,
                  "latency": NON_NEGATIVE, "family": one_of(*FAMILIES),
                  "tag_fraction": FRACTION_OPEN, "quad_decimate": DECIMATE, "nthreads": COUNT,
                  "decode_sharpening": NON_NEGATIVE, "max_hamming": NON_NEGATIVE_INT,
                  "method": one_of("plane", "pnp"), "max_residual": POSITIVE,
                  "blur": NON_NEGATIVE, "noise": NON_NEGATIVE, "supersample": COUNT,
                  "seed": SEED, "startup_timeout": POSITIVE}

    def intrinsics(self) -> tuple[float, float, float, float]:
        """(fx, fy, cx, cy) in OpenCV's pixel convention."""
        if self.camera_intrinsics:
            return tuple(float(v) for v in self.camera_intrinsics)
        f = self.focal_length
        return (f, f, (self.width - 1) / 2, (self.height - 1) / 2)

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant, bodies: list[str],
               random_seed: int) -> "AprilTagPoseSource":
        """Adds the camera (simulated: the tags and the RgbdSensor too) tracking `bodies`
        of `plant` (finalized); starts the detector process."""
        config = dc.replace(self, bodies=list(bodies),
                            seed=random_seed if self.seed is None else self.seed)
        if config.source and not config.camera_intrinsics:
            raise DeviceError("pose_source.camera_intrinsics: expected the calibrated "
                              f"[fx, fy, cx, cy] of camera '{config.source}'")
        ids = tag_ids(config)
        scene_graph = _scene_graph(builder)
        plant_context = plant.CreateDefaultContext()
        tags = [_tag_geometry(plant, plant_context, scene_graph, name, config)
                for name in config.bodies]
        spec = _worker_spec(config, ids, tags)
        source = builder.AddNamedSystem("pose_source", AprilTagPoseSource(config, spec))
        if not config.source:
            folder = Path(tempfile.mkdtemp(prefix="apriltag-"))
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
            for name, tag_id, tag in zip(config.bodies, ids, tags, strict=True):
                _add_tag_texture(plant, scene_graph, name, tag_id, tag, config, folder)
            sensor = _add_sensor(builder, scene_graph, config)
            builder.Connect(sensor.color_image_output_port(), source.get_input_port())
        source.start()
        return source


def tag_ids(config: AprilTagCamera) -> list[int]:
    """The tag id of each tracked body, checked: unknown names, duplicates, range."""
    unknown = sorted(set(config.tag_ids) - set(config.bodies))
    if unknown:
        raise DeviceError(f"pose_source.tag_ids: no tracked body named {unknown}")
    ids = [int(config.tag_ids.get(name, i)) for i, name in enumerate(config.bodies)]
    family = FAMILIES[config.family]
    bad = [i for i in ids if not 0 <= i < family.size]
    if bad:
        raise DeviceError(f"pose_source.tag_ids: {config.family} has ids 0..{family.size - 1}"
                          f", got {bad}")
    if len(set(ids)) != len(ids):
        raise DeviceError(f"pose_source.tag_ids: every body needs its own tag, got {ids}")
    return ids


@dc.dataclass(frozen=True)
class _Tag:
    """Where a body's tag is: the body's frame id, the tag's edge (whole image) and black
    square, X_BT, and the heights of the tag plane and the body in the world."""

    frame_id: object
    image_size: float
    tag_size: float
    X_BT: RigidTransform
    z_tag: float
    z_body: float


def _scene_graph(builder: DiagramBuilder) -> SceneGraph:
    graphs = [s for s in builder.GetSystems() if isinstance(s, SceneGraph)]
    if len(graphs) != 1:
        raise DeviceError("pose_source: the AprilTag camera needs the station's SceneGraph")
    return graphs[0]


def _tag_geometry(plant: MultibodyPlant, plant_context: Context, scene_graph: SceneGraph,
                  name: str, config: AprilTagCamera) -> _Tag:
    """The tag under body `name`'s box (its collision box: the face it slides on)."""
    body = plant.GetBodyByName(name)
    frame_id = plant.GetBodyFrameIdOrThrow(body.index())
    inspector = scene_graph.model_inspector()
    boxes = [g for g in inspector.GetGeometries(frame_id, Role.kProximity)
             if isinstance(inspector.GetShape(g), Box)]
    if not boxes:
        raise DeviceError(f"pose_source.bodies: {name} has no box to put a tag under")
    box = inspector.GetShape(boxes[0])
    X_BG = inspector.GetPoseInFrame(boxes[0])
    bottom = X_BG.translation()[2] - box.height() / 2
    image_size = config.tag_fraction * min(box.width(), box.depth())
    tag_size = image_size * FAMILIES[config.family].black_fraction
    center = X_BG.translation()
    X_BT = RigidTransform([center[0], center[1], bottom - TAG_GAP - TAG_THICKNESS])
    X_WB = plant.EvalBodyPoseInWorld(plant_context, body)
    z_body = float(X_WB.translation()[2])
    if abs(X_WB.rotation().matrix()[2, 2] - 1) > 1e-9:
        raise DeviceError(f"pose_source.bodies: {name} is not upright (its tag must face "
                          "the camera below)")
    return _Tag(frame_id, image_size, tag_size, X_BT, z_body + float(X_BT.translation()[2]),
                z_body)


def _add_tag_texture(plant: MultibodyPlant, scene_graph: SceneGraph, name: str, tag_id: int,
                     tag: _Tag, config: AprilTagCamera, folder: Path) -> None:
    """A thin box under the body whose faces show the tag (a perception role only)."""
    from hardware.apriltag.tags import write_tag_png

    png = write_tag_png(config.family, tag_id, folder)
    X_BG = RigidTransform(tag.X_BT.translation() + [0, 0, TAG_THICKNESS / 2])
    geometry = scene_graph.RegisterGeometry(
        plant.get_source_id(), tag.frame_id,
        GeometryInstance(X_BG, Box(tag.image_size, tag.image_size, TAG_THICKNESS),
                         f"{name}_apriltag"))
    props = PerceptionProperties()
    props.AddProperty("phong", "diffuse", Rgba(1, 1, 1, 1))
    props.AddProperty("phong", "diffuse_map", str(png))
    scene_graph.AssignRole(plant.get_source_id(), geometry, props)


def _add_sensor(builder: DiagramBuilder, scene_graph: SceneGraph, config: AprilTagCamera):
    from pydrake.geometry import (
        ClippingRange,
        ColorRenderCamera,
        DepthRange,
        DepthRenderCamera,
        MakeRenderEngineVtk,
        RenderCameraCore,
    )
    from pydrake.systems.sensors import CameraInfo, RgbdSensor

    renderer = "apriltag_camera"
    while scene_graph.HasRenderer(renderer):
        renderer += "_"
    scene_graph.AddRenderer(renderer, MakeRenderEngineVtk(RenderEngineVtkParams()))
    ss = config.supersample
    fx, fy, cx, cy = config.intrinsics()
    # Measured: RenderEngineVtk draws the principal point half a pixel before the
    # CameraInfo's (in OpenCV's convention, pixel centres at integers), so it is declared
    # half a pixel later: the (averaged-down) image then has its principal point at (cx, cy).
    info = CameraInfo(config.width * ss, config.height * ss, fx * ss, fy * ss,
                      (cx + 0.5) * ss, (cy + 0.5) * ss)
    core = RenderCameraCore(renderer, info, ClippingRange(0.01, 10.0), RigidTransform())
    sensor = RgbdSensor(scene_graph.world_frame_id(), config.X_WC.GetDeterministicValue(),
                        ColorRenderCamera(core, False),
                        DepthRenderCamera(core, DepthRange(0.011, 9.9)))
    builder.AddNamedSystem("apriltag_sensor", sensor)
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor


def _worker_spec(config: AprilTagCamera, ids: list[int], tags: list[_Tag]) -> dict:
    fx, fy, cx, cy = config.intrinsics()
    sizes = {round(t.tag_size, 9) for t in tags}
    if len(sizes) > 1:
        raise DeviceError("pose_source.bodies: the tracked bodies need tags of one size "
                          f"(pupil-apriltags takes one tag_size), got {sorted(sizes)} m")
    return dict(
        source=config.source, family=config.family, nthreads=config.nthreads,
        quad_decimate=config.quad_decimate, decode_sharpening=config.decode_sharpening,
        max_hamming=config.max_hamming, method=config.method,
        max_residual=config.max_residual, intrinsics=(fx, fy, cx, cy),
        distortion=list(config.distortion),
        X_WC=config.X_WC.GetDeterministicValue().GetAsMatrix4(),
        tags={tag_id: (i, t.z_tag, t.X_BT.inverse().GetAsMatrix4(), t.z_body)
              for i, (tag_id, t) in enumerate(zip(ids, tags, strict=True))},
        tag_size=tags[0].tag_size if tags else 0.01, width=config.width,
        height=config.height, rate_hz=config.rate_hz, blur=config.blur, noise=config.noise,
        seed=int(config.seed or 0), startup_timeout=config.startup_timeout)


class AprilTagPoseSource(LeafSystem):
    """The Diagram's end of the detector process: `<body>.pose_measured` outputs; a
    simulated camera's `color_image` input."""

    def __init__(self, config: AprilTagCamera, spec: dict):
        from hardware.pose_source import PoseMeasurement  # it imports this module

        super().__init__()
        self._config, self._spec = config, spec
        self._names = list(config.bodies)
        self._simulated = not config.source
        self._period = 1.0 / config.rate_hz
        self._latency_frames = max(1, math.ceil(config.latency / self._period - 1e-9))
        self._sent: dict[int, float] = {}
        self._results: dict[int, tuple] = {}
        self._counts = dict(frames=0, detected=0, missed=0, unknown=0, rejected=0,
                            duplicate=0, skipped=0)
        self._ms: list[float] = []
        self._process = None
        self._state = self.DeclareAbstractState(AbstractValue.Make(
            {"last": [PoseMeasurement()] * len(self._names), "counts": dict(self._counts)}))
        for i, name in enumerate(self._names):
            self.DeclareAbstractOutputPort(
                f"{name}.pose_measured", lambda: AbstractValue.Make(PoseMeasurement()),
                lambda context, out, i=i: out.set_value(
                    context.get_abstract_state(self._state).get_value()["last"][i]),
                prerequisites_of_calc={self.abstract_state_ticket(self._state)})
        if self._simulated:
            from pydrake.systems.sensors import ImageRgba8U

            self.DeclareAbstractInputPort("color_image", AbstractValue.Make(ImageRgba8U()))
            self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._simulate)
        else:
            self.DeclarePeriodicUnrestrictedUpdateEvent(self._period / 2, 0.0, self._poll)

    # The detector process.

    def start(self) -> None:
        """Starts the detector process; waits for it (and a real camera) to be ready."""
        parent, child = socket.socketpair()
        path = [p or os.getcwd() for p in sys.path]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
        self._process = subprocess.Popen(
            [sys.executable, "-m", "hardware.apriltag.worker", str(child.fileno())],
            pass_fds=[child.fileno()], env=env, stdin=subprocess.DEVNULL)
        child.close()
        self._conn = Connection(parent.detach())
        self._outbox: queue.Queue = queue.Queue()
        self._sender = threading.Thread(target=_send_all, args=(self._conn, self._outbox),
                                        name="apriltag-sender", daemon=True)
        self._sender.start()
        self._finalizer = weakref.finalize(self, _stop, self._process, self._outbox,
                                           self._conn)
        self._outbox.put(self._spec)
        deadline = time.monotonic() + self._config.startup_timeout + 5.0
        while True:
            wait = deadline - time.monotonic()
            message = self._conn.recv() if wait > 0 and self._poll_conn(wait) else None
            if message is None:
                self.close()
                raise DeviceError(
                    f"pose_source: the AprilTag detector process did not start within "
                    f"{self._config.startup_timeout + 5:g} s")
            if message[0] == "ready":
                return
            if message[0] == "error":
                self.close()
                raise DeviceError(message[1])

    def _poll_conn(self, timeout: float) -> bool:
        try:
            return self._conn.poll(timeout)
        except (EOFError, OSError):
            return False

    def close(self) -> None:
        """Stops the detector process."""
        if self._process is not None:
            self._finalizer()

    def _receive(self, timeout: float | None) -> bool:
        """Takes one message from the detector (waiting up to `timeout`, None: not at
        all); False if there was none."""
        try:
            if not self._conn.poll(0.0 if timeout is None else timeout):
                return False
            message = self._conn.recv()
        except (EOFError, OSError):
            raise RuntimeError("pose_source: the AprilTag detector process ended") from None
        if message[0] == "error":
            raise RuntimeError(f"pose_source: AprilTag detector: {message[1]}")
        if message[0] == "result":
            self._results[message[1]] = message
        return True

    # Updates.

    def _simulate(self, context: Context, state: State) -> None:
        import cv2

        t = context.get_time()
        k = round(t / self._period)
        if k not in self._sent:
            rgba = self.get_input_port().Eval(context).data
            gray = cv2.cvtColor(np.ascontiguousarray(rgba[:, :, :3]), cv2.COLOR_RGB2GRAY)
            self._outbox.put(("frame", k, time.monotonic(), t, gray))
            self._sent[k] = t
        due = sorted(j for j in self._sent if j <= k - self._latency_frames)
        deadline = time.monotonic() + WORKER_TIMEOUT
        for j in due:
            while j not in self._results:
                if time.monotonic() > deadline:
                    raise RuntimeError("pose_source: the AprilTag detector process sent no "
                                       f"detections for {WORKER_TIMEOUT:g} s")
                self._receive(0.5)
        self._publish(context, state, [self._results.pop(j) for j in due], None)
        for j in due:
            del self._sent[j]

    def _poll(self, context: Context, state: State) -> None:
        results = []
        while self._receive(None):
            pass
        results = [self._results.pop(j) for j in sorted(self._results)]
        self._publish(context, state, results, time.monotonic())

    def _publish(self, context: Context, state: State, results: list[tuple],
                 now: float | None) -> None:
        from hardware.pose_source import PoseMeasurement

        old = context.get_abstract_state(self._state).get_value()
        last = list(old["last"])
        t = context.get_time()
        for _, _, wall_capture, t_capture, poses, stats in results:
            stamp = t_capture if now is None else context_stamp(t, wall_capture, now)
            self._counts["frames"] += 1
            self._counts["detected"] += len(poses)
            self._counts["missed"] += len(self._names) - len(poses)
            for key in ("unknown", "rejected", "duplicate"):
                self._counts[key] += stats[key]
            self._ms.append(stats["ms"])
            for i, X in poses.items():
                last[i] = PoseMeasurement(RigidTransform(X), stamp)
        if results or now is None:
            state.get_mutable_abstract_state(self._state).set_value(
                {"last": last, "counts": dict(self._counts)})

    def packet_counts(self, context: Context) -> tuple[int, int]:
        """(body measurements expected: frames x bodies, those whose tag was not found)."""
        c = context.get_abstract_state(self._state).get_value()["counts"]
        return c["frames"] * len(self._names), c["missed"]

    def status(self, context: Context) -> dict:
        """The counters, and the detector's milliseconds per frame (p50, p95)."""
        c = dict(context.get_abstract_state(self._state).get_value()["counts"])
        if self._ms:
            c["detect_ms_p50"], c["detect_ms_p95"] = (float(v) for v in
                                                      np.percentile(self._ms, [50, 95]))
        return c


def _send_all(conn: Connection, outbox: queue.Queue) -> None:
    """The sender thread: a frame is about 1 MB, more than a socket buffers, so sends
    block until the detector reads; this keeps the simulation from waiting for that."""
    while True:
        message = outbox.get()
        if message is None:
            return
        try:
            conn.send(message)
        except OSError:
            return


def _stop(process: subprocess.Popen, outbox: queue.Queue, conn: Connection) -> None:
    outbox.put(("stop",))
    outbox.put(None)
    try:
        process.wait(timeout=2.0)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=2.0)
    conn.close()
