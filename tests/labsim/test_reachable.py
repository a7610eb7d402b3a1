"""labsim.mission.reachable: the free volume a team can reach or see, against a brute-force reference."""
import math

import numpy as np
import pytest
from scipy import ndimage

from entromap.body import RobotBody
from entromap.explore.sight import blocking_distance, sees
from labsim.clearance import ClearanceMap
from labsim.groundtruth import compute_ground_truth
from labsim.mission import reachable
from labsim.mission.reachable import reachable_free
from labsim.solids import Solid
from labsim.transforms import transform

BODY = RobotBody()
EPS = 0.1
RANGE_M = 2.0


def room_shell(bounds, wall_height: float = 1.2):
    """A floor under ``bounds`` and walls just outside them, taller than the mapped volume, as a world's."""
    (x0, y0, _), (x1, y1, _) = bounds
    slabs = [([(x0 + x1) / 2, (y0 + y1) / 2, -0.025], [x1 - x0 + 0.2, y1 - y0 + 0.2, 0.05], "floor"),
             ([x0 - 0.05, (y0 + y1) / 2, wall_height / 2], [0.1, y1 - y0 + 0.2, wall_height], "wall_x0"),
             ([x1 + 0.05, (y0 + y1) / 2, wall_height / 2], [0.1, y1 - y0 + 0.2, wall_height], "wall_x1"),
             ([(x0 + x1) / 2, y0 - 0.05, wall_height / 2], [x1 - x0, 0.1, wall_height], "wall_y0"),
             ([(x0 + x1) / 2, y1 + 0.05, wall_height / 2], [x1 - x0, 0.1, wall_height], "wall_y1")]
    return [Solid("box", transform(centre, [0.0, 0.0, 0.0]), size, name) for centre, size, name in slabs]


def random_room(seed: int):
    """A 2.4 x 1.8 x 0.8 m room with a few random crates, tables (seen under) and shelves (seen over),
    in its floor and walls; and its solids."""
    rng = np.random.default_rng(seed)
    bounds = np.array([[0.0, 0.0, 0.0], [2.4, 1.8, 0.8]])
    solids = room_shell(bounds)
    for k in range(4):
        size = rng.uniform([0.2, 0.2, 0.1], [0.6, 0.6, 0.7])
        centre = [rng.uniform(1.0, 2.3), rng.uniform(0.1, 1.7), rng.uniform(0.05, 0.75)]
        solids.append(Solid("box", transform(centre, [0.0, 0.0, rng.uniform(0, math.pi)]), size, f"crate{k}"))
    truth = compute_ground_truth(solids, bounds, EPS)
    clearance = ClearanceMap(solids, bounds, (0.005, BODY.height_m), 0.02)
    return truth, clearance, np.array([[0.4, 0.9]]), solids


def brute_force(truth, clearance, start, solids):
    """Every free voxel tested against a sensor over every reachable floor column, one by one: seen on a
    clear line whose ray returns from the room's surroundings within range."""
    grid = truth.grid
    origin = grid.lo_index * EPS
    centres = [origin[a] + (np.arange(n) + 0.5) * EPS for a, n in enumerate(grid.shape)]
    def cell(v, a):
        return np.clip(np.floor((v - clearance.origin[a]) / clearance.resolution_m).astype(int), 0,
                       clearance.distance.shape[a] - 1)
    labels, _ = ndimage.label(clearance.distance > BODY.radius_m, np.ones((3, 3), bool))
    floor = labels == labels[cell(start[0], 0), cell(start[1], 1)]
    stands = floor[np.ix_(cell(centres[0], 0), cell(centres[1], 1))]
    r = int(BODY.radius_m / EPS)
    di, dj = np.mgrid[-r:r + 1, -r:r + 1]
    swept = ndimage.binary_dilation(stands, np.hypot(di, dj) <= BODY.radius_m / EPS)[:, :, None] \
        & (centres[2] <= BODY.height_m)[None, None]
    sensors = np.array([[centres[0][i], centres[1][j], BODY.sensor_height_m] for i, j in np.argwhere(stands)])
    tan_low, tan_high = np.tan(BODY.elevation_range())
    occupied, lo = reachable.surroundings(truth, solids, RANGE_M, BODY.sensor_height_m + RANGE_M * tan_high)
    distance, origin = blocking_distance(occupied), lo * EPS
    out = truth.free & swept
    for i, j, k in np.argwhere(truth.free & ~swept):
        point = np.array([centres[0][i], centres[1][j], centres[2][k]])
        d = point - sensors
        horiz = np.hypot(d[:, 0], d[:, 1])
        near = (horiz ** 2 + d[:, 2] ** 2 <= RANGE_M ** 2) & (tan_low * horiz <= d[:, 2]) \
            & (d[:, 2] <= tan_high * horiz)
        out[i, j, k] = any(sees(s, point, distance, origin, EPS, RANGE_M, tan_low, tan_high)
                           and reachable.returns(s, point, RANGE_M, distance, origin, EPS) for s in sensors[near])
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reachable_free_volume_matches_brute_force(seed):
    truth, clearance, start, solids = random_room(seed)
    got = reachable_free(truth, clearance, BODY, start, RANGE_M, solids)
    want = brute_force(truth, clearance, start[0], solids)
    assert 0 < want.sum() < truth.free.sum()      # some free voxels are out of sight
    np.testing.assert_array_equal(got, want)


def test_a_small_sight_budget_only_loses_voxels(monkeypatch):
    truth, clearance, start, solids = random_room(0)
    full = reachable_free(truth, clearance, BODY, start, RANGE_M, solids)
    monkeypatch.setattr(reachable, "SIGHT_TESTS", 1)
    scant = reachable_free(truth, clearance, BODY, start, RANGE_M, solids)
    assert not (scant & ~full).any() and scant.sum() < full.sum()


def test_a_voxel_whose_rays_meet_no_surface_within_range_is_not_seen():
    # the room's free voxels within 2 m of a wall or the floor, beyond them along the ray, are seen; with
    # its walls taken out and its floor lowered out of range, no ray returns and only the swept ones count
    truth, clearance, start, solids = random_room(0)
    walled = reachable_free(truth, clearance, BODY, start, RANGE_M, solids)
    crates = [s for s in solids if s.name.startswith("crate")]
    bare = reachable_free(truth, clearance, BODY, start, RANGE_M, crates)
    assert not (bare & ~walled).any() and bare.sum() < 0.9 * walled.sum()


def test_a_ray_returns_only_from_a_surface_beyond_the_point_within_range():
    bounds = np.array([[0.0, 0.0, 0.0], [3.0, 0.6, 0.8]])
    shell = room_shell(bounds)
    truth = compute_ground_truth([], bounds, EPS)
    occupied, lo = reachable.surroundings(truth, shell, 2.0, 5.0)
    assert occupied.shape == (32, 8, 13)           # one voxel round the bounds, and up to the walls' 1.2 m
    assert occupied[0, 1:-1, :-1].all() and occupied[1:-1, 1:-1, 0].all() and not occupied[1:-1, 1:-1, 1:].any()
    distance, origin = blocking_distance(occupied), lo * EPS
    sensor, point = np.array([0.35, 0.35, 0.45]), np.array([1.05, 0.35, 0.45])   # the wall at x = 3.0 m
    assert reachable.returns(sensor, point, 2.8, distance, origin, EPS)
    assert not reachable.returns(sensor, point, 2.6, distance, origin, EPS)
    assert not reachable.returns(point, sensor, 0.2, distance, origin, EPS)        # before the x = 0 wall
    apart = [Solid("box", transform([3.55, 0.3, 0.6]), [0.1, 0.8, 1.2], "wall_apart")]   # 0.5 m beyond the bounds
    occupied, lo = reachable.surroundings(truth, apart, 2.0, 1.0)
    assert occupied.shape == (37, 8, 11) and occupied[-1, 1:-1, 1:].all()     # held, but no higher than 1 m
    assert reachable.returns(sensor, point, 3.3, blocking_distance(occupied), lo * EPS, EPS)
    assert reachable.surroundings(truth, apart, 0.3, 1.0)[0].shape == (34, 8, 11)      # out of range: left out
