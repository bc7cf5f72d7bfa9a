"""Atomic output files for the scripts (issue 14): every table, CSV and figure is written to
a temporary file next to its path and renamed onto it only when complete and synced, so a
crash, a signal or a full disk leaves the old file or none, never a partial one; on failure
the temporary file is removed and the OSError goes to the caller, whose message names the
path (``AtomicWriteError``).

    with open_atomic(path, newline="") as f: csv.writer(f)...
    write_text_atomic(path, text)
    save_atomic(path, lambda tmp: fig.savefig(tmp, dpi=130))   # same extension: the format
"""
import contextlib
import os


class AtomicWriteError(OSError):
    """Writing PATH failed; str() is 'PATH: REASON (nothing written)'."""

    def __init__(self, path: str, err: OSError):
        super().__init__(err.errno, f"{path}: {err.strerror or err} (nothing written)")
        self.path = path

    def __str__(self) -> str:
        return self.strerror


def _tmp_name(path: str) -> str:
    root, ext = os.path.splitext(path)
    return f"{root}.tmp{os.getpid()}{ext}"


def _sync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _remove(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass


def save_atomic(path: str, write) -> None:
    """write(tmp) into a temporary file of the same extension, then sync and rename it."""
    tmp = _tmp_name(path)
    try:
        write(tmp)
        _sync(tmp)
        os.replace(tmp, path)
    except OSError as e:
        _remove(tmp)
        raise AtomicWriteError(path, e) from e
    except BaseException:
        _remove(tmp)
        raise


@contextlib.contextmanager
def open_atomic(path: str, mode: str = "w", **kw):
    """A file to write path through; renamed onto path when the block ends without error."""
    tmp = _tmp_name(path)
    try:
        with open(tmp, mode, **kw) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        _remove(tmp)
        raise AtomicWriteError(path, e) from e
    except BaseException:
        _remove(tmp)
        raise


def write_text_atomic(path: str, text: str) -> None:
    with open_atomic(path) as f:
        f.write(text)
