"""``backhand identify ...``: parameters from measurements, as chapters 4 and 5 did."""

from __future__ import annotations

from pathlib import Path

from backhand.cli import checks

DEFAULT_METHOD = "lsq"  # chosen by measurement: docs/identification.md, "SA against the modern methods"


def _optimiser_args(parser, default_evaluations: int) -> None:
    parser.add_argument("--method", choices=("sa", "lsq", "de"), default=DEFAULT_METHOD,
                        help="sa: Corana simulated annealing, as the thesis; lsq: least squares with multi-start "
                             "(default); de: differential evolution")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0): same seed, same answer")
    parser.add_argument("--max-evaluations", type=int, default=default_evaluations,
                        help=f"model evaluations at most (default {default_evaluations})")
    parser.add_argument("--checkpoint", metavar="DIR",
                        help="journal every evaluation here; the same command resumes after a kill")
    parser.add_argument("--sa-temperature", type=float, help="SA start temperature (default: the start score)")


def _output_args(parser, what: str) -> None:
    parser.add_argument("--out", metavar="FILE.toml", help=f"write the identified {what} preset here "
                                                           "(default: ./identified-<name>.toml)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on standard error")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")


def register(subparsers) -> None:
    evaluate = subparsers.add_parser("evaluate", help="score a simulation against a performance: S_MOD (6.2.2)")
    checks.trial_arguments(evaluate, required=True)
    evaluate.add_argument("--performance", required=True, metavar="FILE",
                          help="CSV: time_s, racket_point_x_m, _y_m, _z_m, hand_racket_angle_1_rad, _2_rad, _3_rad")
    evaluate.add_argument("--contact-time-ms", type=float, help="measured contact time (default: the trial file's)")
    evaluate.add_argument("--ball-speed-out-m-s", type=float,
                          help="measured outbound ball speed (default: the trial file's)")
    evaluate.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="as simulate --set")
    evaluate.add_argument("--arm", help=checks.ARM_HELP)
    evaluate.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    evaluate.set_defaults(handler=_evaluate)

    identify = subparsers.add_parser("identify", help="identify model parameters from measurements (chapters 4, 5)")
    kinds = identify.add_subparsers(dest="procedure", required=True, parser_class=type(identify))

    stringbed = kinds.add_parser("stringbed", help="stringbed parameters from clamped-racket CORs (5.6.2)")
    stringbed.add_argument("--racket", required=True, help="racket preset or .toml file (start values, frame)")
    stringbed.add_argument("--cor", required=True, metavar="FILE",
                           help="CSV: row, column, speed_in_m_s, cor (one row per impact or per mean)")
    stringbed.add_argument("--static", metavar="FILE", help="CSV: row, column, mass_kg, deflection_mm (scored, "
                                                             "not fitted: Table 5.21)")
    stringbed.add_argument("--free", default="all", metavar="PATHS|all",
                           help="comma-separated parameter paths to vary (default all = ST0, KS1-4, K5-10)")
    _optimiser_args(stringbed, 2000)
    _output_args(stringbed, "racket")
    stringbed.set_defaults(handler=_stringbed)

    frame = kinds.add_parser("frame", help="frame torsional stiffness and damping from a hammer-test trace (5.4.2)")
    frame.add_argument("--racket", required=True, help="racket preset or .toml file")
    frame.add_argument("--trace", required=True, metavar="FILE", help="CSV: time_s, acceleration_m_s2")
    frame.add_argument("--plane", required=True, choices=("out", "in"), help="bending mode: out of or in the face")
    frame.add_argument("--peak-force-n", type=float, default=50.0, help="hammer peak force, N (default 50)")
    frame.add_argument("--pulse-ms", type=float, default=0.5, help="hammer pulse length, ms (default 0.5)")
    _optimiser_args(frame, 300)
    _output_args(frame, "racket")
    frame.set_defaults(handler=_frame)

    ball = kinds.add_parser("ball", help="ball contact stiffness and damping laws from force-plate traces (5.5.1)")
    ball.add_argument("--traces", required=True, metavar="FILE", help="CSV: speed_in_m_s, time_s, force_n")
    ball.add_argument("--ball", default="pro-penn-titanium", help="ball preset the identified laws go into")
    _optimiser_args(ball, 300)
    _output_args(ball, "ball")
    ball.set_defaults(handler=_ball)

    grip = kinds.add_parser("grip", help="the eight grip parameters of a trial from racket kinematics (4.5.2)")
    checks.trial_arguments(grip, required=True)
    grip.add_argument("--performance", required=True, metavar="FILE",
                      help="CSV: time_s, racket_point_x_m, _y_m, _z_m, hand_racket_angle_1_rad, _2_rad, _3_rad")
    grip.add_argument("--ball-speed-out-m-s", type=float, help="outbound ball speed for the penalty (4.5.2)")
    _optimiser_args(grip, 400)
    grip.add_argument("--no-progress", action="store_true", help="no progress bar on standard error")
    grip.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    grip.set_defaults(handler=_grip)

    friction = kinds.add_parser("friction", help="stringbed friction coefficients from oblique impacts (5.5.2)")
    friction.add_argument("--racket", required=True, help="racket preset or .toml file")
    friction.add_argument("--angles", required=True, metavar="FILE",
                          help="CSV: row, column, speed_in_m_s, angle_in_deg, rebound_deg")
    friction.add_argument("--plane", choices=("longitudinal", "lateral"), default="longitudinal",
                          help="plane of the inbound velocity (default longitudinal)")
    _optimiser_args(friction, 500)
    _output_args(friction, "racket")
    friction.set_defaults(handler=_friction)


def _sa_settings(args):
    from backhand.errors import InputError
    from backhand.identification.optimise import SASettings

    checks.seed(args.seed)  # every handler reads its optimiser settings first
    checks.bounded("--max-evaluations", args.max_evaluations, 1, 10_000_000, "an evaluation budget")
    if args.sa_temperature is None:
        return None
    if not 0 < args.sa_temperature <= 1e6:  # scores are percentages: a million is far above any start
        raise InputError("--sa-temperature", f"{args.sa_temperature:g} is not a temperature", "give (0, 1e6]")
    return SASettings(t0=args.sa_temperature)


def _preset_path(args, name: str) -> Path:
    return Path(args.out) if args.out else Path(f"identified-{Path(name).stem}.toml")


def _stringbed(args) -> int:
    from backhand.cli.output import emit
    from backhand.identification import stringbed as sb

    cor = sb.read_cor(args.cor)
    static = sb.read_static(args.static) if args.static else None
    free = "all" if args.free.strip() == "all" else [p.strip() for p in args.free.split(",") if p.strip()]
    fit = sb.identify_stringbed(args.racket, cor, static, free, method=args.method, seed=args.seed,
                                max_evaluations=args.max_evaluations, checkpoint=args.checkpoint,
                                progress=not args.no_progress, sa=_sa_settings(args))
    summary = fit.summary()
    path = _write_racket(args, "stringbed", args.cor, fit.result.parameters, f"score {fit.score_percent:.2f} %, 5.6.2")
    summary["preset_file"] = path
    lines = [f"{k} = {v:.6g}" for k, v in summary["parameters"].items()]
    lines.append(f"score {summary['score_percent']:.3f} % over {len(cor)} COR rows"
                 + (f", static {summary['static_score_percent']:.2f} %" if static is not None else ""))
    lines.append(f"{summary['evaluations']} evaluations ({args.method}, seed {args.seed}) in {summary['wall_s']:.1f} s;"
                 f" preset written to {path}")
    emit(summary, args.json, "\n".join(lines))
    return 0


def _write_racket(args, procedure: str, data: str, parameters: dict, score: str) -> str:
    from backhand.identification.presets import write_preset
    from backhand.presets.racket import load_racket

    base = load_racket(args.racket)
    path = _preset_path(args, f"{base.name}-{procedure}")
    source = f"identified by backhand identify {procedure} from {Path(data).name} ({args.method}, {score})"
    write_preset(path, base, {k.removeprefix("racket."): v for k, v in parameters.items()}, source, path.stem,
                 f"{base.description or base.name}, {procedure} identified from {Path(data).name}")
    return str(path)


def _frame(args) -> int:
    from backhand.cli.output import emit
    from backhand.errors import InputError
    from backhand.identification import frame

    if not (0 < args.peak_force_n <= 1e4 and 0 < args.pulse_ms <= 10):
        raise InputError("--peak-force-n", "the hammer pulse must have a positive force and a length up to 10 ms")
    time_s, acc = frame.read_trace(args.trace)
    result = frame.identify_frame(args.racket, args.plane, time_s, acc, method=args.method, seed=args.seed,
                                  max_evaluations=args.max_evaluations, checkpoint=args.checkpoint,
                                  progress=not args.no_progress, sa=_sa_settings(args),
                                  peak_force_n=args.peak_force_n, pulse_s=args.pulse_ms * 1e-3)
    summary = {"procedure": "frame", "racket": args.racket, "plane": args.plane, "parameters": result.parameters,
               "rms_percent": result.score, "evaluations": result.evaluations,
               "evaluations_replayed": result.evaluations_replayed, "method": result.method, "seed": result.seed,
               "wall_s": result.wall_s, "stopped_by": result.stopped_by}
    summary["preset_file"] = _write_racket(args, "frame", args.trace, result.parameters,
                                           f"RMS {result.score:.2f} % of the peak, 5.4.2")
    emit(summary, args.json)
    return 0


def _friction(args) -> int:
    from backhand.cli.output import emit
    from backhand.identification import friction

    table = friction.read_angles(args.angles)
    fit = friction.identify_friction(args.racket, table, args.plane, method=args.method, seed=args.seed,
                                     max_evaluations=args.max_evaluations, checkpoint=args.checkpoint,
                                     progress=not args.no_progress, sa=_sa_settings(args))
    summary = fit.summary()
    summary["preset_file"] = _write_racket(args, "friction", args.angles, fit.result.parameters,
                                           f"score {fit.result.score:.2f} %, 5.5.2")
    lines = [f"{k} = {v:.4g}" for k, v in summary["parameters"].items()]
    lines.append(f"score {summary['score_percent']:.2f} % over {len(table)} rows; preset {summary['preset_file']}")
    emit(summary, args.json, "\n".join(lines))
    return 0


def _ball(args) -> int:
    from backhand.cli.output import emit
    from backhand.identification import ball
    from backhand.identification.presets import write_preset
    from backhand.presets.ball import load_ball

    traces = ball.read_traces(args.traces)
    fit = ball.identify_ball(traces, args.ball, method=args.method, seed=args.seed,
                             max_evaluations=args.max_evaluations, checkpoint=args.checkpoint,
                             progress=not args.no_progress, sa=_sa_settings(args))
    summary = fit.summary()
    base = load_ball(args.ball)
    path = write_preset(_preset_path(args, base.name), base,
                        {k.removeprefix("ball."): v for k, v in fit.parameters.items()},
                        f"identified from {Path(args.traces).name} by backhand identify ball (5.5.1, Table 5.9)",
                        f"{base.name}-identified", f"{base.name} with contact laws identified from force-plate traces")
    summary["preset_file"] = str(path)
    lines = [f"{r['speed_in_m_s']:g} m/s: k {r['stiffness_n_m']:.0f} N/m, c {r['damping_ns_m']:.2f} N s/m, "
             f"contact {r['contact_time_ms']:.2f} ms, RMS {r['rms_percent']:.2f} %" for r in summary["per_trace"]]
    lines += [f"{k} = {v:.6g}" for k, v in summary["parameters"].items()] + [f"preset written to {path}"]
    emit(summary, args.json, "\n".join(lines))
    return 0


def _evaluate(args) -> int:
    import math

    import numpy as np

    from backhand.cli.output import emit
    from backhand.errors import InputError
    from backhand.identification.data import read_performance
    from backhand.presets import parse_assignments
    from backhand.simulation.s_mod_score import s_mod
    from backhand.simulation.trial import simulate_trial

    for option, value in (("--contact-time-ms", args.contact_time_ms),
                          ("--ball-speed-out-m-s", args.ball_speed_out_m_s)):
        if value is not None and not (math.isfinite(value) and 0 < value <= 100):
            raise InputError(option, f"{value:g} is not a measured value", "give a positive value up to 100")
    performance = read_performance(args.performance)
    trial = checks.load_trial_arg(args)
    result = simulate_trial(trial, overrides=parse_assignments(args.set) | checks.arm(args.arm),
                            subject=checks.subject_arg(args, trial))
    measured_contact = args.contact_time_ms if args.contact_time_ms is not None else trial.contact_time_ms
    measured_speed = (args.ball_speed_out_m_s if args.ball_speed_out_m_s is not None
                      else float(np.linalg.norm(trial.ball_outbound_velocity_m_s)))
    s = result.summary
    score = s_mod(result.racket_kinematics, performance, (s.get("contact_time_ms"), measured_contact),
                  (s.get("ball_speed_out_m_s"), measured_speed))
    out = {"trial": trial.ref, "reconstructed": trial.reconstructed, "borrowed": trial.borrowed, **score,
           "simulated": {"contact_time_ms": s.get("contact_time_ms"),
                         "ball_speed_out_m_s": s.get("ball_speed_out_m_s")},
           "measured": {"contact_time_ms": measured_contact, "ball_speed_out_m_s": measured_speed}}
    lines = [f"S_MOD {score['s_mod_percent']:.3f} %"] + [f"  {k}: {v:.4g}" for k, v in score["components"].items()]
    emit(out, args.json, "\n".join(lines))
    return 0


def _grip(args) -> int:
    import math

    from backhand.cli.output import emit
    from backhand.errors import InputError
    from backhand.identification import grip
    from backhand.identification.data import read_performance

    limit = args.ball_speed_out_m_s
    if limit is not None and not (math.isfinite(limit) and 0 < limit <= 100):
        raise InputError("--ball-speed-out-m-s", f"{limit:g} is not a ball speed", "give (0, 100] m/s")
    sa = _sa_settings(args)  # every option checked before the file is read
    measured = read_performance(args.performance)
    trial = checks.load_trial_arg(args)
    fit = grip.identify_grip(trial, measured, limit, method=args.method, seed=args.seed,
                             subject=checks.subject_arg(args, trial),
                             max_evaluations=args.max_evaluations, checkpoint=args.checkpoint,
                             progress=not args.no_progress, sa=sa)
    summary = fit.summary()
    lines = [f"{k} = {v:.6g}" for k, v in summary["parameters"].items()]
    lines.append(f"S_GRIP {summary['s_grip_percent']:.3f} % after {summary['evaluations']} evaluations "
                 f"({args.method}); use them with simulate --set")
    emit(summary, args.json, "\n".join(lines))
    return 0
