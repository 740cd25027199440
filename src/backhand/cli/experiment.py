"""``backhand experiment ...``: the chapter 5 equipment tests from the command line."""

from __future__ import annotations

from backhand.errors import InputError


def _racket_arg(parser):
    parser.add_argument("--racket", default="lm8-57", help="racket preset name or .toml file (default lm8-57)")


def _point_arg(parser):
    from backhand.cli import checks

    checks.impact_arguments(parser, " (default 0,0)")


def _impact(args):
    """The struck place: ``--point`` (default the centre) or ``--impact-mm`` on this racket."""
    from backhand.components.face import parse_impact_mm, parse_point

    if args.impact_mm is None:
        return parse_point(args.point or "0,0")
    if args.point is not None:
        raise InputError("--impact-mm", "both --point and --impact-mm were given", "give one of them")
    from backhand.simulation import experiments as rigs

    return rigs.impact_at(args.racket, *parse_impact_mm(args.impact_mm), _overrides(args))


def _set_arg(parser):
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                        help="override a racket.* or ball.* parameter (paths as `backhand parameters` lists)")


def _overrides(args) -> dict:
    from backhand.presets import parse_assignments

    return parse_assignments(args.set)


def _check_racket(args) -> None:
    """``--racket`` and ``--set``'s racket values checked as the experiment will check them, but before
    it imports its models (sympy, pandas): a bad name or value is refused at once."""
    from backhand.presets.racket import load_racket, split_overrides

    load_racket(args.racket, split_overrides(_overrides(args))[0])


def _common(parser):
    _set_arg(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.add_argument("--plot", metavar="FILE", help="write a figure of the trace (PNG, PDF or SVG)")
    parser.add_argument("--csv", metavar="FILE", help="write the trace as CSV")


def register(subparsers) -> None:
    experiment = subparsers.add_parser("experiment", help="simulate the chapter 5 equipment tests")
    kinds = experiment.add_subparsers(dest="experiment", required=True, parser_class=type(experiment))

    plate = kinds.add_parser("plate", help="ball fired normally at a rigid force plate (5.5.2)")
    plate.add_argument("--speed", type=float, required=True, help="inbound speed, m/s")
    plate.add_argument("--ball", default="pro-penn-titanium", help="ball preset")
    _common(plate)
    plate.set_defaults(handler=_plate)

    modes = kinds.add_parser("frame-modes", help="the suspended two-part frame: linear modes and hammer test (5.4)")
    _racket_arg(modes)
    _common(modes)
    modes.set_defaults(handler=_frame_modes)

    stringbed = kinds.add_parser("stringbed", help="ball fired normally at the clamped racket (5.6.2)")
    _racket_arg(stringbed)
    _point_arg(stringbed)
    stringbed.add_argument("--speed", type=float, required=True, help="inbound speed, m/s")
    stringbed.add_argument("--hold", choices=("clamped", "handle"), default="clamped",
                           help="clamp the whole frame (default) or only the handle, letting the head bend")
    _common(stringbed)
    stringbed.set_defaults(handler=_stringbed)

    static = kinds.add_parser("static", help="a load hung from the clamped stringbed (5.6.2)")
    _racket_arg(static)
    _point_arg(static)
    static.add_argument("--mass", type=float, required=True, help="hung mass, kg")
    _set_arg(static)
    static.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    static.set_defaults(handler=_static)

    oblique = kinds.add_parser("oblique", help="ball fired obliquely, with friction (5.5.2)")
    _racket_arg(oblique)
    _point_arg(oblique)
    oblique.add_argument("--speed", type=float, required=True, help="inbound speed, m/s")
    oblique.add_argument("--angle", type=float, required=True, help="degrees from the stringbed normal")
    oblique.add_argument("--plane", choices=("longitudinal", "lateral"), default="longitudinal",
                         help="plane of the inbound velocity (default: the racket's longitudinal plane)")
    _common(oblique)
    oblique.set_defaults(handler=_oblique)


def _destinations(args) -> tuple:
    """--csv and --plot checked before the experiment runs (a bad path must not cost the run)."""
    from backhand.cli.destinations import check_file, plot_formats

    csv = check_file("--csv", getattr(args, "csv", None))
    plot = getattr(args, "plot", None)
    plot = check_file("--plot", plot, plot_formats()) if plot is not None else None
    if csv is not None and plot is not None and csv.resolve() == plot.resolve():
        raise InputError("--plot", "names the same file as --csv", "give two different files")
    return csv, plot


def _finish(args, result: dict, y_label: str, y_column: str) -> int:
    from backhand.cli.destinations import Staged
    from backhand.cli.output import emit

    csv, plot = _destinations(args)
    trace = result.pop("trace", None)
    written = {}
    with Staged() as staged:  # both files or neither
        if trace is not None and csv is not None:
            trace.to_csv(staged.path(csv), index=False)
            written["csv"] = str(csv)
        if trace is not None and plot is not None:
            from backhand.report.plots import trace_plot

            trace_plot(trace, y_column, y_label, str(staged.path(plot)), title=f"backhand experiment {args.experiment}")
            written["plot"] = str(plot)
    if written:
        result["written"] = written
    emit(result, args.json)
    return 0


def _plate(args) -> int:
    from backhand.simulation import experiments as rigs

    _destinations(args)
    return _finish(args, rigs.plate(args.speed, args.ball, overrides=_overrides(args)), "ball force (N)",
                   "ball_force_n")


def _stringbed(args) -> int:
    _destinations(args)
    impact = _impact(args)
    _check_racket(args)
    from backhand.simulation import experiments as rigs

    result = rigs.stringbed_impact(args.racket, impact, args.speed, hold=args.hold, overrides=_overrides(args))
    return _finish(args, result, "ball force (N)", "ball_force_n")


def _oblique(args) -> int:
    _destinations(args)
    impact = _impact(args)
    _check_racket(args)
    from backhand.simulation import experiments as rigs

    result = rigs.stringbed_impact(args.racket, impact, args.speed, args.angle, args.plane, overrides=_overrides(args))
    return _finish(args, result, "ball force (N)", "ball_force_n")


def _static(args) -> int:
    impact = _impact(args)
    _check_racket(args)
    from backhand.cli.output import emit
    from backhand.simulation import experiments as rigs

    emit(rigs.static_load(args.racket, impact, args.mass, overrides=_overrides(args)), args.json)
    return 0


def _frame_modes(args) -> int:
    _destinations(args)
    _check_racket(args)
    from backhand.presets.racket import load_racket, split_overrides
    from backhand.simulation import experiments as rigs

    overrides = _overrides(args)
    racket_overrides, _ = split_overrides(overrides)
    result = rigs.frame_linear_modes(args.racket, racket_overrides)
    result["analytic_two_body"] = rigs.two_body_modes(load_racket(args.racket, racket_overrides))
    traces = {}
    for mode in ("out_of_plane", "in_plane"):
        hammer = rigs.hammer_test(args.racket, mode, overrides=racket_overrides)
        traces[mode] = hammer.pop("trace")
        result[f"hammer_{mode}"] = hammer
    trace = traces["out_of_plane"].rename(columns={"acceleration_m_s2": "out_of_plane_acceleration_m_s2"})
    trace["in_plane_acceleration_m_s2"] = traces["in_plane"]["acceleration_m_s2"].to_numpy()
    result["trace"] = trace
    return _finish(args, result, "handle acceleration (m/s²)",
                   ["out_of_plane_acceleration_m_s2", "in_plane_acceleration_m_s2"])

