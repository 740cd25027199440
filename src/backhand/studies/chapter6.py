"""The chapter 6 runs: the six trials and the sensitivity studies, beside the thesis's tables.

``backhand study chapter6 [--json]`` runs them (a few seconds) and prints Markdown tables with
the thesis's values in the ``thesis_*`` columns. The trials' joint motions are RECONSTRUCTED
(docs/trials.md), so the comparison tests the model's behaviour, not a replay of the
measured performances.
"""

from __future__ import annotations

from backhand.parameters.racket import load_racket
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
# Table 6.12 (trial 8): ST0 -> ball speed out, contact time, MFET, MPST, MIJF.
THESIS_TENSION = {735.8: (27.30, 3.8, -80.2, -39.0, 212.6), 813.1: (27.28, 3.7, -80.9, -39.9, 221.5),
                  890.4: (27.22, 3.6, -81.9, -40.1, 229.1), 967.7: (27.21, 3.5, -83.2, -41.9, 232.4)}


def _round(summary: dict, keys) -> dict:
    return {k: round(summary[k], 2) for k in keys}


def trials_table() -> list[dict]:
    rows = []
    for number, thesis in THESIS_TRIALS.items():
        s = simulate_trial(number).summary
        rows.append({"trial": number, "racket": s["racket"], "point": s["point"],
                     "ball_speed_out_m_s": round(s["ball_speed_out_m_s"], 2),
                     "thesis_sim_speed": thesis["speed"][1],
                     "performance_speed": thesis["speed"][0],
                     "contact_time_ms": round(s["contact_time_ms"], 2), "thesis_sim_contact": thesis["contact"][1],
                     "performance_contact": thesis["contact"][0],
                     **_round(s, MEASURES),
                     **{f"thesis_{k}": v for k, v in zip(MEASURES, thesis["loads"], strict=True)},
                     **_round(s, EARLY)})
    return rows


def points_table() -> list[dict]:
    rows = []
    for point, (label, thesis) in THESIS_POINTS.items():
        s = simulate_trial(36, point=point).summary
        rows.append({"thesis_point": label, "point": point, **_round(s, MEASURES),
                     **{f"thesis_{k}": v for k, v in zip(MEASURES, thesis, strict=True)}})
    return rows


def _prestige_inertia() -> dict:
    prestige = load_racket("lm-prestige-57")
    names = ("handle_mass_kg", "handle_com_from_butt_m", "handle_inertia_transverse_kgm2",
             "handle_inertia_frontal_kgm2", "handle_inertia_longitudinal_kgm2", "head_mass_kg", "head_com_from_pin_m",
             "head_inertia_transverse_kgm2", "head_inertia_frontal_kgm2", "head_inertia_longitudinal_kgm2",
             "pin_from_butt_m")
    return {f"racket.frame.{n}": prestige[f"frame.{n}"] for n in names}


def trial8_table() -> list[dict]:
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
        s = simulate_trial(8, overrides=overrides).summary
        rows.append({"case": name, **_round(s, MEASURES[:3]),
                     **{f"thesis_{k}": v for k, v in zip(MEASURES[:3], THESIS_TRIAL8[name], strict=True)}})
    return rows


def tension_table() -> list[dict]:
    rows = []
    for tension, thesis in THESIS_TENSION.items():
        s = simulate_trial(8, overrides={"racket.stringbed.initial_tension_n": tension}).summary
        rows.append({"st0_n": tension, **_round(s, ("ball_speed_out_m_s", "contact_time_ms", *MEASURES[:3])),
                     **{f"thesis_{k}": v for k, v in zip(("ball_speed_out_m_s", "contact_time_ms", *MEASURES[:3]),
                                                         thesis, strict=True)}})
    return rows


def all_tables() -> dict:
    return {"trials (Tables 6.1, 6.4, 6.6-6.8)": trials_table(),
            "impact point, trial 36 (Table 6.9)": points_table(),
            "frame, trial 8 (Tables 6.10, 6.11)": trial8_table(),
            "string tension, trial 8 (Table 6.12)": tension_table()}
