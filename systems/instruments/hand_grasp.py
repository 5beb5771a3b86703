"""An operator's hand holding the handle through a soft grasp and moving it along its path."""

import math

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem, ValueProducer

from hapticsim.systems.instruments.hand_path import HandPath


class OperatorHandGrasp(LeafSystem):
    """The operator's hand: its grasp's force on the handle, and what a sensor in the hand reads.

    .. pydrake_system::

        name: OperatorHandGrasp
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - spatial_forces
        - sensor_force
        - hand_position

    spatial_forces: one ExternallyAppliedSpatialForce on the handle's body at the handle point,
    F = -k (p - p_hand) - c (v - v_hand), with p_hand = p_start + x_hand(t) and v_hand the hand's path
    (HandPath). The plant applies it explicitly over its step (k h^2 / m << 1 for a grasp).
    sensor_force (3, N, base frame): -F, the force the handle exerts on the hand. hand_position (3, m,
    base frame): p_hand.

    Args:
        body_index: index of the body carrying the handle.
        p_BH: handle point in that body's frame (m).
        p_start: the hand's start point, the handle's initial position (m, base frame).
        stiffness (N/m), damping (N*s/m): the grasp's (finite, >= 0).
        amplitude_m (3, m), segment_time (s, > 0), start_time (s), seed: the hand's path (HandPath).
        path: the hand's path in their place, if given (a HandPath or a MultisinePath: `at(t)` gives its
            offset (m) and velocity (m/s) as lists).
    """

    def __init__(self, body_index, p_BH, p_start, stiffness, damping, *, amplitude_m, segment_time, start_time,
                 seed, path=None):
        super().__init__()
        if not all(math.isfinite(x) and x >= 0 for x in (stiffness, damping)):
            raise ValueError(f"OperatorHandGrasp needs finite stiffness and damping >= 0 (got {stiffness}, {damping})")
        if len(amplitude_m) != 3 or not (math.isfinite(segment_time) and segment_time > 0):
            raise ValueError(f"OperatorHandGrasp needs 3 amplitudes and segment_time > 0 "
                             f"(got {amplitude_m}, {segment_time} s)")
        self._body_index = body_index  # a BodyIndex, as ExternallyAppliedSpatialForce takes it
        self._body = int(body_index)
        self._p_BH = np.asarray(p_BH, dtype=float)
        self._p_start = np.asarray(p_start, dtype=float)
        self._start = self._p_start.tolist()
        if self._p_BH.shape != (3,) or self._p_start.shape != (3,):
            raise ValueError(f"OperatorHandGrasp needs 3-vectors p_BH and p_start (got {p_BH}, {p_start})")
        self._k, self._c = float(stiffness), float(damping)
        self._hand_path = path if path is not None else HandPath(seed, tuple(amplitude_m), segment_time, start_time)
        self._path_at = (None, None)  # (t, path(t)): the outputs of one instant share it
        self._poses = self.DeclareAbstractInputPort("body_poses", Value[list[RigidTransform]]([]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", Value[list[SpatialVelocity]]([])
        )
        # F, once per instant for both outputs that need it.
        self._force = self.DeclareCacheEntry(
            "hand_force", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(3)), calc=self._calc_hand_force),
            prerequisites_of_calc={self.time_ticket(), self.all_input_ports_ticket()},
        )
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: Value[list[ExternallyAppliedSpatialForce]]([]), self._calc_spatial_forces,
            prerequisites_of_calc={self._force.ticket()},
        )
        self.DeclareVectorOutputPort("sensor_force", 3, self._calc_sensor_force,
                                     prerequisites_of_calc={self._force.ticket()})
        self.DeclareVectorOutputPort("hand_position", 3, self._calc_hand_position,
                                     prerequisites_of_calc={self.time_ticket()})

    def _path(self, t: float):
        # A function of time alone, so remembering the last instant's is exact. Lists of floats: HandPath.at.
        if self._path_at[0] != t:
            self._path_at = (t, self._hand_path.at(t))
        return self._path_at[1]

    def _calc_hand_force(self, context, value):
        """F (N, base frame): the hand's force on the handle, in scalar math (twice a step: the plant's
        input before its step, the logged sensor after it)."""
        X_WB, V_WB = self._poses.Eval(context)[self._body], self._velocities.Eval(context)[self._body]
        r = X_WB.rotation().multiply(self._p_BH).tolist()  # body origin to handle point, base frame
        w, o, v_o = V_WB.rotational().tolist(), X_WB.translation().tolist(), V_WB.translational().tolist()
        # v = v_Bo + w x r, written out.
        cross = (w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0])
        x_hand, v_hand = self._path(context.get_time())
        k, c, start = self._k, self._c, self._start
        value.set_value(np.array([-k * (o[i] + r[i] - start[i] - x_hand[i]) - c * (v_o[i] + cross[i] - v_hand[i])
                                  for i in range(3)]))

    def hand_force(self, context) -> np.ndarray:
        """F (N, base frame): the hand's force on the handle."""
        return self._force.Eval(context)

    def _calc_spatial_forces(self, context, output):
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._body_index
        applied.p_BoBq_B = self._p_BH
        applied.F_Bq_W = SpatialForce(np.zeros(3), self.hand_force(context))
        output.set_value([applied])

    def _calc_sensor_force(self, context, output):
        output.SetFromVector(-self.hand_force(context))

    def _calc_hand_position(self, context, output):
        output.SetFromVector(self._p_start + np.asarray(self._path(context.get_time())[0]))
