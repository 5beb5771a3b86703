"""The import graph: no cycle anywhere, counting imports inside functions.

The layers contracts of `lint-imports` (pyproject.toml) keep each package above the ones it uses; they do
not see a cycle among the modules of one package. This walks the whole graph of the installed package.
"""

import grimp


def _cycles(graph) -> list[list[str]]:
    imports = {module: graph.find_modules_directly_imported_by(module) for module in graph.modules}
    state, found = {}, []

    def visit(module, path):
        state[module] = "open"
        path.append(module)
        for target in sorted(imports[module]):
            if state.get(target) == "open":
                found.append(path[path.index(target):] + [target])
            elif target not in state:
                visit(target, path)
        path.pop()
        state[module] = "done"

    for module in sorted(imports):
        if module not in state:
            visit(module, [])
    return found


def test_the_package_has_no_import_cycle():
    graph = grimp.build_graph("hapticsim", cache_dir=None)  # read afresh, write nothing
    assert len(graph.modules) > 50  # the whole package was read
    cycles = _cycles(graph)
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(cycle) for cycle in cycles)


def test_the_cycle_finder_finds_a_cycle():
    class Graph:
        modules = {"a", "b", "c"}

        @staticmethod
        def find_modules_directly_imported_by(module):
            return {"a": {"b"}, "b": {"c"}, "c": {"a"}}[module]

    assert _cycles(Graph()) == [["a", "b", "c", "a"]]
