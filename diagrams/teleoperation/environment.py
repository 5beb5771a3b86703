"""`!Teleoperation {...}`: a scenario's environment that is a remote robot, reached over a channel.

The device's side is the scenario's own (its controller chain with the safety supervisor, its station, the
operator's hand): as for a virtual environment, the encoder angles go through the device's forward
kinematics to the handle's position and velocity, and the architecture's master law turns them, with what
arrives from the slave, into the desired force. Beside it this adds the channel both ways, the slave's law
and the remote robot (remote_robot.py) with what it touches, and the channel's energy.

Architectures: position-position (a PD coupling at both ends), position-force (the slave's PD tracks the
master, the master displays the tool's force), wave-variables (Niemeyer and Slotine's wave transform at
both ends); with passivity_controller, the time-domain passivity observer (Hannaford and Ryu, 2002) at the
master's port, where the delayed remote side is a one-port, and a controller that keeps its energy above
-passivity_reserve_J (systems/teleoperation/passivity.py).
"""

import math
from dataclasses import dataclass, field

from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Demultiplexer, LinearSystem, Multiplexer

from hapticsim.diagrams.teleoperation.remote_robot import ROBOT, RemoteSite, add_remote_robot, gravity_force
from hapticsim.systems.rendering.handle_state import HandleState
from hapticsim.systems.teleoperation.bilateral import POSITION_FORCE, POSITION_POSITION, DirectMaster, DirectSlave
from hapticsim.systems.teleoperation.channel import add_channel
from hapticsim.systems.teleoperation.passivity import ChannelPassivityController
from hapticsim.systems.teleoperation.wave import WaveMaster, WaveSlave

WAVE_VARIABLES = "wave-variables"
ARCHITECTURES = (POSITION_POSITION, POSITION_FORCE, WAVE_VARIABLES)


def _check(name: str, value: float, positive: bool = False) -> None:
    if not (math.isfinite(value) and (value > 0 if positive else value >= 0)):
        raise ValueError(f"environment.{name} must be a finite number {'> 0' if positive else '>= 0'} (got {value})")


@dataclass
class Teleoperation:
    """`!Teleoperation {...}`: the handle is the master of a remote robot (module docstring).

    The channel carries one packet each way every channel_period, delayed by delay_s plus a jitter of up
    to jitter_s (both rounded to whole periods), each lost with probability loss. The wave-variable
    architecture needs at least one period of delay (its two ends' laws would otherwise form an algebraic
    loop): a zero delay_s is one period there. Position-position couples the master with force_scale
    times the slave's PD gains, so that in steady contact it feels what position-force shows.
    """

    architecture: str = POSITION_FORCE  # position-position, position-force or wave-variables
    passivity_controller: bool = False  # the time-domain passivity observer and controller at the master's port
    passivity_reserve_J: float = 5e-4  # J, how far below zero the controller lets the observed energy go
    # m, the largest change of the handle's measured displacement from one period to the next that the
    # controller's bound covers: two encoder counts at the handle (a reversal), with a margin
    passivity_quantum_m: float = 2e-4
    velocity_filter: bool = True  # the handle velocity filtered at controller.derivative_cutoff_hz, as theta_dot is
    delay_s: float = 0.0  # s, each way
    jitter_s: float = 0.0  # s, the largest extra delay of a packet
    loss: float = 0.0  # probability a packet is lost
    channel_period: float = 1e-3  # s, the communication period (a whole number of control periods)
    seed: int = 0  # seeds the channel's jitter and loss
    slave_kp: float = 2000.0  # N/m, the slave's PD
    slave_kd: float = 60.0  # N*s/m (a damping ratio of 0.3 on the stiffest wall, 3e4 N/m)
    force_scale: float = 0.3  # the master's force per N of the slave's
    wave_impedance: float = 20.0  # N*s/m, b
    remote: RemoteSite = field(default_factory=RemoteSite)

    def validate(self):
        if self.architecture not in ARCHITECTURES:
            raise ValueError(f"environment.architecture must be one of {', '.join(ARCHITECTURES)} "
                             f"(got {self.architecture!r})")
        for name in ("delay_s", "jitter_s", "slave_kp", "slave_kd", "force_scale", "passivity_reserve_J"):
            _check(name, getattr(self, name))
        _check("channel_period", self.channel_period, positive=True)
        _check("wave_impedance", self.wave_impedance, positive=True)
        _check("passivity_quantum_m", self.passivity_quantum_m, positive=True)
        if not (math.isfinite(self.loss) and 0 <= self.loss < 1):
            raise ValueError(f"environment.loss must lie in [0, 1) (got {self.loss})")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"environment.seed must be a whole number >= 0 (got {self.seed})")
        self.remote.validate()
        return self

    def delay_steps(self) -> int:
        """The delay each way in channel periods (the wave's at least one)."""
        steps = int(round(self.delay_s / self.channel_period))
        return max(steps, 1) if self.architecture == WAVE_VARIABLES else steps

    def _ends(self, origin, gravity):
        kp, kd = self.slave_kp, self.slave_kd
        if self.architecture == WAVE_VARIABLES:
            return (WaveMaster(self.wave_impedance),
                    WaveSlave(self.wave_impedance, [0.0] * 3, kp, kd, gravity, self.channel_period))
        return (DirectMaster(self.architecture, origin, self.force_scale * kp, self.force_scale * kd, self.force_scale),
                DirectSlave(self.architecture, [0.0] * 3, kp, kd, gravity, self.force_scale))

    def build(self, builder: DiagramBuilder, encoder_angle: OutputPort, forward_kinematics, *, num_motors: int,
              period: float, cutoff_hz: float, origin) -> tuple[OutputPort, dict[str, OutputPort]]:
        """Adds handle state, master law, channel, slave law, remote robot (and the passivity controller);
        returns (desired force port, logged ports).

        Logged: handle_measured (3, m), handle_velocity (3, m/s), slave_position (3, m, the tool's centre
        from its start), slave_velocity (3, m/s), tool_force (3, N, the contact force on the tool), slave_force
        (3, N, the slave PD's),
        channel_energy (1, J, the energy the channel has absorbed: the power in at the master less the power
        out at the slave, summed), slave_commanded_position (3, m, from the slave's start: the master's displacement
        as the channel delivered it, wave-variables' x_d); with the
        passivity controller observed_energy (J) and passivity_force_scale (the controller's scale on the
        master law's force, 1: none).
        """
        self.validate()
        ratio = self.channel_period / period
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"environment.channel_period ({self.channel_period} s) must be a whole number of "
                             f"control periods ({period} s)")
        state = builder.AddNamedSystem("handle_state", HandleState(
            forward_kinematics, num_motors, period, cutoff_hz if self.velocity_filter else None))
        builder.Connect(encoder_angle, state.get_input_port())
        plant = add_remote_robot(builder, self.remote)
        robot = plant.GetModelInstanceByName(ROBOT)
        master, slave = self._ends([float(x) for x in origin], gravity_force(plant).tolist())
        builder.AddNamedSystem("teleoperation_master", master)
        builder.AddNamedSystem("teleoperation_slave", slave)
        for port in ("handle_position", "handle_velocity"):
            builder.Connect(state.GetOutputPort(port), master.GetInputPort(port))
        builder.Connect(plant.get_state_output_port(robot), slave.GetInputPort("robot_state"))
        builder.Connect(plant.get_generalized_contact_forces_output_port(robot), slave.GetInputPort("tool_force"))
        builder.Connect(slave.GetOutputPort("actuation"), plant.get_actuation_input_port(robot))
        steps, jitter = self.delay_steps(), int(round(self.jitter_s / self.channel_period))
        for k, (name, sender, receiver) in enumerate((("channel_to_slave", master, slave),
                                                      ("channel_to_master", slave, master))):
            sent, received = add_channel(builder, name, 6, self.channel_period, steps, jitter, self.loss,
                                         self.seed + k)
            out = sender.GetOutputPort("to_slave" if sender is master else "to_master")
            into = receiver.GetInputPort("from_master" if receiver is slave else "from_slave")
            if sent is None:
                builder.Connect(out, into)
            else:
                builder.Connect(out, sent)
                builder.Connect(received, into)
            if receiver is slave:
                command = out if sent is None else received  # what the slave is told, the channel passed
        powers = builder.AddNamedSystem("channel_powers", Multiplexer([1, 1]))
        builder.Connect(master.GetOutputPort("port_power"), powers.get_input_port(0))
        builder.Connect(slave.GetOutputPort("port_power"), powers.get_input_port(1))
        energy = builder.AddNamedSystem("channel_energy", LinearSystem(
            [[1.0]], [[period, -period]], [[1.0]], [[0.0, 0.0]], time_period=period))
        builder.Connect(powers.get_output_port(), energy.get_input_port())
        robot_state = plant.get_state_output_port(robot)
        positions = builder.AddNamedSystem("slave_state_split", Demultiplexer([3, 3]))  # the tool's q and v
        builder.Connect(robot_state, positions.get_input_port())
        logged = {"handle_measured": state.GetOutputPort("handle_position"),
                  "handle_velocity": state.GetOutputPort("handle_velocity"),
                  "slave_position": positions.get_output_port(0),
                  "slave_velocity": positions.get_output_port(1),
                  "tool_force": plant.get_generalized_contact_forces_output_port(robot),
                  "slave_force": slave.GetOutputPort("slave_force"),
                  "channel_energy": energy.get_output_port()}
        if slave.HasOutputPort("commanded_position"):
            logged["slave_commanded_position"] = slave.GetOutputPort("commanded_position")
        else:  # the direct laws' command is the master's displacement as it arrived: it lags the handle by the delay
            command_split = builder.AddNamedSystem("slave_command_split", Demultiplexer([3, 3]))
            builder.Connect(command, command_split.get_input_port())
            logged["slave_commanded_position"] = command_split.get_output_port(0)
        force = master.GetOutputPort("desired_force")
        if self.passivity_controller:
            pc = builder.AddNamedSystem("passivity_controller", ChannelPassivityController(
                period, self.passivity_reserve_J, self.passivity_quantum_m))
            builder.Connect(force, pc.GetInputPort("force"))
            builder.Connect(state.GetOutputPort("handle_position"), pc.GetInputPort("handle_position"))
            force = pc.GetOutputPort("desired_force")
            logged.update(observed_energy=pc.GetOutputPort("observed_energy"),
                          passivity_force_scale=pc.GetOutputPort("passivity_force_scale"))
        return force, logged

