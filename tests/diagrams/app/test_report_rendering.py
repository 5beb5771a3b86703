"""The report's haptic-rendering section, on stand-in figures (the wall-at-rest check itself is tested in
tests/diagrams/simulation/test_rendering_runs.py)."""

import json

from hapticsim.diagrams.app import report_rendering


def test_the_section_tabulates_each_device_beside_chai3d(tmp_path, monkeypatch):
    wall = {"stiffness_N_per_m": 300.0, "penetration_m": 0.0099, "k_times_penetration_N": 2.97,
            "clamp_force_N": 2.99, "relative_error": 2.99 / 2.97 - 1}
    monkeypatch.setattr(report_rendering, "wall_at_rest", lambda name: wall)
    monkeypatch.setattr(report_rendering, "max_continuous_force", lambda name: 5.0)
    monkeypatch.setattr(report_rendering, "workspace_radius", lambda name: 0.05)
    page = report_rendering.rendering_section(tmp_path)
    assert "<h2>Haptic rendering</h2>" in page
    for text in ("five-link: wall", "delta: wall", "clamp 2.990 N (+0.67 %)", "5.0 N", "5.0 cm", "CHAI3D: Falcon"):
        assert text in page
    saved = json.loads((tmp_path / "rendering.json").read_text())
    assert set(saved["devices"]) == {"five-link", "delta"} and saved["devices"]["delta"]["wall_at_rest"] == wall
