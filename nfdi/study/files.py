"""Safe files for studies: output-folder checks, atomic writes, one study per folder.

- :func:`prepare_out_dir` checks an output folder *before* any work (a file in the way, a
  read-only or unreachable folder is an :class:`~nfdi.errors.OutputError` in one line);
- :func:`atomic_write_text` / :func:`atomic_save` write through a uniquely named temporary file
  in the same folder and ``os.replace`` it into place, so a reader (or a rerun after Ctrl-C or
  ``kill -9``) sees the old file or the new one, never half of one; the file gets the mode
  ``open()`` would give it (0666 less the umask: colleagues read results as they read the
  figures), not the temporary file's private 0600;
- :class:`FolderLock` is an advisory lock (``fcntl.flock``) that a second study on the same
  folder cannot take: it refuses at once (or waits, ``wait=True``) with a clear message.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from nfdi.errors import OutputError

__all__ = ["LOCK_NAME", "FolderLock", "atomic_save", "atomic_write_text", "prepare_out_dir"]

#: The lock file a study keeps in its output folder.
LOCK_NAME = ".nfdi-study.lock"


def prepare_out_dir(path: str | Path, *, create: bool = True) -> Path:
    """Check (and create) an output folder before any simulation.

    Raises:
        OutputError: the path is a file, its parent is not a folder, or the folder cannot be
            created or written (the message names the path and the reason).
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output folder {out} is a file, not a folder")
    try:
        if create:
            out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output folder {out}: {exc.strerror or exc}") from None
    if not out.is_dir():
        raise OutputError(f"output folder {out} does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=".nfdi-write-test-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"cannot write in output folder {out}: "
                          f"{exc.strerror or exc}") from None
    return out


def _umask() -> int:
    """The process's umask (read by setting it and setting it back: POSIX has no getter)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _temporary(path: Path, suffix: str) -> Iterator[Path]:
    """A unique temporary path beside ``path``, removed unless it was moved into place."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp's 0600 would hide results from others
    finally:
        os.close(fd)
    try:
        yield Path(tmp)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (unique temporary file + ``os.replace``)."""
    path = Path(path)
    with _temporary(path, ".tmp") as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    return path


def atomic_save(path: str | Path, save: Callable[[Path], Any]) -> Path:
    """Call ``save(tmp)`` on a unique temporary path beside ``path``, then move it there.

    ``tmp`` keeps ``path``'s suffix (``Result.save`` writes the file as named).
    """
    path = Path(path)
    with _temporary(path, path.suffix) as tmp:
        save(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    return path


_HELD: dict[str, int] = {}  # folders this process holds, with their nesting depth


class FolderLock:
    """An exclusive advisory lock on a study's output folder (``with FolderLock(out): ...``).

    Re-entrant within one process (a study driver may hold it around :func:`run_many`).

    Args:
        folder: the output folder (it must exist).
        wait: wait for the other study to finish instead of refusing.
        timeout: give up waiting after this many seconds (``None``: wait for ever).

    Raises:
        OutputError: another process holds the lock (and ``wait`` is false or timed out).
    """

    def __init__(self, folder: str | Path, *, wait: bool = False,
                 timeout: float | None = None) -> None:
        self.path = Path(folder) / LOCK_NAME
        self.wait, self.timeout = wait, timeout
        self._fh: Any = None

    def __enter__(self) -> FolderLock:
        import fcntl

        held = str(self.path.resolve())
        if _HELD.get(held):
            _HELD[held] += 1
            return self
        fh = open(self.path, "a+")
        start = time.monotonic()
        while True:
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                late = self.timeout is not None and time.monotonic() - start > self.timeout
                if not self.wait or late:
                    fh.seek(0)
                    holder = fh.read().strip() or "another process"
                    fh.close()
                    raise OutputError(
                        f"another study ({holder}) is writing to {self.path.parent}; wait for "
                        "it to finish or choose another output folder") from None
                time.sleep(0.2)
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}")
        fh.flush()
        self._fh = fh
        _HELD[held] = 1
        return self

    def __exit__(self, *exc: object) -> None:
        held = str(self.path.resolve())
        _HELD[held] = _HELD.get(held, 1) - 1
        if _HELD[held] <= 0:
            _HELD.pop(held, None)
            if self._fh is not None:
                self._fh.close()  # closing releases the flock
                self._fh = None
