"""The channel's passivity controller on hand-made sequences of encoder counts: its energy bound at
reversals and with a quantized velocity, and what it lets through."""

import math

import numpy as np
import pytest

from hapticsim.systems.teleoperation.passivity import ChannelPassivityController, energy_bounded_step

RESERVE, QUANTUM = 5e-4, 2e-4  # J, m
COUNT = 0.5 * QUANTUM  # m: one count at the handle (a reversal changes the displacement by two)


def _run(displacements, forces):
    """Steps the law over the sequences: the observed energies and the forces out (held over each period)."""
    energy, held, energies, out = 0.0, [0.0, 0.0, 0.0], [], []
    for d, f in zip(displacements, forces):
        held, energy, _ = energy_bounded_step(energy, held, list(d), list(f), RESERVE, QUANTUM)
        energies.append(energy)
        out.append(held)
    return np.asarray(energies), np.asarray(out)


def _naive_energy(displacements, forces):
    """The observer's energy with the master law's force passed through unchanged."""
    d, f = np.asarray(displacements), np.asarray(forces)
    return -np.cumsum(np.sum(np.vstack([np.zeros(3), f[:-1]]) * d, axis=1))


def test_a_reversal_under_a_held_force_stays_within_the_reserve():
    # a force of 3 N up held on a handle that the delayed force pushes up one count a period, then
    # reverses: the force works for the remote side on the way up, and the bound has to cut it in time
    up, z = [0.0, 0.0, COUNT], [0.0, 0.0, 3.0]
    displacements = [[0.0, 0.0, -COUNT]] * 5 + [up] * 20 + [[0.0, 0.0, -COUNT]] * 15
    forces = [z] * 40
    energies, out = _run(displacements, forces)
    assert _naive_energy(displacements, forces).min() < -5 * RESERVE  # unbounded, it would give that much
    assert energies.min() >= -RESERVE - 1e-12
    scale = out[:, 2] / 3.0
    assert np.all(out[:, :2] == 0.0) and np.all(scale >= 0.0) and np.all(scale <= 1.0)  # never reversed
    assert scale[4] == 1.0  # pressed into, with energy to spare: the force passes
    assert scale[10] < 0.5  # going up with the energy spent: withheld
    # pressed into again, the force absorbs what it is let through and the energy it may spend grows
    assert np.all(np.diff(scale[25:]) >= 0) and scale[-1] == 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_quantized_counts_never_take_the_energy_below_the_reserve(seed):
    # a handle dithering and creeping by whole counts along a direction (the displacement changes by at
    # most two counts a period), under a force that swings with the counts as a delayed wall's does
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    counts = [0]
    for _ in range(1999):
        counts.append(int(np.clip(counts[-1] + rng.integers(-2, 3), -1, 1)))
    displacements = [COUNT * c * direction for c in counts]
    position = np.cumsum(np.asarray(counts))
    forces = [(2.0 + 1e-3 * 3000.0 * COUNT * position[max(k - 60, 0)]) * direction + rng.normal(scale=0.5, size=3)
              for k in range(len(counts))]
    energies, out = _run(displacements, forces)
    assert energies.min() >= -RESERVE - 1e-12
    scales = [np.dot(o, f) / np.dot(f, f) for o, f in zip(out, forces)]
    for o, f, s in zip(out, forces, scales):  # the force out is the force scaled, by 0 to 1
        assert -1e-12 <= s <= 1 + 1e-12 and np.allclose(o, s * np.asarray(f), atol=1e-12)


def test_motion_into_the_force_passes_it_and_stores_energy():
    # the hand pressing the handle down against the wall's force, at rest at first
    displacements = [[0.0, 0.0, 0.0]] * 3 + [[0.0, 0.0, -COUNT]] * 10
    forces = [[0.0, 0.0, 1.0 + 0.2 * k] for k in range(13)]
    energies, out = _run(displacements, forces)
    assert np.allclose(out, forces)  # the reserve covers a count's work at rest: nothing withheld
    assert energies[-1] == pytest.approx(sum(0.2 * k + 1.0 for k in range(2, 12)) * COUNT)  # the held forces' work


def test_with_the_energy_spent_the_force_at_rest_is_what_one_quantum_of_motion_could_spend():
    force, energy, scale = energy_bounded_step(-RESERVE + 1e-5, [0.0] * 3, [0.0] * 3, [0.0, 0.0, 2.0], RESERVE,
                                               QUANTUM)
    assert energy == -RESERVE + 1e-5
    assert math.hypot(*force) == pytest.approx(1e-5 / QUANTUM) and scale == pytest.approx(1e-5 / QUANTUM / 2.0)
    # below the reserve (a motion the bound did not cover) the force stays off until motion gives energy back
    force, _, scale = energy_bounded_step(-2 * RESERVE, [0.0] * 3, [0.0] * 3, [0.0, 0.0, 2.0], RESERVE, QUANTUM)
    assert force == [0.0, 0.0, 0.0] and scale == 0.0


def test_the_system_counts_the_held_force_and_scales_it():
    pc = ChannelPassivityController(1e-3, RESERVE, QUANTUM)
    context = pc.CreateDefaultContext()
    pc.GetInputPort("handle_position").FixValue(context, np.zeros(3))
    pc.GetInputPort("force").FixValue(context, np.array([0.0, 0.0, 3.0]))
    pc.ExecuteInitializationEvents(context)
    energies = []
    for k in range(40):  # the handle pushed up one count a period under the force
        context.SetTime(1e-3 * k)
        pc.GetInputPort("handle_position").FixValue(context, np.array([0.0, 0.0, COUNT * k]))
        energies.append(pc.GetOutputPort("observed_energy").Eval(context)[0])
        scale = pc.GetOutputPort("passivity_force_scale").Eval(context)[0]
        context.SetDiscreteState(pc.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector())
    assert min(energies) >= -RESERVE - 1e-12 and min(energies) < -0.5 * RESERVE
    assert 0.0 <= scale < 0.1
    for bad in ({"reserve": -1.0}, {"quantum": 0.0}, {"quantum": math.nan}):
        with pytest.raises(ValueError):
            ChannelPassivityController(1e-3, **{"reserve": RESERVE, "quantum": QUANTUM, **bad})
