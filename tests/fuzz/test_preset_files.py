"""Preset files of every kind (racket, ball, measurements, skinfolds, strength), mutated: each
required value made text, absurd or absent; undecodable bytes, broken TOML, a malformed [meta],
malformed {value, source} leaves, unknown keys, optional fields of the wrong type; a folder or a
FIFO named like a preset. Every one is refused with exit 2 naming the file's field, no traceback."""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping

import pytest
from contract import assert_refused

from backhand.player.composition import SKINFOLD_SCHEMA
from backhand.player.measurements import SCHEMA as MEASUREMENT_SCHEMA
from backhand.player.strength import SCHEMA as STRENGTH_SCHEMA
from backhand.presets import PRESET_ROOT, flatten
from backhand.presets.ball import BALL_SCHEMA
from backhand.presets.racket import RACKET_SCHEMA

# kind: (bundled file, schema, the command that reads a file of that kind)
KINDS = {
    "racket": ("rackets/lm8-57.toml", RACKET_SCHEMA,
               lambda f: ["experiment", "static", "--racket", f, "--mass", "1", "--json"]),
    "ball": ("balls/pro-penn-titanium.toml", BALL_SCHEMA,
             lambda f: ["experiment", "plate", "--speed", "25", "--ball", f, "--json"]),
    "measurements": ("subjects/glynn-2007.toml", MEASUREMENT_SCHEMA,
                     lambda f: ["subject", "inertia", "--measurements", f, "--json"]),
    "skinfolds": ("subjects/glynn-2007-skinfolds.toml", SKINFOLD_SCHEMA,
                  lambda f: ["subject", "composition", "--skinfolds", f, "--json"]),
    "strength": ("strength/glynn-2007.toml", STRENGTH_SCHEMA,
                 lambda f: ["subject", "strength", "--joint", "elbow", "--movement", "flexion", "--preset", f,
                            "--json"]),
}


def toml_value(value) -> str:
    """A small TOML writer for the test's own files (the standard library only reads TOML)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, int | float):
        return repr(value) if value == value and abs(value) != float("inf") else str(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def dotted(table: Mapping, prefix: str = "") -> dict[str, object]:
    """Leaves by dotted path, {value, source} tables kept whole (as the reader sees them)."""
    out = {}
    for key, item in table.items():
        path = f"{prefix}{key}"
        if isinstance(item, Mapping) and "value" not in item:
            out.update(dotted(item, path + "."))
        else:
            out[path] = item
    return out


def write(leaves: Mapping[str, object], prelude: str = "") -> str:
    return prelude + "".join(f"{path} = {toml_value(v)}\n" for path, v in leaves.items())


def bundled_leaves(kind: str) -> dict[str, object]:
    with (PRESET_ROOT / KINDS[kind][0]).open("rb") as handle:
        return dotted(tomllib.load(handle))


def with_value(leaves: dict, path: str, value) -> dict:
    out = dict(leaves)
    current = out[path]
    out[path] = {**current, "value": value} if isinstance(current, Mapping) else value
    return out


def absurd(spec) -> object:
    return [1e300] if spec.kind == "vector" else 1e300 if spec.kind not in ("choice", "bool") else "absurd"


def path_cases():
    """(kind, label, file text, field named): each required value as text, absurd, or absent."""
    cases = []
    for kind, (_, schema, _) in KINDS.items():
        leaves = bundled_leaves(kind)
        for path, spec in schema.specs.items():
            cases.append((kind, f"{path}=text", write(with_value(leaves, path, "tall")), path))
            cases.append((kind, f"{path}=absurd", write(with_value(leaves, path, absurd(spec))), path))
        for path in list(schema.specs)[::7]:  # absent: a sample, each names the missing path
            cases.append((kind, f"{path} missing", write({k: v for k, v in leaves.items() if k != path}), path))
    return cases


def file_cases():
    """Whole-file damage, for every kind."""
    cases = []
    for kind in KINDS:
        leaves = bundled_leaves(kind)
        body = write({k: v for k, v in leaves.items() if not k.startswith("meta.")})
        first = next(k for k in leaves if not k.startswith("meta."))
        cases += [
            (kind, "not UTF-8", b"\xff\xfe" + write(leaves).encode("utf-16-le"), "UTF-8"),
            (kind, "latin-1 comment", ("# r\xe9glage\n" + write(leaves)).encode("latin-1"), "UTF-8"),
            (kind, "broken TOML", write(leaves) + "this is = = not toml\n", "not valid TOML"),
            (kind, "meta = 5", "meta = 5\n" + body, "meta"),
            (kind, "meta.name = 5", "meta.name = 5\n" + body, "meta.name"),
            (kind, "meta.description = []", "meta.description = []\n" + body, "meta.description"),
            (kind, "empty meta.name", 'meta.name = ""\n' + body, "meta.name"),
            (kind, "leaf with an extra key", write(with_value(leaves, first, 1.0) | {
                first: {"value": 1.0, "source": "x", "unit": "kg"}}), first),
            (kind, "source = 5", write(leaves | {first: {"value": 1.0, "source": 5}}), f"{first}.source"),
            (kind, "unknown key", write(leaves) + "no_such_parameter = 1.0\n", "no_such_parameter"),
            (kind, "empty file", "", None),
        ]
    cases += [
        ("racket", "optional field of the wrong type",
         write(bundled_leaves("racket") | {"reference.unstrung_mass_kg": "banana"}), "reference.unstrung_mass_kg"),
        ("racket", "optional choice unknown",
         write(bundled_leaves("racket") | {"stringbed.pretension_variant": "sideways"}), "pretension_variant"),
        ("measurements", "height as text",
         write(with_value(bundled_leaves("measurements"), "subject.height_mm", "tall")), "subject.height_mm"),
        ("measurements", "age 1e300",
         write(with_value(bundled_leaves("measurements"), "subject.age_years", 1e300)), "subject.age_years"),
        ("measurements", "units in metres",
         write(bundled_leaves("measurements") | {"units": "m"}), "units"),
        ("skinfolds", "age 1e300",
         write(with_value(bundled_leaves("skinfolds"), "subject.age_years", 1e300)), "subject.age_years"),
        ("skinfolds", "one number, not a list",
         write(with_value(bundled_leaves("skinfolds"), "skinfolds.chest", 8.5)), "skinfolds.chest"),
        ("skinfolds", "no readings",
         write(with_value(bundled_leaves("skinfolds"), "skinfolds.chest", [])), "skinfolds.chest"),
        ("strength", "tmax below t0",
         write(bundled_leaves("strength") | {"elbow.flexion.tmax_nm": 1.0}), "elbow.flexion.tmax_nm"),
    ]
    return cases


PATH_CASES = path_cases()
FILE_CASES = file_cases()


@pytest.mark.parametrize("kind, label, text, names", PATH_CASES, ids=[f"{c[0]}:{c[1]}" for c in PATH_CASES])
def test_a_bad_value_in_a_preset_is_refused(kind, label, text, names, tmp_path, capsys, workdir):
    path = tmp_path / "user.toml"
    path.write_text(text, encoding="utf-8")
    line = assert_refused(KINDS[kind][2](str(path)), capsys, names=names)
    assert str(path) in line  # the file is named too


@pytest.mark.parametrize("kind, label, content, names", FILE_CASES, ids=[f"{c[0]}:{c[1]}" for c in FILE_CASES])
def test_a_damaged_preset_file_is_refused(kind, label, content, names, tmp_path, capsys, workdir):
    path = tmp_path / "user.toml"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    line = assert_refused(KINDS[kind][2](str(path)), capsys, names=names)
    assert label != "not UTF-8" or "line" in line  # undecodable text names where


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("make, says", [
    (lambda p: p.mkdir(), "folder"),
    (lambda p: os.mkfifo(p), "not a regular file"),
    (lambda p: None, "does not exist"),
])
def test_a_preset_path_that_is_no_file(kind, make, says, tmp_path, capsys, workdir):
    if make is not None and says == "not a regular file" and not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs here")
    path = tmp_path / "x.toml"
    make(path)
    assert_refused(KINDS[kind][2](str(path)), capsys, names=says)


def test_the_writer_round_trips_the_bundled_files():
    """The mutated files are only meaningful if the unmutated rewrite reads back the same."""
    for kind, (name, _, _) in KINDS.items():
        with (PRESET_ROOT / name).open("rb") as handle:
            original = tomllib.load(handle)
        rewritten = tomllib.loads(write(bundled_leaves(kind)))
        original.pop("meta", None)
        rewritten.pop("meta", None)
        assert flatten(rewritten) == flatten(original), kind


@pytest.mark.parametrize("kind", list(KINDS))
def test_the_unmutated_rewrite_is_accepted(kind, tmp_path, capsys, workdir):
    """Without this, a mutation test would pass on a base file that is itself refused."""
    import json

    from contract import run

    path = tmp_path / "user.toml"
    path.write_text(write(bundled_leaves(kind)), encoding="utf-8")
    status, out, err = run(KINDS[kind][2](str(path)), capsys)
    assert status == 0, err
    assert isinstance(json.loads(out), dict)
