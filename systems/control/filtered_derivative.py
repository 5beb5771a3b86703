"""Joint velocity and acceleration from encoder angles by filtered differentiation (Fig. 3 of the paper)."""

import math

from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, SymbolicVectorSystem

from hapticsim.systems.validation import positive_int


def _filtered_derivative_law(n, period, cutoff_hz):
    """The chain as one discrete system (state, dynamics, [velocity; acceleration]) of Expressions.

    Each stage is what Drake's DiscreteDerivative (suppress_initial_transient) and a first-order
    discrete low-pass y_k = a y_{k-1} + (1 - a) u_k (a = exp(-2 pi cutoff_hz period)) compute, in the
    same operations: the derivative's state is its last two inputs and a count of its updates, its
    output (x0 - x1) / period once it has two (zero before); the filter's state is its previous output.
    Drake samples every update at a tick from the values before the tick, so the second derivative takes
    the velocity as it was before the tick, and the outputs are functions of the state alone.
    """
    a = math.exp(-2.0 * math.pi * cutoff_hz * period)
    b = 1.0 - a
    theta = symbolic.MakeVectorVariable(n, "theta")
    x = symbolic.MakeVectorVariable(6 * n + 2, "x")
    last, before, velocity_state, last_v, before_v, acceleration_state = (x[k * n:(k + 1) * n] for k in range(6))
    count, count_v = x[6 * n], x[6 * n + 1]
    d_angle = [symbolic.if_then_else(count >= 2.0, (last[i] - before[i]) / period, 0.0) for i in range(n)]
    velocity = [a * velocity_state[i] + b * d_angle[i] for i in range(n)]
    d_velocity = [symbolic.if_then_else(count_v >= 2.0, (last_v[i] - before_v[i]) / period, 0.0) for i in range(n)]
    acceleration = [a * acceleration_state[i] + b * d_velocity[i] for i in range(n)]
    dynamics = [*theta, *last, *velocity, *velocity, *last_v, *acceleration, count + 1.0, count_v + 1.0]
    return SymbolicVectorSystem(state=x, input=theta, dynamics=dynamics, output=velocity + acceleration,
                                time_period=period)


class FilteredDerivative(Diagram):
    """theta -> d/dt -> low-pass -> theta_dot -> d/dt -> low-pass -> theta_ddot, discrete at `period`.

    .. pydrake_system::

        name: FilteredDerivative
        input_ports:
        - joint_angle
        output_ports:
        - joint_velocity
        - joint_acceleration

    joint_angle: (num_joints,) rad. joint_velocity: (num_joints,) rad/s. joint_acceleration:
    (num_joints,) rad/s^2. Each stage is a backward difference (DiscreteDerivative) followed by a
    first-order discrete low-pass with its -3 dB point at cutoff_hz. The derivatives suppress their
    initial transient and the filters start at zero, so an input that is constant from t = 0 (at any
    value) gives exactly zero outputs at every sample: no start-up kick to the compensator. The
    second derivative samples the velocity filter's output as it was before each tick, so
    joint_acceleration lags joint_velocity by one period on top of its own filter's lag.
    Everything is discrete (no continuous state) and C++: both stages are one SymbolicVectorSystem
    doing the operations of Drake's DiscreteDerivative and of a first-order discrete low-pass (one
    periodic update a tick rather than four; the outputs equal theirs to the bit).

    Args:
        num_joints: number of joints (>= 1).
        period: sampling period, s (> 0); the control period.
        cutoff_hz: cutoff of both low-pass filters, Hz (> 0 and below the Nyquist frequency
            1 / (2 period)).
    """

    def __init__(self, num_joints, period, cutoff_hz):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")
        if not (math.isfinite(cutoff_hz) and 0 < cutoff_hz < 0.5 / period):
            raise ValueError(f"cutoff_hz must lie in (0, {0.5 / period:g}) Hz, below the Nyquist frequency "
                             f"of period {period} s, got {cutoff_hz}")
        self._period = float(period)
        self._cutoff_hz = float(cutoff_hz)

        builder = DiagramBuilder()
        law = builder.AddNamedSystem("derivative_filters", _filtered_derivative_law(n, period, cutoff_hz))
        outputs = builder.AddNamedSystem("outputs", Demultiplexer([n, n]))
        builder.Connect(law.get_output_port(), outputs.get_input_port())
        builder.ExportInput(law.get_input_port(), "joint_angle")
        builder.ExportOutput(outputs.get_output_port(0), "joint_velocity")
        builder.ExportOutput(outputs.get_output_port(1), "joint_acceleration")
        builder.BuildInto(self)
        self.set_name("FilteredDerivative")

    @property
    def period(self) -> float:
        """Sampling period, s."""
        return self._period

    @property
    def cutoff_hz(self) -> float:
        """Cutoff of the low-pass filters, Hz."""
        return self._cutoff_hz
