"""The layout's promise: parts -> models -> simulation -> studies -> cli, with no import circles.

Every tie between two backhand modules is an arrow:

* an import, at the top of a file or inside a function;
* a name in a package's lazy table (``_LAZY``: a module and an attribute, imported on first use),
  as in the package root and in ``motion``, ``loads`` and ``trials`` (``backhand.lazy``);
* a string that is the name of a backhand module (``python -m backhand.cli`` run in a child
  process, a module named in a table).

The package root is checked like any other module. It is the top (its lazy names reach down to
api, simulation, mechanics, report), so nothing below it may import it; the version lives in
``backhand.version`` for that. No arrow may lead back, neither between modules nor between the
rooms (the top-level packages and modules), and there is no list of exceptions.

docs/architecture.md draws this graph; ``python tools/layout.py`` redraws it (its text block must
be what :func:`layout_text` gives, a test checks)."""

import ast
from pathlib import Path

import backhand

PACKAGE = Path(backhand.__file__).parent
ROOT = PACKAGE.parents[1]

def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _lazy_targets(node: ast.Assign, package: str, modules) -> list[str]:
    """The modules a ``_LAZY = {name: (module, attribute)}`` table names (full, or relative to its package)."""
    found = []
    for item in ast.walk(node.value):
        if isinstance(item, ast.Tuple) and item.elts and isinstance(item.elts[0], ast.Constant) \
                and isinstance(item.elts[0].value, str):
            text = item.elts[0].value
            found += [name for name in (text, f"{package}.{text}") if name in modules]
    return found


def arrows_with_kinds() -> dict[tuple[str, str], set[str]]:
    """(from module, to module) -> how the tie is made: "import", "lazy", "string"."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    kinds: dict[tuple[str, str], set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found: list[tuple[str, str]] = []
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found += [(alias.name, "import") for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + [base]).strip(".")
                found += [(f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base, "import")
                          for alias in node.names]
            elif isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "_LAZY"
                                                      for t in node.targets):
                found += [(target, "lazy") for target in _lazy_targets(node, package, modules)]
            elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                    and node.value.startswith("backhand.") and node.value in modules:
                found.append((node.value, "string"))
        for target, kind in found:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target.startswith("backhand") and target != name:
                kinds.setdefault((name, target), set()).add(kind)
    return kinds


def _imports() -> dict[str, set[str]]:
    arrows: dict[str, set[str]] = {_module_name(p): set() for p in PACKAGE.rglob("*.py")}
    for source, target in arrows_with_kinds():
        arrows[source].add(target)
    return arrows


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def _package(module: str) -> str:
    """A module's room: its top-level package or module (``backhand`` for the root itself)."""
    parts = module.split(".")
    return ".".join(parts[:2])


def _module_graph(arrows: dict[str, set[str]]) -> dict[str, set[str]]:
    # A top-level package's __init__ re-exporting its own modules is not a circle of the layout (the
    # root's names are: the root is checked as the top).
    return {m: {t for t in ts if not (m != "backhand" and m == _package(m) and t.startswith(m + "."))}
            for m, ts in arrows.items()}


def rooms(arrows: dict[str, set[str]]) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for module, targets in arrows.items():
        room = _package(module)
        graph.setdefault(room, set()).update(_package(t) for t in targets if _package(t) != room)
    return graph


def floors(graph: dict[str, set[str]]) -> dict[str, int]:
    """Each room's floor in a graph without circles: 0 for a room that imports no other, else one
    above the highest room it imports."""
    floor: dict[str, int] = {}

    def of(room):
        if room not in floor:
            floor[room] = 1 + max((of(t) for t in graph.get(room, ())), default=-1)
        return floor[room]

    for room in graph:
        of(room)
    return floor


def _short(room: str) -> str:
    name = room.removeprefix("backhand.")
    return "backhand (the root)" if room == "backhand" else name + ("/" if (PACKAGE / name).is_dir() else ".py")


def layout_text() -> str:
    """The rooms by floor, top first, each with the rooms it imports, then the ties back up: the
    text block of docs/architecture.md."""
    graph = rooms(_imports())
    floor = floors(graph)
    lines = []
    for level in range(max(floor.values()), -1, -1):
        for room in sorted(r for r in graph if floor[r] == level):
            down = [_short(t).rstrip("/") for t in sorted(graph[room], key=lambda t: (-floor[t], t))]
            line = f"{level:>2}  {_short(room):<20} ->"
            for name in down or ["(nothing of the package)"]:
                if len(line) + len(name) > 96:
                    lines.append(line)
                    line = " " * 27
                line += f" {name},"
            lines.append(line.rstrip(","))
        lines.append("")
    lines.append("ties back up: none (tests/architecture/test_imports.py)")
    return "\n".join(lines)


def test_no_module_imports_itself_back():
    graph = _module_graph(_imports())
    assert _cycle(graph) is None, f"import circle: {' -> '.join(_cycle(graph))}"


def test_no_package_imports_back_up():
    graph = rooms(_imports())
    assert _cycle(graph) is None, f"package circle: {' -> '.join(_cycle(graph))}"


def test_the_graph_sees_known_arrows():
    """The checker itself: it must see the arrows that are there, however they are made."""
    kinds = arrows_with_kinds()
    assert kinds[("backhand.components.frame", "backhand.mechanics.assembly")] == {"import"}
    assert ("backhand.models.rigs", "backhand.components.stringbed") in kinds
    assert "lazy" in kinds[("backhand", "backhand.api")]  # the root's lazy table
    assert "lazy" in kinds[("backhand.loads", "backhand.loads.chain_loads")]  # a relative one
    assert "string" in kinds[("backhand.cli.bench", "backhand.cli")]  # python -m backhand.cli in a child
    assert ("backhand.mechanics.model", "backhand.mechanics.model") not in kinds  # its own name is no arrow
    assert _cycle({"a": {"b"}, "b": {"a"}}) == ["a", "b", "a"]
    assert floors({"a": {"b"}, "b": {"c"}, "c": set()}) == {"a": 2, "b": 1, "c": 0}


def _private_uses(path: Path) -> list[str]:
    """``from backhand.x import _name`` and ``module._name`` where ``module`` is a backhand module."""
    uses, modules = [], {}
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("backhand")):
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__"):
                    uses.append(f"{path.name}:{node.lineno} imports {alias.name}")
                modules[alias.asname or alias.name] = alias.name
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("backhand"):
                    modules[alias.asname or alias.name.split(".")[0]] = alias.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            base = node.value
            while isinstance(base, ast.Attribute):
                base = base.value
            if isinstance(base, ast.Name) and base.id in modules:
                uses.append(f"{path.name}:{node.lineno} uses {ast.unparse(node)}")
    return uses


def test_no_private_name_crosses_a_module():
    """A name shared between modules is public: no ``_name`` is imported or reached from another module."""
    uses = [use for path in sorted(PACKAGE.rglob("*.py")) if "generated" not in path.parts
            for use in _private_uses(path)]
    assert uses == []


def test_no_lazy_name_is_also_a_submodule():
    """A package's lazy name that is also one of its submodules' names is lost as soon as that
    submodule is imported (the import system sets the package attribute to the module), as
    ``backhand.parameters`` was while the parameter-set package carried that name."""
    clashes = []
    for init in sorted(PACKAGE.rglob("__init__.py")):
        package = init.parent
        for node in ast.walk(ast.parse(init.read_text())):
            if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "_LAZY" for t in node.targets):
                names = {k.value for item in ast.walk(node.value) if isinstance(item, ast.Dict)
                         for k in item.keys if isinstance(k, ast.Constant)}
                for item in ast.walk(node.value):  # ``{name: (...) for name in ("a", "b")}``
                    if isinstance(item, ast.DictComp):
                        names |= {e.value for g in item.generators for e in ast.walk(g.iter)
                                  if isinstance(e, ast.Constant) and isinstance(e.value, str)}
                for name in sorted(names):
                    if (package / f"{name}.py").exists() or (package / name / "__init__.py").exists():
                        clashes.append(f"{_module_name(init)}.{name}")
    assert clashes == []
