"""Reading the PNG files the project writes, as a reader of the report sees them."""

import numpy as np


def ink_on_border(path, width: int = 3) -> bool:
    """Whether anything but white lies within `width` pixels of the image's edge.

    Ink there is a label, title or legend cut off by the edge of the canvas (a saved figure keeps a
    blank margin round everything it draws).
    """
    from hapticsim.diagrams.common.figures import pyplot

    rgb = pyplot().imread(path)[..., :3]
    border = np.concatenate([rgb[:width].reshape(-1, 3), rgb[-width:].reshape(-1, 3),
                             rgb[:, :width].reshape(-1, 3), rgb[:, -width:].reshape(-1, 3)])
    return bool((border < 0.99).any())
