"""``backhand regenerate-shipped``: rewrite the generated sources that ship with the package.

A first run compiles these instead of deriving them (the README's main command needs them). Run
this after changing a component, a model, the code generator or the Kane derivation; the test
``tests/mechanics/test_shipped.py`` fails until the shipped files match the sources again."""

from __future__ import annotations

from backhand.cli.output import emit


def register(subparsers) -> None:
    parser = subparsers.add_parser("regenerate-shipped", help="(maintainers) rewrite the shipped generated models")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.set_defaults(handler=_regenerate)


def regenerate() -> dict[str, int]:
    from concurrent.futures import ThreadPoolExecutor

    from backhand.loads import kane
    from backhand.mechanics import codegen
    from backhand.models.backhand import FACTORIES, SHIPPED

    codegen.SHIPPED.mkdir(exist_ok=True)
    written = {}
    # Each model is derived in a child process of its own: two at a time.
    with ThreadPoolExecutor(max_workers=2) as pool:
        sources = {key: pool.submit(codegen.generate_in_child, FACTORIES[key]) for key in SHIPPED}
        for key, job in sources.items():
            source = job.result()
            (codegen.SHIPPED / f"{key}.py").write_text(source)
            written[key] = len(source)
    source = kane.generate_source()
    (codegen.SHIPPED / "kane-chain.py").write_text(source)
    written["kane-chain"] = len(source)
    return written


def _regenerate(args) -> int:
    written = regenerate()
    emit({"written": written}, args.json, "\n".join(f"{k}: {n} characters" for k, n in written.items()))
    return 0
