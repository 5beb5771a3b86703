"""FaultInjector alone: readings and force pass outside the windows, altered inside them."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator

from hapticsim.systems.instruments.fault_injector import FaultInjector


def test_windows_alter_the_force_the_reading_and_freeze_the_sample():
    injector = FaultInjector(2, 1e-3, force=[math.nan, 0.0, 0.0], force_window=(0.005, 0.007), encoder=math.inf,
                             encoder_window=(0.002, 0.003), freeze_window=(0.004, math.inf),
                             stop_window=(0.006, 0.008), enable_windows=[(0.001, 0.002), (0.009, 1.0)])
    context = injector.CreateDefaultContext()
    injector.GetInputPort("desired_force").FixValue(context, [1.0, 2.0, 3.0])
    injector.GetInputPort("encoder_angle").FixValue(context, [0.0, 0.0])
    injector.GetInputPort("encoder_sample").FixValue(context, [0.0])
    simulator = Simulator(injector, context)
    simulator.Initialize()
    rows = []
    for k in range(10):
        injector.GetInputPort("encoder_angle").FixValue(context, [0.1 * k, -0.1 * k])
        injector.GetInputPort("encoder_sample").FixValue(context, [float(k)])
        simulator.AdvanceTo(k * 1e-3)
        rows.append({name: injector.GetOutputPort(name).Eval(context).copy() for name in
                     ("encoder_angle", "encoder_sample", "desired_force", "safety_enable", "safety_stop")})
    assert rows[2]["encoder_angle"][0] == math.inf and rows[2]["encoder_angle"][1] == -0.2
    np.testing.assert_allclose(rows[1]["encoder_angle"], [0.1, -0.1])
    samples = [r["encoder_sample"][0] for r in rows]
    assert samples[:4] == [0, 1, 2, 3] and set(samples[4:]) == {samples[4]}  # frozen from 4 ms on
    held = samples[4]
    np.testing.assert_allclose(rows[9]["encoder_angle"], [0.1 * held, -0.1 * held])  # angles held with it
    assert math.isnan(rows[5]["desired_force"][0]) and rows[7]["desired_force"][0] == 1.0
    assert [r["safety_stop"][0] for r in rows] == [0, 0, 0, 0, 0, 0, 1, 1, 0, 0]
    assert [r["safety_enable"][0] for r in rows] == [0, 1, 0, 0, 0, 0, 0, 0, 0, 1]
