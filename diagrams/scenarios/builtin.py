"""The built-in scenarios' file (builtin_scenarios.yaml) read as text: their names, descriptions and blocks.

Nothing here loads pydrake or the models, so that the command line lists the built-in scenarios and refuses
a name that is none of them, and no file either, at once; scenario.py loads them typed.
"""

import functools
import re
import textwrap
from importlib import resources
from pathlib import Path

import yaml


def builtin_scenarios_text() -> str:
    return resources.files(__package__).joinpath("builtin_scenarios.yaml").read_text()


def builtin_scenario_names() -> list[str]:
    return list(_names_in(builtin_scenarios_text()))


@functools.lru_cache(maxsize=4)
def _names_in(text: str) -> tuple[str, ...]:
    # compose() reads the structure without constructing the tagged values. Cached by the text (a studies'
    # run checks a scenario's name dozens of times; the file does not change while the process runs).
    return tuple(key.value for key, _ in yaml.compose(text).value)


def _builtin_blocks() -> dict[str, list[str]]:
    """Each built-in scenario's lines in builtin_scenarios.yaml, its own `NAME:` line left out."""
    blocks, name = {}, None
    for line in builtin_scenarios_text().splitlines():
        key = re.fullmatch(r"([A-Za-z][\w-]*):\s*", line)
        if key:
            name = key.group(1)
            blocks[name] = []
        elif name is not None:
            blocks[name].append(line)
    return blocks


def builtin_scenario_yaml(name: str) -> str:
    """The built-in scenario `name` as a scenario file of its own (its comments kept), to copy and edit."""
    blocks = _builtin_blocks()
    if name not in blocks:
        raise ValueError(f"unknown scenario {name!r}: the built-in ones are {', '.join(blocks)}")
    text = textwrap.dedent("\n".join(blocks[name])).strip("\n")
    return f"# The built-in scenario {name}: save it as FILE.yaml, edit it, and run it with `hapticsim simulate FILE.yaml`.\n{text}\n"


def builtin_scenario_descriptions() -> dict[str, str]:
    """{name: the first sentence of its comment in builtin_scenarios.yaml}, in the file's order."""
    descriptions = {}
    for name, lines in _builtin_blocks().items():
        comment = []
        for line in lines:
            if not line.strip().startswith("#"):
                break
            comment.append(line.strip().lstrip("#").strip())
            if comment[-1].endswith("."):
                break
        text = " ".join(comment)
        end = re.search(r"\.(?=\s+[A-Z]|$)", text)  # not the "." of "Fig. 9" or "eq. (10)"
        descriptions[name] = text[:end.start()] if end else text.rstrip(".")
    return descriptions


def check_scenario_argument(name_or_path: str) -> bool:
    """True for a built-in scenario's name, False for a .yaml file's path; ValueError for anything else."""
    names = builtin_scenario_names()
    if name_or_path in names:
        return True
    if Path(name_or_path).suffix not in (".yaml", ".yml"):
        raise ValueError(
            f"unknown scenario {name_or_path!r}: give a built-in name ({', '.join(names)}) or a .yaml file"
        )
    return False
