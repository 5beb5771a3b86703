"""`hapticsim --version` prints the installed distribution's version."""

from importlib.metadata import version

import pytest

from hapticsim.diagrams.app.cli import main


def test_version_flag(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"hapticsim {version('hapticsim')}\n"
