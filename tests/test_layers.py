"""The package's layers: imports run one way (DESIGN.md sec. 3), no cycle between its folders,
and no import hidden inside a function.

A unit is a folder of ``simulator/`` or a module at its top; every ``import simulator...`` of a
unit's files, at any depth of the file, is an edge to the unit it names. The test fails on an
edge that points up the layers or sideways into a cycle, and names the file and line.
"""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "simulator"

#: bottom to top; a unit may import units of its own layer or below, never above
LAYERS = (
    {"config", "rheology", "io", "laps", "frozen", "__init__"},
    {"lbm", "dem", "runner", "interrupt", "outdir", "threads"},
    {"units"},
    {"coupling"},
    {"diagnostics"},
    {"scenes"},
    {"cases", "studies", "analysis", "bench"},
    {"cli", "__main__"},
)
RANK = {unit: k for k, layer in enumerate(LAYERS) for unit in layer}


def unit_of(parts: list[str]) -> str:
    """The unit of a module given as its parts below ``simulator`` (a name that is no module of
    the package, such as ``__version__``, belongs to the package's ``__init__``)."""
    if not parts or not ((PACKAGE / parts[0]).is_dir() or (PACKAGE / f"{parts[0]}.py").is_file()):
        return "__init__"
    return parts[0]


def module_parts(path: Path) -> list[str]:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = list(rel.parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def imports(path: Path):
    """(line, imported module parts below simulator, inside a function) of every import."""
    tree = ast.parse(path.read_text())
    here = module_parts(path)
    package = here if path.name == "__init__.py" else here[:-1]

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.split(".")[0] == "simulator":
                        yield child.lineno, alias.name.split(".")[1:], in_function
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package[: len(package) - (child.level - 1)]
                    target = base + (child.module.split(".") if child.module else [])
                elif child.module and child.module.split(".")[0] == "simulator":
                    target = child.module.split(".")[1:]
                else:
                    continue
                if not target:  # from simulator import io, rheology: each name is a module
                    for alias in child.names:
                        yield child.lineno, [alias.name], in_function
                else:
                    yield child.lineno, target, in_function
            yield from visit(child, nested)

    yield from visit(tree, False)


FILES = sorted(PACKAGE.rglob("*.py"))


def edges():
    for path in FILES:
        src = unit_of(module_parts(path))
        for line, target, in_function in imports(path):
            yield path, line, src, unit_of(target), in_function


def test_every_unit_has_a_layer():
    units = {unit_of(module_parts(p)) for p in FILES}
    assert units <= set(RANK), f"units without a layer: {sorted(units - set(RANK))}"


def test_imports_never_point_up_the_layers():
    bad = [f"{p.relative_to(PACKAGE.parent)}:{line}: {src} imports {dst}"
           for p, line, src, dst, _ in edges() if RANK[dst] > RANK[src]]
    assert not bad, "\n".join(bad)


def test_no_cycle_between_the_folders():
    graph: dict[str, set[str]] = {}
    for _, _, src, dst, _ in edges():
        if src != dst:
            graph.setdefault(src, set()).add(dst)

    def reaches(a, b, seen=()):
        return any(n == b or (n not in seen and reaches(n, b, (*seen, n))) for n in graph.get(a, ()))

    cycles = sorted(f"{a} <-> {b}" for a in graph for b in graph[a] if reaches(b, a))
    assert not cycles, cycles


def test_no_import_is_hidden_inside_a_function():
    hidden = [f"{p.relative_to(PACKAGE.parent)}:{line}" for p, line, *_, in_function in edges()
              if in_function]
    assert not hidden, hidden


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_is_longer_than_450_lines(path):
    assert len(path.read_text().splitlines()) <= 450


def test_a_package_binds_no_function_under_a_submodules_name():
    """``from .estimate import check`` in a package's __init__ is fine; binding a function named
    like a submodule (``plan``) would hide the submodule from ``from package import plan``."""
    import importlib
    import types
    bad = []
    for init in PACKAGE.rglob("__init__.py"):
        package = ".".join(["simulator", *module_parts(init)])
        module = importlib.import_module(package)
        for sub in init.parent.glob("*.py"):
            name = sub.stem
            if name != "__init__" and hasattr(module, name) and \
                    not isinstance(getattr(module, name), types.ModuleType):
                bad.append(f"{package}.{name}")
    assert not bad, bad
