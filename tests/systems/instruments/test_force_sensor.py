"""HandleForceSensor: k (p_handle - p_anchor) + c (v_handle - v_anchor) for an anchor in the world or on a body."""

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity

from hapticsim.systems.instruments.force_sensor import HandleForceSensor

K, C = 3.0e4, 60.0  # N/m, N*s/m
P_BH = np.array([0.02, -0.01, 0.05])  # m, the handle point off the body's origin


def pose(rpy, p):
    return RigidTransform(RollPitchYaw(rpy), p)


def point(X, V, p_B):
    """The closed form of a body-fixed point's position and velocity: p = p_Bo + R p_B, v = v_Bo + w x R p_B."""
    r = X.rotation().matrix() @ p_B
    return X.translation() + r, V.translational() + np.cross(V.rotational(), r)


def reading(sensor, poses, velocities):
    context = sensor.CreateDefaultContext()
    sensor.GetInputPort("body_poses").FixValue(context, Value[list[RigidTransform]](poses))
    sensor.GetInputPort("body_spatial_velocities").FixValue(context, Value[list[SpatialVelocity]](velocities))
    return sensor.GetOutputPort("force").Eval(context)


# (rotation rpy (rad), origin (m), angular velocity (rad/s), origin velocity (m/s)) of the handle's body.
STATES = [
    ([0.0, 0.0, 0.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    ([0.3, -0.7, 1.1], [-0.05, 0.12, 0.31], [1.5, -0.4, 2.0], [0.1, -0.2, 0.05]),
    ([-1.2, 0.4, -2.5], [0.2, -0.1, 0.0], [-3.0, 0.7, 0.2], [-0.3, 0.0, 0.4]),
]


@pytest.mark.parametrize("rpy, origin, w, v", STATES)
def test_a_world_anchor_reads_the_spring_damper_force(rpy, origin, w, v):
    p0 = np.array([0.1, 0.2, 0.3])
    sensor = HandleForceSensor(1, P_BH, p0, K, C)
    X, V = pose(rpy, origin), SpatialVelocity(w, v)
    p, v_h = point(X, V, P_BH)
    world = (RigidTransform(), SpatialVelocity.Zero())
    force = reading(sensor, [world[0], X], [world[1], V])
    np.testing.assert_allclose(force, K * (p - p0) + C * v_h, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("rpy, origin, w, v", STATES)
def test_an_anchor_on_a_moving_body_reads_the_relative_spring_damper_force(rpy, origin, w, v):
    p_A = np.array([0.0, 0.01, -0.02])  # m, the anchor in the carriage's frame
    sensor = HandleForceSensor(2, P_BH, p_A, K, C, anchor_body_index=1)
    X, V = pose(rpy, origin), SpatialVelocity(w, v)
    X_carriage, V_carriage = pose([0.1, 0.0, -0.3], [0.12, 0.18, 0.33]), SpatialVelocity([0.2, 0.0, -0.5], [0.4, 0, 0])
    p, v_h = point(X, V, P_BH)
    p_a, v_a = point(X_carriage, V_carriage, p_A)
    force = reading(sensor, [RigidTransform(), X_carriage, X], [SpatialVelocity.Zero(), V_carriage, V])
    np.testing.assert_allclose(force, K * (p - p_a) + C * (v_h - v_a), rtol=1e-12, atol=1e-9)


def test_the_handle_at_its_anchor_and_at_rest_reads_zero():
    p0 = np.array([0.1, 0.2, 0.3])
    sensor = HandleForceSensor(1, P_BH, p0, K, C)
    X = pose([0.4, 0.2, -0.9], np.zeros(3))
    X = RigidTransform(X.rotation(), p0 - X.rotation().matrix() @ P_BH)
    force = reading(sensor, [RigidTransform(), X], [SpatialVelocity.Zero(), SpatialVelocity.Zero()])
    np.testing.assert_allclose(force, np.zeros(3), atol=1e-10)


@pytest.mark.parametrize("args", [
    dict(stiffness=-1.0), dict(damping=-0.1), dict(stiffness=float("inf")), dict(p0=[0.0, 0.0]),
])
def test_bad_arguments_are_refused(args):
    kwargs = dict(body_index=1, p_BH=P_BH, p0=np.zeros(3), stiffness=K, damping=C) | args
    with pytest.raises(ValueError):
        HandleForceSensor(**kwargs)
