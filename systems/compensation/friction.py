"""Joint friction: Coulomb, viscous and Stribeck terms, smoothed through zero speed.

Sign convention of eq. (1) of the five-link paper, M qdd + C qd + N + tau_friction = tau: the friction
torque tau_f has the sign of the joint velocity and is the torque the motors must add to overcome
friction; the joint itself feels -tau_f. A simulated device therefore subtracts tau_f from its joint
torques, and a compensator adds its estimate of tau_f to its command.
"""

import copy
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import SymbolicVectorSystem


def _zeros3() -> list[float]:
    return [0.0, 0.0, 0.0]


@dataclass
class FrictionParameters:
    """Per-joint friction of a device's drive (one list entry per joint, any common length).

    smoothing_velocity is the scale of the tanh that replaces sign(v). It is not smaller because the
    friction torque is applied explicitly, once per period of a 1 ms discrete plant: near zero speed
    tanh(v/smoothing_velocity) makes Coulomb friction act as a damping gain of about
    (coulomb + stribeck)/smoothing_velocity, and too high a gain for the joint's inertia at that
    period overshoots through zero every step, so the joint chatters instead of sticking.
    """

    coulomb: list[float] = field(default_factory=_zeros3)  # N*m, per joint, kinetic friction level
    viscous: list[float] = field(default_factory=_zeros3)  # N*m*s/rad, per joint
    stribeck: list[float] = field(default_factory=_zeros3)  # N*m, per joint, breakaway excess over coulomb at zero speed
    stribeck_velocity: float = 0.05  # rad/s, speed scale over which the Stribeck excess decays
    smoothing_velocity: float = 0.01  # rad/s, tanh scale that smooths sign(v), see the class docstring

    @property
    def num_joints(self) -> int:
        return len(self.coulomb)

    def validate(self, name: str = "friction") -> "FrictionParameters":
        """Raises ValueError naming the first field that is not physical; returns self."""

        def fail(field_name, why):
            raise ValueError(f"{name}: {field_name} {why}")

        for field_name in ("coulomb", "viscous", "stribeck"):
            values = getattr(self, field_name)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
                fail(field_name, f"must be a list of finite numbers (got {values})")
            if min(values, default=0.0) < 0:
                fail(field_name, f"must not be negative (got {values})")
        for field_name in ("viscous", "stribeck"):
            if len(getattr(self, field_name)) != len(self.coulomb):
                fail(field_name, f"must have one entry per joint like coulomb ({len(self.coulomb)}), "
                                 f"got {len(getattr(self, field_name))}")
        if len(self.coulomb) == 0:
            fail("coulomb", "must have at least one entry (one per joint)")
        for field_name in ("stribeck_velocity", "smoothing_velocity"):
            value = getattr(self, field_name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                fail(field_name, f"must be a positive velocity (got {value} rad/s)")
        return self


def friction_torque(params: FrictionParameters, v) -> np.ndarray:
    """tau_f = (coulomb + stribeck exp(-(v/stribeck_velocity)^2)) tanh(v/smoothing_velocity) + viscous v.

    v: joint velocities (rad/s), shape (n,) or (..., n). Returns N*m, same shape, sign of v (see the
    module docstring for the convention).
    """
    v = np.asarray(v, dtype=float)
    level = np.asarray(params.coulomb) + np.asarray(params.stribeck) * np.exp(-((v / params.stribeck_velocity) ** 2))
    return level * np.tanh(v / params.smoothing_velocity) + np.asarray(params.viscous) * v


def friction_expressions(params: FrictionParameters, v) -> list:
    """friction_torque() as symbolic Expressions of the velocity Variables v (one per joint): the same
    formula, evaluated in C++ by a SymbolicVectorSystem."""
    out = []
    for i in range(params.num_joints):
        level = params.coulomb[i] + params.stribeck[i] * symbolic.exp(-((v[i] / params.stribeck_velocity) ** 2))
        out.append(level * symbolic.tanh(v[i] / params.smoothing_velocity) + params.viscous[i] * v[i])
    return out


class FrictionModel(Diagram):
    """The friction torque of the joints at their velocity, by friction_torque().

    .. pydrake_system::

        name: FrictionModel
        input_ports:
        - joint_velocity
        output_ports:
        - friction_torque

    joint_velocity: (n,) rad/s. friction_torque: (n,) N*m, with the sign of the velocity (the torque
    needed to overcome friction). Stateless, direct feedthrough. The same system serves as a simulated
    device's true friction and as a controller's estimate of it.

    Inside, one SymbolicVectorSystem evaluates friction_expressions() in C++: a Python callback costs
    several times more on the 1 kHz path (8 against about 1 microsecond here). Its results equal
    friction_torque()'s to rounding (1e-17 N*m).

    Args:
        params: FrictionParameters (validated here; copied, so later edits do not reach the system);
            n = len(params.coulomb).
    """

    def __init__(self, params: FrictionParameters):
        super().__init__()
        if not isinstance(params, FrictionParameters):
            raise ValueError(f"params must be FrictionParameters, got {type(params).__name__}")
        params.validate("params")
        self._params = copy.deepcopy(params)
        v = symbolic.MakeVectorVariable(self._params.num_joints, "v")
        builder = DiagramBuilder()
        model = builder.AddNamedSystem("friction_law", SymbolicVectorSystem(
            input=v, output=friction_expressions(self._params, v)))
        builder.ExportInput(model.get_input_port(), "joint_velocity")
        builder.ExportOutput(model.get_output_port(), "friction_torque")
        builder.BuildInto(self)
        self.set_name("FrictionModel")

    @property
    def params(self) -> FrictionParameters:
        """A copy of the parameters the system uses."""
        return copy.deepcopy(self._params)
