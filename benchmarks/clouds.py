"""Synthetic point clouds for the map benchmarks: a stereo camera in a room, a spinning laser in a hall.

Scenes are sets of axis-aligned boxes: one *enclosure* (a room or hall) seen from
inside, whose walls, floor and ceiling the rays hit from within, and solid
*obstacles* (boxes) hit from outside. Rays are cast analytically (slab test), so
the clouds are exact up to the noise that is added on purpose. All randomness
comes from the ``numpy.random.Generator`` passed in.
"""
from __future__ import annotations

import entromap  # noqa: F401  (first: it keeps NumPy to the kernels missions are pinned with)
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Scene:
    """An enclosure ``(lo, hi)`` seen from inside and solid obstacle boxes ``(M, 2, 3)``, in metres."""

    enclosure: np.ndarray
    obstacles: np.ndarray


@dataclass(frozen=True)
class Scan:
    """One batch of measurements: end points ``(N, 3)`` and the sensor origin ``(3,)``, world frame."""

    points: np.ndarray
    origin: np.ndarray


def cast(scene: Scene, origin: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Distance along each unit direction ``(N, 3)`` to the first surface of the scene (inf if none)."""
    o = np.asarray(origin, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / dirs                                           # +-inf on axis-parallel rays
        lo, hi = scene.enclosure
        ta = (lo - o) * inv
        tb = (hi - o) * inv
        t = np.nanmin(np.maximum(ta, tb), axis=1)                 # exit from the enclosure
        for box_lo, box_hi in scene.obstacles:
            ta = (box_lo - o) * inv
            tb = (box_hi - o) * inv
            t_near = np.nanmax(np.minimum(ta, tb), axis=1)
            t_far = np.nanmin(np.maximum(ta, tb), axis=1)
            enter = (t_near <= t_far) & (t_near > 0.0)
            t = np.where(enter & (t_near < t), t_near, t)
    return t


def _boxes(rng, n, xy_lo, xy_hi, size_lo, size_hi, keep_clear, clearance):
    """``n`` random floor-standing boxes whose footprints stay ``clearance`` m from the points ``keep_clear``."""
    out = []
    while len(out) < n:
        size = rng.uniform(size_lo, size_hi)
        corner = np.array([*rng.uniform(xy_lo, np.asarray(xy_hi) - size[:2]), 0.0])
        lo, hi = corner, corner + size
        near = [np.all((p[:2] > lo[:2] - clearance) & (p[:2] < hi[:2] + clearance)) for p in keep_clear]
        if not any(near):
            out.append((lo, hi))
    return np.array(out, dtype=np.float64).reshape(-1, 2, 3)


# -- a stereo camera in a room ------------------------------------------------------

def camera_scene(rng: np.random.Generator) -> tuple[Scene, np.ndarray]:
    """A 6 x 5 x 2.8 m room with a crate 0.5 m ahead and a few boxes behind it; returns the scene and the camera position."""
    cam = np.array([2.6, 0.1, 1.2])
    room = np.array([[0.0, -2.5, 0.0], [6.0, 2.5, 2.8]])
    near = np.array([[[cam[0] + 0.5, -0.9, 0.0], [cam[0] + 1.0, -0.2, 0.9]]])   # a crate 0.5 m ahead
    boxes = _boxes(rng, 5, (cam[0] + 1.2, -2.4), (5.9, 2.4), (0.3, 0.3, 0.3), (1.2, 1.0, 1.6), [cam], 0.6)
    return Scene(room, np.concatenate([near, boxes])), cam


def camera_cloud(rng: np.random.Generator, width: int = 160, height: int = 120, hfov_deg: float = 60.0,
                 baseline_m: float = 0.12, disparity_sigma_px: float = 0.25, dropout: float = 0.03) -> Scan:
    """One depth frame of a pinhole stereo camera looking along +x (tilted 10 degrees down).

    Depth noise is stereo-like: a disparity error of ``disparity_sigma_px`` pixels
    gives a depth error of sigma_z = z^2 sigma_d / (f b), growing with the square of depth;
    a share ``dropout`` of pixels (failed matches) returns nothing.
    """
    scene, cam = camera_scene(rng)
    f = (width / 2) / np.tan(np.radians(hfov_deg) / 2)
    u, v = np.meshgrid(np.arange(width) + 0.5 - width / 2, np.arange(height) + 0.5 - height / 2)
    # camera frame: x forward, y left, z up
    rays = np.stack([np.full(u.size, f), -u.ravel(), -v.ravel()], axis=1)
    tilt = np.radians(-10.0)
    rot = np.array([[np.cos(tilt), 0, -np.sin(tilt)], [0, 1, 0], [np.sin(tilt), 0, np.cos(tilt)]])
    rays = rays @ rot.T
    norm = np.linalg.norm(rays, axis=1)
    dirs = rays / norm[:, None]
    dist = cast(scene, cam, dirs)
    optical = rot @ np.array([1.0, 0.0, 0.0])
    z = dist * (dirs @ optical)                                  # depth along the optical axis
    sigma_z = z ** 2 * disparity_sigma_px / (f * baseline_m)
    z_noisy = z + rng.normal(0.0, 1.0, z.shape) * sigma_z
    keep = np.isfinite(z) & (rng.random(z.shape) >= dropout) & (z_noisy > 0.1)
    pts = cam + dirs[keep] * (dist[keep] * z_noisy[keep] / z[keep])[:, None]
    return Scan(pts, cam.copy())


# -- a spinning multi-beam laser in a hall --------------------------------------------

def hall_scene(rng: np.random.Generator, origins: np.ndarray) -> Scene:
    """A 40 x 30 x 8 m hall with boxes 1-4 m across and 0.5-4 m high, clear of the scanner positions."""
    hall = np.array([[-20.0, -15.0, 0.0], [20.0, 15.0, 8.0]])
    boxes = _boxes(rng, 18, (-19.5, -14.5), (19.5, 14.5), (1.0, 1.0, 0.5), (4.0, 4.0, 4.0), list(origins), 1.5)
    return Scene(hall, boxes)


def laser_scans(rng: np.random.Generator, origins=None, rows: int = 32, steps: int = 2800,
                elev_deg=(-25.0, 15.0), max_range_m: float = 25.0, range_sigma_m: float = 0.02) -> list[Scan]:
    """Sweeps of a spinning ``rows``-beam scanner, one per origin, over a shared hall.

    Each sweep has ``rows * steps`` beams (89,600 by default); beams with no return
    within ``max_range_m`` are dropped, as a real scanner reports nothing for them.
    Range noise is Gaussian with ``range_sigma_m``.
    """
    if origins is None:
        origins = np.array([[0.0, 0.0, 1.8], [7.0, 4.0, 1.8], [-6.0, -5.0, 1.8]])
    origins = np.asarray(origins, dtype=np.float64)
    scene = hall_scene(rng, origins)
    elev = np.radians(np.linspace(elev_deg[0], elev_deg[1], rows))
    scans = []
    for k, o in enumerate(origins):
        az = np.arange(steps) * (2 * np.pi / steps) + rng.uniform(0, 2 * np.pi / steps) + 0.37 * k
        e, a = np.meshgrid(elev, az, indexing="ij")
        dirs = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1).reshape(-1, 3)
        dist = cast(scene, o, dirs)
        r = dist + rng.normal(0.0, range_sigma_m, dist.shape)
        keep = np.isfinite(dist) & (r <= max_range_m) & (r > 0.3)
        scans.append(Scan(o + dirs[keep] * r[keep, None], o.copy()))
    return scans
