"""Parameters of the Delta-like haptic device, by the paper's symbols, loaded from YAML into a typed dataclass.

Source: "Improving the Force Display of Haptic Device Based on Gravity Compensation for Surgical
Robotics" (seeds/delta_gravity_compensation.txt), Section 2, eqs. (1)-(11), Fig. 2. The values live in
`default_parameters.yaml` beside this module, each with its unit and origin ([paper], [chosen], [fit]);
the dataclass holds no numbers of its own. A user file overrides any subset; unknown keys are refused.

Geometry as read from the paper (and where it had to be completed; see also kinematics.py):

- Global frame O-XYZ, z up, gravity along -z. Two identical chains i = 1, 2. Chain i is mounted at
  C_i3 = (x_i3, y_i3, z_i3) and turned by theta_i about z (eq. (2)). In the chain frame, x is the axis
  of the two motors (alpha_i, beta_i: rotations about x) and y points out along the upper arm at
  alpha_i = 0. The chain's y axis in the global frame is (-sin theta_i, cos theta_i, 0).
- The moving platform keeps its orientation; its point P_e = p = (x_e, y_e, z_e). The chain end is
  C_i1 = p + (0, (-1)^i l, 0) (eq. (2)): chain 1 holds the platform at y_e - l, chain 2 at y_e + l.
  `l` is the paper's l_{C_i1 P_e}.
- Component 1, the upper arm C_i3 -> C_i2, length l_C2C3, absolute elevation alpha_i (motor 1).
- Component 2, the crank C_i3 -> C_i4, length l_C3C4, absolute elevation beta_i (motor 2).
- Component 5, the coupler C_i4 -> (elbow piece), parallel to the upper arm (elevation alpha_i): with
  the crank, the upper arm and the elbow piece it closes the first (planar) parallelogram, so the elbow
  piece keeps the crank's elevation beta_i.
- Component 4, the elbow piece at C_i2, elevation beta_i; it carries the passive joint gamma_i.
- Component 3, the forearm (the second, spatial parallelogram) C_i2 -> C_i1, length l_C1C2. It points
  AWAY from the crank's direction: C_i1 - C_i2 = -l_C1C2 R_x(beta_i) R_z(-gamma_i) y_hat, i.e. in the
  chain frame (-l_C1C2 sin gamma, -l_C1C2 cos gamma cos beta, -l_C1C2 cos gamma sin beta). This is the
  reading under which eq. (3) (the columns of B) and eq. (8) agree; see "inconsistencies" below.
- The auxiliary component (Section 2.1, "added to enhance the mechanism's constraints") is taken to
  translate with the platform; its mass m_aux acts at P_e like the platform's m_e.
- The centre-of-mass distances are those of eq. (8)/(9): C_i3P_i1 along the upper arm, C_i3P_i2 along
  the crank, C_i2P_i3 along the forearm (from C_i2 towards C_i1), C_i2P_i4 along the elbow piece on the
  forearm side, C_i4P_i5 along the coupler. Masses and these distances are the same for both chains
  ("the chains possess an identical architecture").

Where the paper is silent or inconsistent, and what is chosen:

- No numbers at all (lengths, masses, mounting, limits) are printed: all are [chosen] or [fit], see
  the YAML. Motor torque constants and gear ratios are not given (DC motors, cable transmission), so
  the parameters have none; torques here are joint torques.
- Eq. (2) writes rotx(beta_i^1) after rotx(alpha_i) and +l_{C_i1C_i2}: composed literally, beta would be
  relative to the upper arm and the forearm would continue outwards. Eqs. (3) and (8) instead use beta
  as an absolute elevation, and the printed B of eq. (3) is (column by column) exactly the derivative
  of the forearm model above (-l_C1C2 R_x(beta) R_z(-gamma) y_hat); eq. (8)'s minus signs on the
  forearm and elbow piece agree with it. That model is used.
- A_{6x3} of eq. (3) is printed with five rows; the platform translates rigidly, so A = [I3; I3].
- Eq. (8) gives z_i5 = C_i3C_i2 sin alpha + C_i3C_i4 sin beta, but eq. (9) differentiates it with the
  coefficient C_i4P_i5; the coupler's centre of mass is taken at C_i4P_i5 along it
  (z_i5 = C_i4P_i5 sin alpha + C_i3C_i4 sin beta); C_i4P_i5 = C_i3C_i2 recovers eq. (8) literally.
- Eq. (9) has +m_i4 C_i2P_i4 in t_i2 where eq. (8) gives -m_i4 C_i2P_i4 sin beta; eq. (8) is followed.
- The IK branch (0 < beta - alpha < pi, elbow above the line from C_i3 to C_i1) and a limit on
  beta - alpha (the first parallelogram must not fold) are [chosen], as in the five-link device.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.common.parameter_files import load_parameters, packaged_files

_NAN = math.nan


def _pair() -> list[float]:
    return [_NAN, _NAN]


_LENGTHS = ("l", "l_C2C3", "l_C1C2", "l_C3C4")
_COM_DISTANCES = ("l_C3P1", "l_C3P2", "l_C2P3", "l_C2P4", "l_C4P5")
_MASSES = ("m_1", "m_2", "m_3", "m_4", "m_5", "m_e")
_LIMITS = ("alpha_limits", "beta_limits", "gamma_limits", "beta_minus_alpha_limits")


@dataclass
class DeltaParameters:
    """Geometry, mass properties and joint limits of the Delta-like device (SI units, angles in rad)."""

    g: float = _NAN  # m/s^2, gravitational acceleration (acts along -z)

    # Mounting of the two chains, [chain 1, chain 2].
    x_i3: list[float] = field(default_factory=_pair)  # m, x of C_i3
    y_i3: list[float] = field(default_factory=_pair)  # m, y of C_i3
    z_i3: list[float] = field(default_factory=_pair)  # m, z of C_i3
    theta_i: list[float] = field(default_factory=_pair)  # rad, rotation of chain i about z

    # Lengths (both chains).
    l: float = _NAN  # m, l_{C_i1 P_e}: half-width of the platform along y
    l_C2C3: float = _NAN  # m, upper arm C_i3 -> C_i2
    l_C1C2: float = _NAN  # m, forearm C_i2 -> C_i1
    l_C3C4: float = _NAN  # m, crank C_i3 -> C_i4 (short side of the first parallelogram)

    # Centre-of-mass distances of eq. (8)/(9) (may be zero, must be finite and not negative).
    l_C3P1: float = _NAN  # m, component 1 (upper arm) from C_i3
    l_C3P2: float = _NAN  # m, component 2 (crank) from C_i3
    l_C2P3: float = _NAN  # m, component 3 (forearm) from C_i2 towards C_i1
    l_C2P4: float = _NAN  # m, component 4 (elbow piece) from C_i2, on the forearm side
    l_C4P5: float = _NAN  # m, component 5 (coupler) from C_i4

    # Masses (both chains), eq. (7); platform and auxiliary component, eq. (10).
    m_1: float = _NAN  # kg, upper arm
    m_2: float = _NAN  # kg, crank
    m_3: float = _NAN  # kg, forearm parallelogram
    m_4: float = _NAN  # kg, elbow piece
    m_5: float = _NAN  # kg, coupler
    m_e: float = _NAN  # kg, moving platform with handle and force sensor
    m_aux: float = _NAN  # kg, auxiliary component, translating with the platform (may be zero)

    # Motors and cable transmissions (the paper gives none: all [chosen]), the same for both chains.
    K: float = _NAN  # N*m/A, motor torque constant
    G_alpha: float = _NAN  # 1, reduction of the alpha_i (upper arm) drives
    G_beta: float = _NAN  # 1, reduction of the beta_i (crank) drives
    rotor_inertia: float = _NAN  # kg*m^2, motor rotor, motor side (may be zero)

    # Passive compensation mechanism (Section 3): counterweights at P_m of the 2R1T lever.
    counterweight_mass: float = _NAN  # kg, all counterweights together
    leverage: float = _NAN  # 1, P_nP_0 / P_mP_0 of eq. (12)

    # Joint limits [lower, upper], rad (both chains).
    alpha_limits: list[float] = field(default_factory=_pair)
    beta_limits: list[float] = field(default_factory=_pair)
    gamma_limits: list[float] = field(default_factory=_pair)
    beta_minus_alpha_limits: list[float] = field(default_factory=_pair)

    def chain_masses(self) -> tuple[float, float, float, float, float]:
        """(m_i1, ..., m_i5) of eq. (7), kg."""
        return (self.m_1, self.m_2, self.m_3, self.m_4, self.m_5)

    def motor_constants(self):
        """(K, G) per motor in the order alpha1, beta1, alpha2, beta2 (N*m/A, 1)."""
        return np.full(4, self.K), np.array([self.G_alpha, self.G_beta, self.G_alpha, self.G_beta])

    def total_mass(self) -> float:
        """Every moving mass of the device, kg."""
        return 2 * sum(self.chain_masses()) + self.m_e + self.m_aux

    def validate(self, source: str = "parameters") -> "DeltaParameters":
        """Raises InputFileError naming the first field that is missing or not physical."""

        def fail(name, why):
            raise InputFileError(f"{source}: {name} {why}")

        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, list) else [value]
            if isinstance(value, list) and len(value) != 2:
                fail(f.name, f"must have 2 entries, got {len(value)}")
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in values):
                fail(f.name, f"must be a finite number (got {value})")
        if self.g < 0:
            fail("g", f"must not be negative (got {self.g} m/s^2)")
        for name in _LENGTHS:
            if getattr(self, name) <= 0:
                fail(name, f"is a length and must be positive (got {getattr(self, name)} m)")
        for name in _COM_DISTANCES:
            if getattr(self, name) < 0:
                fail(name, f"is a centre-of-mass distance and must not be negative (got {getattr(self, name)} m)")
        for name in _MASSES:
            if getattr(self, name) <= 0:
                fail(name, f"is a mass and must be positive (got {getattr(self, name)} kg)")
        for name in ("K", "G_alpha", "G_beta"):
            if getattr(self, name) <= 0:
                fail(name, f"must be positive (got {getattr(self, name)})")
        if self.counterweight_mass < 0:
            fail("counterweight_mass", f"is a mass and must not be negative (got {self.counterweight_mass} kg)")
        if self.leverage <= 0:
            fail("leverage", f"must be positive (got {self.leverage})")
        if self.rotor_inertia < 0:
            fail("rotor_inertia", f"must not be negative (got {self.rotor_inertia} kg*m^2)")
        if self.m_aux < 0:
            fail("m_aux", f"is a mass and must not be negative (got {self.m_aux} kg)")
        for name in _LIMITS:
            lo, hi = getattr(self, name)
            if lo >= hi:
                fail(name, f"lower must be below upper (got [{lo}, {hi}])")
        lo, hi = self.gamma_limits
        if lo <= -math.pi / 2 or hi >= math.pi / 2:
            fail("gamma_limits", f"must lie strictly inside (-pi/2, pi/2), where the forearm is not singular (got [{lo}, {hi}])")
        lo, hi = self.beta_minus_alpha_limits
        if lo <= 0 or hi >= math.pi:
            fail("beta_minus_alpha_limits", f"must lie strictly inside (0, pi), where the parallelogram is not folded (got [{lo}, {hi}])")
        return self


DEFAULT_PARAMETERS_RESOURCE = "default_parameters.yaml"
# The built-in parameter sets beside the defaults, by the name --params takes (docs/paper_fit.md).
NAMED_PARAMETER_RESOURCES = {"paper-fit": "paper_fit_parameters.yaml"}


def default_parameters_text() -> str:
    """The packaged default parameter file, comments included."""
    return resources.files(__package__).joinpath(DEFAULT_PARAMETERS_RESOURCE).read_text()


def named_parameter_sets() -> dict[str, Path]:
    """The built-in parameter sets: name -> the packaged file (a partial file over the defaults)."""
    return packaged_files(__package__, NAMED_PARAMETER_RESOURCES)


def load_delta_parameters(path: str | Path | None = None) -> DeltaParameters:
    """Default parameters, overridden by the YAML file at `path` (or the built-in set of that name, as
    "paper-fit") if given; validated."""
    return load_parameters(DeltaParameters, default_parameters_text(), path, named_parameter_sets())
