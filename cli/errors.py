"""What the command line makes of errors the commands do not turn into messages themselves.

A file-system error (a read-only or full folder, a name too long) is the user's problem, not a
bug: one line naming the path and the cause, exit 1. Ctrl-C outside ``mission`` (which stops
between two cycles) is exit 130 with one line. Long values in any message are shortened.
"""
from __future__ import annotations

import contextlib
import os
import re

import click

_LONG_WORD = re.compile(r"\S{200,}")


@contextlib.contextmanager
def user_errors():
    """Turn OSError and KeyboardInterrupt raised in the block into click's one-line exits."""
    try:
        yield
    except click.ClickException as exc:
        exc.message = _LONG_WORD.sub(lambda m: _shorten(m.group()), exc.message)
        raise
    except OSError as exc:
        raise click.ClickException(describe(exc)) from None
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        raise click.exceptions.Exit(130) from None


def describe(exc: OSError) -> str:
    """``cannot write PATH: cause``, naming every path the error carries."""
    paths = [_shorten(os.fsdecode(p)) for p in (exc.filename, exc.filename2) if p is not None]
    cause = exc.strerror or str(exc) or type(exc).__name__
    return f"cannot write {' -> '.join(paths)}: {cause}" if paths else f"file system error: {cause}"


def _shorten(text: str) -> str:
    from entromap.validate import shorten     # the libraries load only for a command that needs them

    return shorten(text)
