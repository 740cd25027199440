"""``backhand presets``: what parameter sets are bundled, and where each value comes from."""

from __future__ import annotations


def register(subparsers) -> None:
    parser = subparsers.add_parser("presets", help="list the bundled presets (rackets, balls, trials, ...)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.add_argument("--show", metavar="KIND/NAME", help="print every value of one preset with its source")
    parser.set_defaults(handler=_presets)


def _presets(args) -> int:
    from backhand.cli.output import emit
    from backhand.parameters import PRESET_ROOT, bundled_names

    if args.show:
        return _show(args)
    kinds = sorted(p.name for p in PRESET_ROOT.iterdir() if p.is_dir() and not p.name.startswith("_"))
    result = {kind: bundled_names(kind) for kind in kinds if bundled_names(kind)}
    emit(result, args.json, "\n".join(f"{kind}: {', '.join(names)}" for kind, names in result.items()))
    return 0


def _show(args) -> int:
    from backhand.cli.output import emit
    from backhand.errors import InputError

    kind, _, name = args.show.partition("/")
    loaders = _loaders()
    if kind not in loaders:
        raise InputError("--show", f"unknown preset kind {kind!r}", f"choose one of {', '.join(loaders)}")
    preset = loaders[kind](name)
    result = {"name": preset.name, "kind": preset.kind, "description": preset.description,
              "values": {path: {"value": value, "source": preset.sources.get(path, "")}
                         for path, value in preset.values.items()}}
    text = "\n".join(f"{path} = {v['value']}    [{v['source']}]" for path, v in result["values"].items())
    emit(result, args.json, f"{preset.name}: {preset.description}\n{text}")
    return 0


def _loaders():
    from backhand.parameters.ball import load_ball
    from backhand.parameters.racket import load_racket

    return {"rackets": load_racket, "balls": load_ball}
