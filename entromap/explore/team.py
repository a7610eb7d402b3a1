"""Teammates as a robot sees them: announced viewpoints (Y_s_j, r_j, α_j) and bodies (paper §V-C.3-5)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from entromap.body import RobotBody
from entromap.explore.visibility import check_visibility
from entromap.geometry import as_xy
from entromap.pose import Pose
from entromap.validate import check_instance, positive

_TOL = 1e-9


@dataclass(frozen=True)
class Teammate:
    """The last viewpoint a teammate j announced, with its visibility and body.

    Parameters
    ----------
    pose : Pose
        Its selected sensor pose Y_s_j.
    r : float
        Its range r_j, m.
    alpha : float
        Its half-angle α_j, rad.
    body_radius : float
        Radius of its body, m: a vertical cylinder from the floor up to the sensor (a
        Scout's, :class:`RobotBody`, unless it says otherwise).
    position : (2,) array, optional
        Where its base stood when it announced (x, y), m: the body the planner
        avoids. Without it, the announced pose's (x, y).
    """

    pose: Pose
    r: float
    alpha: float
    body_radius: float = RobotBody.radius_m
    position: np.ndarray | None = None

    def __post_init__(self):
        check_instance("Teammate.pose", self.pose, Pose)
        r, alpha = check_visibility(self.r, self.alpha, "Teammate")
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "body_radius", positive("Teammate.body_radius", self.body_radius))
        xy = self.pose.position[:2] if self.position is None else self.position
        object.__setattr__(self, "position", as_xy(xy, "Teammate.position").copy())    # not a view of the caller's

    def centre_of_mass(self, floor: float) -> np.ndarray:
        """Centre of its body cylinder, m."""
        return body_centre(self.pose.position, floor)

    def body_voxels(self, grid, lo, hi, floor: float) -> np.ndarray:
        """O_j(Y_s_j): the voxels its body occupies, as a bool mask over the index box [lo, hi)."""
        return body_mask(grid, lo, hi, self.pose.position, self.body_radius, floor)


def body_centre(sensor_position, floor: float) -> np.ndarray:
    """Centre of mass of a robot body (vertical cylinder from ``floor`` to the sensor), m; (..., 3)."""
    c = np.array(sensor_position, dtype=np.float64)
    c[..., 2] = 0.5 * (floor + c[..., 2])
    return c


def body_layers(grid, z_low: float, z_top: float) -> tuple[int, int]:
    """Global layer indices [k0, k1] of voxels overlapping the heights (z_low, z_top], m.

    A layer spanning [kε, (k + 1)ε) belongs when it rises above ``z_low`` and
    starts at or below ``z_top``, so the sensor's own voxel always does.
    """
    eps = grid.voxel_size
    k0 = int(np.floor(z_low / eps + _TOL))
    k1 = int(np.floor(z_top / eps + _TOL))
    return k0, max(k0, k1)


def body_box(grid, sensor_position, radius: float, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The part [lo', hi') of the index box [lo, hi) that holds every voxel :func:`body_mask` may set for
    a body of ``radius`` under the sensor (its columns, every layer)."""
    x = np.asarray(sensor_position, dtype=np.float64)
    eps = grid.voxel_size
    reach = np.array([radius, radius]) * (1 + _TOL) + eps
    own = grid.index(x[None])[0]
    low = np.minimum(np.floor((x[:2] - reach) / eps).astype(np.int64), own[:2])
    high = np.maximum(np.ceil((x[:2] + reach) / eps).astype(np.int64) + 1, own[:2] + 1)
    lo, hi = np.asarray(lo, dtype=np.int64), np.asarray(hi, dtype=np.int64)
    return (np.concatenate([np.maximum(lo[:2], low), lo[2:]]),
            np.concatenate([np.minimum(hi[:2], high), hi[2:]]))


def body_mask(grid, lo, hi, sensor_position, radius: float, floor: float) -> np.ndarray:
    """Voxels of a body cylinder over the index box [lo, hi), as a bool mask.

    Columns whose centre lies within ``radius`` of the sensor's xy belong (and
    always the sensor's own column); layers from ``floor`` up to the sensor.
    """
    lo = np.asarray(lo, dtype=np.int64)
    hi = np.asarray(hi, dtype=np.int64)
    x = np.asarray(sensor_position, dtype=np.float64)
    eps = grid.voxel_size
    out = np.zeros(tuple(hi - lo), dtype=bool)
    ci = np.arange(lo[0], hi[0])
    cj = np.arange(lo[1], hi[1])
    dx = (ci + 0.5) * eps - x[0]
    dy = (cj + 0.5) * eps - x[1]
    cols = dx[:, None] ** 2 + dy[None, :] ** 2 <= radius ** 2 * (1 + _TOL)
    own = grid.index(x[None])[0]
    if lo[0] <= own[0] < hi[0] and lo[1] <= own[1] < hi[1]:
        cols[own[0] - lo[0], own[1] - lo[1]] = True
    k0, k1 = body_layers(grid, floor, x[2])
    z0, z1 = max(k0, lo[2]) - lo[2], min(k1 + 1, hi[2]) - lo[2]
    if z1 > z0:
        out[:, :, z0:z1] = cols[:, :, None]
    return out
