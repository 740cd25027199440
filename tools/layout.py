"""Redraw the package's layout in docs/architecture.md from the import graph as it is.

    python tools/layout.py

The graph is the one tests/architecture/test_imports.py checks (imports, lazy tables, module names
in strings): this rewrites the text block after the ``<!-- layout -->`` marker in
docs/architecture.md (rooms by floor, what each imports) and draws
docs/images/layout.png (each room on its floor; an arrow that a longer path already implies is
left out of the picture, the text block lists every one). A test fails while the block is stale.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"
PICTURE = ROOT / "docs" / "images" / "layout.png"
MARKER = "<!-- layout: the block below is written by python tools/layout.py -->"


def _checker():
    spec = importlib.util.spec_from_file_location("test_imports", ROOT / "tests" / "architecture" / "test_imports.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write_block(checker) -> None:
    text = DOC.read_text(encoding="utf-8")
    block = f"{MARKER}\n\n```\n{checker.layout_text()}\n```"
    pattern = re.compile(re.escape(MARKER) + r"\n\n```\n.*?\n```", re.S)
    if not pattern.search(text):
        raise SystemExit(f"{DOC}: no {MARKER!r} followed by a code block")
    DOC.write_text(pattern.sub(lambda _: block, text, count=1), encoding="utf-8")


def _reduced(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """The arrows no longer path implies (the graph has no circles)."""
    reach: dict[str, set[str]] = {}

    def below(room):
        if room not in reach:
            reach[room] = set()
            for t in graph.get(room, ()):
                reach[room] |= {t} | below(t)
        return reach[room]

    return {room: {t for t in targets if not any(t in below(u) for u in targets - {t})}
            for room, targets in graph.items()}


def draw(checker) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    graph = checker.rooms(checker._imports())
    floor = checker.floors(graph)
    top = max(floor.values())
    place = {}
    for level in range(top + 1):
        row = sorted(r for r in graph if floor[r] == level)
        for k, room in enumerate(row):
            place[room] = ((k + 1) / (len(row) + 1), level)
    name = {room: checker._short(room).replace(" (the root)", "\n(the root)") for room in graph}

    fig, ax = plt.subplots(figsize=(8, 11), constrained_layout=True)
    for room, targets in _reduced(graph).items():
        for target in targets:
            (x0, y0), (x1, y1) = place[room], place[target]
            ax.annotate("", xy=(x1, y1 + 0.25), xytext=(x0, y0 - 0.25),
                        arrowprops={"arrowstyle": "->", "color": "0.55", "lw": 0.8, "shrinkA": 0, "shrinkB": 0})
    for room, (x, y) in place.items():
        ax.text(x, y, name[room], ha="center", va="center", fontsize=9,
                bbox={"boxstyle": "round,pad=0.3", "facecolor": "white", "edgecolor": "0.3"})
    ax.set_yticks(range(top + 1), [f"floor {level}" for level in range(top + 1)], fontsize=8)
    ax.set_xticks([])
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, top + 0.6)
    for side in ("top", "right", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title("backhand's rooms by floor: every arrow points down\n"
                 "(the ones a longer path implies left out)", fontsize=9)
    PICTURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(PICTURE, dpi=90, metadata={"Software": None})
    plt.close(fig)


if __name__ == "__main__":
    checker = _checker()
    write_block(checker)
    draw(checker)
    print(f"wrote the layout block of {DOC.relative_to(ROOT)} and {PICTURE.relative_to(ROOT)}")
