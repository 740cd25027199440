"""A sweep's results as one xarray Dataset: every numeric summary key a variable over the sweep's
dimensions (named as in the summary), ``failed`` and ``failure`` per run, the sampled values over
``sample``, and the spec, versions and parameter sources as attributes."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from backhand.studies.sweep.spec import SweepSpec


def _coordinate(key: str, values: list) -> dict[str, tuple]:
    """A grid dimension's coordinates: the values themselves, or for places on the face
    (pairs) a label and the two distances."""
    if key == "impact_mm":
        pairs = np.array(values, dtype=float).reshape(len(values), 2)
        return {key: (key, [f"{a:g},{b:g}" for a, b in pairs]), "impact_along_mm": (key, pairs[:, 0]),
                "impact_across_mm": (key, pairs[:, 1])}
    if all(isinstance(v, bool) for v in values):
        return {key: (key, np.array(values, dtype=np.int8))}
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return {key: (key, np.array(values, dtype=float))}
    return {key: (key, [str(v) for v in values])}


def _sampled(key: str, draws: np.ndarray) -> dict[str, tuple]:
    if key == "impact_mm":
        return {"impact_along_mm": ("sample", draws[:, 0].astype(float)),
                "impact_across_mm": ("sample", draws[:, 1].astype(float))}
    if draws.dtype == object:
        return {key: ("sample", [str(v) for v in draws])}
    return {key: ("sample", draws.astype(float))}


def build(spec: SweepSpec, done: dict[int, tuple[dict | None, str | None]], attributes: dict[str, Any]):
    import xarray as xr

    shape, dims = spec.shape, spec.dimensions
    coords: dict[str, tuple] = {}
    for key, values in spec.grid.items():
        coords |= _coordinate(key, values)
    if spec.sample_count:
        coords["sample"] = ("sample", np.arange(spec.sample_count))
        for key, draws in spec.draws.items():
            coords |= _sampled(key, draws)
    # A summary key that is also a dimension (``trial`` swept over trials) is that coordinate.
    keys = sorted({k for summary, _ in done.values() if summary for k in summary} - set(coords))
    data = {k: np.full(spec.run_count, math.nan) for k in keys}
    failed = np.zeros(spec.run_count, dtype=np.int8)
    failure = np.full(spec.run_count, "", dtype=object)
    for index, (summary, reason) in done.items():
        if summary is None:
            failed[index], failure[index] = 1, reason or "failed"
            continue
        for k, v in summary.items():
            if k in data:
                data[k][index] = v
    variables = {k: (dims, v.reshape(shape)) for k, v in data.items()}
    variables["failed"] = (dims, failed.reshape(shape))
    variables["failure"] = (dims, failure.astype(str).reshape(shape))
    dataset = xr.Dataset(variables, coords=coords)
    dataset["failed"].attrs["description"] = "1 where the run failed; its reason is in `failure`"
    dataset.attrs.update({"title": "backhand sweep", "spec": json.dumps(spec.as_dict(), default=str),
                          "runs": spec.run_count, "failed_runs": int(failed.sum()),
                          **{k: (v if isinstance(v, str | int | float) else json.dumps(v, default=str))
                             for k, v in attributes.items()}})
    return dataset


def write(dataset, path) -> None:
    """NetCDF (netCDF4 engine, every variable compressed), through a temporary name moved into place."""
    from backhand.files import write_atomic

    encoding = {name: {"zlib": True, "complevel": 4} for name, var in dataset.data_vars.items()
                if var.dtype.kind in "fi"}
    write_atomic(path, lambda tmp: dataset.to_netcdf(tmp, engine="netcdf4", encoding=encoding))
