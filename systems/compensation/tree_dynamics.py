"""Gravity, inertia and Coriolis compensation of a tree plant with q = A theta, by Drake's InverseDynamics (C++).

For a loop closure linear in the motor angles (the five-link parallelogram), v = A theta_dot and
v_dot = A theta_ddot exactly, so the closed chain's N + M theta_ddot + C theta_dot is
A^T (M_tree v_dot + C_tree v - tau_g): one InverseDynamics evaluation of the tree, mapped by constant
gains. It replaces ModelCompensator's Python callables (tens of microseconds a tick on the plant's
queries) with the same terms to rounding.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    MatrixGain,
    Multiplexer,
    SharedPointerSystem,
)

from hapticsim.systems.compensation.dynamics_compensator import MODEL_INPUTS

_Mode = InverseDynamics.InverseDynamicsMode


class TreeModelCompensator(Diagram):
    """ModelCompensator's terms and ports for a tree plant with q = A theta, from InverseDynamics.

    .. pydrake_system::

        name: TreeModelCompensator
        input_ports:
        - joint_angle
        - joint_velocity
        - joint_acceleration
        output_ports:
        - compensation_torque

    compensation_torque: (n,) N*m, [gravity] N(theta) + [inertia] (M(theta) + diag(reflected_inertia))
    theta_ddot + [coriolis_term] C(theta, theta_dot) theta_dot, as ModelCompensator's, where
    N = -A^T tau_g(A theta), M = A^T M_tree A and C theta_dot = A^T C_tree(A theta, A theta_dot) A theta_dot.

    Args:
        plant: a finalized tree MultibodyPlant of the device (continuous or discrete; only its
            dynamics are queried). It is kept alive by this diagram.
        closure: A, (nq x n): tree positions q = A theta (and so v = A theta_dot, nq = nv).
        gravity, inertia, coriolis_term: which terms to add, as ModelCompensator's.
        reflected_inertia: (n,) kg*m^2 or None, added on M's diagonal when inertia is on.
    """

    def __init__(self, plant: MultibodyPlant, closure, *, gravity=True, inertia=True, coriolis_term=False,
                 reflected_inertia=None):
        super().__init__()
        A = np.asarray(closure, dtype=float)
        nq, n = A.shape
        if nq != plant.num_positions() or nq != plant.num_velocities():
            raise ValueError(f"closure must be ({plant.num_positions()} x n) on a plant with q_dot = v, got {A.shape}")
        builder = DiagramBuilder()
        if gravity and not (inertia or coriolis_term):
            self._gravity_alone(builder, plant, A)
            self.set_name("TreeModelCompensator")
            return
        motion = builder.AddNamedSystem("motion", Multiplexer([n, n, n]))
        for i, name in enumerate(MODEL_INPUTS):
            builder.ExportInput(motion.get_input_port(i), name)
        terms = []
        if inertia or coriolis_term:
            terms.append(self._inverse_dynamics(builder, plant, A, motion, inertia, coriolis_term, _Mode.kInverseDynamics))
            if not gravity:  # InverseDynamics always holds gravity: take it out again
                terms.append(self._inverse_dynamics(builder, plant, A, motion, False, False,
                                                    _Mode.kGravityCompensation, sign=-1.0))
        elif gravity:
            terms.append(self._inverse_dynamics(builder, plant, A, motion, False, False, _Mode.kGravityCompensation))
        if inertia and reflected_inertia is not None and np.any(np.asarray(reflected_inertia) != 0):
            rotor = builder.AddNamedSystem("reflected_inertia", MatrixGain(
                np.hstack([np.zeros((n, 2 * n)), np.diag(np.asarray(reflected_inertia, dtype=float))])))
            builder.Connect(motion.get_output_port(), rotor.get_input_port())
            terms.append(rotor.get_output_port())
        if not terms:
            terms.append(builder.AddNamedSystem("no_terms", ConstantVectorSource(np.zeros(n))).get_output_port())
        if len(terms) == 1:
            builder.ExportOutput(terms[0], "compensation_torque")
        else:
            total = builder.AddNamedSystem("sum", Adder(len(terms), n))
            for i, term in enumerate(terms):
                builder.Connect(term, total.get_input_port(i))
            builder.ExportOutput(total.get_output_port(), "compensation_torque")
        # InverseDynamics holds the plant by reference: the diagram keeps it alive.
        SharedPointerSystem.AddToBuilder(builder, plant)
        builder.BuildInto(self)
        self.set_name("TreeModelCompensator")

    def _gravity_alone(self, builder, plant, A):
        """Gravity only: the angles straight to the tree's state (q = A theta, v = 0), no multiplexer of the
        rates; those two ports end in a multiplexer that nothing reads, so they are never evaluated."""
        nq, n = A.shape
        state = builder.AddNamedSystem("gravity_state", MatrixGain(np.vstack([A, np.zeros((nq, n))])))
        builder.ExportInput(state.get_input_port(), MODEL_INPUTS[0])
        unused = builder.AddNamedSystem("unused_rates", Multiplexer([n, n]))
        for i, name in enumerate(MODEL_INPUTS[1:]):
            builder.ExportInput(unused.get_input_port(i), name)
        dynamics = builder.AddNamedSystem("gravity", InverseDynamics(plant, _Mode.kGravityCompensation))
        builder.Connect(state.get_output_port(), dynamics.get_input_port_estimated_state())
        torque = builder.AddNamedSystem("gravity_on_motors", MatrixGain(A.T))
        builder.Connect(dynamics.get_output_port(), torque.get_input_port())
        builder.ExportOutput(torque.get_output_port(), "compensation_torque")
        # InverseDynamics holds the plant by reference: the diagram keeps it alive.
        SharedPointerSystem.AddToBuilder(builder, plant)
        builder.BuildInto(self)

    @staticmethod
    def _inverse_dynamics(builder, plant, A, motion, inertia, coriolis_term, mode, sign=1.0):
        """sign A^T ID(q = A theta, v = [coriolis] A theta_dot, v_dot = [inertia] A theta_ddot): an output port."""
        nq, n = A.shape
        Z = np.zeros((nq, n))
        name = "inverse_dynamics" if mode == _Mode.kInverseDynamics else "gravity" if sign > 0 else "without_gravity"
        dynamics = builder.AddNamedSystem(name, InverseDynamics(plant, mode))
        state = builder.AddNamedSystem(f"{name}_state", MatrixGain(
            np.block([[A, Z, Z], [Z, A if coriolis_term else Z, Z]])))
        builder.Connect(motion.get_output_port(), state.get_input_port())
        builder.Connect(state.get_output_port(), dynamics.get_input_port_estimated_state())
        if mode == _Mode.kInverseDynamics:
            acceleration = builder.AddNamedSystem(f"{name}_acceleration", MatrixGain(
                np.hstack([Z, Z, A if inertia else Z])))
            builder.Connect(motion.get_output_port(), acceleration.get_input_port())
            builder.Connect(acceleration.get_output_port(), dynamics.get_input_port_desired_acceleration())
        torque = builder.AddNamedSystem(f"{name}_on_motors", MatrixGain(sign * A.T))
        builder.Connect(dynamics.get_output_port(), torque.get_input_port())
        return torque.get_output_port()
