"""The thesis's four rackets rebuilt from their spec sheet alone (Table 5.1, with the length of
5.2.3 and the tension of the heading) against the laboratory presets (Tables 5.3-5.5, 5.7, 5.8,
5.20): part by part, frequency, and the clamped ball impacts of chapter 5 at the nine points.

What goes in from Table 5.1: the BRDC mass, balance, MOI about X (the swingweight) and, as the
twistweight, MOI about Y less MOI about X (for a flat frame the moment about the face normal is
the sum of the other two), and the "frame stiffness" as the RA. Nothing of chapter 5's
laboratory tables goes in; head size, pattern, gauge and beam are the estimates of a sheet that
does not give them. The RA rule itself is calibrated on these two frames (docs/rackets.md).
"""

from __future__ import annotations

from backhand.components.face import POINTS

# Table 5.1: mass (kg), RA, MOI about X and Y at the 10 cm axis (kg m^2), balance (m); tension (lbs,
# the heading); length (m, 5.2.3).
TABLE_5_1 = {
    "lm-prestige-57": (0.323, 57, 0.0326, 0.0341, 0.325, 57, 0.686),
    "lm-prestige-70": (0.318, 57, 0.0322, 0.0337, 0.331, 70, 0.686),
    "lm8-57": (0.266, 61, 0.0331, 0.0351, 0.380, 57, 0.695),
    "lm8-75": (0.270, 61, 0.0334, 0.0354, 0.380, 75, 0.695),
}
COMPARED = ("frame.handle_mass_kg", "frame.handle_com_from_butt_m", "frame.handle_inertia_transverse_kgm2",
            "frame.handle_inertia_frontal_kgm2", "frame.handle_inertia_longitudinal_kgm2", "frame.head_mass_kg",
            "frame.head_com_from_pin_m", "frame.head_inertia_transverse_kgm2", "frame.head_inertia_frontal_kgm2",
            "frame.head_inertia_longitudinal_kgm2", "frame.pin_from_butt_m", "frame.out_of_plane_stiffness_nm_rad",
            "frame.in_plane_stiffness_nm_rad", "stringbed.initial_tension_n", "stringbed.node_mass_kg")


def sheet(name: str) -> dict:
    mass, ra, x, y, balance, lbs, length = TABLE_5_1[name]
    return dict(name=f"{name}-from-table-5-1", mass_g=mass * 1e3, strung=True, balance_cm=balance * 100,
                swingweight=x * 1e4, twistweight=(y - x) * 1e4, ra=ra, length_in=length / 0.0254, tension_lbs=lbs)


def rebuilt(name: str):
    from backhand.rackets.files import convert

    return convert(sheet(name), rules="thesis")  # issue 17's rules, calibrated on these very frames


def parameter_rows() -> list[dict]:
    """Each compared parameter: the laboratory preset's value, the rebuild's, the difference."""
    from backhand.presets.racket import load_racket
    from backhand.rackets import modes

    rows = []
    for name in TABLE_5_1:
        lab, built = load_racket(name), rebuilt(name).preset
        for path in COMPARED:
            rows.append({"racket": name, "parameter": path, "laboratory": lab[path],
                         "rebuilt": float(f"{built[path]:.4g}"),
                         "difference_percent": round((built[path] / lab[path] - 1) * 100, 1)})
        for label, function in (("free-free out of plane (Hz)", modes.out_of_plane_hz),
                                ("free-free in plane (Hz)", modes.in_plane_hz)):
            a, b = function(lab), function(built)
            rows.append({"racket": name, "parameter": label, "laboratory": round(a, 1), "rebuilt": round(b, 1),
                         "difference_percent": round((b / a - 1) * 100, 1)})
    return rows


def impact_rows(speed: float = 25.0, workers: int | None = None) -> list[dict]:
    """The clamped racket struck normally at each point (5.6.2): COR and contact time, laboratory
    preset and rebuild. The rebuild runs as racket overrides of the same prepared impact."""
    from backhand.simulation import experiments as rigs

    rows = []
    for name in TABLE_5_1:
        values = {k: v for k, v in rebuilt(name).preset.values.items() if v is not None}
        for point in POINTS:
            impact = rigs.prepare_stringbed_impact(name, point, speed)
            lab, built = rigs.stringbed_impact_batch(impact, [{}, values], workers=workers)
            rows.append({"racket": name, "point": f"{point[0]},{point[1]}", "cor_laboratory": round(lab["cor"], 3),
                         "cor_rebuilt": round(built["cor"], 3),
                         "contact_ms_laboratory": round(lab["contact_time_ms"], 2),
                         "contact_ms_rebuilt": round(built["contact_time_ms"], 2)})
    return rows
