"""Settings of the force-control chain, as a scenario gives them (all SI units)."""

from dataclasses import dataclass, field

from hapticsim.systems.compensation.friction import FrictionParameters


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
        return self
