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
    (("simulate", "five-link-hold", "--duration", "-1"), "--duration: must be a positive finite number"),
    (("experiment", "force-display", "--workers", "-2"), "--workers must be at least 1"),
])
def test_a_negative_value_reaches_the_check_that_refuses_it(argv, named):
    result = run_cli(*argv)
    assert result.returncode == 2
    assert named in result.stderr and "expected one argument" not in result.stderr


def test_a_value_that_is_not_a_number_is_still_not_taken_for_one():
    result = run_cli("inspect", "five-link", "--q", "-x")
    assert result.returncode == 2 and "argument --q: expected one argument" in result.stderr


@pytest.mark.parametrize("argv, message", [
    (("optimize-passive", "five-link", "--vary-lever"), "--vary-lever applies only to a device with a counterweight"),
    (("optimize-passive", "delta", "--seed", "-1"), "--seed must be a non-negative integer"),
    (("inspect", "five-link", "--passive", "off"), "--passive applies only to a device with a counterweight"),
    (("view", "five-link", "--duration=-3"), "--duration: must be a positive finite number"),
    (("view", "delta", "--duration", "0"), "--duration: must be a positive finite number"),
    (("calibrate", "five-link", "--move-s", "2"), "--move-s applies only to --method procedure"),
    (("calibrate", "delta", "--workers", "1", "--hold-s", "1", "--average-s", "0.5"),
     "--workers, --hold-s, --average-s apply only to --method procedure"),
    (("calibrate", "delta", "--passive", "on"), "--passive applies only to --method procedure"),
    (("calibrate", "five-link", "--method", "procedure", "--passive", "off"), "the five-link device has none"),
    (("experiment", "parasitic-force", "--workers", "2"), "--workers applies only to the delta experiments"),
])
def test_a_flag_that_would_do_nothing_is_refused(argv, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where the default outputs would go
    result = run_cli(*argv)
    assert result.returncode == 2, result.stdout
    assert message in result.stderr and "Traceback" not in result.stderr
    assert not any(tmp_path.iterdir())  # refused before any work


def test_grid_info_refuses_a_position(five_link_grid):
    result = run_cli("grid", "info", five_link_grid, "--p", "0,0.4,0")
    assert result.returncode == 2 and "--p applies only to grid query" in result.stderr
    assert run_cli("grid", "info", five_link_grid).returncode == 0
