"""Joint torque command -> motor current command (eq. (8), I = K^-1 G^-1 tau), as the amplifier gets it.

Per channel: ideal current, saturation at the amplifier's limit, quantization by the DAC. A non-finite
torque (a diverged estimate, a NaN from a singular Jacobian) zeroes every current at once and latches a
fault, so the device goes limp rather than receiving garbage.
"""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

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


class MotorCurrentStage(LeafSystem):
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

        self._amps_per_newton_metre = 1.0 / (K * G)
        self._max_current = max_current
        self._resolution = float(dac_resolution)
        if self._resolution > 0:
            # The largest code whose current stays within the limit, robust to max/res rounding up.
            codes = np.floor(max_current / self._resolution)
            codes[codes * self._resolution > max_current] -= 1
            self._max_code = codes

        self._joint_torque = self.DeclareVectorInputPort("joint_torque", n)
        self._fault_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._latch_fault)
        # Functions of the input and the latch only (see ForceRendering for why this is declared).
        depends = {self.all_input_ports_ticket(), self.xd_ticket()}
        self.DeclareVectorOutputPort("motor_current", n, self._calc_motor_current, prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("fault", 1, self._calc_fault, prerequisites_of_calc=depends)

    def _faulted(self, context, tau) -> bool:
        # A NaN or inf anywhere makes the sum non-finite; cheaper than an elementwise test at 1 kHz.
        return context.get_discrete_state(self._fault_index).GetAtIndex(0) != 0.0 or not math.isfinite(tau.sum())

    def _latch_fault(self, context, discrete_state):
        tau = self._joint_torque.Eval(context)
        discrete_state.get_mutable_vector(self._fault_index).SetAtIndex(0, 1.0 if self._faulted(context, tau) else 0.0)

    def _calc_motor_current(self, context, output):
        tau = self._joint_torque.Eval(context)
        if self._faulted(context, tau):
            output.SetFromVector(np.zeros_like(tau))
            return
        current = np.clip(tau * self._amps_per_newton_metre, -self._max_current, self._max_current)
        if self._resolution > 0:
            # Quantize after saturating; clipping the code keeps a rounded-up limit within max_current.
            current = np.clip(np.round(current / self._resolution), -self._max_code, self._max_code) * self._resolution
        output.SetFromVector(current)

    def _calc_fault(self, context, output):
        output.SetAtIndex(0, 1.0 if self._faulted(context, self._joint_torque.Eval(context)) else 0.0)
