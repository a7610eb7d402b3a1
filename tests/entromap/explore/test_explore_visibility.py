"""Eqs. (12), (15), (17) on hand-computed cases."""
import numpy as np
import pytest

from entromap.explore.visibility import check_visibility, in_visibility_region, visible_entropy, visible_voxels
from entromap.geometry import VoxelGrid


def test_region_is_a_cone_of_range_r_and_half_angle_alpha():
    x = np.zeros(3)
    p = np.array([1.0, 0.0, 0.0])
    pts = np.array([
        [1.0, 0.0, 0.0],      # on the axis
        [2.0, 0.0, 0.0],      # on the axis, at r
        [2.1, 0.0, 0.0],      # beyond r
        [1.0, 1.0, 0.0],      # 45 degrees
        [1.0, 0.9, 0.0],      # 42 degrees
        [-1.0, 0.0, 0.0],     # behind
        [0.0, 0.0, 0.0],      # the apex
    ])
    got = in_visibility_region(pts, x, p, r=2.0, alpha=np.deg2rad(44))
    assert got.tolist() == [True, True, False, False, True, False, True]


def test_visible_voxels_of_a_3x3x3_box():
    grid = VoxelGrid(1.0)
    x = grid.centre([[1, 1, 1]])[0]
    # r = 1.5 reaches face (1 voxel) and edge (1.41) neighbours; alpha = 50 deg admits the edges.
    z = visible_voxels(grid, [0, 0, 0], [3, 3, 3], x, [1.0, 0, 0], 1.5, np.deg2rad(50))
    expect = {(1, 1, 1), (2, 1, 1), (2, 0, 1), (2, 2, 1), (2, 1, 0), (2, 1, 2)}
    assert set(map(tuple, np.argwhere(z))) == expect
    # The box origin shifts indices: the same voxels, relative to lo.
    z2 = visible_voxels(grid, [-1, -1, -1], [4, 4, 4], x, [1.0, 0, 0], 1.5, np.deg2rad(50))
    assert set(map(tuple, np.argwhere(z2) - 1)) == expect


def test_visible_map_entropy_sums_the_visible_voxels():
    h = np.arange(27, dtype=float).reshape(3, 3, 3)
    z = np.zeros((3, 3, 3), dtype=bool)
    z[1, 1, 1] = z[2, 1, 1] = True
    assert visible_entropy(h, z) == 13.0 + 22.0
    with pytest.raises(ValueError, match="same shape"):
        visible_entropy(h, z[:2])


@pytest.mark.parametrize("r, alpha, match", [
    (0.0, 0.5, "r must"), (-1.0, 0.5, "r must"), (float("inf"), 0.5, "r must"),
    (1.0, 0.0, "alpha"), (1.0, np.pi, "alpha"), (1.0, float("nan"), "alpha"), ("a", 0.5, "r must be a finite number"),
])
def test_bad_visibility_parameters(r, alpha, match):
    with pytest.raises(ValueError, match=match):
        check_visibility(r, alpha)
