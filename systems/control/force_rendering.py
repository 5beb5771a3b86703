"""Open-loop force rendering: the joint torques that display a force at the handle, tau = T(theta) F."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.systems.validation import positive_int


class ForceRendering(LeafSystem):
    """Maps a desired handle force to joint torques through a configuration-dependent matrix.

    .. pydrake_system::

        name: ForceRendering
        input_ports:
        - joint_angle
        - desired_force
        output_ports:
        - joint_torque

    joint_angle: (num_joints,) rad. desired_force: (3,) N, in the base frame, the force the handle
    applies to the operator. joint_torque: (num_joints,) N*m, T(theta) F. Stateless, direct feedthrough.

    Args:
        force_to_torque: theta -> T, a (num_joints x 3) ndarray with tau = T F: J(theta)^T for a
            device with three motors, (J_a(theta)^T)^+ for a redundantly actuated one. Evaluated once
            per output evaluation.
        num_joints: number of actuated joints (>= 1).
    """

    def __init__(self, force_to_torque, num_joints):
        super().__init__()
        if not callable(force_to_torque):
            raise ValueError(f"force_to_torque must be a callable theta -> (num_joints x 3) matrix, got {force_to_torque!r}")
        self._force_to_torque = force_to_torque
        self._num_joints = positive_int("num_joints", num_joints)
        self._joint_angle = self.DeclareVectorInputPort("joint_angle", self._num_joints)
        self._desired_force = self.DeclareVectorInputPort("desired_force", 3)
        # A function of the inputs alone: declaring so spares a recomputation whenever only time or
        # some other state changed (the 1 kHz loop would otherwise evaluate it twice a tick).
        self.DeclareVectorOutputPort(
            "joint_torque", self._num_joints, self._calc_joint_torque,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )

    def _calc_joint_torque(self, context, output):
        theta = self._joint_angle.Eval(context)
        force = self._desired_force.Eval(context)
        T = np.asarray(self._force_to_torque(theta), dtype=float)
        if T.shape != (self._num_joints, 3):
            # Name the callable's mistake here rather than let a size error surface from inside a Simulator.
            raise ValueError(f"force_to_torque returned shape {T.shape}, expected ({self._num_joints}, 3)")
        output.SetFromVector(T @ force)
