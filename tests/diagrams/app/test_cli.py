"""The command line's parser: values that start with a minus sign, and flags that would do nothing."""

import json

import pytest
from cli import run_cli

Q = "-0.2,0.6,-0.1"


@pytest.mark.parametrize("spelling", [("--q", Q), (f"--q={Q}",)])
def test_a_vector_flag_may_start_with_a_negative_number(spelling):
    result = run_cli("inspect", "five-link", *spelling, "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["q"] == [-0.2, 0.6, -0.1]


def test_a_negative_number_in_any_spelling_is_a_value():
    result = run_cli("inspect", "five-link", "--json", "--q", "-.2,6e-1,-1E-1")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["q"] == [-0.2, 0.6, -0.1]


@pytest.fixture(scope="module")
def five_link_grid(tmp_path_factory):
    path = tmp_path_factory.mktemp("grid") / "five-link.npz"
    assert run_cli("calibrate", "five-link", "--spacing", "0.02", "--out", path).returncode == 0
    return path


def test_grid_query_takes_a_negative_position(five_link_grid):
    spaced = run_cli("grid", "query", five_link_grid, "--p", "-0.1,0.4,0", "--json")
    joined = run_cli("grid", "query", five_link_grid, "--p=-0.1,0.4,0", "--json")
    assert spaced.returncode == 0, spaced.stderr
    assert json.loads(spaced.stdout) == json.loads(joined.stdout)


@pytest.mark.parametrize("argv, named", [
    (("grid-study", "five-link", "--spacings", "-0.02,0.03"), "--spacings must be positive"),
    (("calibrate", "five-link", "--spacing", "-0.02"), "--spacing must be positive"),
    (("calibrate", "five-link", "--spac", "-0.02"), "--spacing must be positive"),  # an abbreviation
    (("simulate", "five-link-hold", "--duration", "-1"), "--duration must be positive"),
    (("experiment", "force-display", "--workers", "-2"), "--workers must be at least 1"),
])
def test_a_negative_value_reaches_the_check_that_refuses_it(argv, named):
    result = run_cli(*argv)
    assert result.returncode == 2
    assert named in result.stderr and "expected one argument" not in result.stderr


def test_a_value_that_is_not_a_number_is_still_not_taken_for_one():
    result = run_cli("inspect", "five-link", "--q", "-x")
    assert result.returncode == 2 and "argument --q: expected one argument" in result.stderr
