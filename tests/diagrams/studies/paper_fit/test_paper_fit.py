"""The fits behind the paper-fit sets: their tags read back, the five-link construction of link A, and the
delta figures the fit aims at (docs/paper_fit.md)."""

import pytest

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.common.reference import DELTA
from hapticsim.diagrams.devices import get_device
from hapticsim.diagrams.devices.delta.grid import DEFAULT_SPACING_M, workspace_grid
from hapticsim.diagrams.devices.delta.parameters import named_parameter_sets as delta_sets
from hapticsim.diagrams.devices.five_link.parameters import named_parameter_sets as five_link_sets
from hapticsim.diagrams.studies.paper_fit import delta, five_link
from hapticsim.diagrams.studies.paper_fit.tags import fitted_values


def test_the_tags_give_each_value_its_figures_and_bounds_and_say_what_is_derived():
    tags = fitted_values(five_link_sets()["paper-fit"])
    assert [key for key, tag in tags.items() if not tag.derived] == ["M_G", "M_Ar"]
    assert all("Fig. 10 (a), (b)" in tag.figures for tag in tags.values())
    d = fitted_values(delta_sets()["paper-fit"])
    assert {"m_1", "m_e", "l_C3P1"} <= set(d) and not any(tag.derived for tag in d.values())
    assert all(tag.low <= tag.value <= tag.high for tag in (*tags.values(), *d.values()))


def test_a_value_without_a_tag_is_refused_naming_it(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("M_G: 0.05   # kg [fit] Fig. 10 (a) [bounds 0.03, 0.2] ok\nM_B: 0.1  # kg [chosen]\n")
    with pytest.raises(InputFileError, match="M_B"):
        fitted_values(path)


def test_link_a_is_built_as_the_default_file_builds_it():
    """With the default gripper, the default file's own numbers: the tube (0.15 kg at 0.155 m) and the 0.12 kg
    gripper at the tip give L_ac 0.224 m and I_xxA 2.84e-3, I_yyA 5.2e-5 kg*m^2 (default_parameters.yaml); link
    B, a uniform tube, I_xxB 1.23e-3 and I_yyB 1.7e-5."""
    defaults = get_device("five-link").load_parameters()
    built = five_link.link_a(defaults, defaults.M_G)
    assert built["L_ac"] == pytest.approx(defaults.L_ac, abs=5e-4)
    for key in ("I_xxA", "I_yyA", "I_zzA"):
        assert built[key] == pytest.approx(getattr(defaults, key), rel=0.01), key
    tube = five_link.arm(defaults, defaults.M_G, defaults.M_Ar)
    assert tube["I_xxB"] * defaults.M_B / tube["M_B"] == pytest.approx(defaults.I_xxB, rel=0.01)
    assert tube["I_yyB"] * defaults.M_B / tube["M_B"] == pytest.approx(defaults.I_yyB, rel=0.03)
    # The shipped set is the same construction at its fitted M_G and tube mass M_Ar.
    fitted = get_device("five-link").load_parameters("paper-fit")
    built = five_link.link_a(fitted, fitted.M_G, fitted.M_Ar)
    assert built["L_ac"] == pytest.approx(fitted.L_ac, abs=1e-4)
    assert built["I_xxA"] == pytest.approx(fitted.I_xxA, rel=0.01)


def test_the_delta_statics_figures_of_the_shipped_set_lie_within_15_percent_of_the_paper():
    params = get_device("delta").load_parameters("paper-fit")
    result = delta.figures(params, workspace_grid(params, DEFAULT_SPACING_M), delta.operator_path(params),
                           with_grid=False)
    for key in delta.STATICS_TARGETS:
        paper = DELTA[key].value
        assert abs(result[key] - paper) <= 0.15 * abs(paper), (key, result[key], paper)
    # Not a target, and not reached: the paper's > 8 N cannot hold with -41.96 % at f_n = 1.57 N.
    assert result["none_max_z_force_N"] < DELTA["none_max_z_force_N"].value
