"""The house as it is drawn: docs/architecture.md's layout is the import graph's, it names every
command, and docs/README.md lists every file in docs/."""

import argparse
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def layout_text() -> str:
    """The layout block the import test draws (loaded by path: the tests are not a package)."""
    spec = importlib.util.spec_from_file_location("architecture_imports", Path(__file__).with_name("test_imports.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.layout_text()


def test_the_architecture_doc_draws_this_graph():
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    assert f"```\n{layout_text()}\n```" in text, "docs/architecture.md is out of date: run python tools/layout.py"


def _commands(parser: argparse.ArgumentParser, words: tuple[str, ...] = ()):
    groups = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not groups:
        yield words
    for group in groups:
        for name, sub in group.choices.items():
            yield from _commands(sub, (*words, name))


def test_the_architecture_doc_names_every_command():
    from backhand.cli import build_parser

    rows = [line.split("|")[1] for line in (DOCS / "architecture.md").read_text(encoding="utf-8").splitlines()
            if line.startswith("| `")]
    missing = [" ".join(words) for words in _commands(build_parser())
               if not any(f"`{words[0]}" in row and (f"`{' '.join(words)}`" in row or f"`{words[-1]}`" in row)
                          for row in rows)]
    assert missing == [], f"docs/architecture.md's command table lacks {missing}"


def test_the_docs_index_lists_every_doc():
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    files = [p for p in DOCS.iterdir() if p.name != "README.md" and not p.name.startswith(".")]
    missing = [p.name for p in files if f"({p.name}" not in index]
    assert missing == [], f"docs/README.md does not list {missing}"
