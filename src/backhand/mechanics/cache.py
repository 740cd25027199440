"""The one on-disk cache of generated modules (compiled models, the Kane joint loads).

Every entry is Python source written by the package, named by a key that hashes every package
source it depends on (the caller lists them; a listed source that does not exist is an error,
never skipped), the package version and the versions of the libraries that print or compile it.
Each file ends in a checksum line: a file whose body does not match, or that fails to import, is
rebuilt with one warning, never trusted. Writes are atomic (a reader never sees half a file).
"""

from __future__ import annotations

import hashlib
import importlib.util
import io
import logging
import os
import pickletools
import sys
import threading
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from pathlib import Path

from backhand.errors import InputError
from backhand.files import write_atomic
from backhand.version import __version__

log = logging.getLogger(__name__)

_CHECKSUM_PREFIX = "# checksum: "
PACKAGE_DIR = Path(__file__).parent.parent


def cache_dir() -> Path:
    """Where generated modules live: $BACKHAND_CACHE_DIR, else the user cache folder."""
    root = os.environ.get("BACKHAND_CACHE_DIR")
    if root is not None and not root.strip():
        raise InputError("BACKHAND_CACHE_DIR", "is set but empty", "unset it or give a folder")
    if root:
        path = Path(root)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or (Path.home() / ".cache")
        path = Path(base) / "backhand"
    path = path / f"v{__version__}"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write-test-{os.getpid()}-{threading.get_ident()}"  # threads probe at once
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError("BACKHAND_CACHE_DIR", f"cannot use {str(path)!r} for the model cache: {exc.strerror}",
                         "point BACKHAND_CACHE_DIR at a writable folder") from None
    return path


def source_digest(sources: Iterable[str], *extra: str) -> str:
    """A hash of package source files (paths relative to the package; a folder means every
    ``.py`` file in it) and of ``extra`` strings. A missing source is a programming error."""
    digest = hashlib.sha256()
    for part in extra:
        digest.update(part.encode())
    for entry in sources:
        path = PACKAGE_DIR / entry
        if not path.exists():
            raise FileNotFoundError(f"model cache key: package source {entry!r} does not exist")
        for file in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            if "__pycache__" in file.parts:
                continue
            digest.update(str(file.relative_to(PACKAGE_DIR)).encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def _checksum(body: str) -> str:
    return hashlib.sha256(body.encode()).hexdigest()


def write_module(path: Path, source: str) -> None:
    body = source if source.endswith("\n") else source + "\n"
    write_atomic(path, (body + _CHECKSUM_PREFIX + _checksum(body) + "\n").encode())


def write_checked(path: Path, data: bytes) -> None:
    """Write a binary cache file and, beside it, its SHA-256 (``read_checked`` compares them)."""
    write_atomic(path, data)
    write_atomic(path.with_name(path.name + ".sha256"), hashlib.sha256(data).hexdigest().encode())


def read_checked(path: Path) -> bytes | None:
    """A binary cache file written by ``write_checked``, or None when it or its digest is missing
    or they do not match (a damaged file is never trusted)."""
    digest = path.with_name(path.name + ".sha256")
    try:
        data, expected = path.read_bytes(), digest.read_text().strip()
    except OSError:
        return None
    return data if hashlib.sha256(data).hexdigest() == expected else None


def is_intact(path: Path) -> bool:
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):
        return False
    head, sep, tail = text.rpartition(_CHECKSUM_PREFIX)
    return bool(sep) and tail.strip() == _checksum(head)


def module_name(path: Path) -> str:
    return f"backhand_generated_{path.stem.replace('-', '_')}"


def import_module(path: Path):
    name = module_name(path)
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


# numba's cache files next to a generated module: the index holds two pickles (numba's version,
# then the source stamp and overloads), each data file one. numba unpickles them on a function's
# first call and fails there for good when one is truncated, so they are checked before import.
_PICKLES_PER_FILE = {".nbi": 2, ".nbc": 1}


def _whole_pickles(raw: bytes) -> int:
    """How many complete pickles ``raw`` holds end to end (parsed, never executed); -1 when the
    bytes end inside one or hold anything else."""
    stream = io.BytesIO(raw)
    count = 0
    try:
        while stream.tell() < len(raw):
            for _ in pickletools.genops(stream):
                pass
            count += 1
    except Exception:  # truncated or garbled: pickletools raises ValueError and others
        return -1
    return count


def damaged_compiled(path: Path) -> str | None:
    """The first of numba's cache files of the generated module ``path`` that is truncated or
    unreadable, or None when all are whole."""
    folder = path.parent / "__pycache__"
    if not folder.is_dir():
        return None
    for file in sorted(folder.glob(f"{path.stem}.*")):
        expected = _PICKLES_PER_FILE.get(file.suffix)
        if expected is None:
            continue
        try:
            raw = file.read_bytes()
        except OSError:
            return file.name
        if _whole_pickles(raw) != expected:
            return file.name
    return None


def discard_compiled(path: Path) -> None:
    """Remove numba's on-disk compilation of a generated module (its index and data files)."""
    stem = path.stem
    folder = path.parent / "__pycache__"
    if folder.is_dir():
        for file in folder.glob(f"{stem}.*"):
            file.unlink(missing_ok=True)


_THREAD_LOCKS: dict[str, threading.Lock] = {}
_THREAD_LOCKS_GUARD = threading.Lock()


@contextmanager
def entry_lock(path: Path):
    """One loader of a cache entry at a time, across threads (a lock per entry) and processes (an
    advisory lock file beside it, where the platform has one): two first loads of one entry would
    otherwise import a module the other is rewriting, or take each other's numba files as damaged."""
    with _THREAD_LOCKS_GUARD:
        lock = _THREAD_LOCKS.setdefault(path.name, threading.Lock())
    with lock:
        try:
            import fcntl
        except ImportError:  # no advisory locks here: threads are still serialised
            yield
            return
        with open(path.with_name(f".{path.name}.lock"), "a") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)


def load_generated(key: str, generate: Callable[[], str], check: Callable[[object], None] | None = None):
    """The generated module ``key`` from the cache, built with ``generate()`` when it is missing,
    damaged or fails ``check`` (which raises on a module that does not fit)."""
    path = cache_dir() / f"{key}.py"
    with entry_lock(path):
        return _load_locked(path, generate, check)


def generated_source(key: str, generate: Callable[[], str], check: Callable[[str], None]) -> tuple[Path, str]:
    """The file and text of the generated source ``key``, never imported (importing a model module
    compiles it with numba): built with ``generate()`` when it is missing, damaged or fails
    ``check`` (which raises on a text that does not fit)."""
    path = cache_dir() / f"{key}.py"
    with entry_lock(path):
        if path.exists() and is_intact(path):
            text = path.read_text()
            try:
                check(text)
                return path, text
            except Exception as exc:  # a damaged entry is rebuilt, never trusted
                log.warning("rebuilding damaged model cache entry %s: %s", path.name, exc)
        elif path.exists():
            log.warning("rebuilding model cache entry %s: checksum mismatch", path.name)
        discard_compiled(path)
        write_module(path, generate())
        text = path.read_text()
        check(text)
        return path, text


def _load_locked(path: Path, generate: Callable[[], str], check: Callable[[object], None] | None):
    damaged = damaged_compiled(path)
    if damaged:  # the generated source may be fine: only numba's compilation is redone
        log.warning("backhand: warning: recompiling model cache entry %s: numba cache file %s is damaged",
                    path.name, damaged)
        discard_compiled(path)
    if path.exists():
        if is_intact(path):
            try:
                module = import_module(path)
                if check:
                    check(module)
                return module
            except Exception as exc:  # a damaged entry is rebuilt, never trusted
                log.warning("rebuilding damaged model cache entry %s: %s", path.name, exc)
                sys.modules.pop(module_name(path), None)
        else:
            log.warning("rebuilding model cache entry %s: checksum mismatch", path.name)
        discard_compiled(path)
    write_module(path, generate())
    sys.modules.pop(module_name(path), None)
    module = import_module(path)
    if check:
        check(module)
    return module
