"""Pusher driver: how pose commands reach the fence pusher of the rearrangement station and
how its state and its top-contact sensor come back (thesis 3.6.3: a 19.05 mm fence "mounted
on a linear potentiometer with spring return", used "to detect contact of the fence pusher
against the top of the blocks").

The contract, shared by every implementation (port names of the station):
- input  `pusher.position`: commanded pusher pose q = (x, y, z, yaw) (4): the fence's centre
  in the world (z above the table top) and its heading (the push direction),
- output `pusher.position_measured`: measured q (4),
- output `pusher.deflection`: how far the fence is pushed up its spring-return slide (1, m);
  a few millimetres means the fence stands on top of a block.
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import (
    Demultiplexer,
    MatrixGain,
    StateInterpolatorWithDiscreteDerivative,
)

from planning.value_checks import POSITIVE, POSITIVE_OR_INF

PUSHER_PORT_PREFIX = "pusher"
# Joint names of the gantry model, in the order of q, and of the fence's sensor slide.
GANTRY_JOINTS = ("gantry_x", "gantry_y", "gantry_z", "gantry_yaw")
SLIDE_JOINT = "fence_slide"


@dc.dataclass
class SimGantryDriver:
    """The simulated pusher: a stiff, heavy x-y-z-yaw gantry whose joints track the command
    with joint-level PD controllers integrated implicitly by Drake's SAP solver (gravity off
    on the gantry, a perfect compensation), carrying the fence on a vertical slide with a
    return spring. Commanded velocities are estimated by differencing the position command."""

    # Name of the gantry's model instance.
    model_name: str = "gantry"
    # Proportional gain of the x, y and z joints, N/m.
    kp_linear: float = 1.0e5
    # Derivative gain of the x, y and z joints, N s/m (about critical damping).
    kd_linear: float = 5.0e3
    # Proportional gain of the yaw joint, N m/rad.
    kp_yaw: float = 2.0e3
    # Derivative gain of the yaw joint, N m s/rad.
    kd_yaw: float = 30.0
    # Largest force of the x, y and z drives, N (inf: none). A limit stalls the fence in a
    # jam of blocks, but it must allow the heavy carriages' accelerations.
    force_limit: float = math.inf
    # Largest torque of the yaw drive, N m (inf: none).
    torque_limit: float = math.inf
    # Mass of each gantry carriage, kg: heavy, so that block contacts barely disturb it.
    carriage_mass: float = 20.0
    # Stiffness of the fence's return spring, N/m (a PD actuator on the slide, held at 0).
    slide_stiffness: float = 200.0
    # Damping of the fence's slide, N s/m (about 0.7 of critical with the defaults).
    slide_damping: float = 4.4
    # Mass of the fence, kg.
    fence_mass: float = 0.05
    # Period at which the position command is differenced into a velocity command, s.
    command_period: float = 0.02

    __checks__ = {"kp_linear": POSITIVE, "kd_linear": POSITIVE, "kp_yaw": POSITIVE,
                  "kd_yaw": POSITIVE, "force_limit": POSITIVE_OR_INF,
                  "torque_limit": POSITIVE_OR_INF, "carriage_mass": POSITIVE,
                  "slide_stiffness": POSITIVE, "slide_damping": POSITIVE, "fence_mass": POSITIVE,
                  "command_period": POSITIVE}

    def prepare(self, plant: MultibodyPlant) -> None:
        """Before `plant.Finalize()`: PD gains on the gantry's actuators, gravity off."""
        prepare_sim_gantry(plant, self)

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant) -> "PusherPorts":
        """After `plant.Finalize()`: the command interpolator and the state outputs."""
        return _add_sim_gantry(self, builder, plant)


PusherDriverConfig = SimGantryDriver
"""The pusher-driver implementations a scenario can name (a real one joins this union). Each
has `prepare(plant)` (before Finalize) and `add_to(builder, plant) -> PusherPorts`."""


@dc.dataclass(frozen=True)
class PusherPorts:
    """The driver's ports, exported by the station under `pusher.*` names."""

    position: InputPort
    position_measured: OutputPort
    deflection: OutputPort


def prepare_sim_gantry(plant: MultibodyPlant, config: SimGantryDriver) -> ModelInstanceIndex:
    """Before `plant.Finalize()`: gives the gantry's actuators their PD gains and switches
    off gravity on the gantry. Returns the gantry's model instance."""
    gantry = plant.GetModelInstanceByName(config.model_name)
    gains = {"gantry_yaw": (config.kp_yaw, config.kd_yaw),
             SLIDE_JOINT: (config.slide_stiffness, config.slide_damping)}
    for name in (*GANTRY_JOINTS, SLIDE_JOINT):
        kp, kd = gains.get(name, (config.kp_linear, config.kd_linear))
        plant.GetJointActuatorByName(name, gantry).set_controller_gains(
            PdControllerGains(p=kp, d=kd))
    plant.set_gravity_enabled(gantry, False)
    return gantry


def apply_pusher_driver_config(config: PusherDriverConfig, builder: DiagramBuilder,
                               plant: MultibodyPlant) -> PusherPorts:
    """Adds the driver named by `config` for the gantry in `plant` (already finalized)."""
    return config.add_to(builder, plant)


def _add_sim_gantry(config: SimGantryDriver, builder: DiagramBuilder,
                    plant: MultibodyPlant) -> PusherPorts:
    gantry = plant.GetModelInstanceByName(config.model_name)
    interpolator = builder.AddNamedSystem(
        "pusher.command_interpolator",
        StateInterpolatorWithDiscreteDerivative(
            len(GANTRY_JOINTS), config.command_period, suppress_initial_transient=True),
    )
    # The desired state of the gantry's actuators (x, y, z, yaw, slide; positions then
    # velocities): the interpolated command, and the slide's spring held at 0.
    n = len(GANTRY_JOINTS)
    widen = np.zeros((2 * (n + 1), 2 * n))
    widen[:n, :n] = np.eye(n)
    widen[n + 1:2 * n + 1, n:] = np.eye(n)
    desired = builder.AddNamedSystem("pusher.desired_state", MatrixGain(widen))
    builder.Connect(interpolator.get_output_port(), desired.get_input_port())
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(gantry))
    # Rows of the gantry instance's state (its positions, then velocities) that hold
    # (x, y, z, yaw) and the slide, found by marking each joint's place in the full q.
    marks = np.full(plant.num_positions(), -1.0)
    for row, name in enumerate((*GANTRY_JOINTS, SLIDE_JOINT)):
        marks[plant.GetJointByName(name, gantry).position_start()] = row
    instance_rows = plant.GetPositionsFromArray(gantry, marks)
    select = np.zeros((len(GANTRY_JOINTS) + 1, 2 * len(instance_rows)))
    for column, row in enumerate(instance_rows):
        select[int(row), column] = 1.0
    pick = builder.AddNamedSystem("pusher.state_select", MatrixGain(select))
    builder.Connect(plant.get_state_output_port(gantry), pick.get_input_port())
    demux = builder.AddNamedSystem("pusher.state_demux", Demultiplexer([len(GANTRY_JOINTS), 1]))
    builder.Connect(pick.get_output_port(), demux.get_input_port())
    return PusherPorts(interpolator.get_input_port(), demux.get_output_port(0),
                       demux.get_output_port(1))
