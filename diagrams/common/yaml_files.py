"""Reading the YAML files a user writes (scenarios, parameters) so that every mistake is one line naming
the file, the key and its line.

Drake's `yaml_load_typed` does the loading; its own errors name neither the line nor, for a wrong type,
the key ("could not convert string to float"). So the text is first parsed into PyYAML's node tree (which
knows lines), the tree is checked against the dataclass schema (unknown keys, a word where a number
belongs, a number where a list belongs), and only a file that passes is handed to the typed loader.
"""

import dataclasses
import math
import types
import typing
from pathlib import Path

import yaml

from hapticsim.diagrams.common.errors import InputFileError


def read_yaml_mapping(path, what: str) -> tuple[str, yaml.MappingNode]:
    """(text, node tree) of a YAML file whose top level is a mapping; `what` names the kind of file.

    InputFileError for a file that cannot be read, is empty, is not YAML (with the line and column of
    the problem) or does not hold a mapping.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputFileError(f"cannot read {what} {path}: {error.strerror}") from None
    except UnicodeDecodeError:
        raise InputFileError(f"{path} is not a text file; a {what} is YAML") from None
    try:
        node = yaml.compose(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise InputFileError(f"{path}{where}: not valid YAML ({problem})") from None
    if node is None:
        raise InputFileError(f"{path} is empty; a {what} holds `key: value` lines")
    if not isinstance(node, yaml.MappingNode):
        raise InputFileError(f"{path} line {node.start_mark.line + 1}: a {what} holds `key: value` lines, "
                             "not a single value or a list")
    return text, node


def schema_field_names(schema) -> set[str]:
    return {f.name for f in dataclasses.fields(schema)}


def check_against_schema(node: yaml.MappingNode, schema, path, prefix: str = "", *, lines: bool = True) -> None:
    """Refuses, naming key and line, a key the dataclass `schema` lacks or a value of the wrong kind.

    path names the source in the message (a file, or `--set KEY` with lines False: no line numbers).

    The kinds checked: a number (float or int field), a list (and a list of numbers for list[float]),
    a boolean, a string, a nested dataclass, and a tagged union (the tag names one of its classes).
    Ranges and physics are the schema's own validate(); this only makes the typed loader's job safe.
    """
    hints = typing.get_type_hints(schema)
    names = schema_field_names(schema)
    for key_node, value_node in node.value:
        key = key_node.value
        where = f"{path} line {key_node.start_mark.line + 1}" if lines else str(path)
        if key not in names:
            raise InputFileError(f"{where}: unknown key {prefix}{key} (known: {', '.join(sorted(names))})")
        _check_value(value_node, hints[key], path, f"{prefix}{key}", where, lines)


def _check_value(node, annotation, path, key: str, where: str, lines: bool = True) -> None:
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        classes = {cls.__name__: cls for cls in typing.get_args(annotation) if dataclasses.is_dataclass(cls)}
        # Untagged, the typed loader takes the union's first class, as it does for a file.
        tag = node.tag[1:] if node.tag.startswith("!") else next(iter(classes), None)
        if tag is None or tag not in classes:
            choices = ", ".join(f"!{name}" for name in classes)
            raise InputFileError(f"{where}: {key} needs a tag, one of {choices} (got {_shown(node)})")
        if isinstance(node, yaml.MappingNode):
            check_against_schema(node, classes[tag], path, prefix=f"{key}.", lines=lines)
        return
    if dataclasses.is_dataclass(annotation):
        if not isinstance(node, yaml.MappingNode):
            raise InputFileError(f"{where}: {key} holds `key: value` entries (got {_shown(node)})")
        check_against_schema(node, annotation, path, prefix=f"{key}.", lines=lines)
        return
    if origin is list:
        if not isinstance(node, yaml.SequenceNode):
            raise InputFileError(f"{where}: {key} must be a list, e.g. [1.0, 2.0] (got {_shown(node)})")
        (item,) = typing.get_args(annotation) or (object,)
        for element in node.value:
            _check_value(element, item, path, f"{key} entry", where, lines)
        return
    if annotation is bool:
        if not (isinstance(node, yaml.ScalarNode) and node.tag.endswith(":bool")):
            raise InputFileError(f"{where}: {key} must be true or false (got {_shown(node)})")
    elif annotation in (float, int):
        if not (isinstance(node, yaml.ScalarNode) and _is_number(node.value, annotation)):
            kind = "a whole number" if annotation is int else "a number"
            raise InputFileError(f"{where}: {key} must be {kind} (got {_shown(node)})")
    elif annotation is str:
        if not isinstance(node, yaml.ScalarNode):
            raise InputFileError(f"{where}: {key} must be a string (got {_shown(node)})")


def _is_number(text: str, kind) -> bool:
    special = {".inf", "+.inf", "-.inf", ".nan", ".Inf", "-.Inf", ".NaN", ".INF", "-.INF", ".NAN"}
    if kind is float and text in special:
        return True  # YAML's infinities; the schema's validate() refuses them where they make no sense
    try:
        value = float(text)
    except ValueError:
        return False
    return kind is float or (math.isfinite(value) and value == int(value) and "." not in text)


def _shown(node) -> str:
    if isinstance(node, yaml.ScalarNode):
        return repr(node.value) if node.value != "" else "nothing"
    return "a list" if isinstance(node, yaml.SequenceNode) else "a mapping"
