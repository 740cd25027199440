"""The layout's promise: parts -> models -> simulation -> studies, with no import circles.

Every import of a ``backhand`` module, at the top of a file or inside a function, is an arrow;
an arrow may not lead back, neither between modules nor between the top-level packages."""

import ast
from pathlib import Path

import backhand

PACKAGE = Path(backhand.__file__).parent


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    arrows: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + [base]).strip(".")
                targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                           for alias in node.names]
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target.startswith("backhand") and target != name:
                    arrows[name].add(target)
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
    parts = module.split(".")
    return ".".join(parts[:2])


def test_no_module_imports_itself_back():
    arrows = _imports()
    # A package's __init__ re-exporting its own modules is not a circle of the layout.
    graph = {m: {t for t in ts if not (m == _package(m) and t.startswith(m + "."))} for m, ts in arrows.items()}
    assert _cycle(graph) is None, f"import circle: {' -> '.join(_cycle(graph))}"


def test_no_package_imports_back_up():
    graph: dict[str, set[str]] = {}
    for module, targets in _imports().items():
        graph.setdefault(_package(module), set()).update(
            _package(t) for t in targets if _package(t) != _package(module) and _package(t) != "backhand")
    assert _cycle(graph) is None, f"package circle: {' -> '.join(_cycle(graph))}"


def test_the_graph_sees_known_arrows():
    """The checker itself: it must see the arrows that are there."""
    arrows = _imports()
    assert "backhand.mechanics.assembly" in arrows["backhand.components.frame"]
    assert "backhand.components.stringbed" in arrows["backhand.models.rigs"]
    assert _cycle({"a": {"b"}, "b": {"a"}}) == ["a", "b", "a"]
