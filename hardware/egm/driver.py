"""`EgmAbbDriver`: the ABB IRB 140 over EGM, behind the simulated driver's ports.

`add_to` starts the bridge process (`hardware.egm.bridge`), waits up to `startup_timeout`
for the robot controller's first valid `EgmRobot` with motors on and EGM and RAPID running
(else a one-line DeviceError: exit 2), starts the plant's arm at the measured position
and adds `EgmArm`, a LeafSystem with the station's ports:

- input `abb.position` (6): commanded joints, sent to the bridge every `update_period`;
- outputs `abb.position_measured` (6), `abb.state_estimated` (12) from the feedback;
- output `abb.status`: an `EgmStatus` (motor, EGM and RAPID states, last feedback age,
  packets received, lost, stale, rejected, sent).

As in Drake's manipulation station with hardware, the plant is for visualization and
kinematics only: its arm follows the measured joints (PD on the plant, no contact: the
arm's collision geometry is filtered out), nothing simulated drives the robot.
The run ends with a stop reason (`stop_reason(context)`) when the bridge stopped (feedback
older than `feedback_timeout`, motors off, EGM or RAPID stopped, a sequence reset) or went
silent; the bridge then holds the measured position on its own.
"""


import atexit
import dataclasses as dc
import json
import math
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, Context, DiagramBuilder, LeafSystem, State
from pydrake.systems.primitives import StateInterpolatorWithDiscreteDerivative

from hardware.device_errors import DeviceError
from hardware.egm.bridge import parse_address
from hardware.egm.safety import joint_bounds, speed_bounds
from planning.value_checks import POSITIVE, Check

if TYPE_CHECKING:
    from hardware.arm_driver import ArmPorts

REPO = Path(__file__).resolve().parents[2]
ADDRESS = Check("HOST:PORT", None)
FRACTION_POSITIVE = Check("a number in (0, 1]", lambda v: 0 < v <= 1)
MARGIN = Check("a margin in [0, 10] degrees", lambda v: 0 <= v <= 10)
STATES = {0: "undefined", 1: "on", 2: "off"}
MCI = {0: "undefined", 1: "error", 2: "stopped", 3: "running"}
RAPID = {0: "undefined", 1: "stopped", 2: "running"}


@dc.dataclass
class EgmAbbDriver:
    """The real ABB arm over Externally Guided Motion (joint mode, EGMRunJoint)."""

    # Name of the arm's model instance in the scenario's directives (limits, visualization).
    model_name: str = "abb_irb140"
    # Where the bridge listens for the controller's EgmRobot messages (the controller's
    # UDPUC device's remote address and port).
    listen: str = "127.0.0.1:6510"
    # Targets stay this far inside the model's joint limits, degrees.
    joint_margin_deg: float = 1.0
    # Joint speeds of the targets are at most this fraction of the IRB 140's rated speeds.
    speed_fraction: float = 0.25
    # Feedback older than this (s) stops the run and holds the measured position.
    feedback_timeout: float = 0.05
    # Seconds to wait at start for the controller's first EgmRobot (else exit 2).
    startup_timeout: float = 10.0
    # The speed bound allows at most this much time between two sends, s (no jump after a
    # gap in the feedback).
    max_send_gap: float = 0.012
    # Period of the Diagram's exchange with the bridge, s.
    update_period: float = 0.004
    # Gains of the plant's arm following the measured joints (visualization only).
    kp: float = 4.0e4
    kd: float = 2.0e3
    # A CSV file the bridge writes every target it sends to (empty: none).
    target_log: str = ""

    __checks__ = {"joint_margin_deg": MARGIN, "speed_fraction": FRACTION_POSITIVE,
                  "feedback_timeout": POSITIVE, "startup_timeout": POSITIVE,
                  "max_send_gap": POSITIVE, "update_period": POSITIVE, "kp": POSITIVE,
                  "kd": POSITIVE}

    def prepare(self, plant: MultibodyPlant) -> None:
        """Before Finalize: the plant's arm follows the measured joints (PD, no gravity)."""
        from hardware.arm_driver import prepare_sim_arm  # it imports this module

        try:
            parse_address(self.listen)
        except ValueError as e:
            raise DeviceError(f"arm_driver.listen: {e}") from None
        prepare_sim_arm(plant, self)

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant) -> "ArmPorts":
        """After Finalize: starts the bridge, waits for the robot, adds `EgmArm`."""
        return add_egm_arm(self, builder, plant)


@dc.dataclass(frozen=True)
class EgmStatus:
    """What `abb.status` carries."""

    state: str = "waiting"       # waiting, running, stopped
    reason: str = ""             # why stopped (or why still waiting)
    motors: str = "undefined"
    egm: str = "undefined"       # the MCI state
    rapid: str = "undefined"
    feedback_age: float = math.inf
    received: int = 0
    lost: int = 0                # sequence gaps
    stale: int = 0               # reordered or duplicated, dropped
    rejected: int = 0            # did not parse or invalid content
    sent: int = 0

    @property
    def dropped(self) -> int:
        return self.lost + self.stale


class EgmArm(LeafSystem):
    """The Diagram's end of the bridge (see the module's docstring)."""

    def __init__(self, config: EgmAbbDriver, lower, upper, rated):
        super().__init__()
        self._config = config
        lo, hi = joint_bounds(lower, upper, math.radians(config.joint_margin_deg))
        self._bridge_config = {
            "listen": config.listen, "lo": lo.tolist(), "hi": hi.tolist(),
            "v_max": speed_bounds(rated, config.speed_fraction).tolist(),
            "dt_cap": config.max_send_gap, "feedback_timeout": config.feedback_timeout,
            "target_log": config.target_log,
        }
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(("127.0.0.1", 0))
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._process: subprocess.Popen | None = None
        self._ctl: tuple[str, int] | None = None
        self._latest: dict = {}
        self._last_heard = math.nan
        self.DeclareVectorInputPort("abb.position", 6)
        self._state = self.DeclareAbstractState(AbstractValue.Make({}))
        self.DeclareVectorOutputPort(
            "abb.position_measured", 6, self._calc_position,
            prerequisites_of_calc={self.abstract_state_ticket(self._state)})
        self.DeclareVectorOutputPort(
            "abb.state_estimated", 12, self._calc_state,
            prerequisites_of_calc={self.abstract_state_ticket(self._state)})
        self.DeclareAbstractOutputPort(
            "abb.status", lambda: AbstractValue.Make(EgmStatus()),
            lambda context, out: out.set_value(self.status_of(context)),
            prerequisites_of_calc={self.abstract_state_ticket(self._state)})
        self.DeclarePeriodicUnrestrictedUpdateEvent(config.update_period, 0.0, self._update)
        self.DeclarePeriodicPublishEvent(config.update_period, 0.0, self._send)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)

    # -- the bridge process
    def start(self) -> np.ndarray:
        """Starts the bridge and waits for the robot; returns the measured joints (rad)."""
        c = self._config
        cfg = dict(self._bridge_config, status_port=self._sock.getsockname()[1])
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]))
        self._process = subprocess.Popen(
            [sys.executable, "-m", "hardware.egm.bridge", json.dumps(cfg)], env=env,
            stdin=subprocess.DEVNULL)
        atexit.register(self.close)
        deadline = time.monotonic() + c.startup_timeout
        last = {}
        while time.monotonic() < deadline:
            self._sock.settimeout(max(0.01, min(0.2, deadline - time.monotonic())))
            try:
                msg = json.loads(self._sock.recv(65536))
            except (TimeoutError, ValueError):
                if self._process.poll() is not None:
                    break
                continue
            if "error" in msg:
                self.close()
                raise DeviceError(f"arm_driver.listen: {msg['error']}")
            if "hello" in msg:
                self._ctl = ("127.0.0.1", int(msg["hello"]))
                continue
            last = msg
            if msg.get("state") == "running" and msg.get("q") is not None:
                self._accept(msg)
                self._sock.setblocking(False)
                return np.array(msg["q"])
        self.close()
        seen = (f"; got {last['received']} datagrams, {last['rejected']} rejected"
                f"{', states: ' + last['reason'] if last.get('reason') else ''}"
                if last.get("received") else "")
        raise DeviceError(
            f"arm_driver: no EgmRobot with motors on and EGM and RAPID running on udp "
            f"{c.listen} within {c.startup_timeout:g} s{seen} (is the controller's EGM "
            "session started and sending to this address?)")

    def close(self) -> None:
        """Stops the bridge process (idempotent)."""
        p, self._process = self._process, None
        if p is None:
            return
        if self._ctl is not None and p.poll() is None:
            try:
                self._sock.sendto(b'{"stop": true}', self._ctl)
            except OSError:
                pass
        try:
            p.wait(timeout=1.0)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5.0)

    def _accept(self, msg: dict) -> None:
        self._latest = msg
        self._last_heard = time.monotonic()

    def _drain(self) -> None:
        while True:
            try:
                data = self._sock.recv(65536)
            except (BlockingIOError, OSError):
                return
            try:
                msg = json.loads(data)
            except ValueError:
                continue
            if "state" in msg:
                self._accept(msg)

    # -- events
    def _update(self, context: Context, state: State) -> None:
        self._drain()
        state.get_mutable_abstract_state(self._state).set_value(dict(self._latest))

    def _send(self, context: Context) -> None:
        if self._ctl is None or self._process is None:
            return
        q = self.get_input_port().Eval(context)
        if np.all(np.isfinite(q)):
            try:
                self._sock.sendto(json.dumps({"q": list(map(float, q))}).encode(), self._ctl)
            except OSError:
                pass

    # -- outputs
    def _q(self, context: Context) -> np.ndarray:
        s = context.get_abstract_state(self._state).get_value()
        return np.array(s["q"]) if s.get("q") is not None else np.zeros(6)

    def _calc_position(self, context: Context, out: BasicVector) -> None:
        out.SetFromVector(self._q(context))

    def _calc_state(self, context: Context, out: BasicVector) -> None:
        s = context.get_abstract_state(self._state).get_value()
        out.SetFromVector(np.concatenate([self._q(context), s.get("v", np.zeros(6))]))

    def status_of(self, context: Context) -> EgmStatus:
        s = context.get_abstract_state(self._state).get_value()
        if not s:
            return EgmStatus()
        age = time.monotonic() - s["feedback_time"] if math.isfinite(
            s.get("feedback_time", math.nan)) else math.inf
        return EgmStatus(state=s["state"], reason=s["reason"], motors=STATES.get(s["motor"], "?"),
                         egm=MCI.get(s["mci"], "?"), rapid=RAPID.get(s["rapid"], "?"),
                         feedback_age=age, received=s["received"], lost=s["lost"],
                         stale=s["stale"], rejected=s["rejected"], sent=s["sent"])

    def stop_reason(self, context: Context) -> str:
        """Why the run must end ('' while the robot is commanded)."""
        s = context.get_abstract_state(self._state).get_value()
        if s.get("state") == "stopped":
            return f"arm_driver: {s['reason']}; holding the measured position"
        silent = time.monotonic() - self._last_heard
        if self._process is None or self._process.poll() is not None:
            return "arm_driver: the EGM bridge process ended"
        if silent > max(0.5, 10 * self._config.feedback_timeout):
            return f"arm_driver: no status from the EGM bridge for {silent:.2f} s"
        return ""

    def status(self, context: Context) -> dict:
        """The driver's record for metrics.json."""
        s = context.get_abstract_state(self._state).get_value()
        out = dc.asdict(self.status_of(context))
        out["feedback_age"] = out["feedback_age"] if math.isfinite(out["feedback_age"]) else None
        for key in ("commands", "bad_commands", "send_period_p50", "send_period_p99",
                    "detection_delay", "last_reject", "scheduling"):
            if key in s:
                value = s[key]
                out[key] = None if isinstance(value, float) and not math.isfinite(value) else value
        return out


def add_egm_arm(config: EgmAbbDriver, builder: DiagramBuilder, plant: MultibodyPlant
                ) -> "ArmPorts":
    from hardware.arm_driver import ArmPorts

    arm = plant.GetModelInstanceByName(config.model_name)
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(arm)]
    joints = [j for j in joints if j.num_positions() == 1]
    if len(joints) != 6 or plant.num_positions(arm) != 6:
        raise DeviceError(f"arm_driver.model_name: '{config.model_name}' must have 6 "
                            f"revolute joints for EGM, got {plant.num_positions(arm)}")
    lower = [j.position_lower_limits()[0] for j in joints]
    upper = [j.position_upper_limits()[0] for j in joints]
    rated = [j.velocity_upper_limits()[0] for j in joints]
    _filter_arm_collisions(builder, plant, arm)
    egm = builder.AddNamedSystem("abb.egm", EgmArm(config, lower, upper, rated))
    q0 = egm.start()
    plant.SetDefaultPositions(arm, q0)
    follow = builder.AddNamedSystem(
        "abb.command_interpolator",
        StateInterpolatorWithDiscreteDerivative(6, config.update_period,
                                                suppress_initial_transient=True))
    builder.Connect(egm.GetOutputPort("abb.position_measured"), follow.get_input_port())
    builder.Connect(follow.get_output_port(), plant.get_desired_state_input_port(arm))
    return ArmPorts(position=egm.GetInputPort("abb.position"),
                    position_measured=egm.GetOutputPort("abb.position_measured"),
                    state_estimated=egm.GetOutputPort("abb.state_estimated"))


def _filter_arm_collisions(builder: DiagramBuilder, plant: MultibodyPlant, arm) -> None:
    """The plant's arm is a picture of the real one: it touches nothing."""
    scene_graph = next((s for s in builder.GetSystems() if isinstance(s, SceneGraph)), None)
    if scene_graph is None:
        return
    mine, others = [], []
    for i in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        ids = plant.GetCollisionGeometriesForBody(body)
        (mine if body.model_instance() == arm else others).extend(ids)
    if mine and others:
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration().ExcludeBetween(GeometrySet(mine), GeometrySet(others)))
