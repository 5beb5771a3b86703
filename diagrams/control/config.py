"""Settings of the force-control chain, as a scenario gives them (all SI units)."""

import math
from dataclasses import dataclass, field

from hapticsim.systems.compensation.friction import FrictionParameters
from hapticsim.systems.control.safety_supervisor import SafetyState


@dataclass
class SafetyConfig:
    """The safety supervisor's settings (systems/control/safety_supervisor.py; docs/safety.md).

    A zero limit takes the device's default (its controller module), chosen above everything the
    built-in scenarios and the papers' evaluations command or reach, so that they run as before.
    """

    initial_state: str = "ENABLED"  # ENABLED, or DISABLED: no current until the enable input rises
    force_limit_N: float = 0.0  # N, the handle force magnitude is clamped to it; 0: the device's
    force_fault_N: float = 0.0  # N, a commanded |F| above it is a FORCE fault; 0: 10 x force_limit_N
    speed_limit_m_s: float = 0.0  # m/s, handle speed above it brakes (VELOCITY); 0: the device's
    watchdog_s: float = 0.03  # s, no new encoder sample for this long: WATCHDOG (dVRK's 30 ms); 0: off
    ramp_s: float = 2.0  # s, the rise of the force from 0 to 1 after an enable (CHAI3D's 2 s)
    # Scale every motor's command together when one would exceed its current limit (the force keeps
    # its direction); false: clip each channel in the current stage, as the papers' devices do.
    scale_saturated: bool = True

    def validate(self, name="controller.safety"):
        if self.initial_state not in ("ENABLED", "DISABLED"):
            raise ValueError(f"{name}.initial_state must be ENABLED or DISABLED (got {self.initial_state!r})")
        for key in ("force_limit_N", "force_fault_N", "speed_limit_m_s", "watchdog_s", "ramp_s"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}.{key} must be a non-negative number (got {value})")
        return self

    def resolved(self, force_limit_N: float, speed_limit_m_s: float) -> dict:
        """The supervisor's keyword arguments, with the device's defaults where this says 0."""
        force_limit = self.force_limit_N or force_limit_N
        fault = self.force_fault_N or 10.0 * force_limit
        if fault < force_limit:
            raise ValueError(f"controller.safety.force_fault_N ({fault} N) is below the force limit ({force_limit} N)")
        return dict(force_limit=force_limit, force_fault_limit=fault, speed_limit=self.speed_limit_m_s or speed_limit_m_s,
                    watchdog_time=self.watchdog_s, ramp_time=self.ramp_s, scale_saturated=self.scale_saturated,
                    initial_state=SafetyState[self.initial_state])


@dataclass
class ControllerConfig:
    """The paper's controller (Fig. 3): which compensation terms run, and the chain's own constants.

    The paper's three cases are three settings: none (all off), dynamics (gravity + inertia),
    dynamics + Coulomb friction (gravity + inertia + friction).
    """

    period: float = 1e-3  # s, control period (the paper's DSP runs at 1 ms)
    derivative_cutoff_hz: float = 30.0  # Hz, low-pass cutoff on theta_dot and theta_ddot
    gravity: bool = True  # compensate N(theta)
    # With gravity on: "" compensates it from the device's model; a path to a calibration grid file
    # (hapticsim calibrate) compensates it from the calibrated forces, interpolated at the handle's
    # position (the delta paper's Section 4). The grid must be of this device and parameter set.
    gravity_grid: str = ""
    grid_outside: str = "clamp"  # where the grid has no value: "clamp" (nearest valid cell) or "model"
    inertia: bool = False  # compensate (M(theta) + reflected rotor inertia) theta_ddot
    coriolis: bool = False  # compensate C(theta, theta_dot) theta_dot (off in the paper)
    friction: bool = False  # compensate the friction estimate below
    friction_estimate: FrictionParameters = field(default_factory=FrictionParameters)
    max_current: float = 5.0  # A, per channel (Table 1)
    dac_bits: int = 12  # bits of the bipolar current DAC over +-max_current (2.44 mA steps at 12 bits)
    safety: SafetyConfig = field(default_factory=SafetyConfig)

    def validate(self, name="controller"):
        if not self.period > 0:
            raise ValueError(f"{name}.period must be positive (got {self.period} s)")
        if not 0 < self.derivative_cutoff_hz < 0.5 / self.period:
            raise ValueError(
                f"{name}.derivative_cutoff_hz must lie in (0, {0.5 / self.period:g}) Hz, below Nyquist "
                f"(got {self.derivative_cutoff_hz})"
            )
        if not self.max_current > 0:
            raise ValueError(f"{name}.max_current must be positive (got {self.max_current} A)")
        if not 1 <= self.dac_bits <= 24:
            raise ValueError(f"{name}.dac_bits must be between 1 and 24 (got {self.dac_bits})")
        if self.grid_outside not in ("clamp", "model"):
            raise ValueError(f"{name}.grid_outside must be clamp or model (got {self.grid_outside!r})")
        self.friction_estimate.validate(f"{name}.friction_estimate")
        self.safety.validate(f"{name}.safety")
        return self
