"""The `[fit] FIGURES [bounds LOW, HIGH]` tags of a paper-fit parameter file, read back from its comments.

The bounds a fit searches in are the ones its file states beside each value, so that they are written once.
A value whose tag says `derived from KEY` follows from a fitted one and is not searched.
"""

import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from hapticsim.diagrams.common.errors import InputFileError

_TAG = re.compile(r"^(?P<key>\w+):[^#]*#.*\[fit\]\s*(?P<figures>[^\[]*?)\s*"
                  r"\[bounds (?P<low>[^,\]]+), (?P<high>[^\]]+)\]")


@dataclass(frozen=True)
class FittedValue:
    key: str
    value: float
    figures: str  # the figure(s) it serves, as the tag names them
    low: float  # its physical bounds
    high: float
    derived: bool  # follows from another fitted value ("derived from KEY")


def fitted_values(path: str | Path) -> dict[str, FittedValue]:
    """Every key of the paper-fit file at path with its tag; InputFileError for a key without one."""
    path = Path(path)
    text = path.read_text()
    values = yaml.safe_load(text) or {}
    out = {}
    for line in text.splitlines():
        if not re.match(r"^\w+:", line):
            continue
        match = _TAG.match(line)
        if match is None:
            raise InputFileError(f"{path}: {line.split(':')[0]} has no `[fit] FIGURES [bounds LOW, HIGH]` tag")
        key = match["key"]
        out[key] = FittedValue(key, values[key], match["figures"].rstrip(", "), float(match["low"]),
                               float(match["high"]), "derived from" in match["figures"])
    return out
