"""The package's shape: an acyclic import graph, and arms named only by the arms package."""

import ast
import pathlib

import pytest

import safeadmit_drake

PACKAGE = pathlib.Path(safeadmit_drake.__file__).parent


def _module_name(path):
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path):
    """The ``safeadmit_drake`` modules ``path`` imports, at the top or inside functions."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("safeadmit_drake"):
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith("safeadmit_drake"))
    return found


def _graph():
    modules = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
    modules.pop("safeadmit_drake.models", None)  # package data
    return {name: {other for other in _imports(path) if other in modules and other != name}
            for name, path in modules.items()}


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    state = {}

    def visit(node, trail):
        state[node] = "open"
        for other in sorted(graph[node]):
            if state.get(other) == "open":
                raise AssertionError(" -> ".join([*trail, node, other]))
            if other not in state:
                visit(other, [*trail, node])
        state[node] = "done"

    for name in sorted(graph):
        if name not in state:
            visit(name, [])
    assert len(graph) > 30


def test_only_the_arms_package_and_the_schema_name_the_kinds_of_arm():
    kinds = ("SingleLinkArm", "UrdfArm", "two-link", "single-link")
    allowed = {"safeadmit_drake.scenarios"}
    for path in PACKAGE.rglob("*.py"):
        name = _module_name(path)
        if name.startswith("safeadmit_drake.arms") or name in allowed:
            continue
        code = ast.unparse(ast.parse(path.read_text()))  # without comments
        tree = ast.parse(code)
        names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
        names |= {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
        constants = [node.value for node in ast.walk(tree) if isinstance(node, ast.Constant)]
        strings = {value for value in constants if isinstance(value, str)}
        assert not names & set(kinds), (name, names & set(kinds))
        assert not {s for s in strings if s in kinds}, name


def test_every_package_folder_is_installed():
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())
    listed = set(project["tool"]["setuptools"]["packages"])
    folders = {_module_name(path) for path in PACKAGE.rglob("__init__.py")}
    assert folders <= listed, sorted(folders - listed)
