"""The report's teleoperation section: the five-link device as the master of the remote robot, kept cheap
(about a dozen simulated seconds): the master identified, position-force's analytic delay boundary over the
wall's stiffness, position-force past it without and with the passivity controller (and what the controller
costs where position-force is stable without it), and the wave channel's energy at 200 ms each way. The stability maps and Z_t come from `hapticsim experiment teleoperation DEVICE`
(minutes), not from this page."""

import html
import math
from pathlib import Path

from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.studies.teleoperation import master_identification, stability
from hapticsim.diagrams.studies.teleoperation.experiment import loop_model, passivity_run, passivity_tracking_run
from hapticsim.diagrams.studies.teleoperation.figures import plot_passivity
from hapticsim.diagrams.studies.teleoperation.two_port import position_force_boundary

SCENARIO = "five-link-teleop-wall"
STIFFNESSES = (1000.0, 3000.0, 5000.0, 10000.0, 30000.0)  # N/m, the walls of the analytic boundary
PASSIVITY_DELAY_S, PASSIVITY_STIFFNESS = 0.06, 10000.0  # where position-force is unstable
TRACKING_DELAY_S, TRACKING_DURATION_S = 0.02, 3.0  # where it is stable against the same wall; the hand moving
WAVE_DELAY_S, WAVE_STIFFNESS = 0.2, 30000.0  # s each way, N/m


def teleoperation_results(out: Path) -> dict:
    """The section's numbers (report.json's `teleoperation`), its figure written into out."""
    name, scenario = load_scenario(SCENARIO)
    master = master_identification.identify_master(name, scenario)
    model = loop_model(scenario, master)
    boundary = {f"{k:g}": position_force_boundary(model, k) for k in STIFFNESSES}
    runs = {key: passivity_run(name, scenario, passivity, PASSIVITY_DELAY_S, PASSIVITY_STIFFNESS, True)
            for key, passivity in (("without_controller", False), ("with_controller", True))}
    tracking = {key: passivity_tracking_run(name, scenario, passivity, TRACKING_DELAY_S, PASSIVITY_STIFFNESS,
                                            TRACKING_DURATION_S)
                for key, passivity in (("without_controller", False), ("with_controller", True))}
    wave = stability.stability_run(name, scenario, architecture="wave-variables", delay_s=WAVE_DELAY_S,
                                   stiffness=WAVE_STIFFNESS, quick=True)
    result = {
        "scenario": SCENARIO, "master": {"mass_kg": master.mass, "damping_N_s_per_m": master.damping,
                                         "stiffness_N_per_m": master.stiffness, "latency_s": master.latency,
                                         "coupling_mass_kg": master.coupling_mass,
                                         "lateral_mass_kg": master.lateral_mass},
        "position_force_boundary_ms": {k: (1e3 * v["delay_s"] if math.isfinite(v["delay_s"]) else None)
                                       for k, v in boundary.items()},
        "passivity": {"delay_ms": 1e3 * PASSIVITY_DELAY_S, "stiffness_N_per_m": PASSIVITY_STIFFNESS,
                      **{key: {k: v for k, v in run.items() if k not in ("time_s", "observed_energy_J")}
                         for key, run in runs.items()},
                      "tracking": {"delay_ms": 1e3 * TRACKING_DELAY_S, **tracking}},
        "wave_variables": {"delay_ms": 1e3 * WAVE_DELAY_S, "stiffness_N_per_m": WAVE_STIFFNESS,
                           "stable": stability.run_is_stable(wave),
                           "channel_energy_min_J": float(wave.signals["channel_energy"].min())},
    }
    figure = {"device": "five-link", "passivity": {"delay_ms": 1e3 * PASSIVITY_DELAY_S,
                                                   "stiffness_N_per_m": PASSIVITY_STIFFNESS, **runs}}
    result["figure"] = str(plot_passivity(figure, out / "teleoperation_passivity.png").relative_to(out))
    return result


def _row(cells) -> str:
    return "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>"


def teleoperation_section(out: Path, progress=None) -> tuple[str, dict]:
    """(the section's HTML, its numbers)."""
    if progress:
        progress("teleoperation: the five-link master, position-force's boundary, passivity control, waves ...")
    r = teleoperation_results(out)
    m, p, w = r["master"], r["passivity"], r["wave_variables"]
    boundary = "".join(_row((f"{k} N/m", "stable at any delay" if v is None else f"{v:.1f} ms"))
                       for k, v in r["position_force_boundary_ms"].items())
    runs = "".join(_row((key.replace("_", " "), "stable" if run["stable"] else "unstable",
                         f"{run['observed_energy_min_J']:.4f} J", f"{run['displayed_minus_tool_force_rms_N']:.3f} N"))
                   for key, run in ((k, p[k]) for k in ("without_controller", "with_controller")))
    t = p["tracking"]
    tracking = "".join(_row((key.replace("_", " "), f"{t[key]['position_error_rms_mm']:.2f} mm",
                             f"{t[key]['force_error_rms_N']:.2f} N", f"{t[key]['observed_energy_min_J']:.4f} J"))
                       for key in ("without_controller", "with_controller"))
    html_text = f"""<h2>Teleoperation</h2>
<p>The five-link device (its own controller chain, safety supervisor and simulated station, the operator's hand
pressing it) as the master of a remote Cartesian robot over a delayed channel (docs/teleoperation.md). The
master's handle, identified along z as the hand holds it: {m['mass_kg']:.3f} kg, {m['damping_N_s_per_m']:.3g} N*s/m,
{m['stiffness_N_per_m']:.3g} N/m, latency {1e3 * m['latency_s']:.2f} ms, and the hand's hold across z (coupling mass
{m['coupling_mass_kg']:.3f} kg, lateral mass {m['lateral_mass_kg']:.3f} kg). The stability maps, the simulated
boundaries and Z_t come from <code>hapticsim experiment teleoperation DEVICE</code> (minutes), not from this
page.</p>
<table><tr><th>Wall K_e</th><th>Position-force: delay each way at which the linearized loop turns unstable</th></tr>
{boundary}</table>
<p>Position-force at {p['delay_ms']:g} ms each way against {p['stiffness_N_per_m']:g} N/m, without and with the
time-domain passivity controller at the master's port; the price is the displayed force's departure from the
(scaled) tool force:</p>
<table><tr><th>Run</th><th>Stability</th><th>Observed energy, least</th><th>Displayed minus tool force, rms</th></tr>
{runs}</table>
<p>What the controller costs where position-force is stable without it: {t['delay_ms']:g} ms each way against the
same wall, the operator's hand moving along its path; the slave's distance from the master and the hand's force
against the scaled tool force:</p>
<table><tr><th>Run</th><th>Position error, rms</th><th>Force error, rms</th><th>Observed energy, least</th></tr>
{tracking}</table>
<p>Wave variables at {w['delay_ms']:g} ms each way against {w['stiffness_N_per_m']:g} N/m:
{'stable' if w['stable'] else 'unstable'}, the channel's energy at least {w['channel_energy_min_J']:.3g} J.</p>
<figure><img src="{r['figure']}" width="560"><figcaption>The passivity observer's energy</figcaption></figure>
"""
    return html_text, r
