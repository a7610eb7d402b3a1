"""A ring of ultrasonic range finders (the Scout's 16 Polaroid 6500 modules), by ray casting.

A sonar reports the distance to the nearest echo inside its beam, not along a
single line, so each transducer casts a horizontal fan of rays across its beam
and reads the shortest hit. With 16 transducers every 22.5° and a half-angle
of π/16 the fans tile the full circle, as the real ring's overlapping beams do.
Readings carry Gaussian noise and are clipped to the sensor's range; a beam
that meets nothing reads the maximum range. All rays of the ring go to
PyBullet in one ``rayTestBatch`` call.
"""
from __future__ import annotations

import numpy as np
from labsim.bullet import p

from entromap.validate import check_instance, non_negative

MIN_RANGE_M = 0.15
"""The Polaroid 6500's blanking distance: nearer echoes read as this."""
MAX_RANGE_M = 3.0
BEAM_HALF_ANGLE_RAD = np.pi / 16
RAYS_PER_BEAM = 5
_SURFACE_OFFSET_M = 0.002       # start rays just outside the body so they cannot hit it


class SonarRing:
    """Sonar transducers fixed on a robot body.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    origins : (K, 3) array
        Transducer positions in the robot's base frame (m).
    directions : (K, 3) array
        Beam axes in the base frame (normalised here).
    max_range_m, min_range_m : float
        Reading limits (m).
    beam_half_angle_rad : float
        Half-width of each beam's horizontal fan.
    rays_per_beam : int
        Rays cast across each beam (odd, so one lies on the axis).
    """

    def __init__(self, client: int, origins, directions, max_range_m: float = MAX_RANGE_M,
                 min_range_m: float = MIN_RANGE_M, beam_half_angle_rad: float = BEAM_HALF_ANGLE_RAD,
                 rays_per_beam: int = RAYS_PER_BEAM):
        origins = np.asarray(origins, dtype=np.float64)
        directions = np.asarray(directions, dtype=np.float64)
        if origins.ndim != 2 or origins.shape[1] != 3 or directions.shape != origins.shape:
            raise ValueError(f"origins and directions must both be (K, 3), got {origins.shape} and {directions.shape}")
        if not 0 <= min_range_m < max_range_m:
            raise ValueError(f"need 0 <= min_range_m < max_range_m, got {min_range_m!r}, {max_range_m!r}")
        if rays_per_beam < 1 or rays_per_beam % 2 == 0:
            raise ValueError(f"rays_per_beam must be a positive odd integer, got {rays_per_beam!r}")
        self.client = int(client)
        self.max_range_m = float(max_range_m)
        self.min_range_m = float(min_range_m)
        self.n = len(origins)
        axes = directions / np.linalg.norm(directions, axis=1, keepdims=True)
        # Fan each axis about the base z axis: (K, R, 3) ray directions in the base frame.
        offsets = np.linspace(-beam_half_angle_rad, beam_half_angle_rad, rays_per_beam)
        c, s = np.cos(offsets)[None, :], np.sin(offsets)[None, :]
        fan = np.empty((self.n, rays_per_beam, 3))
        fan[:, :, 0] = c * axes[:, None, 0] - s * axes[:, None, 1]
        fan[:, :, 1] = s * axes[:, None, 0] + c * axes[:, None, 1]
        fan[:, :, 2] = axes[:, None, 2]
        self._rays = fan.reshape(-1, 3)
        self._starts = np.repeat(origins + _SURFACE_OFFSET_M * axes, rays_per_beam, axis=0)
        self._per_beam = rays_per_beam
        self.origins, self.directions = origins, axes

    def true_ranges(self, T_world_base) -> np.ndarray:
        """Noise-free readings ``(K,)`` in metres with the base at ``T_world_base`` (4x4)."""
        T = np.asarray(T_world_base, dtype=np.float64)
        R, t = T[:3, :3], T[:3, 3]
        starts = self._starts @ R.T + t
        ends = starts + (self._rays @ R.T) * self.max_range_m
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=self.client)
        # PyBullet answers with one tuple per ray: (body id, link, fraction, position, normal).
        body = np.array([h[0] for h in hits])
        fraction = np.where(body >= 0, [h[2] for h in hits], 1.0)
        dist = (fraction * self.max_range_m + _SURFACE_OFFSET_M).reshape(self.n, self._per_beam).min(axis=1)
        return np.clip(dist, self.min_range_m, self.max_range_m)

    def ranges(self, T_world_base, rng: np.random.Generator, noise_std_m: float) -> np.ndarray:
        """Readings ``(K,)`` in metres with Gaussian noise of ``noise_std_m`` drawn from ``rng``."""
        check_instance("rng", rng, np.random.Generator)
        non_negative("noise_std_m", noise_std_m)
        noise = rng.standard_normal(self.n) * noise_std_m      # always K draws: same seed, same stream
        return np.clip(self.true_ranges(T_world_base) + noise, self.min_range_m, self.max_range_m)
