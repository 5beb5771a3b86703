"""OperatorHandGrasp: the grasp's force -k (p - p_hand) - c (v - v_hand) at the handle point, the hand
sensor's reading (its negative) and the hand's position, against the path in closed form."""

import numpy as np
import pytest
from pydrake.common.value import Value
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import BodyIndex

from hapticsim.systems.instruments.hand_grasp import OperatorHandGrasp
from hapticsim.systems.instruments.hand_path import HandPath

K, C = 300.0, 5.0  # N/m, N*s/m
PATH = dict(amplitude_m=[0.03, 0.02, 0.01], segment_time=0.5, start_time=0.2, seed=3)
P_BH = np.array([0.0, 0.03, -0.02])  # m
P_START = np.array([0.1, -0.2, 0.25])  # m


def evaluate(grasp, t, X, V):
    context = grasp.CreateDefaultContext()
    context.SetTime(t)
    grasp.GetInputPort("body_poses").FixValue(context, Value[list[RigidTransform]]([RigidTransform(), X]))
    grasp.GetInputPort("body_spatial_velocities").FixValue(
        context, Value[list[SpatialVelocity]]([SpatialVelocity.Zero(), V]))
    (applied,) = grasp.GetOutputPort("spatial_forces").Eval(context)
    return (applied, grasp.GetOutputPort("sensor_force").Eval(context),
            grasp.GetOutputPort("hand_position").Eval(context))


@pytest.mark.parametrize("t, rpy, origin, w, v", [
    (0.0, [0.0, 0.0, 0.0], [0.1, -0.23, 0.27], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    (0.45, [0.2, -0.5, 0.9], [0.12, -0.21, 0.26], [0.5, -1.0, 2.0], [0.02, -0.05, 0.01]),
    (1.73, [-1.0, 0.3, 2.2], [0.08, -0.19, 0.22], [-2.0, 0.1, 0.3], [-0.1, 0.0, 0.04]),
])
def test_the_grasp_pulls_the_handle_point_toward_the_hand(t, rpy, origin, w, v):
    grasp = OperatorHandGrasp(BodyIndex(1), P_BH, P_START, K, C, **PATH)
    X, V = RigidTransform(RollPitchYaw(rpy), origin), SpatialVelocity(w, v)
    r = X.rotation().matrix() @ P_BH
    p, v_point = X.translation() + r, V.translational() + np.cross(V.rotational(), r)
    x_hand, v_hand = HandPath(PATH["seed"], tuple(PATH["amplitude_m"]), PATH["segment_time"], PATH["start_time"])(t)
    F = -K * (p - P_START - x_hand) - C * (v_point - v_hand)
    applied, sensed, hand = evaluate(grasp, t, X, V)
    assert int(applied.body_index) == 1
    np.testing.assert_array_equal(applied.p_BoBq_B, P_BH)  # applied at the handle point
    np.testing.assert_allclose(applied.F_Bq_W.translational(), F, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(applied.F_Bq_W.rotational(), np.zeros(3))  # a grasp holds no torque
    np.testing.assert_allclose(sensed, -F, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(hand, P_START + x_hand, rtol=0, atol=1e-15)


def test_the_hand_holds_still_at_the_start_until_start_time():
    grasp = OperatorHandGrasp(BodyIndex(1), P_BH, P_START, K, C, **PATH)
    for t in (0.0, 0.1, PATH["start_time"]):
        *_, hand = evaluate(grasp, t, RigidTransform(), SpatialVelocity.Zero())
        np.testing.assert_array_equal(hand, P_START)


@pytest.mark.parametrize("bad", [dict(stiffness=-1.0), dict(damping=float("nan")), dict(amplitude_m=[0.03, 0.03]),
                                 dict(segment_time=0.0), dict(p_start=[0.0, 0.0])])
def test_bad_arguments_are_refused(bad):
    kwargs = dict(body_index=BodyIndex(1), p_BH=P_BH, p_start=P_START, stiffness=K, damping=C) | PATH | bad
    with pytest.raises(ValueError):
        OperatorHandGrasp(**kwargs)


def test_the_paths_scalar_evaluation_gives_numpys_numbers_to_the_bit():
    """HandPath.at (the grasp's, once a step) against HandPath(t) at the same time: before the start, at it,
    on and between waypoints, and far enough out that a longer spline is built."""
    path = HandPath(PATH["seed"], tuple(PATH["amplitude_m"]), PATH["segment_time"], PATH["start_time"])
    times = np.concatenate([np.random.default_rng(2).uniform(-1.0, 60.0, 500),
                            [0.0, PATH["start_time"], PATH["start_time"] + PATH["segment_time"], 32.2, 52.7]])
    speeds = []
    for time in times:
        position, velocity = path(time)
        x, v = path.at(float(time))
        np.testing.assert_array_equal(x, position)
        np.testing.assert_array_equal(v, velocity)
        speeds.append(np.linalg.norm(velocity))
    assert max(speeds) > 0.01  # m/s: the path moves
