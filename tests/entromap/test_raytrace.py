import numpy as np
import pytest

from entromap.geometry import VoxelGrid, unpack_keys
from entromap.raytrace import ray_voxels, scan_voxels
HIT_ONLY, FREE_ONLY = [1, 0], [0, 1]    # count pairs (n_hit, n_free) of one observation


def brute_force_voxels(origin, end, eps, step=1e-4):
    """Voxels met by the segment with positive length: sample the midpoints of fine steps."""
    origin, end = np.asarray(origin, float), np.asarray(end, float)
    n = int(np.ceil(np.linalg.norm(end - origin) / (step * eps))) + 1
    t = (np.arange(n) + 0.5) / n
    pts = origin + t[:, None] * (end - origin)
    idx = np.floor(pts / eps).astype(np.int64)
    keep = np.ones(len(idx), bool)
    keep[1:] = np.any(idx[1:] != idx[:-1], axis=1)
    return idx[keep]


def as_set(idx):
    return {tuple(r) for r in np.asarray(idx)}


@pytest.mark.slow   # several seconds: the full suite runs it, the fast loop does not
def test_dda_matches_brute_force_on_random_rays():
    rng = np.random.default_rng(1)
    eps = 0.1
    for _ in range(200):
        o = rng.uniform(-1, 1, 3)
        e = o + rng.normal(size=3) * rng.uniform(0.05, 1.5)
        got = ray_voxels(o, e, eps)
        want = brute_force_voxels(o, e, eps)
        assert as_set(got) == as_set(want)
        assert len(got) == len(as_set(got)), "a voxel was visited twice"


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, -1, 0), (0, 0, 1), (1, 1, 0), (1, 1, 1), (-1, 1, -1)])
def test_dda_along_axes_and_through_corners(direction):
    eps = 0.1
    o = np.array([0.05, 0.05, 0.05])
    for start in (o, np.zeros(3)):            # from a voxel centre, and from a voxel corner
        e = start + 0.73 * np.asarray(direction, float)
        got = ray_voxels(start, e, eps)
        want = brute_force_voxels(start, e, eps)
        assert as_set(got) == as_set(want)
    # a diagonal through corners steps all tied axes at once
    if np.count_nonzero(direction) == 3:
        got = ray_voxels(np.zeros(3), 0.3 * np.asarray(direction, float), eps)
        assert len(got) == 3


def test_scan_marks_end_voxel_hit_and_crossed_voxels_free():
    grid = VoxelGrid(0.1)
    keys, counts = scan_voxels(grid, np.array([0.05, 0.05, 0.05]), np.array([[0.55, 0.05, 0.05]]))
    idx = unpack_keys(keys)
    assert [tuple(i) for i in idx] == [(k, 0, 0) for k in range(6)]
    assert counts.tolist() == [FREE_ONLY] * 5 + [HIT_ONLY]


def test_hit_wins_over_free_within_one_scan():
    grid = VoxelGrid(0.1)
    # the second ray ends in a voxel the first ray crosses
    pts = np.array([[0.95, 0.05, 0.05], [0.35, 0.05, 0.05]])
    keys, counts = scan_voxels(grid, np.array([0.05, 0.05, 0.05]), pts)
    by_voxel = dict(zip(map(tuple, unpack_keys(keys)), counts.tolist()))
    assert by_voxel[(3, 0, 0)] == HIT_ONLY
    assert by_voxel[(9, 0, 0)] == HIT_ONLY
    assert by_voxel[(5, 0, 0)] == FREE_ONLY
    assert by_voxel[(1, 0, 0)] == FREE_ONLY      # crossed by both rays, counted once
    assert len(keys) == 10                       # each voxel once


def test_per_ray_counts_every_ray_up_to_the_cap():
    grid = VoxelGrid(0.1)
    origin = np.array([0.05, 0.05, 0.05])
    # three rays end in voxel 3 (crossing 0-2), one ends in 9 (crossing 0-8, 3 included)
    pts = np.array([[0.35, 0.05, 0.05], [0.36, 0.06, 0.05], [0.34, 0.04, 0.06], [0.95, 0.05, 0.05]])
    keys, counts = scan_voxels(grid, origin, pts, max_rays=255, hit_wins=False)
    by_voxel = dict(zip(map(tuple, unpack_keys(keys)), counts.tolist()))
    assert by_voxel[(1, 0, 0)] == [0, 4]
    assert by_voxel[(3, 0, 0)] == [3, 1]
    assert by_voxel[(5, 0, 0)] == [0, 1]
    assert by_voxel[(9, 0, 0)] == [1, 0]
    keys2, counts2 = scan_voxels(grid, origin, pts, max_rays=2, hit_wins=False)
    np.testing.assert_array_equal(keys2, keys)
    np.testing.assert_array_equal(counts2, np.minimum(counts, 2))


def test_rays_are_clipped_to_bounds():
    grid = VoxelGrid(0.1, ((0, 0, 0), (1, 1, 1)))
    keys, counts = scan_voxels(grid, np.array([-0.95, 0.55, 0.55]), np.array([[2.55, 0.55, 0.55]]))
    idx = unpack_keys(keys)
    assert idx[:, 0].min() == 0 and idx[:, 0].max() == 9
    assert np.all(counts == FREE_ONLY)           # the end point is outside: no hit


def test_max_range_truncates_without_hit():
    grid = VoxelGrid(0.1)
    keys, counts = scan_voxels(grid, np.array([0.05, 0.05, 0.05]), np.array([[5.05, 0.05, 0.05]]), max_range=1.0)
    idx = unpack_keys(keys)
    assert np.all(counts == FREE_ONLY)
    assert idx[:, 0].max() <= 10


def test_free_margin_withholds_free_evidence_near_end():
    grid = VoxelGrid(0.1)
    o, e = np.array([0.05, 0.05, 0.05]), np.array([[1.05, 0.05, 0.05]])
    k0, _ = scan_voxels(grid, o, e, free_margin=0.0)
    k1, c1 = scan_voxels(grid, o, e, free_margin=0.3)
    assert len(k0) - len(k1) == 3
    assert c1[-1].tolist() == HIT_ONLY


def test_a_cut_ray_gives_the_free_evidence_of_a_hit_and_no_hit():
    grid = VoxelGrid(0.1)
    o, e = np.array([0.05, 0.05, 0.05]), np.array([[1.05, 0.05, 0.05]])
    k_hit, c_hit = scan_voxels(grid, o, e, free_margin=0.3)
    k_cut, c_cut = scan_voxels(grid, o, e, free_margin=0.3, cut=np.array([True]))
    np.testing.assert_array_equal(k_cut, k_hit[:-1])        # all but the end voxel
    assert np.all(c_cut == FREE_ONLY)


@pytest.mark.parametrize("bounds", [None, ((-1, -1, -1), (1.5, 1.5, 1.5))])
@pytest.mark.parametrize("max_range", [None, 1.2])
@pytest.mark.parametrize("max_rays, hit_wins", [(1, True), (4, False)])
def test_hash_and_dense_scans_agree(monkeypatch, bounds, max_range, max_rays, hit_wins):
    import entromap.raytrace as rt

    rng = np.random.default_rng(7)
    grid = VoxelGrid(0.1, bounds)
    origin = rng.uniform(-0.5, 0.5, 3)
    pts = origin + rng.normal(size=(3000, 3)) * rng.uniform(0.1, 2.0, (3000, 1))
    pts[:50] = np.round(pts[:50], 1)                       # ends on voxel faces and corners
    cut = rng.random(len(pts)) < 0.1
    dense = scan_voxels(grid, origin, pts, max_range, 0.05, max_rays, hit_wins, cut)
    monkeypatch.setattr(rt, "DENSE_SCAN_LIMIT", 0)
    hashed = scan_voxels(grid, origin, pts, max_range, 0.05, max_rays, hit_wins, cut)
    np.testing.assert_array_equal(dense[0], hashed[0])
    np.testing.assert_array_equal(dense[1], hashed[1])
    assert len(dense[0]) > 1000
    assert dense[1].max() == max_rays             # the cap was reached, in both paths alike
