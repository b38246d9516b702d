"""Pose source: the motion-capture (OptiTrack) or tag (AprilTag) system that measures the
planar pose of tracked bodies.

The contract, shared by every implementation: for each tracked body named `<body>`, an
abstract-valued output port `<body>.pose_measured` carrying a `PoseMeasurement`. The
measurement is held between packets: a consumer that needs fresh data checks `stamp`.
"""


import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import (
    Context,
    DiagramBuilder,
    LeafSystem,
    State,
)

from hardware.apriltag.camera import AprilTagCamera
from hardware.natnet.client import NatNetOptiTrack
from planning.value_checks import NON_NEGATIVE, POSITIVE, PROBABILITY, SEED


@dc.dataclass(frozen=True)
class PoseMeasurement:
    """One pose packet of one tracked body."""

    # X_WB, the measured pose of the body in the world.
    pose: RigidTransform = dc.field(default_factory=RigidTransform)
    # When the pose was captured (seconds of simulated or wall time); NaN until the first
    # packet has been received.
    stamp: float = math.nan

    @property
    def valid(self) -> bool:
        """True once a packet has been received."""
        return not math.isnan(self.stamp)


@dc.dataclass
class SimOptiTrack:
    """A simulated OptiTrack: it samples the true pose of each tracked body from the
    plant, adds Gaussian noise, drops packets at random and delivers the rest after a
    latency. Noise is drawn from a generator seeded by (seed, sample index), so a run is
    reproducible and has no hidden random state."""

    # Names of the tracked bodies (plant body names); each gets `<body>.pose_measured`.
    bodies: list[str] = dc.field(default_factory=lambda: ["rectangle"])
    # Sample rate in Hz (OptiTrack cameras run at 120-360 Hz).
    rate_hz: float = 120.0
    # Delay from capture to delivery, seconds; rounded up to a whole number of samples.
    latency: float = 0.01
    # Standard deviation of the position noise on x and y, metres (the thesis quotes
    # about 2 mm accuracy for its 5-camera system, section 2.6.2).
    position_noise: float = 0.0005
    # Standard deviation of the yaw noise, radians.
    yaw_noise: float = 0.002
    # Probability that a packet is lost (the last received pose is then held).
    dropout_probability: float = 0.0
    # Seed of the noise and dropout draws; unset: the scenario's `random_seed`.
    seed: int | None = None

    __checks__ = {"rate_hz": POSITIVE, "latency": NON_NEGATIVE, "position_noise": NON_NEGATIVE,
                  "yaw_noise": NON_NEGATIVE, "dropout_probability": PROBABILITY, "seed": SEED}

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant, bodies: list[str],
               random_seed: int) -> "SimulatedOptiTrack":
        """Adds the simulated OptiTrack measuring `bodies` of `plant` (finalized)."""
        config = dc.replace(self, bodies=list(bodies),
                            seed=random_seed if self.seed is None else self.seed)
        source = builder.AddNamedSystem("pose_source", SimulatedOptiTrack(plant, config))
        builder.Connect(plant.get_body_poses_output_port(), source.get_input_port())
        return source


PoseSourceConfig = SimOptiTrack | NatNetOptiTrack | AprilTagCamera
"""The pose-source implementations a scenario can name (a real one joins this union). Each
has `add_to(builder, plant, bodies, random_seed)`, returning a system with one
`<body>.pose_measured` output per body and `packet_counts(context)`."""


@dc.dataclass(frozen=True)
class _Packet:
    release_time: float
    measurement: PoseMeasurement


@dc.dataclass(frozen=True)
class _SourceState:
    """The simulated source's state: packets in flight (body index, packet) in release order,
    the last delivered measurement of each body, and the packet counters."""

    pending: tuple[tuple[int, _Packet], ...]
    last: tuple[PoseMeasurement, ...]
    sent: int = 0
    dropped: int = 0

    def __deepcopy__(self, memo: dict) -> "_SourceState":
        """The state itself: it is immutable and `_sample` sets a new one. Drake clones an
        abstract state (a deep copy) at every event; copying the 32 measurements and the
        packets in flight took 4.5 of the 19.6 s outside planning in Word-IcRa's first
        simulated minute (53.6 -> 49.1 s wall)."""
        return self


class SimulatedOptiTrack(LeafSystem):
    """Samples `body_poses` periodically and publishes `<body>.pose_measured` ports.

    State (abstract, changed only in the periodic update): the pending packets and the
    last delivered measurement of each body, and counters of sent and dropped packets.
    """

    def __init__(self, plant: MultibodyPlant, config: SimOptiTrack):
        super().__init__()
        if config.rate_hz <= 0:
            raise ValueError(f"pose_source.rate_hz must be positive, got {config.rate_hz}")
        if not 0.0 <= config.dropout_probability < 1.0:
            raise ValueError("pose_source.dropout_probability must be in [0, 1)")
        if config.seed is None:
            config = dc.replace(config, seed=0)
        self._config = config
        self._period = 1.0 / config.rate_hz
        self._latency_steps = max(0, math.ceil(config.latency / self._period - 1e-9))
        self._body_indices = [int(plant.GetBodyByName(name).index()) for name in config.bodies]
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(self._initial_state()))
        for i, name in enumerate(config.bodies):
            self.DeclareAbstractOutputPort(
                f"{name}.pose_measured",
                alloc=lambda: AbstractValue.Make(PoseMeasurement()),
                calc=lambda context, output, i=i: output.set_value(
                    context.get_abstract_state(self._state_index).get_value().last[i]
                ),
                prerequisites_of_calc={self.abstract_state_ticket(self._state_index)},
            )
        self.DeclarePeriodicUnrestrictedUpdateEvent(
            period_sec=self._period, offset_sec=0.0, update=self._sample
        )

    def _initial_state(self) -> _SourceState:
        return _SourceState(pending=(), last=(PoseMeasurement(),) * len(self._config.bodies))

    def _noisy(self, X_WB: RigidTransform, rng: np.random.Generator) -> RigidTransform:
        c = self._config
        p = X_WB.translation().copy()
        p[:2] += rng.normal(0.0, c.position_noise, size=2) if c.position_noise > 0 else 0.0
        yaw_error = rng.normal(0.0, c.yaw_noise) if c.yaw_noise > 0 else 0.0
        return RigidTransform(RotationMatrix.MakeZRotation(yaw_error) @ X_WB.rotation(), p)

    def _sample(self, context: Context, state: State) -> None:
        t = context.get_time()
        old = context.get_abstract_state(self._state_index).get_value()
        pending, last = list(old.pending), list(old.last)
        sent, dropped = old.sent, old.dropped
        k = round(t / self._period)
        rng = np.random.default_rng([self._config.seed, k])
        poses = self.get_input_port().Eval(context)
        release = t + self._latency_steps * self._period
        for i, body in enumerate(self._body_indices):
            sent += 1
            if rng.random() < self._config.dropout_probability:
                dropped += 1
                continue
            measured = PoseMeasurement(self._noisy(poses[body], rng), t)
            pending.append((i, _Packet(release, measured)))
        delivered = 0
        while delivered < len(pending) and pending[delivered][1].release_time <= t + 1e-9:
            i, packet = pending[delivered]
            last[i] = packet.measurement
            delivered += 1
        new = _SourceState(tuple(pending[delivered:]), tuple(last), sent, dropped)
        state.get_mutable_abstract_state(self._state_index).set_value(new)

    def packet_counts(self, context: Context) -> tuple[int, int]:
        """(packets sampled, packets dropped) so far, from this system's context."""
        s = context.get_abstract_state(self._state_index).get_value()
        return s.sent, s.dropped


def apply_pose_source_config(
    config: PoseSourceConfig, builder: DiagramBuilder, plant: MultibodyPlant,
    bodies: list[str] | None = None, random_seed: int = 0,
) -> SimulatedOptiTrack:
    """Adds the pose source named by `config` to `builder`, measuring `bodies` (default:
    the config's), seeded by the config's seed or else `random_seed`. The station exports
    its `<body>.pose_measured` ports under the same names."""
    return config.add_to(builder, plant, config.bodies if bodies is None else bodies,
                         random_seed)


def planar_pose(X: RigidTransform) -> tuple[float, float, float]:
    """(x, y, yaw) of a pose whose z axis is (nearly) vertical."""
    return (*X.translation()[:2], RollPitchYaw(X.rotation()).yaw_angle())
