"""Racket and ball presets: validation, and consistency of the thesis's own numbers."""

from pathlib import Path

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.presets import bundled_names
from backhand.presets.ball import load_ball
from backhand.presets.racket import RACKET_SCHEMA, RACKETS, load_racket, racket_parameters

PRESET_DIR = Path(__file__).resolve().parents[2] / "src" / "backhand" / "presets" / "data" / "rackets"


def test_the_four_rackets_are_bundled():
    assert set(RACKETS) <= set(bundled_names("rackets"))


@pytest.mark.parametrize("name", RACKETS)
def test_every_value_has_a_source(name):
    racket = load_racket(name)
    assert all(racket.sources[path] for path in RACKET_SCHEMA.specs)


@pytest.mark.parametrize("name", RACKETS)
def test_parts_add_up_to_the_whole_unstrung_racket(name):
    """Tables 5.4/5.5 measured the whole unstrung racket and its two parts separately: the
    parts, combined by the parallel-axis theorem about the whole's centre of mass, must give the
    whole (within the 1.25 % error estimated in 5.3.4, plus rounding)."""
    r = load_racket(name)
    m_e, m_f = r["frame.handle_mass_kg"], r["frame.head_mass_kg"]
    z_e = r["frame.handle_com_from_butt_m"]
    z_f = r["frame.pin_from_butt_m"] + r["frame.head_com_from_pin_m"]
    mass = m_e + m_f
    com = (m_e * z_e + m_f * z_f) / mass
    assert mass == pytest.approx(r["reference.unstrung_mass_kg"], rel=1e-3)
    assert com == pytest.approx(r["reference.unstrung_com_from_butt_m"], rel=0.01)
    for axis in ("transverse", "frontal"):
        whole = (r[f"frame.handle_inertia_{axis}_kgm2"] + m_e * (z_e - com) ** 2
                 + r[f"frame.head_inertia_{axis}_kgm2"] + m_f * (z_f - com) ** 2)
        assert whole == pytest.approx(r[f"reference.unstrung_inertia_{axis}_kgm2"], rel=0.02)


def test_table_5_9_fit_gives_the_listing_coefficients():
    ball = load_ball()
    speed = np.array(ball["fit_data.speed_m_s"])
    k_slope, k_intercept = np.polyfit(speed, 1e3 * np.array(ball["fit_data.stiffness_kn_m"]), 1)
    c_slope, c_intercept = np.polyfit(speed, ball["fit_data.damping_ns_m"], 1)
    assert k_slope == pytest.approx(ball["stiffness_slope_n_m_per_m_s"], rel=0.03)
    assert k_intercept == pytest.approx(ball["stiffness_intercept_n_m"], rel=0.05)
    assert c_slope == pytest.approx(ball["damping_slope_ns_m_per_m_s"], rel=0.03)
    assert c_intercept == pytest.approx(ball["damping_intercept_ns_m"], abs=0.5)


def _edited(tmp_path, name, old, new):
    text = (PRESET_DIR / f"{name}.toml").read_text()
    assert old in text
    path = tmp_path / "custom.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, field", [
    ("head_mass_kg = { value = 0.1336", "head_mass_kg = { value = -0.1336", "frame.head_mass_kg"),
    ("pin_from_butt_m = { value = 0.35", "pin_from_butt_m = { value = 0.95", "racket.frame.pin_from_butt_m"),
    ("initial_tension_n = { value = 735.8", "initial_tension_n = { value = \"high\"", "stringbed.initial_tension_n"),
    ("head_inertia_frontal_kgm2 = { value = 0.00392", "head_inertia_frontal_kgm2 = { value = 0.0392",
     "racket.frame.head_inertia_frontal_kgm2"),
])
def test_bad_values_are_refused_naming_the_field(tmp_path, old, new, field):
    with pytest.raises(InputError) as error:
        load_racket(_edited(tmp_path, "lm8-57", old, new))
    assert error.value.field == field


def test_a_missing_field_is_named(tmp_path):
    text = (PRESET_DIR / "lm8-57.toml").read_text()
    lines = [line for line in text.splitlines() if not line.startswith("mu_edge")]
    path = tmp_path / "custom.toml"
    path.write_text("\n".join(lines))
    with pytest.raises(InputError, match="friction.mu_edge"):
        load_racket(path)


def test_a_users_own_file_loads(tmp_path):
    path = _edited(tmp_path, "lm8-57", "initial_tension_n = { value = 735.8", "initial_tension_n = { value = 800.0")
    assert load_racket(path)["stringbed.initial_tension_n"] == 800.0


def test_a_users_file_changed_between_loads_is_read_again(tmp_path, monkeypatch):
    """A file just written is read again at every load (an edit within one tick of the clock can
    keep its times); a settled file's answer is kept, under its size and times among the rest."""
    from backhand.presets import loader

    path = _edited(tmp_path, "lm8-57", "initial_tension_n = { value = 735.8", "initial_tension_n = { value = 800.0")
    assert load_racket(path)["stringbed.initial_tension_n"] == 800.0
    path.write_text(path.read_text().replace("value = 800.0", "value = 810.0"))  # at once, the same size
    assert load_racket(path)["stringbed.initial_tension_n"] == 810.0
    assert not [key for key in loader._STAMPS if key[0] == str(path)]  # noqa: SLF001 (too fresh to keep)
    monkeypatch.setattr(loader, "SETTLED_S", -1.0)  # as if every file had settled
    assert load_racket(path)["stringbed.initial_tension_n"] == 810.0
    assert [key for key in loader._STAMPS if key[0] == str(path)]  # noqa: SLF001
    path.write_text(path.read_text().replace("value = 810.0", "value = 1000.5"))
    assert load_racket(path)["stringbed.initial_tension_n"] == 1000.5


def test_unknown_name_and_override_path_are_refused():
    with pytest.raises(InputError, match="choose one of"):
        load_racket("no-such-racket")
    with pytest.raises(InputError, match="no such parameter"):
        load_racket("lm8-57", {"racket.frame.colour": 1.0})
    with pytest.raises(InputError, match="must not be negative"):
        load_racket("lm8-57", {"racket.stringbed.initial_tension_n": -1.0})


def test_overrides_reach_the_model_parameters():
    params = racket_parameters(load_racket("lm8-57", {"racket.frame.out_of_plane_stiffness_nm_rad": 2150.0}))
    assert params["racket.frame.out_of_plane_stiffness_nm_rad"] == 2150.0
