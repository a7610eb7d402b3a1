"""Hostile conditions for the reliability tests, made real: a disk that fills (a file-size limit, so
writes fail in the kernel as on a full disk), folders a run may not write (file modes, binding even
when the tests run as root), and the command line in a process of its own."""
from __future__ import annotations

import contextlib
import ctypes
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[2]
_PR_CAPBSET_DROP, _CAP_DAC_OVERRIDE = 24, 1


@contextlib.contextmanager
def disk_limit(nbytes: int):
    """Inside the block, a write past ``nbytes`` of any file of this process fails with EFBIG, as a
    write to a full disk fails with ENOSPC (RLIMIT_FSIZE, with its SIGXFSZ ignored)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    previous = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, previous)


def _bound_by_file_modes() -> None:
    """In a child about to exec: as root, give up the right to write files whatever their modes say."""
    if os.geteuid() == 0:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_CAPBSET_DROP, _CAP_DAC_OVERRIDE, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "cannot drop CAP_DAC_OVERRIDE")


def entromap(args, cwd=None, read_only_modes: bool = False, timeout: float = 120, **kwargs):
    """Run ``entromap ARGS`` (this checkout's code, as ``python -m cli``) in its own process; with
    ``read_only_modes``, file modes bind it even under root. Returns the CompletedProcess (text)."""
    env = {**os.environ, "PYTHONPATH": str(CHECKOUT)}
    return subprocess.run([sys.executable, "-m", "cli", *map(str, args)], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout, preexec_fn=_bound_by_file_modes if read_only_modes else None,
                          **kwargs)
