"""Ctrl-C during a mission: a request to stop at the next cycle boundary, never an exception.

One handler owns SIGINT while a mission may run. The command line arms it before the runner
exists (its options import the libraries), so a Ctrl-C then stops the mission at its first
cycle; the runner arms it for its run when nobody has (a script, a sweep's worker), and
otherwise joins the one armed. A Ctrl-C while the outputs are written only marks the request:
the outputs are still written whole. Only the main thread can hold a signal handler: elsewhere
:func:`ctrl_c` arms nothing and the caller stops the runner through ``interrupt()``.

With ``ENTROMAP_SAY_CTRL_C=1`` in the environment, arming the handler writes
:data:`ARMED_LINE` to stderr: a process driving the command (a test, a script) then knows
from which moment a Ctrl-C is a request rather than a KeyboardInterrupt.
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from typing import Iterator

ARMED_LINE = "entromap: Ctrl-C stops the mission at its next cycle"


class CtrlC:
    """A Ctrl-C request: ``seen`` once SIGINT came, and every watched runner's ``interrupt()`` called
    (at once for a runner watched after the signal)."""

    def __init__(self):
        self.seen = False
        self._runners = []

    @contextlib.contextmanager
    def watching(self, runner) -> Iterator[None]:
        """Route the request to ``runner.interrupt()`` while the block runs."""
        self._runners.append(runner)
        if self.seen:
            runner.interrupt()
        try:
            yield
        finally:
            self._runners.remove(runner)

    def request(self) -> None:
        """What SIGINT does: stop every watched runner at its next cycle boundary."""
        self.seen = True
        for runner in self._runners:
            runner.interrupt()


_armed: CtrlC | None = None


@contextlib.contextmanager
def ctrl_c() -> Iterator[CtrlC]:
    """The armed :class:`CtrlC` for the block: the one an enclosing block armed, else one armed here
    (SIGINT's previous handler is back when the block ends), else (outside the main thread) one no
    signal reaches."""
    global _armed
    if _armed is not None:
        yield _armed
        return
    request = CtrlC()
    if threading.current_thread() is not threading.main_thread():
        yield request
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: request.request())
    _armed = request
    try:
        if os.environ.get("ENTROMAP_SAY_CTRL_C") == "1":
            sys.stderr.write(ARMED_LINE + "\n")      # one write: the lines of a pool's workers stay whole
            sys.stderr.flush()
        yield request
    finally:
        _armed = None
        signal.signal(signal.SIGINT, previous)
