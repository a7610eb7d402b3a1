"""Duplicated work: entropy removed from voxels a teammate scanned within 60 s before."""
import numpy as np
import pytest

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
