"""The chapter 5 component results, computed, in the shape of the thesis's tables.

``backhand study chapter5`` prints them as Markdown (the page docs/chapter5-comparison.md is
made this way) or as JSON. Tables whose numbers the thesis withholds are computed here and
reported as what they would contain.
"""

from __future__ import annotations

from backhand.presets.ball import load_ball
from backhand.presets.racket import RACKETS, load_racket
from backhand.simulation import experiments as rigs

SIX_POINTS = [(-1, 0), (-1, 1), (0, 0), (0, 1), (1, 0), (1, 1)]  # one half of the symmetric face
SPEEDS = (18.0, 33.0)
LOADS_KG = (10.74, 30.22)


def frame_table() -> list[dict]:
    rows = []
    for name in RACKETS:
        linear = rigs.frame_linear_modes(name)
        row = {"racket": name, **{k: round(v, 2) for k, v in linear.items()}}
        for mode in ("out_of_plane", "in_plane"):
            hammer = rigs.hammer_test(name, mode)
            row[f"hammer_{mode}_hz"] = round(hammer["peak_hz"], 1)
            row[f"hammer_{mode}_half_life_ms"] = round(hammer["half_life_ms"], 1)
        rows.append(row)
    return rows


def plate_table() -> list[dict]:
    ball = load_ball()
    rows = []
    for speed, k, c in zip(ball["fit_data.speed_m_s"], ball["fit_data.stiffness_kn_m"], ball["fit_data.damping_ns_m"],
                           strict=True):
        result = rigs.plate(speed)
        rows.append({"speed_m_s": speed, "table_5_9_k_kn_m": k,
                     "fitted_k_kn_m": round(result["stiffness_n_m"] / 1e3, 2),
                     "table_5_9_c_ns_m": c, "fitted_c_ns_m": round(result["damping_ns_m"], 2),
                     "contact_time_ms": round(result["contact_time_ms"], 3), "cor": round(result["cor"], 3),
                     "peak_force_n": round(result["peak_force_n"], 0)})
    return rows


def cor_table(name: str) -> list[dict]:
    rows = []
    for point in SIX_POINTS:
        row = {"point": f"{point[0]},{point[1]}"}
        for speed in SPEEDS:
            result = rigs.stringbed_impact(name, point, speed)
            row[f"cor_{speed:g}"] = round(result["cor"], 3)
            row[f"contact_ms_{speed:g}"] = round(result["contact_time_ms"], 2)
            row[f"deflection_mm_{speed:g}"] = round(result["peak_deflection_mm"], 1)
        rows.append(row)
    return rows


def static_table(name: str) -> list[dict]:
    rows = []
    for point in SIX_POINTS:
        row = {"point": f"{point[0]},{point[1]}"}
        for mass in LOADS_KG:
            row[f"deflection_mm_{mass:g}kg"] = round(rigs.static_load(name, point, mass)["deflection_mm"], 2)
        rows.append(row)
    return rows


def oblique_table(name: str, angles=(10.0, 20.0, 30.0)) -> list[dict]:
    rows = []
    for r in (-1, 0, 1):
        for c in (-1, 0, 1):
            row = {"point": f"{r},{c}"}
            for angle in angles:
                result = rigs.stringbed_impact(name, (r, c), 28.9, angle)
                row[f"rebound_deg_{angle:g}"] = round(result["rebound_angle_deg"], 1)
            rows.append(row)
    return rows


def parts_table() -> list[dict]:
    rows = []
    for name in ("lm-prestige-57", "lm8-57"):
        r = load_racket(name)
        m_e, m_f = r["frame.handle_mass_kg"], r["frame.head_mass_kg"]
        z_e, z_f = r["frame.handle_com_from_butt_m"], r["frame.pin_from_butt_m"] + r["frame.head_com_from_pin_m"]
        com = (m_e * z_e + m_f * z_f) / (m_e + m_f)
        row = {"racket": name, "mass_kg": round(m_e + m_f, 4), "table_mass_kg": r["reference.unstrung_mass_kg"],
               "com_m": round(com, 4), "table_com_m": r["reference.unstrung_com_from_butt_m"]}
        for axis in ("transverse", "frontal"):
            whole = (r[f"frame.handle_inertia_{axis}_kgm2"] + m_e * (z_e - com) ** 2
                     + r[f"frame.head_inertia_{axis}_kgm2"] + m_f * (z_f - com) ** 2)
            row[f"{axis}_kgm2"] = round(whole, 5)
            row[f"table_{axis}_kgm2"] = r[f"reference.unstrung_inertia_{axis}_kgm2"]
        rows.append(row)
    return rows


def all_tables() -> dict:
    return {"racket_parts": parts_table(), "frame_modes": frame_table(), "plate": plate_table(),
            "cor": {name: cor_table(name) for name in RACKETS},
            "static": {name: static_table(name) for name in RACKETS},
            "oblique": {name: oblique_table(name) for name in RACKETS}}
