"""Shared test set-up: compiled models go to a cache folder that persists across test runs
(set BACKHAND_CACHE_DIR to choose it), so only the first run pays for derivation."""

import os
from pathlib import Path

os.environ.setdefault("BACKHAND_CACHE_DIR", str(Path(__file__).resolve().parent.parent / ".test-cache"))
