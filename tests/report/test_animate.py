"""The stick figure is drawn where the chain and the series put things; the GIF reads back."""

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from backhand.errors import InputError
from backhand.motion.chain import ChainParameters, chain_state_from_motion
from backhand.presets.racket import load_racket
from backhand.report import animate
from backhand.trials.trial_file import load_trial

TIMES = np.array([0.0, 0.002, 0.005, 0.010])
# Screen axes of each view, as indices into (x, y, z) of N: picked by hand, not through View.project.
SCREEN = {"above": (0, 1), "behind": (0, 2), "side": (1, 2)}
WOBBLING_COM = {"upper_arm": 0.121, "forearm": 0.118}


@pytest.fixture(scope="module")
def trial():
    return load_trial(36)


def planted_series(params: ChainParameters, deflection_centre_m: float = 0.0) -> pd.DataFrame:
    """A series whose racket sits with its axes along the hand's, its handle point at the hand's
    centre; the ball steps along the hand's axis 1 from the wrist; the upper-arm tissue at rest,
    the forearm tissue shifted 10 mm along C2 and turned 90 degrees about C3."""
    n = len(TIMES)
    columns = {"time_s": TIMES}
    com = params.com_offset("hand")
    steps = 0.01 * np.arange(n)
    for i, axis in enumerate("xyz"):
        columns[f"ball_position_{axis}_m"] = -com[i] + (steps if axis == "x" else 0.0)
    for i in (1, 2, 3):
        columns[f"handle_point_{i}_m"] = np.zeros(n)
        columns[f"racket_handle_angle_{i}_rad"] = np.zeros(n)
    columns["frame_bend_out_of_plane_rad"] = np.zeros(n)
    columns["frame_bend_in_plane_rad"] = np.zeros(n)
    for r in (-1, 0, 1):
        for c in (-1, 0, 1):
            columns[f"string_deflection_{r}_{c}_m"] = np.full(n, deflection_centre_m if (r, c) == (0, 0) else 0.0)
    for segment in ("upper_arm", "forearm"):
        shifted = segment == "forearm"
        columns[f"{segment}_wobbling_end_x_m"] = np.zeros(n)
        columns[f"{segment}_wobbling_end_y_m"] = np.full(n, 0.01 if shifted else 0.0)
        columns[f"{segment}_wobbling_end_z_m"] = np.zeros(n)
        columns[f"{segment}_wobbling_angle_3_rad"] = np.full(n, np.pi / 2 if shifted else 0.0)
        columns[f"{segment}_wobbling_angle_2_rad"] = np.zeros(n)
    return pd.DataFrame(columns)


def drawing(trial, series, racket="lm8-75"):
    return animate.RunForDrawing(series, trial, ChainParameters.listing(), load_racket(racket), WOBBLING_COM, "test")


def test_drawn_segments_end_at_the_chain_joint_centres(trial):
    params = ChainParameters.listing()
    figure = animate.stick_figure(drawing(trial, planted_series(params)))
    chain = chain_state_from_motion(trial.motion, TIMES, params)
    pts = {name: chain.points[name].position for name in ("shoulder", "elbow", "wrist", "hand_com")}
    movie = animate.StickFigureAnimation(figure, tuple(SCREEN))
    try:
        for k in range(len(TIMES)):
            movie.draw_frame(k)
            for view, (i, j) in SCREEN.items():
                expected = {"upper_arm": [pts["shoulder"][k], pts["elbow"][k]],
                            "forearm": [pts["elbow"][k], pts["wrist"][k]],
                            "hand": [pts["wrist"][k], pts["hand_com"][k], pts["hand_com"][k]]}
                for part, ends in expected.items():
                    x, y = movie.lines[view][part].get_data()
                    ends = np.array(ends)
                    assert np.allclose(x, ends[:, i], atol=1e-12) and np.allclose(y, ends[:, j], atol=1e-12), part
                x, y = movie.lines[view]["thorax"].get_data()
                assert x[1] == pytest.approx(pts["shoulder"][k][i]) and y[1] == pytest.approx(pts["shoulder"][k][j])
    finally:
        movie.close()


def test_ball_is_drawn_where_the_series_puts_it(trial):
    params = ChainParameters.listing()
    figure = animate.stick_figure(drawing(trial, planted_series(params)))
    chain = chain_state_from_motion(trial.motion, TIMES, params)
    # planted: the wrist, then 10 mm steps along the hand's axis 1
    expected = chain.points["wrist"].position + 0.01 * np.arange(len(TIMES))[:, None] * chain.bodies["hand"].axis(1)
    movie = animate.StickFigureAnimation(figure, tuple(SCREEN))
    try:
        for k in range(len(TIMES)):
            movie.draw_frame(k)
            for view, (i, j) in SCREEN.items():
                assert np.allclose(movie.balls[view].center, expected[k, [i, j]], atol=1e-12)
                assert movie.balls[view].radius == pytest.approx(animate.BALL_RADIUS_M)
    finally:
        movie.close()


def test_racket_and_wobbling_masses_follow_the_planted_pose(trial):
    params = ChainParameters.listing()
    racket = load_racket("lm8-75")
    deflection = 0.012
    figure = animate.stick_figure(drawing(trial, planted_series(params, deflection)))
    chain = chain_state_from_motion(trial.motion, TIMES, params)
    hand, com = chain.bodies["hand"], chain.points["hand_com"].position
    butt = com - racket["frame.handle_point_from_butt_m"] * hand.axis(3)
    pin = butt + racket["frame.pin_from_butt_m"] * hand.axis(3)
    assert np.allclose(figure.lines["handle"][:, 0], butt) and np.allclose(figure.lines["handle"][:, 1], pin)
    assert np.allclose(figure.lines["head"][:, 0], pin)  # the outline starts at the throat point P29, the pin
    # Unbent head along the hand's axes: every string end lies in the face plane (normal D2) except the
    # struck centre node, which sits off it by the planted deflection.
    off_plane = np.einsum("nki,ni->nk", figure.lines["strings"] - pin[:, None, :], hand.axis(2))
    assert np.nanmax(np.abs(off_plane)) == pytest.approx(deflection, rel=1e-12)
    assert np.nanmin(off_plane) == pytest.approx(0.0, abs=1e-12)

    shoulder, elbow = chain.points["shoulder"].position, chain.points["elbow"].position
    on_bone = shoulder + (elbow - shoulder) * WOBBLING_COM["upper_arm"] / params.upper_arm_length_m
    assert np.allclose(figure.markers["upper_arm_wobbling_mass"], on_bone, atol=1e-12)
    forearm_centre = elbow + (0.01 + WOBBLING_COM["forearm"]) * chain.bodies["forearm"].axis(2)
    assert np.allclose(figure.markers["forearm_wobbling_mass"], forearm_centre, atol=1e-12)


def test_real_run_is_drawn_on_the_chain(short_run):
    setup, result = short_run
    figure = animate.stick_figure(animate.run_from_result(setup, result))
    chain = chain_state_from_motion(setup.trial.motion, result.series["time_s"].to_numpy(), setup.chain)
    assert np.allclose(figure.lines["forearm"][:, 1], chain.points["wrist"].position, atol=1e-12)
    # the struck string node is where the ball starts (the trial places the ball on it)
    struck = animate.LISTING_PARTICLE[setup.point]
    node = [k for k, (a, b, _, _) in enumerate(animate.SPRINGS) if b == struck][0] * 3 + 1
    assert np.linalg.norm(figure.markers["ball"][0] - figure.lines["strings"][0, node]) < 1e-9


def test_frame_plan_plays_at_the_asked_speed(trial):
    series = planted_series(ChainParameters.listing())
    series["time_s"] = np.arange(len(series)) * 5e-4
    movie = animate.StickFigureAnimation(animate.stick_figure(drawing(trial, series)), ("side",), speed=0.02)
    try:
        frames, fps = movie.frame_plan(gif=True)
    finally:
        movie.close()
    # 0.5 ms samples at 1/50: 25 ms a sample, not a whole number of GIF hundredths; every second sample, 50 ms
    assert list(frames) == [0, 2] and fps == pytest.approx(20.0)


def test_gif_is_written_and_reads_back(tmp_path, trial):
    series = planted_series(ChainParameters.listing())
    series = pd.concat([series] * 3, ignore_index=True)
    series["time_s"] = np.arange(len(series)) * 5e-4  # 12 samples, 0.5 ms apart
    path = tmp_path / "run.gif"
    facts = animate.write_animation(drawing(trial, series), path, ("above", "side"), speed=0.02, dpi=30)
    with Image.open(path) as gif:
        assert gif.n_frames == facts["frames"] == 6
        assert gif.size == (facts["width_px"], facts["height_px"])
        assert gif.info["duration"] == 50
    assert [p.name for p in tmp_path.iterdir()] == ["run.gif"]  # no temporary file left behind


def test_destination_is_refused_before_any_work(tmp_path, monkeypatch):
    with pytest.raises(InputError, match="--out"):
        animate.check_destination(tmp_path / "run.png")
    with pytest.raises(InputError, match="--out"):
        animate.check_destination(tmp_path)
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(InputError, match="ffmpeg"):
        animate.check_destination(tmp_path / "run.mp4")
    with pytest.raises(InputError, match="--views"):
        animate.parse_views("above,top")
