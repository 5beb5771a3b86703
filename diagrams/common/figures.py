"""Figures: matplotlib without a display, and PNG files written atomically."""

from pathlib import Path


def pyplot():
    """matplotlib.pyplot on the Agg backend (no screen needed; the CLI and tests run headless)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path, dpi: int = 100) -> Path:
    """Writes fig to path as PNG, atomically, and closes it."""
    from hapticsim.diagrams.common.files import write_atomically

    try:
        return write_atomically(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi))
    finally:
        pyplot().close(fig)
