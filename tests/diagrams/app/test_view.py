"""`hapticsim view five-link` serves the mechanism in Meshcat and returns when asked."""

from pydrake.geometry import Meshcat

from hapticsim.diagrams.devices.five_link.viewer import view_five_link


def test_view_shows_every_link_and_cleans_up_its_sliders(five_link_params, capsys):
    meshcat = Meshcat()
    view_five_link(five_link_params, duration=0.3, meshcat=meshcat)
    printed = capsys.readouterr()
    # The URL is a message: on stderr, so stdout carries results alone.
    assert meshcat.web_url() in printed.err and printed.out == ""
    for link in "ABCDE":
        assert meshcat.HasPath(f"/drake/visualizer/five_link/link_{link}")
    try:
        meshcat.GetSliderValue("theta1")
        slider_left_behind = True
    except RuntimeError:
        slider_left_behind = False
    assert not slider_left_behind
