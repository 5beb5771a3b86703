"""Joint torque command -> motor current command (eq. (8), I = K^-1 G^-1 tau), as the amplifier gets it.

Per channel: ideal current, saturation at the amplifier's limit, quantization by the DAC. A non-finite
torque (a diverged estimate, a NaN from a singular Jacobian) zeroes every current at once and latches a
fault, so the device goes limp rather than receiving garbage.
"""

import math
import sys

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, SymbolicVectorSystem

from hapticsim.systems.validation import positive_int


def dac_resolution_for_bits(bits, max_current):
    """Current step of a bipolar DAC of `bits` bits spanning +-max_current: 2 max_current / 2**bits (A).

    12 bits over +-5 A gives 2.44 mA, that is 1.6e-3 N*m at a joint with K = 0.0603 N*m/A and
    G = 10.7: this step, not the encoders, sets the device's force resolution.
    """
    positive_int("bits", bits)
    if not (math.isfinite(max_current) and max_current > 0):
        raise ValueError(f"max_current must be positive and finite, got {max_current} A")
    return 2.0 * max_current / 2**bits


def _positive_vector(name, value, size=None, unit=""):
    array = np.atleast_1d(np.asarray(value, dtype=float))
    if array.ndim != 1 or (size is not None and array.size != size) or array.size == 0:
        raise ValueError(f"{name} must be a vector of {size if size is not None else 'one entry per joint'} "
                         f"entries, got shape {np.shape(value)}")
    if not (np.all(np.isfinite(array)) and np.all(array > 0)):
        raise ValueError(f"{name} must be positive and finite, got {value}{unit}")
    return array


class MotorCurrentStage(Diagram):
    """Motor current commands from joint torques, saturated and quantized; latches a fault on NaN/inf.

    .. pydrake_system::

        name: MotorCurrentStage
        input_ports:
        - joint_torque
        output_ports:
        - motor_current
        - fault

    joint_torque: (n,) N*m. motor_current: (n,) A, the command to the amplifiers:
    I = tau / (K G) per channel, clipped to +-max_current, then rounded to the nearest multiple of
    dac_resolution (never beyond max_current). fault: (1,) 1.0 once a non-finite torque has been seen,
    else 0.0.

    The current is direct feedthrough of the torque (the stage adds no delay). A non-finite entry in
    joint_torque zeroes all currents at once and reports fault = 1; a discrete state, updated every
    `period`, latches it, so the currents stay zero and fault stays 1 even when the torque becomes
    finite again. Only a new context clears the fault.

    Inside, one SymbolicVectorSystem (C++) evaluates the law and holds the latch: a Python callback
    costs several microseconds a tick on the 1 kHz path. The DAC rounds half to even, as numpy does.

    Args:
        torque_constant: K, (n,) N*m/A, positive.
        gear_ratio: G, (n,), joint speed to motor speed, positive.
        max_current: A, scalar or (n,), positive, the amplifier's limit per channel.
        dac_resolution: A, the DAC's current step, >= 0 (0: ideal, no quantization); see
            dac_resolution_for_bits().
        period: s, > 0, the period at which the fault latch samples the input (the control period).
    """

    def __init__(self, torque_constant, gear_ratio, max_current, dac_resolution, period):
        super().__init__()
        K = _positive_vector("torque_constant", torque_constant, unit=" N*m/A")
        n = K.size
        G = _positive_vector("gear_ratio", gear_ratio, size=n)
        if np.ndim(max_current) == 0:
            max_current = np.full(n, max_current, dtype=float)
        max_current = _positive_vector("max_current", max_current, size=n, unit=" A")
        if not (np.ndim(dac_resolution) == 0 and math.isfinite(dac_resolution) and dac_resolution >= 0):
            raise ValueError(f"dac_resolution must be a non-negative finite scalar, got {dac_resolution} A")
        if dac_resolution > max_current.min():
            raise ValueError(f"dac_resolution ({dac_resolution} A) exceeds max_current ({max_current.min()} A): "
                             f"no current but zero could be commanded")
        if not (np.ndim(period) == 0 and math.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive and finite, got {period} s")

        amps_per_newton_metre = 1.0 / (K * G)
        resolution = float(dac_resolution)
        max_code = None
        if resolution > 0:
            # The largest code whose current stays within the limit, robust to max/res rounding up.
            max_code = np.floor(max_current / resolution)
            max_code[max_code * resolution > max_current] -= 1

        tau = symbolic.MakeVectorVariable(n, "tau")
        latch = symbolic.MakeVectorVariable(1, "fault")
        # A NaN or inf anywhere makes the sum non-finite, and a non-finite |sum| fails <= DBL_MAX
        # (a test written as sum - sum == 0 would be simplified away when the system is built).
        finite = abs(sum(tau[i] for i in range(n))) <= sys.float_info.max
        faulted = symbolic.max(latch[0], symbolic.if_then_else(finite, 0.0, 1.0))
        currents = []
        for i in range(n):
            current = symbolic.min(symbolic.max(tau[i] * amps_per_newton_metre[i], -max_current[i]), max_current[i])
            if resolution > 0:
                # Quantize after saturating; clipping the code keeps a rounded-up limit within max_current.
                code = _round_half_even(current / resolution)
                current = symbolic.min(symbolic.max(code, -max_code[i]), max_code[i]) * resolution
            currents.append(symbolic.if_then_else(faulted > 0.5, 0.0, current))
        builder = DiagramBuilder()
        stage = builder.AddNamedSystem("current_law", SymbolicVectorSystem(
            state=latch, input=tau, dynamics=[faulted], output=currents + [faulted], time_period=period))
        split = builder.AddNamedSystem("outputs", Demultiplexer([n, 1]))
        builder.Connect(stage.get_output_port(), split.get_input_port())
        builder.ExportInput(stage.get_input_port(), "joint_torque")
        builder.ExportOutput(split.get_output_port(0), "motor_current")
        builder.ExportOutput(split.get_output_port(1), "fault")
        builder.BuildInto(self)
        self.set_name("MotorCurrentStage")


def _round_half_even(y):
    """numpy.round of a symbolic Expression: to the nearest integer, ties to the even one (exact:
    y - floor(y) is exact in floating point for |y| < 2**52)."""
    r = symbolic.floor(y)
    d = y - r
    odd = r - 2.0 * symbolic.floor(r / 2.0)
    return symbolic.if_then_else(d > 0.5, r + 1.0, symbolic.if_then_else(d < 0.5, r, r + odd))
