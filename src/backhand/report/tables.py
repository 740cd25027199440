"""Tables for people: Markdown from rows of dicts."""

from __future__ import annotations


def markdown(rows: list[dict]) -> str:
    if not rows:
        return ""
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(str(row[k]) for k in keys) + " |" for row in rows]
    return "\n".join(lines)


# -- a generated section inside a hand-written document ---------------------------------------------

BEGIN = "<!-- generated: begin -->"
END = "<!-- generated: end -->"
PERCENTILES = (5, 50, 95)


def cell(value) -> str:
    """One Markdown cell: booleans as yes/no, a missing value as n/a."""
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return str(value)


def compact_ranges(rows: list[dict]) -> list[dict]:
    """Rows with each percentile triple ``X_p5_U, X_p50_U, X_p95_U`` folded into one column
    ``X_U p5/p50/p95`` holding "a / b / c" (where the p5 column stood), every cell as text."""
    out = []
    for row in rows:
        triples = {}
        for key in row:
            name, mark, unit = key.rpartition("_p5_")
            if mark and all(f"{name}_p{p}_{unit}" in row for p in PERCENTILES):
                triples[key] = [f"{name}_p{p}_{unit}" for p in PERCENTILES]
        folded_away = {k for keys in triples.values() for k in keys}
        folded: dict[str, str] = {}
        for key, value in row.items():
            if key in triples:
                name, _, unit = key.rpartition("_p5_")
                folded[f"{name}_{unit} p5/p50/p95"] = " / ".join(cell(row[k]) for k in triples[key])
            elif key not in folded_away:
                folded[key] = cell(value)
        out.append(folded)
    return out


def split_generated(document: str, option: str) -> tuple[str, str]:
    """The text before the begin marker (itself included) and after the end marker (included):
    what a regenerated document keeps. Refused unless each marker stands once, in that order."""
    begin, end = document.count(BEGIN), document.count(END)
    if begin != 1 or end != 1 or document.index(BEGIN) > document.index(END):
        from backhand.errors import InputError

        raise InputError(option, f"needs one {BEGIN} line and, after it, one {END} line (found {begin} and {end})",
                         "add the two marker lines where the generated tables go, or name a new file")
    head, _, rest = document.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return head + BEGIN, END + tail


def with_generated(document: str | None, generated: str, option: str = "--markdown") -> str:
    """``document`` with the text between its markers replaced by ``generated``; a new document
    (the markers and ``generated`` only) when ``document`` is None."""
    if BEGIN in generated or END in generated:
        raise ValueError("generated text must not hold the markers")
    head, tail = split_generated(document, option) if document is not None else (BEGIN, END + "\n")
    return f"{head}\n{generated.strip()}\n{tail}"
