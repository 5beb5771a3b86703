"""Small modules with one concept each, and functions that fit on a screen (STYLE.md item 12)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("systems", "hardware", "diagrams")
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80
# A table of subcommands and their flags: long, but one flat list that reads top to bottom.
LONG_FUNCTIONS_ALLOWED = {("diagrams/app/cli.py", "build_parser")}


def _modules():
    return sorted(path for package in PACKAGES for path in (ROOT / package).rglob("*.py"))


def _functions(tree):
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node


def test_there_are_modules_to_check():
    # An empty list would pass the tests below without checking anything.
    assert len(_modules()) > 50


def test_no_module_is_over_the_limit():
    too_long = [
        f"{path.relative_to(ROOT)}: {lines} lines"
        for path in _modules()
        if (lines := len(path.read_text().splitlines())) > MAX_MODULE_LINES
    ]
    assert not too_long, f"modules over {MAX_MODULE_LINES} lines (split by concept):\n" + "\n".join(too_long)


def test_no_function_is_over_the_limit():
    too_long = []
    for path in _modules():
        relative = path.relative_to(ROOT).as_posix()
        for function in _functions(ast.parse(path.read_text(), filename=relative)):
            lines = function.end_lineno - function.lineno + 1
            if lines > MAX_FUNCTION_LINES and (relative, function.name) not in LONG_FUNCTIONS_ALLOWED:
                too_long.append(f"{relative}:{function.lineno} {function.name}: {lines} lines")
    assert not too_long, f"functions over {MAX_FUNCTION_LINES} lines:\n" + "\n".join(too_long)
