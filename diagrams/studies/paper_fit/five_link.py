"""The fit of the five-link device's `paper-fit` set: the gripper mass M_G, within the bounds its file states,
to the parasitic peak of the five-link paper's Fig. 10 (a), 1.5 N (diagrams/devices/five_link/paper_fit_parameters.yaml).

    python -m hapticsim.diagrams.studies.paper_fit.five_link   (JSON on stdout; about half a minute)

The peak is the tared peak of the scenario five-link-parasitic-force, case none (parasitic_force.py), one
simulated run per evaluation; a bounded scalar search (scipy.optimize.minimize_scalar, "bounded") minimizes
(peak - 1.5 N)^2. Link A's centre of mass and inertias follow M_G as default_parameters.yaml builds them: the
0.15 kg tube centred at 0.155 m (radius 12 mm), the gripper a 25 mm-radius sphere at the tip (L3), the
inertias about their combined centre. Only the search's end is the fit; docs/paper_fit.md says why it ends at
the lower bound.
"""

import dataclasses
import json
import tempfile
from pathlib import Path

from scipy.optimize import minimize_scalar

from hapticsim.diagrams.common.reference import FIVE_LINK
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters, named_parameter_sets
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.simulation.run import simulate
from hapticsim.diagrams.studies.evaluation.parasitic_force import SCENARIO, case_scenario
from hapticsim.diagrams.studies.paper_fit.tags import fitted_values
from hapticsim.diagrams.test_beds.linear_stage import stage_metrics

TUBE_CENTRE_M = 0.155  # m, link A's tube centred on its 0.31 m (default_parameters.yaml's construction)
TUBE_RADIUS_M = 0.012  # m
GRIPPER_RADIUS_M = 0.025  # m, the gripper as a solid sphere at the tip


def link_a(params, m_g: float) -> dict:
    """M_G and what follows from it: L_ac and link A's principal inertias (tube and sphere about their centre)."""
    m_g, m_t, length = float(m_g), params.M_Ar, params.L3
    l_ac = (m_t * TUBE_CENTRE_M + m_g * length) / (m_t + m_g)
    sphere = 0.4 * m_g * GRIPPER_RADIUS_M ** 2
    transverse = m_t * length ** 2 / 12 + m_t * (TUBE_CENTRE_M - l_ac) ** 2 + sphere + m_g * (length - l_ac) ** 2
    return {"M_G": m_g, "L_ac": l_ac, "I_xxA": transverse, "I_yyA": m_t * TUBE_RADIUS_M ** 2 + sphere,
            "I_zzA": transverse}


def parasitic_metrics(values: dict, case: str = "none") -> dict:
    """The parasitic-force metrics (peak_N, tail_N, ...) of one run with these parameter values."""
    name, base = load_scenario(SCENARIO)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "parameters.yaml"
        path.write_text("".join(f"{key}: {float(value)!r}\n" for key, value in values.items()))
        log = simulate(name, case_scenario(dataclasses.replace(base, parameters=str(path)), case),
                       duration=base.duration)
    return stage_metrics(log.time, log.signals["sensor_force"], base.test_bed)


def fit(params=None, *, xatol: float = 2e-3) -> dict:
    """{"values", "none", "dynamics", "paper"}: the fitted M_G with what follows from it, and the peaks it gives."""
    params = params or load_five_link_parameters()
    bounds = fitted_values(named_parameter_sets()["paper-fit"])["M_G"]
    target = FIVE_LINK["parasitic_peak_none_N"].value
    result = minimize_scalar(lambda m: (parasitic_metrics(link_a(params, m))["peak_N"] - target) ** 2,
                             bounds=(bounds.low, bounds.high), method="bounded", options={"xatol": xatol})
    values = link_a(params, float(result.x))
    rounded = {key: round(value, 4) if key in ("M_G", "L_ac") else float(f"{value:.3g}") for key, value in values.items()}
    return {"values": rounded,
            "none": parasitic_metrics(values), "dynamics": parasitic_metrics(values, "dynamics"),
            "paper": {"parasitic_peak_none_N": target,
                      "parasitic_peak_dynamics_N": FIVE_LINK["parasitic_peak_dynamics_N"].value}}


if __name__ == "__main__":
    print(json.dumps(fit(), indent=1))
