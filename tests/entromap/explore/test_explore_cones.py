"""The tabulated visible regions agree with eq. (12); the occlusion ray tree hides what is behind."""
import numpy as np
import pytest

from entromap.explore.cones import GazeRing, cone_mask, cone_sums, cone_table
from entromap.explore.visibility import in_visibility_region


def _level_ring(pitch, n):
    return GazeRing(np.array([0, 0, -np.sin(pitch)]), np.array([np.cos(pitch), 0, 0]),
                    np.array([0, np.cos(pitch), 0]), n)


def _offsets(table, d):
    sl = slice(table.starts[d], table.starts[d + 1])
    return set(map(tuple, table.offsets[sl][table.in_cone[sl]]))


def _brute(axis, r_vox, alpha):
    n = int(r_vox)
    ax = np.arange(-n, n + 1)
    off = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    return set(map(tuple, off[in_visibility_region(off.astype(float), np.zeros(3), axis, r_vox, alpha)]))


@pytest.mark.parametrize("pitch, r_vox, alpha", [(0.0, 6.0, 0.5), (0.21, 7.3, 0.4), (-0.4, 5.5, 1.2)])
def test_table_holds_exactly_the_offsets_of_eq_12(pitch, r_vox, alpha):
    ring = _level_ring(pitch, 16)
    table = cone_table(ring, r_vox, alpha)
    axes = ring.axes()
    assert np.allclose(np.linalg.norm(axes, axis=1), 1)
    for d in (0, 3, 8, 13):
        assert _offsets(table, d) == _brute(axes[d], r_vox, alpha)


def test_subset_of_axes_and_layer_limits():
    ring = _level_ring(0.0, 8)
    full = cone_table(ring, 6.0, 0.6)
    part = cone_table(ring, 6.0, 0.6, axes=[2], dz_range=(-1, 1))
    assert part.starts[2] == 0 and part.starts[3] == part.starts[-1]       # only axis 2 has entries
    assert _offsets(part, 2) == {o for o in _offsets(full, 2) if -1 <= o[2] <= 1}


def test_nearest_axis_by_angle_in_the_plane():
    ring = _level_ring(0.3, 8)
    yaw = np.array([0.0, np.pi / 4 + 0.1, -np.pi / 2, np.pi])
    assert ring.nearest(np.stack([np.cos(yaw), np.sin(yaw), np.zeros(4)], 1)).tolist() == [0, 1, 6, 4]


def test_sums_match_dense_masks_and_flags_or_the_bits():
    ring = _level_ring(0.1, 12)
    table = cone_table(ring, 5.0, 0.5)
    rng = np.random.default_rng(0)
    weights = rng.random((2, 12, 11, 7))
    bits = np.zeros((12, 11, 7), dtype=np.int64)
    bits[7, 5, 3] = 0b10                          # 4 voxels ahead of the first viewpoint
    origins = np.array([[3, 5, 3], [0, 0, 0], [11, 10, 6]])
    axes = np.array([0, 2, 7])
    sums, flags, counts = cone_sums(table, origins, axes, weights, bits)
    for n in range(3):
        mask = cone_mask(table, origins[n], axes[n], weights.shape[1:])
        assert counts[n] == mask.sum()
        assert np.allclose(sums[n], [w[mask].sum() for w in weights])
        assert flags[n] == (0b10 if mask[7, 5, 3] else 0)
    assert flags[0] == 0b10


def test_occlusion_with_nothing_blocked_changes_nothing():
    ring = _level_ring(0.2, 12)
    plain, tree = cone_table(ring, 6.0, 0.5), cone_table(ring, 6.0, 0.5, with_ancestors=True)
    weights = np.random.default_rng(1).random((1, 15, 15, 9))
    origins, axes = np.array([[7, 7, 4], [2, 3, 4]]), np.array([1, 9])
    a = cone_sums(plain, origins, axes, weights)
    b = cone_sums(tree, origins, axes, weights, blocked=np.zeros((15, 15, 9), dtype=bool))
    assert np.allclose(a[0], b[0]) and np.array_equal(a[2], b[2])
    with pytest.raises(ValueError, match="with_ancestors"):
        cone_sums(plain, origins, axes, weights, blocked=np.zeros((15, 15, 9), dtype=bool))


def test_a_wall_hides_what_lies_behind_it():
    ring = _level_ring(0.0, 8)
    table = cone_table(ring, 8.0, 0.6, with_ancestors=True)
    shape = (20, 20, 20)
    blocked = np.zeros(shape, dtype=bool)
    blocked[6] = True                             # a wall across x = 6, 4 voxels ahead
    origin = np.array([2, 10, 10])
    seen = cone_mask(table, origin, 0, shape, blocked)
    free = cone_mask(table, origin, 0, shape)
    assert not seen[7:].any() and free[7:].any()
    assert np.array_equal(seen[:7], free[:7])      # the wall itself and what is before it stay visible


def test_ray_tree_parents_follow_the_line_of_sight():
    table = cone_table(_level_ring(0.0, 4), 10.0, 1.0, with_ancestors=True)
    child = table.offsets[table.parent >= 0].astype(float)
    parent = table.offsets[table.parent[table.parent >= 0]].astype(float)
    assert np.all(np.abs(parent).max(1) == np.abs(child).max(1) - 1)       # one ring closer
    unit = child / np.linalg.norm(child, axis=1, keepdims=True)
    off_line = np.linalg.norm(np.cross(parent, unit), axis=1)
    assert off_line.max() <= np.sqrt(3) / 2 + 1e-9                          # within the child's sight line


def test_a_cube_cut_from_a_larger_ranges_cube_is_the_cube_built_for_its_own_range():
    # one cube of the largest range serves every smaller one (teammates' ranges differ)
    from entromap.explore import cones
    alone = {n: cones._sorted_cube(n) for n in (3, 7)}
    cones._cube(12)
    for n, built in alone.items():
        cut = cones._cube(n)
        assert len(cut[0]) == (2 * n + 1) ** 3
        for a, b in zip(cut, built):
            assert np.array_equal(a, b) and not a.flags.writeable
