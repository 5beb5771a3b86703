"""`hapticsim emulate` and `hapticsim run` refuse what they cannot do in one line, exit status 2."""

import socket

from cli import run_cli


def test_run_refuses_a_bad_url_and_a_silent_device():
    result = run_cli("run", "five-link-hold", "--device", "http://127.0.0.1:80")
    assert result.returncode == 2 and "udp://HOST:PORT" in result.stderr and len(result.stderr.splitlines()) == 1
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:  # bound, never answers
        silent.bind(("127.0.0.1", 0))
        url = f"udp://127.0.0.1:{silent.getsockname()[1]}"
        result = run_cli("run", "five-link-hold", "--device", url,
                         "--set", f"backend=!Driver {{url: '{url}', connect_timeout_s: 0.2}}")
    assert result.returncode == 2 and "no answer from the device" in result.stderr


def test_run_refuses_a_test_bed_that_needs_the_plant():
    result = run_cli("run", "five-link-force-display", "--device", "udp://127.0.0.1:9")
    assert result.returncode == 2 and "needs the simulated device" in result.stderr


def test_simulate_refuses_the_link_backend():
    result = run_cli("simulate", "five-link-hold", "--set", "backend=!Driver {url: 'udp://127.0.0.1:9'}")
    assert result.returncode == 2 and "hapticsim run" in result.stderr


def test_emulate_refuses_a_bad_fault_spec_and_port(tmp_path):
    result = run_cli("emulate", "five-link", "--faults", "shake=1", "--duration", "1")
    assert result.returncode == 2 and "unknown item 'shake=1'" in result.stderr
    result = run_cli("emulate", "five-link", "--port", "70000", "--duration", "1")
    assert result.returncode == 2 and "--port" in result.stderr
