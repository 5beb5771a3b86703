"""ReadingGuard and FiniteReadingGuard alone: good readings pass bit for bit, bad ones are replaced by the last
good one."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from hapticsim.systems.control.reading_guard import FiniteReadingGuard, ReadingGuard


def run(readings, accepted=None, guard_type=ReadingGuard):
    guard = ReadingGuard(2, 1e-3, accepted) if guard_type is ReadingGuard else FiniteReadingGuard(2, 1e-3)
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


@pytest.mark.parametrize("guard_type", [ReadingGuard, FiniteReadingGuard])
def test_finite_readings_pass_and_non_finite_ones_hold_the_last_good_reading(guard_type):
    readings = [[0.1, 0.2], [0.3, 0.4], [math.nan, 0.5], [0.6, math.inf], [0.7, 0.8], [-math.inf, math.inf]]
    out = run(readings, guard_type=guard_type)
    expected = [[0.1, 0.2], [0.3, 0.4], [0.3, 0.4], [0.3, 0.4], [0.7, 0.8], [0.7, 0.8]]
    for (angles, ok), want in zip(out, expected):
        np.testing.assert_array_equal(angles, want)
        assert ok == 1.0  # non-finite readings are the supervisor's NAN, not a rejected reading


def test_a_reading_the_model_rejects_is_held_and_flagged():
    out = run([[0.1, 0.2], [5.0, 0.2], [0.3, 0.2]], accepted=lambda theta: abs(theta[0]) < 1.0)
    np.testing.assert_array_equal([angles for angles, _ in out], [[0.1, 0.2], [0.1, 0.2], [0.3, 0.2]])
    assert [ok for _, ok in out] == [1.0, 0.0, 1.0]


def test_the_finite_guard_holds_zeros_until_a_first_finite_reading():
    out = run([[math.nan, 0.0], [0.1, 0.2]], guard_type=FiniteReadingGuard)
    np.testing.assert_array_equal([angles for angles, _ in out], [[0.0, 0.0], [0.1, 0.2]])


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        ReadingGuard(0, 1e-3)
    with pytest.raises(ValueError):
        ReadingGuard(2, 0.0)
    with pytest.raises(ValueError):
        ReadingGuard(2, 1e-3, accepted=3)
    with pytest.raises(ValueError):
        FiniteReadingGuard(2, -1e-3)
