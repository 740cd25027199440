"""Stick-figure animation of a run, from above, from behind and from the side (thesis 3.1,
Figure 3.1; Figure 6.7).

Two steps, kept apart so the drawing can be checked with numbers:

1. :func:`stick_figure` turns a run's series and the prescribed chain into 3-D points in the
   global frame N at every sample: thorax, upper arm, forearm, hand, the two wobbling masses, the
   racket's handle part and bent head part with its strings, and the ball;
2. :class:`StickFigureAnimation` projects them onto one to three views and updates the same
   matplotlib artists frame by frame (no artist is rebuilt, so a frame costs one redraw).

Views (N: z up, y the outbound ball direction, towards the net). The thesis's views are "from
directly above, behind and to the side of the human" (Figure 3.1): from behind means standing
behind the player and looking towards the net, along +y.

* ``above``: looking down -z; x to the right, the net (+y) at the top;
* ``behind``: looking along +y; x to the right, z up;
* ``side``: looking along -x (from the +x side); the net (+y) to the right, z up.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.components.face import LISTING_PARTICLE, layout
from backhand.components.stringbed import SPRINGS
from backhand.errors import InputError
from backhand.files import write_atomic
from backhand.mechanics.model import columns
from backhand.motion import rotations
from backhand.motion.chain import ChainParameters, chain_state
from backhand.motion.columns import INDEX
from backhand.presets.racket import stringbed_geometry
from backhand.report.plots import plt

BALL_RADIUS_M = 0.033  # a tennis ball's radius: an orthographic view of a sphere is a circle this size
TRUNK_DRAWN_M = 0.35  # length of the drawn trunk below the thorax centre: orientation cue only, not a model length
MAX_FPS = 50.0  # GIF frame delays are whole hundredths of a second; browsers slow faster GIFs down
HEAD_OUTLINE = (29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 29)  # the stringbed's frame points around the head


@dataclass(frozen=True)
class View:
    title: str
    right: tuple[float, float, float]
    up: tuple[float, float, float]

    def project(self, points: np.ndarray) -> np.ndarray:
        """(..., 3) points in N -> (..., 2) screen coordinates (m)."""
        return np.stack([points @ np.asarray(self.right), points @ np.asarray(self.up)], axis=-1)

    def axis_labels(self) -> tuple[str, str]:
        return tuple(_AXIS_NAMES[tuple(v)] for v in (self.right, self.up))


_AXIS_NAMES = {(1.0, 0.0, 0.0): "x (m)", (0.0, 1.0, 0.0): "y, towards the net (m)", (0.0, 0.0, 1.0): "z, up (m)"}
VIEWS = {
    "above": View("from above", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "behind": View("from behind (towards the net)", (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "side": View("from the side", (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
}


@dataclass
class StickFigure:
    """3-D points in N at ``n`` samples. ``lines[name]``: (n, k, 3) polylines (NaN rows break a
    line into pieces); ``markers[name]``: (n, 3) points."""

    time_s: np.ndarray
    lines: dict[str, np.ndarray]
    markers: dict[str, np.ndarray]
    title: str = ""
    notes: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.time_s)


@dataclass(frozen=True)
class RunForDrawing:
    """What a drawing needs from a run: its series, the trial (its motion), the chain's
    parameters, the racket preset (its geometry) and where each wobbling mass's centre sits."""

    series: pd.DataFrame
    trial: object
    chain: ChainParameters
    racket: object | None
    wobbling_com_m: dict[str, float]
    title: str


def _apply(rotation: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Body components -> N components, sample by sample: (n, 3, 3) @ (n, ..., 3)."""
    return np.einsum("nij,n...j->n...i", rotation, vectors)


def _racket_parts(run: RunForDrawing, hand_rotation: np.ndarray,
                  hand_com: np.ndarray) -> tuple[dict, np.ndarray, list[str]]:
    """Handle, head outline, strings (N) from the series' handle pose, bends and deflections."""
    s, r = run.series, run.racket
    notes = []
    handle_point = hand_com + _apply(hand_rotation, columns(s, [f"handle_point_{i}_m" for i in (1, 2, 3)]))
    angle_columns = [f"racket_handle_angle_{i}_rad" for i in (3, 2, 1)]
    if all(c in s for c in angle_columns):
        angles = columns(s, angle_columns)
    else:  # results written before the handle's orientation was an output: the grip's fixed orientation
        angles = np.broadcast_to(run.trial.racket_in_hand_orientation_rad, (len(s), 3))
        notes.append("the series has no handle orientation: the racket is drawn at its initial orientation in the hand")
    handle_axes = hand_rotation @ rotations.matrix(angles[:, 0], angles[:, 1], angles[:, 2])
    bend = np.zeros((len(s), 2))
    for j, name in enumerate(("frame_bend_in_plane_rad", "frame_bend_out_of_plane_rad")):
        if name in s:
            bend[:, j] = s[name].to_numpy(dtype=float)
    head_axes = handle_axes @ rotations.matrix(np.zeros(len(s)), bend[:, 0], bend[:, 1])
    e3 = handle_axes[:, :, 2]
    butt = handle_point - r["frame.handle_point_from_butt_m"] * e3
    pin = butt + r["frame.pin_from_butt_m"] * e3

    positions = layout(stringbed_geometry(r))
    particle_of = {number: point for point, number in LISTING_PARTICLE.items()}

    def head_point(number: int) -> np.ndarray:
        lateral, along = positions[number]
        local = np.zeros((len(s), 3))
        local[:, 0], local[:, 2] = lateral, along
        if number in particle_of:
            row, col = particle_of[number]
            column = f"string_deflection_{row}_{col}_m"
            local[:, 1] = s[column].to_numpy(dtype=float) if column in s else 0.0
        return pin + _apply(head_axes, local)

    points = {number: head_point(number) for number in positions}
    gap = np.full((len(s), 3), np.nan)
    strings = []
    for a, b, _, _ in SPRINGS:
        strings += [points[a], points[b], gap]
    parts = {"handle": np.stack([butt, pin], axis=1),
             "head": np.stack([points[n] for n in HEAD_OUTLINE], axis=1),
             "strings": np.stack(strings, axis=1)}
    return parts, handle_point, notes


def _wobbling_centre(series: pd.DataFrame, segment: str, body, com_from_proximal_m: float) -> np.ndarray:
    """The wobbling mass's centre in N: its proximal end (bone axes, from the bone's origin
    joint) plus its centre offset along the tilted mass's axis 1 (DIRCOS(B, WB, BODY321, Q3, Q5, 0))."""
    end = columns(series, [f"{segment}_wobbling_end_{a}_m" for a in "xyz"])
    yaw = series[f"{segment}_wobbling_angle_3_rad"].to_numpy(dtype=float)
    pitch = series[f"{segment}_wobbling_angle_2_rad"].to_numpy(dtype=float)
    mass_axis_1 = rotations.matrix(yaw, pitch, np.zeros_like(yaw))[:, :, 0]
    return body.origin.position + _apply(body.rotation, end + com_from_proximal_m * mass_axis_1)


def stick_figure(run: RunForDrawing) -> StickFigure:
    """The stick figure of a run at each of its series' samples."""
    time_s = run.series["time_s"].to_numpy(dtype=float)
    values, rates, accelerations = run.trial.motion.evaluate(time_s)
    for name, i in INDEX.items():  # the run's own angles where the arm answered the ball (torque-driven)
        if f"{name}_rad" in run.series:
            values[:, i] = run.series[f"{name}_rad"].to_numpy(dtype=float)
    chain = chain_state(time_s, values, rates, accelerations, run.chain)
    p = chain.points
    thorax = chain.bodies["thorax"]
    centre = p["thorax_centre"].position
    other_shoulder = centre - run.chain.thorax_to_shoulder_m * thorax.axis(1)
    gap = np.full_like(centre, np.nan)
    hip = centre - TRUNK_DRAWN_M * thorax.axis(2)  # A2 points up the trunk
    lines = {
        "thorax": np.stack([other_shoulder, p["shoulder"].position, gap, centre, hip], axis=1),
        "upper_arm": np.stack([p["shoulder"].position, p["elbow"].position], axis=1),
        "forearm": np.stack([p["elbow"].position, p["wrist"].position], axis=1),
        "hand": np.stack([p["wrist"].position, p["hand_com"].position], axis=1),
    }
    markers = {}
    notes = []
    for segment in ("upper_arm", "forearm"):
        if f"{segment}_wobbling_end_x_m" in run.series:
            markers[f"{segment}_wobbling_mass"] = _wobbling_centre(run.series, segment, chain.bodies[segment],
                                                                   run.wobbling_com_m[segment])
    hand = chain.bodies["hand"]
    hand_com = p["hand_com"].position
    if run.racket is not None and "handle_point_1_m" in run.series:
        parts, grip, racket_notes = _racket_parts(run, hand.rotation, hand_com)
        lines.update(parts)
        notes += racket_notes
        lines["hand"] = np.stack([p["wrist"].position, hand_com, grip], axis=1)  # the hand holds the handle point
    if "ball_position_x_m" in run.series:
        ball = columns(run.series, [f"ball_position_{a}_m" for a in "xyz"])
        markers["ball"] = hand_com + _apply(hand.rotation, ball)
    return StickFigure(time_s, lines, markers, run.title, notes)


# -- drawing ---------------------------------------------------------------------------------------

STYLE = {  # name: (colour, line width)
    "thorax": ("#444444", 3.0), "upper_arm": ("#1b4f72", 3.0), "forearm": ("#2874a6", 3.0),
    "hand": ("#5dade2", 2.5), "handle": ("#7b241c", 3.0), "head": ("#c0392b", 1.8), "strings": ("#aaaaaa", 0.6),
}
BALL_COLOUR = "#c5d62a"
MARKERS = {"upper_arm_wobbling_mass": ("#e67e22", 9), "forearm_wobbling_mass": ("#f39c12", 8)}


def parse_views(text: str) -> tuple[str, ...]:
    names = tuple(part.strip() for part in text.split(",") if part.strip())
    unknown = [n for n in names if n not in VIEWS]
    if not names or unknown or len(set(names)) != len(names):
        raise InputError("--views", f"{text!r} is not a list of distinct views",
                         f"give one to three of {', '.join(VIEWS)}, separated by commas")
    return names


class StickFigureAnimation:
    """One figure with a panel per view; :meth:`draw_frame` moves the same artists to sample k."""

    def __init__(self, figure: StickFigure, views: tuple[str, ...] = tuple(VIEWS), speed: float = 0.02,
                 panel_inches: float = 3.6):
        from matplotlib.patches import Circle

        self.figure, self.views, self.speed = figure, views, speed
        self.fig, axes = plt.subplots(1, len(views), figsize=(panel_inches * len(views), panel_inches + 0.7),
                                      squeeze=False)
        self.axes = dict(zip(views, axes[0], strict=True))
        # One scale for every panel, so lengths compare across views.
        half = max(np.ptp(self._extent(VIEWS[name]), axis=0).max() for name in views) / 2 + 0.05
        self.lines: dict[str, dict] = {}
        self.markers: dict[str, dict] = {}
        self.balls: dict = {}
        for name, ax in self.axes.items():
            view = VIEWS[name]
            self._frame_axes(ax, view, half)
            self.lines[name] = {part: ax.plot([], [], color=STYLE[part][0], lw=STYLE[part][1],
                                              solid_capstyle="round")[0] for part in figure.lines}
            self.markers[name] = {m: ax.plot([], [], "o", color=MARKERS[m][0], ms=MARKERS[m][1])[0]
                                  for m in figure.markers if m in MARKERS}
            if "ball" in figure.markers:
                self.balls[name] = ax.add_patch(Circle((np.nan, np.nan), BALL_RADIUS_M, fc=BALL_COLOUR, ec="#6e7a10",
                                                       zorder=5))
        self.clock = self.fig.text(0.98, 0.03, "", ha="right", fontsize=10, family="monospace")
        self._legend()
        if figure.title:
            self.fig.suptitle(figure.title, fontsize=10)
        self.fig.subplots_adjust(left=0.07, right=0.98, top=0.86, bottom=0.16, wspace=0.3)

    def _legend(self) -> None:
        from matplotlib.lines import Line2D

        entries = [("arm", STYLE["forearm"][0], "-"), ("racket", STYLE["head"][0], "-"),
                   ("wobbling masses", MARKERS["forearm_wobbling_mass"][0], "o"), ("ball", BALL_COLOUR, "o")]
        handles = [Line2D([], [], color=c, ls=ls if ls == "-" else "none", marker=None if ls == "-" else "o", lw=2.5)
                   for _, c, ls in entries]
        self.fig.legend(handles, [e[0] for e in entries], loc="lower left", ncol=4, fontsize=8, frameon=False)

    def _frame_axes(self, ax, view: View, half: float) -> None:
        """Equal scales and fixed limits that hold the player and racket at every sample."""
        middle = self._extent(view).mean(axis=0)
        ax.set_xlim(middle[0] - half, middle[0] + half)
        ax.set_ylim(middle[1] - half, middle[1] + half)
        ax.set_aspect("equal")
        ax.set_title(view.title, fontsize=10)
        x_label, y_label = view.axis_labels()
        ax.set_xlabel(x_label, fontsize=8)
        ax.set_ylabel(y_label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.25)

    def _extent(self, view: View) -> np.ndarray:
        """Lower-left and upper-right corners (2, 2) of the body and racket over the run; the ball
        counts only where it starts, so its flight after leaving the strings does not shrink the
        player (it flies out of the picture)."""
        everything = [v.reshape(-1, 3) for v in self.figure.lines.values()]
        everything += [v[:1] if name == "ball" else v for name, v in self.figure.markers.items()]
        flat = view.project(np.concatenate(everything))
        return np.stack([np.nanmin(flat, axis=0), np.nanmax(flat, axis=0)])

    def draw_frame(self, k: int) -> list:
        """Move every artist to sample ``k``; returns the artists changed (for blitting)."""
        changed = []
        for name in self.views:
            view = VIEWS[name]
            for part, line in self.lines[name].items():
                xy = view.project(self.figure.lines[part][k])
                line.set_data(xy[:, 0], xy[:, 1])
                changed.append(line)
            for marker, artist in self.markers[name].items():
                x, y = view.project(self.figure.markers[marker][k])
                artist.set_data([x], [y])
                changed.append(artist)
            if name in self.balls:
                self.balls[name].center = tuple(view.project(self.figure.markers["ball"][k]))
                changed.append(self.balls[name])
        self.clock.set_text(f"{self.figure.time_s[k] * 1e3:5.1f} ms after impact, shown at "
                            f"1/{1 / self.speed:.0f} of real time")
        changed.append(self.clock)
        return changed

    def frame_plan(self, gif: bool = True) -> tuple[np.ndarray, float]:
        """Which samples become frames, and the frame rate that plays them at ``speed`` x real
        time. A GIF stores each frame's delay in whole hundredths of a second, so for GIFs the
        step between samples is chosen to make that delay exact where a step of up to 10 can."""
        dt = float(np.median(np.diff(self.figure.time_s))) if len(self.figure) > 1 else 1e-3
        fastest = max(1, math.ceil(self.speed / dt / MAX_FPS))
        step = fastest
        if gif:
            exact = [k for k in range(fastest, fastest + 10)
                     if abs(k * dt / self.speed * 100 - round(k * dt / self.speed * 100)) < 1e-6]
            step = exact[0] if exact else fastest
        return np.arange(0, len(self.figure), step), self.speed / (dt * step)

    def save(self, path: Path, dpi: int = 80) -> dict:
        """Write the animation (GIF through Pillow, MP4 through ffmpeg) to a temporary file next
        to ``path`` and move it into place when whole."""
        from matplotlib import animation

        gif = path.suffix.lower() == ".gif"
        frames, fps = self.frame_plan(gif)
        if gif:  # the delay the GIF will hold, in whole hundredths of a second
            fps = 100.0 / max(2, round(100.0 / fps))
        writer = animation.PillowWriter(fps=fps) if path.suffix.lower() == ".gif" else animation.FFMpegWriter(fps=fps)
        # Saving redraws whole frames whatever blit says; the speed comes from moving the same artists.
        movie = animation.FuncAnimation(self.fig, self.draw_frame, frames=frames, blit=False, repeat=False)
        started = time.perf_counter()
        write_atomic(path, lambda temporary: movie.save(str(temporary), writer=writer, dpi=dpi))
        width, height = (int(round(v * dpi)) for v in self.fig.get_size_inches())
        return {"frames": len(frames), "fps": fps, "playback_speed": fps * np.median(np.diff(self.figure.time_s)) * (
            frames[1] - frames[0] if len(frames) > 1 else 1), "playback_s": len(frames) / fps, "width_px": width,
                "height_px": height, "render_s": time.perf_counter() - started}

    def close(self) -> None:
        plt.close(self.fig)


def check_destination(path: Path) -> str:
    """Refuse an --out the animation cannot be written to, before anything is computed."""
    kind = path.suffix.lower().lstrip(".")
    if kind not in ("gif", "mp4"):
        raise InputError("--out", f"{path} is neither .gif nor .mp4", "name a FILE.gif or a FILE.mp4")
    if kind == "mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise InputError("--out", "writing MP4 needs ffmpeg, which is not on this machine's PATH",
                             "install ffmpeg (e.g. apt-get install ffmpeg) or write a .gif instead")
    if path.is_dir():
        raise InputError("--out", f"{path} is a folder", "give a file name ending in .gif or .mp4")
    folder = path.parent
    existing = next((p for p in (folder, *folder.parents) if p.exists()), Path("."))
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise InputError("--out", f"cannot write into {existing}", "choose a folder you can write to")
    return kind


def write_animation(run: RunForDrawing, path: Path, views: tuple[str, ...] = tuple(VIEWS), speed: float = 0.02,
                    dpi: int = 80) -> dict:
    """Draw a run and write it to ``path`` (.gif or .mp4); returns what was written and how long it took."""
    check_destination(path)
    started = time.perf_counter()
    figure = stick_figure(run)
    path.parent.mkdir(parents=True, exist_ok=True)
    movie = StickFigureAnimation(figure, views, speed)
    try:
        facts = movie.save(path, dpi)
    finally:
        movie.close()
    facts.update({"animation": str(path), "format": path.suffix.lower().lstrip("."), "views": list(views),
                  "speed": speed, "total_render_s": time.perf_counter() - started, "notes": figure.notes})
    return facts


# -- where the run comes from ----------------------------------------------------------------------

def _title(trial, reconstructed: bool, racket: str, point: str) -> str:
    label = " (RECONSTRUCTED motion)" if reconstructed else ""
    return f"trial {trial}{label}, {racket}, point {point}"


def _label(summary: dict) -> str:
    """A bundled trial by its number, a user's by its name."""
    return str(summary["trial"]) if summary.get("bundled_trial", True) else str(summary.get("trial_name"))


def run_from_result(setup, result) -> RunForDrawing:
    """A fresh run: the setup that made it (with every override) and its result."""
    s = result.summary
    return RunForDrawing(result.series, setup.trial, setup.chain, setup.racket,
                         {k: v["com_from_proximal_m"] for k, v in setup.wobbling.items()},
                         _title(_label(s), s["reconstructed"], s["racket"], s["point"]))


def run_from_folder(folder: Path, trial: int | str | None = None) -> RunForDrawing:
    """A run that ``simulate --out`` wrote (:func:`backhand.report.run_folder.read_run`), with its
    chain, racket and trial made again from what it recorded. A user's trial is read again from the
    trial file the run recorded."""
    from backhand.presets.racket import load_racket
    from backhand.report.run_folder import read_run
    from backhand.simulation.trial import subject_body
    from backhand.trials.trial_file import load_trial, load_trial_file

    parameters, summary, series = read_run(folder, trial)
    options = parameters.get("options", {})
    gravity = ChainParameters.listing().gravity_m_s2 if options.get("options.gravity", True) else 0.0
    recorded = {row["path"].removeprefix("chain."): row["value"] for row in parameters.get("parameter_set", [])
                if row["path"].startswith("chain.")}
    if recorded:  # the chain the run used, a player's included
        chain = ChainParameters(**(recorded | {"gravity_m_s2": gravity}))
    elif options.get("options.body") == "subject":
        chain = subject_body(gravity)[0]
    else:
        chain = ChainParameters.listing(gravity_m_s2=gravity)
    # The racket is re-read from its preset with the overrides the run recorded (write_outputs
    # keeps them), so the geometry drawn is the geometry simulated.
    racket = load_racket(parameters["racket"], parameters.get("racket_overrides") or None)
    if parameters.get("bundled_trial", True):
        trial = load_trial(int(parameters["trial"]))
    elif parameters.get("trial_file") and Path(parameters["trial_file"]).is_file():
        trial = load_trial_file(parameters["trial_file"])
    else:
        raise InputError("--from", f"the run's trial file {parameters.get('trial_file')!r} is no longer there",
                         "animate with --trial-file FILE.toml instead of --from")
    return RunForDrawing(series, trial, chain, racket,
                         {k: v["com_from_proximal_m"] for k, v in parameters["wobbling"].items()},
                         _title(_label(summary), summary["reconstructed"], summary["racket"], summary["point"]))
