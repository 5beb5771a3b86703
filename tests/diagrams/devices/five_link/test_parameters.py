"""Parameter files: defaults load and validate; every kind of bad file gives a one-line error naming the field."""


import pytest
from cli import run_cli

from hapticsim.diagrams.devices.five_link.parameters import (
    FiveLinkParameters,
    default_parameters_text,
    load_five_link_parameters,
)


def write(tmp_path, text):
    path = tmp_path / "params.yaml"
    path.write_text(text)
    return path


def test_defaults_are_complete_and_combined_masses_follow_the_paper(five_link_params):
    p = five_link_params
    assert p.M_A == pytest.approx(p.M_G + p.M_Ar)
    assert p.M_C == pytest.approx(p.M_BC + p.M_Cr)
    assert p.M_D == pytest.approx(p.M_BD + p.M_Dr)
    assert p.G == [10.0, 10.7, 10.7] and p.K == [0.0603] * 3  # printed in eq. (8)


def test_a_user_file_overrides_only_what_it_names(tmp_path, five_link_params):
    p = load_five_link_parameters(write(tmp_path, "M_G: 0.2\nL1: 0.5\n"))
    assert (p.M_G, p.L1) == (0.2, 0.5)
    assert p.L3 == five_link_params.L3


def test_the_printed_default_file_round_trips(tmp_path, five_link_params):
    assert load_five_link_parameters(write(tmp_path, default_parameters_text())) == five_link_params


@pytest.mark.parametrize(
    "text, field",
    [
        ("M_X: 1.0\n", "M_X"),  # unknown key
        ("M_B: 0.0\n", "M_B"),
        ("M_Dr: -0.1\n", "M_Dr"),
        ("L2: -0.1\n", "L2"),
        ("d: 0\n", "d"),
        ("I_xxA: -1e-3\n", "I_xxA"),
        ("I_xxC: 1.0\nI_yyC: 1e-4\nI_zzC: 1e-4\n", "triangle"),
        ("G: [10.0, 10.7]\n", "G"),
        ("theta2_limits: [1.0, 0.5]\n", "theta2_limits"),
        ("theta2_minus_theta3_limits: [-0.2, 1.0]\n", "theta2_minus_theta3_limits"),
        ("L1: .nan\n", "L1"),
        ("L1: [1, 2\n", "params.yaml"),  # malformed YAML
    ],
)
def test_bad_parameter_files_are_refused_naming_the_field(tmp_path, text, field):
    with pytest.raises(ValueError, match=field) as error:
        load_five_link_parameters(write(tmp_path, text))
    assert "\n" not in str(error.value)


def test_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        load_five_link_parameters(tmp_path / "nope.yaml")


def test_an_unloaded_dataclass_is_not_a_device():
    """The dataclass holds no numbers of its own: forgetting to load the file cannot pass validation."""
    with pytest.raises(ValueError, match="finite"):
        FiveLinkParameters().validate()


@pytest.mark.parametrize(
    "args, message",
    [
        (["inspect", "five-link", "--q", "0.3,1.6,-0.2"], "theta2 = 1.6 rad outside"),
        (["inspect", "five-link", "--q", "0.3,0.6"], "--q must be 3"),
        (["inspect", "five-link", "--q", "a,b,c"], "--q must be 3"),
        (["inspect", "five-link", "--params", "/nonexistent.yaml"], "cannot read"),
        (["inspect", "delta-x"], "invalid choice"),
        (["inspect"], "required"),
    ],
)
def test_cli_user_mistakes_exit_nonzero_with_one_line(args, message):
    result = run_cli(*args)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and message in result.stderr
    assert "Traceback" not in result.stderr


def test_cli_bad_parameter_file_names_the_field(tmp_path):
    result = run_cli("inspect", "five-link", "--params", str(write(tmp_path, "M_B: -2\n")))
    assert result.returncode == 2
    assert "M_B" in result.stderr and result.stderr.count("\n") == 1
