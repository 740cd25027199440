"""C3D file -> joint-angle histories of the chain -> motion CSV and trial file.

The steps of 4.2.2: the marker model on every frame, the impact instant (given or detected), the
trial cropped around it with time zero at impact and the thorax centre at impact as origin
(3.4.2), then the quintic smoothing splines of :class:`~backhand.motion.spline.JointAngleHistory`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from backhand.capture import impact as impact_mod
from backhand.capture import racket as racket_mod
from backhand.capture.c3d import MarkerData, read_c3d
from backhand.capture.gaps import DEFAULT_MAX_GAP_FRAMES, GapReport, fill_gaps, refuse_open_gaps
from backhand.capture.laboratory import in_model_laboratory
from backhand.capture.marker_model import (
    ARM_MARKERS,
    OPTIONAL,
    REQUIRED,
    THORAX_CLUSTER,
    ArmModel,
    SubjectMarkers,
    arm_model,
    chain_inputs,
    load_subject,
    segment_lengths,
)
from backhand.capture.racket import IN_HAND_FIT_S
from backhand.errors import InputError
from backhand.motion.columns import SIGNAL_NAMES
from backhand.motion.csvfile import MIN_SAMPLES, write_csv
from backhand.motion.spline import JointAngleHistory


@dataclass
class Capture:
    """One processed trial. ``time_s`` is relative to impact; ``raw`` and ``smoothed`` (n, 14) SI."""

    time_s: np.ndarray
    raw: np.ndarray
    smoothed: np.ndarray
    history: JointAngleHistory
    impact_frame: int
    impact_time_s: float
    impact_detected: bool
    markers: MarkerData
    model: ArmModel
    lengths: dict[str, float]
    racket: dict = field(default_factory=dict)
    source: str = ""
    warnings: list[str] = field(default_factory=list)  # what makes this capture doubtful, carried into the trial
    gaps: GapReport = field(default_factory=GapReport)
    side: str = "right"
    up: str = "z"

    def summary(self) -> dict:
        return {
            "source": self.source, "frames": len(self.time_s), "rate_hz": self.markers.rate_hz,
            "impact_frame": self.impact_frame, "impact_time_s": self.impact_time_s,
            "impact_detected": self.impact_detected, "side": self.side, "up": self.up,
            "window_ms": [float(-self.time_s[0] * 1e3), float(self.time_s[-1] * 1e3)],
            "filled_by_replace4": self.model.filled, "gaps_filled": self.gaps.filled,
            "gaps_open": self.gaps.as_dict()["open"], **self.lengths,
            "noise_sd": self.history.noise_sd, **{f"racket_{k}": v for k, v in self.racket.items()},
            "warnings": list(self.warnings),
        }


# Sampling: the ball is on the strings for about 4 ms (Table 4.1); two frames inside the contact need
# a frame every 2 ms or less.
CONTACT_S = 0.004
MIN_RATE_HZ = 2 / CONTACT_S


def rate_warning(rate_hz: float) -> str | None:
    """What a capture rate below :data:`MIN_RATE_HZ` means for the impact (None when it is enough)."""
    if rate_hz >= MIN_RATE_HZ:
        return None
    return (f"the capture's {rate_hz:g} Hz puts {1e3 / rate_hz:.1f} ms between frames, so a {CONTACT_S * 1e3:g} ms "
            f"ball contact spans {CONTACT_S * rate_hz:.2f} frames: the markers do not see the impact, the joint "
            "angles across it are the smoothing spline's bridge, and the racket's speed and face at impact are "
            f"averaged over {2e3 / rate_hz:.0f} ms. The loads then follow the model's racket and ball, not the "
            f"player's measured response; capture at {MIN_RATE_HZ:g} Hz or more (two frames within the contact) for "
            "the measured motion to mean anything at impact (docs/own-trial.md)")


def process(markers: MarkerData, *, subject: SubjectMarkers | None = None, static: MarkerData | None = None,
            impact_time_s: float | None = None, impact_frame: int | None = None,
            window_ms: tuple[float, float] = impact_mod.DEFAULT_WINDOW_MS, elbow_reference: str = "appendix2",
            racket_name: str = "lm8-75", side: str = "right", up: str = "z",
            max_gap_frames: int = DEFAULT_MAX_GAP_FRAMES) -> Capture:
    """Run the marker model and the smoothing on marker data (see the module notes). ``up``: the
    capture's vertical axis; ``side``: the hand holding the racket (left: mirrored,
    :mod:`~backhand.capture.laboratory`); gaps are filled first (:mod:`~backhand.capture.gaps`)."""
    subject = subject or SubjectMarkers()
    markers = in_model_laboratory(markers, up, side)
    positions = racket_mod.canonical(markers.positions)
    _require_arm(positions, markers.source)
    positions, gap_report = fill_gaps(positions, ARM_MARKERS + OPTIONAL, [racket_mod.RACKET_MARKERS], max_gap_frames)
    model = arm_model(positions, subject, markers.source, elbow_reference)
    values = chain_inputs(model)
    time = markers.time_s
    racket = racket_mod.has_racket(positions)
    if impact_time_s is None and impact_frame is None:
        if not racket:
            raise InputError("--impact-time", "no impact time given and no racket markers to detect it from",
                             f"give --impact-time/--impact-frame or label {', '.join(racket_mod.RACKET_MARKERS)}")
        head = np.mean([positions[k] for k in racket_mod.RACKET_MARKERS[:4]], axis=0)
        index, detected = impact_mod.detect_from_acceleration(time, head), True
    else:
        index, detected = impact_mod.frame_of(time, markers.first_frame, impact_time_s, impact_frame), False
    window = impact_mod.crop_indices(time, index, window_ms)
    refuse_open_gaps(gap_report, window, markers.rate_hz, markers.first_frame, max_gap_frames, ARM_MARKERS,
                     markers.n_frames)
    t = time[window] - time[index]
    raw = values[window].copy()
    raw[:, 0:3] -= values[index, 0:3]  # origin: the thorax centre at impact
    ok = np.all(np.isfinite(raw), axis=1)
    if ok.sum() < MIN_SAMPLES:
        gaps = markers.subset(window.start, window.stop).gaps()
        worst = max(gaps, key=gaps.get)
        raise InputError(worst, f"only {int(ok.sum())} usable frames in the window ({gaps[worst]} missing)",
                         "widen --window-ms or fill the marker's gaps")
    if not np.isfinite(values[index]).all():
        lost = [k for k in (*THORAX_CLUSTER, *ARM_MARKERS) if not np.isfinite(positions[k][index]).all()]
        raise InputError(lost[0] if lost else "--impact-time",
                         f"missing at the impact frame {index + markers.first_frame}"
                         + (f" (with {', '.join(lost[1:])})" if lost[1:] else ""),
                         "fill the gap in the capture software, or bridge it with --max-gap-frames")
    history = JointAngleHistory(t[ok], raw[ok], source=markers.source)
    smoothed, _, _ = history.evaluate(t[ok])
    if static is not None:
        static = in_model_laboratory(static, up, side)
    lengths = segment_lengths(arm_model(racket_mod.canonical(static.positions), subject, static.source,
                                        elbow_reference) if static is not None else model)
    lengths["shoulder_offset_m"] = subject.shoulder_offset_m
    lengths["inertia_upper_arm_length_m"] = lengths["upper_arm_length_m"] - subject.shoulder_offset_m
    info = {}
    if racket:
        centre, frame = racket_mod.racket_frame(positions)
        info["in_hand_orientation_rad"] = racket_mod.orientation_in_hand(model.frames["hand"], frame, window).tolist()
        info["grip_point_from_butt_m"] = float(np.nanmedian(racket_mod.grip_point(positions, model.hand_point)[window]))
        dt = 1.0 / markers.rate_hz
        if 0 < index < len(time) - 1:
            info["velocity_m_s"] = ((centre[index + 1] - centre[index - 1]) / (2 * dt)).tolist()
        speeds = racket_mod.listing_speeds(time, index, model.frames["hand"], model.hand_point, positions, frame)
        if speeds is not None:
            info["in_hand_handle_velocity_m_s"], info["in_hand_angle_rates_rad_s"] = speeds
        ball = next((positions[k] for k in racket_mod.BALL_MARKERS if k in positions), None)
        if ball is not None and np.isfinite(ball[index]).all():
            offset = racket_mod.impact_offset(centre[index:index + 1], frame[index:index + 1], ball[index:index + 1])[0]
            info["impact_offset_m"] = offset.tolist()
            info["impact_point"] = racket_mod.nearest_node(offset, racket_name)
            info["ball_position_m"] = (ball[index] - values[index, 0:3]).tolist()
    warnings = [w for w in (rate_warning(markers.rate_hz),) if w]
    if not racket:
        warnings.append("no racket markers (RKT1..RKT6): the racket's orientation and speeds in the hand are the "
                        "template's and it starts at rest in the hand")
    elif "in_hand_handle_velocity_m_s" not in info:
        warnings.append("the racket's speeds in the hand could not be estimated (too few frames before impact): it "
                        "starts at rest in the hand")
    return Capture(t[ok], raw[ok], smoothed, history, index + markers.first_frame, float(time[index]), detected,
                   markers, model, lengths, info, markers.source, warnings, gap_report, side, up)


def _require_arm(positions: dict, source: str) -> None:
    absent = [k for k in REQUIRED if k not in positions]
    if absent:
        raise InputError(absent[0], f"required marker missing from {source or 'the marker data'}",
                         f"label it (the model needs {', '.join(REQUIRED)}; a left-handed player: --side left)")


def from_c3d(path, *, static=None, subject=None, **kwargs) -> Capture:
    """Read a C3D file (and optionally a static trial and a subject file) and :func:`process` it."""
    markers = read_c3d(path)
    static_data = read_c3d(static, "--static") if static is not None else None
    return process(markers, subject=load_subject(subject) if not isinstance(subject, SubjectMarkers) else subject,
                   static=static_data, **kwargs)


def write_motion_csv(capture: Capture, path) -> None:
    meta = {"source": f"{capture.source} (C3D, marker model of Appendix 2, quintic smoothing splines)",
            "reconstructed": "false", "impact_time_s": "0",
            "impact_frame": str(capture.impact_frame),
            "upper_arm_length_m": f"{capture.lengths['upper_arm_length_m']:.4f}",
            "forearm_length_m": f"{capture.lengths['forearm_length_m']:.4f}"}
    write_csv(path, capture.time_s, capture.smoothed, meta)


MEASURED_OPTIONS = {  # what a user may give from-c3d, -> the trial file's path (docs/own-trial.md)
    "ball_velocity_in_m_s": "impact.ball_inbound_velocity_m_s",
    "ball_speed_in_m_s": "impact.ball_inbound_velocity_m_s",
    "ball_velocity_out_m_s": "performance.ball_outbound_velocity_m_s",
    "ball_speed_out_m_s": "performance.ball_outbound_velocity_m_s",
    "contact_time_ms": "performance.contact_time_ms",
    "impact_point": "trial.impact_point",
    "string_tension_lbs": "trial.string_tension_lbs",
    "racket": "trial.racket",
}


IN_HAND_FIT_MS = IN_HAND_FIT_S * 1e3


def _speed_along(template_vector, speed: float) -> list[float]:
    v = np.asarray(template_vector, dtype=float)
    norm = float(np.linalg.norm(v))
    return [round(float(x), 6) for x in (v / norm * speed if norm > 0 else v)]


def write_trial_file(capture: Capture, path, template=None, number: int = 99, measured: dict | None = None,
                     subject_file: str | Path | None = None, folder: str | Path | None = None) -> Path:
    """A trial TOML shaped like ``presets/trials/trial-36.toml`` with the motion CSV beside it
    (``<stem>-motion.csv``). What the markers measure, and what the user measured (``measured``,
    keys of :data:`MEASURED_OPTIONS`: a radar gun's speed, a high-speed camera's contact time, ...),
    replace the template trial's values; the rest carry over, each source saying
    ``template <name>: ...`` (the trial's ``borrowed`` list). ``subject_file``: the player's file,
    named in the trial's ``[subject]`` table, relative to ``folder``: where the trial file will live
    (default: the folder of ``path``; a staged write gives its destination)."""
    from backhand.trials.trial_file import BORROWED_DIRECTION, TEMPLATE_PREFIX, load_trial, trial_file_text

    template = template or load_trial(36, with_motion=False)
    path = Path(path)
    csv_path = path.with_name(path.stem + "-motion.csv")
    write_motion_csv(capture, csv_path)
    values = {k: template.preset.values[k] for k in template.preset.values}
    sources = {k: f"{TEMPLATE_PREFIX}{template.name}: {template.sources.get(k, '')}" for k in values}
    by_markers = f"measured: {capture.source} (backhand motion from-c3d)"
    found = {"trial.number": number, "reconstructed": False}
    r = capture.racket
    if "in_hand_orientation_rad" in r:
        found["racket_in_hand.orientation_rad"] = [round(x, 6) for x in r["in_hand_orientation_rad"]]
    if "velocity_m_s" in r:
        found["impact.racket_velocity_m_s"] = [round(x, 4) for x in r["velocity_m_s"]]
    if "impact_point" in r:
        found["trial.impact_point"] = r["impact_point"]
        found["impact.ball_position_m"] = [round(x, 6) for x in r["ball_position_m"]]
    for k, v in found.items():
        values[k], sources[k] = v, by_markers
    # The in-hand speeds: the racket markers' estimate, else at rest (the template's, trial 36's, are
    # the listing's U17..U22 and belong to its own racket).
    for k, key in (("racket_in_hand.handle_velocity_m_s", "in_hand_handle_velocity_m_s"),
                   ("racket_in_hand.angle_rates_rad_s", "in_hand_angle_rates_rad_s")):
        if key in r:
            values[k], sources[k] = r[key], f"{by_markers}; slope over the {IN_HAND_FIT_MS:g} ms before impact"
        else:
            values[k] = [0.0, 0.0, 0.0]
            sources[k] = "not estimated (no racket markers): the racket starts at rest in the hand (assumed)"
    warnings = list(capture.warnings)
    for option, value in (measured or {}).items():
        if value is None:
            continue
        if option not in MEASURED_OPTIONS:
            raise InputError(option, "is not a measured value of a trial", f"use {', '.join(MEASURED_OPTIONS)}")
        target = MEASURED_OPTIONS[option]
        given = f"measured by the user (motion from-c3d --{option.replace('_', '-')})"
        if option in ("ball_speed_in_m_s", "ball_speed_out_m_s"):
            values[target] = _speed_along(template.preset.values[target], float(value))
            sources[target] = f"{given}: speed {float(value):g} m/s; {BORROWED_DIRECTION} {template.name}"
        else:
            values[target] = [float(x) for x in value] if isinstance(value, list | tuple) else value
            sources[target] = given
    if measured and measured.get("string_tension_lbs") is not None:
        warnings.append(f"the stringbed is the racket preset's ({values['trial.racket']}); the measured tension "
                        f"{float(measured['string_tension_lbs']):g} lbs is recorded, not simulated: build a racket at "
                        "that tension with `backhand racket from-specs` and give it with --racket")
    ball_in, racket_v = sources["impact.ball_inbound_velocity_m_s"], sources["impact.racket_velocity_m_s"]
    if not ball_in.startswith(TEMPLATE_PREFIX) or not racket_v.startswith(TEMPLATE_PREFIX):
        relative = (np.asarray(values["impact.racket_velocity_m_s"])
                    - np.asarray(values["impact.ball_inbound_velocity_m_s"]))
        values["impact.relative_velocity_m_s"] = [round(float(x), 4) for x in relative]
        both = not ball_in.startswith(TEMPLATE_PREFIX) and not racket_v.startswith(TEMPLATE_PREFIX) \
            and BORROWED_DIRECTION not in ball_in
        sources["impact.relative_velocity_m_s"] = (
            "derived: racket minus ball velocity, both measured" if both else
            f"derived: racket minus ball velocity, one of them {BORROWED_DIRECTION} {template.name} or its value "
            f"({TEMPLATE_PREFIX.strip()})")
    values["capture.warnings"] = warnings
    sources["capture.warnings"] = "backhand motion from-c3d: what makes this capture doubtful"
    if subject_file is not None:
        home = Path(folder) if folder is not None else path.parent
        values["subject.file"] = os.path.relpath(Path(subject_file).resolve(), home.resolve())
        sources["subject.file"] = "the player's subject file (backhand motion from-c3d --subject)"
    values["motion.file"] = csv_path.name  # read by simulate --trial-file, relative to this file
    sources["motion.file"] = "the joint angles written beside this file by backhand motion from-c3d"
    description = f"Motion-capture trial from {capture.source}; values not measured come from {template.name}."
    text = trial_file_text(values, sources, path.stem, description,
                           f"Trial from motion capture: {capture.source}. Motion: {csv_path.name} (measured).")
    path.write_text(text, encoding="utf-8")
    return csv_path


__all__ = ["Capture", "process", "from_c3d", "write_motion_csv", "write_trial_file", "SIGNAL_NAMES"]
