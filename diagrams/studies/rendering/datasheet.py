"""`hapticsim datasheet DEVICE`: a device in the terms CHAI3D's device table uses, beside its commercial devices.

    max_continuous_force_N      the force the device displays in every direction at its start (home), each
                                motor at most at the controller's max_current: min over directions u of
                                min_i I_max K_i G_i / |(T u)_i|, T the force map
    max_stable_stiffness_N_per_m the stiffest wall displayed stably at 1 kHz, B = 0, an operator's hand
                                pressing on the handle (z_width.max_stable_stiffness): the literature's
                                fingertip (OperatorHand.from_literature(): 6 g, 3 N*s/m, 400 N/m, after
                                Hajian and Howe, 1997) unless another hand is given
    max_damping_N_s_per_m       the largest wall damper stable on the softest wall of the sweep
    at_least                    the figures that reached their sweep's largest value (lower bounds)
    workspace_radius_m          the largest ball the handle reaches everywhere (workspace_ball), its centre
                                workspace_centre_m
"""

import dataclasses
import math

import numpy as np
from scipy import ndimage

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.scenarios.scenario import ForceClamp, OperatorHand, Wall, load_scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.studies.rendering import z_width

# CHAI3D's figures for the devices it supports (max force, max stable stiffness at 1 kHz, max damping),
# as its device table lists them.
COMMERCIAL = {
    "Touch": {"max_force_N": 3.3, "max_stable_stiffness_N_per_m": 400.0, "max_damping_N_s_per_m": 4.0},
    "PHANToM Desktop": {"max_force_N": 7.9, "max_stable_stiffness_N_per_m": 1000.0, "max_damping_N_s_per_m": 5.0},
    "Falcon": {"max_force_N": 8.0, "max_stable_stiffness_N_per_m": 3000.0, "max_damping_N_s_per_m": 20.0},
    "omega.3": {"max_force_N": 12.0, "max_stable_stiffness_N_per_m": 5000.0, "max_damping_N_s_per_m": 30.0},
    "delta.3": {"max_force_N": 20.0, "max_stable_stiffness_N_per_m": 5000.0, "max_damping_N_s_per_m": 30.0},
}


def _directions(count: int = 400) -> np.ndarray:
    """count unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(count) + 0.5
    polar, azimuth = np.arccos(1 - 2 * k / count), math.pi * (1 + 5**0.5) * k
    return np.column_stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)])


def _start(device):
    """The hold scenario and its device started (the datasheet's conditions)."""
    name, scenario = load_scenario(device.hold_scenario)
    return scenario, start_device(name, scenario)


def max_continuous_force(device_name: str) -> float:
    """N: the isotropic force limit at the hold scenario's start (module docstring)."""
    device = get_device(device_name)
    scenario, setup = _start(device)
    T = np.asarray(setup.force_map(setup.initial_motor_angles), dtype=float)
    K, G = setup.motor_constants()
    limit = scenario.controller.max_current * np.asarray(K) * np.asarray(G)  # N*m per motor
    torque_per_newton = np.abs(_directions() @ T.T)  # (directions, motors)
    with np.errstate(divide="ignore"):
        return float(np.min(np.min(limit / torque_per_newton, axis=1)))


def _radius_about(setup, centre, high: float, directions, steps: int) -> float:
    """m: the largest radius up to `high` about centre whose sphere's points (over `directions`) all reach."""
    if setup.configuration_at(centre) is None:
        return 0.0
    low = 0.0
    for _ in range(steps):
        radius = 0.5 * (low + high)
        if setup.reaches(centre + radius * directions).all():
            low = radius
        else:
            high = radius
    return low


def workspace_ball(device_name: str, *, spacing: float = 0.03, half_width: float = 0.4,
                   candidates: int = 6) -> tuple[np.ndarray, float]:
    """(centre, radius) in m of the largest ball the handle reaches everywhere (to the directions' lattice).

    The reachable points of a cubic lattice (`spacing`, `half_width` about the hold scenario's start) and their
    distance to the nearest unreachable one (scipy's Euclidean distance transform; outside the box counts as
    unreachable) give the candidate centres; the best `candidates` are each measured by bisection over 100
    directions, the best of them is moved by a pattern search (steps of half a spacing, halved three
    times), and its radius is measured at the end over 400 directions. The hold start sits where its scenario puts it, for the five-link device near a joint limit: a
    ball about it says little of the workspace."""
    device = get_device(device_name)
    _, setup = _start(device)
    origin = setup.initial_handle_position
    axis = np.arange(-half_width, half_width + 0.5 * spacing, spacing)
    grid = origin + np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1)
    reach = setup.reaches(grid.reshape(-1, 3))
    reach = np.pad(reach.reshape(grid.shape[:3]), 1, constant_values=False)
    clearance = ndimage.distance_transform_edt(reach)[1:-1, 1:-1, 1:-1] * spacing  # m to an unreachable point
    if not clearance.any():
        raise ValueError(f"{device.name}: no reachable point on a {spacing} m lattice about the start")
    directions = _directions(100)
    best = sorted(np.argsort(clearance, axis=None)[-candidates:],
                  key=lambda i: -_radius_about(setup, grid.reshape(-1, 3)[i],
                                               clearance.flat[i] + spacing, directions, 12))[0]
    centre = grid.reshape(-1, 3)[best]
    radius = _radius_about(setup, centre, clearance.flat[best] + spacing, directions, 14)
    step = 0.5 * spacing
    for _ in range(3):
        moved = True
        while moved:
            moved = False
            for offset in np.vstack([np.eye(3), -np.eye(3)]) * step:
                trial = _radius_about(setup, centre + offset, radius + 2 * step, directions, 14)
                if trial > radius:
                    centre, radius, moved = centre + offset, trial, True
        step *= 0.5
    return centre, _radius_about(setup, centre, radius + spacing, _directions(400), 16)


def workspace_radius(device_name: str) -> float:
    """m: the radius of workspace_ball."""
    return workspace_ball(device_name)[1]


def datasheet(device_name: str, settings: z_width.ZWidthSettings | None = None, progress=None, *,
              hand: OperatorHand | None = None) -> dict:
    """The device's datasheet (module docstring) and CHAI3D's devices beside it; the contacts' hand is `hand`'s
    mass, damping and stiffness (default OperatorHand.from_literature()), whatever settings' hand fields say."""
    hand = hand or OperatorHand.from_literature()
    settings = dataclasses.replace(settings or z_width.ZWidthSettings(), hand_mass=hand.mass,
                                   hand_stiffness=hand.stiffness, hand_damping=hand.damping)
    device = get_device(device_name)
    if progress:
        progress(f"datasheet {device.name}: force and workspace ...")
    force, (centre, radius) = max_continuous_force(device.name), workspace_ball(device.name)
    if progress:
        progress("datasheet: the stiffest stable wall and the largest stable damper (wall contacts) ...")
    stiffness = z_width.max_stable_stiffness(device.name, settings)
    softest = settings.stiffness_N_per_m[0]
    dampers = dataclasses.replace(settings, stiffness_N_per_m=[softest])
    damping_steps = [1.0, 4.0, 16.0, 64.0]
    damping = _max_stable_damping(device.name, dampers, damping_steps)
    # A figure at its sweep's largest value was never seen unstable: it is a lower bound.
    edge = [key for key, value, top in (("max_stable_stiffness_N_per_m", stiffness, settings.stiffness_N_per_m[-1]),
                                        ("max_damping_N_s_per_m", damping, damping_steps[-1])) if value >= top]
    return {
        "device": device.name,
        "max_continuous_force_N": force,
        "max_stable_stiffness_N_per_m": stiffness,
        "max_damping_N_s_per_m": damping,
        "workspace_radius_m": radius,
        "workspace_centre_m": centre.tolist(),
        "at_least": edge,
        "conditions": {"control_period_s": load_scenario(device.hold_scenario)[1].controller.period,
                       "wall_damping_N_s_per_m": 0.0,
                       "hand": {"mass_kg": settings.hand_mass, "stiffness_N_per_m": settings.hand_stiffness,
                                "damping_N_s_per_m": settings.hand_damping, "preload_N": settings.preload_N},
                       "damping_on_wall_N_per_m": softest},
        "commercial": COMMERCIAL,
    }


def _max_stable_damping(device_name: str, settings: z_width.ZWidthSettings, dampings: list[float]) -> float:
    """N*s/m: the largest of `dampings` stable on the wall settings.stiffness_N_per_m[0] with all smaller ones."""
    template = z_width.ContactCase(device_name, settings.stiffness_N_per_m[0], 0.0, settings.duration_s,
                                   settings.preload_N, settings.hand_stiffness, settings.hand_damping,
                                   hand_mass=settings.hand_mass)
    cases = [dataclasses.replace(template, damping=b) for b in dampings]
    best = 0.0
    for b, cell in zip(dampings, z_width._map(z_width.run_contact, cases, settings.workers)):
        if not cell["stable"]:
            break
        best = b
    return best


def format_datasheet(sheet: dict) -> str:
    """The datasheet as a table beside CHAI3D's devices."""
    rows = [(f"hapticsim {sheet['device']}", sheet["max_continuous_force_N"], sheet["max_stable_stiffness_N_per_m"],
             sheet["max_damping_N_s_per_m"])]
    rows += [(name, d["max_force_N"], d["max_stable_stiffness_N_per_m"], d["max_damping_N_s_per_m"])
             for name, d in sheet["commercial"].items()]
    lines = [f"{'device':<22}{'force (N)':>10}{'K (N/m)':>10}{'B (N*s/m)':>11}"]
    lines += [f"{name:<22}{f:>10.1f}{k:>10.0f}{b:>11.1f}" for name, f, k, b in rows]
    if sheet.get("at_least"):
        lines.append(f"at least (never unstable in the sweep): {', '.join(sheet['at_least'])}")
    lines.append(f"workspace radius: {sheet['workspace_radius_m'] * 100:.1f} cm (the largest ball reached everywhere)")
    return "\n".join(lines)


def wall_at_rest(device_name: str, stiffness: float = 300.0, depth: float = 0.01, duration: float = 0.6) -> dict:
    """The handle clamped (ForceClamp) `depth` inside a wall (normal +z): K times the penetration (from the true
    handle position) beside what the clamp reads, averaged over the last third of the run, gravity compensated."""
    device = get_device(device_name)
    name, scenario = load_scenario(device.hold_scenario)
    wall = Wall(point=[0.0, 0.0, depth], normal=[0.0, 0.0, 1.0], stiffness=stiffness)
    scenario = dataclasses.replace(scenario, duration=duration, environment=wall, test_bed=ForceClamp())
    log = simulate(name, scenario.validate(name))
    z = log.signals["handle_position"][:, 2]
    rest = log.time >= 2 * duration / 3
    penetration = float(np.mean(z[0] + depth - z[rest]))
    measured = float(np.mean(log.signals["sensor_force"][rest, 2]))
    return {"stiffness_N_per_m": stiffness, "penetration_m": penetration, "k_times_penetration_N": stiffness * penetration,
            "clamp_force_N": measured, "relative_error": measured / (stiffness * penetration) - 1}
