"""Impact anywhere on the face (--impact-mm): bilinear contact weights over the string particles,
equal to the node runs at the nodes, continuous between them, refused where the model has no
particle."""

import numpy as np
import pytest

from backhand.components import face
from backhand.components.face import GEOMETRY, POINTS, node_position
from backhand.errors import InputError
from backhand.presets.racket import load_racket
from backhand.simulation import experiments as rigs
from backhand.simulation.trial import prepare, simulate


@pytest.fixture(scope="module")
def geometry():
    racket = load_racket("lm8-57")
    return {n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY}


def test_weights_are_a_partition_placing_the_ball_where_asked(geometry):
    rng = np.random.default_rng(3)
    centre = np.array(node_position(geometry, (0, 0)))
    for along, across in rng.uniform([-68, -65], [68, 65], size=(40, 2)):
        impact = face.at_offset(geometry, along, across)
        weights = np.array([w for _, w in impact.weights])
        assert np.all(weights > 0) and len(weights) <= 4
        assert weights.sum() == pytest.approx(1.0, abs=1e-12)
        lateral, along_pos = np.array(impact.position(geometry)) - centre
        assert along_pos * 1e3 == pytest.approx(along, abs=1e-9)
        assert lateral * 1e3 == pytest.approx(across, abs=1e-9)


def test_a_node_in_millimetres_is_that_node(geometry):
    centre = np.array(node_position(geometry, (0, 0)))
    for point in POINTS:
        lateral, along = (np.array(node_position(geometry, point)) - centre) * 1e3
        impact = face.at_offset(geometry, along, lateral)
        assert impact.nearest == point
        assert impact.weight(point) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("place, words", [((100, 0), "no particle"), ((0, 300), "outside the strung area"),
                                          ((-80, 0), "no particle")])
def test_places_the_model_cannot_represent_are_refused(geometry, place, words):
    with pytest.raises(InputError) as error:
        face.at_offset(geometry, *place)
    assert error.value.field == "--impact-mm" and words in str(error.value)


def test_unreadable_and_doubled_places_are_refused(geometry):
    for text in ("x", "1", "1,2,3", "nan,0"):
        with pytest.raises(InputError, match="ALONG,ACROSS"):
            face.parse_impact_mm(text)
    with pytest.raises(InputError, match="both"):
        face.resolve(geometry, point="0,0", impact_mm="0,0")


def test_clamped_impact_at_a_node_equals_the_node_run_and_is_continuous_beside_it():
    node = rigs.stringbed_impact("lm8-57", (0, 1), 25.0)
    same = rigs.stringbed_impact("lm8-57", rigs.impact_at("lm8-57", 0.0, 65.0), 25.0)
    assert same["cor"] == pytest.approx(node["cor"], rel=1e-10)
    assert same["contact_time_ms"] == pytest.approx(node["contact_time_ms"], rel=1e-10)
    near = rigs.stringbed_impact("lm8-57", rigs.impact_at("lm8-57", 0.0, 64.5), 25.0)
    farther = rigs.stringbed_impact("lm8-57", rigs.impact_at("lm8-57", 0.0, 60.0), 25.0)
    # continuity: the result approaches the node's as the place does
    assert abs(near["cor"] - node["cor"]) < abs(farther["cor"] - node["cor"])
    assert near["cor"] == pytest.approx(node["cor"], rel=5e-3)


def test_ball_rebounds_from_a_place_between_particles():
    """Between particles the ball's reaction is shared by weights: on the clamped rig the ball
    still rebounds below its inbound speed and leaves (a shared force that did not act on the
    strings would let it sink through)."""
    result = rigs.stringbed_impact("lm8-57", rigs.impact_at("lm8-57", 34.0, -32.5), 25.0)
    assert 0.5 < result["cor"] < 1.0
    assert 2.0 < result["contact_time_ms"] < 8.0
    assert result["impact_mm"] == [34.0, -32.5]


def test_static_load_between_particles_deflects_between_their_deflections():
    left = rigs.static_load("lm8-57", (0, 0), 5.0)["deflection_mm"]
    right = rigs.static_load("lm8-57", (0, 1), 5.0)["deflection_mm"]
    middle = rigs.static_load("lm8-57", rigs.impact_at("lm8-57", 0.0, 32.5), 5.0)["deflection_mm"]
    assert min(left, right) * 0.5 < middle < max(left, right) * 1.5
    at_node = rigs.static_load("lm8-57", rigs.impact_at("lm8-57", 0.0, 0.0), 5.0)["deflection_mm"]
    assert at_node == pytest.approx(left, rel=1e-9)


def test_trial_at_a_node_in_millimetres_equals_the_point_run():
    point = simulate(prepare(36, point="0,1", end_ms=8.0)).summary
    place = simulate(prepare(36, impact_mm="0,65", end_ms=8.0)).summary
    for key in ("mijf_n", "mpst_nm", "mfet_nm", "ball_speed_out_m_s", "contact_time_ms"):
        assert place[key] == pytest.approx(point[key], rel=1e-9, abs=1e-9)
    assert place["impact_mm"] == [0.0, 65.0] and point["impact_mm"] is None
