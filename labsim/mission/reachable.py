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
   occupied voxel, on a ray that returns: one that meets a surface beyond the
   voxel within range (the world's walls, floor and what stands above the
   mapped volume count), as a ray with no return gives no depth and so observes
   nothing.

The sight test is per free voxel, against the standing places within its reach only: those
whose horizontal distance lets the voxel lie inside range and the vertical field. They are
tried coarse to fine (every 16th column of the floor, then every 8th, ..., each stride nearest
first) and at most :data:`SIGHT_TESTS` lines are traced per voxel, so the cost is linear in the
volume: a voxel seen at all is mostly seen from the first places tried, and one seen from none
costs the budget. A voxel with no standing place within reach costs one look-up.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from entromap.cores import deal
from entromap.explore.sight import blocking_distance, in_view, line_clear
from labsim.groundtruth import grown_coverage

REACHABLE_FRACTION = 0.99
"""The summary reports when the team map first observed this share of the reachable free volume."""
SIGHT_TESTS = 1024
"""Most lines of sight traced for one voxel before it counts as seen from nowhere."""
BLIND_LINES = 64
"""Most of those that may be clear but on a ray that returns nothing: a voxel in open space, clear to many
places, whose rays meet no surface within range from any (lines blocked before it cost far less)."""
STRIDES = (16, 8, 4, 2, 1)
"""Strides (columns) of the standing places tried in turn, coarse to fine."""


def reachable_free(truth, clearance, body, starts, max_range_m: float, solids=()) -> np.ndarray:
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
    solids : sequence of labsim.solids.Solid
        The world's solids, whose voxels around the bounds and above them (:func:`surroundings`) return
        rays as the truth's occupied voxels do; none by default.
    """
    grid = truth.grid
    eps = grid.voxel_size
    radius_m = body.radius_m
    reach = clearance.distance > radius_m
    idx = np.floor((np.asarray(starts, dtype=np.float64).reshape(-1, 2) - clearance.origin)
                   / clearance.resolution_m).astype(np.int64)
    idx = np.clip(idx, 0, np.array(reach.shape) - 1)
    seeds = np.zeros(reach.shape, dtype=bool)
    seeds[idx[:, 0], idx[:, 1]] = True
    # the floor connected to a start: grown from the starts through reach (a bool raster, where
    # labelling every component would hold an int32 one)
    floor = ndimage.binary_propagation(seeds, structure=np.ones((3, 3), dtype=bool), mask=reach)
    # The voxel columns the body stands on: their centres on reachable floor.
    cx = (np.arange(grid.lo_index[0], grid.hi_index[0]) + 0.5) * eps
    cy = (np.arange(grid.lo_index[1], grid.hi_index[1]) + 0.5) * eps
    ci = np.clip(np.floor((cx - clearance.origin[0]) / clearance.resolution_m).astype(np.int64), 0, floor.shape[0] - 1)
    cj = np.clip(np.floor((cy - clearance.origin[1]) / clearance.resolution_m).astype(np.int64), 0, floor.shape[1] - 1)
    stands = floor[ci[:, None], cj[None, :]]
    z0 = float(grid.bounds[0, 2])
    cz = (np.arange(grid.lo_index[2], grid.hi_index[2]) + 0.5) * eps
    swept = ndimage.binary_dilation(stands, _disc(radius_m / eps))[:, :, None] & (cz <= z0 + body.height_m)[None, None]
    # how far (m) each column lies from the nearest standing place: no place in reach, no test
    to_stand = ndimage.distance_transform_edt(~stands, sampling=eps) if stands.any() else np.full(stands.shape, np.inf)
    di, dj, rho, level_start = _offsets(int(math.ceil(max_range_m / eps)) + 1)
    sensor_z = z0 + body.sensor_height_m
    tan_low, tan_high = np.tan(body.elevation_range())
    occupied, field_lo = surroundings(truth, solids, max_range_m, sensor_z + max_range_m * max(tan_high, 0.0))
    seen = np.zeros(grid.shape, dtype=bool)
    deal(_seen, truth.free & ~swept, stands, to_stand, blocking_distance(occupied), grid.lo_index - field_lo,
         grid.lo_index.astype(np.float64) * eps, eps, sensor_z, float(max_range_m), tan_low, tan_high,
         di, dj, rho * eps, level_start, SIGHT_TESTS, max(1, SIGHT_TESTS // BLIND_LINES), seen)
    return truth.free & (swept | seen)


def surroundings(truth, solids, max_range_m: float, top_m: float) -> tuple[np.ndarray, np.ndarray]:
    """What may return a camera's ray from within the bounds: the occupied voxels (bool) of the box that
    holds the bounds grown by one voxel on every side (the walls and the floor just outside them) and
    every one of ``solids`` as far as ``max_range_m`` beyond them, but no higher than ``top_m`` (m: as
    high as a ray within range rises); and the index of its voxel [0, 0, 0]."""
    grid, eps = truth.grid, truth.grid.voxel_size
    lo, hi = grid.lo_index - 1, grid.hi_index + 1
    for solid in solids:
        box = solid.aabb() / eps
        lo, hi = np.minimum(lo, np.floor(box[0] + 1e-9).astype(np.int64)), \
            np.maximum(hi, np.ceil(box[1] - 1e-9).astype(np.int64))
    reach = int(math.ceil(max_range_m / eps))
    lo, hi = np.maximum(lo, grid.lo_index - reach), np.minimum(hi, grid.hi_index + reach)
    hi[2] = min(hi[2], max(grid.hi_index[2] + 1, int(math.ceil(top_m / eps - 1e-9))))
    return grown_coverage(truth, solids, lo, hi) >= truth.occupied_share, lo


def _disc(radius_cells: float) -> np.ndarray:
    r = int(math.floor(radius_cells))
    di, dj = np.mgrid[-r:r + 1, -r:r + 1]
    return np.hypot(di, dj) <= radius_cells


def _offsets(radius: int):
    """Column offsets within ``radius`` (columns), in the order they are tried: by stride of
    :data:`STRIDES` (an offset belongs to the coarsest stride dividing both its components), and
    by distance within a stride. Returns di, dj, their distance (columns) and each stride's start."""
    di, dj = (a.ravel() for a in np.mgrid[-radius:radius + 1, -radius:radius + 1])
    rho = np.hypot(di, dj)
    keep = rho <= radius
    di, dj, rho = di[keep], dj[keep], rho[keep]
    level = np.full(len(di), len(STRIDES) - 1)
    for k, stride in reversed(list(enumerate(STRIDES))):
        level[(di % stride == 0) & (dj % stride == 0)] = k
    order = np.lexsort((rho, level))
    starts = np.searchsorted(level[order], np.arange(len(STRIDES) + 1))
    return di[order].astype(np.int64), dj[order].astype(np.int64), rho[order], starts.astype(np.int64)


@numba.njit(cache=True)
def _reach_window(dz, max_range, tan_low, tan_high):
    """The horizontal distances (lo, hi) from which a point ``dz`` above the sensor lies within range
    and the vertical field (:func:`entromap.explore.sight.in_view`); lo > hi when there are none."""
    if dz * dz > max_range * max_range:
        return 1.0, 0.0
    lo, hi = 0.0, math.sqrt(max_range * max_range - dz * dz)
    if dz > 0:
        if tan_high <= 0:
            return 1.0, 0.0
        lo = dz / tan_high
        if tan_low > 0:
            hi = min(hi, dz / tan_low)
    elif dz < 0:
        if tan_low >= 0:
            return 1.0, 0.0
        lo = dz / tan_low
        if tan_high < 0:
            hi = min(hi, dz / tan_high)
    elif tan_low > 0 or tan_high < 0:
        return 1.0, 0.0
    return lo, hi


@numba.njit(cache=True, nogil=True)
def _seen(targets, stands, to_stand, occupied_distance, shift, origin, eps, sensor_z, max_range, tan_low, tan_high,
          di, dj, rho_m, level_start, budget, blind_cost, out, first, step):
    """Which target voxels (their voxel [0, 0, 0] at ``origin``) a sensor over some standing column sees
    (:func:`entromap.explore.sight.sees`) on a ray that returns (:func:`returns`; ``occupied_distance``
    the blocking distance of :func:`surroundings`, whose voxel ``shift`` is the targets' [0, 0, 0]),
    trying the columns of each stride of :func:`_offsets` within the voxel's reach window, at most
    ``budget`` lines a voxel, a clear line whose ray returns nothing counting ``blind_cost``; into ``out``,
    the rows first, first + step, ... (:func:`entromap.cores.deal`)."""
    field_origin = origin - shift * eps
    nx, ny, nz = targets.shape
    point = np.zeros(3)
    sensor = np.zeros(3)
    sensor[2] = sensor_z
    slack = 1e-9 * max_range
    for k in range(nz):
        point[2] = origin[2] + (k + 0.5) * eps
        lo, hi = _reach_window(point[2] - sensor_z, max_range, tan_low, tan_high)
        if lo > hi:
            continue
        for i in range(first, nx, step):
            for j in range(ny):
                if not targets[i, j, k]:
                    continue
                # what returns a ray lies at least d - 1/2 voxels from the point: no farther sensor sees it
                far = min(hi, max_range - (occupied_distance[i + shift[0], j + shift[1], k + shift[2]] - 0.5) * eps)
                if far < lo or to_stand[i, j] > far + slack:
                    continue
                point[0] = origin[0] + (i + 0.5) * eps
                point[1] = origin[1] + (j + 0.5) * eps
                tests = 0
                for level in range(len(level_start) - 1):
                    a = level_start[level] + np.searchsorted(rho_m[level_start[level]:level_start[level + 1]],
                                                             lo - slack)
                    for o in range(a, level_start[level + 1]):
                        if rho_m[o] > far + slack:
                            break
                        si, sj = i + di[o], j + dj[o]
                        if si < 0 or sj < 0 or si >= nx or sj >= ny or not stands[si, sj]:
                            continue
                        sensor[0] = origin[0] + (si + 0.5) * eps
                        sensor[1] = origin[1] + (sj + 0.5) * eps
                        if not in_view(point[0] - sensor[0], point[1] - sensor[1], point[2] - sensor[2],
                                       max_range, tan_low, tan_high):
                            continue
                        tests += 1
                        if line_clear(sensor[0], sensor[1], sensor[2], point[0], point[1], point[2],
                                      occupied_distance, field_origin, eps):
                            if returns(sensor, point, max_range, occupied_distance, field_origin, eps):
                                out[i, j, k] = True
                                break
                            tests += blind_cost - 1
                        if tests >= budget:
                            break
                    if out[i, j, k] or tests >= budget:
                        break


@numba.njit(cache=True)
def returns(sensor, point, max_range, distance, origin, eps) -> bool:
    """Whether the ray from ``sensor`` through ``point`` (3,) meets a blocking voxel of the
    :func:`~entromap.explore.sight.blocking_distance` field ``distance`` beyond the point and within
    ``max_range`` of the sensor: where it meets none, the camera measures no depth."""
    d = point - sensor
    scale = max_range / math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    return not line_clear(point[0], point[1], point[2], sensor[0] + d[0] * scale, sensor[1] + d[1] * scale,
                          sensor[2] + d[2] * scale, distance, origin, eps)
