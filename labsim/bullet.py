"""PyBullet, imported once here without the build banner its C module prints at import
("pybullet build time: ..."), which would otherwise open every command's output and every log.
Every labsim module takes ``p`` from here."""
from __future__ import annotations

import ctypes
import os
import sys


def _quiet_import():
    """``import pybullet`` with file descriptors 1 and 2 pointed at /dev/null meanwhile (the banner
    is C's printf, which Python's sys.stdout and sys.stderr never see); C's buffers are flushed
    before the descriptors are restored."""
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:          # no standard streams at all: nothing to keep clean
        import pybullet
        return pybullet
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            import pybullet
            ctypes.CDLL(None).fflush(None)
    finally:
        for fd, copy in enumerate(saved, start=1):
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet


p = _quiet_import()
