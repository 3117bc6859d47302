"""The layout and import rules of docs/architecture.md §2, read from the source with ``ast``.

Every ``import`` and ``from ... import`` counts: at module level, inside functions and under
``if TYPE_CHECKING:``. The nodes of the import graph are ``twin``'s subpackages and its
top-level modules (``twin.pose``, ``twin.units``, ...); a failure names the file and line.
"""

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TOP_LEVEL_PACKAGES = ("twin", "egm_bridge", "rapid")
SUBPACKAGES = (
    "robot",
    "controller",
    "paint",
    "teach",
    "viewer",
    "rehearsal",
    "env",
    "compare",
    "part",
    "commands",
)
TEACH_NEVER_IMPORTS = ("twin.controller", "twin.paint", "twin.env", "twin.rehearsal")
# Modules named after their subcommand by design (twin/commands/robot.py is `twin robot`).
NAMED_LIKE_A_PACKAGE_BY_DESIGN = "commands"


@dataclass(frozen=True)
class Import:
    """One imported module: its dotted name and the file and line that import it."""

    module: str
    path: Path
    line: int

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(REPO).as_posix()}:{self.line}"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def _sources(package: str) -> tuple[Path, ...]:
    return tuple(sorted((REPO / package).rglob("*.py")))


@cache
def _known_modules() -> frozenset[str]:
    return frozenset(_module_name(p) for pkg in TOP_LEVEL_PACKAGES for p in _sources(pkg))


@cache
def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def imports_of(path: Path) -> Iterator[Import]:
    """Every module ``path`` imports (``from m import name`` counts ``m.name`` if a module)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield Import(alias.name, path, node.lineno)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                anchor = ".".join(parts[: len(parts) - node.level + 1])
                base = f"{anchor}.{base}" if base else anchor
            for alias in node.names:
                submodule = f"{base}.{alias.name}"
                module = submodule if submodule in _known_modules() else base
                yield Import(module, path, node.lineno)


def _is_within(module: str, package: str) -> bool:
    return module == package or module.startswith(f"{package}.")


def graph_node(module: str) -> str | None:
    """The node of ``module`` in twin's import graph (None outside twin)."""
    parts = module.split(".")
    if parts[0] != "twin":
        return None
    return "twin" if len(parts) == 1 else f"twin.{parts[1]}"


def import_edges() -> dict[tuple[str, str], list[Import]]:
    """(importing node, imported node) -> the imports that make the edge, in file order."""
    edges: dict[tuple[str, str], list[Import]] = {}
    for path in _sources("twin"):
        source = graph_node(_module_name(path))
        for imported in imports_of(path):
            target = graph_node(imported.module)
            if target is not None and target != source:
                edges.setdefault((source, target), []).append(imported)  # type: ignore[arg-type]
    return edges


def strongly_connected(nodes: set[str], edges: set[tuple[str, str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan), members sorted."""
    successors: dict[str, list[str]] = {n: [] for n in nodes}
    for a, b in sorted(edges):
        successors[a].append(b)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    components: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for succ in successors[node]:
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            members = []
            while True:
                member = stack.pop()
                members.append(member)
                if member == node:
                    break
            if len(members) > 1:
                components.append(sorted(members))

    for node in sorted(nodes):
        if node not in index:
            visit(node)
    return sorted(components)


def cycle_report(edges: dict[tuple[str, str], list[Import]]) -> list[str]:
    """One line per import cycle: its packages, and each edge in it with one file:line."""
    nodes = {n for edge in edges for n in edge}
    lines = []
    for members in strongly_connected(nodes, set(edges)):
        inside = [
            f"{a} -> {b} ({imports[0].where})"
            for (a, b), imports in sorted(edges.items())
            if a in members and b in members
        ]
        lines.append(f"import cycle among {', '.join(members)}: " + "; ".join(inside))
    return lines


@pytest.mark.parametrize("package", ["egm_bridge", "rapid"])
def test_the_link_and_language_packages_import_nothing_from_twin(package):
    offending = [
        f"{i.where}: imports {i.module} ({package} imports nothing from twin)"
        for path in _sources(package)
        for i in imports_of(path)
        if _is_within(i.module, "twin")
    ]
    assert not offending, "\n".join(offending)


def test_the_teaching_pipeline_never_imports_the_simulator():
    offending = [
        f"{i.where}: imports {i.module} (twin.teach never imports {banned})"
        for path in _sources("twin/teach")
        for i in imports_of(path)
        for banned in TEACH_NEVER_IMPORTS
        if _is_within(i.module, banned)
    ]
    assert not offending, "\n".join(offending)


def test_no_import_cycle():
    cycles = cycle_report(import_edges())
    assert not cycles, "\n".join(cycles)


def test_no_module_is_named_like_another_package():
    reserved = set(SUBPACKAGES) | set(TOP_LEVEL_PACKAGES)
    offending = []
    for sub in SUBPACKAGES:
        if sub == NAMED_LIKE_A_PACKAGE_BY_DESIGN:
            continue
        for path in _sources(f"twin/{sub}"):
            names = {path.stem} | {p.name for p in path.relative_to(REPO / "twin" / sub).parents}
            for name in sorted((names & reserved) - {sub}):
                offending.append(
                    f"{path.relative_to(REPO).as_posix()}: named like the package {name}"
                )
    assert not offending, "\n".join(offending)


def _init_files() -> list[Path]:
    return sorted(p for p in _sources("twin") if p.name == "__init__.py" and p.parent != REPO)


def _literal_all(tree: ast.Module) -> list[str] | None:
    """The names of a module-level ``__all__ = [...]`` of string literals (None if absent)."""
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            names = ast.literal_eval(value)
            assert isinstance(names, list | tuple) and all(isinstance(n, str) for n in names)
            return list(names)
    return None


def _lazy_exports(tree: ast.Module) -> dict[str, tuple[str, ...]] | None:
    """The ``modules`` mapping of a ``__getattr__ = lazy_exports(__name__, {...}, globals())``."""
    for node in tree.body:
        call = node.value if isinstance(node, ast.Assign) else None
        if (
            isinstance(call, ast.Call)
            and isinstance(call.func, ast.Name)
            and call.func.id == "lazy_exports"
        ):
            return ast.literal_eval(call.args[1])
    return None


def _top_level_names(tree: ast.Module) -> set[str]:
    """Names a module binds at its top level (definitions, assignments, imports)."""
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Import | ast.ImportFrom):
            names |= {(a.asname or a.name).split(".")[0] for a in node.names}
    return names


def _module_file(package_dir: Path, module: str) -> Path:
    """The source of submodule ``module`` of the package in ``package_dir``."""
    folder = package_dir / module
    return folder / "__init__.py" if folder.is_dir() else package_dir / f"{module}.py"


@pytest.mark.parametrize("init", _init_files(), ids=lambda p: _module_name(p))
def test_every_subpackage_defines_a_literal_all(init):
    names = _literal_all(_tree(init))
    assert names is not None, f"{init.relative_to(REPO)}: no literal __all__"
    lazy = _lazy_exports(_tree(init))
    if lazy is None:
        return
    exported = sorted(name for module_names in lazy.values() for name in module_names)
    assert sorted(names) == exported, (
        f"{init.relative_to(REPO)}: __all__ and the lazy exports differ: only in __all__ "
        f"{sorted(set(names) - set(exported))}, only exported {sorted(set(exported) - set(names))}"
    )
    missing = [
        f"{_module_name(init)}.{module}.{name}"
        for module, module_names in sorted(lazy.items())
        for name in module_names
        if name not in _top_level_names(_tree(_module_file(init.parent, module)))
    ]
    assert not missing, f"{init.relative_to(REPO)}: lazy exports that do not resolve: {missing}"
