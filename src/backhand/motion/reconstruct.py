"""Builder of the bundled, reconstructed joint-angle histories of the six trials.

The document has no joint-angle curves (Appendix 3's graphs did not survive), so each trial's
motion is rebuilt from what it does give; docs/trials.md describes the method in full:

1. Impact pose (t = 0). The racket sits in the hand as the listing's grip frame (CONST20..22)
   with its handle point at the hand's mass centre (the listing's L10..L12 and Q17..Q19 cancel),
   and its impact point (geometric stringbed centre, or the node of an off-centre impact) at the
   listing's ball position relative to the thorax centre (Q34..Q36). The face normal points
   along +N2, the ball's outbound direction, turned by the trial's face tilt and yaw (our reading
   of Table 6.3's racket angles). The eleven angles and the racket's long-axis elevation are a
   least-squares solution of those six constraints (weighted to be met to micrometres) plus weak
   priors from chapter 2's literature: nearly straight elbow, carrying angle, wrist extended
   about 23 deg (Blackwell & Cole 1994), thorax side-on and leaning forward.
2. Rates at impact: the rates closest to literature-based priors (weighted least norm) that give
   the impact point exactly the racket velocity of Tables 6.3 + 4.1.
3. Histories over -0.1..+0.1 s: each rate follows one bell-shaped profile, peaking 10 ms before
   impact and falling afterwards ("the body segments slowed down just prior to contact",
   section 2.2.7); after impact the wrist is forced towards flexion (Knudson 2004, section 4.2.2).

Nothing here looks at the thesis's output tables (6.1, 6.4 to 6.13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.special import erf

from backhand.errors import InputError
from backhand.motion import rotations
from backhand.motion.chain import THORAX_FIXED_ROTATION, ChainParameters, chain_state
from backhand.motion.columns import INDEX, N_SIGNALS

BUILDER_VERSION = "2"
DEG = math.pi / 180.0

# Listing (Appendix 1) INPUT block, trial 36: racket-in-hand orientation and ball at impact.
GRIP_ORIENTATION_RAD = (-2.29, -0.31, -0.60)  # CONST20..22 (= Q20..Q22 at impact)
LISTING_BALL_POSITION_M = (-0.5809576, 0.5651189, -0.5678907)  # Q34..Q36


@dataclass(frozen=True)
class RacketGeometry:
    """Where the stringbed nodes lie on the racket's long axis E3 and across it along E1."""

    handle_to_centre_m: float  # from the handle point PRDO to the geometric stringbed centre
    row_spacing_m: float
    column_spacing_m: float
    source: str


def racket_geometry(name: str) -> RacketGeometry:
    """The stringbed layout of a racket preset, as the simulation places it: the string
    particles' positions from the pin (``backhand.components.stringbed.layout``) plus the pin's
    distance from the handle point."""
    from backhand.components.stringbed import GEOMETRY, LISTING_PARTICLE, layout
    from backhand.parameters.racket import load_racket

    r = load_racket(name)
    pos = layout({n: r[f"stringbed.geometry.{n}"] for n in GEOMETRY})
    centre, tip_row, side = pos[LISTING_PARTICLE[(0, 0)]], pos[LISTING_PARTICLE[(1, 0)]], pos[LISTING_PARTICLE[(0, 1)]]
    to_centre = r["frame.pin_from_butt_m"] - r["frame.handle_point_from_butt_m"] + centre[1]
    return RacketGeometry(to_centre, tip_row[1] - centre[1], side[0] - centre[0],
                          f"racket preset {name}: pin - handle point + the stringbed layout from the pin")


RACKET_GEOMETRY = {name: racket_geometry(name) for name in ("lm8-57", "lm8-75", "lm-prestige-57", "lm-prestige-70")}


@dataclass(frozen=True)
class Prior:
    mean: float
    sd: float
    source: str = ""


@dataclass(frozen=True)
class Priors:
    """Weak literature-based targets for the impact pose and rates (angles in rad, rad/s)."""

    thorax_opening: Prior = Prior(0.0, 15 * DEG, "side-on at impact (one-handed backhand technique, 2.2.1)")
    thorax_lean: Prior = Prior(15 * DEG, 10 * DEG, "assumed forward lean of the upper trunk")
    thorax_side_bend: Prior = Prior(0.0, 10 * DEG, "assumed")
    elbow_flexion: Prior = Prior(15 * DEG, 10 * DEG, "arm nearly straight at impact (2.2.7)")
    elbow_adduction: Prior = Prior(-10 * DEG, 5 * DEG, "valgus carrying angle (2.2.6, Challis 1991)")
    wrist_flexion: Prior = Prior(-23 * DEG, 10 * DEG, "experts: extended 23 deg (Blackwell & Cole 1994)")
    wrist_ulnar_deviation: Prior = Prior(0.0, 15 * DEG, "assumed near neutral")
    forearm_supination: Prior = Prior(-90 * DEG, 45 * DEG, "forearm near mid-pronation holding the handle, "
                                      "from full supination at zero; assumed")
    racket_elevation: Prior = Prior(0.0, 10 * DEG, "assumed near horizontal long axis")
    free_angle_sd: float = math.pi  # the shoulder angles: left to the constraints
    # Rates at impact.
    thorax_velocity_y: Prior = Prior(1.0, 0.5, "forward movement of the body (2.2.7), assumed magnitude")
    thorax_velocity_other: Prior = Prior(0.0, 0.2, "assumed")
    thorax_yaw_rate: Prior = Prior(-4.0, 2.0, "trunk rotation towards the net (2.2.7), assumed magnitude")
    thorax_other_rate: Prior = Prior(0.0, 1.0, "assumed")
    shoulder_flexion_rate_topspin: Prior = Prior(4.0, 5.0, "arm rising through a topspin drive, assumed")
    shoulder_flexion_rate_slice: Prior = Prior(-4.0, 5.0, "extension: the slice 'chops' down (4.2.2)")
    shoulder_horizontal_adduction_rate: Prior = Prior(-3.0, 5.0, "horizontal abduction of the swing, assumed")
    shoulder_external_rotation_rate: Prior = Prior(10.0, 10.0, "external rotation drives racket speed "
                                                   "(Elliott & Christmass 1995), assumed size")
    elbow_flexion_rate: Prior = Prior(-2.0, 4.0, "arm straightening through impact, small (Wang et al. "
                                      "1998), assumed")
    elbow_adduction_rate: Prior = Prior(0.0, 0.5, "carrying angle nearly constant")
    forearm_supination_rate: Prior = Prior(10.0, 10.0, "supination drives racket speed (Elliott & Christmass "
                                           "1995), assumed size")
    wrist_flexion_rate: Prior = Prior(-5.0, 5.0, "wrist moving into extension at impact (Blackwell & Cole)")
    wrist_ulnar_deviation_rate: Prior = Prior(8.0, 5.0, "wrist uncocking from radial towards ulnar "
                                              "deviation (Riek et al. 1999; Wang et al. 1998), assumed size")
    # Shape of the histories: each joint's rates follow a bell peaking before impact, proximal joints
    # earlier and broader than distal ones (the proximal-to-distal sequence of chapter 2).
    profile_peak_s: tuple[float, float, float, float] = (-0.020, -0.010, -0.005, 0.0)
    profile_width_s: tuple[float, float, float, float] = (0.100, 0.070, 0.045, 0.025)
    wrist_flexion_ramp_s: float = 0.030


@dataclass(frozen=True)
class ImpactTargets:
    """What a trial prescribes at impact (all in N, SI)."""

    racket: str
    impact_point: str  # "R,C"
    racket_velocity_m_s: tuple[float, float, float]
    face_tilt_rad: float
    face_yaw_rad: float
    groundstroke: str
    ball_position_m: tuple[float, float, float] = LISTING_BALL_POSITION_M
    wrist_flexion_after_impact_rad: float = 0.0


@dataclass
class Reconstruction:
    time_s: np.ndarray
    values: np.ndarray
    impact_values: np.ndarray
    impact_rates: np.ndarray
    racket_rotation: np.ndarray  # racket axes E1..E3 in N at impact (columns)
    impact_point_offset_m: np.ndarray  # in the hand's axes, from the wrist
    info: dict = field(default_factory=dict)


def racket_reference() -> np.ndarray:
    """Racket axes at zero tilt/yaw/elevation: long axis E3 = -N1, face normal E2 = +N2, E1 = N3."""
    return np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def racket_rotation(elevation: float, tilt: float, yaw: float) -> np.ndarray:
    """Racket axes in N: the reference raised by ``elevation`` about its normal (tip up), its
    face opened by ``tilt`` about N1, then turned by ``yaw`` about N3."""
    return rotations.rot_z(yaw) @ rotations.rot_x(tilt) @ rotations.rot_y(-elevation) @ racket_reference()


def _thorax_rotation(opening, lean, bend) -> np.ndarray:
    """Thorax body A in N: side-on (A1 = +N2 to the right shoulder, A2 = N3 up, A3 = +N1 back),
    bent sideways about A3, leaning forward about A1, opened towards the net about N3."""
    side_on = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    return (rotations.rot_z(-opening) @ rotations.axis_angle([0, 1, 0], -lean)
            @ rotations.axis_angle([1, 0, 0], -bend) @ side_on)


def _impact_point_offset(targets: ImpactTargets, params: ChainParameters) -> np.ndarray:
    """The impact point in the hand's axes, from the wrist (racket rigid in the hand at impact)."""
    geometry = RACKET_GEOMETRY[targets.racket]
    row, column = (int(v) for v in targets.impact_point.split(","))
    in_grip = np.array([column * geometry.column_spacing_m, 0.0,
                        geometry.handle_to_centre_m + row * geometry.row_spacing_m])
    return params.com_offset("hand") + rotations.matrix(*GRIP_ORIENTATION_RAD) @ in_grip


def _values(x: np.ndarray) -> np.ndarray:
    q = np.zeros(N_SIGNALS)
    q[3:6] = rotations.angles(_thorax_rotation(*x[:3]) @ THORAX_FIXED_ROTATION.T)
    q[6:14] = x[3:11]
    return q


# Start of the pose search: a solution for trial 36, so each trial converges in a few steps.
_START = np.array([-0.3, 15.3, 0.5, -45.1, 10.0, -127.5, 19.1, -9.2, -61.9, -14.1, -10.5, 4.2]) * DEG


def impact_pose(targets: ImpactTargets, priors: Priors, params: ChainParameters):
    """Angles at impact (14,), the racket's axes in N and the impact point's offset in the hand."""
    grip = rotations.matrix(*GRIP_ORIENTATION_RAD)
    offset = _impact_point_offset(targets, params)
    ball = np.asarray(targets.ball_position_m, dtype=float)
    pose_priors = [(0, priors.thorax_opening), (1, priors.thorax_lean), (2, priors.thorax_side_bend),
                   (3 + INDEX["elbow_adduction"] - 6, priors.elbow_adduction),
                   (3 + INDEX["elbow_flexion"] - 6, priors.elbow_flexion),
                   (3 + INDEX["wrist_ulnar_deviation"] - 6, priors.wrist_ulnar_deviation),
                   (3 + INDEX["wrist_flexion"] - 6, priors.wrist_flexion),
                   (3 + INDEX["forearm_supination"] - 6, priors.forearm_supination),
                   (11, priors.racket_elevation)]
    free = [3 + INDEX[n] - 6 for n in ("shoulder_flexion", "shoulder_horizontal_adduction",
                                       "shoulder_external_rotation")]
    zeros = np.zeros((1, N_SIGNALS))

    def residuals(x):
        state = chain_state([0.0], _values(x)[None], zeros, zeros, params)
        hand = state.bodies["hand"]
        racket = racket_rotation(x[11], targets.face_tilt_rad, targets.face_yaw_rad)
        # Constraints, weighted so that they hold to about a micrometre / microradian.
        # The full matrix difference: a skew-part error would also vanish for a half turn.
        turn = (hand.rotation[0] @ grip - racket).ravel()
        miss = hand.point(offset).position[0] - ball
        soft = [(x[i] - p.mean) / p.sd for i, p in pose_priors] + [x[i] / priors.free_angle_sd for i in free]
        return np.concatenate([1e4 * turn, 1e4 * miss, soft])

    result = least_squares(residuals, _START, xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=5000)
    constraint = np.abs(result.fun[:12]).max() / 1e4
    if constraint > 1e-6:
        raise InputError("trial", f"no arm pose reaches the impact point (misses by {constraint:.2g})",
                         "check the impact point and racket")
    racket = racket_rotation(result.x[11], targets.face_tilt_rad, targets.face_yaw_rad)
    return _values(result.x), racket, offset, result


def impact_rates(values: np.ndarray, targets: ImpactTargets, priors: Priors, params: ChainParameters,
                 offset: np.ndarray) -> np.ndarray:
    """Rates at impact nearest the priors (weighted) that give the impact point the measured velocity."""
    mean, sd = np.zeros(N_SIGNALS), np.zeros(N_SIGNALS)
    flexion = priors.shoulder_flexion_rate_slice if targets.groundstroke == "slice" else \
        priors.shoulder_flexion_rate_topspin
    table = {
        "thorax_x": priors.thorax_velocity_other, "thorax_y": priors.thorax_velocity_y,
        "thorax_z": priors.thorax_velocity_other, "thorax_yaw": priors.thorax_yaw_rate,
        "thorax_pitch": priors.thorax_other_rate, "thorax_roll": priors.thorax_other_rate,
        "shoulder_flexion": flexion,
        "shoulder_horizontal_adduction": priors.shoulder_horizontal_adduction_rate,
        "shoulder_external_rotation": priors.shoulder_external_rotation_rate,
        "elbow_adduction": priors.elbow_adduction_rate, "elbow_flexion": priors.elbow_flexion_rate,
        "forearm_supination": priors.forearm_supination_rate,
        "wrist_ulnar_deviation": priors.wrist_ulnar_deviation_rate,
        "wrist_flexion": priors.wrist_flexion_rate,
    }
    for name, prior in table.items():
        mean[INDEX[name]], sd[INDEX[name]] = prior.mean, prior.sd
    # The impact point's velocity is linear in the rates: one column per unit rate.
    unit = np.eye(N_SIGNALS)
    state = chain_state(np.zeros(N_SIGNALS), np.repeat(values[None], N_SIGNALS, 0), unit,
                        np.zeros((N_SIGNALS, N_SIGNALS)), params)
    jacobian = state.bodies["hand"].point(offset).velocity.T  # (3, 14)
    weight = sd**2
    target = np.asarray(targets.racket_velocity_m_s, dtype=float)
    gain = weight[:, None] * jacobian.T @ np.linalg.inv(jacobian @ (weight[:, None] * jacobian.T))
    return mean + gain @ (target - jacobian @ mean)


def _profile_integral(t, peak: float, width: float) -> np.ndarray:
    """Integral from 0 to t of the bell g(s) = exp(-((s - peak)^2 - peak^2) / width^2), g(0) = 1."""
    scale = math.exp(peak**2 / width**2) * width * math.sqrt(math.pi) / 2
    return scale * (erf((t - peak) / width) - erf(-peak / width))


def _smoothstep(w):
    w = np.clip(w, 0.0, 1.0)
    return w**3 * (10 - 15 * w + 6 * w**2)


_JOINT_GROUPS = (slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 14))  # thorax, shoulder, elbow, wrist


def histories(time_s, values0, rates0, targets: ImpactTargets, priors: Priors) -> np.ndarray:
    """(n, 14) histories: each joint's angles ride its bell-shaped rate profile, the thorax
    translates steadily, and after impact the wrist is pushed towards flexion."""
    t = np.asarray(time_s, dtype=float)
    out = values0[None, :] + rates0[None, :] * t[:, None]
    for group, peak, width in zip(_JOINT_GROUPS, priors.profile_peak_s, priors.profile_width_s, strict=True):
        shape = _profile_integral(t, peak, width)
        out[:, group] = values0[None, group] + rates0[None, group] * shape[:, None]
    out[:, INDEX["wrist_flexion"]] += targets.wrist_flexion_after_impact_rad * _smoothstep(
        t / priors.wrist_flexion_ramp_s)
    return out


def reconstruct(targets: ImpactTargets, priors: Priors | None = None, params: ChainParameters | None = None,
                time_s=None) -> Reconstruction:
    """The reconstructed histories of one trial (see the module notes)."""
    priors = priors or Priors()
    params = params or ChainParameters.listing()
    if targets.racket not in RACKET_GEOMETRY:
        raise InputError("trial.racket", f"unknown racket {targets.racket!r}",
                         f"choose one of {', '.join(RACKET_GEOMETRY)}")
    if time_s is None:
        time_s = np.round(np.arange(-50, 51) * 0.002, 6)  # -0.1 to 0.1 s at 500 Hz
    values0, racket, offset, fit = impact_pose(targets, priors, params)
    rates0 = impact_rates(values0, targets, priors, params, offset)
    values = histories(time_s, values0, rates0, targets, priors)
    info = {"racket_elevation_rad": float(fit.x[11]), "pose_prior_cost": float(np.sum(fit.fun[12:] ** 2))}
    return Reconstruction(np.asarray(time_s), values, values0, rates0, racket, offset, info)
