"""What robots say to each other (paper §IV): viewpoint announcements and measurement batches, and
(beyond the paper) a request to keep clear of a robot's way.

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
VIEWPOINT, MEASUREMENTS, WAY = 1, 2, 3
KIND_NAMES = {VIEWPOINT: "viewpoint", MEASUREMENTS: "measurements", WAY: "way"}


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


@dataclass(frozen=True)
class WayRequest:
    """What a robot whose drive a teammate's body stopped asks of its teammates: to keep their bases
    off its ``route`` (K, 2), the base positions it drives through, m, as wide as its ``body_radius``."""

    route: np.ndarray
    body_radius: float

    _HEAD = struct.Struct("<Hd")

    def to_bytes(self) -> bytes:
        route = np.ascontiguousarray(self.route, dtype="<f8").reshape(-1, 2)
        return self._HEAD.pack(len(route), self.body_radius) + route.tobytes()

    @classmethod
    def from_bytes(cls, data: bytes) -> "WayRequest":
        if len(data) < cls._HEAD.size:
            raise ValueError(f"way payload of {len(data)} bytes is shorter than its head")
        n, radius = cls._HEAD.unpack_from(data)
        if len(data) != cls._HEAD.size + 16 * n:
            raise ValueError(f"way payload of {len(data)} bytes, expected {cls._HEAD.size + 16 * n} for {n} points")
        return cls(np.frombuffer(data, dtype="<f8", offset=cls._HEAD.size).reshape(n, 2).copy(), radius)


_PAYLOADS = {VIEWPOINT: ViewpointAnnouncement, MEASUREMENTS: MeasurementBatch, WAY: WayRequest}


@dataclass(frozen=True)
class Message:
    """A decoded message: who sent it, when (simulated s), and its content."""

    sender: int
    time: float
    content: ViewpointAnnouncement | MeasurementBatch | WayRequest


def encode(sender: int, time: float, content) -> bytes:
    """Serialise a message to the bytes that cross the network."""
    kind = next((k for k, payload in _PAYLOADS.items() if isinstance(content, payload)), None)
    if kind is None:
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
