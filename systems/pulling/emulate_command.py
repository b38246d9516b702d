"""`primitives emulate SCENARIO`: the scenario's simulated world, in real time, served as
hardware on 127.0.0.1, so that a hardware scenario (`scenarios/*-hil.yaml`) can be run
against it over UDP exactly as against the lab's robot and Motive:

- the ABB controller: `hardware.egm.emulator` (its own process) sends `EgmRobot` messages
  to `--egm-to` at 250 Hz and tracks the targets it gets back; its joints move the
  simulated arm of the station (SimAbbDriver);
- Motive: `hardware.natnet.server.NatNetServer` streams the tracked bodies' true poses over
  NatNet on `--natnet-port` (rigid body ids 1, 2, ... in the order of the scenario's
  `pose_source.bodies`, Y-up);
- faults (`--faults FILE`, see `hardware.faults`) per direction and at given times.

With `--output-dir DIR` it writes `DIR/<time>-emulate-<name>/` with `targets.csv` (every
EgmSensor target received), `egm.json` (the controller's counters and send periods) and
`emulator.json` (initial and final true poses of the bodies, NatNet counts, the world's
achieved real-time rate).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue  # noqa: F401
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from hardware.egm.bridge import parse_address
from hardware.faults import Faults
from hardware.natnet.server import NatNetServer
from hardware.pose_source import SimOptiTrack, planar_pose
from systems import run_folder
from systems.errors import ScenarioError
from systems.paths import SCENARIOS_DIR
from systems.scenario_files import FieldLocator, field_lines, find_file
from systems.yaml_schema import check_document, load_checked, read_yaml

HELP = "serve a scenario's simulated world as hardware (EGM robot, NatNet Motive)"
DESCRIPTION = ("Run the scenario's simulated world in real time and serve it on 127.0.0.1 "
               "as an ABB controller over EGM (EgmRobot to --egm-to at 250 Hz) and as Motive "
               "over NatNet (unicast, --natnet-port), with optional faults; then run a "
               "hardware scenario (scenarios/*-hil.yaml) against it in another terminal.")
REPO = Path(__file__).resolve().parents[2]
log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="a simulated pulling scenario (file or name in "
                        "scenarios/), e.g. straight_pull")
    parser.add_argument("--egm-to", default="127.0.0.1:6510",
                        help="where the EGM driver listens (default 127.0.0.1:6510)")
    parser.add_argument("--natnet-port", type=int, default=1510,
                        help="NatNet command port on 127.0.0.1 (default 1510)")
    parser.add_argument("--natnet-version", default="4.1", choices=["3.0", "3.1", "4.0", "4.1"],
                        help="NatNet layout of the frames (default 4.1)")
    parser.add_argument("--faults", type=Path, help="a faults YAML file (hardware/faults.py)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the fault draws")
    parser.add_argument("--duration", type=float, default=600.0,
                        help="seconds to run at most (default 600; Ctrl-C stops earlier)")
    parser.add_argument("--output-dir", type=Path, default=None,
                        help="write targets.csv, egm.json and emulator.json under this folder")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def load_faults(path: Path) -> Faults:
    """The checked faults of `path`; a mistake is one line `file:line: field: ...`."""
    node = read_yaml(path, ScenarioError, "faults file", allow_empty=True)
    if node is None:
        return Faults()
    check_document(path, node, Faults, ScenarioError)
    faults = load_checked(path, node, Faults, ScenarioError, Faults())
    locator = FieldLocator(path, field_lines(node, path))
    intervals = {"egm_to_driver.blackout": faults.egm_to_driver.blackout,
                 "egm_from_driver.blackout": faults.egm_from_driver.blackout,
                 "natnet.blackout": faults.natnet.blackout,
                 "natnet_tracking_lost": faults.natnet_tracking_lost}
    for name, value in intervals.items():
        if len(value) == 2 and not value[0] <= value[1]:
            raise locator.error(name, f"expected [start, end] with start <= end, got {value}")
    return faults


class EgmLink(LeafSystem):
    """The emulated controller's joints (UDP from its process) as `abb.position`."""

    def __init__(self, q0: np.ndarray):
        super().__init__()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.q = np.array(q0, float)
        self.last_heard = math.nan
        self.DeclareVectorOutputPort("q", 6, self._calc)
        self._state = self.DeclareDiscreteState(self.q)
        self.DeclarePeriodicDiscreteUpdateEvent(0.004, 0.0, self._update)

    def _update(self, context, state) -> None:
        while True:
            try:
                msg = json.loads(self.sock.recv(4096))
            except (BlockingIOError, OSError):
                break
            except ValueError:
                continue
            self.q, self.last_heard = np.array(msg["q"], float), time.monotonic()
        state.get_mutable_vector(self._state).SetFromVector(self.q)

    def _calc(self, context, out: BasicVector) -> None:
        out.SetFromVector(context.get_discrete_state(self._state).get_value())


def run(args: argparse.Namespace) -> int:
    from systems.pulling.scenario import load_scenario
    from systems.pulling.station import build_station

    path = find_file(args.scenario, SCENARIOS_DIR, "scenario file")
    scenario = load_scenario(path)
    if type(scenario.arm_driver).__name__ != "SimAbbDriver" or not isinstance(
            scenario.pose_source, SimOptiTrack):
        raise ScenarioError(f"{path}: arm_driver, pose_source: expected the simulated "
                            "devices (!SimAbbDriver, !SimOptiTrack) to emulate, got "
                            f"{type(scenario.arm_driver).__name__}, "
                            f"{type(scenario.pose_source).__name__}")
    try:
        parse_address(args.egm_to)
    except ValueError as e:
        raise ScenarioError(f"--egm-to: {e}") from None
    if not 0 < args.natnet_port < 65536:
        raise ScenarioError(f"--natnet-port: expected a port in 1..65535, got {args.natnet_port}")
    if not 0 < args.duration < math.inf:
        raise ScenarioError(f"--duration: expected a positive number, got {args.duration}")
    faults = load_faults(args.faults) if args.faults else Faults()
    out = None
    if args.output_dir is not None:
        out = run_folder.make_run_folder(args.output_dir, f"emulate-{scenario.name}")
    station = build_station(scenario)
    plant = station.plant
    arm_context = plant.CreateDefaultContext()
    q0 = plant.GetPositions(arm_context, station.arm)
    builder = DiagramBuilder()
    builder.AddSystem(station.diagram)
    link = builder.AddNamedSystem("egm_link", EgmLink(q0))
    builder.Connect(link.get_output_port(), station.diagram.GetInputPort("abb.position"))
    indices = [int(plant.GetBodyByName(b).index()) for b in station.pose_source_bodies]
    major, minor = (int(x) for x in args.natnet_version.split("."))
    try:
        server = builder.AddNamedSystem("natnet_server", NatNetServer(
            indices, args.natnet_port, faults, args.seed, version=(major, minor)))
    except OSError as e:
        raise ScenarioError(f"--natnet-port: cannot bind udp 127.0.0.1:{args.natnet_port} "
                            f"({e.strerror})") from None
    builder.Connect(station.diagram.GetOutputPort("body_poses"), server.get_input_port())
    diagram = builder.Build()
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(station.arm)]
    joints = [j for j in joints if j.num_positions() == 1]
    import dataclasses as dc

    cfg = {
        "egm_to": args.egm_to, "world_port": link.sock.getsockname()[1], "q0": q0.tolist(),
        "lower": [j.position_lower_limits()[0] for j in joints],
        "upper": [j.position_upper_limits()[0] for j in joints],
        "rated": [j.velocity_upper_limits()[0] for j in joints],
        "faults": dc.asdict(faults), "seed": args.seed,
        "target_log": str(out / "targets.csv") if out else "",
        "summary": str(out / "egm.json") if out else "",
    }
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]))
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    simulator.set_target_realtime_rate(1.0)
    root = simulator.get_mutable_context()
    interpolator = station.diagram.GetSubsystemByName("abb.command_interpolator")
    interpolator.set_initial_position(interpolator.GetMyMutableContextFromRoot(root), q0)
    initial = _poses(station, root)
    egm = subprocess.Popen([sys.executable, "-m", "hardware.egm.emulator", json.dumps(cfg)],
                           env=env, stdin=subprocess.DEVNULL)
    print(f"emulating {path.name}: EgmRobot to {args.egm_to} at 250 Hz, NatNet "
          f"{args.natnet_version} on 127.0.0.1:{args.natnet_port}", file=sys.stderr, flush=True)
    outcome = run_folder.Advanced()
    wall_start = time.monotonic()
    try:
        simulator.Initialize()
        outcome = run_folder.simulate(simulator, args.duration, 0.1,
                                      interruption=getattr(args, "interruption", None),
                                      progress=not args.quiet, unit="s")
    finally:
        if egm.poll() is None:
            egm.terminate()
        try:
            egm.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            egm.kill()
            egm.wait()
        server.close()
    wall = time.monotonic() - wall_start
    # The world's achieved real-time rate (it runs at most at 1; the EGM servo runs in wall
    # time, so below 1 the world sees the arm move faster than it does on the robot).
    result = {"scenario": scenario.name, "time": root.get_time(), "wall_time": wall,
              "realtime_rate": root.get_time() / wall if wall > 0 else None,
              "stop_reason": outcome.stop_reason or "duration reached",
              "egm_exit_code": egm.returncode, "natnet": server.counts,
              "bodies": {name: {"initial_pose": initial[name], "final_pose": pose}
                         for name, pose in _poses(station, root).items()}}
    if out:
        (out / "emulator.json").write_text(json.dumps(result, indent=2) + "\n")
        result["folder"] = str(out)
    print(json.dumps(result))
    if outcome.signum:
        from systems.interruption import Interrupted

        raise Interrupted(outcome.signum)
    return 0


def _poses(station, root) -> dict:
    plant = station.plant
    context = plant.GetMyContextFromRoot(root)
    out = {}
    for name in station.pose_source_bodies:
        X = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(name))
        x, y, yaw = planar_pose(X)
        out[name] = {"x": x, "y": y, "yaw_deg": math.degrees(yaw),
                     "X": X.GetAsMatrix4().tolist()}
    return out
