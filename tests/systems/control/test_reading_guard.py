"""ReadingGuard alone: good readings pass bit for bit, bad ones are replaced by the last good one."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hapticsim.systems.control.reading_guard import ReadingGuard


def run(readings, accepted=None):
    guard = ReadingGuard(2, 1e-3, accepted)
    context = guard.CreateDefaultContext()
    port = guard.get_input_port()
    port.FixValue(context, readings[0])
    simulator = Simulator(guard, context)
    simulator.Initialize()
    out = []
    for k, reading in enumerate(readings):
        port.FixValue(context, reading)
        out.append((guard.GetOutputPort("joint_angle").Eval(context).copy(), guard.GetOutputPort("reading_ok").Eval(context)[0]))
        simulator.AdvanceTo((k + 0.5) * 1e-3)
    return out


def test_finite_readings_pass_and_non_finite_ones_hold_the_last_good_reading():
    readings = [[0.1, 0.2], [0.3, 0.4], [math.nan, 0.5], [0.6, math.inf], [0.7, 0.8]]
    out = run(readings)
    expected = [[0.1, 0.2], [0.3, 0.4], [0.3, 0.4], [0.3, 0.4], [0.7, 0.8]]
    for (angles, ok), want in zip(out, expected):
        np.testing.assert_array_equal(angles, want)
        assert ok == 1.0  # non-finite readings are the supervisor's NAN, not a rejected reading


def test_a_reading_the_model_rejects_is_held_and_flagged():
    out = run([[0.1, 0.2], [5.0, 0.2], [0.3, 0.2]], accepted=lambda theta: abs(theta[0]) < 1.0)
    np.testing.assert_array_equal([angles for angles, _ in out], [[0.1, 0.2], [0.1, 0.2], [0.3, 0.2]])
    assert [ok for _, ok in out] == [1.0, 0.0, 1.0]


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        ReadingGuard(0, 1e-3)
    with pytest.raises(ValueError):
        ReadingGuard(2, 0.0)
    with pytest.raises(ValueError):
        ReadingGuard(2, 1e-3, accepted=3)
