"""The handle's speed from the joint motion through a model callable, for the supervisor's speed check."""

from pydrake.systems.framework import LeafSystem


class HandleSpeed(LeafSystem):
    """|v_handle| from the joint angles and velocities by a model's callable.

    .. pydrake_system::

        name: HandleSpeed
        input_ports:
        - joint_angle
        - joint_velocity
        output_ports:
        - handle_speed

    joint_angle: (n,) rad. joint_velocity: (n,) rad/s. handle_speed: (1,) m/s, speed(theta,
    theta_dot). Stateless, direct feedthrough. (PlantHandleSpeed is the same in C++ for a plant
    whose loop closure is linear.)

    Args:
        speed: (theta, theta_dot) -> m/s.
        num_joints: n.
    """

    def __init__(self, speed, num_joints):
        super().__init__()
        if not callable(speed):
            raise ValueError(f"speed must be a callable (theta, theta_dot) -> m/s, got {speed!r}")
        self._speed = speed
        self._angle = self.DeclareVectorInputPort("joint_angle", num_joints)
        self._velocity = self.DeclareVectorInputPort("joint_velocity", num_joints)
        self.DeclareVectorOutputPort("handle_speed", 1, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        output.SetAtIndex(0, self._speed(self._angle.Eval(context), self._velocity.Eval(context)))
