"""The simulated back-end: current amplifiers, motors, true friction and encoders around a plant.

    motor_current --> amplifier (first-order lag, current-loop bandwidth; output K G I, joint torque)
                  --> plant actuation;   plant joint velocity --> true friction --> -tau_f on the joints
    plant joint angle --> RotaryEncoders (motor-side counts, as counts * G per joint turn) --> encoder_angle

Everything but the friction model is a Drake primitive, to keep the 1 kHz loop cheap. The plant (the
mechanism and any test bed) is built by the caller, which knows the device; this module knows only
the station contract.
"""

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Joint
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LinearSystem, MatrixGain
from pydrake.systems.sensors import RotaryEncoders

from hapticsim.hardware.station_contract import ENCODER_ANGLE, MOTOR_CURRENT, SIMULATION_ONLY_PREFIX
from hapticsim.systems.compensation.friction import FrictionModel, FrictionParameters


@dataclass
class SimulatedDevice:
    """Scenario choice (`!SimulatedDevice {}`) of the simulated back-end."""

    time_step: float = 1e-3  # s, plant discrete step (also the amplifier's update)
    current_loop_bandwidth_hz: float = 1000.0  # Hz, -3 dB of each amplifier's current loop
    encoder_counts_per_revolution: int = 4000  # counts per motor revolution (a 1000-line quadrature encoder)
    friction: FrictionParameters = field(default_factory=FrictionParameters)  # the device's true friction

    def validate(self):
        if not self.time_step > 0:
            raise ValueError(f"SimulatedDevice.time_step must be positive (got {self.time_step})")
        if not self.current_loop_bandwidth_hz > 0:
            raise ValueError(
                f"SimulatedDevice.current_loop_bandwidth_hz must be positive (got {self.current_loop_bandwidth_hz})"
            )
        if self.encoder_counts_per_revolution < 1:
            raise ValueError(
                "SimulatedDevice.encoder_counts_per_revolution must be at least 1 "
                f"(got {self.encoder_counts_per_revolution})"
            )
        self.friction.validate("SimulatedDevice.friction")
        return self


@dataclass
class MechanismPlant:
    """A finalized plant holding a mechanism (and test beds), as the simulated device needs it."""

    plant: MultibodyPlant
    actuated_joints: list[Joint]  # in motor order
    torque_constant: np.ndarray  # N*m/A, per motor
    gear_ratio: np.ndarray  # joint turns per motor turn, inverse; per motor
    # Further signals to export for analysis (e.g. a force sensor), by name without the prefix.
    analysis_outputs: dict[str, OutputPort] = field(default_factory=dict)
    device_elements: object = None  # the device's own handles (bodies, joints), opaque to the station


def _selector(rows: list[int], size: int, scale=None) -> np.ndarray:
    S = np.zeros((len(rows), size))
    S[np.arange(len(rows)), rows] = 1.0 if scale is None else scale
    return S


def _joint_ticks(counts_per_revolution: int, gear_ratio: np.ndarray) -> list[int]:
    ticks = counts_per_revolution * np.asarray(gear_ratio, dtype=float)
    if np.any(np.abs(ticks - np.round(ticks)) > 1e-6):
        raise ValueError(
            f"encoder_counts_per_revolution * G must be whole counts per joint turn (got {ticks.tolist()}); "
            "choose counts per revolution that make it so"
        )
    return [int(round(t)) for t in ticks]


def make_simulated_device(
    config: SimulatedDevice,
    add_mechanism: Callable[[DiagramBuilder], MechanismPlant],
    control_period: float,
    name: str = "simulated_device",
) -> tuple[Diagram, MechanismPlant]:
    """The simulated station: exports the contract ports plus `sim_`-prefixed analysis outputs.

    add_mechanism(builder) must add a finalized plant (with its SceneGraph) to builder.
    Analysis outputs: sim_plant_state ([q; v] of the plant), sim_joint_torque (N*m, motor torque at
    the joints after the amplifier), and the mechanism's own analysis_outputs.
    """
    config.validate()
    builder = DiagramBuilder()
    mechanism = add_mechanism(builder)
    plant = mechanism.plant
    n = len(mechanism.actuated_joints)
    nq, nv = plant.num_positions(), plant.num_velocities()
    q_rows = [j.position_start() for j in mechanism.actuated_joints]
    v_rows = [j.velocity_start() for j in mechanism.actuated_joints]
    K = np.asarray(mechanism.torque_constant, dtype=float)
    G = np.asarray(mechanism.gear_ratio, dtype=float)

    # The amplifier: exact discretization of a first-order current loop at the plant step. Its output
    # is the motor torque at the joint, K G I: the plant's actuation input is joint torque (the
    # actuators' gear ratio only sets their reflected rotor inertia).
    h = config.time_step
    a = np.exp(-2 * np.pi * config.current_loop_bandwidth_hz * h)
    amplifier = builder.AddNamedSystem(
        "amplifier",
        LinearSystem(A=a * np.eye(n), B=(1 - a) * np.eye(n), C=np.diag(K * G), D=np.zeros((n, n)),
                     time_period=h),
    )
    builder.Connect(amplifier.get_output_port(), plant.get_actuation_input_port())

    state = plant.get_state_output_port()
    friction_params = config.friction
    if np.any(np.asarray(friction_params.coulomb)) or np.any(np.asarray(friction_params.viscous)) or np.any(
        np.asarray(friction_params.stribeck)
    ):
        joint_velocity = builder.AddNamedSystem(
            "joint_velocity", MatrixGain(_selector([nq + r for r in v_rows], nq + nv))
        )
        friction = builder.AddNamedSystem("true_friction", FrictionModel(friction_params))
        # Friction resists motion: the joints feel -tau_f (eq. (1) convention of FrictionModel).
        to_joints = builder.AddNamedSystem("friction_on_joints", MatrixGain(-_selector(v_rows, nv).T))
        builder.Connect(state, joint_velocity.get_input_port())
        builder.Connect(joint_velocity.get_output_port(), friction.get_input_port())
        builder.Connect(friction.get_output_port(), to_joints.get_input_port())
        builder.Connect(to_joints.get_output_port(), plant.get_applied_generalized_force_input_port())

    # Motor-side encoders: counts_per_revolution on the motor shaft are counts_per_revolution * G per
    # joint revolution. The plant steps once per control period, so its state is already the sampled
    # reading of that period.
    ticks = _joint_ticks(config.encoder_counts_per_revolution, G)
    encoders = builder.AddNamedSystem("encoders", RotaryEncoders(nq + nv, q_rows, ticks))
    builder.Connect(state, encoders.get_input_port())

    builder.ExportInput(amplifier.get_input_port(), MOTOR_CURRENT)
    builder.ExportOutput(encoders.get_output_port(), ENCODER_ANGLE)
    builder.ExportOutput(state, SIMULATION_ONLY_PREFIX + "plant_state")
    builder.ExportOutput(amplifier.get_output_port(), SIMULATION_ONLY_PREFIX + "joint_torque")
    for signal, port in mechanism.analysis_outputs.items():
        builder.ExportOutput(port, SIMULATION_ONLY_PREFIX + signal)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram, mechanism


def settle_amplifiers(station: Diagram, root_context) -> None:
    """Sets each amplifier's current to what motor_current commands now, as if it had been on for a while.

    A discrete first-order loop starts at zero current: a device released under gravity compensation
    would drop during the first periods before the current builds up. A station already powered and
    holding the device does not.
    """
    amplifier = station.GetSubsystemByName("amplifier")
    command = station.GetInputPort(MOTOR_CURRENT).Eval(station.GetMyContextFromRoot(root_context))
    amplifier_context = amplifier.GetMyMutableContextFromRoot(root_context)
    amplifier_context.SetDiscreteState(np.asarray(command, dtype=float))
