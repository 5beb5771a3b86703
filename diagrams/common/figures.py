"""Figures: matplotlib without a display, and PNG files written atomically."""

from pathlib import Path

from hapticsim.diagrams.common.files import write_atomically


def pyplot():
    """matplotlib.pyplot on the Agg backend (no screen needed; the CLI and tests run headless)."""
    # Imported here, not at the top: the backend must be chosen before pyplot is first imported, and
    # matplotlib costs a third of a second to load for commands that draw nothing.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path, dpi: int = 100) -> Path:
    """Writes fig to path as PNG, atomically, and closes it."""
    try:
        return write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi))
    finally:
        pyplot().close(fig)
