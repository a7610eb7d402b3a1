"""An output folder belongs to one run: an exclusive lock on a file inside it, held for the run's life.

The lock is ``flock`` on ``<folder>/.entromap.lock``, so it goes with the process that holds it
(a killed run leaves the file, unlocked); the file names its holder, so a second run on the same
folder fails at once saying which run has it. Creating the lock file is also the first write into
the folder: a folder the run cannot write is refused before anything runs.
"""
from __future__ import annotations

import contextlib
import fcntl
import os
import sys
import time
from pathlib import Path

from entromap.validate import shorten

LOCK = ".entromap.lock"
"""The lock file's name inside a locked folder (tools listing a run's files skip it)."""


@contextlib.contextmanager
def folder_lock(folder):
    """Hold the lock of ``folder`` (made if missing; its parent must exist) for the ``with`` block;
    ValueError naming the holder when another process has it, or the cause when the folder cannot
    be written. On exit the lock file is removed, and the folder too if it was made here and is empty."""
    folder = Path(folder)
    made = not folder.exists()
    try:
        folder.mkdir(exist_ok=True)
        fd = _acquire(folder / LOCK)
    except OSError as exc:
        if made:
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise ValueError(f"cannot write into output folder {shorten(folder)}: {exc.strerror or exc}") from None
    try:
        yield folder
    finally:
        with contextlib.suppress(OSError):
            if os.path.samestat(os.stat(folder / LOCK), os.fstat(fd)):
                os.unlink(folder / LOCK)
            if made:
                folder.rmdir()        # only when empty: a run that wrote nothing leaves nothing
        os.close(fd)


def _acquire(path: Path) -> int:
    """An open descriptor of ``path`` holding its exclusive lock (ValueError when another process holds it)."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 4096, 0).decode(errors="replace").strip() or "another process"
            os.close(fd)
            raise ValueError(f"output folder {shorten(path.parent)} is in use by {shorten(holder, 300)}; "
                             f"wait for it to end, or give another folder") from None
        except BaseException:
            os.close(fd)
            raise
        with contextlib.suppress(FileNotFoundError):
            if os.path.samestat(os.stat(path), os.fstat(fd)):    # not unlinked by a holder that just left
                break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        started = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime())
        os.pwrite(fd, f"process {os.getpid()} (`{' '.join(_command())}`, started {started})\n".encode(), 0)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _command() -> list[str]:
    """The command line of this process as its user typed it (the executable's name, not its path)."""
    if not sys.argv:
        return ["python"]
    program = Path(sys.argv[0])
    name = f"python -m {program.parent.name}" if program.name == "__main__.py" else program.name or "python"
    return [name, *sys.argv[1:]]
