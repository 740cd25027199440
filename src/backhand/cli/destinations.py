"""Output destinations: checked before anything is computed, written all-or-nothing.

A command names its outputs first (:func:`check_file`, :func:`check_folder`), so a bad path fails in
a second, not after the run. Files are then written under temporary names beside their destination
and moved into place together at the end (:class:`Staged`); a failure or an interrupt removes the
temporary files, and a killed process leaves only hidden ``.*.partial-*`` names, never a file that
looks finished.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from backhand.errors import InputError
from backhand.files import PARTIAL, publish, temporary_beside


def _writable_parent(option: str, path: Path) -> None:
    folder = path.parent if str(path.parent) else Path(".")
    existing = next((p for p in (folder, *folder.parents) if p.exists()), Path("."))
    if not existing.is_dir():
        raise InputError(option, f"{existing} is a file, not a folder", "give a path inside a folder")
    try:  # a real probe: permission bits say nothing for root or on read-only and virtual file systems
        handle, probe = tempfile.mkstemp(prefix=f".backhand-probe{PARTIAL}", dir=existing)
        os.close(handle)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(option, f"cannot write into {existing} ({exc.strerror})",
                         "choose a folder you can write to") from None


def plot_formats() -> tuple[str, ...]:
    """The figure formats matplotlib can write here (png, pdf, svg, ...)."""
    from matplotlib.figure import Figure

    return tuple(sorted(Figure().canvas.get_supported_filetypes()))


def check_file(option: str, text: str | None, formats: tuple[str, ...] = ()) -> Path | None:
    """A file destination that can be written, refused (InputError naming ``option``) otherwise;
    ``formats``: the accepted suffixes (without the dot), any when empty."""
    if text is None:
        return None
    if not str(text).strip():
        raise InputError(option, "is empty", f"give a file name, or leave {option} out")
    path = Path(text)
    if path.is_dir() or str(text).endswith(("/", os.sep)):
        raise InputError(option, f"{text} is a folder", "give a file name")
    suffix = path.suffix.lower().lstrip(".")
    if formats and suffix not in formats:
        raise InputError(option, f"cannot write {text!r}: {('.' + suffix) if suffix else 'no'} suffix is not a "
                         "format this can write", f"end the name in one of .{', .'.join(formats)}")
    if path.exists() and not path.is_file():
        raise InputError(option, f"{text} exists and is not a regular file", "give another file name")
    _writable_parent(option, path)
    return path


def check_folder(option: str, text: str | None) -> Path | None:
    """A folder destination: an existing folder, or one that can be made."""
    if text is None:
        return None
    if not str(text).strip():
        raise InputError(option, "is empty", f"give a folder, or leave {option} out")
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise InputError(option, f"{text} is a file", "give a folder for the outputs")
    _writable_parent(option, path)
    return path


class Staged:
    """Temporary files beside their destinations, moved into place together by :meth:`commit`.

    Use as a context manager: leaving it by an exception (or Ctrl-C) removes every temporary file
    and leaves the destinations as they were."""

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []
        self._scratch: list[Path] = []

    def folder(self, beside: Path) -> Path:
        """A hidden scratch folder next to ``beside`` for writers that name their own companion
        files; register what they wrote there with :meth:`adopt`."""
        beside = Path(beside)
        beside.parent.mkdir(parents=True, exist_ok=True)
        scratch = temporary_beside(beside, folder=True)
        self._scratch.append(scratch)
        return scratch

    def last_folder(self) -> Path:
        return self._scratch[-1]

    def adopt(self, temporary: Path, destination: Path) -> None:
        self._pending.append((Path(temporary), Path(destination)))

    def path(self, destination: Path) -> Path:
        """Where to write ``destination`` for now (same folder and suffix, a hidden name)."""
        destination = Path(destination)
        destination.parent.mkdir(parents=True, exist_ok=True)
        temporary = temporary_beside(destination)
        self._pending.append((temporary, destination))
        return temporary

    def commit(self) -> None:
        for temporary, destination in self._pending:
            publish(temporary, destination)
        self._pending.clear()
        self._remove_scratch()

    def discard(self) -> None:
        for temporary, _ in self._pending:
            temporary.unlink(missing_ok=True)
        self._pending.clear()
        self._remove_scratch()

    def _remove_scratch(self) -> None:
        for scratch in self._scratch:
            shutil.rmtree(scratch, ignore_errors=True)
        self._scratch.clear()

    def __enter__(self) -> Staged:
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()
