"""A user's own player (issue 18): the subject file, the chain and wobbling masses it gives, its
strength in the check, and the commands that take --subject."""

import json
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from backhand.cli import main
from backhand.errors import InputError
from backhand.player.inertia import segment_inertia
from backhand.player.measurements import load_measurements
from backhand.player.subject_file import load_subject_files
from backhand.simulation.setup import prepare

PRESETS = Path(str(resources.files("backhand.presets") / "data"))


def _player(tmp_path: Path, weight_n: float = 900.0, strength_scale: float | None = None) -> Path:
    """The thesis subject's measurements at another body weight (Yeadon's densities then scale every
    mass), and optionally a strength preset with every torque scaled."""
    text = (PRESETS / "subjects" / "glynn-2007.toml").read_text(encoding="utf-8")
    text = re.sub(r"weight_n = \{ value = [0-9.]+", f"weight_n = {{ value = {weight_n}", text)
    text = text.replace('name = "glynn-2007"', 'name = "heavier"')
    (tmp_path / "heavier-measurements.toml").write_text(text, encoding="utf-8")
    lines = ["[meta]", 'name = "player-a"', "", "[subject]", 'measurements = "heavier-measurements.toml"']
    if strength_scale is not None:
        strength = (PRESETS / "strength" / "glynn-2007.toml").read_text(encoding="utf-8")
        strength = re.sub(r"(t0_nm|tmax_nm) = \{ value = ([0-9.]+)",
                          lambda m: f"{m[1]} = {{ value = {float(m[2]) * strength_scale!r}", strength)
        (tmp_path / "strong.toml").write_text(strength.replace('name = "glynn-2007"', 'name = "strong"'),
                                              encoding="utf-8")
        lines.append('strength = "strong.toml"')
    (tmp_path / "player-a.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return tmp_path / "player-a.toml"


def test_subject_chain_is_what_subject_inertia_computes(tmp_path):
    path = _player(tmp_path)
    setup = prepare(36, subject=path)
    segments = segment_inertia(load_measurements(tmp_path / "heavier-measurements.toml"))
    chain = setup.chain
    assert setup.parameters["options.body"] == "subject"
    assert chain.hand_mass_kg == pytest.approx(segments["hand"].mass_kg, rel=1e-9)
    assert chain.thorax_mass_kg == pytest.approx(segments["torso"].mass_kg, rel=1e-9)
    assert chain.hand_inertia_1_kg_m2 == pytest.approx(segments["hand"].inertia_kgm2[0], rel=1e-9)
    for segment in ("upper_arm", "forearm"):  # bone + soft tissue = the whole segment of `subject inertia`
        whole = getattr(chain, f"{segment}_mass_kg") + setup.parameters[f"wobbling.{segment}.mass_kg"]
        assert whole == pytest.approx(segments[segment].mass_kg, rel=1e-6)
    assert chain.forearm_length_m == pytest.approx(segments["forearm"].length_m, rel=1e-9)
    # 900 N against the thesis subject's 740.7 N: every mass grows by that ratio
    bundled = prepare(36, overrides={"options.body": "subject"}).chain
    assert chain.hand_mass_kg / bundled.hand_mass_kg == pytest.approx(900.0 / 740.7, rel=1e-6)
    entry = setup.parameters.entry("chain.hand_mass_kg")
    assert "player-a" in entry.source and "heavier-measurements.toml" in entry.source


def test_bare_measurement_file_is_a_subject(tmp_path):
    _player(tmp_path)
    files = load_subject_files(tmp_path / "heavier-measurements.toml")
    assert files.measurements.endswith("heavier-measurements.toml") and files.strength == "glynn-2007"
    assert set(files.defaulted) == {"skinfolds", "strength"}


def test_subject_file_errors_name_the_field(tmp_path):
    (tmp_path / "bad.toml").write_text('[subject]\nmeasurements = "absent.toml"\n', encoding="utf-8")
    with pytest.raises(InputError) as refused:
        load_subject_files(tmp_path / "bad.toml")
    assert refused.value.field == "subject.measurements" and "relative" in refused.value.fix
    (tmp_path / "odd.toml").write_text('[subject]\nmeasurements = "glynn-2007"\nheight = 2\n', encoding="utf-8")
    with pytest.raises(InputError) as refused:
        load_subject_files(tmp_path / "odd.toml")
    assert refused.value.field == "subject.height"
    with pytest.raises(InputError) as refused:
        prepare(36, subject=_player(tmp_path), overrides={"options.body": "listing"})
    assert refused.value.field == "--subject"


def test_user_strength_reaches_the_check(tmp_path):
    from backhand.simulation.trial import simulate

    base = simulate(prepare(36, end_ms=10.0, overrides={"options.body": "subject"})).summary
    strong = simulate(prepare(36, end_ms=10.0, subject=_player(tmp_path, weight_n=740.7, strength_scale=2.0))).summary
    ratios = {(e["joint"], e["movement"]): e["peak_ratio"] for e in base["torque_limit_violations"]}
    halved = 0
    for e in strong["torque_limit_violations"]:
        before = ratios[(e["joint"], e["movement"])]
        if before:  # twice the torque functions: the same demand is half the ratio
            assert e["peak_ratio"] == pytest.approx(before / 2, rel=1e-6)
            halved += 1
    assert halved >= 3


def test_torque_generators_take_the_players_strength(tmp_path):
    from backhand.simulation.arm import JOINTS, strength_values

    files = load_subject_files(_player(tmp_path, strength_scale=2.0))
    default, strong = strength_values(JOINTS), strength_values(JOINTS, files.strength)
    key = next(k for k in default if k.endswith(".t0_nm"))
    assert strong[key] == pytest.approx(2 * default[key], rel=1e-12)


def test_parameters_lists_the_players_values_with_sources(tmp_path, capsys):
    path = _player(tmp_path, strength_scale=2.0)
    assert main(["parameters", "--subject", str(path), "--json"]) == 0
    rows = {r["path"]: r for r in json.loads(capsys.readouterr().out)["parameters"]}
    assert "player-a" in rows["chain.thorax_mass_kg"]["source"]
    assert "skinfolds glynn-2007-skinfolds (not named" in rows["wobbling.forearm.mass_kg"]["source"]
    assert rows["strength.elbow.flexion.t0_nm"]["source"].count("strong.toml") == 1
    assert rows["chain.thorax_to_shoulder_m"]["source"].startswith("Appendix 1")  # not the player's
    assert np.isfinite(rows["chain.upper_arm_inertia_1_kg_m2"]["value"])


def test_the_python_api_takes_a_player_as_the_command_does(tmp_path):
    import backhand

    path = _player(tmp_path)
    result = backhand.simulate(36, end_ms=2, no_ball_baseline=False, subject=path)
    chain = prepare(36, subject=path).chain
    assert result.parameters["options"]["options.body"] == "subject"
    assert result.parameters["subject_file"] and result.parameters["grip"] is not None
    hand = next(row for row in result.parameters["parameter_set"] if row["path"] == "chain.hand_mass_kg")
    assert hand["value"] == pytest.approx(chain.hand_mass_kg, rel=1e-12)
