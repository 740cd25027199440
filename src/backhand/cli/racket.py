"""``backhand racket from-specs``: a racket preset from its spec sheet, or one per row of a table."""

from __future__ import annotations

from backhand.cli.output import emit
from backhand.errors import InputError
from backhand.report.tables import markdown

# Option -> spec field (the names the TOML and CSV forms use).
_NUMBER_OPTIONS = {
    "--mass-g": ("mass_g", "mass in grams"),
    "--balance-cm": ("balance_cm", "balance point, cm from the butt"),
    "--balance-points-hl": ("balance_points_hl", "balance in points head light (1/8 in each; negative: head heavy)"),
    "--swingweight": ("swingweight", "swingweight, kg cm^2 about the axis 10 cm from the butt"),
    "--twistweight": ("twistweight", "twistweight, kg cm^2 about the long axis"),
    "--ra": ("ra", "flex, RA (Babolat RDC)"),
    "--frequency-hz": ("frequency_hz", "first free-free out-of-plane bending frequency (Hz)"),
    "--head-in2": ("head_in2", "head size, square inches"),
    "--head-cm2": ("head_cm2", "head size, square centimetres"),
    "--length-in": ("length_in", "length, inches"),
    "--beam-mm": ("beam_mm", "beam (frame depth), mm"),
    "--tension-lbs": ("tension_lbs", "string tension, lbs"),
    "--tension-n": ("tension_n", "string tension, N"),
    "--string-gauge-mm": ("string_gauge_mm", "string gauge, mm"),
}

_OPTION_OF = {field: option for option, (field, _) in _NUMBER_OPTIONS.items()} | {
    "pattern": "--pattern", "name": "--name", "strung": "--strung", "unstrung": "--unstrung"}


def register(subparsers) -> None:
    racket = subparsers.add_parser("racket", help="rackets from spec sheets")
    kinds = racket.add_subparsers(dest="racket_command", required=True, parser_class=type(racket))
    specs = kinds.add_parser("from-specs", help="write a racket preset from its spec sheet (docs/rackets.md)")
    for option, (_, what) in _NUMBER_OPTIONS.items():
        specs.add_argument(option, type=float, metavar="X", help=what)
    state = specs.add_mutually_exclusive_group()
    state.add_argument("--strung", action="store_const", const=True, dest="strung", help="the values are strung "
                       "(the default)")
    state.add_argument("--unstrung", action="store_const", const=False, dest="strung", help="the values are the bare "
                       "frame's")
    specs.add_argument("--pattern", help="string pattern, mains x crosses (e.g. 16x19)")
    specs.add_argument("--name", help="the racket's name (default: the --out file's name)")
    specs.add_argument("--from", dest="from_file", metavar="FILE.toml", help="read the fields from a TOML file (the "
                       "same names: mass_g, balance_cm, ...); options given as well replace its values")
    specs.add_argument("--csv", metavar="FILE.csv", help="one racket per row, the field names as columns; writes one "
                       "preset per row into --out-dir and summary.csv there")
    specs.add_argument("--out", metavar="FILE.toml", help="write the preset here (for --racket FILE.toml)")
    specs.add_argument("--out-dir", metavar="DIR", help="with --csv: the folder for the presets and summary.csv")
    specs.add_argument("--skip-bad-rows", action="store_true", help="with --csv: write the good rows and list the "
                       "refused ones instead of refusing the table")
    specs.add_argument("--allow-non-itf", action="store_true", help="build a racket the ITF Rules of Tennis, "
                       "Appendix II, do not allow")
    specs.add_argument("--rules", choices=("twu", "thesis"), default="twu", help="the builder's RA and hoop-width "
                       "rules: twu (calibrated on Tennis Warehouse University's measured rackets, the default) or "
                       "thesis (issue 17's, from the thesis's two frames); docs/racket-design.md")
    specs.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    specs.set_defaults(handler=_from_specs)
    calibrate = kinds.add_parser("calibrate", help="fit the builder's rules on the TWU set and report the held-out "
                                 "errors against a regression baseline (docs/racket-design.md)")
    calibrate.add_argument("--out", metavar="FILE.toml", help="write the fitted rules (the shipped "
                           "twu-calibration.toml's form)")
    calibrate.add_argument("--csv", metavar="FILE.csv", help="write every held-out racket: measured, model, baseline")
    calibrate.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    calibrate.set_defaults(handler=_calibrate)


def _given(args) -> dict:
    fields = {field: getattr(args, option[2:].replace("-", "_")) for option, (field, _) in _NUMBER_OPTIONS.items()}
    fields = {k: v for k, v in fields.items() if v is not None}
    if args.strung is not None:
        fields["strung"] = args.strung
    if args.pattern is not None:
        fields["pattern"] = args.pattern
    if args.name is not None:
        fields["name"] = args.name
    return fields


def _from_specs(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.rackets import files

    if args.csv is not None:
        if args.from_file or _given(args) or args.out:
            raise InputError("--csv", "takes every field from the table", "leave out the field options, --from and "
                             "--out; give --out-dir")
        if args.out_dir is None:
            raise InputError("--out-dir", "is needed with --csv", "give the folder for the presets")
        return _table(args)
    if args.out_dir is not None or args.skip_bad_rows:
        raise InputError("--out-dir" if args.out_dir is not None else "--skip-bad-rows", "only goes with --csv",
                         "give --out FILE.toml for one racket")
    target = check_file("--out", args.out, ("toml",))
    fields = files.read_spec_file(args.from_file) if args.from_file else {}
    if "strung" in fields and "unstrung" in fields:
        raise InputError("--from", "gives both strung and unstrung", "keep one")
    given = _given(args)
    if "strung" in given:
        fields.pop("unstrung", None)
    fields.update(given)
    default = target.stem if target is not None else "racket"
    try:
        converted = files.convert(fields, allow_non_itf=args.allow_non_itf, default_name=default,
                                         rules=args.rules)
    except InputError as exc:  # a value typed as an option is named as the option
        option = _OPTION_OF.get(exc.field)
        if option is None or exc.field not in given:
            raise
        raise InputError(option, exc.problem, exc.fix) from None
    if target is not None:
        with Staged() as staged:
            staged.path(target).write_text(files.preset_text(converted), encoding="utf-8")
    result = converted.as_json(str(target) if target is not None else None)
    rows = [{"check": name, "target": c["target"], "model": c["model"], "relative_error": c["relative_error"]}
            for name, c in result["checks"].items()]
    text = (f"{converted.sheet.name}: " + (f"written to {target}" if target else "not written (no --out)")
            + f"\n\n{markdown(rows)}\n\nmodel: free-free {result['derived']['frequency_hz']:.1f} Hz out of plane, "
            f"{result['derived']['in_plane_frequency_hz']:.1f} Hz in plane; estimated: "
            + (", ".join(f"{k} = {v}" for k, v in converted.sheet.estimated.items()) or "nothing"))
    emit(result, args.json, text)
    return 0


def _table(args) -> int:
    import pandas as pd

    from backhand.cli.destinations import Staged, check_folder
    from backhand.rackets import files

    folder = check_folder("--out-dir", args.out_dir)
    rows = files.read_spec_table(args.csv)
    done, refused, seconds = files.convert_table(rows, allow_non_itf=args.allow_non_itf,
                                                        skip_bad_rows=args.skip_bad_rows, rules=args.rules)
    summary = []
    with Staged() as staged:
        for converted in done:
            path = folder / f"{files.slug(converted.sheet.name)}.toml"
            staged.path(path).write_text(files.preset_text(converted), encoding="utf-8")
            summary.append(files.summary_row(converted, str(path)))
        if summary:
            pd.DataFrame(summary).to_csv(staged.path(folder / "summary.csv"), index=False)
    result = {"rows": summary, "refused": refused, "count": len(done), "seconds": seconds,
              "per_racket_ms": seconds / max(len(rows), 1) * 1e3, "summary": str(folder / "summary.csv")}
    text = (f"{len(done)} presets written to {folder} in {seconds:.2f} s ({result['per_racket_ms']:.2f} ms a row)"
            + (f"; {len(refused)} rows refused" if refused else "") + "\n\n" + markdown(summary[:20])
            + ("\n..." if len(summary) > 20 else ""))
    emit(result, args.json, text)
    return 0


def _calibrate(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.rackets import calibration

    out = check_file("--out", args.out, ("toml",))
    table = check_file("--csv", args.csv, ("csv",))
    rules, facts = calibration.fit()
    check = calibration.held_out_check(rules)
    with Staged() as staged:
        if out is not None:
            staged.path(out).write_text(calibration.calibration_text(rules, facts), encoding="utf-8")
        if table is not None:
            import pandas as pd

            pd.DataFrame(check["rows"]).to_csv(staged.path(table), index=False)
    result = {**{k: v for k, v in check.items() if k != "rows"}, "fit": facts, "out": str(out) if out else None,
              "csv": str(table) if table else None}
    rows = [{"quantity": q, "predictor": who, **{k: round(v, 2) for k, v in check[q][who].items() if k != "n"}}
            for q in ("frequency", "twistweight") for who in ("model", "baseline")]
    text = (f"{check['split']}; {len(check['data_errors'])} rows left out as data errors\n"
            f"RA rule: k = {rules.ra_constant:.1f} x (RA / {rules.ra_reference:g})^{rules.ra_exponent:.3f} x d^2; "
            f"hoop factor {rules.hoop_factor:.4f}, terms "
            + ", ".join(f"{n} {c:+.4f}" for n, c in rules.hoop_coefficients)
            + f"\n\nheld-out errors (percent):\n\n{markdown(rows)}")
    emit(result, args.json, text)
    return 0
