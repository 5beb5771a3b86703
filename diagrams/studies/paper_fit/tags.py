"""The `[fit] FIGURES [bounds LOW, HIGH]` tags of a paper-fit parameter file or built-in scenario, read back
from their comments.

The bounds a fit searches in are the ones its file states beside each value, so that they are written once.
A value whose tag says `derived from KEY` follows from a fitted one and is not searched. In a parameter file
every key must carry a tag; in a scenario only the lines tagged `[fit]` are fitted values, named by their
dotted path (`backend.friction.coulomb`), the others are the scenario's own settings.
"""

import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.scenarios.scenario import builtin_scenarios_text, load_scenario

_TAG = re.compile(r"^(?P<key>\w+):[^#]*#.*\[fit\]\s*(?P<figures>[^\[]*?)\s*"
                  r"\[bounds (?P<low>[^,\]]+), (?P<high>[^\]]+)\]")


@dataclass(frozen=True)
class FittedValue:
    key: str
    value: float  # a list for a per-joint value (the bounds hold for each entry)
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


_LINE = re.compile(r"^(?P<indent> *)(?P<key>\w+):")


def scenario_block(text: str, name: str) -> list[str]:
    """The lines of the built-in scenario `name` (its top-level key to the next one)."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.startswith(f"{name}:")), None)
    if start is None:
        raise ValueError(f"no built-in scenario {name!r}")
    end = next((i for i in range(start + 1, len(lines)) if re.match(r"^[\w-]+:", lines[i])), len(lines))
    return lines[start + 1:end]


def _attribute(obj, dotted: str):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def scenario_fitted_values(name: str) -> dict[str, FittedValue]:
    """The `[fit]`-tagged fields of the built-in scenario `name` by dotted path, valued as the scenario loads
    them; ValueError for a `[fit]` line without bounds or a scenario without any."""
    _, scenario = load_scenario(name)
    path, out = [], {}  # path: (indent, key) of the mappings above the current line
    for line in scenario_block(builtin_scenarios_text(), name):
        match = _LINE.match(line)
        if match is None:
            continue
        indent = len(match["indent"])
        while path and path[-1][0] >= indent:
            path.pop()
        path.append((indent, match["key"]))
        if "[fit]" not in line.partition("#")[2]:
            continue
        dotted = ".".join(key for _, key in path)
        tag = _TAG.match(line.lstrip())
        if tag is None:
            raise ValueError(f"{name}: {dotted} is tagged [fit] without `[bounds LOW, HIGH]`")
        value = _attribute(scenario, dotted)
        out[dotted] = FittedValue(dotted, list(value) if isinstance(value, list) else value,
                                  tag["figures"].rstrip(", "), float(tag["low"]), float(tag["high"]),
                                  "derived from" in tag["figures"])
    if not out:
        raise ValueError(f"{name}: no value is tagged [fit]")
    return out
