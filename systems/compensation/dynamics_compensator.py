"""Model-based dynamics compensation, eq. (6) of the five-link paper: tau_comp = N + tau_friction + M theta_ddot.

The device model comes in as plain callables (built by the caller from the device's parameters, never
from the simulated plant), so this module knows nothing of any particular device.
"""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder

from hapticsim.systems.compensation.friction import FrictionModel, FrictionParameters
from hapticsim.systems.validation import positive_int

# The inputs of every model compensator (ModelCompensator, TreeModelCompensator), whatever its terms.
MODEL_INPUTS = ("joint_angle", "joint_velocity", "joint_acceleration")


class ModelCompensator(LeafSystem):
    """Gravity, inertia and (optionally) Coriolis torques of a device model at the measured motion.

    .. pydrake_system::

        name: ModelCompensator
        input_ports:
        - joint_angle
        - joint_velocity
        - joint_acceleration
        output_ports:
        - compensation_torque

    joint_angle: (n,) rad. joint_velocity: (n,) rad/s. joint_acceleration: (n,) rad/s^2.
    compensation_torque: (n,) N*m,
    [gravity] N(theta) + [inertia] (M(theta) + diag(reflected_inertia)) theta_ddot
    + [coriolis_term] C(theta, theta_dot) theta_dot. All three inputs are declared whatever the
    switches, so every setting has the same ports; the output depends only on the inputs its enabled
    terms read (all off: a constant zero). Stateless, direct feedthrough.

    Args:
        gravity_torque: theta -> N(theta), (n,) N*m; may be None if gravity is off.
        mass_matrix: theta -> M(theta), (n, n) kg*m^2; may be None if inertia is off.
        coriolis: (theta, theta_dot) -> C(theta, theta_dot) theta_dot, (n,) N*m; may be None if
            coriolis_term is off.
        num_joints: n (>= 1).
        gravity, inertia, coriolis_term: which terms to add. Coriolis is off by default, as in the
            paper. Only the callables of enabled terms are evaluated (each costs tens of microseconds).
        reflected_inertia: (n,) kg*m^2, >= 0, the motors' rotor inertia seen at each joint (G^2 I_rotor),
            added on the diagonal of M because the operator feels it too. None: zero.
    """

    def __init__(self, gravity_torque, mass_matrix, coriolis, num_joints, *, gravity=True, inertia=True,
                 coriolis_term=False, reflected_inertia=None):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        for name, function, enabled in (("gravity_torque", gravity_torque, gravity),
                                        ("mass_matrix", mass_matrix, inertia),
                                        ("coriolis", coriolis, coriolis_term)):
            if enabled and not callable(function):
                raise ValueError(f"{name} must be callable when its term is enabled, got {function!r}")
        if reflected_inertia is None:
            reflected = np.zeros(n)
        else:
            reflected = np.asarray(reflected_inertia, dtype=float)
            if reflected.shape != (n,):
                raise ValueError(f"reflected_inertia must have shape ({n},), got {reflected.shape}")
            if not (np.all(np.isfinite(reflected)) and np.all(reflected >= 0)):
                raise ValueError(f"reflected_inertia must be non-negative and finite, got {reflected_inertia} kg*m^2")
        self._n = n
        self._gravity_torque = gravity_torque if gravity else None
        self._mass_matrix = mass_matrix if inertia else None
        self._coriolis = coriolis if coriolis_term else None
        self._reflected = np.diag(reflected)

        ports = {name: self.DeclareVectorInputPort(name, n) for name in MODEL_INPUTS}
        self._theta, self._theta_dot, self._theta_ddot = (ports[name] for name in MODEL_INPUTS)
        used = set()
        if gravity or inertia or coriolis_term:
            used.add("joint_angle")
        if inertia:
            used.add("joint_acceleration")
        if coriolis_term:
            used.add("joint_velocity")
        # Declaring only the inputs actually read keeps a diagram free of spurious algebraic loops.
        tickets = {self.input_port_ticket(ports[name].get_index()) for name in used} or {self.nothing_ticket()}
        self.DeclareVectorOutputPort("compensation_torque", n, self._calc_compensation_torque,
                                     prerequisites_of_calc=tickets)

    def _calc_compensation_torque(self, context, output):
        tau = np.zeros(self._n)
        if self._gravity_torque is not None or self._mass_matrix is not None or self._coriolis is not None:
            theta = self._theta.Eval(context)
            if self._gravity_torque is not None:
                tau += self._gravity_torque(theta)
            if self._mass_matrix is not None:
                tau += (np.asarray(self._mass_matrix(theta)) + self._reflected) @ self._theta_ddot.Eval(context)
            if self._coriolis is not None:
                tau += self._coriolis(theta, self._theta_dot.Eval(context))
        output.SetFromVector(tau)


class DynamicsCompensator(Diagram):
    """tau_comp = N + tau_friction + M theta_ddot (+ C theta_dot), eq. (6): a ModelCompensator plus friction.

    .. pydrake_system::

        name: DynamicsCompensator
        input_ports:
        - joint_angle
        - joint_velocity
        - joint_acceleration
        output_ports:
        - compensation_torque

    Ports and units as ModelCompensator's; compensation_torque adds, when `friction` is given, the
    friction estimate friction_torque(friction, theta_dot) (N*m, the torque needed to overcome
    friction). The ports are the same for every setting; with every term off the output is zero.

    Args:
        gravity_torque, mass_matrix, coriolis, num_joints, gravity, inertia, coriolis_term,
            reflected_inertia: as ModelCompensator's.
        friction: FrictionParameters of the controller's friction estimate, one entry per joint;
            None: no friction compensation.
        model_system: a System with ModelCompensator's ports that computes the model terms in its
            place (a TreeModelCompensator: the same terms in C++); the callables and term switches
            are then unused. None: a ModelCompensator of the callables.
    """

    def __init__(self, gravity_torque, mass_matrix, coriolis, num_joints, *, gravity=True, inertia=True,
                 coriolis_term=False, friction: FrictionParameters | None = None, reflected_inertia=None,
                 model_system=None):
        super().__init__()
        n = positive_int("num_joints", num_joints)
        if friction is not None:
            if not isinstance(friction, FrictionParameters):
                raise ValueError(f"friction must be FrictionParameters or None, got {type(friction).__name__}")
            friction.validate("friction")
            if friction.num_joints != n:
                raise ValueError(f"friction must have {n} entries per list (num_joints), got {friction.num_joints}")

        builder = DiagramBuilder()
        model = builder.AddNamedSystem("model", model_system or ModelCompensator(
            gravity_torque, mass_matrix, coriolis, n, gravity=gravity, inertia=inertia,
            coriolis_term=coriolis_term, reflected_inertia=reflected_inertia))
        # Exported through the ModelCompensator, which declares all three inputs whatever the switches.
        for name in MODEL_INPUTS:
            builder.ExportInput(model.GetInputPort(name), name)
        if friction is None:
            builder.ExportOutput(model.GetOutputPort("compensation_torque"), "compensation_torque")
        else:
            friction_model = builder.AddNamedSystem("friction", FrictionModel(friction))
            adder = builder.AddNamedSystem("sum", Adder(2, n))
            builder.ConnectInput("joint_velocity", friction_model.GetInputPort("joint_velocity"))
            builder.Connect(model.GetOutputPort("compensation_torque"), adder.get_input_port(0))
            builder.Connect(friction_model.GetOutputPort("friction_torque"), adder.get_input_port(1))
            builder.ExportOutput(adder.get_output_port(), "compensation_torque")
        builder.BuildInto(self)
        self.set_name("DynamicsCompensator")
