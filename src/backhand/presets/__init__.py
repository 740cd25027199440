"""Named parameter sets: bundled TOML files with the source of every value.

A preset file holds nested tables. Each leaf is either a plain value or a table
``{ value = ..., source = "Table 5.5, part E" }``; values are addressed by dotted paths
(``stringbed.initial_tension_n``). :func:`load` validates a file against a :class:`Schema`
(:mod:`~backhand.presets.loader`); the kinds of preset have their own modules (``racket``,
``ball``, ``players``), the full set of a run is :mod:`~backhand.presets.parameter_set`.

This is the package's face: the names other packages use, from the modules that hold them.
The table of every parameter of a run is ``backhand.parameters(36)`` at the package root
(:func:`backhand.api.parameter_table`).
"""

from backhand.presets.loader import (
    PRESET_ROOT,
    Preset,
    bundled_names,
    check_regular_file,
    decode_preset,
    flatten,
    in_file,
    load,
    parse_assignments,
    read_flat,
)
from backhand.presets.spec import Schema, Spec

__all__ = ["PRESET_ROOT", "Preset", "Schema", "Spec", "bundled_names", "check_regular_file", "decode_preset",
           "flatten", "in_file", "load", "parse_assignments", "read_flat"]
