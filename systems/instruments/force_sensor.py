"""The reading of a force sensor between the handle and an anchor (a clamp's, or a linear stage's)."""

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.framework import LeafSystem


class HandleForceSensor(LeafSystem):
    """The reading of a test bed's force sensor (the clamp's, or the linear stage's).

    .. pydrake_system::

        name: HandleForceSensor
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - force

    force (3, N, base frame): the force the handle exerts on the sensor,
    k (p_handle - p_anchor) + c (v_handle - v_anchor), which is exactly the negative of what the
    plant's bushing applies to the handle. The anchor is fixed in the world (a clamp) or a point of a
    moving body (the linear stage's carriage).

    Args:
        body_index: index of the body carrying the handle.
        p_BH: handle point in that body's frame (m).
        p0: the anchor: in the base frame (m) if anchor_body_index is None, else in that body's frame.
        stiffness (N/m), damping (N*s/m): the sensor's (finite, >= 0).
        anchor_body_index: the body the anchor moves with, or None for an anchor fixed in the world.
    """

    def __init__(self, body_index, p_BH, p0, stiffness, damping, anchor_body_index=None):
        super().__init__()
        if not all(math.isfinite(x) and x >= 0 for x in (stiffness, damping)):
            raise ValueError(f"HandleForceSensor needs finite stiffness and damping >= 0 (got {stiffness}, {damping})")
        self._body = int(body_index)
        self._p_BH = np.asarray(p_BH, dtype=float)
        self._p0 = np.asarray(p0, dtype=float)
        if self._p_BH.shape != (3,) or self._p0.shape != (3,):
            raise ValueError(f"HandleForceSensor needs 3-vectors p_BH and p0 (got {p_BH}, {p0})")
        self._anchor_body = None if anchor_body_index is None else int(anchor_body_index)
        self._k, self._c = float(stiffness), float(damping)
        self._poses = self.DeclareAbstractInputPort("body_poses", Value[list[RigidTransform]]([]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value[list[SpatialVelocity]]([])
        )
        self.DeclareVectorOutputPort("force", 3, self._calc)

    @staticmethod
    def _point(poses, velocities, body, p_B):
        X_WB, V_WB = poses[body], velocities[body]
        r = X_WB.rotation().multiply(p_B)
        w = V_WB.rotational()
        # w x r written out: np.cross costs some 25 us on 3-vectors, at every plant step (the same products).
        w_x_r = np.array([w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]])
        return X_WB.translation() + r, V_WB.translational() + w_x_r

    def _calc(self, context, output):
        poses, velocities = self._poses.Eval(context), self._velocities.Eval(context)
        p, v = self._point(poses, velocities, self._body, self._p_BH)
        if self._anchor_body is None:
            p_anchor, v_anchor = self._p0, 0.0
        else:
            p_anchor, v_anchor = self._point(poses, velocities, self._anchor_body, self._p0)
        output.SetFromVector(self._k * (p - p_anchor) + self._c * (v - v_anchor))
