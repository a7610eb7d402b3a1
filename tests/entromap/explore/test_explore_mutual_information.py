"""Eqs. (9), (18)-(20): hand-computed, then on a real map against the compiled visible-map sums."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, SelectionContext, Teammate
from entromap.explore.mutual_information import (mutual_information, team_entropy, team_joint_entropy,
                                                 team_visible_voxels)
from entromap.explore.visibility import visible_entropy, visible_voxels

from explore_maps import explore_columns


def _mask(*voxels):
    m = np.zeros((3, 3, 3), dtype=bool)
    for v in voxels:
        m[v] = True
    return m


H = np.arange(27, dtype=float).reshape(3, 3, 3) / 4    # distinct entropies, bits


def test_team_voxels_are_the_union_and_their_entropy_the_sum():
    w = team_visible_voxels([_mask((0, 0, 0), (1, 1, 1)), _mask((1, 1, 1), (2, 2, 2))])
    assert set(map(tuple, np.argwhere(w))) == {(0, 0, 0), (1, 1, 1), (2, 2, 2)}
    assert team_entropy(H, w) == pytest.approx((0 + 13 + 26) / 4)
    assert not team_visible_voxels([], (3, 3, 3)).any()
    with pytest.raises(ValueError, match="shape"):
        team_visible_voxels([])


def test_mutual_information_is_zero_for_disjoint_maps_and_the_overlap_entropy_otherwise():
    z = _mask((0, 0, 0), (0, 0, 1), (0, 0, 2))
    assert mutual_information(H, z, _mask((2, 2, 2))) == 0.0
    w = _mask((0, 0, 1), (0, 0, 2), (2, 2, 2))
    assert mutual_information(H, z, w) == pytest.approx((1 + 2) / 4)


def test_team_joint_entropy_counts_the_overlap_once():
    z = _mask((0, 0, 0), (0, 0, 1))
    w = _mask((0, 0, 1), (1, 0, 0))
    h_t = team_joint_entropy(visible_entropy(H, z), team_entropy(H, w), mutual_information(H, z, w))
    assert h_t == pytest.approx(visible_entropy(H, z | w))


@pytest.fixture(scope="module")
def strip_map():
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    return explore_columns(m, [(i, j) for i in range(40) for j in range(0, 40, 3)])   # entropy varies


def _candidate(ctx, centre):
    return int(np.flatnonzero(np.all(np.isclose(ctx.candidates.centres, centre), axis=1))[0])


@pytest.mark.parametrize("mate_position, mate_yaw, overlapping", [
    ([3.95, 2.05, 0.35], np.pi, True),     # across the room, looking back at the robot
    ([0.45, 2.05, 0.35], np.pi, False),    # behind the robot, looking away
])
def test_compiled_visible_maps_match_eqs_9_and_15(strip_map, mate_position, mate_yaw, overlapping):
    m = strip_map
    pose = Pose([1.05, 2.05, 0.35], yaw=0.0)
    mate = Teammate(Pose(mate_position, yaw=mate_yaw), 2.0, 0.5)
    ctx = SelectionContext(m, pose, 2.0, 0.5, [mate], ExploreParams())
    i = _candidate(ctx, [1.55, 2.05, 0.35])
    # No gradient there, so the gaze is the direction from the robot: +x, which the ring holds exactly.
    assert np.allclose(ctx.gaze[i], [1.0, 0.0, 0.0]) and ctx.gaze_axis[i] == 0
    sums, _, counts = ctx.cone_sums(np.stack([ctx.entropy, ctx.team_weights[0]]), [i])

    lo, hi = m.grid.lo_index, m.grid.hi_index
    h = m.dense_entropy(lo, hi)
    z = visible_voxels(m.grid, lo, hi, [1.55, 2.05, 0.35], [1.0, 0, 0], 2.0, 0.5)
    w = visible_voxels(m.grid, lo, hi, mate.pose.position, mate.pose.heading(), 2.0, 0.5)
    assert counts[0] == z.sum()
    assert sums[0, 0] == pytest.approx(visible_entropy(h, z))
    mi = mutual_information(h, z, w)
    assert sums[0, 1] == pytest.approx(mi)
    assert (mi > 0) == overlapping
