"""`hapticsim simulate SCENARIO --replay FILE.html`: the page is written and holds the recorded animation of the
mechanism and the handle, with the wall or sphere drawn where the scenario puts it."""

import dataclasses
import re

import numpy as np
import pytest
from browser import load_page, needs_chromium, page_errors
from cli import run_cli
from meshcat_page import page_messages

from hapticsim.diagrams.rendering.environment import Sphere
from hapticsim.diagrams.scenarios.scenario import load_scenario
from hapticsim.diagrams.scenarios.start import start_device
from hapticsim.diagrams.simulation.replay import FRAMES_PER_SECOND, WALL_SIZE_M, simulate_replay


def _handle_start(scenario_name: str) -> np.ndarray:
    name, scenario = load_scenario(scenario_name)
    return np.asarray(start_device(name, scenario).initial_handle_position)


def test_a_replay_of_a_wall_holds_the_mechanism_and_handle_animation(tmp_path):
    page_path, duration = tmp_path / "replay" / "wall.html", 0.5
    result = run_cli("simulate", "five-link-wall", "--duration", duration, "--replay", page_path,
                     "--out", tmp_path / "out")
    assert result.returncode == 0, result.stderr
    page = page_path.read_text()
    assert page.lstrip().lower().startswith("<!doctype html") and "</html>" in page
    assert not re.search(r"<script[^>]+src=", page)  # every script inlined: the page plays offline
    assert not list(page_path.parent.glob(".*"))  # written atomically: no temporary file left
    messages = page_messages(page)
    animations = [m for m in messages if m["type"] == "set_animation"]
    assert len(animations) == 1
    tracks = {a["path"]: {t["name"]: t["keys"] for t in a["clip"]["tracks"]} for a in animations[0]["animations"]}
    frames = int(duration * FRAMES_PER_SECOND) + 1  # one per 1/64 s from t = 0 to the end
    links = [path for path in tracks if path.startswith("/drake/visualizer/five_link/")]
    assert len(links) >= 5  # the five-link mechanism's links, each animated
    moved = 0.0
    for path in links:
        keys = tracks[path][".position"]
        assert len(keys) >= frames - 1
        moved = max(moved, max(np.linalg.norm(np.subtract(k["value"], keys[0]["value"])) for k in keys))
    assert moved > 1e-4  # the hand moves the handle from t = 0.2 s on: the links move in the recording
    handle = tracks["/environment/handle"][".position"]
    assert len(handle) == frames
    start = _handle_start("five-link-wall")
    np.testing.assert_allclose(handle[0]["value"], start, atol=1e-9)
    # The wall: its top face on the scenario's plane, 1 cm below the handle's start, normal +z.
    wall = [m for m in messages if m["type"] == "set_transform" and m["path"] == "/environment/wall"]
    matrix = np.reshape(wall[-1]["matrix"], (4, 4)).T  # column-major, as three.js reads it
    np.testing.assert_allclose(matrix[:3, 2], [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(matrix[:3, 3], start + [0.0, 0.0, -0.01 - WALL_SIZE_M[2] / 2], atol=1e-12)


def test_a_replay_draws_a_sphere_and_its_proxy_and_refuses_a_run_without_a_mechanism(tmp_path):
    """The sphere where the scenario puts it; its god-object proxy animated, never inside the sphere (it is the
    measured handle outside, on the surface in contact), starting at the handle."""
    name, scenario = load_scenario("five-link-wall")
    sphere = Sphere(centre=[0.0, 0.0, -0.025], radius=0.02, stiffness=500.0)
    log = simulate_replay(name, dataclasses.replace(scenario, environment=sphere), tmp_path / "sphere.html",
                          duration=1.0)
    assert log.time[-1] == pytest.approx(1.0)
    messages = page_messages((tmp_path / "sphere.html").read_text())
    placed = [m for m in messages if m["type"] == "set_transform" and m["path"] == "/environment/sphere"]
    centre = np.reshape(placed[-1]["matrix"], (4, 4)).T[:3, 3]
    start = _handle_start("five-link-wall")
    np.testing.assert_allclose(centre, start + [0.0, 0.0, -0.025], atol=1e-12)
    animation = next(m for m in messages if m["type"] == "set_animation")
    proxy = next(a for a in animation["animations"] if a["path"] == "/environment/proxy")
    keys = next(t["keys"] for t in proxy["clip"]["tracks"] if t["name"] == ".position")
    assert len(keys) == int(1.0 * FRAMES_PER_SECOND) + 1
    # outside the sphere the proxy is the handle as the encoders place it (within a count of the true start)
    np.testing.assert_allclose(keys[0]["value"], log.signals["handle_measured"][0], atol=1e-12)
    np.testing.assert_allclose(keys[0]["value"], start, atol=2e-4)
    distances = np.array([np.linalg.norm(np.subtract(k["value"], centre)) for k in keys])
    assert distances.min() >= 0.02 - 1e-6
    # The hand pushes the handle into the sphere (the true handle's ball inside): there the proxy is on the surface.
    handle = next(a for a in animation["animations"] if a["path"] == "/environment/handle")
    inside = np.array([np.linalg.norm(np.subtract(k["value"], centre)) < 0.02 - 1e-3
                       for k in next(t["keys"] for t in handle["clip"]["tracks"] if t["name"] == ".position")])
    assert inside.any() and np.all(np.abs(distances[inside] - 0.02) < 1e-6)
    result = run_cli("simulate", "five-link-wall", "--backend", "stub", "--set", "test_bed=!Free {}",
                     "--duration", 0.1,
                     "--replay", tmp_path / "stub.html", "--out", tmp_path / "out")
    assert result.returncode != 0 and "replay needs the simulated device" in result.stderr
    assert not (tmp_path / "stub.html").exists()
    result = run_cli("simulate", "five-link-wall", "--meshcat", "--replay", tmp_path / "both.html")
    assert result.returncode != 0 and "--replay" in result.stderr



@pytest.mark.slow
@needs_chromium
def test_a_replay_plays_in_headless_chromium(tmp_path):
    """The page loads without a script error, three.js draws into its canvas and the animation's controls are
    there; a page that throws is seen to (the check can fail)."""
    name, scenario = load_scenario("five-link-wall")
    simulate_replay(name, scenario, tmp_path / "wall.html", duration=0.3)
    dom, log = load_page(tmp_path / "wall.html", tmp_path / "profile")
    assert page_errors(log) == []
    assert re.search(r'<canvas data-engine="three\.js', dom)  # the viewer started and made its WebGL canvas
    assert "Animations" in dom and ">play<" in dom  # the recorded animation loaded, with its play control
    broken = tmp_path / "broken.html"
    broken.write_text("<!DOCTYPE html><html><body><script>throw new Error('broken page');</script></body></html>")
    _, log = load_page(broken, tmp_path / "profile")
    assert any("broken page" in line for line in page_errors(log))
