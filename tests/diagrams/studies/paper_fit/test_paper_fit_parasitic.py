"""The paper-fit scenarios: five-link-parasitic-force-paper-fit (its `[fit]` tags read back, every fitted value
within its bounds, and Fig. 10's four figures within 15 % at the experiment's own settings) and the clamp
five-link-force-display-paper-fit (Fig. 7's 70 Hz); docs/paper_fit.md."""

import numpy as np
import pytest
from cli import run_cli

from hapticsim.diagrams.common.reference import FIVE_LINK
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.studies.five_link_paper.parasitic_force import run_parasitic_force
from hapticsim.diagrams.studies.paper_fit import five_link
from hapticsim.diagrams.studies.paper_fit.tags import scenario_fitted_values

FIGURES = {("none", "peak_N"): "parasitic_peak_none_N", ("dynamics", "peak_N"): "parasitic_peak_dynamics_N",
           ("none", "tail_N"): "parasitic_tail_none_N", ("dynamics", "tail_N"): "parasitic_tail_dynamics_N",
           ("dynamics+coulomb", "tail_N"): "parasitic_tail_dynamics_coulomb_N"}


def _missed(result) -> dict:
    """{figure: (model, paper)} of the Fig. 10 figures more than 15 % from the paper's."""
    out = {}
    for (case, metric), key in FIGURES.items():
        value, paper = result["cases"][case][metric], FIVE_LINK[key].value
        if abs(value - paper) > 0.15 * paper:
            out[key] = (round(value, 3), paper)
    return out


def test_the_scenario_tags_name_fig_10_and_every_fitted_value_lies_within_its_bounds():
    tags = scenario_fitted_values(five_link.FIT_SCENARIO)
    assert set(tags) == {five_link.FRICTION, five_link.ESTIMATE, five_link.ENCODER, five_link.JERK}
    for tag in tags.values():
        assert "Fig. 10" in tag.figures and tag.low < tag.high, tag
        assert np.all((tag.low <= np.asarray(tag.fitted)) & (np.asarray(tag.fitted) <= tag.high)), tag
        assert not tag.derived, tag  # each is fitted, the estimate's fraction included
    # The estimate is one fitted fraction of the true level on every joint, within [0, 1] (none to the true level).
    estimate = tags[five_link.ESTIMATE]
    assert estimate.fraction_of == five_link.FRICTION and (estimate.low, estimate.high) == (0.0, 1.0)
    true = np.asarray(tags[five_link.FRICTION].value)
    assert np.asarray(estimate.value) == pytest.approx(estimate.fraction * true, rel=2e-3)
    assert tags[five_link.ENCODER].value in five_link.ENCODER_COUNTS
    # Joints 2 and 3 share one level (the fit's one value for both).
    assert true[1] == true[2]


def test_a_fit_tag_without_bounds_in_a_scenario_is_refused(monkeypatch):
    from hapticsim.diagrams.studies.paper_fit import tags as tags_module

    text = tags_module.builtin_scenarios_text().replace("[bounds 0.005, 0.05]", "")
    monkeypatch.setattr(tags_module, "builtin_scenarios_text", lambda: text)
    with pytest.raises(ValueError, match="test_bed.jerk_time"):
        scenario_fitted_values(five_link.FIT_SCENARIO)


def test_the_device_file_is_the_arm_built_from_its_fitted_gripper_and_tube():
    fitted = get_device("five-link").load_parameters("paper-fit")
    built = five_link.arm(get_device("five-link").load_parameters(), fitted.M_G, fitted.M_Ar)
    for key, value in five_link.rounded(built).items():
        assert getattr(fitted, key) == pytest.approx(value, rel=0.01), key


@pytest.mark.slow
def test_the_paper_fit_scenario_lands_the_four_fig_10_figures_within_15_percent():
    """At the experiment's own duration and settings, the three cases of Fig. 10; the default scenario with the
    same device misses them (so the test can fail, and does where the fitted settings are absent)."""
    fitted = run_parasitic_force(cutoffs_hz=(), scenario=five_link.FIT_SCENARIO)
    assert fitted["settings"]["scenario"] == five_link.FIT_SCENARIO and fitted["settings"]["parameters"] == "paper-fit"
    assert _missed(fitted) == {}
    default = run_parasitic_force(cutoffs_hz=(), parameters="paper-fit")
    assert {"parasitic_peak_none_N", "parasitic_peak_dynamics_N", "parasitic_tail_dynamics_coulomb_N"} <= \
        set(_missed(default))


def test_the_command_line_refuses_a_scenario_without_the_test_bed_it_needs(tmp_path):
    for args, message in ((["parasitic-force", "--scenario", "five-link-hold"], "LinearStage"),
                          (["parasitic-force", "--scenario", "five-link-parasitic"], "unknown scenario"),
                          (["gravity-compensation", "--scenario", five_link.FIT_SCENARIO],
                           "--scenario applies only to parasitic-force")):
        result = run_cli("experiment", *args, "--out", str(tmp_path))
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr, result.stderr
    result = run_cli("evaluate", "five-link", "--scenario", "five-link-hold", "--out", str(tmp_path))
    assert result.returncode == 2 and "ForceClamp" in result.stderr and "Traceback" not in result.stderr


def test_the_paper_fit_clamp_lands_fig_7_where_the_default_clamp_does_not():
    """The clamp's stiffness, tagged like the parasitic scenario's values, gives the lighter arm the paper's
    70 Hz along y (at the quick settings' frequencies); the default clamp's 3e4 N/m, fitted to the default
    masses, gives it more than 15 % above."""
    (tag,) = scenario_fitted_values(five_link.CLAMP_SCENARIO).values()
    assert tag.key == five_link.STIFFNESS and "Fig. 7" in tag.figures and tag.low <= tag.value <= tag.high
    paper = FIVE_LINK["bandwidth_Hz"].value
    quick = [10, 40, 70, 150]
    assert abs(five_link.clamp_bandwidth(tag.value, quick) - paper) <= 0.15 * paper
    assert five_link.clamp_bandwidth(3.0e4, quick) > 1.15 * paper
