"""OpenSim models in and out (the optional ``opensim`` extra): a model's paths sampled and fitted as
polynomials (:mod:`backhand.muscles.paths`), and the project's own paths built back into an
OpenSim model, the oracle the tests hold them against.

Coordinates: the chain's four angles against the OpenSim upper-limb models' names and senses
(Gonzalez, Buchanan & Delp 1997's wrist.osim, and Holzbaur, Murray & Delp 2005, share them). In
wrist.osim ``pro_sup`` grows with pronation from the anatomical (supinated) forearm at zero, which
the palm's direction and the flexor carpi radialis's pronating moment arm both show, so the
chain's supination is its negative; the other three agree in zero and sense.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from backhand.errors import InputError
from backhand.muscles.paths import COORDINATES, PolynomialPath, fit_errors, fit_path

# chain coordinate -> (OpenSim coordinate, sign)
COORDINATE_MAP = {"elbow_flexion": ("elbow_flexion", 1.0), "forearm_supination": ("pro_sup", -1.0),
                  "wrist_flexion": ("flexion", 1.0), "wrist_ulnar_deviation": ("deviation", 1.0)}
# The postures sampled (chain convention, rad): the ranges of wrist.osim's coordinates, widened to
# the bundled trials' forearm (pronated to -133 deg) and wrist (ulnar deviation to 35 deg).
SAMPLED_RANGES = {"elbow_flexion": (0.0, math.radians(130.0)),
                  "forearm_supination": (math.radians(-150.0), math.radians(60.0)),
                  "wrist_flexion": (math.radians(-70.0), math.radians(70.0)),
                  "wrist_ulnar_deviation": (math.radians(-25.0), math.radians(40.0))}
CROSSING_MM = 0.5  # a unit crosses a coordinate when its moment arm reaches this anywhere
EXTRA = "pip install 'backhand[opensim]'"


def opensim():
    try:
        import opensim as module  # the optional extra: only these functions need it
    except ImportError:
        raise InputError("muscles.model", "OpenSim is not installed", f"install it ({EXTRA})") from None
    module.Logger.setLevelString("error")
    return module


def _load(path: str | Path):
    osim = opensim()
    if not Path(path).is_file():
        raise InputError("muscles.model", f"no OpenSim model at {path}", "give the path of a .osim file")
    model = osim.Model(str(path))
    state = model.initSystem()
    return osim, model, state


def sample_model(path: str | Path, units: dict[str, str], n: int, seed: int = 0) -> dict:
    """Lengths (m) and moment arms (m, chain senses) of the model's muscles ``units`` (our name ->
    the model's) at ``n`` random postures (uniform over :data:`SAMPLED_RANGES`, seeded)."""
    _, model, state = _load(path)
    coordinates = model.getCoordinateSet()
    missing = [name for name, _ in COORDINATE_MAP.values() if not coordinates.contains(name)]
    if missing:
        raise InputError("muscles.model", f"{path} has no coordinate {missing[0]!r}",
                         f"a model with the coordinates {', '.join(n for n, _ in COORDINATE_MAP.values())}")
    muscles = model.getMuscles()
    absent = [theirs for theirs in units.values() if not muscles.contains(theirs)]
    if absent:
        raise InputError("muscles.model", f"{path} has no muscle {absent[0]!r}", "name muscles the model has")
    rng = np.random.default_rng(seed)
    low, high = np.array([SAMPLED_RANGES[c] for c in COORDINATES]).T
    q = rng.uniform(low, high, size=(n, len(COORDINATES)))
    lengths = np.empty((n, len(units)))
    arms = np.zeros((n, len(units), len(COORDINATES)))
    handles = [coordinates.get(COORDINATE_MAP[c][0]) for c in COORDINATES]
    signs = [COORDINATE_MAP[c][1] for c in COORDINATES]
    unit_handles = [muscles.get(theirs) for theirs in units.values()]
    for i, posture in enumerate(q):
        for handle, sign, value in zip(handles, signs, posture, strict=True):
            handle.setValue(state, sign * value, False)
        model.assemble(state)
        model.realizePosition(state)
        for k, muscle in enumerate(unit_handles):
            lengths[i, k] = muscle.getLength(state)
            for j, (handle, sign) in enumerate(zip(handles, signs, strict=True)):
                arms[i, k, j] = sign * muscle.computeMomentArm(state, handle)
    return {"q": q, "lengths": lengths, "moment_arms": arms}


def forearm_length(path: str | Path) -> float:
    """The model's elbow-to-wrist distance (m): the ulna's origin to the wrist's rotation centre
    (wrist.osim's ``rotaxis`` body) at the default posture."""
    _, model, state = _load(path)
    model.realizePosition(state)
    bodies = model.getBodySet()
    for name in ("ulna", "rotaxis"):
        if not bodies.contains(name):
            raise InputError("muscles.model", f"{path} has no body {name!r}", "a wrist.osim-like model")
    a, b = (np.array(bodies.get(name).getPositionInGround(state).to_numpy()) for name in ("ulna", "rotaxis"))
    return float(np.linalg.norm(b - a))


def fit_model(path: str | Path, units: dict[str, str], *, degree: int = 4, n: int = 3000, n_check: int = 800,
              seed: int = 0) -> dict:
    """Fit every unit's path; errors from postures not used in the fit. Returns
    ``{"paths": {unit: PolynomialPath}, "errors": {unit: {...}}, "forearm_length_m": ...}``."""
    fit = sample_model(path, units, n, seed)
    check = sample_model(path, units, n_check, seed + 1)
    paths, errors = {}, {}
    for k, unit in enumerate(units):
        arms = fit["moment_arms"][:, k, :]
        crossed = tuple(j for j in range(len(COORDINATES)) if np.abs(arms[:, j]).max() * 1e3 >= CROSSING_MM)
        paths[unit] = fit_path(fit["q"], fit["lengths"][:, k], arms, crossed, degree)
        errors[unit] = fit_errors(paths[unit], check["q"], check["lengths"][:, k], check["moment_arms"][:, k, :])
    return {"paths": paths, "errors": errors, "forearm_length_m": forearm_length(path)}


def model_from_paths(paths: dict[str, PolynomialPath]):
    """An OpenSim model with the chain's four angles as coordinates of one body each (the path
    functions only read the coordinates) and each unit's path a ``FunctionBasedPath`` holding the
    unit's polynomial: OpenSim then computes length and moment arms from the project's own
    coefficients, independently of :mod:`backhand.muscles.paths`."""
    osim = opensim()
    model = osim.Model()
    parent = model.getGround()
    names = [f"q_{c}" for c in COORDINATES]
    for coordinate, name in zip(COORDINATES, names, strict=True):
        body = osim.Body(f"body_{coordinate}", 1.0, osim.Vec3(0), osim.Inertia(1.0))
        joint = osim.PinJoint(f"joint_{coordinate}", parent, body)
        joint.updCoordinate().setName(name)
        joint.updCoordinate().setRangeMin(-10.0)
        joint.updCoordinate().setRangeMax(10.0)
        model.addBody(body)
        model.addJoint(joint)
        parent = body
    for unit, path in paths.items():
        function = osim.MultivariatePolynomialFunction(osim.Vector(_opensim_order(path).tolist()),
                                                       len(path.crossed), path.degree)
        function_path = osim.FunctionBasedPath()
        function_path.setName(f"path_{unit}")
        function_path.setCoordinatePaths([f"/jointset/joint_{COORDINATES[j]}/{names[j]}" for j in path.crossed])
        function_path.setLengthFunction(function)
        actuator = osim.PathActuator()
        actuator.setName(unit)
        actuator.set_path(function_path)
        model.addForce(actuator)
    model.finalizeConnections()
    return model


def _opensim_order(path: PolynomialPath) -> np.ndarray:
    """Our coefficients in MultivariatePolynomialFunction's term order, scaled as the path is."""
    powers = path.powers[:, list(path.crossed)]
    index = {tuple(row): k for k, row in enumerate(powers)}
    ordered = []
    dims = len(path.crossed)
    for exps in _opensim_terms(dims, path.degree):
        ordered.append(path.scale * path.coefficients[index[exps]])
    return np.array(ordered)


def _opensim_terms(dims: int, order: int):
    """MultivariatePolynomialFunction's terms, total degree <= order: nested loops over each
    coordinate's exponent, the first coordinate's outermost (for two: 1, y, y^2, x, xy, x^2)."""
    def rec(k, remaining):
        if k == dims:
            yield ()
            return
        for e in range(remaining + 1):
            for rest in rec(k + 1, remaining - e):
                yield (e, *rest)
    yield from rec(0, order)


def paths_toml(fitted: dict, units: dict[str, str], source: str) -> str:
    """A fitted model's paths as the path file :func:`backhand.muscles.model.fitted_paths` reads."""
    text = json.dumps  # a JSON string or list of numbers and strings is also TOML
    lines = ["# Generated by `backhand muscles fit`: each unit's musculotendon length as a polynomial of the",
             "# chain's angles (backhand.muscles.paths); errors from postures not used in the fit.",
             "[meta]", f"source = {text(source)}", f"forearm_length_m = {fitted['forearm_length_m']!r}",
             f"coordinates = {text(list(COORDINATES))}", ""]
    for unit, path in fitted["paths"].items():
        lines += [f"[{unit}]", f"model_muscle = {text(units[unit])}",
                  f"crossed = {text([COORDINATES[j] for j in path.crossed])}", f"degree = {path.degree}",
                  f"coefficients = {text([float(c) for c in path.coefficients])}"]
        lines += [f"{key} = {value!r}" for key, value in fitted["errors"][unit].items()] + [""]
    return "\n".join(lines)


def architecture(path: str | Path, units: dict[str, str]) -> dict[str, float]:
    """The model's maximal force, optimal fibre and tendon slack lengths and pennation of each unit,
    as ``muscles.*`` values (keyed without the prefix)."""
    _, model, _ = _load(path)
    muscles = model.getMuscles()
    out = {}
    for unit, theirs in units.items():
        m = muscles.get(theirs)
        out |= {f"{unit}.max_isometric_force_n": m.getMaxIsometricForce(),
                f"{unit}.optimal_fibre_length_m": m.getOptimalFiberLength(),
                f"{unit}.tendon_slack_length_m": m.getTendonSlackLength(),
                f"{unit}.pennation_rad": m.getPennationAngleAtOptimalFiberLength()}
    return out


def user_model(path: str | Path, units: dict[str, str]) -> tuple[dict[str, float], str]:
    """A user's .osim model for the units it has (by the bundled model's muscle names): their
    architecture, and their paths fitted once per file content and kept in the model cache (a
    fit samples the model some ten thousand times: about a minute)."""
    from backhand.files import write_atomic
    from backhand.mechanics.cache import cache_dir, source_digest

    _, model, _ = _load(path)
    present = {unit: theirs for unit, theirs in units.items() if model.getMuscles().contains(theirs)}
    if not present:
        raise InputError("muscles.model", f"{path} has none of the muscles {', '.join(sorted(units.values()))}",
                         "a model with Gonzalez et al. 1997's muscle names (ECRB, ECRL, ...)")
    digest = source_digest((), Path(path).read_bytes().hex(), json.dumps(present, sort_keys=True))[:16]
    cached = cache_dir() / "muscle_paths" / f"{Path(path).stem}-{digest}.toml"
    if not cached.is_file():
        cached.parent.mkdir(parents=True, exist_ok=True)
        fitted = fit_model(path, present)
        write_atomic(cached, paths_toml(fitted, present, f"fitted to {Path(path).name}").encode())
    return architecture(path, present), cached.read_text(encoding="utf-8")
