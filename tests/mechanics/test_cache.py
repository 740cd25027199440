"""The one model cache: keys follow every source, a damaged entry is rebuilt, builds are reproducible."""

import subprocess
import sys

import numpy as np
import pytest

from backhand import InputError
from backhand.loads import kane
from backhand.mechanics import cache, codegen, model
from backhand.models.rigs import FACTORIES
from backhand.simulation import experiments


def test_checksum_detects_an_edited_file(tmp_path):
    path = tmp_path / "module.py"
    cache.write_module(path, "x = 1\n")
    assert cache.is_intact(path)
    path.write_text(path.read_text().replace("x = 1", "x = 2"))
    assert not cache.is_intact(path)
    assert not cache.is_intact(tmp_path / "absent.py")


def test_corrupt_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("BACKHAND_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(model, "_LOADED", {})
    first = model.compile_assembly("plate", FACTORIES["plate"])
    path = cache.cache_dir() / f"{codegen.cache_key('plate')}.py"
    assert path.exists()
    path.write_text(path.read_text().replace("def model_terms", "def model_terms_broken", 1))
    monkeypatch.setattr(model, "_LOADED", {})
    rebuilt = model.compile_assembly("plate", FACTORIES["plate"])
    assert cache.is_intact(path)
    assert rebuilt.parameters == first.parameters
    assert "def model_terms(" in path.read_text()


def test_key_hashes_every_listed_source_and_refuses_a_missing_one(tmp_path, monkeypatch):
    base = cache.source_digest(["components/ball.py"], "x")
    assert base != cache.source_digest(["components/ball.py", "components/frame.py"], "x")
    assert base != cache.source_digest(["components/ball.py"], "y")
    with pytest.raises(FileNotFoundError, match="no-such-file"):
        cache.source_digest(["components/no-such-file.py"])
    # every file the models are built from is inside the hashed sources
    for listed in codegen.MODEL_SOURCES + kane.SOURCES:
        assert (cache.PACKAGE_DIR / listed).exists(), listed
    assert codegen.cache_key("plate").startswith("plate-" + codegen.source_hash())
    assert kane.cache_key().startswith("kane-chain-")


def test_an_unusable_cache_folder_is_a_clear_error(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("BACKHAND_CACHE_DIR", str(blocker))
    with pytest.raises(InputError, match="BACKHAND_CACHE_DIR"):
        cache.cache_dir()


def test_two_builds_of_the_same_source_are_the_same_bytes():
    """The derivation runs with a fixed hash seed: two children print the same module."""
    runs = [subprocess.run([sys.executable, "-m", "backhand.mechanics.codegen", "backhand.models.rigs", "plate"],
                           env={**__import__("os").environ, "PYTHONHASHSEED": "0"}, capture_output=True, text=True,
                           check=True).stdout for _ in range(2)]
    assert runs[0] == runs[1] and "def model_terms(" in runs[0]


def test_a_model_built_from_this_cache_runs():
    assert np.isfinite(experiments.plate(25.0)["cor"])
