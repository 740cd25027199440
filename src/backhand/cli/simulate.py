"""``backhand simulate``: the full backhand for one trial."""

from __future__ import annotations

import math
import sys

from backhand.cli import checks

REQUIRED_KEYS = ("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n", "contact_time_ms", "ball_speed_out_m_s",
                 "peak_grip_hypothenar_n", "peak_grip_thenar_n")


def register(subparsers) -> None:
    sim = subparsers.add_parser("simulate", help="the full backhand: ball impact to 50 ms after, elbow loads")
    checks.trial_arguments(sim, required=True)
    sim.add_argument("--racket", help="racket preset or .toml file (default: the trial's)")
    checks.impact_arguments(sim)
    sim.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="override a parameter by path, e.g. racket.stringbed.initial_tension_n=813.1")
    sim.add_argument("--arm", help=checks.ARM_HELP)
    sim.add_argument("--end-ms", type=float, default=50.0, help="simulated time after impact (default 50)")
    sim.add_argument("--sample-ms", type=float, default=0.5, help="output interval (default 0.5, as chapter 6)")
    sim.add_argument("--rtol", type=float, default=1e-7, help="relative tolerance (listing RELERR 1e-7)")
    sim.add_argument("--atol", type=float, default=1e-8, help="absolute tolerance (listing ABSERR 1e-8)")
    sim.add_argument("--out", metavar="DIR", help="write report.html, the time series (CSV, Parquet, NetCDF), the "
                     "summary (JSON) and the figures here")
    sim.add_argument("--ensemble", type=int, metavar="N",
                     help="also run N plausible reconstructions of the trial's motion and report each loading "
                          "measure's 5, 50, 95 %% values (mpst_range_nm, ...)")
    sim.add_argument("--seed", type=int, default=0, help="random seed of --ensemble (default 0)")
    sim.add_argument("--signs", choices=("chain", "thesis"), default="chain",
                     help="sign of the pronation-supination torques: chain (supination positive, default) or "
                          "thesis (section 3.4.2: pronation positive, as its negative MPST values)")
    sim.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    sim.set_defaults(handler=_simulate)


ARM_KEYS = ("forced_wrist_flexion_deg", "wrist_flexion_at_impact_deg", "wrist_flexion_at_30ms_deg",
            "grip_force_at_impact_n")  # with the torque-driven arm, beside the loads
TENDON_KEYS = ("ecrb_peak_force_n", "ecrb_peak_tendon_strain_percent", "ecrb_peak_lengthening_velocity_m_s",
               "ecrb_eccentric_work_j")  # with the muscles


def summary_lines(summary: dict, thesis: dict | None) -> list[str]:
    """The terminal's summary, as the report's first table: each measure in words with its unit,
    the thesis's value where one exists, and its sign convention."""
    from backhand.report.labels import summary_label
    from backhand.report.sections import LOADING, convention

    signs = {key: senses[convention(summary)] for key, _, _, senses in LOADING}
    keys = (REQUIRED_KEYS + (ARM_KEYS if summary.get("arm") == "torque-driven" else ())
            + tuple(k for k in TENDON_KEYS if k in summary))
    lines = []
    for key in keys:
        name, unit = summary_label(key)
        value = summary.get(key)
        shown = (f"{value:.4g} {unit}".rstrip() if isinstance(value, int | float) and math.isfinite(value)
                 else "undefined")
        theirs = (thesis or {}).get(key, {}).get("thesis simulation")
        beside = [f"thesis {theirs:.4g}"] if theirs is not None else []
        beside += [signs[key]] if key in signs else []
        lines.append(f"  {name} ({key}): {shown}" + (f"  [{'; '.join(beside)}]" if beside else ""))
    return lines


def _simulate(args) -> int:
    from backhand.cli.destinations import check_folder
    from backhand.errors import InputError
    from backhand.presets import parse_assignments
    from backhand.simulation.setup import prepare

    for name in ("rtol", "atol"):
        value = getattr(args, name)
        if not (math.isfinite(value) and 0 < value < 1e-2):
            raise InputError(f"--{name}", f"{value:g} is not a usable tolerance", "give a value in (0, 0.01)")
    # The trial itself checks 0 < dt <= 5 ms; a step under a microsecond would only fill memory
    # (the stringbed's fastest mode is about 0.1 ms).
    if math.isfinite(args.sample_ms) and 0 < args.sample_ms < 1e-3:
        raise InputError("--sample-ms", f"{args.sample_ms:g} ms is finer than any output needs",
                         "give 0.001 to 5 ms (0.5 as chapter 6)")

    checks.seed(args.seed)
    checks.bounded("--ensemble", args.ensemble, 1, 1000, "an ensemble size")
    out = check_folder("--out", args.out)  # before the run: a bad folder must not cost it
    overrides = parse_assignments(args.set) | checks.arm(args.arm)
    trial = checks.load_trial_arg(args)
    subject = checks.subject_arg(args, trial)
    if args.ensemble is not None and not trial.reconstructed:
        raise InputError("--ensemble", "this trial's motion is measured, not reconstructed",
                         "run --ensemble on a reconstructed trial")
    if args.ensemble is not None:
        from backhand.simulation.ensemble import refuse_player_level

        refuse_player_level(overrides)  # before the run, not after it
    run = dict(racket=args.racket, point=args.point, impact_mm=args.impact_mm, overrides=overrides,
               end_ms=args.end_ms, sample_ms=args.sample_ms, rtol=args.rtol, atol=args.atol, subject=subject)
    # Every input checked (racket, ball, --set paths and values, the impact place, the time window)
    # before the model's modules (sympy, scipy, pandas) are imported: a bad value is refused at once.
    # simulate_trial prepares the same again, in milliseconds.
    prepare(trial, **run)
    from backhand.cli.output import emit
    from backhand.simulation.summary import trial_warnings
    from backhand.simulation.trial import in_sign_convention, simulate_trial

    result = simulate_trial(trial, **run)
    summary = dict(result.summary)
    if args.ensemble is not None:
        from backhand.simulation.ensemble import run_ensemble

        summary.update(run_ensemble(trial, args.ensemble, args.seed, progress=True, **run))
    summary = in_sign_convention(summary, args.signs)
    if out is not None:
        from backhand.report.run_folder import write_outputs

        summary["outputs"] = write_outputs(result, out, overrides, summary=summary)
    kind = "RECONSTRUCTED" if summary["reconstructed"] else "measured"
    where = (f"impact {summary['impact_mm'][0]:g},{summary['impact_mm'][1]:g} mm from the centre"
             if summary.get("impact_mm") else f"point {summary['point']}")
    for warning in summary.get("warnings", []):  # a user's trial: what it borrowed, what its capture lacks
        if warning in trial_warnings(trial):
            print(f"backhand: warning: {warning}", file=sys.stderr)
    from backhand.report.html import thesis_values

    thesis = thesis_values(trial.number) if trial.bundled else None
    text = "\n".join([f"trial {trial.label} ({kind} motion), racket {summary['racket']}, "
                      + where + f"; {summary.get('arm', 'angle-driven')} arm"] + summary_lines(summary, thesis)
                     + [f"  {k} (5, 50, 95 %): " + ", ".join(f"{v:.4g}" for v in summary[k])
                        for k in ("mpst_range_nm", "mijf_range_n", "mfet_range_nm", "mwmf_range_n") if k in summary])
    emit(summary, args.json, text)
    return 0

