"""Arm driver: how joint-position commands reach the ABB IRB 140 and how its joint state
comes back.

The contract, shared by every implementation (port names of the station):
- input  `abb.position`: commanded joint positions (6),
- output `abb.position_measured`: measured joint positions (6),
- output `abb.state_estimated`: measured positions and estimated velocities (12).
"""


import dataclasses as dc

from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import (
    Demultiplexer,
    StateInterpolatorWithDiscreteDerivative,
)

from hardware.egm.driver import EgmAbbDriver
from planning.value_checks import POSITIVE

ARM_PORT_PREFIX = "abb"


@dc.dataclass
class SimAbbDriver:
    """The simulated ABB driver. An industrial arm's servo loop tracks joint positions
    closely, so the simulated arm tracks `abb.position` with stiff joint-level PD
    controllers integrated implicitly by Drake's SAP solver, with gravity on the arm
    switched off (a perfect gravity compensation). Commanded velocities are estimated by
    differencing the position command."""

    # Name of the arm's model instance in the scenario's directives.
    model_name: str = "abb_irb140"
    # Proportional gain of every joint, N m / rad.
    kp: float = 4.0e4
    # Derivative gain of every joint, N m s / rad.
    kd: float = 2.0e3
    # Period at which the position command is differenced into a velocity command, s.
    command_period: float = 0.005

    __checks__ = {"kp": POSITIVE, "kd": POSITIVE, "command_period": POSITIVE}

    def prepare(self, plant: MultibodyPlant) -> None:
        """Before `plant.Finalize()`: PD gains on every arm actuator, gravity off on the arm."""
        prepare_sim_arm(plant, self)

    def add_to(self, builder: DiagramBuilder, plant: MultibodyPlant) -> "ArmPorts":
        """After `plant.Finalize()`: the command interpolator and the state outputs."""
        return _add_sim_arm(self, builder, plant)


ArmDriverConfig = SimAbbDriver | EgmAbbDriver
"""The arm-driver implementations a scenario can name (a real one joins this union). Each
has `prepare(plant)` (before Finalize) and `add_to(builder, plant) -> ArmPorts`."""


@dc.dataclass(frozen=True)
class ArmPorts:
    """The driver's ports, exported by the station under `abb.*` names."""

    position: InputPort
    position_measured: OutputPort
    state_estimated: OutputPort


def apply_arm_driver_config(
    config: ArmDriverConfig, builder: DiagramBuilder, plant: MultibodyPlant
) -> ArmPorts:
    """Adds the driver named by `config` for the arm in `plant` (already finalized)."""
    return config.add_to(builder, plant)


def _add_sim_arm(config: SimAbbDriver, builder: DiagramBuilder, plant: MultibodyPlant
                 ) -> ArmPorts:
    arm = plant.GetModelInstanceByName(config.model_name)
    nq = plant.num_positions(arm)
    interpolator = builder.AddNamedSystem(
        "abb.command_interpolator",
        StateInterpolatorWithDiscreteDerivative(
            nq, config.command_period, suppress_initial_transient=True
        ),
    )
    builder.Connect(interpolator.get_output_port(), plant.get_desired_state_input_port(arm))
    demux = builder.AddNamedSystem("abb.state_demux", Demultiplexer([nq, nq]))
    builder.Connect(plant.get_state_output_port(arm), demux.get_input_port())
    return ArmPorts(
        position=interpolator.get_input_port(),
        position_measured=demux.get_output_port(0),
        state_estimated=plant.get_state_output_port(arm),
    )


def prepare_sim_arm(plant: MultibodyPlant, config: SimAbbDriver) -> ModelInstanceIndex:
    """Before `plant.Finalize()`: gives each arm actuator its PD gains and switches off
    gravity on the arm, as `SimAbbDriver` describes. Returns the arm's model instance."""
    arm = plant.GetModelInstanceByName(config.model_name)
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(arm)]
    actuated = [j for j in joints if j.num_positions() == 1]
    for joint in actuated:
        actuator = plant.GetJointActuatorByName(joint.name(), arm)
        actuator.set_controller_gains(PdControllerGains(p=config.kp, d=config.kd))
    plant.set_gravity_enabled(arm, False)
    return arm
