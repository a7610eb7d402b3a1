"""Duplicated work: entropy removed from voxels a teammate scanned within 60 s before."""
import numpy as np
import pytest

from entromap.geometry import pack_keys
from entromap.map import VoxelMap
from labsim.mission.host import MapCollector
from labsim.mission.redundancy import RedundancyTracker

BOUNDS = ((0.0, 0.0, 0.0), (3.0, 2.0, 0.7))


def wall_batch():
    """A wall at x = 2.5 seen from (0.5, 1.0, 0.35): 200 rays."""
    y, z = np.meshgrid(np.linspace(0.2, 1.8, 20), np.linspace(0.05, 0.65, 10))
    return np.column_stack([np.full(y.size, 2.55), y.ravel(), z.ravel()]), np.array([0.5, 1.0, 0.35])


def collector():
    m = VoxelMap(0.1, 128, BOUNDS)
    return MapCollector(m, 4.0, RedundancyTracker(m.grid, robots=2))


def removed_by_second_scan():
    """Entropy the second of two identical scans removes from the team map, bits."""
    points, origin = wall_batch()
    m = VoxelMap(0.1, 128, BOUNDS)
    m.integrate(points, origin, max_range=4.0)
    before = m.entropy()
    m.integrate(points, origin, max_range=4.0)
    return before - m.entropy()


@pytest.mark.parametrize("second_robot, second_at, redundant", [(1, 30.0, True), (1, 61.0, False), (0, 30.0, False)])
def test_a_teammates_scan_within_the_window_is_redundant(second_robot, second_at, redundant):
    points, origin = wall_batch()
    team = collector()
    team.integrate(points, origin, [], robot=0, time_s=0.0)
    assert team.redundancy.bits == 0.0                          # the first look is never redundant
    team.integrate(points, origin, [], robot=second_robot, time_s=second_at)
    expected = removed_by_second_scan() if redundant else 0.0
    assert expected == 0.0 or expected > 100
    assert team.redundancy.bits == pytest.approx(expected, rel=1e-9)


def test_only_the_shared_voxels_count():
    points, origin = wall_batch()
    team = collector()
    team.integrate(points[points[:, 1] < 1.0], origin, [], robot=0, time_s=0.0)
    team.integrate(points[points[:, 1] >= 0.6], origin, [], robot=1, time_s=5.0)   # overlapping at 0.6-1.0
    shared = team.redundancy.bits
    team.integrate(points, origin, [], robot=0, time_s=10.0)                       # all of it again
    assert 0 < shared < team.redundancy.bits
    before = team.redundancy.bits
    team.integrate(points, origin, [])                           # no robot named: not tracked
    assert team.redundancy.bits == before


def test_the_sparse_record_counts_as_every_scan_remembered():
    """Random scans by three robots against a record of every (time, robot) per voxel."""
    m = VoxelMap(0.1, 128, BOUNDS)
    tracker, history, expected = RedundancyTracker(m.grid, robots=3), {}, 0.0
    rng = np.random.default_rng(3)
    all_keys = np.unique(pack_keys(m.grid.index(rng.uniform((0, 0, 0), (3, 2, 0.7), (400, 3)))))
    for t in np.sort(rng.uniform(0, 300, 60)):
        keys = np.unique(rng.choice(all_keys, 50))
        removed, robot = rng.uniform(0, 2, len(keys)), int(rng.integers(3))
        for k, bits in zip(keys, removed):
            if any(r != robot and s >= t - 60.0 for s, r in history.get(k, [])):
                expected += bits
            history.setdefault(k, []).append((t, robot))
        tracker.add(keys, removed, robot, t)
    assert expected > 0 and tracker.bits == pytest.approx(expected, rel=1e-12)
    assert len(tracker.keys) == len(history) and np.all(np.diff(tracker.keys) > 0)
    other = RedundancyTracker(m.grid, robots=3)
    other.restore(tracker.arrays(), tracker.bits)
    assert other.bits == tracker.bits and np.array_equal(other.keys, tracker.keys)
    with pytest.raises(ValueError, match="robots outside 0-1"):
        RedundancyTracker(m.grid, robots=2).restore(tracker.arrays(), 0.0)
