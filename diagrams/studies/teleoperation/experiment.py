"""`hapticsim experiment teleoperation DEVICE`: the device as the master of the remote robot, each
architecture's stability over delay and wall stiffness, its transparency, and the checks against analysis.

1. The master's linear model is identified on the device (master_identification.py).
2. Position-force's delay boundary on three walls, from the linearized loop (two_port.py) and simulated
   (stability.py: bisection on the delay).
3. The stability map of every architecture over the delays and stiffnesses, and each run's channel energy.
4. Z_t at zero delay, measured from the hand's multisine (transparency.py) at each of its components in
   free space and against a soft wall, beside Lawrence's formula on the linearized two-port, and their
   largest gap (dB).
5. The passivity observer's energy on position-force where it is unstable, without and with the controller,
   and what the controller costs where both are stable (the hand moving along its path); the wave
   channel's position drift against the theory's.
"""

import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.scenarios.scenario import Scenario, load_scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.studies.teleoperation import master_identification as identification
from hapticsim.diagrams.studies.teleoperation import stability, transparency
from hapticsim.diagrams.studies.teleoperation.figures import plot_teleoperation
from hapticsim.diagrams.studies.teleoperation.two_port import (
    POSITION_FORCE,
    POSITION_POSITION,
    WAVE_VARIABLES,
    LoopModel,
    MasterModel,
    position_force_boundary,
    predicted_transparency,
    wall_impedance,
)
from hapticsim.diagrams.teleoperation.remote_robot import add_remote_robot, axis_masses

# name: (architecture, passivity controller)
ARCHITECTURES = {"position-position": (POSITION_POSITION, False), "position-force": (POSITION_FORCE, False),
                 "wave-variables": (WAVE_VARIABLES, False), "position-force-tdpa": (POSITION_FORCE, True)}
BAND_HZ = transparency.EXCITATION_BAND_HZ  # the band Z_t is compared in: the multisine's


@dataclass
class TeleoperationSettings:
    delays_s: tuple = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2)  # s each way, the map's
    stiffnesses: tuple = (100.0, 1000.0, 3000.0, 10000.0, 30000.0)  # N/m, the map's walls
    boundary_stiffnesses: tuple = (5000.0, 10000.0, 30000.0)  # N/m, position-force's boundary against analysis
    boundary_resolution_s: float = 0.002  # s
    longest_delay_s: float = 0.2  # s, each way
    soft_stiffness: float = 300.0  # N/m, the soft wall of the transparency runs
    transparency_periods: int = 4  # the multisine's whole periods recorded per run (Z_t is read on them)
    # The passivity controller's run: a wall and delay where position-force is unstable on both devices (the
    # delta's boundary comes in bands: at 60 ms against 1e4 N/m it is stable again).
    passivity_stiffness: float = 30000.0  # N/m
    passivity_delay_s: float = 0.1  # s
    tracking_stiffness: float = 10000.0  # N/m, the wall of the controller's cost, where position-force is stable
    tracking_delay_s: float = 0.02  # s
    tracking_duration_s: float = 4.0  # s
    drift_delay_s: float = 0.2  # s, the wave run whose drift is compared with the theory's
    drift_duration_s: float = 6.0  # s
    quick: bool = False
    workers: int = 1

    @classmethod
    def quick_settings(cls) -> "TeleoperationSettings":
        return cls(delays_s=(0.0, 0.05, 0.2), stiffnesses=(300.0, 30000.0), boundary_resolution_s=0.004,
                   transparency_periods=1, drift_duration_s=3.0, tracking_duration_s=3.0, quick=True)


def loop_model(scenario: Scenario, master: MasterModel) -> LoopModel:
    """The linearized loop of a teleoperation scenario along z, with the identified master."""
    env, controller = scenario.environment, scenario.controller
    slave_mass = float(axis_masses(add_remote_robot(DiagramBuilder(), env.remote))[2])
    a = math.exp(-2 * math.pi * controller.derivative_cutoff_hz * controller.period) if env.velocity_filter else 0.0
    return LoopModel(master, slave_mass, env.slave_kp, env.slave_kd, env.force_scale, env.wave_impedance,
                     controller.period, a, scenario.test_bed.stiffness, scenario.test_bed.damping)


def observed_energy(log) -> np.ndarray:
    """The passivity observer's energy (J) of a run's master port, as PassivityController counts it: the
    work of the force held over each period, -F(k-1) . (x(k) - x(k-1))."""
    force, position = log.signals["desired_force"], log.signals["handle_measured"]
    work = -np.sum(force[:-1] * np.diff(position, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(work)])


def _stability_cell(name, scenario, architecture, passivity, delay, stiffness, quick):
    log = stability.stability_run(name, scenario, architecture=architecture, delay_s=delay, stiffness=stiffness,
                                  passivity=passivity, quick=quick)
    return {"stable": stability.run_is_stable(log), "channel_energy_min_J": float(log.signals["channel_energy"].min()),
            "observed_energy_min_J": float(log.signals["observed_energy"].min()) if passivity else None}


def passivity_run(name, scenario, passivity, delay, stiffness, quick):
    log = stability.stability_run(name, scenario, architecture=POSITION_FORCE, delay_s=delay, stiffness=stiffness,
                                  passivity=passivity, quick=quick)
    energy = log.signals["observed_energy"][:, 0] if passivity else observed_energy(log)
    keep = log.time >= stability.SETTLE_S
    tool = scenario.environment.force_scale * log.signals["tool_force"]
    return {"stable": stability.run_is_stable(log), "time_s": log.time[::10].tolist(),
            "observed_energy_J": energy[::10].tolist(), "observed_energy_min_J": float(energy.min()),
            "force_scale_min": float(log.signals["passivity_force_scale"].min()) if passivity else None,
            "displayed_minus_tool_force_rms_N": float(np.sqrt(np.mean(
                np.sum((log.signals["desired_force"] - tool)[keep] ** 2, axis=1))))}


def passivity_tracking_run(name, scenario, passivity, delay, stiffness, duration):
    """Position-force against a wall with the scenario's hand moving along its path, without or with the
    passivity controller: how far the slave is from the master (position_error_rms_mm) and the hand's force
    from the scaled tool force (force_error_rms_N), the observed energy's least, whether it faulted."""
    env = scenario.environment
    remote = dataclasses.replace(env.remote, environment="wall", stiffness=stiffness)
    environment = dataclasses.replace(env, architecture=POSITION_FORCE, delay_s=delay, jitter_s=0.0, loss=0.0,
                                      passivity_controller=passivity, remote=remote)
    log = simulate(name, dataclasses.replace(scenario, environment=environment, duration=duration).validate(name))
    s, keep = log.signals, log.time >= stability.SETTLE_S
    position = (s["handle_measured"] - s["handle_measured"][0] - s["slave_position"])[keep]
    force = (-s["sensor_force"] - env.force_scale * s["tool_force"])[keep]
    rms = lambda x: float(np.sqrt(np.mean(np.sum(x ** 2, axis=1))))  # noqa: E731
    return {"position_error_rms_mm": 1e3 * rms(position), "force_error_rms_N": rms(force),
            "observed_energy_min_J": float(observed_energy(log).min()), "fault": bool(s["fault"].max() > 0)}


def _transparency(name, scenario, architecture, passivity, remote, stiffness, periods):
    run = transparency.transparency_scenario(scenario, architecture=architecture, passivity=passivity,
                                             remote=remote, stiffness=stiffness, periods=periods)
    return transparency.transparency_run(name, run)


def _wave_drift(name, scenario, delay, duration):
    env = dataclasses.replace(scenario.environment, architecture=WAVE_VARIABLES, delay_s=delay)
    log = simulate(name, dataclasses.replace(scenario, environment=env, duration=duration).validate(name))
    s, h, b = log.signals, scenario.controller.period, env.wave_impedance
    steps = env.delay_steps()
    master = s["handle_measured"][:, 2] - s["handle_measured"][0, 2]
    master_force = -s["desired_force"][:, 2]  # the force the master puts into the channel
    delayed_master = np.concatenate([np.zeros(steps), master[:-steps]])
    delayed_force = np.concatenate([np.zeros(steps), master_force[:-steps]])
    measured = s["slave_commanded_position"][:, 2] - delayed_master
    predicted = (h / b) * np.cumsum(delayed_force - s["slave_force"][:, 2])
    return {"delay_ms": 1e3 * delay, "drift_end_mm": 1e3 * float(measured[-1]),
            "drift_predicted_end_mm": 1e3 * float(predicted[-1]),
            "drift_max_abs_mm": 1e3 * float(np.abs(measured).max()),
            "drift_prediction_error_max_mm": 1e3 * float(np.abs(measured - predicted).max()),
            "channel_energy_min_J": float(s["channel_energy"].min())}


def _call(job):
    function, args = job
    return function(*args)


def _map(jobs, workers):
    if workers <= 1 or len(jobs) <= 1:
        return [_call(job) for job in jobs]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_call, jobs))


def _delay_key(delay):
    return f"{1e3 * delay:g}"


def _db(z) -> list[float]:
    return (20 * np.log10(np.abs(z))).tolist()


def _degrees(z) -> list[float]:
    return np.degrees(np.angle(z)).tolist()


def _transparency_summary(model, architecture, runs, soft_stiffness):
    """Z_t measured at the multisine's components and predicted by Lawrence's formula, in free space and
    against the soft wall, their gap at each component and the largest (dB); against the wall Z_t / Z_e too."""
    out = {}
    for remote, run in runs.items():
        f = np.asarray(run["frequency_Hz"])
        ze = (lambda s: 0.0) if remote == "free" else (lambda s: wall_impedance(soft_stiffness, 0.0, s))
        predicted = predicted_transparency(model, architecture, f, ze)
        measured = np.asarray(run["Zt"])
        gap = 20 * np.log10(np.abs(measured) / np.abs(predicted))
        worst = int(np.argmax(np.abs(gap)))
        entry = {"frequency_Hz": f.tolist(), "Zt_dB": _db(measured), "Zt_phase_deg": _degrees(measured),
                 "Zt_predicted_dB": _db(predicted), "Zt_predicted_phase_deg": _degrees(predicted),
                 "gap_dB": gap.tolist(), "largest_gap_dB": float(abs(gap[worst])),
                 "largest_gap_at_Hz": float(f[worst]),
                 # on a notch a small difference is many dB: the difference itself, in N*s/m
                 "largest_difference_N_s_per_m": float(np.abs(measured - predicted).max()),
                 "periods": run["periods"],
                 "unexcited_force_dB": run["unexcited_force_dB"], "above_band_force_dB": run["above_band_force_dB"]}
        if remote == "wall":
            z_e = np.array([wall_impedance(soft_stiffness, 0.0, 2j * math.pi * x) for x in f])
            entry["Ze_dB"] = _db(z_e)
            entry["Zt_over_Ze_dB"] = _db(measured / z_e)
            entry["Zt_over_Ze_predicted_dB"] = _db(predicted / z_e)
        out[remote] = entry
    out["largest_gap_dB"] = max(entry["largest_gap_dB"] for entry in out.values())
    return out


def run_teleoperation(device_name: str, settings: TeleoperationSettings | None = None, *, out_dir=None,
                      progress=None) -> dict:
    """The experiment (module docstring); the JSON the command writes. out_dir: its figures, if given."""
    settings = settings or TeleoperationSettings()
    say = progress or (lambda line: None)
    device = get_device(device_name)
    if not device.teleoperation_scenario:
        raise ValueError(f"the {device.name} device has no teleoperation scenario")
    name, scenario = load_scenario(device.teleoperation_scenario)
    say(f"identifying the {device.name} master along z ...")
    responses = _map([(identification.response_at, (name, scenario, 2, f))
                      for f in identification.FREQUENCIES_HZ], settings.workers)
    master = identification.fit_master(identification.FREQUENCIES_HZ, responses, scenario.test_bed.stiffness,
                                       scenario.test_bed.damping)
    model = loop_model(scenario, master)
    analytic = {f"{k:g}": position_force_boundary(model, k) for k in
                sorted(set(settings.stiffnesses) | set(settings.boundary_stiffnesses))}
    say("position-force boundaries, the stability maps, transparency ...")
    jobs, keys = [], []
    for k in settings.boundary_stiffnesses:  # the bisections take longest: they go first
        jobs.append((_boundary_job, (name, scenario, k, analytic[f"{k:g}"]["delay_s"], settings)))
        keys.append(("boundary", k))
    for label, (architecture, passivity) in ARCHITECTURES.items():
        for delay in settings.delays_s:
            for k in settings.stiffnesses:
                jobs.append((_stability_cell, (name, scenario, architecture, passivity, delay, k, settings.quick)))
                keys.append(("cell", label, delay, k))
        for remote, k in (("free", settings.soft_stiffness), ("wall", settings.soft_stiffness)):
            jobs.append((_transparency, (name, scenario, architecture, passivity, remote, k,
                                         settings.transparency_periods)))
            keys.append(("transparency", label, remote))
    for passivity in (False, True):
        jobs.append((passivity_run, (name, scenario, passivity, settings.passivity_delay_s,
                                      settings.passivity_stiffness, settings.quick)))
        keys.append(("passivity", passivity))
        jobs.append((passivity_tracking_run, (name, scenario, passivity, settings.tracking_delay_s,
                                              settings.tracking_stiffness, settings.tracking_duration_s)))
        keys.append(("tracking", passivity))
    jobs.append((_wave_drift, (name, scenario, settings.drift_delay_s, settings.drift_duration_s)))
    keys.append(("drift",))
    results = dict(enumerate(_map(jobs, settings.workers)))
    result = _assemble(device.name, settings, master, model, analytic, keys, results, out_dir)
    env = scenario.environment
    result["passivity"].update(reserve_J=env.passivity_reserve_J, quantum_m=env.passivity_quantum_m)
    return result


def _boundary_job(name, scenario, stiffness, guess, settings):
    return stability.simulated_boundary(name, scenario, stiffness, longest_s=settings.longest_delay_s,
                                        resolution_s=settings.boundary_resolution_s, guess_s=guess,
                                        quick=settings.quick)


def _assemble(device_name, settings, master, model, analytic, keys, results, out_dir) -> dict:
    architectures = {label: {"stable": {}, "channel_energy_min_J": math.inf} for label in ARCHITECTURES}
    runs = {label: {} for label in ARCHITECTURES}
    boundary, passivity_runs, tracking, drift = {}, {}, {}, None
    for index, key in enumerate(keys):
        result = results[index]
        if key[0] == "cell":
            _, label, delay, k = key
            entry = architectures[label]
            entry["stable"].setdefault(_delay_key(delay), {})[f"{k:g}"] = result["stable"]
            entry["channel_energy_min_J"] = min(entry["channel_energy_min_J"], result["channel_energy_min_J"])
            if result["observed_energy_min_J"] is not None:
                entry["observed_energy_min_J"] = min(entry.get("observed_energy_min_J", math.inf),
                                                     result["observed_energy_min_J"])
        elif key[0] == "transparency":
            runs[key[1]][key[2]] = result
        elif key[0] == "boundary":
            k = key[1]
            expected = analytic[f"{k:g}"]["delay_s"]
            simulated = result["delay_s"]
            boundary[f"{k:g}"] = {
                "analytic_ms": 1e3 * expected, "simulated_ms": 1e3 * simulated,
                "simulated_stable_below_ms": 1e3 * result["stable_below_s"], "runs": result["runs"],
                "crossing_frequency_Hz": analytic[f"{k:g}"]["crossing_frequency_Hz"],
                "relative_error": (simulated - expected) / expected if math.isfinite(expected) and expected > 0 else None}
        elif key[0] == "passivity":
            passivity_runs["with_controller" if key[1] else "without_controller"] = result
        elif key[0] == "tracking":
            tracking["with_controller" if key[1] else "without_controller"] = result
        else:
            drift = result
    for label, (architecture, _) in ARCHITECTURES.items():
        entry = architectures[label]
        entry["max_stable_delay_ms"] = {}
        for k in settings.stiffnesses:
            stable = [d for d in settings.delays_s if entry["stable"][_delay_key(d)][f"{k:g}"]]
            first_unstable = min([d for d in settings.delays_s if d not in stable], default=math.inf)
            entry["max_stable_delay_ms"][f"{k:g}"] = 1e3 * max([d for d in stable if d < first_unstable], default=-1e-3)
        entry["transparency"] = _transparency_summary(model, architecture, runs[label], settings.soft_stiffness)
        wall = runs[label]["wall"]
        entry["position_error_rms_mm"] = wall["position_error_rms_mm"]
        entry["force_error_rms_N"] = wall["force_error_rms_N"]
        entry["channel_energy_min_J"] = min(entry["channel_energy_min_J"], wall["channel_energy_min_J"],
                                            runs[label]["free"]["channel_energy_min_J"])
    result = {
        "device": device_name, "quick": settings.quick,
        "settings": {"delays_ms": [1e3 * d for d in settings.delays_s], "stiffnesses_N_per_m": list(settings.stiffnesses),
                     "soft_wall_N_per_m": settings.soft_stiffness, "band_Hz": list(BAND_HZ)},
        "architectures": architectures,
        "analytic": {"master": dataclasses.asdict(master),
                     "loop": {"slave_mass_kg": model.slave_mass, "slave_kp_N_per_m": model.slave_kp,
                              "slave_kd_N_s_per_m": model.slave_kd, "force_scale": model.force_scale,
                              "hand_stiffness_N_per_m": model.hand_stiffness, "hand_damping_N_s_per_m": model.hand_damping},
                     "position_force_boundary_ms": {k: 1e3 * v["delay_s"] for k, v in analytic.items()},
                     "position_force_boundary_check": boundary},
        "passivity": {"stiffness_N_per_m": settings.passivity_stiffness, "delay_ms": 1e3 * settings.passivity_delay_s,
                      **passivity_runs,
                      "tracking": {"delay_ms": 1e3 * settings.tracking_delay_s,
                                   "stiffness_N_per_m": settings.tracking_stiffness, **tracking}},
        "wave_drift": drift,
    }
    if out_dir is not None:
        result["figures"] = plot_teleoperation(result, out_dir)
    return _finite(result)


def _finite(value):
    """inf (stable at every delay) as None in the JSON."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
