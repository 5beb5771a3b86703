"""`hapticsim safety-check DEVICE`: the battery and a short fuzz, JSON keys as documented."""

import json

from cli import run_cli


def test_safety_check_writes_the_battery_and_the_fuzz(tmp_path):
    path = tmp_path / "safety.json"
    result = run_cli("safety-check", "five-link", "--fuzz-ticks", "500", "--json", path)
    assert result.returncode == 0, result.stderr
    report = json.loads(path.read_text())
    assert report == json.loads(result.stdout)
    assert set(report) == {"device", "faults", "fuzz"}
    for case in report["faults"].values():
        assert set(case) == {"detected", "cause", "latency_ms", "max_current_A", "max_handle_force_N"}
        assert case["detected"]
    assert {"ticks", "max_current_A", "current_limit_A", "violations", "faults_by_cause"} <= set(report["fuzz"])
    assert report["fuzz"]["ticks"] == 500 and report["fuzz"]["violations"] == 0


def test_safety_check_refuses_a_fuzz_of_no_ticks():
    result = run_cli("safety-check", "delta", "--fuzz-ticks", "0")
    assert result.returncode == 2 and "--fuzz-ticks" in result.stderr
