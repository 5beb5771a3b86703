"""Delta-like device parameter files: defaults load and validate; bad files give a one-line error naming the field."""

import dataclasses
import re

import pytest

from hapticsim.diagrams.devices.delta.parameters import DeltaParameters, default_parameters_text, load_delta_parameters


def write(tmp_path, text):
    path = tmp_path / "delta.yaml"
    path.write_text(text)
    return path


def test_defaults_load_validate_and_describe_two_mirrored_chains():
    p = load_delta_parameters()
    assert len(p.x_i3) == len(p.y_i3) == len(p.z_i3) == len(p.theta_i) == 2
    assert p.y_i3[0] == -p.y_i3[1]  # mirror images in the x-z plane
    assert p.theta_i[0] + p.theta_i[1] == pytest.approx(-3.141592653589793)
    assert p.total_mass() == pytest.approx(2 * sum(p.chain_masses()) + p.m_e + p.m_aux)


def test_every_default_value_has_a_unit_and_a_source_comment():
    for line in default_parameters_text().splitlines():
        if line and not line.startswith("#") and ":" in line:
            name = line.split(":")[0]
            if name.endswith("_limits"):
                continue  # the limits share one sourced comment block
            assert "#" in line and "[" in line.split("#", 1)[1], line


def test_a_user_file_overrides_only_what_it_names(tmp_path):
    defaults = load_delta_parameters()
    p = load_delta_parameters(write(tmp_path, "m_e: 0.5\nl_C1C2: 0.3\n"))
    assert (p.m_e, p.l_C1C2) == (0.5, 0.3)
    assert dataclasses.replace(p, m_e=defaults.m_e, l_C1C2=defaults.l_C1C2) == defaults


def test_the_printed_default_file_round_trips(tmp_path):
    assert load_delta_parameters(write(tmp_path, default_parameters_text())) == load_delta_parameters()


@pytest.mark.parametrize(
    "text, field",
    [
        ("m_7: 1.0\n", "m_7"),  # unknown key
        ("m_1: 0.0\n", "m_1"),
        ("m_e: -0.1\n", "m_e"),
        ("m_aux: -0.1\n", "m_aux"),
        ("l: 0\n", "l"),
        ("l_C2C3: -0.2\n", "l_C2C3"),
        ("l_C3C4: 0.0\n", "l_C3C4"),
        ("l_C2P3: -0.01\n", "l_C2P3"),
        ("y_i3: [0.1]\n", "y_i3"),
        ("theta_i: [0.0, 1.0, 2.0]\n", "theta_i"),
        ("alpha_limits: [1.0, 0.5]\n", "alpha_limits"),
        ("gamma_limits: [-1.6, 0.5]\n", "gamma_limits"),
        ("beta_minus_alpha_limits: [-0.2, 1.0]\n", "beta_minus_alpha_limits"),
        ("g: -9.81\n", "g"),
        ("l_C1C2: .nan\n", "l_C1C2"),
        ("x_i3: [0.0, .inf]\n", "x_i3"),
        ("l: [1, 2\n", "delta.yaml"),  # malformed YAML
    ],
)
def test_bad_parameter_files_are_refused_naming_the_field(tmp_path, text, field):
    with pytest.raises(ValueError) as error:
        load_delta_parameters(write(tmp_path, text))
    message = str(error.value)
    assert "\n" not in message
    assert "delta.yaml" in message
    # The field is named as a word of its own (so "l" is not found inside "l_C2C3").
    assert re.search(rf"(?<![A-Za-z0-9_]){re.escape(field)}(?![A-Za-z0-9_])", message), message


def test_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        load_delta_parameters(tmp_path / "nope.yaml")


def test_an_unloaded_dataclass_is_not_a_device():
    with pytest.raises(ValueError, match="finite"):
        DeltaParameters().validate()
