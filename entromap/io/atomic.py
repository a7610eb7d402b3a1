"""Write files under a temporary name and rename, so a crash never leaves half a file.

Every file is checked before the rename: an empty file is refused, and so is one the
writer's own check (``verify``) finds short; a writer in C that ignores a full disk
(Open3D's) reports success all the same. The failure is a :class:`WriteError` and the
previous file stays.

Temporary names carry the writer's process id (``.<name>.partial-<pid>-<random>``):
a process killed mid-write leaves its staging file or folder behind, and the
next write into the same folder removes those whose process is gone.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import tempfile
from pathlib import Path

_STAGING = re.compile(r"^\..+\.partial-(\d+)-[^/]+$")


class WriteError(OSError):
    """A file that was not written whole although its writer reported no error."""

    def __init__(self, path, problem: str):
        super().__init__(errno.EIO, f"{problem} (is the disk full?)", str(path))


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None, verify=None):
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    ``verify(tmp, path)`` checks the written file and raises :class:`WriteError` when it
    is not whole; an empty file is refused anyway."""
    path = Path(path)
    if not path.parent.exists():
        raise ValueError(f"cannot write {path}: folder {path.parent} does not exist")
    with contextlib.suppress(OSError):      # the rename would replace a device, FIFO or folder with a file
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise ValueError(f"cannot write {path}: it exists and is not a regular file")
    clean_stale(path.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=staging_prefix(path), suffix=suffix or path.suffix, dir=path.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    os.close(fd)
    try:
        yield Path(tmp)
        if os.stat(tmp).st_size == 0:
            raise WriteError(path, "the file was written empty")
        if verify is not None:
            verify(Path(tmp), path)
        os.chmod(tmp, 0o666 & ~current_umask())     # mkstemp makes files private; give them the usual mode
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, WriteError):   # name the file, not its temporary
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
        raise


def staging_prefix(path) -> str:
    """The hidden prefix of this process's temporary names for ``path`` (for mkstemp / mkdtemp)."""
    return f".{Path(path).name}.partial-{os.getpid()}-"


def clean_stale(folder) -> list[Path]:
    """Remove staging files and folders in ``folder`` left by processes that no longer run."""
    removed = []
    with contextlib.suppress(OSError):
        for entry in os.scandir(folder):
            match = _STAGING.match(entry.name)
            if match and not _alive(int(match.group(1))):
                with contextlib.suppress(OSError):
                    if entry.is_dir(follow_symlinks=False):
                        shutil.rmtree(entry.path)
                    else:
                        os.unlink(entry.path)
                    removed.append(Path(entry.path))
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True     # another user's process (or an impossible id): leave it alone
    return True


def current_umask() -> int:
    """The process umask (reading it means setting it, so it is set straight back)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask
