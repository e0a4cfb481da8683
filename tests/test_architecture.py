"""The folders are the architecture: imports run from the edges down, never back up.

The parts, lowest first: the base (``errors``, ``version``), ``config`` (what a run is asked to
be), ``fire`` (cells, front, flames, heat), ``shell`` (the lattice and its physics; it embeds
the fire's cell grid), ``run`` (model, state, step, metrics, cases, the recorder protocol),
``recording`` (Rerun), ``sweep_runner`` and ``bench`` (side by side, neither importing the
other), then ``cli``; the package's ``__init__`` is the public API on top. Read from the
source with ``ast``, so the rule holds for every import, also those inside functions.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "burnsim"

#: Each part and its height; a module may import from its own part and from lower heights.
HEIGHT = {"errors": 0, "version": 0, "config": 1, "fire": 2, "shell": 3, "run": 4,
          "recording": 5, "sweep_runner": 6, "bench": 6, "cli": 7, "": 8}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def part(module: str) -> str:
    """``burnsim.fire.spread`` -> ``fire``; the package itself -> ``''``."""
    names = module.split(".")
    return names[1] if len(names) > 1 else ""


def imported(module: str, path: Path, known: set[str]) -> set[str]:
    """The burnsim modules that ``module`` imports (a name imported from a package counts as
    its submodule where one exists)."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in known else base)
    return {name for name in found if name == "burnsim" or name.startswith("burnsim.")}


def graph() -> dict[str, set[str]]:
    found = modules()
    known = set(found)
    return {name: imported(name, path, known) - {name} for name, path in found.items()}


def test_every_module_is_in_a_known_part():
    unknown = sorted(name for name in modules() if part(name) not in HEIGHT)
    assert unknown == []


def test_imports_run_from_the_edges_down():
    upward = []
    for module, targets in graph().items():
        for target in targets:
            own, other = part(module), part(target)
            if own == other:
                continue
            if HEIGHT[other] >= HEIGHT[own]:
                upward.append(f"{module} -> {target}")
    assert sorted(upward) == []


def test_no_import_cycle():
    edges = graph()
    # A package's __init__ importing its own submodules is how it re-exports them, not a cycle.
    for module, targets in edges.items():
        if modules()[module].name == "__init__.py":
            edges[module] = {t for t in targets if not t.startswith(module + ".")}
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for target in sorted(edges.get(node, ())):
            if state.get(target) == 1:
                cycles.append(" -> ".join(trail[trail.index(target):] + [target]))
            elif target not in state:
                visit(target, trail + [target])
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [node])
    assert cycles == []


#: Lines a module may hold: one a reader can take in whole.
MODULE_LINES = 400
#: The modules allowed more, each with its budget and why.
LONGER_MODULES = {
    "burnsim.config.schema": (560, "the config's one reference: every field's unit, range and "
                                   "meaning, which splitting would scatter"),
}
#: Lines a function may hold, from its ``def`` to its last line.
FUNCTION_LINES = 80


@pytest.mark.parametrize("module", sorted(modules()))
def test_modules_keep_to_their_size_budget(module):
    budget, _ = LONGER_MODULES.get(module, (MODULE_LINES, ""))
    lines = len(modules()[module].read_text().splitlines())
    assert lines <= budget, f"{module}: {lines} lines, over its budget of {budget}"


def test_only_named_modules_run_past_the_budget_and_each_still_needs_it():
    for module, (_, why) in LONGER_MODULES.items():
        assert why
        assert module in modules(), f"{module} is gone: drop its budget"
        assert len(modules()[module].read_text().splitlines()) > MODULE_LINES, (
            f"{module} fits the common budget now: drop its exception")


def test_functions_keep_to_their_size_budget():
    long = []
    for module, path in modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > FUNCTION_LINES:
                    long.append(f"{module}.{node.name}: {lines} lines")
    assert long == []


def test_the_shell_and_the_fire_take_plain_values():
    """The fire and the shell are functions of arrays and plain constants: they import
    neither the config's pydantic models nor pydantic itself (the run reads the config)."""
    leaks = []
    for module, path in modules().items():
        if part(module) not in ("fire", "shell"):
            continue
        names = {alias.name if isinstance(node, ast.Import) else node.module or ""
                 for node in ast.walk(ast.parse(path.read_text()))
                 if isinstance(node, (ast.Import, ast.ImportFrom))
                 for alias in node.names}
        leaks += [f"{module} -> {name}" for name in names
                  if name.startswith(("burnsim.config", "pydantic"))]
    assert leaks == []


def test_a_scheme_is_chosen_in_one_place():
    """No module compares a scheme's name: the config's checks read its traits
    (``config.schema.SCHEMES``) and the run builds its solver by name once
    (``shell.solvers.make_solver``)."""
    from burnsim.config.schema import SCHEMES

    found = []
    for module, path in modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                for side in [node.left, *node.comparators]:
                    if isinstance(side, ast.Constant) and side.value in SCHEMES:
                        found.append(f"{module}:{node.lineno}")
    assert found == []


def test_every_scheme_has_its_solver_and_the_same_traits():
    from burnsim.config.schema import SCHEMES
    from burnsim.shell.solvers import SOLVERS

    assert set(SOLVERS) == set(SCHEMES)
    for name, solver in SOLVERS.items():
        assert solver.substepped == SCHEMES[name].substepped, name


#: A file named in code or docs: a path under the repository's folders, or a Markdown link.
CITED_PATH = re.compile(
    r"(?<![\w/.-])((?:burnsim|tests|docs|experiments)/[\w/.-]*\w\.(?:py|md|toml|png))")
MARKDOWN_LINK = re.compile(r"\]\(([^)#\s]+\.(?:md|png))(?:#[^)]*)?\)")


def test_every_file_the_code_and_docs_cite_exists():
    """The package, the docs and the README name only files the repository has (the tests
    name files they make, so they are not read)."""
    root = PACKAGE.parent
    sources = [*PACKAGE.rglob("*.py"), *(root / "docs").glob("*.md"), root / "README.md"]
    missing = []
    for source in sources:
        text = source.read_text()
        for cited in CITED_PATH.findall(text):
            if not (root / cited).exists():
                missing.append(f"{source.relative_to(root)}: {cited}")
        for linked in MARKDOWN_LINK.findall(text):
            if not linked.startswith("http") and not (source.parent / linked).exists():
                missing.append(f"{source.relative_to(root)}: {linked}")
    assert missing == []
