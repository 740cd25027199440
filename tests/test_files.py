"""The one atomic write (backhand.files): whole or nothing, no temporary file left, ordinary permissions."""

import os

import pytest

from backhand.files import PARTIAL, publish, temporary_beside, write_atomic


def test_bytes_text_and_a_writer_each_land_whole(tmp_path):
    write_atomic(tmp_path / "a.bin", b"\x00\x01")
    write_atomic(tmp_path / "b.txt", "héllo\n")
    write_atomic(tmp_path / "c.csv", lambda temporary: temporary.write_text(f"{temporary.suffix}\n"))
    assert (tmp_path / "a.bin").read_bytes() == b"\x00\x01"
    assert (tmp_path / "b.txt").read_text(encoding="utf-8") == "héllo\n"
    assert (tmp_path / "c.csv").read_text() == ".csv\n"  # the writer saw the destination's suffix
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin", "b.txt", "c.csv"]


def test_a_failure_leaves_the_old_file_and_no_temporary(tmp_path):
    (tmp_path / "a.txt").write_text("old")

    def half(temporary):
        temporary.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic(tmp_path / "a.txt", half)
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"] and (tmp_path / "a.txt").read_text() == "old"


def test_temporaries_are_hidden_beside_and_ordinary(tmp_path):
    mask = os.umask(0o022)
    try:
        file = temporary_beside(tmp_path / "run.png")
        folder = temporary_beside(tmp_path / "run", folder=True)
    finally:
        os.umask(mask)
    assert file.parent == tmp_path and file.name.startswith(".run" + PARTIAL) and file.suffix == ".png"
    assert folder.is_dir() and folder.name.startswith(".run" + PARTIAL)
    assert file.stat().st_mode & 0o777 == 0o644 and folder.stat().st_mode & 0o777 == 0o755
    (folder / "x.csv").write_text("1\n")
    publish(folder, tmp_path / "run")
    assert (tmp_path / "run" / "x.csv").read_text() == "1\n" and not folder.exists()
