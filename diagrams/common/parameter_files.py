"""Loading a device's parameters: packaged defaults, overridden by a user's YAML file, then validated.

Every device keeps its numbers in a YAML file beside its parameters module and a dataclass with no
numbers of its own (and a validate(source) method); this is the one loader they share.

Built-in parameter sets. A device may ship named sets beside its defaults (a YAML file in its package
that overrides some of the defaults, as a user's file does: `paper-fit`, docs/paper_fit.md). Wherever a
parameter file is taken (`--params`, a scenario's `parameters:`), such a name is taken as well and resolved
here, by resolve_parameter_path; a file of the same name in the working directory is given as
`./paper-fit`.
"""

import copy
import functools
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from hapticsim.diagrams.common.errors import InputFileError
from hapticsim.diagrams.common.files import write_atomically
from hapticsim.diagrams.common.parameter_schemas import every_parameter_schema
from hapticsim.diagrams.common.yaml_files import check_against_schema, read_yaml_mapping, schema_field_names


def packaged_files(package: str, resources_by_name: Mapping[str, str]) -> dict[str, Path]:
    """name -> the path of each file resources_by_name names in package (a device's built-in sets)."""
    return {name: Path(str(resources.files(package).joinpath(resource)))
            for name, resource in resources_by_name.items()}


def write_partial_parameter_file(path: str | Path, values: Mapping[str, float], comment: str = "") -> Path:
    """A partial parameter file at path (atomically): `KEY: VALUE` per entry of values, each value a float
    written exactly (repr), under a `# comment` line if given; it loads over the defaults as a user's would."""
    text = (f"# {comment}\n" if comment else "") + "".join(f"{key}: {float(value)!r}\n" for key, value in values.items())
    return write_atomically(Path(path), lambda tmp: Path(tmp).write_text(text))


def resolve_parameter_path(path: str | Path, named: Mapping[str, Path] | None = None) -> Path:
    """The file of a built-in parameter set if path is one of the names in named, else path as a Path."""
    if isinstance(path, str) and named:
        if path in named:
            return Path(named[path])
        if not Path(path).exists() and Path(path).name == path and not Path(path).suffix:
            raise InputFileError(f"no parameter file or built-in parameter set named {path!r} "
                                 f"(built-in sets: {', '.join(named)})")
    return Path(path)


def load_parameters(schema, defaults_text: str, path: str | Path | None = None,
                    named: Mapping[str, Path] | None = None):
    """schema loaded from defaults_text (every field required), overridden by the file at path, validated.

    path may also be the name of one of the device's built-in sets: named maps each name to its file.
    A missing, empty or malformed file, an unknown key, a value of the wrong kind, or another device's
    parameter file is an InputFileError naming the file (and the key and its line).
    """
    if path is None or path == "":
        return copy.deepcopy(_loaded(schema, defaults_text, None)).validate("default parameters")
    path = resolve_parameter_path(path, named)
    text, node = read_yaml_mapping(path, "parameter file")
    _refuse_another_devices_file(node, schema, path)
    check_against_schema(node, schema, path)
    try:
        params = _loaded(schema, defaults_text, text)
    except Exception as error:  # The yaml loader raises several types; all mean a malformed file.
        raise InputFileError(f"{path}: {first_line(error)}") from None
    return copy.deepcopy(params).validate(str(path))


@functools.lru_cache(maxsize=32)
def _loaded(schema, defaults_text: str, text: str | None):
    """schema loaded from defaults_text, overridden by text if given: cached by the texts (a study loads the same
    parameters hundreds of times; a file's text is read again each time, so an edited file is loaded anew).
    Callers take copies: they may change what they are given."""
    if text is None:
        return yaml_load_typed(schema=schema, data=defaults_text, allow_schema_with_no_yaml=False)
    return yaml_load_typed(schema=schema, data=text, defaults=copy.deepcopy(_loaded(schema, defaults_text, None)))


def _refuse_another_devices_file(node, schema, path: Path) -> None:
    keys = {key.value for key, _ in node.value}
    if keys <= schema_field_names(schema):
        return
    schemas = every_parameter_schema()
    this = next((name for name, s in schemas.items() if s is schema), "this device")
    for device, other in schemas.items():
        if other is not schema and keys <= schema_field_names(other):
            raise InputFileError(f"{path} is a {device} parameter file, not a {this} one "
                                 f"(`hapticsim params {this}` prints the {this} device's file)")


def first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__
