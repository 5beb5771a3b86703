"""Joint velocity and acceleration from encoder angles by filtered differentiation (Fig. 3 of the paper)."""

import math

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import DiscreteDerivative, LinearSystem

from hapticsim.systems.validation import positive_int


def _discrete_low_pass(size, period, cutoff_hz):
    """y_k = a y_{k-1} + (1 - a) u_k, a = exp(-2 pi cutoff_hz period), with state x = y_{k-1}.

    Drake samples every discrete update at a tick from the values before the tick, so the state is
    the previous output and the output is a feedthrough of the present input: the filter adds no
    sample of delay. Its default state is zero, which a constant input keeps at zero downstream of a
    derivative.
    """
    a = math.exp(-2.0 * math.pi * cutoff_hz * period)
    eye = np.eye(size)
    return LinearSystem(A=a * eye, B=(1.0 - a) * eye, C=a * eye, D=(1.0 - a) * eye, time_period=period)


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
    Everything is discrete (no continuous state), built from Drake's C++ primitives.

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
        d_angle = builder.AddNamedSystem("angle_derivative", DiscreteDerivative(n, period, suppress_initial_transient=True))
        lpf_velocity = builder.AddNamedSystem("velocity_filter", _discrete_low_pass(n, period, cutoff_hz))
        d_velocity = builder.AddNamedSystem("velocity_derivative", DiscreteDerivative(n, period, suppress_initial_transient=True))
        lpf_acceleration = builder.AddNamedSystem("acceleration_filter", _discrete_low_pass(n, period, cutoff_hz))
        builder.Connect(d_angle.get_output_port(), lpf_velocity.get_input_port())
        builder.Connect(lpf_velocity.get_output_port(), d_velocity.get_input_port())
        builder.Connect(d_velocity.get_output_port(), lpf_acceleration.get_input_port())
        builder.ExportInput(d_angle.get_input_port(), "joint_angle")
        builder.ExportOutput(lpf_velocity.get_output_port(), "joint_velocity")
        builder.ExportOutput(lpf_acceleration.get_output_port(), "joint_acceleration")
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
