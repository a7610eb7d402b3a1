"""What robots say to each other (paper §IV): viewpoint announcements and measurement batches.

Every message crosses the bus as bytes, so the bytes counted are the bytes a
radio would carry: a 16-byte envelope (magic, version, kind, sender, time)
followed by the kind's payload.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from entromap.explore.useful import MeasurementBatch
from entromap.pose import Pose

_MAGIC = b"EM"
_VERSION = 2
_ENVELOPE = struct.Struct("<2sBBHxxd")          # magic, version, kind, sender, pad, time (s)
VIEWPOINT, MEASUREMENTS = 1, 2
KIND_NAMES = {VIEWPOINT: "viewpoint", MEASUREMENTS: "measurements"}


@dataclass(frozen=True)
class ViewpointAnnouncement:
    """The tuple (Y_s, r, α) a robot announces when it selects a viewpoint, with its body radius and
    where its base stands as it announces (x, y), m: the body its teammates' planners avoid."""

    pose: Pose
    r: float
    alpha: float
    body_radius: float
    position: tuple[float, float]

    _FORMAT = struct.Struct("<11d")

    def to_bytes(self) -> bytes:
        p = self.pose
        return self._FORMAT.pack(*p.position, p.yaw, p.pitch, p.roll, self.r, self.alpha, self.body_radius,
                                 *self.position)

    @classmethod
    def from_bytes(cls, data: bytes) -> "ViewpointAnnouncement":
        if len(data) != cls._FORMAT.size:
            raise ValueError(f"viewpoint payload of {len(data)} bytes, expected {cls._FORMAT.size}")
        x, y, z, yaw, pitch, roll, r, alpha, body, bx, by = cls._FORMAT.unpack(data)
        return cls(Pose(np.array([x, y, z]), yaw, pitch, roll), r, alpha, body, (bx, by))


_PAYLOADS = {VIEWPOINT: ViewpointAnnouncement, MEASUREMENTS: MeasurementBatch}


@dataclass(frozen=True)
class Message:
    """A decoded message: who sent it, when (simulated s), and its content."""

    sender: int
    time: float
    content: ViewpointAnnouncement | MeasurementBatch


def encode(sender: int, time: float, content) -> bytes:
    """Serialise a message to the bytes that cross the network."""
    kind = VIEWPOINT if isinstance(content, ViewpointAnnouncement) else MEASUREMENTS
    if not isinstance(content, _PAYLOADS[kind]):
        raise ValueError(f"cannot encode a {type(content).__name__} message")
    return _ENVELOPE.pack(_MAGIC, _VERSION, kind, sender, time) + content.to_bytes()


def decode(data: bytes) -> Message:
    """Parse bytes made by :func:`encode`; anything else raises ValueError."""
    if len(data) < _ENVELOPE.size:
        raise ValueError(f"message of {len(data)} bytes is shorter than its envelope")
    magic, version, kind, sender, time = _ENVELOPE.unpack_from(data)
    if magic != _MAGIC or version != _VERSION or kind not in _PAYLOADS:
        raise ValueError(f"not an entromap message (magic {magic!r}, version {version}, kind {kind})")
    return Message(sender, time, _PAYLOADS[kind].from_bytes(data[_ENVELOPE.size:]))


def kind_of(data: bytes) -> str:
    """The kind name of an encoded message, read from its envelope."""
    return KIND_NAMES[_ENVELOPE.unpack_from(data)[2]]
