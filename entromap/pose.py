"""The robot's sensor pose Y = (x, a) and its axes (paper §V-A, §V-C.1)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from entromap.validate import number


@dataclass(frozen=True)
class Pose:
    """Sensor pose: position ``x`` (m, world frame) and attitude a = {theta, phi, psi}.

    ``yaw`` theta, ``pitch`` phi and ``roll`` psi are in radians, counter-clockwise
    positive as in the paper; a positive pitch tilts the heading towards the floor
    (eq. 13 has ``-sin(phi)`` as its z component).
    """

    position: np.ndarray
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0

    def __post_init__(self):
        pos = np.asarray(self.position, dtype=np.float64).reshape(-1)
        if pos.shape != (3,):
            raise ValueError(f"Pose position must be a 3-vector, got shape {pos.shape}")
        if not np.isfinite(pos).all():
            raise ValueError(f"Pose position must be finite, got {pos.tolist()}")
        for name in ("yaw", "pitch", "roll"):       # float() first: a one-element array is a number here
            object.__setattr__(self, name, number(f"Pose {name}", float(getattr(self, name))))
        object.__setattr__(self, "position", pos)

    def heading(self) -> np.ndarray:
        """p̂, the unit heading of the sensor, eq. (13)."""
        return heading(self.yaw, self.pitch)

    def transverse(self) -> np.ndarray:
        """q̂, the unit transverse axis of the sensor, eq. (21)."""
        return transverse(self.yaw, self.pitch, self.roll)

    def matrix(self) -> np.ndarray:
        """4x4 world-from-sensor transform; sensor axes x = p̂, y = q̂, z = p̂ × q̂."""
        p, q = self.heading(), self.transverse()
        T = np.eye(4)
        T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = p, q, np.cross(p, q), self.position
        return T

    def __eq__(self, other):
        return (isinstance(other, Pose) and np.array_equal(self.position, other.position)
                and (self.yaw, self.pitch, self.roll) == (other.yaw, other.pitch, other.roll))

    def __hash__(self):
        return hash((tuple(self.position), self.yaw, self.pitch, self.roll))


def heading(yaw: float, pitch: float) -> np.ndarray:
    """p̂ = [cos θ cos φ, sin θ cos φ, −sin φ]ᵀ, eq. (13)."""
    return np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), -np.sin(pitch)])


def transverse(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """q̂, the transverse (left) axis of the sensor, eq. (21)."""
    ct, st = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    return np.array([ct * sp * sr - st * cr, st * sp * sr + ct * cr, cp * sr])
