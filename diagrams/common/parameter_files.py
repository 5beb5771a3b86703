"""Loading a device's parameters: packaged defaults, overridden by a user's YAML file, then validated.

Every device keeps its numbers in a YAML file beside its parameters module and a dataclass with no
numbers of its own (and a validate(source) method); this is the one loader they share.
"""

from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from hapticsim.diagrams.common.errors import InputFileError


def load_parameters(schema, defaults_text: str, path: str | Path | None = None):
    """schema loaded from defaults_text (every field required), overridden by the file at path, validated.

    A missing file, malformed YAML or an unknown key is an InputFileError naming the file.
    """
    defaults = yaml_load_typed(schema=schema, data=defaults_text, allow_schema_with_no_yaml=False)
    if path is None:
        return defaults.validate("default parameters")
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputFileError(f"cannot read parameter file {path}: {error.strerror}") from None
    try:
        params = yaml_load_typed(schema=schema, data=text, defaults=defaults)
    except Exception as error:  # The yaml loader raises several types; all mean a malformed file.
        raise InputFileError(f"{path}: {first_line(error)}") from None
    return params.validate(str(path))


def first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__
