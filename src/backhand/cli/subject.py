"""``backhand subject``: the player's inertia, body composition and strength.

Without options each command describes the thesis's subject (Glynn 2007, Appendix 5 and
Tables 4.2, 4.4-4.6, 4.10-4.12); ``--measurements``, ``--skinfolds`` and ``--preset`` take a
bundled name or a path to a TOML file in the same format.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import asdict

from backhand.cli.output import emit
from backhand.player.composition import body_composition, load_skinfolds
from backhand.player.inertia import SHOULDER_OFFSET_M, GripGeometry, SegmentInertia, segment_inertia
from backhand.player.measurements import load_measurements
from backhand.player.strength import MOVEMENTS, load_strength, max_voluntary_torque, movement_key
from backhand.presets import Spec

_SEGMENTS = ("upper_arm", "forearm", "hand")


def register(subparsers) -> None:
    subject = subparsers.add_parser("subject", help="the player's inertia, body composition and strength",
                                    description="The player's inertia, body composition and strength "
                                                "(Glynn 2007, 4.3-4.6).")
    commands = subject.add_subparsers(dest="subject_command", required=True)

    inertia = commands.add_parser("inertia", help="segment inertia from Yeadon's model (Table 4.2)")
    _measurement_options(inertia)
    inertia.add_argument("--shoulder-offset-m", type=float, default=SHOULDER_OFFSET_M,
                         help="lengthen the upper arm by this motion-capture offset (default 0.049, 4.3.3)")
    inertia.add_argument("--handle-radius-m", type=float, default=GripGeometry.handle_radius_m,
                         help="racket handle radius inside the gripping hand (default %(default)s)")
    inertia.add_argument("--json", action="store_true", help="print one JSON object")
    inertia.set_defaults(handler=_inertia)

    composition = commands.add_parser("composition",
                                      help="body fat, fixed and wobbling masses (Tables 4.4-4.6)")
    composition.add_argument("--skinfolds", metavar="FILE", default=None,
                             help="skinfold file or bundled name (default: glynn-2007-skinfolds)")
    _measurement_options(composition)
    composition.add_argument("--json", action="store_true", help="print one JSON object")
    composition.set_defaults(handler=_composition)

    strength = commands.add_parser("strength", help="maximum voluntary joint torque (Tables 4.10-4.12)")
    strength.add_argument("--joint", required=True, choices=sorted(MOVEMENTS))
    strength.add_argument("--movement", required=True,
                          help="e.g. flexion, extension, pronation, supination, radial_deviation, "
                               "horizontal_adduction, internal_rotation")
    strength.add_argument("--angle-rad", type=float, default=None,
                          help="joint angle (default: the movement's optimum angle)")
    strength.add_argument("--velocity-rad-s", type=float, default=0.0,
                          help="angular velocity, positive = concentric for the movement (default 0)")
    strength.add_argument("--preset", default=None, help="strength preset name or file (default: glynn-2007)")
    strength.add_argument("--json", action="store_true", help="print one JSON object")
    strength.set_defaults(handler=_strength)


def _measurement_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--measurements", metavar="FILE", default=None,
                        help="anthropometry file or bundled name, in mm (default: glynn-2007, Appendix 5)")
    parser.add_argument("--weight-n", type=float, default=None,
                        help="body weight in N (default: the file's, 740.7 N for the thesis subject)")


def _segment_table(result: dict, rows: tuple[str, ...]) -> str:
    lines = [f"{'segment':<18}{'mass kg':>9}{'COM m':>9}{'length m':>10}{'Ix kgm2':>11}{'Iy kgm2':>11}"
             f"{'Iz kgm2':>11}"]
    for name in rows:
        s = result[name]
        ix, iy, iz = s["inertia_kgm2"]
        lines.append(f"{name:<18}{s['mass_kg']:>9.4f}{s['com_from_proximal_m']:>9.4f}{s['length_m']:>10.4f}"
                     f"{ix:>11.5f}{iy:>11.5f}{iz:>11.5f}")
    return "\n".join(lines)


# Option ranges: the motion-capture offset of 4.3.3 is 0.049 m (a marker's distance from the joint
# centre, so well under 0.2 m); a racket handle is about 0.013-0.02 m in radius.
_OFFSET_M = Spec("nonnegative", "m", maximum=0.2)
_HANDLE_RADIUS_M = Spec("positive", "m", maximum=0.05)
# A joint angle beyond a full turn either way, or a speed beyond 100 rad/s (the fastest limb
# segments of a serve reach about 40 rad/s), is a slip of units (degrees, rpm).
_ANGLE_RAD = Spec("real", "rad", minimum=-2 * math.pi, maximum=2 * math.pi)
_VELOCITY_RAD_S = Spec("real", "rad/s", minimum=-100.0, maximum=100.0)


def _inertia(args) -> int:
    _OFFSET_M.check("--shoulder-offset-m", args.shoulder_offset_m)
    _HANDLE_RADIUS_M.check("--handle-radius-m", args.handle_radius_m)
    body = load_measurements(args.measurements)
    segments = segment_inertia(body, weight_n=args.weight_n, shoulder_offset_m=args.shoulder_offset_m,
                               grip=GripGeometry(handle_radius_m=args.handle_radius_m))
    result = {key: value.as_dict() if isinstance(value, SegmentInertia) else value
              for key, value in segments.items()}
    result = {"subject": body.name, "source": body.origin, **result}
    text = "\n".join([
        f"subject {body.name}: body mass {result['body_mass_kg']:.2f} kg, "
        f"densities x {result['density_scale']:.4f} (Chandler et al. 1975, scaled to the body mass)",
        _segment_table(result, (*_SEGMENTS, "torso", "yeadon_upper_arm")),
        "COM from the proximal joint; I about the COM: lateral, frontal, longitudinal "
        "(hand: first about the handle axis).",
    ])
    emit(result, args.json, text)
    return 0


def _composition(args) -> int:
    body = load_measurements(args.measurements)
    segments = segment_inertia(body, weight_n=args.weight_n)
    skinfolds = load_skinfolds(args.skinfolds)
    result = {"subject": body.name, "skinfolds": skinfolds.name, **body_composition(skinfolds, segments)}
    lines = [f"sum of seven skinfolds {result['sum_of_skinfolds_mm']:.1f} mm; body density "
             f"{result['body_density_g_cm3']:.4f} g/cm3 (Balady {result['body_density_balady_g_cm3']:.4f}, "
             f"Withers {result['body_density_withers_g_cm3']:.4f}); "
             f"body fat {result['body_fat_percent']:.2f} %",
             f"{'':<24}{'upper_arm':>12}{'forearm':>12}"]
    rows = (("m_f (kg)", "fixed_mass_kg", None), ("m_w (kg)", "wobbling_mass_kg", None),
            ("I_fx/I_fy (kgm2)", "fixed_inertia_kgm2", 0), ("I_wx (kgm2)", "wobbling_inertia_kgm2", 0),
            ("I_wy (kgm2)", "wobbling_inertia_kgm2", 1), ("I_fz (kgm2)", "fixed_inertia_kgm2", 2),
            ("I_wz (kgm2)", "wobbling_inertia_kgm2", 2), ("x_f (m)", "fixed_com_m", None),
            ("x_w (m)", "wobbling_com_m", None), ("L (m)", "length_m", None),
            ("r (m)", "fixed_radius_m", None))
    for label, key, index in rows:
        values = [result[s][key] if index is None else result[s][key][index]
                  for s in ("upper_arm", "forearm")]
        lines.append(f"{label:<24}" + "".join(f"{v:>12.5f}" for v in values))
    emit(result, args.json, "\n".join(lines))
    return 0


def _strength(args) -> int:
    joint, movement = movement_key(args.joint, args.movement)
    parameters = load_strength(args.preset)[joint][movement]
    angle = parameters.theta_opt_rad if args.angle_rad is None else args.angle_rad
    _ANGLE_RAD.check("--angle-rad", angle)
    _VELOCITY_RAD_S.check("--velocity-rad-s", args.velocity_rad_s)
    torque = float(max_voluntary_torque(parameters, angle, args.velocity_rad_s))
    result = {"joint": joint, "movement": movement, "angle_rad": angle, "velocity_rad_s": args.velocity_rad_s,
              "max_torque_nm": torque, "parameters": asdict(parameters)}
    text = (f"{joint} {movement}: maximum voluntary torque {torque:.2f} N m at {angle:.3f} rad, "
            f"{args.velocity_rad_s:.3f} rad/s")
    emit(result, args.json, text)
    return 0
