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


def random_room(seed: int):
    """A 2.4 x 1.8 x 0.8 m room with a few random crates, tables (seen under) and shelves (seen over)."""
    rng = np.random.default_rng(seed)
    bounds = np.array([[0.0, 0.0, 0.0], [2.4, 1.8, 0.8]])
    solids = []
    for k in range(4):
        size = rng.uniform([0.2, 0.2, 0.1], [0.6, 0.6, 0.7])
        centre = [rng.uniform(1.0, 2.3), rng.uniform(0.1, 1.7), rng.uniform(0.05, 0.75)]
        solids.append(Solid("box", transform(centre, [0.0, 0.0, rng.uniform(0, math.pi)]), size, f"crate{k}"))
    truth = compute_ground_truth(solids, bounds, EPS)
    clearance = ClearanceMap(solids, bounds, (0.005, BODY.height_m), 0.02)
    return truth, clearance, np.array([[0.4, 0.9]])


def brute_force(truth, clearance, start):
    """Every free voxel tested against a sensor over every reachable floor column, one by one."""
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
    distance = blocking_distance(truth.occupied)
    tan_low, tan_high = np.tan(BODY.elevation_range())
    out = truth.free & swept
    for i, j, k in np.argwhere(truth.free & ~swept):
        point = np.array([centres[0][i], centres[1][j], centres[2][k]])
        d = point - sensors
        horiz = np.hypot(d[:, 0], d[:, 1])
        near = (horiz ** 2 + d[:, 2] ** 2 <= RANGE_M ** 2) & (tan_low * horiz <= d[:, 2]) \
            & (d[:, 2] <= tan_high * horiz)
        out[i, j, k] = any(sees(s, point, distance, origin, EPS, RANGE_M, tan_low, tan_high) for s in sensors[near])
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reachable_free_volume_matches_brute_force(seed):
    truth, clearance, start = random_room(seed)
    got = reachable_free(truth, clearance, BODY, start, RANGE_M)
    want = brute_force(truth, clearance, start[0])
    assert 0 < want.sum() < truth.free.sum()      # some free voxels are out of sight
    np.testing.assert_array_equal(got, want)


def test_a_small_sight_budget_only_loses_voxels(monkeypatch):
    truth, clearance, start = random_room(0)
    full = reachable_free(truth, clearance, BODY, start, RANGE_M)
    monkeypatch.setattr(reachable, "SIGHT_TESTS", 1)
    scant = reachable_free(truth, clearance, BODY, start, RANGE_M)
    assert not (scant & ~full).any() and scant.sum() < full.sum()
