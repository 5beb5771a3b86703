"""Mistakes in the YAML files a user writes: one line naming the file, the key and its line."""

import subprocess
import sys

import pytest

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.devices.delta.parameters import default_parameters_text as delta_defaults
from hapticsim.diagrams.devices.delta.parameters import load_delta_parameters
from hapticsim.diagrams.devices.five_link.parameters import default_parameters_text as five_link_defaults
from hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters
from hapticsim.diagrams.scenarios.scenario import load_scenario


def refusal(load, tmp_path, text, name="file.yaml") -> str:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(InputFileError) as caught:
        load(str(path))
    message = str(caught.value)
    assert "\n" not in message and str(path) in message
    return message


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"])
def test_an_empty_file_is_named_empty(tmp_path, text):
    assert "is empty" in refusal(load_five_link_parameters, tmp_path, text)
    assert "is empty" in refusal(load_scenario, tmp_path, text)


def test_broken_yaml_gives_line_and_column(tmp_path):
    message = refusal(load_five_link_parameters, tmp_path, "g: 9.81\nL1: [0.1\nL2: 2\n")
    assert "not valid YAML" in message and "line 3, column 3" in message


def test_a_word_where_a_number_belongs_names_the_key_and_line(tmp_path):
    message = refusal(load_five_link_parameters, tmp_path, "g: 9.81\nL2: abc\n")
    assert "line 2" in message and "L2 must be a number" in message and "'abc'" in message


def test_a_number_where_a_list_belongs_names_the_key(tmp_path):
    message = refusal(load_five_link_parameters, tmp_path, "K: 0.0603\n")
    assert "line 1" in message and "K must be a list" in message


def test_a_list_where_a_number_belongs_names_the_key(tmp_path):
    assert "L1 must be a number" in refusal(load_five_link_parameters, tmp_path, "L1: [0.1, 0.2]\n")


def test_the_other_devices_file_is_named_as_such(tmp_path):
    message = refusal(load_five_link_parameters, tmp_path, delta_defaults())
    assert "is a delta parameter file, not a five-link one" in message
    message = refusal(load_delta_parameters, tmp_path, five_link_defaults())
    assert "is a five-link parameter file, not a delta one" in message


def test_an_unknown_key_is_named_with_its_line(tmp_path):
    message = refusal(load_five_link_parameters, tmp_path, "g: 9.81\nL9: 0.1\n")
    assert "line 2" in message and "unknown key L9" in message


def test_a_file_holding_a_list_is_refused(tmp_path):
    assert "not a single value or a list" in refusal(load_five_link_parameters, tmp_path, "[1, 2]\n")


def test_scenario_nested_and_tagged_mistakes_name_the_dotted_key(tmp_path):
    message = refusal(load_scenario, tmp_path, "duration: 1.0\ncontroller:\n  gravty: true\n")
    assert "line 3" in message and "unknown key controller.gravty" in message
    message = refusal(load_scenario, tmp_path, "controller:\n  max_current: lots\n")
    assert "controller.max_current must be a number" in message
    message = refusal(load_scenario, tmp_path, "test_bed: !Nope {}\n")
    assert "test_bed needs a tag" in message and "!ForceClamp" in message
    message = refusal(load_scenario, tmp_path, "test_bed: !ForceClamp {stiffness: stiff}\n")
    assert "test_bed.stiffness must be a number" in message
    message = refusal(load_scenario, tmp_path, "passive_compensation: 3\n")
    assert "passive_compensation must be true or false" in message


def test_valid_files_still_load_with_their_values(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("L1: 0.31\nK: [0.05, 0.05, 0.05]\n")
    params = load_five_link_parameters(str(path))
    assert params.L1 == 0.31 and list(params.K) == [0.05, 0.05, 0.05]
    path = tmp_path / "s.yaml"
    path.write_text("duration: 2e-1\ntest_bed: !ForceClamp {stiffness: 2.0e4}\ncontroller: {max_current: 4}\n")
    _, scenario = load_scenario(str(path))
    assert scenario.duration == 0.2 and scenario.test_bed.stiffness == 2.0e4
    assert scenario.controller.max_current == 4.0


def test_the_other_devices_file_is_named_in_a_process_that_loaded_no_device(tmp_path):
    # In this process some test may have loaded every device already; a new interpreter has loaded none.
    path = tmp_path / "delta.yaml"
    path.write_text(delta_defaults())
    program = ("import sys\nfrom hapticsim.diagrams.devices.five_link.parameters import load_five_link_parameters\n"
               "try:\n    load_five_link_parameters(sys.argv[1])\nexcept Exception as error:\n    print(error)\n")
    done = subprocess.run([sys.executable, "-c", program, str(path)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "is a delta parameter file, not a five-link one" in done.stdout
