"""What every subcommand shares: reading vector flags and printing (and saving) its JSON result."""

import json

import numpy as np

from hapticsim.diagrams.common.files import write_json


def vector_flag(text: str, count: int, name: str) -> np.ndarray:
    """`count` comma-separated finite numbers from a flag's text; ValueError naming the flag otherwise."""
    parts = text.split(",")
    try:
        values = np.array([float(x) for x in parts])
    except ValueError:
        raise ValueError(f"{name} must be {count} comma-separated numbers (got {text!r})") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise ValueError(f"{name} must be {count} comma-separated finite numbers (got {text!r})")
    return values


def emit(result: dict, json_path) -> int:
    """Prints a command's result as JSON and, if asked, writes it (atomically) to json_path."""
    if json_path:
        write_json(json_path, result)
    print(json.dumps(result, indent=2))
    return 0
