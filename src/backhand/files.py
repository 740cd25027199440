"""Files written whole or not at all, the one way the package writes them.

A file is written under a hidden temporary name beside its destination (the same folder, so the
same file system), flushed to disk and renamed over the destination (``os.replace``, atomic): a
reader sees the old file or the new one, never half of one. A failure or an interrupt removes the
temporary file; a killed process leaves only a hidden ``.NAME.partial-XXXXXXXX`` name, never a file
that looks finished. Temporary files and folders get the permissions an ordinary new one would
(the umask's), not ``tempfile``'s private ones.

It imports nothing of the package and nothing heavy, so any module may use it.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Callable
from pathlib import Path

PARTIAL = ".partial-"  # in every temporary name


def temporary_beside(path: str | Path, folder: bool = False) -> Path:
    """A new empty file (``folder``: an empty folder) next to ``path``, hidden, named
    ``.STEM.partial-XXXXXXXX.SUFFIX`` (a file keeps the destination's suffix, for writers that choose
    the format by it; a folder is ``.NAME.partial-XXXXXXXX``)."""
    path = Path(path)
    for _ in range(100):
        token = secrets.token_hex(4)
        name = f".{path.name}{PARTIAL}{token}" if folder else f".{path.stem}{PARTIAL}{token}{path.suffix}"
        candidate = path.parent / name
        try:
            if folder:
                os.mkdir(candidate, 0o777)
            else:
                os.close(os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return candidate
    raise FileExistsError(f"no free temporary name beside {path}")


def publish(temporary: str | Path, path: str | Path) -> None:
    """Move a finished temporary file or folder (from :func:`temporary_beside`) over ``path``:
    its data flushed to disk first (every file in a folder), then renamed into place."""
    temporary = Path(temporary)
    for file in sorted(temporary.rglob("*")) if temporary.is_dir() else [temporary]:
        if file.is_file():
            with open(file, "rb") as handle:
                os.fsync(handle.fileno())
    os.replace(temporary, path)


def write_atomic(path: str | Path, data: bytes | str | Callable[[Path], object], encoding: str = "utf-8") -> None:
    """Write ``path`` whole or not at all: ``data`` (bytes, or text in ``encoding``), or whatever
    ``data(temporary)`` writes to the temporary path it is given (a figure's ``savefig``, a
    dataset's ``to_netcdf``). The temporary file is removed if anything fails."""
    path = Path(path)
    temporary = temporary_beside(path)
    try:
        if callable(data):
            data(temporary)
        else:
            temporary.write_bytes(data.encode(encoding) if isinstance(data, str) else data)
        publish(temporary, path)
    except BaseException:  # an interrupt or a full disk leaves no stray temporary file
        temporary.unlink(missing_ok=True)
        raise
