"""Gravity compensation from a calibrated grid (the delta paper's Section 4): no physical model needed.

The controller knows the handle's position from the joint angles (forward kinematics, a callable) and
interpolates the calibrated motor torques at it (GridInterpolator, eqs. (13) to (17)). Outside the grid,
the interpolator's policy applies; with policy "none" the `fallback` callable (a model, say) answers.
"""

from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import LeafSystem

from hapticsim.systems.grid_interpolation import GridInterpolator


class GridCompensator(LeafSystem):
    """Motor torques interpolated from a calibration grid at the handle's position.

    .. pydrake_system::

        name: GridCompensator
        input_ports:
        - joint_angle
        output_ports:
        - compensation_torque

    joint_angle: (n,) rad. compensation_torque: (n,) N*m, the interpolated holding torques.

    Args:
        interpolator: a GridInterpolator whose values are the n motor torques (N*m) at each vertex.
        position_of: theta (n,) -> the handle's position (3,) m in the grid's frame.
        num_joints: n.
        fallback: theta -> torques (n,), used where the interpolator returns no value (policy "none");
            None with policy "none" gives zero torque there.
    """

    def __init__(self, interpolator: GridInterpolator, position_of: Callable, num_joints: int,
                 fallback: Callable | None = None):
        super().__init__()
        if not callable(position_of):
            raise ValueError(f"position_of must be callable, got {position_of!r}")
        if fallback is not None and not callable(fallback):
            raise ValueError(f"fallback must be callable or None, got {fallback!r}")
        self._grid, self._position_of, self._fallback = interpolator, position_of, fallback
        self._n = int(num_joints)
        self._theta = self.DeclareVectorInputPort("joint_angle", self._n)
        self.DeclareVectorOutputPort("compensation_torque", self._n, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        theta = self._theta.Eval(context)
        value = self._grid(self._position_of(theta))
        if value is None:
            value = self._fallback(theta) if self._fallback is not None else np.zeros(self._n)
        output.SetFromVector(value)
