"""Input files checked before they are opened: regular files only, of a bounded size.

A device (``/dev/zero``) would be read until memory runs out and a FIFO would block for
ever, so the kind and size of a file are taken from ``os.stat`` first; a name the file
system refuses (too long, say) is a ValueError naming the file like any other bad input.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

from entromap.validate import shorten

MAX_TEXT_BYTES = 64 << 20
"""Largest configuration, world or manifest file read (far above any real one)."""


def regular_file(path, what: str, max_bytes: int | None = None) -> Path:
    """``path`` as a Path after checking it names a regular file (of at most ``max_bytes``);
    ValueError saying what is wrong with it otherwise."""
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ValueError(f"{what} {shorten(path)} does not exist") from None
    except OSError as exc:
        raise ValueError(f"{what} {shorten(path)}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ValueError(f"{what} {shorten(path)} is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{what} {shorten(path)} is not a regular file (a device, FIFO or socket)")
    if max_bytes is not None and st.st_size > max_bytes:
        raise ValueError(f"{what} {shorten(path)} holds {st.st_size} bytes, more than the {max_bytes} read")
    return path


def read_text(path, what: str, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes`` (a byte-order mark, as spreadsheets
    write it, is dropped); ValueError naming the file when it is none, or not UTF-8."""
    path = regular_file(path, what, max_bytes)
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)     # the file may have grown since the stat
    except OSError as exc:
        raise ValueError(f"cannot read {what} {shorten(path)}: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise ValueError(f"{what} {shorten(path)} holds more than the {max_bytes} bytes read")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{what} {shorten(path)} is not UTF-8 text (byte {exc.start})") from None


def distinct_output(out, inputs, what: str = "the output") -> None:
    """Refuse (ValueError) an output path that is also one of ``inputs``: writing it would destroy the input
    before, or while, it is read."""
    for given in inputs:
        same = os.path.exists(out) and os.path.exists(given) and os.path.samefile(out, given)
        if same or os.path.abspath(out) == os.path.abspath(given):
            raise ValueError(f"{what} {shorten(out)} is also an input ({shorten(given)}); give another file")
