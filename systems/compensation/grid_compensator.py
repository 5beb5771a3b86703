"""Gravity compensation from a calibrated grid (the delta paper's Section 4): no physical model needed.

The controller knows the handle's position from the joint angles (forward kinematics, a callable) and
interpolates the calibrated motor torques at it (GridInterpolator, eqs. (13) to (17)). Outside the grid,
the interpolator's policy applies; with policy "none" the `fallback` callable (a model, say) answers.
"""

from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.systems.compensation.grid_interpolation import GridInterpolator


class GridCompensator(LeafSystem):
    """Motor torques interpolated from a calibration grid at the handle's position.

    .. pydrake_system::

        name: GridCompensator
        input_ports:
        - joint_angle
        output_ports:
        - compensation_torque

    joint_angle: (n,) rad. compensation_torque: (n,) N*m, the interpolated holding torques.

    The grid holds either the n motor torques at each vertex, interpolated as they are, or the handle
    force that holds the device there (3 values), interpolated and mapped to the motors by
    force_to_torque(theta) at the actual configuration. The force field is the smoother of the two
    (the map's own variation is then exact, not interpolated), and it is what the calibration's
    accuracy is judged on (the grid-spacing study).

    Args:
        interpolator: a GridInterpolator whose values are the n motor torques (N*m) at each vertex, or
            the 3 handle forces (N) if force_to_torque is given.
        position_of: theta (n,) -> the handle's position (3,) m in the grid's frame.
        num_joints: n.
        fallback: theta -> torques (n,), used where the interpolator returns no value (policy "none");
            None with policy "none" gives zero torque there.
        force_to_torque: theta -> (n, 3), the map from handle force to motor torques, for a grid of forces.
    """

    def __init__(self, interpolator: GridInterpolator, position_of: Callable, num_joints: int,
                 fallback: Callable | None = None, force_to_torque: Callable | None = None):
        super().__init__()
        if not callable(position_of):
            raise ValueError(f"position_of must be callable, got {position_of!r}")
        if fallback is not None and not callable(fallback):
            raise ValueError(f"fallback must be callable or None, got {fallback!r}")
        if force_to_torque is not None and not callable(force_to_torque):
            raise ValueError(f"force_to_torque must be callable or None, got {force_to_torque!r}")
        self._grid, self._position_of, self._fallback = interpolator, position_of, fallback
        self._force_to_torque = force_to_torque
        self._n = int(num_joints)
        self._theta = self.DeclareVectorInputPort("joint_angle", self._n)
        self.DeclareVectorOutputPort("compensation_torque", self._n, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        theta = self._theta.Eval(context)
        value = self._grid(self._position_of(theta))
        if value is not None and self._force_to_torque is not None:
            value = self._force_to_torque(theta) @ value
        if value is None:
            value = self._fallback(theta) if self._fallback is not None else np.zeros(self._n)
        output.SetFromVector(value)
