"""``backhand presets``: what parameter sets are bundled, and where each value comes from."""

from __future__ import annotations

from backhand.cli.output import emit


def register(subparsers) -> None:
    parser = subparsers.add_parser("presets", help="list the bundled presets (rackets, balls, trials, ...)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.add_argument("--show", metavar="KIND/NAME", help="print every value of one preset with its source")
    parser.set_defaults(handler=_presets)


def _presets(args) -> int:
    from backhand.presets import PRESET_ROOT, bundled_names

    if args.show:
        return _show(args)
    kinds = sorted(p.name for p in PRESET_ROOT.iterdir() if p.is_dir() and not p.name.startswith("_"))
    result = {kind: bundled_names(kind) for kind in kinds if bundled_names(kind)}
    emit(result, args.json, "\n".join(f"{kind}: {', '.join(names)}" for kind, names in result.items()))
    return 0


def _show(args) -> int:
    from backhand.errors import InputError
    from backhand.presets import PRESET_ROOT, bundled_names, read_flat

    kind, _, name = args.show.partition("/")
    kinds = sorted(p.name for p in PRESET_ROOT.iterdir() if p.is_dir() and bundled_names(p.name))
    if kind not in kinds or not name:
        raise InputError("--show", f"{args.show!r} is not KIND/NAME of a bundled preset",
                         f"kinds: {', '.join(kinds)}; e.g. rackets/lm8-57")
    if kind == "rackets":
        from backhand.presets.racket import load_racket

        preset = load_racket(name)
        values, sources, description = preset.values, preset.sources, preset.description
    elif kind == "balls":
        from backhand.presets.ball import load_ball

        preset = load_ball(name)
        values, sources, description = preset.values, preset.sources, preset.description
    else:
        values, sources, description = read_flat(kind, name)
    result = {"name": name, "kind": kind, "description": description,
              "values": {path: {"value": value, "source": sources.get(path, "")} for path, value in values.items()}}
    text = "\n".join(f"{path} = {v['value']}    [{v['source']}]" for path, v in result["values"].items())
    emit(result, args.json, f"{name}: {description}\n{text}")
    return 0
