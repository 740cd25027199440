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
   Steps 1 to 3 alone are ``method="priors"`` (builder version 2).
4. The constrained reconstruction (``method="constrained"``, the default; builder version 3): from
   steps 1 to 3, pose, rates and the histories' shape are solved together so that the motion also
   keeps what the thesis says about its trials (:mod:`backhand.trials.constraints`: racket and
   forearm almost in line just after impact, swing torques within the subject's strength and low
   before impact, the wrist extending up to impact and flexing after it, ranges of motion), each
   statement a one-sided penalty with its documented tolerance.

Nothing here looks at the thesis's output tables (6.1, 6.4 to 6.13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from scipy.optimize import least_squares
from scipy.special import erf

from backhand.errors import InputError
from backhand.loads.chain_loads import joint_loads
from backhand.loads.held_racket import held_racket_loads, rigid_racket
from backhand.loads.strength_check import AXES, demand_ratios
from backhand.motion import rotations
from backhand.motion.chain import THORAX_FIXED_ROTATION, ChainParameters, chain_state
from backhand.motion.columns import INDEX, N_SIGNALS
from backhand.motion.racket_in_hand import relative_point_velocity
from backhand.player.strength import load_strength
from backhand.trials.constraints import Constraints, evaluate, in_line_angle

BUILDER_VERSION = "3"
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
    particles' positions from the pin (``backhand.components.face.layout``) plus the pin's
    distance from the handle point."""
    from backhand.components.face import LISTING_PARTICLE, layout
    from backhand.presets.racket import load_racket, stringbed_geometry

    r = load_racket(name)
    pos = layout(stringbed_geometry(r))
    centre, tip_row, side = pos[LISTING_PARTICLE[(0, 0)]], pos[LISTING_PARTICLE[(1, 0)]], pos[LISTING_PARTICLE[(0, 1)]]
    to_centre = r["frame.pin_from_butt_m"] - r["frame.handle_point_from_butt_m"] + centre[1]
    return RacketGeometry(to_centre, tip_row[1] - centre[1], side[0] - centre[0],
                          f"racket preset {name}: pin - handle point + the stringbed layout from the pin")


@cache
def _racket_geometries() -> dict[str, RacketGeometry]:
    """The four bundled rackets' layouts, read on first use: not at import, which would read and check
    four preset files for every command that imports this module."""
    return {name: racket_geometry(name) for name in ("lm8-57", "lm8-75", "lm-prestige-57", "lm-prestige-70")}


def __getattr__(name: str):
    if name == "RACKET_GEOMETRY":  # the public name of _racket_geometries() (PEP 562)
        return _racket_geometries()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
    # The racket's speeds in the hand at impact (the listing's U17..U19, U20..U22; zero: at rest).
    in_hand_handle_velocity_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    in_hand_angle_rates_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)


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


def _impact_point_in_grip(targets: ImpactTargets) -> np.ndarray:
    """The impact point from the handle point, in the racket's axes."""
    geometry = _racket_geometries()[targets.racket]
    row, column = (int(v) for v in targets.impact_point.split(","))
    return np.array([column * geometry.column_spacing_m, 0.0,
                     geometry.handle_to_centre_m + row * geometry.row_spacing_m])


def impact_point_offset(targets: ImpactTargets, params: ChainParameters) -> np.ndarray:
    """The impact point in the hand's axes, from the wrist (racket rigid in the hand at impact)."""
    return params.com_offset("hand") + rotations.matrix(*GRIP_ORIENTATION_RAD) @ _impact_point_in_grip(targets)


def in_hand_velocity(targets: ImpactTargets) -> np.ndarray:
    """The impact point's velocity relative to the hand at impact, in hand axes, from the trial's
    in-hand speeds: the arm's own motion must supply the rest of the racket velocity."""
    return relative_point_velocity(GRIP_ORIENTATION_RAD, targets.in_hand_handle_velocity_m_s,
                                   targets.in_hand_angle_rates_rad_s, _impact_point_in_grip(targets))


def _carried_velocity(targets: ImpactTargets, hand_rotation: np.ndarray) -> np.ndarray:
    """The velocity the arm must give the impact point, in N: the trial's racket velocity less
    what the racket's own speed in the hand adds."""
    return np.asarray(targets.racket_velocity_m_s, dtype=float) - hand_rotation @ in_hand_velocity(targets)


def _values(x: np.ndarray) -> np.ndarray:
    q = np.zeros(N_SIGNALS)
    q[3:6] = rotations.angles(_thorax_rotation(*x[:3]) @ THORAX_FIXED_ROTATION.T)
    q[6:14] = x[3:11]
    return q


# Start of the pose search: a solution for trial 36, so each trial converges in a few steps.
_START = np.array([-0.3, 15.3, 0.5, -45.1, 10.0, -127.5, 19.1, -9.2, -61.9, -14.1, -10.5, 4.2]) * DEG


def _pose_priors(priors: Priors) -> list[tuple[int, Prior]]:
    """(index into the pose vector, prior) of the pose's soft targets; the three shoulder angles
    are left to the constraints (``priors.free_angle_sd``)."""
    return [(0, priors.thorax_opening), (1, priors.thorax_lean), (2, priors.thorax_side_bend),
            (3 + INDEX["elbow_adduction"] - 6, priors.elbow_adduction),
            (3 + INDEX["elbow_flexion"] - 6, priors.elbow_flexion),
            (3 + INDEX["wrist_ulnar_deviation"] - 6, priors.wrist_ulnar_deviation),
            (3 + INDEX["wrist_flexion"] - 6, priors.wrist_flexion),
            (3 + INDEX["forearm_supination"] - 6, priors.forearm_supination),
            (11, priors.racket_elevation)]


_FREE_POSE = [3 + INDEX[n] - 6 for n in ("shoulder_flexion", "shoulder_horizontal_adduction",
                                         "shoulder_external_rotation")]


def _pose_prior_residuals(x: np.ndarray, priors: Priors) -> list[float]:
    return [(x[i] - p.mean) / p.sd for i, p in _pose_priors(priors)] + [x[i] / priors.free_angle_sd
                                                                         for i in _FREE_POSE]


HARD_WEIGHT = 1e4  # the impact conditions hold to about a micrometre / microradian


def _impact_residuals(hand_rotation: np.ndarray, point_position: np.ndarray, pose: np.ndarray,
                      targets: ImpactTargets) -> np.ndarray:
    """Racket orientation and impact point (the hand's rotation and the point's position at one
    sample) against the trial's (the full matrix difference: a skew-part error would also vanish
    for a half turn)."""
    grip = rotations.matrix(*GRIP_ORIENTATION_RAD)
    racket = racket_rotation(pose[11], targets.face_tilt_rad, targets.face_yaw_rad)
    turn = (hand_rotation @ grip - racket).ravel()
    return np.concatenate([turn, point_position - np.asarray(targets.ball_position_m, dtype=float)])


def impact_pose(targets: ImpactTargets, priors: Priors, params: ChainParameters):
    """Angles at impact (14,), the racket's axes in N and the impact point's offset in the hand."""
    offset = impact_point_offset(targets, params)
    zeros = np.zeros((1, N_SIGNALS))

    def residuals(x):
        hand = chain_state([0.0], _values(x)[None], zeros, zeros, params).bodies["hand"]
        return np.concatenate([HARD_WEIGHT * _impact_residuals(hand.rotation[0], hand.point(offset).position[0], x,
                                                               targets),
                               _pose_prior_residuals(x, priors)])

    result = least_squares(residuals, _START, xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=5000)
    constraint = np.abs(result.fun[:12]).max() / HARD_WEIGHT
    if constraint > 1e-6:  # tight priors (a player level's wrist) pull it off: the least change that meets it
        result.x = _meet_impact(result.x, targets, params)
        result.fun = residuals(result.x)
        constraint = np.abs(result.fun[:12]).max() / HARD_WEIGHT
    if constraint > 1e-6:
        raise InputError("trial", f"no arm pose reaches the impact point (misses by {constraint:.2g})",
                         "check the impact point and racket")
    racket = racket_rotation(result.x[11], targets.face_tilt_rad, targets.face_yaw_rad)
    return _values(result.x), racket, offset, result


def _rate_priors(targets: ImpactTargets, priors: Priors) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sd of each rate at impact (14,)."""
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
    return mean, sd


def _nearest_rates(values: np.ndarray, start: np.ndarray, targets: ImpactTargets, priors: Priors,
                   params: ChainParameters, offset: np.ndarray) -> np.ndarray:
    """The rates at impact nearest ``start`` (weighted by the rate priors' variances) that give
    the impact point the velocity the arm must supply."""
    _, sd = _rate_priors(targets, priors)
    # The impact point's velocity is linear in the rates: one column per unit rate.
    unit = np.eye(N_SIGNALS)
    state = chain_state(np.zeros(N_SIGNALS), np.repeat(values[None], N_SIGNALS, 0), unit,
                        np.zeros((N_SIGNALS, N_SIGNALS)), params)
    jacobian = state.bodies["hand"].point(offset).velocity.T  # (3, 14)
    weight = sd**2
    target = _carried_velocity(targets, state.bodies["hand"].rotation[0])
    gain = weight[:, None] * jacobian.T @ np.linalg.inv(jacobian @ (weight[:, None] * jacobian.T))
    return start + gain @ (target - jacobian @ start)


def impact_rates(values: np.ndarray, targets: ImpactTargets, priors: Priors, params: ChainParameters,
                 offset: np.ndarray) -> np.ndarray:
    """Rates at impact nearest the priors (weighted) that give the impact point the measured velocity."""
    return _nearest_rates(values, _rate_priors(targets, priors)[0], targets, priors, params, offset)


def _bell(t, peak, width):
    """The rate profile g (g(0) = 1), its integral from 0 and its derivative, at times ``t``."""
    g = np.exp(-((t - peak) ** 2 - peak**2) / width**2)
    scale = math.exp(peak**2 / width**2) * width * math.sqrt(math.pi) / 2
    integral = scale * (erf((t - peak) / width) - erf(-peak / width))
    return integral, g, -2.0 * (t - peak) / width**2 * g


def _smoothstep(w):
    """The quintic 10w^3 - 15w^4 + 6w^5 on [0, 1] (flat outside) and its first two derivatives in w."""
    w = np.clip(w, 0.0, 1.0)
    return w**3 * (10 - 15 * w + 6 * w**2), 30 * w**2 * (1 - w) ** 2, 60 * w * (1 - w) * (1 - 2 * w)


_JOINT_GROUPS = (slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 14))  # thorax, shoulder, elbow, wrist


@dataclass(frozen=True)
class Shape:
    """The shape of the histories around impact: per joint group (thorax, shoulder, elbow, wrist)
    the time of its peak rate and the width of its bell, and the forced wrist flexion after impact."""

    peak_s: tuple[float, ...]
    width_s: tuple[float, ...]
    wrist_flexion_after_impact_rad: float
    wrist_flexion_ramp_s: float


def motion_derivatives(time_s, values0, rates0, shape: Shape):
    """(n, 14) values, rates and accelerations: each joint's angles ride its bell-shaped rate
    profile, the thorax translates steadily, and after impact the wrist is pushed towards flexion."""
    t = np.asarray(time_s, dtype=float)
    values = values0[None, :] + rates0[None, :] * t[:, None]
    rates = np.repeat(rates0[None, :], t.size, 0)
    accelerations = np.zeros_like(values)
    for group, peak, width in zip(_JOINT_GROUPS, shape.peak_s, shape.width_s, strict=True):
        integral, g, dg = _bell(t, peak, width)
        values[:, group] = values0[None, group] + rates0[None, group] * integral[:, None]
        rates[:, group] = rates0[None, group] * g[:, None]
        accelerations[:, group] = rates0[None, group] * dg[:, None]
    ramp = shape.wrist_flexion_ramp_s
    step, slope, curve = _smoothstep(t / ramp)
    k, amount = INDEX["wrist_flexion"], shape.wrist_flexion_after_impact_rad
    values[:, k] += amount * step
    rates[:, k] += amount * slope / ramp * (t > 0)
    accelerations[:, k] += amount * curve / ramp**2 * (t > 0)
    return values, rates, accelerations


def histories(time_s, values0, rates0, targets: ImpactTargets, priors: Priors) -> np.ndarray:
    """(n, 14) histories with the priors' own shape (the prior-only reconstruction)."""
    return motion_derivatives(time_s, values0, rates0, prior_shape(targets, priors))[0]


def prior_shape(targets: ImpactTargets, priors: Priors) -> Shape:
    return Shape(tuple(priors.profile_peak_s), tuple(priors.profile_width_s),
                 targets.wrist_flexion_after_impact_rad, priors.wrist_flexion_ramp_s)


METHODS = ("constrained", "priors")
# The constrained solve's Jacobian: all perturbed candidates in one vectorised evaluation, or
# scipy's own forward differences (one evaluation per variable; kept for `backhand bench`).
JACOBIANS = ("batched", "scipy")


def reconstruct(targets: ImpactTargets, priors: Priors | None = None, params: ChainParameters | None = None,
                time_s=None, *, method: str = "constrained", constraints=None,
                jacobian: str = "batched") -> Reconstruction:
    """The reconstructed histories of one trial (see the module notes). ``method="priors"`` is the
    earlier reconstruction (impact pose, rates, then the priors' shape); ``"constrained"`` starts
    from it and solves pose, rates and shape together under the statements of
    :mod:`backhand.trials.constraints`."""
    priors = priors or Priors()
    params = params or ChainParameters.listing()
    if targets.racket not in _racket_geometries():
        raise InputError("trial.racket", f"unknown racket {targets.racket!r}",
                         f"choose one of {', '.join(_racket_geometries())}")
    if method not in METHODS:
        raise InputError("method", f"unknown reconstruction method {method!r}", f"choose one of {', '.join(METHODS)}")
    if jacobian not in JACOBIANS:
        raise InputError("jacobian", f"unknown Jacobian {jacobian!r}", f"choose one of {', '.join(JACOBIANS)}")
    if time_s is None:
        time_s = np.round(np.arange(-50, 51) * 0.002, 6)  # -0.1 to 0.1 s at 500 Hz
    values0, racket, offset, fit = impact_pose(targets, priors, params)
    rates0 = impact_rates(values0, targets, priors, params, offset)
    shape = prior_shape(targets, priors)
    info = {"method": method, "racket_elevation_rad": float(fit.x[11]),
            "pose_prior_cost": float(np.sum(fit.fun[12:] ** 2))}
    constraints = constraints or Constraints()
    if method == "constrained":
        values0, rates0, shape, racket, solved = _solve_constrained(targets, priors, params, fit.x, rates0, shape,
                                                                    constraints, jacobian)
        info.update(solved)
    else:  # the statements are reported for this motion too, not imposed
        (_, statements, _, _), = _objective(targets, priors, params, shape, constraints)(
            _pack(fit.x, rates0, shape)[None])
        info.update({"constraint_excess": statements.worst(), "constraint_measures": statements.measured,
                     "pose": fit.x.tolist()})
    values = motion_derivatives(time_s, values0, rates0, shape)[0]
    return Reconstruction(np.asarray(time_s), values, values0, rates0, racket, offset, info | {"shape": shape})


# -- the constrained reconstruction ----------------------------------------------------------------

PEAK_SD_S = 0.005  # how far each group's peak-rate time may move from the priors' (assumed)
WIDTH_SD = 0.2  # relative spread of each bell's width (assumed)
WRIST_AFTER_SD_RAD = 5 * DEG  # spread of the forced wrist flexion after impact (assumed)
VELOCITY_WEIGHT = 1e3  # the impact point's velocity holds to about a millimetre per second
_N_POSE, _N_SHAPE = 12, 9


def _split(x: np.ndarray, ramp_s: float):
    pose, rates = x[:_N_POSE], x[_N_POSE:_N_POSE + N_SIGNALS]
    shape = x[_N_POSE + N_SIGNALS:]
    return pose, rates, Shape(tuple(shape[:4]), tuple(shape[4:8]), float(shape[8]), ramp_s)


def _objective(targets: ImpactTargets, priors: Priors, params: ChainParameters, shape0: Shape,
               constraints: Constraints):
    """``assess(candidates)``: for each row (pose, rates, shape packed as in :func:`_pack`), the
    residual vector of the constrained reconstruction, the statements' evaluation and the misses
    of the impact position/orientation and velocity.

    Candidates are evaluated in batches: the chain kinematics and joint loads are vectorised over
    samples, so the forward-difference Jacobian stacks every perturbed candidate's samples into
    one call (scipy's own differencing would make one small call per variable)."""
    offset = impact_point_offset(targets, params)
    grip = rotations.matrix(*GRIP_ORIENTATION_RAD)
    racket = rigid_racket(targets.racket, _racket_geometries()[targets.racket].handle_to_centre_m)
    strength = load_strength()
    grid = constraints.grid()
    n_grid = grid.size
    impact = int(np.flatnonzero(grid == 0.0)[0])
    window = (grid >= constraints.capability_window_s[0] - 1e-12) & (grid <= constraints.capability_window_s[1] + 1e-12)
    target_velocity = np.asarray(targets.racket_velocity_m_s, dtype=float)
    relative = in_hand_velocity(targets)
    rate_mean, rate_sd = _rate_priors(targets, priors)
    peak_prior, width_prior = np.asarray(priors.profile_peak_s), np.asarray(priors.profile_width_s)
    ramp = shape0.wrist_flexion_ramp_s
    names = list(INDEX)
    torque_columns = {a.torque for a in AXES}

    def assess(candidates: np.ndarray):
        """Per candidate (rows of ``candidates``): residuals, and the statements' evaluation."""
        parts = [_split(x, ramp) for x in candidates]
        motions = [motion_derivatives(grid, _values(pose), rates, shape) for pose, rates, shape in parts]
        values, speeds, accelerations = (np.concatenate([m[i] for m in motions]) for i in range(3))
        state = chain_state(np.tile(grid, len(parts)), values, speeds, accelerations, params)
        loads = joint_loads(state, params, held_racket_loads(state, racket, GRIP_ORIENTATION_RAD, params))
        torques = {c: loads[c].to_numpy() for c in torque_columns}
        hand = state.bodies["hand"]
        point = hand.point(offset)
        in_line = in_line_angle(state, grip)
        out = []
        for j, (pose, rates, shape) in enumerate(parts):
            rows = slice(j * n_grid, (j + 1) * n_grid)
            v, w = values[rows], speeds[rows]
            win = np.arange(n_grid)[window] + j * n_grid
            ratios = demand_ratios({n: values[win, i] for i, n in enumerate(names)},
                                   {n: speeds[win, i] for i, n in enumerate(names)},
                                   {c: t[win] for c, t in torques.items()}, strength)
            statements = evaluate(constraints, grid, v, w, in_line[rows], ratios, grid[window])
            k = j * n_grid + impact
            hard = _impact_residuals(hand.rotation[k], point.position[k], pose, targets)
            velocity = point.velocity[k] + hand.rotation[k] @ relative - target_velocity
            residual = np.concatenate([
                HARD_WEIGHT * hard, VELOCITY_WEIGHT * velocity,
                _pose_prior_residuals(pose, priors),
                (rates - rate_mean) / rate_sd,
                (np.asarray(shape.peak_s) - peak_prior) / PEAK_SD_S,
                (np.asarray(shape.width_s) / width_prior - 1.0) / WIDTH_SD,
                [(shape.wrist_flexion_after_impact_rad - shape0.wrist_flexion_after_impact_rad) / WRIST_AFTER_SD_RAD],
                statements.vector(),
            ])
            out.append((residual, statements, float(np.abs(hard).max()), float(np.abs(velocity).max())))
        return out

    return assess


def _pack(pose: np.ndarray, rates: np.ndarray, shape: Shape) -> np.ndarray:
    return np.concatenate([pose, rates, shape.peak_s, shape.width_s, [shape.wrist_flexion_after_impact_rad]])


def _polish(pose: np.ndarray, rates: np.ndarray, targets: ImpactTargets, priors: Priors,
            params: ChainParameters) -> tuple[np.ndarray, np.ndarray]:
    """The least change to the solved pose and rates that meets the impact conditions exactly
    (the solve itself meets them to the weight's few micrometres): Gauss-Newton steps of least
    norm on the pose, then the rates' least-norm correction (:func:`_nearest_rates`)."""
    pose = _meet_impact(pose, targets, params)
    return pose, _nearest_rates(_values(pose), rates, targets, priors, params, impact_point_offset(targets, params))


MAX_POSE_STEP_RAD = 0.1  # a Gauss-Newton step on the pose is cut to this (far from a solution, or near a singular pose)


def _meet_impact(pose: np.ndarray, targets: ImpactTargets, params: ChainParameters) -> np.ndarray:
    """Gauss-Newton steps of least norm on the pose until it meets the impact pose exactly."""
    offset = impact_point_offset(targets, params)
    zeros = np.zeros((_N_POSE + 1, N_SIGNALS))
    for _ in range(40):
        step = 1e-7 * np.maximum(1.0, np.abs(pose))
        candidates = np.vstack([pose, pose + np.diag(step)])
        state = chain_state(np.zeros(len(candidates)), np.array([_values(x) for x in candidates]), zeros, zeros,
                            params)
        hand = state.bodies["hand"]
        positions = hand.point(offset).position
        misses = [_impact_residuals(hand.rotation[k], positions[k], x, targets) for k, x in enumerate(candidates)]
        jacobian = np.column_stack([(m - misses[0]) / h for m, h in zip(misses[1:], step, strict=True)])
        if np.abs(misses[0]).max() < 1e-13:
            break
        step = np.linalg.pinv(jacobian, rcond=1e-10) @ misses[0]
        pose = pose - step * min(1.0, MAX_POSE_STEP_RAD / max(float(np.abs(step).max()), 1e-300))
    return pose


def _solve_constrained(targets: ImpactTargets, priors: Priors, params: ChainParameters, pose0: np.ndarray,
                       rates0: np.ndarray, shape0: Shape, constraints: Constraints, jacobian_kind: str = "batched"):
    """Pose, rates at impact and shape of the histories solved together: the impact conditions as
    near-hard residuals, the literature priors as soft ones and the statements of
    :mod:`backhand.trials.constraints` as one-sided penalties, from the prior-only solution."""
    assess = _objective(targets, priors, params, shape0, constraints)
    ramp = shape0.wrist_flexion_ramp_s
    x0 = _pack(pose0, rates0, shape0)
    lower, upper = np.full(x0.size, -np.inf), np.full(x0.size, np.inf)
    first = _N_POSE + N_SIGNALS
    lower[first:first + 4], upper[first:first + 4] = -0.060, 0.0  # each group peaks before impact (2.2.7)
    lower[first + 4:first + 8], upper[first + 4:first + 8] = 0.010, 0.300
    lower[-1], upper[-1] = 0.0, 30 * DEG
    x0 = np.clip(x0, lower, upper)

    def residuals(x):
        return assess(x[None])[0][0]

    def jacobian(x):
        step = 1e-7 * np.maximum(1.0, np.abs(x))
        step = np.where(x + step > upper, -step, step)  # stay inside the bounds
        rows = assess(np.vstack([x, x + np.diag(step)]))
        base = rows[0][0]
        return np.column_stack([(r[0] - base) / h for r, h in zip(rows[1:], step, strict=True)])

    fit = least_squares(residuals, x0, jac=jacobian if jacobian_kind == "batched" else "2-point",
                        bounds=(lower, upper), x_scale="jac", max_nfev=600,
                        xtol=1e-10, ftol=1e-10)
    pose, rates, shape = _split(fit.x, ramp)
    pose, rates = _polish(pose, rates, targets, priors, params)
    (_, statements, hard, velocity), = assess(_pack(pose, rates, shape)[None])
    if hard > 1e-8 or velocity > 1e-8:
        raise InputError("trial", f"the constrained reconstruction misses the impact conditions (by {hard:.2g} m "
                         f"and {velocity:.2g} m/s)", "check the impact point, racket and velocity")
    racket_axes = racket_rotation(pose[11], targets.face_tilt_rad, targets.face_yaw_rad)
    info = {"constraint_excess": statements.worst(), "constraint_measures": statements.measured,
            "constraint_evaluations": int(fit.nfev), "racket_elevation_rad": float(pose[11]),
            "impact_miss_m": hard, "impact_velocity_miss_m_s": velocity, "pose": pose.tolist()}
    return _values(pose), rates, shape, racket_axes, info
