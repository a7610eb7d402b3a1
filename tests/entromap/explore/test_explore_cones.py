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


def _brute_frustum(axis, r_vox, alpha, fields, normal=(0.0, 0.0, 1.0)):
    """Eq. (12)'s offsets that a pinhole camera on ``axis`` (upright against ``normal``) sees too."""
    side = np.cross(axis, normal)
    side /= np.linalg.norm(side)
    up = np.cross(side, axis)
    tan_h, tan_v = np.tan(fields)
    return {o for o in _brute(axis, r_vox, alpha) if o == (0, 0, 0) or (
        np.dot(o, axis) > 0 and abs(np.dot(o, side)) <= tan_h * np.dot(o, axis) + 1e-6
        and abs(np.dot(o, up)) <= tan_v * np.dot(o, axis) + 1e-6)}


@pytest.mark.parametrize("pitch, r_vox, alpha, fields", [(0.21, 7.3, 0.63, (0.52, 0.41)), (0.0, 6.0, 0.5, (0.52, 0.41)),
                                                         (-0.3, 5.5, 1.2, (0.2, 0.7))])
@pytest.mark.parametrize("ancestors", [False, True])
def test_a_table_with_the_cameras_fields_holds_the_offsets_of_its_frustum_inside_the_cone(pitch, r_vox, alpha, fields,
                                                                                          ancestors):
    ring = _level_ring(pitch, 16)
    table = cone_table(ring, r_vox, alpha, with_ancestors=ancestors, fields=fields)
    cone = cone_table(ring, r_vox, alpha, with_ancestors=ancestors)
    axes = ring.axes()
    for d in (0, 5, 11):
        frustum = _brute_frustum(axes[d], r_vox, alpha, fields)
        assert _offsets(table, d) == frustum
        assert len(frustum) < len(_offsets(cone, d))          # the cone reaches beyond the camera's fields
    # a teammate's single axis: its camera upright too
    mate = cone_table(GazeRing(axes[3], np.zeros(3), np.zeros(3), 1), r_vox, alpha, fields=fields)
    assert _offsets(mate, 0) == _brute_frustum(axes[3], r_vox, alpha, fields)


def test_the_frustum_leaves_out_the_floor_at_the_cameras_feet():
    """A camera 4 voxels up, pitched 12° down with a vertical half field of 23.4°, sees the floor
    from about 4 / tan(35.4°) = 5.6 voxels ahead; the cone of half-angle 36° reaches it from 3."""
    pitch, fields = 0.2094, (0.5236, 0.4084)
    ring = _level_ring(pitch, 8)
    cone, frustum = cone_table(ring, 10.0, 0.625, axes=[0]), cone_table(ring, 10.0, 0.625, axes=[0], fields=fields)
    floor = {(x, 0, -4) for x in range(11)}
    assert min(x for x, _, _ in floor & _offsets(cone, 0)) <= 4
    assert min(x for x, _, _ in floor & _offsets(frustum, 0)) == 6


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


@pytest.mark.parametrize("dtype, bit", [(np.uint8, 7), (np.int64, 61)])      # the narrowest flags and the widest
def test_sums_match_dense_masks_and_flags_or_the_bits(dtype, bit):
    ring = _level_ring(0.1, 12)
    table = cone_table(ring, 5.0, 0.5)
    rng = np.random.default_rng(0)
    weights = rng.random((2, 12, 11, 7))
    bits = np.zeros((12, 11, 7), dtype=dtype)
    bits[7, 5, 3] = 0b10                          # 4 voxels ahead of the first viewpoint
    bits[8, 5, 3] = 1 << bit                      # the flag word's top bit, one voxel further
    origins = np.array([[3, 5, 3], [0, 0, 0], [11, 10, 6]])
    axes = np.array([0, 2, 7])
    sums, flags, counts = cone_sums(table, origins, axes, weights, bits)
    for n in range(3):
        mask = cone_mask(table, origins[n], axes[n], weights.shape[1:])
        assert counts[n] == mask.sum()
        assert np.allclose(sums[n], [w[mask].sum() for w in weights])
        assert flags[n] == (0b10 if mask[7, 5, 3] else 0) | ((1 << bit) if mask[8, 5, 3] else 0)
    assert flags[0] == 0b10 | (1 << bit)
    with pytest.raises(TypeError, match="integer flags"):
        cone_sums(table, origins, axes, weights, bits.astype(float))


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
    alone = {n: cones.sorted_cube(n) for n in (3, 7)}
    cones.offset_cube(12)
    for n, built in alone.items():
        cut = cones.offset_cube(n)
        assert len(cut[0]) == (2 * n + 1) ** 3
        for a, b in zip(cut, built):
            assert np.array_equal(a, b) and not a.flags.writeable


def test_the_ray_tree_lists_each_subtree_in_one_stretch_after_its_root():
    table = cone_table(_level_ring(0.1, 6), 6.0, 0.7, with_ancestors=True, axes=[0, 3])
    order, after = table.ray_tree
    for d in (0, 3):
        s0, s1 = table.starts[d], table.starts[d + 1]
        assert sorted(order[s0:s1].tolist()) == list(range(s0, s1)) and order[s0] == s0    # the apex first
        position = {int(k): q for q, k in enumerate(order[s0:s1].tolist(), start=s0)}
        for q in range(s0, s1):
            inside = order[q + 1:after[q]]                     # exactly the descendants of order[q]
            descendants = [k for k in range(s0, s1) if _ancestor(table.parent, order[q], k)]
            assert sorted(inside.tolist()) == sorted(descendants)
            assert all(position[int(table.parent[k])] < position[int(k)] for k in inside)


def _ancestor(parent, a, k):
    """Whether entry ``a`` is a strict ancestor of entry ``k``."""
    k = parent[k]
    while k >= 0:
        if k == a:
            return True
        k = parent[k]
    return False


def test_occluded_sums_are_the_seen_voxels_summed_in_the_lists_order_bit_for_bit():
    rng = np.random.default_rng(5)
    table = cone_table(_level_ring(0.2, 12), 7.0, 0.6, with_ancestors=True)
    shape = (18, 18, 9)
    weights, blocked = rng.random((2, *shape)), rng.random(shape) < 0.15
    bits = rng.integers(0, 4, shape).astype(np.uint8)
    origins = np.column_stack([rng.integers(-2, 20, 40), rng.integers(-2, 20, 40), rng.integers(0, 9, 40)])
    axes = rng.integers(0, 12, 40)
    sums, flags, counts = cone_sums(table, origins, axes, weights, bits, blocked)
    for n in range(40):
        seen = cone_mask(table, origins[n], axes[n], shape, blocked)
        want, flag = np.zeros(2), 0
        for k in range(table.starts[axes[n]], table.starts[axes[n] + 1]):    # the list's order, one add at a time
            v = tuple(origins[n] + table.offsets[k])
            if table.in_cone[k] and all(0 <= v[i] < shape[i] for i in range(3)) and seen[v]:
                want += weights[(slice(None), *v)]
                flag |= int(bits[v])
        assert np.array_equal(sums[n], want) and counts[n] == seen.sum() and flags[n] == flag
    assert counts.min() < counts.max() and np.any(blocked)       # views the cover hides differently
