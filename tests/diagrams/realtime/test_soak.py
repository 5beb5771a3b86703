"""Emulator + runner as two processes (diagrams/realtime/soak.py), both stopped by SIGSTOP: a stall shorter than
the device's watchdog leaves the run going, a longer one stops it with the cause the rule gives
(docs/realtime.md, "Stalls") and zero currents. Each run lasts 2 s of real time."""

import pytest

from hapticsim.diagrams.realtime.emulator import WATCHDOG_S
from hapticsim.diagrams.realtime.soak import SoakSettings, parse_stall, run_figures, soak, summarize


def _soak(stall_ms):
    return soak(SoakSettings("five-link", runs=1, duration=2.0, stall_ms=stall_ms, stall_every_s=0.6, probe_s=0.0))


@pytest.mark.slow
def test_stalls_shorter_than_the_watchdog_are_ridden_through_by_skipping_the_missed_periods():
    summary = _soak(10.0)
    run = summary["per_run"][0]
    assert len(run["stalls_ms"]) >= 2, run
    assert summary["lasted"] == summary["runs"] == 1 and summary["failures"] == {}, run
    # The host skipped the periods it slept through (three stalls of 10 ms in the 2 s, at 0.6 s intervals;
    # the later ones fall after its end) rather than replaying them, and lost no 20 in a row.
    assert run["skipped_periods"] >= 2 * 5 and summary["worst_loss"] < 20
    # The emulator caught its plant up to the wall clock after each stall.
    assert summary["emulator_catch_up"]["count"] >= len(run["stalls_ms"])
    assert run["device_cause"] == "NONE" and run["currents_zero"]


@pytest.mark.slow
def test_a_stall_longer_than_the_watchdog_stops_the_run_at_the_device_then_the_host():
    summary = _soak(80.0)
    run = summary["per_run"][0]
    assert summary["lasted"] == 0 and summary["failures"] == {"COMM_LOSS (device WATCHDOG)": 1}, run
    # The device zeroed its currents on its first tick after the stall, well within its watchdog of its own
    # running time; the host, hearing no more states, declared COMM_LOSS; both ends zero.
    assert run["device_zeroed_after_ms"] <= WATCHDOG_S * 1e3
    assert run["currents_zero"] and summary["failed_with_currents_zero"] == 1
    assert run["ended"] == "fault" and run["host_cause"] == "COMM_LOSS"


def test_a_stall_spec_is_ms_at_every_seconds_and_a_bad_one_is_refused():
    assert parse_stall("25@2") == (25.0, 2.0)
    for bad in ("25", "25@", "@2", "0@2", "2500@2", "a@b", "25@2@3"):
        with pytest.raises(ValueError, match="MS@EVERY"):
            parse_stall(bad)


def test_the_summary_names_each_failure_by_its_causes_and_keeps_the_worst_figures():
    lasted = run_figures(_runner("duration", "NONE", 3.5, 4), _device("NONE", [0.0, 0.0, 0.0]), 0, [])
    lost = run_figures(_runner("fault", "COMM_LOSS", 61.0, 20), _device("WATCHDOG", [0.0, 0.0, 0.0], 1), 1, [60.0])
    frozen = run_figures(_runner("fault", "WATCHDOG", 2.0, 2), _device("STOP", [0.0, 0.0, 0.0]), 1, [])
    hung = run_figures(None, None, None, [])
    summary = summarize(SoakSettings("delta"), [lasted, lost, frozen, hung], None, interrupted=False)
    assert summary["runs"] == 4 and summary["lasted"] == 1
    assert summary["failures"] == {"COMM_LOSS (device WATCHDOG)": 1, "WATCHDOG": 1, "HUNG": 1}
    assert summary["failed_with_currents_zero"] == 2  # the hung run's currents are not known
    assert summary["worst_period_ms"] == 61.0 and summary["worst_loss"] == 20 and summary["missed_periods"] == 3 * 7
    assert lost["device_zeroed_after_ms"] == 1 and lasted["cause"] is None


def _runner(ended, cause, worst_ms, loss):
    return {"ended": ended, "safety": {"cause": cause, "fault_time_s": None if cause == "NONE" else 1.0},
            "timing": {"period_ms": {"max": worst_ms}, "skipped_periods": 7},
            "link": {"periods_without_state": loss, "longest_run_without_state": loss, "command_success_rate": 1.0}}


def _device(cause, currents, zeroed_after=None):
    events = [] if zeroed_after is None else [{"event": "WATCHDOG", "ticks_run_since_command": zeroed_after}]
    return {"cause": cause, "currents_at_end_A": currents, "events": events}
