"""Finger driver: how position commands reach the point finger of the primitives station (a
small sphere on an x-y-z gantry) and how its position comes back.

The contract, shared by every implementation (port names of the station):
- input  `finger.position`: commanded position of the finger's centre, world frame (3, m),
- output `finger.position_measured`: measured position of the finger's centre (3, m).
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import MatrixGain, StateInterpolatorWithDiscreteDerivative

from planning.value_checks import POSITIVE, POSITIVE_OR_INF

FINGER_PORT_PREFIX = "finger"
# Joint names of the finger gantry, in the order of the position (x, y, z).
FINGER_JOINTS = ("finger_x", "finger_y", "finger_z")


@dc.dataclass
class SimFingerGantryDriver:
    """The simulated finger: a stiff x-y-z gantry whose prismatic joints (from the world
    origin, so the joint positions are the finger's centre) track the command with
    joint-level PD controllers integrated implicitly by Drake's SAP solver, gravity off on
    the gantry. Commanded velocities are estimated by differencing the position command."""

    # Name of the gantry's model instance.
    model_name: str = "finger_gantry"
    # Proportional gain of each joint, N/m.
    kp: float = 4.0e4
    # Derivative gain of each joint, N s/m (about critical damping with the default mass).
    kd: float = 1.8e3
    # Largest force of each drive, N (inf: none).
    force_limit: float = math.inf
    # Mass of each carriage, kg (the last one carries the finger).
    carriage_mass: float = 5.0
    # Period at which the position command is differenced into a velocity command, s.
    command_period: float = 0.005

    __checks__ = {"kp": POSITIVE, "kd": POSITIVE, "force_limit": POSITIVE_OR_INF,
                  "carriage_mass": POSITIVE, "command_period": POSITIVE}

    def prepare(self, plant: MultibodyPlant) -> None:
        """Before `plant.Finalize()`: PD gains on the gantry's actuators, gravity off. The
        gantry's joints and actuators (named `FINGER_JOINTS`) are the station's."""
        gantry = plant.GetModelInstanceByName(self.model_name)
        for name in FINGER_JOINTS:
            plant.GetJointActuatorByName(name, gantry).set_controller_gains(
                PdControllerGains(p=self.kp, d=self.kd))
        plant.set_gravity_enabled(gantry, False)

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant) -> "FingerPorts":
        """After `plant.Finalize()`: the command interpolator and the position output."""
        gantry = plant.GetModelInstanceByName(self.model_name)
        n = len(FINGER_JOINTS)
        interpolator = builder.AddNamedSystem(
            "finger.command_interpolator",
            StateInterpolatorWithDiscreteDerivative(n, self.command_period,
                                                    suppress_initial_transient=True))
        builder.Connect(interpolator.get_output_port(),
                        plant.get_desired_state_input_port(gantry))
        # The gantry instance's positions are its three joints, in the order added.
        order = [plant.GetJointByName(name, gantry).position_start() for name in FINGER_JOINTS]
        rank = np.argsort(np.argsort(order))
        select = np.zeros((n, 2 * n))
        for row, column in enumerate(rank):
            select[row, column] = 1.0
        pick = builder.AddNamedSystem("finger.position_select", MatrixGain(select))
        builder.Connect(plant.get_state_output_port(gantry), pick.get_input_port())
        return FingerPorts(interpolator.get_input_port(), pick.get_output_port())


FingerDriverConfig = SimFingerGantryDriver
"""The finger-driver implementations a scenario can name (a real one joins this union). Each
has `prepare(plant)` (before Finalize) and `add_to(builder, plant) -> FingerPorts`."""


@dc.dataclass(frozen=True)
class FingerPorts:
    """The driver's ports, exported by the station under `finger.*` names."""

    position: InputPort
    position_measured: OutputPort
