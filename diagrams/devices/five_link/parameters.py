"""Parameters of the five-link device, by the paper's symbols, loaded from YAML into a typed dataclass.

The values live in `default_parameters.yaml` beside this module (with the unit and the origin of each);
the dataclass holds no numbers of its own, so a value cannot silently come from two places. A user file
overrides any subset of the defaults; unknown keys are refused.

Link frames (used by the inertia fields): x is the link's pitch axis (horizontal, perpendicular to the
vertical plane of the arm), y runs along the link from its proximal joint, z completes the frame (in
the arm's plane). For link E, the yaw carriage, y points forward and z up. Centre-of-mass offsets
(L_ac, L_bc, L_cc, L_dc, L_ec) are signed positions along y: a counterbalanced link may have its
centre of mass behind its joint (negative).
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


def _limits() -> list[float]:
    return [_NAN, _NAN]


def _per_motor() -> list[float]:
    return [_NAN, _NAN, _NAN]


@dataclass
class FiveLinkParameters:
    """Geometry, mass properties, transmission and joint limits of the five-link device (SI units)."""

    g: float = _NAN  # m/s^2, gravitational acceleration (acts along -z)

    # Lengths.
    L1: float = _NAN  # m, links B and C
    L2: float = _NAN  # m, link D; also the distance along A from its joint with C to its joint with B
    L3: float = _NAN  # m, link A, from its joint with C to the handle point
    d: float = _NAN  # m, half the length of link E: lateral offset of links B, C, D from the arm plane

    # Centre-of-mass positions along each link (signed, see module docstring).
    L_ac: float = _NAN  # m, link A including the gripper
    L_bc: float = _NAN  # m, link B
    L_cc: float = _NAN  # m, link C including its counterbalance
    L_dc: float = _NAN  # m, link D including its counterbalance
    L_ec: float = _NAN  # m, link E, horizontal distance forward of the yaw axis

    # Masses.
    M_G: float = _NAN  # kg, gripper (handle) at the tip of link A
    M_Ar: float = _NAN  # kg, link A without the gripper
    M_B: float = _NAN  # kg, link B
    M_BC: float = _NAN  # kg, counterbalance of link C
    M_Cr: float = _NAN  # kg, link C without its counterbalance
    M_BD: float = _NAN  # kg, counterbalance of link D
    M_Dr: float = _NAN  # kg, link D without its counterbalance
    M_E: float = _NAN  # kg, link E (yaw carriage)

    # Principal moments of inertia about each link's centre of mass, in the link frame (kg*m^2).
    I_xxA: float = _NAN
    I_yyA: float = _NAN
    I_zzA: float = _NAN
    I_xxB: float = _NAN
    I_yyB: float = _NAN
    I_zzB: float = _NAN
    I_xxC: float = _NAN
    I_yyC: float = _NAN
    I_zzC: float = _NAN
    I_xxD: float = _NAN
    I_yyD: float = _NAN
    I_zzD: float = _NAN
    I_xxE: float = _NAN
    I_yyE: float = _NAN
    I_zzE: float = _NAN

    # Transmission and motors, one entry per motor (theta1, theta2, theta3).
    G: list[float] = field(default_factory=_per_motor)  # 1, cable reduction joint/motor
    K: list[float] = field(default_factory=_per_motor)  # N*m/A, motor torque constant
    rotor_inertia: list[float] = field(default_factory=_per_motor)  # kg*m^2, motor rotor, motor side

    # Joint limits [lower, upper], rad. theta2 and theta3 are absolute pitch angles; the limit on their
    # difference keeps the parallelogram away from folding flat (theta2 = theta3), where it is singular.
    theta1_limits: list[float] = field(default_factory=_limits)
    theta2_limits: list[float] = field(default_factory=_limits)
    theta3_limits: list[float] = field(default_factory=_limits)
    theta2_minus_theta3_limits: list[float] = field(default_factory=_limits)

    # Combined values as the paper defines them.
    @property
    def M_A(self) -> float:
        return self.M_G + self.M_Ar

    @property
    def M_C(self) -> float:
        return self.M_BC + self.M_Cr

    @property
    def M_D(self) -> float:
        return self.M_BD + self.M_Dr

    def inertia(self, link: str) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) of link "A".."E" about its centre of mass, kg*m^2."""
        return tuple(getattr(self, f"I_{axis}{link}") for axis in ("xx", "yy", "zz"))

    def reflected_rotor_inertia(self) -> np.ndarray:
        """Rotor inertia seen at each joint through its reduction, G^2 * I_rotor (kg*m^2)."""
        return np.asarray(self.G) ** 2 * np.asarray(self.rotor_inertia)

    def joint_limits(self) -> dict[str, tuple[float, float]]:
        return {
            "theta1": tuple(self.theta1_limits),
            "theta2": tuple(self.theta2_limits),
            "theta3": tuple(self.theta3_limits),
            "theta2 - theta3": tuple(self.theta2_minus_theta3_limits),
        }

    def home_configuration(self) -> np.ndarray:
        """The middle of the joint ranges: each of theta1, (theta2 + theta3) / 2 and theta2 - theta3 mid-range."""
        mid = {name: 0.5 * (lo + hi) for name, (lo, hi) in self.joint_limits().items()}
        mean = 0.5 * (mid["theta2"] + mid["theta3"])
        half = 0.5 * mid["theta2 - theta3"]
        return np.array([mid["theta1"], mean + half, mean - half])

    def limit_violations(self, theta) -> list[str]:
        """Human-readable list of the joint limits that theta = (theta1, theta2, theta3) breaks."""
        t1, t2, t3 = (float(x) for x in theta)
        values = {"theta1": t1, "theta2": t2, "theta3": t3, "theta2 - theta3": t2 - t3}
        return [
            f"{name} = {values[name]:.4g} rad outside [{lo:.4g}, {hi:.4g}]"
            for name, (lo, hi) in self.joint_limits().items()
            if not lo <= values[name] <= hi
        ]

    def as_symbol_dict(self) -> dict[str, object]:
        """Every parameter by its paper symbol, plus the combined masses M_A, M_C, M_D (SI units)."""
        out = dataclasses.asdict(self)
        out.update(M_A=self.M_A, M_C=self.M_C, M_D=self.M_D)
        return out

    def validate(self, source: str = "parameters") -> "FiveLinkParameters":
        """Raises InputFileError naming the first field that is missing or not physical."""

        def fail(name, why):
            raise InputFileError(f"{source}: {name} {why}")

        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, list) else [value]
            if isinstance(value, list) and len(value) != (2 if f.name.endswith("_limits") else 3):
                fail(f.name, f"must have {2 if f.name.endswith('_limits') else 3} entries, got {len(value)}")
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
                fail(f.name, f"must be a finite number (got {value})")
        for name in ("L1", "L2", "L3", "d"):
            if getattr(self, name) <= 0:
                fail(name, f"is a length and must be positive (got {getattr(self, name)} m)")
        for name in ("M_G", "M_Ar", "M_B", "M_BC", "M_Cr", "M_BD", "M_Dr", "M_E"):
            if getattr(self, name) <= 0:
                fail(name, f"is a mass and must be positive (got {getattr(self, name)} kg)")
        if self.g < 0:
            fail("g", f"must not be negative (got {self.g} m/s^2)")
        if self.L3 <= self.L2:
            fail("L3", f"must exceed L2, since the joint with link B lies on link A (got L3={self.L3}, L2={self.L2})")
        for link in "ABCDE":
            ixx, iyy, izz = self.inertia(link)
            names = f"I_xx{link}, I_yy{link}, I_zz{link}"
            if min(ixx, iyy, izz) <= 0:
                fail(names, f"must all be positive (got {ixx}, {iyy}, {izz} kg*m^2)")
            # Principal moments of a real body obey the triangle inequality.
            if ixx + iyy < izz or iyy + izz < ixx or izz + ixx < iyy:
                fail(names, f"break the triangle inequality, no rigid body has them ({ixx}, {iyy}, {izz})")
        for name in ("G", "K"):
            if min(getattr(self, name)) <= 0:
                fail(name, f"must be positive (got {getattr(self, name)})")
        if min(self.rotor_inertia) < 0:
            fail("rotor_inertia", f"must not be negative (got {self.rotor_inertia} kg*m^2)")
        for name, (lo, hi) in self.joint_limits().items():
            if lo >= hi:
                fail(f"{name.replace(' - ', '_minus_')}_limits", f"lower must be below upper (got [{lo}, {hi}])")
        lo, hi = self.theta2_minus_theta3_limits
        if lo <= 0 < hi or lo < math.pi <= hi or hi <= 0 or lo >= math.pi:
            fail("theta2_minus_theta3_limits", f"must lie strictly inside (0, pi), where the parallelogram is not folded (got [{lo}, {hi}])")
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


def load_five_link_parameters(path: str | Path | None = None) -> FiveLinkParameters:
    """Default parameters, overridden by the YAML file at `path` (or the built-in set of that name, as
    "paper-fit") if given; validated."""
    return load_parameters(FiveLinkParameters, default_parameters_text(), path, named_parameter_sets())
