"""The on-disk model cache: a damaged entry is detected and rebuilt, never trusted."""

import numpy as np

from backhand.mechanics import codegen, model
from backhand.models.rigs import FACTORIES
from backhand.simulation import experiments as rigs


def test_checksum_detects_an_edited_file(tmp_path):
    path = tmp_path / "module.py"
    codegen.write_module(path, "x = 1\n")
    assert codegen.is_intact(path)
    path.write_text(path.read_text().replace("x = 1", "x = 2"))
    assert not codegen.is_intact(path)
    assert not codegen.is_intact(tmp_path / "absent.py")


def test_corrupt_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("BACKHAND_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(model, "_LOADED", {})
    first = model.compile_assembly("plate", FACTORIES["plate"])
    path = codegen.cache_dir() / f"{codegen.cache_key('plate')}.py"
    assert path.exists()
    path.write_text(path.read_text().replace("def model_rhs", "def model_rhs_broken", 1))
    monkeypatch.setattr(model, "_LOADED", {})
    rebuilt = model.compile_assembly("plate", FACTORIES["plate"])
    assert codegen.is_intact(path)
    assert rebuilt.parameters == first.parameters
    assert "def model_rhs(" in path.read_text()


def test_cache_key_follows_the_model_source():
    key = codegen.cache_key("plate")
    assert key.startswith("plate-") and codegen.source_hash() in key
    assert np.isfinite(rigs.plate(25.0)["cor"])
