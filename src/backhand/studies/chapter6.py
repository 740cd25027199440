"""The chapter 6 runs: the six trials and the sensitivity studies, beside the thesis's tables.

``backhand study chapter6 [--json]`` runs them (a few seconds) and prints Markdown tables with
the thesis's values in the ``thesis_*`` columns. The trials' joint motions are RECONSTRUCTED
(docs/trials.md), so the comparison tests the model's behaviour, not a replay of the
measured performances.

Every trial row (and every impact-point row) also carries the strength check of 6.2.5: the joint
movement whose net torque came closest to (or furthest past) the subject's maximum voluntary
torque, and how many movements went past it. With ``ensemble=N`` the trials and impact-point
rows gain each loading measure's 5 %, 50 % and 95 % values over N plausible reconstructions of
the motion (:mod:`backhand.simulation.ensemble`) and whether the thesis's value lies inside.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

from backhand.errors import InputError
from backhand.presets.racket import load_racket
from backhand.simulation.trial import simulate_trial

MEASURES = ("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n")
EARLY = ("mfet_first_15ms_nm", "mpst_first_15ms_nm", "mijf_first_15ms_n")

# Table 6.1 (ball speed and contact time: performance, simulation) and Tables 6.4, 6.6-6.8.
THESIS_TRIALS = {
    1: {"speed": (34.13, 33.92), "contact": (4.2, 4.2), "loads": (-71.1, -40.6, 173.0, -80.9)},
    8: {"speed": (26.26, 27.30), "contact": (3.8, 3.7), "loads": (-80.2, -39.0, 212.6, -88.9)},
    24: {"speed": (30.13, 34.13), "contact": (4.0, 4.0), "loads": (-74.1, -35.8, 180.0, -75.4)},
    31: {"speed": (33.33, 33.24), "contact": (4.0, 4.1), "loads": (-81.6, -34.8, 178.0, -98.3)},
    36: {"speed": (31.55, 29.19), "contact": (4.0, 4.0), "loads": (-75.2, -44.9, 186.4, -77.8)},
    56: {"speed": (27.89, 28.16), "contact": (4.0, 4.0), "loads": (-78.2, -42.2, 188.9, -70.3)},
}
# Table 6.9 (trial 36). Fig. 6.10's points are not in the text: 1 is the centre, 2 lies on the
# long axis nearer the tip, 3 and 4 off the axis (3 further from the butt); our reading below.
THESIS_POINTS = {"0,0": (1, (-75.2, -44.9, 186.4, -77.8)), "1,0": (2, (-89.6, -45.4, 207.0, -77.8)),
                 "1,1": (3, (-85.2, -54.7, 203.0, -77.8)), "0,1": (4, (-77.4, -53.9, 199.0, -77.8))}
# Tables 6.10 and 6.11 (trial 8): MFET, MPST, MIJF.
THESIS_TRIAL8 = {
    "no perturbation": (-80.2, -39.0, 212.6),
    "in plane frame stiffness x 2": (-81.1, -38.8, 215.0),
    "out of plane frame stiffness x 2": (-85.3, -36.8, 227.5),
    "in plane frame damping x 2": (-78.8, -38.9, 212.6),
    "out of plane frame damping x 2": (-79.4, -39.1, 190.6),
    "LM Prestige frame inertia": (-78.4, -39.5, 224.5),
}
# Table 6.13 (6.4.8; trial 8, the trial 6.4.2 says the sensitivity runs use): the grip runs
# and their max / average resultant net force at the hypothenar and thenar eminences, 0-50 ms.
GRIP_MEASURES = ("peak_grip_hypothenar_n", "mean_grip_hypothenar_n", "peak_grip_thenar_n", "mean_grip_thenar_n")
THESIS_GRIP = {
    "no additional force term": ({"options.grip_initial_forces": False}, (1022.4, 232.8, 907.3, 223.1)),
    "ramp time = 10 ms": ({"grip.ramp_s": 0.010}, (968.5, 232.1, 868.0, 221.2)),
    "ramp time = 20 ms": ({"grip.ramp_s": 0.020}, (974.6, 235.2, 868.0, 223.2)),
}
# Table 6.12 (trial 8): ST0 -> ball speed out, contact time, MFET, MPST, MIJF.
THESIS_TENSION = {735.8: (27.30, 3.8, -80.2, -39.0, 212.6), 813.1: (27.28, 3.7, -80.9, -39.9, 221.5),
                  890.4: (27.22, 3.6, -81.9, -40.1, 229.1), 967.7: (27.21, 3.5, -83.2, -41.9, 232.4)}


Progress = Callable[[str], None]


def _round(summary: dict, keys) -> dict:
    return {k: round(summary[k], 2) for k in keys}


def _thesis(keys, values) -> dict:
    return {f"thesis_{k}": v for k, v in zip(keys, values, strict=True)}


def _quiet(label: str) -> None:
    pass


# -- the strength check beside each row (6.2.5) ----------------------------------------------------

def strength_columns(summary: dict) -> dict:
    """The worst entry of the summary's ``torque_limit_violations`` (largest ``peak_ratio``; a
    null ratio, torque demanded where the subject has no strength, counts as the worst) and the
    number of movements over their limit. Shoulder ratios are lower bounds (strength_check)."""
    entries = summary["torque_limit_violations"]
    rank = lambda e: math.inf if e["peak_ratio"] is None else e["peak_ratio"]  # noqa: E731
    worst = max(entries, key=rank)
    ratio = worst["peak_ratio"]
    return {"worst_strength_movement": f"{worst['joint']} {worst['movement'].replace('_', ' ')}",
            "worst_strength_ratio": None if ratio is None else round(ratio, 2),
            "worst_strength_time_ms": worst["time_ms"],
            "movements_over_limit": len(summary["torque_limits_exceeded"])}


# -- ensemble ranges --------------------------------------------------------------------------------

def ensemble_key(measure: str, percentile: int) -> str:
    """Column of one percentile: ``mijf_p5_n``; for the signed peaks the magnitude's, ``abs_mpst_p5_nm``."""
    name, unit = measure.rsplit("_", 1)
    return f"{name}_p{percentile}_{unit}" if measure == "mijf_n" else f"abs_{name}_p{percentile}_{unit}"


def inside_key(measure: str) -> str:
    return f"thesis_in_range_{measure.rsplit('_', 1)[0]}"


ENSEMBLE_NOTE = ("p5, p50, p95 over the ensemble's members; MFET, MPST and MWMF as magnitudes |x| (their "
                 "signs are axis conventions and members peak with either sign), MIJF as it is (a magnitude); "
                 "thesis_in_range_*: the thesis's value (its magnitude for MFET, MPST, MWMF) lies in [p5, p95]")


_MEMBERS: dict[tuple[int, int, int], list] = {}  # (trial, size, seed) -> ensemble members, for this process


def _simulate(number: int, arm: str, point: str | None = None, overrides: dict | None = None):
    """One run of the study with the chosen arm (``options.arm``)."""
    return simulate_trial(number, point=point, overrides={**(overrides or {}), "options.arm": arm}).summary


def ensemble_columns(trial: int, point: str | None, thesis: Iterable[float], members: int, seed: int,
                     arm: str = "angle-driven") -> dict:
    """Each loading measure's [p5, p50, p95] over ``members`` plausible reconstructions of the
    trial's motion (struck at ``point``), and whether the thesis's value lies in [p5, p95]."""
    from backhand.simulation.ensemble import MEASURES as RANGES
    from backhand.simulation.ensemble import members as ensemble_members
    from backhand.simulation.ensemble import run_ensemble
    from backhand.trials.trial_file import load_trial

    loaded = load_trial(trial)
    if not loaded.reconstructed:
        raise InputError("--ensemble", f"trial {trial}'s motion is measured, not reconstructed",
                         "run the study without --ensemble")
    key = (trial, members, seed)
    if key not in _MEMBERS:  # the impact-point rows strike trial 36's one ensemble at other points
        _MEMBERS[key] = ensemble_members(loaded, members, seed, progress=True)
    ranges = run_ensemble(loaded, members, seed, built=_MEMBERS[key], point=point, overrides={"options.arm": arm})
    range_key = {measure: key for key, measure in RANGES.items()}
    out = {}
    for measure, value in zip(MEASURES, thesis, strict=True):
        key = range_key[measure]
        if measure == "mijf_n":
            low_mid_high, reference = ranges[key], value
        else:
            low_mid_high, reference = ranges[key.replace("_range_", "_magnitude_range_")], abs(value)
        for percentile, v in zip((5, 50, 95), low_mid_high, strict=True):
            out[ensemble_key(measure, percentile)] = round(v, 2)
        out[inside_key(measure)] = bool(low_mid_high[0] <= reference <= low_mid_high[2])
    return out


# -- the tables -------------------------------------------------------------------------------------

def trials_table(trials: Iterable[int] | None = None, ensemble: int | None = None, seed: int = 0,
                 progress: Progress = _quiet, arm: str = "angle-driven") -> list[dict]:
    """Tables 6.1, 6.4, 6.6-6.8: one row per trial (all six by default)."""
    rows = []
    for number in (THESIS_TRIALS if trials is None else trials):
        thesis = THESIS_TRIALS[number]
        s = _simulate(number, arm)
        row = {"trial": number, "racket": s["racket"], "point": s["point"],
               "ball_speed_out_m_s": round(s["ball_speed_out_m_s"], 2),
               "thesis_sim_speed": thesis["speed"][1],
               "performance_speed": thesis["speed"][0],
               "contact_time_ms": round(s["contact_time_ms"], 2), "thesis_sim_contact": thesis["contact"][1],
               "performance_contact": thesis["contact"][0],
               **_round(s, MEASURES), **_thesis(MEASURES, thesis["loads"]),
               **_round(s, EARLY), **strength_columns(s)}
        if ensemble is not None:
            row.update(ensemble_columns(number, None, thesis["loads"], ensemble, seed, arm))
        rows.append(row)
        progress(f"trial {number}")
    return rows


def points_table(ensemble: int | None = None, seed: int = 0, progress: Progress = _quiet,
                 arm: str = "angle-driven") -> list[dict]:
    """Table 6.9: trial 36 struck at four points."""
    rows = []
    for point, (label, thesis) in THESIS_POINTS.items():
        s = _simulate(36, arm, point)
        row = {"thesis_point": label, "point": point, **_round(s, MEASURES), **_thesis(MEASURES, thesis),
               **strength_columns(s)}
        if ensemble is not None:
            row.update(ensemble_columns(36, point, thesis, ensemble, seed, arm))
        rows.append(row)
        progress(f"trial 36 at {point}")
    return rows


def _prestige_inertia() -> dict:
    prestige = load_racket("lm-prestige-57")
    names = ("handle_mass_kg", "handle_com_from_butt_m", "handle_inertia_transverse_kgm2",
             "handle_inertia_frontal_kgm2", "handle_inertia_longitudinal_kgm2", "head_mass_kg", "head_com_from_pin_m",
             "head_inertia_transverse_kgm2", "head_inertia_frontal_kgm2", "head_inertia_longitudinal_kgm2",
             "pin_from_butt_m")
    return {f"racket.frame.{n}": prestige[f"frame.{n}"] for n in names}


def trial8_table(progress: Progress = _quiet, arm: str = "angle-driven") -> list[dict]:
    """Tables 6.10 and 6.11: trial 8 with its frame perturbed."""
    lm8 = load_racket("lm8-57")
    doubled = lambda name: {f"racket.frame.{name}": 2 * lm8[f"frame.{name}"]}  # noqa: E731
    cases = {
        "no perturbation": {},
        "in plane frame stiffness x 2": doubled("in_plane_stiffness_nm_rad"),
        "out of plane frame stiffness x 2": doubled("out_of_plane_stiffness_nm_rad"),
        "in plane frame damping x 2": doubled("in_plane_damping_nms_rad"),
        "out of plane frame damping x 2": doubled("out_of_plane_damping_nms_rad"),
        "LM Prestige frame inertia": _prestige_inertia(),
    }
    rows = []
    for name, overrides in cases.items():
        s = _simulate(8, arm, overrides=overrides)
        rows.append({"case": name, **_round(s, MEASURES[:3]), **_thesis(MEASURES[:3], THESIS_TRIAL8[name])})
        progress(name)
    return rows


def tension_table(progress: Progress = _quiet, arm: str = "angle-driven") -> list[dict]:
    """Table 6.12: trial 8 at four initial string tensions."""
    keys = ("ball_speed_out_m_s", "contact_time_ms", *MEASURES[:3])
    rows = []
    for tension, thesis in THESIS_TENSION.items():
        s = _simulate(8, arm, overrides={"racket.stringbed.initial_tension_n": tension})
        rows.append({"st0_n": tension, **_round(s, keys), **_thesis(keys, thesis)})
        progress(f"ST0 {tension} N")
    return rows


def grip_table(progress: Progress = _quiet, arm: str = "angle-driven") -> list[dict]:
    """Table 6.13: trial 8's grip forces without the initial force terms and with them ramped out
    over 10 and 20 ms. The forces are each eminence's resultant spring-damper force on the handle
    (the ramped initial term included while it lasts)."""
    rows = []
    for name, (overrides, thesis) in THESIS_GRIP.items():
        s = _simulate(8, arm, overrides=overrides)
        rows.append({"case": name, **_round(s, GRIP_MEASURES), **_thesis(GRIP_MEASURES, thesis)})
        progress(name)
    return rows


# --tables name -> title; the titles are the keys of the --json object.
TABLES = {
    "trials": "trials (Tables 6.1, 6.4, 6.6-6.8)",
    "points": "impact point, trial 36 (Table 6.9)",
    "frame": "frame, trial 8 (Tables 6.10, 6.11)",
    "tension": "string tension, trial 8 (Table 6.12)",
    "grip": "grip force terms, trial 8 (Table 6.13)",
}


def run_count(tables: Iterable[str] | None = None, trials: Iterable[int] | None = None) -> int:
    """How many rows (each one run, or one ensemble) the chosen tables make: for a progress bar."""
    sizes = {"trials": len(THESIS_TRIALS if trials is None else list(trials)), "points": len(THESIS_POINTS),
             "frame": len(THESIS_TRIAL8), "tension": len(THESIS_TENSION), "grip": len(THESIS_GRIP)}
    return sum(sizes[name] for name in (TABLES if tables is None else tables))


def check_selection(tables: Iterable[str] | None, trials: Iterable[int] | None) -> None:
    """Refuse an unknown table or trial before anything runs."""
    for name in tables or ():
        if name not in TABLES:
            raise InputError("--tables", f"no table {name!r}", f"choose from {', '.join(TABLES)}")
    for number in trials or ():
        if number not in THESIS_TRIALS:
            raise InputError("--trials", f"no chapter 6 trial {number!r}",
                             f"choose from {', '.join(map(str, THESIS_TRIALS))}")


def all_tables(tables: Iterable[str] | None = None, trials: Iterable[int] | None = None,
               ensemble: int | None = None, seed: int = 0, progress: Progress = _quiet,
               arm: str = "angle-driven") -> dict:
    """The chosen tables (all five by default; ``trials`` limits the trials table's rows), keyed
    by title. ``ensemble``: members per row of the trials and impact-point tables (None: none).
    ``progress`` is called once per finished row; ``arm``: ``options.arm`` of every run."""
    tables, trials = (None if tables is None else list(tables)), (None if trials is None else list(trials))
    check_selection(tables, trials)
    makers = {
        "trials": lambda: trials_table(trials, ensemble, seed, progress, arm),
        "points": lambda: points_table(ensemble, seed, progress, arm),
        "frame": lambda: trial8_table(progress, arm),
        "tension": lambda: tension_table(progress, arm),
        "grip": lambda: grip_table(progress, arm),
    }
    return {TABLES[name]: makers[name]() for name in TABLES if tables is None or name in tables}
