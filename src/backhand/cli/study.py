"""``backhand study chapter5|chapter6``: the thesis's component and whole-model results, computed."""

from __future__ import annotations

from backhand.cli.output import emit
from backhand.report.tables import markdown


def register(subparsers) -> None:
    study = subparsers.add_parser("study", help="collections of runs: chapter 5 tables, sensitivity studies")
    kinds = study.add_subparsers(dest="study", required=True, parser_class=type(study))
    ch5 = kinds.add_parser("chapter5", help="the chapter 5 component results in the thesis's table shapes")
    ch5.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    ch5.set_defaults(handler=_chapter5)
    ch6 = kinds.add_parser("chapter6", help="the six trials and the sensitivity runs beside chapter 6's tables")
    ch6.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    ch6.set_defaults(handler=_chapter6)


def _chapter5(args) -> int:
    from backhand.studies import chapter5

    tables = chapter5.all_tables()
    parts = []
    for key, value in tables.items():
        if isinstance(value, dict):
            for name, rows in value.items():
                parts.append(f"### {key}: {name}\n\n{markdown(rows)}\n")
        else:
            parts.append(f"### {key}\n\n{markdown(value)}\n")
    emit(tables, args.json, "\n".join(parts))
    return 0


def _chapter6(args) -> int:
    from backhand.studies import chapter6

    tables = chapter6.all_tables()
    emit(tables, args.json, "\n".join(f"### {name}\n\n{markdown(rows)}\n" for name, rows in tables.items()))
    return 0
