"""Figures: matplotlib without a display, and PNG files written atomically."""

from pathlib import Path

from hapticsim.diagrams.common.files import write_atomically

PAD_INCHES = 0.1  # blank margin around the drawn content of a saved figure


def pyplot():
    """matplotlib.pyplot on the Agg backend (no screen needed; the CLI and tests run headless)."""
    # Imported here, not at the top: the backend must be chosen before pyplot is first imported, and
    # matplotlib costs a third of a second to load for commands that draw nothing.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path, dpi: int = 100) -> Path:
    """Writes fig to path as PNG, atomically, and closes it.

    The image is cropped to what is drawn, with a small margin: a label, title or legend that overruns
    the figure's nominal size is kept rather than cut off at its edge.
    """
    # bbox_inches="tight" here rather than a layout call in each plotting function alone: it protects
    # every figure, including one whose function has no tight_layout() of its own.
    def write(tmp):
        fig.savefig(tmp, format="png", dpi=dpi, bbox_inches="tight", pad_inches=PAD_INCHES)

    try:
        return write_atomically(path, write)
    finally:
        pyplot().close(fig)
