"""A ray-cast range camera: exact hits through the stereo camera's pixel grid, plus stereo-like noise.

It casts one PyBullet ray per pixel (or per ``stride``-th pixel) through the
same intrinsics as :class:`labsim.camera.StereoCamera`, so its depth image is
the ground truth against which the stereo pipeline is scored, and, with
noise, a fast stand-in for it in long sweeps. Rays hit collision shapes, so
they see every body in the client, robots included.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from labsim.bullet import p

from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH
from entromap.frames import as_rigid_transform
from entromap.validate import check_instance, integer, non_negative, positive
from labsim.camera import projection_matrix, tiny_renderer_intrinsics

# PyBullet silently returns nothing for a batch of exactly MAX_RAY_INTERSECTION_BATCH_SIZE rays.
_BATCH = p.MAX_RAY_INTERSECTION_BATCH_SIZE - 1


@dataclass(frozen=True)
class RangeNoise:
    """Depth noise ``z' = z + N(0, sigma0_m + k_per_m * z**2)``, along the pixel's ray.

    A stereo rig's depth error grows with the square of depth: a disparity
    error of ``sigma_d`` pixels moves the depth by ``z**2 * sigma_d / (fx * B)``.

    Parameters
    ----------
    sigma0_m : float
        Depth-independent standard deviation, metres.
    k_per_m : float
        Coefficient of ``z**2`` in the standard deviation, 1/m.
    """

    sigma0_m: float = 0.0
    k_per_m: float = 0.0

    def __post_init__(self):
        for name in ("sigma0_m", "k_per_m"):
            object.__setattr__(self, name, non_negative(f"RangeNoise.{name}", getattr(self, name)))

    @classmethod
    def stereo_like(cls, fx: float, baseline_m: float, sigma_disparity_px: float = 0.25,
                    sigma0_m: float = 0.0) -> "RangeNoise":
        """The noise of a rig of focal length ``fx`` (px) and ``baseline_m`` whose disparities err by
        ``sigma_disparity_px`` (standard deviation, px)."""
        if not (fx > 0 and baseline_m > 0 and sigma_disparity_px >= 0):
            raise ValueError(f"need fx > 0, baseline_m > 0, sigma_disparity_px >= 0; got "
                             f"{fx!r}, {baseline_m!r}, {sigma_disparity_px!r}")
        return cls(sigma0_m=sigma0_m, k_per_m=sigma_disparity_px / (fx * baseline_m))

    @property
    def is_zero(self) -> bool:
        """True when the model adds no noise."""
        return self.sigma0_m == 0 and self.k_per_m == 0

    def std(self, depth) -> np.ndarray:
        """Standard deviation (m) of the measured depth at true ``depth`` (m)."""
        return self.sigma0_m + self.k_per_m * np.asarray(depth, dtype=np.float64) ** 2


class RangeCamera:
    """A pinhole range sensor made of PyBullet ray casts.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    width, height : int
        Pixel grid (that of the stereo camera it stands for).
    hfov_deg : float
        Horizontal field of view, degrees.
    max_range : float
        Length of each ray, metres; rays that hit nothing within it are dropped.
    noise : RangeNoise
        Depth noise of :meth:`scan` (none by default).
    stride : int
        :meth:`scan` casts through every ``stride``-th pixel along both axes.
    """

    def __init__(self, client: int, width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT,
                 hfov_deg: float = CAMERA_HFOV_DEG,
                 max_range: float = 4.0, noise: RangeNoise | None = None, stride: int = 1):
        positive("max_range", max_range)
        integer("stride", stride, 1)
        if noise is not None:
            check_instance("noise", noise, RangeNoise)
        self.client = int(client)
        self.hfov_deg = float(hfov_deg)
        projection = projection_matrix(width, height, hfov_deg, near=0.02, far=50.0)
        self.intrinsics = tiny_renderer_intrinsics(width, height, projection)
        self.max_range = float(max_range)
        self.noise = noise if noise is not None else RangeNoise()
        self.stride = int(stride)
        # One unit ray per pixel, in the optical frame.
        rays = self.intrinsics.rays(1)
        self._units = rays / np.linalg.norm(rays, axis=-1, keepdims=True)

    @property
    def K(self) -> np.ndarray:
        """3x3 camera matrix."""
        return self.intrinsics.K

    def scan(self, T_world_optical, rng: np.random.Generator | None = None) -> np.ndarray:
        """World points ``(N, 3)`` of the rays that hit something, with noise drawn from ``rng``.

        Parameters
        ----------
        T_world_optical : array_like, shape (4, 4)
            World-from-optical pose of the sensor.
        rng : numpy.random.Generator, optional
            Source of the depth noise; required unless the noise model is zero.
        """
        T = as_rigid_transform(T_world_optical, "T_world_optical")
        if not self.noise.is_zero:
            check_instance("rng (the range noise is not zero)", rng, np.random.Generator)
        units = self._units[::self.stride, ::self.stride].reshape(-1, 3)
        dist = self._cast(T, units)
        hit = np.isfinite(dist)
        units, dist = units[hit], dist[hit]
        if not self.noise.is_zero:
            # Perturb the depth z = dist * u_z and keep the point on its ray.
            z = dist * units[:, 2]
            z_noisy = z + rng.standard_normal(len(z)) * self.noise.std(z)
            ok = z_noisy > 0
            units, dist = units[ok], z_noisy[ok] / units[ok, 2]
        local = units * dist[:, None]
        return local @ T[:3, :3].T + T[:3, 3]

    def depth(self, T_world_optical) -> np.ndarray:
        """True depth (optical z, metres) of every pixel, ``(H, W)`` float64; NaN where nothing is hit."""
        T = as_rigid_transform(T_world_optical, "T_world_optical")
        h, w = self.intrinsics.height, self.intrinsics.width
        units = self._units.reshape(-1, 3)
        return (self._cast(T, units) * units[:, 2]).reshape(h, w)

    def _cast(self, T: np.ndarray, units: np.ndarray) -> np.ndarray:
        """Range (m) along each optical-frame unit ray from the pose ``T``; NaN for a miss."""
        start = np.broadcast_to(T[:3, 3], units.shape)
        end = T[:3, 3] + (units * self.max_range) @ T[:3, :3].T
        fraction = np.empty(len(units))
        hit_id = np.empty(len(units), dtype=np.int64)
        for i in range(0, len(units), _BATCH):
            res = p.rayTestBatch(start[i:i + _BATCH], end[i:i + _BATCH], numThreads=0,
                                 physicsClientId=self.client)
            if len(res) != min(_BATCH, len(units) - i):
                raise RuntimeError(f"rayTestBatch returned {len(res)} results for {min(_BATCH, len(units) - i)} rays")
            # PyBullet hands back one tuple per ray; unpacking them costs ~1 % of the cast.
            hit_id[i:i + len(res)] = [r[0] for r in res]
            fraction[i:i + len(res)] = [r[2] for r in res]
        return np.where(hit_id >= 0, fraction * self.max_range, np.nan)
