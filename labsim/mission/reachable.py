"""The free volume a team can observe at all: what a robot's body can reach or its camera can see.

A mission's coverage is fairly judged against the free space the robots can
get at, not against the inside of a closed room or a gap behind a cabinet.
From the ground truth and the platform:

1. the floor the body reaches: points of the world's clearance raster (the
   same one the platform's drives are checked against) with room for the body,
   connected to where the robots start;
2. the free voxels the body sweeps standing there, and those the camera sees
   from there: within range, inside the camera's vertical field of view at any
   heading (the platform turns in place), with a line of sight that crosses no
   occupied voxel.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from entromap.explore.sight import blocking_distance, sees

REACHABLE_FRACTION = 0.99
"""The summary reports when the team map first observed this share of the reachable free volume."""


def reachable_free(truth, clearance, body, starts, max_range_m: float) -> np.ndarray:
    """The free voxels (bool, ``truth.grid.shape``) a robot of the team can reach or see.

    Parameters
    ----------
    truth : labsim.groundtruth.GroundTruth
    clearance : labsim.groundtruth.ClearanceMap
        The floor clearance the platform drives by.
    body : entromap.body.RobotBody
        The body (a vertical cylinder on the floor) and its camera.
    starts : (n, 2) array
        The robots' start positions, m.
    max_range_m : float
        The sensor's range, m.
    """
    grid = truth.grid
    eps = grid.voxel_size
    radius_m = body.radius_m
    reach = clearance.distance > radius_m
    labels, _ = ndimage.label(reach, structure=np.ones((3, 3), dtype=bool))
    idx = np.floor((np.asarray(starts, dtype=np.float64).reshape(-1, 2) - clearance.origin)
                   / clearance.resolution_m).astype(np.int64)
    idx = np.clip(idx, 0, np.array(labels.shape) - 1)
    keep = np.unique(labels[idx[:, 0], idx[:, 1]])
    floor = np.isin(labels, keep[keep > 0])
    # The voxel columns the body stands on: their centres on reachable floor.
    cx = (np.arange(grid.lo_index[0], grid.hi_index[0]) + 0.5) * eps
    cy = (np.arange(grid.lo_index[1], grid.hi_index[1]) + 0.5) * eps
    ci = np.clip(np.floor((cx - clearance.origin[0]) / clearance.resolution_m).astype(np.int64), 0, floor.shape[0] - 1)
    cj = np.clip(np.floor((cy - clearance.origin[1]) / clearance.resolution_m).astype(np.int64), 0, floor.shape[1] - 1)
    stands = floor[ci[:, None], cj[None, :]]
    z0 = float(grid.bounds[0, 2])
    cz = (np.arange(grid.lo_index[2], grid.hi_index[2]) + 0.5) * eps
    swept = ndimage.binary_dilation(stands, _disc(radius_m / eps))[:, :, None] & (cz <= z0 + body.height_m)[None, None]
    sensors = np.stack(np.meshgrid(cx, cy, indexing="ij"), axis=-1)[stands]
    sensors = np.column_stack([sensors, np.full(len(sensors), z0 + body.sensor_height_m)])
    seen = _seen(truth.free & ~swept, blocking_distance(truth.occupied), sensors, grid.lo_index.astype(np.float64) * eps, eps,
                 float(max_range_m), *np.tan(body.elevation_range()))
    return truth.free & (swept | seen)


def _disc(radius_cells: float) -> np.ndarray:
    r = int(math.floor(radius_cells))
    di, dj = np.mgrid[-r:r + 1, -r:r + 1]
    return np.hypot(di, dj) <= radius_cells


@numba.njit(cache=True)
def _seen(targets, occupied_distance, sensors, origin, eps, max_range, tan_low, tan_high):
    """Which target voxels some sensor sees (:func:`entromap.explore.sight.sees`)."""
    nx, ny, nz = targets.shape
    out = np.zeros(targets.shape, dtype=np.bool_)
    point = np.zeros(3)
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if not targets[i, j, k]:
                    continue
                point[0] = origin[0] + (i + 0.5) * eps
                point[1] = origin[1] + (j + 0.5) * eps
                point[2] = origin[2] + (k + 0.5) * eps
                for s in range(sensors.shape[0]):
                    if sees(sensors[s], point, occupied_distance, origin, eps, max_range, tan_low, tan_high):
                        out[i, j, k] = True
                        break
    return out
