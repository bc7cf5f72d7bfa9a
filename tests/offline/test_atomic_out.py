"""scripts/atomic_out.py: outputs complete or absent (issue 14)."""
import errno
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
import atomic_out as ao  # noqa: E402


def test_write_replaces_only_when_complete(tmp_path):
    p = tmp_path / "table.md"
    p.write_text("old\n")
    ao.write_text_atomic(str(p), "new\n")
    assert p.read_text() == "new\n"
    assert sorted(os.listdir(tmp_path)) == ["table.md"]


def test_a_failed_write_keeps_the_old_file_and_names_the_path(tmp_path, monkeypatch):
    p = tmp_path / "table.csv"
    p.write_text("old\n")

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(ao.os, "fsync", full)
    with pytest.raises(ao.AtomicWriteError) as e:
        with ao.open_atomic(str(p), newline="") as f:
            f.write("half a table")
    assert str(e.value) == f"{p}: No space left on device (nothing written)"
    assert e.value.errno == errno.ENOSPC
    assert p.read_text() == "old\n"
    assert sorted(os.listdir(tmp_path)) == ["table.csv"]  # no temporary file left


def test_save_atomic_keeps_the_extension_and_cleans_up(tmp_path):
    p = tmp_path / "figure.png"
    seen = []

    def draw(tmp):
        seen.append(tmp)
        with open(tmp, "wb") as f:
            f.write(b"\x89PNG")
    ao.save_atomic(str(p), draw)
    assert seen[0].endswith(".png") and seen[0] != str(p)
    assert p.read_bytes() == b"\x89PNG"

    def broken(tmp):
        with open(tmp, "wb") as f:
            f.write(b"x")
        raise RuntimeError("the plot failed")
    with pytest.raises(RuntimeError):
        ao.save_atomic(str(tmp_path / "other.png"), broken)
    assert sorted(os.listdir(tmp_path)) == ["figure.png"]
